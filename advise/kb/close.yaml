# Fault 4: the entry is too CLOSE to the board (1989 CLOSE.RLS).
#
# The 1989 listing stops after its first rule (C1). The advice it had already
# written (C1a, C3.ia, C3.iaa, CLOSE_C, Close-Psych) shows the intended causes:
# the approach, a hurdle that tips the diver back, a late push on the board, a
# backward lean at take-off, and lifting off too early. Rules C2-C7 are added
# in the structure of the other modules and marked `added:`.
module:
  id: close
  title: Entry close to the board
  fault: close
  menu_label: The entry is CLOSE to the board.
  goals: [close.more_horizontal_momentum]

questions:
  - id: hurdle_short_back_lean
    text: The HURDLE is short and the diver leans back.
    terms: [hurdle]
  - id: takeoff_lean_back
    text: At TAKE-OFF the whole body leans back, behind vertical.
    terms: [take_off]
    measurable: angle of the line from the toes to the centre of mass at take-off
  - id: push_late
    text: >
      The diver starts to push with the legs only once the board is well on
      its way down, not as the feet land.
    measurable: start of knee extension relative to touchdown and maximum depression
  - id: feet_leave_early
    text: >
      The feet leave the board early, before the push against the board is
      finished.
    measurable: take-off time relative to the board's return through its rest position
  - id: more_after_close
    text: You want to look at another part of this dive.
    control: true

conclusions:
  - id: close.approach_needs_work
    text: The approach needs work.
  - id: close.hurdle_leans_back
    text: The hurdle tips the diver backward.
  - id: close.late_push
    text: The push against the board starts too late.
  - id: close.backward_lean_takeoff
    text: The diver leans back at take-off.
  - id: close.lifts_off_early
    text: The diver lifts off the board too early.
  - id: close.other_facet
    text: >
      Something else about the dive may need work; try fault 1, the entry
      SHORT of vertical (a backward lean also costs rotation).
    suggests: short
  - id: close.choose_another
    text: Choose another fault from the menu.
    action: choose_fault
  - id: close.more_horizontal_momentum
    kind: hypothesis
    text: >
      The diver leaves the board with too little horizontal momentum and needs
      a slight forward lean at take-off.
    advice: [close_general, close_correct_early]

rules:
  - id: C1
    label: approach
    if:
      any:
        - {not: approach_smooth}
        - final_step_too_long
        - hurdle_short_back_lean
    then: close.approach_needs_work
    advice: [close_approach]
    show: [approach]

  - id: C2
    label: hurdle
    if: {any: [hurdle_leg_drives_back, hurdle_leg_kicks_out]}
    then: close.hurdle_leans_back
    advice: [close_hurdle]
    show: [hurdle]
    added: Rule and advice added (the listing stops after C1).

  - id: C3.i
    label: late push
    if: push_late
    then: close.late_push
    advice: [close_push_sooner]
    added: Rule added for the 1989 advice C3.ia.

  - id: C3
    label: take-off position
    if:
      any:
        - max_depression_back_lean
        - takeoff_lean_back
        - takeoff_arms_behind_head
        - takeoff_back_arched
        - close.late_push
    then: close.backward_lean_takeoff
    advice: [close_review_phases]
    show: [take_off]
    added: Rule added for the 1989 advice C3.iaa.

  - id: C4
    label: lifting off early
    if: feet_leave_early
    then: close.lifts_off_early
    advice: [close_understanding]
    added: Rule added for the last part of the 1989 advice CLOSE_C.

  - id: C5
    label: none of the causes
    if:
      all:
        - {not: close.approach_needs_work}
        - {not: close.hurdle_leans_back}
        - {not: close.backward_lean_takeoff}
        - {not: close.lifts_off_early}
    then: close.other_facet
    added: Rule added in the structure of S11, L11 and F5.

  - id: C6
    label: look at another fault
    if: more_after_close
    then: close.choose_another
    added: Rule added in the structure of S12, L12 and F6.

  - id: C7
    label: too little horizontal momentum
    if:
      all:
        - any:
            - close.approach_needs_work
            - close.hurdle_leans_back
            - close.backward_lean_takeoff
            - close.lifts_off_early
            - close.other_facet
        - {not: close.choose_another}
    then: close.more_horizontal_momentum
    added: Rule added in the structure of S13, L13 and F7.

advice:
  - id: close_approach
    text: >
      The diver is chasing height. Practise a similar dive of lower difficulty
      with the attention on the approach and take-off: an even, controlled
      tempo and the PRESS LEG placed correctly.
  - id: close_hurdle
    text: >
      The hurdle should lift the diver up and slightly forward. Drive the
      HURDLE KNEE up to hip height rather than through and out, and step down
      with it so both feet land together at the end of the board with the body
      upright over them.
  - id: close_push_sooner
    text: >
      Start the active push on the board sooner: the legs should begin to
      straighten the moment the feet land.
  - id: close_review_phases
    text: >
      The take-off position is most likely the result of an error earlier, in
      the approach or the hurdle. Analyse those phases again, looking for where
      they differ from the ideal.
    show: [approach, hurdle]
  - id: close_understanding
    text: >
      The diver may not yet understand the dive and lifts the feet off the
      board too soon. Go back over the basic skills and the progressions of the
      dive to build the feel for it; if that does not help, the dive may be
      too hard for now and an easier one should be practised.
  - id: close_general
    text: >
      Too little horizontal momentum brings the diver in close to the board. A
      gross error such as a missed step or a wrong starting mark can cause it:
      the approach and hurdle must be mastered. So can a backward lean in the
      board contact: a quicker approach tempo and a shorter step into the
      hurdle lengthen the hurdle and increase the lean at take-off. Choose an
      entry point further from the end of the board.
  - id: close_correct_early
    text: >
      Correct this early: a diver who keeps entering close soon learns
      compensations that are hard to undo later.
