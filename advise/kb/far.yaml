# Fault 3: the entry is too FAR from the board, beyond about 75 cm
# (1989 FAR.RLS, rules F1-F7).
module:
  id: far
  title: Entry far from the board
  fault: far
  menu_label: The entry is FAR from the board.
  goals: [far.more_vertical_takeoff]

questions:
  - id: approach_leans_forward
    text: The diver leans forward during the APPROACH.
    terms: [approach]
  - id: approach_shoulders_drop
    text: During the APPROACH the diver's shoulders drop forward.
    terms: [approach]
  - id: approach_head_drops
    text: The diver drops the head forward to look at the end of the board.
  - id: hurdle_piked
    text: During the HURDLE the diver bends at the waist.
    terms: [hurdle]
    measurable: hip angle in the hurdle flight
  - id: final_step_too_short
    text: The last APPROACH step is too short (shorter than a walking step).
    terms: [approach]
  - id: hurdle_too_long
    text: The HURDLE covers too much ground (longer than a walking step).
    terms: [hurdle]
    measurable: horizontal travel of the centre of mass in the hurdle flight
  - id: press_leg_extends
    text: The PRESS LEG straightens to start the HURDLE.
    terms: [press_leg, hurdle]
  - id: hurdle_knee_low
    text: The knee drive into the HURDLE is weak (the HURDLE KNEE stays below the waist).
    terms: [hurdle, hurdle_knee]
  - id: hurdle_arms_short_of_vertical
    text: In the HURDLE the arms do not reach straight up.
    terms: [hurdle]
  - id: reach_arms_ahead
    text: In the REACH before TAKE-OFF the arms are ahead of vertical.
    terms: [reach, take_off]
  - id: more_after_far
    text: You want to look at another part of this dive.
    control: true

conclusions:
  - id: far.perfect_approach
    text: The diver has to concentrate on making the approach reliable.
  - id: far.approach_needs_work
    text: The approach needs work.
  - id: far.approach_spoils_hurdle
    text: >
      Poor balance or a forward lean that starts in the approach is spoiling
      the hurdle.
  - id: far.hurdle_needs_work
    text: The hurdle needs work.
  - id: far.anticipates_aerial
    text: >
      The diver is thinking ahead to the dive and does not stretch fully at
      take-off.
  - id: far.forward_lean
    text: The diver has built up too much forward lean.
  - id: far.other_aspect
    text: >
      Something else about the dive may need work; try fault 1, the entry
      SHORT of vertical.
    suggests: short
  - id: far.choose_another
    text: Choose another fault from the menu.
    action: choose_fault
  - id: far.more_vertical_takeoff
    kind: hypothesis
    text: >
      The diver builds up too much horizontal momentum and needs a more upright
      body at take-off.
    advice: [far_general]

rules:
  - id: F1.i
    label: consistent approach
    if:
      any:
        - {not: approach_smooth}
        - {not: hurdle_lands_near_tip}
    then: far.perfect_approach
    advice: [approach_consistency]

  - id: F1
    label: approach
    if:
      any:
        - approach_leans_forward
        - approach_shoulders_drop
        - approach_head_drops
        - far.perfect_approach
    then: far.approach_needs_work
    show: [approach]

  - id: F2.i
    label: approach spoiling the hurdle
    note: >
      In the 1989 rule a forward lean at maximum depression always concluded
      here, and F7 tries the hurdle before the forward lean, so F4 (forward
      lean with lost height) could never fire. The lean counts here only when
      the height is not lost; with lost height it is F4's excessive lean.
    if:
      any:
        - {all: [max_depression_forward_lean, {not: lacks_flight_height}]}
        - hurdle_piked
        - final_step_too_short
        - hurdle_too_long
    then: far.approach_spoils_hurdle
    advice: [far_review_approach]

  - id: F2
    label: hurdle
    if:
      any:
        - {not: press_leg_extends}
        - hurdle_knee_low
        - hurdle_arms_short_of_vertical
        - far.approach_spoils_hurdle
    then: far.hurdle_needs_work
    advice: [far_board_timing]
    show: [hurdle]

  - id: F3
    label: take-off extension
    if:
      any:
        - takeoff_knees_bent
        - reach_arms_ahead
        - {not: takeoff_full_extension}
    then: far.anticipates_aerial
    advice: [far_extension]
    show: [take_off]

  - id: F4
    label: too much forward lean
    note: >
      The 1989 rule looked only at the lean at maximum depression; the thesis
      names the lean at take-off as the usual cause of a far entry, and the
      side view measures it well, so a forward lean at take-off counts too.
    if:
      any:
        - {all: [lacks_flight_height, max_depression_forward_lean]}
        - takeoff_lean_forward
    then: far.forward_lean
    advice: [far_stay_erect]

  - id: F5
    label: none of the causes
    if:
      all:
        - {not: far.approach_needs_work}
        - {not: far.hurdle_needs_work}
        - {not: far.anticipates_aerial}
        - {not: far.forward_lean}
    then: far.other_aspect
    advice: [far_general]

  - id: F6
    label: look at another fault
    if: more_after_far
    then: far.choose_another

  - id: F7
    label: too much horizontal momentum
    if:
      all:
        - any:
            - far.approach_needs_work
            - far.hurdle_needs_work
            - far.anticipates_aerial
            - far.forward_lean
            - far.other_aspect
        - {not: far.choose_another}
    then: far.more_vertical_takeoff

advice:
  - id: far_general
    text: >
      An entry far out tends to throw up a lot of wash. Work on height: a
      longer last step into the hurdle and a shorter hurdle, and pick an entry
      point nearer the board. Moving the fulcrum forward stiffens the board and
      makes the timing easier, but a diver who wants to master springboard
      diving should learn on a flexible board.
    show: [pike_save]
  - id: far_review_approach
    text: >
      Go back over the three- or four-step approach and the hurdle, and look
      for what goes wrong in the approach.
    show: [approach]
  - id: far_board_timing
    text: >
      Good board work means moving in time with the board. Straighten the
      PRESS LEG hard and drive the free knee up into the hurdle: the dive
      gains from both.
  - id: far_extension
    text: >
      Aim for the most height: stretch fully in the hurdle and in the REACH,
      and the last stride into the hurdle may be lengthened. Leaving the board
      early suggests the board contact needs work; start the arm swing and the
      leg drive sooner.
  - id: far_stay_erect
    text: >
      The diver must stay upright and not bend at the waist until throwing into
      the dive, reach the REACH position before going into the air, and think
      about getting as much height as possible.
    show: [reach]
