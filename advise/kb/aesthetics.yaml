# Fault 5: the dive looks poor (AESTHETICS) (1989 AESTHET.RLS, rules A1-A13).
#
# The 1989 listing is incomplete: rules A1-A3 are missing (their advice A1.ia,
# A1a, A2.ia, A2.iaa, A2a and A3a survives, and A11/A13 use their conclusions
# "enhance the presentation" and "improve the board work"), and the aerial
# position rules are cut between A7.ic and A7.iiib. Added rules are marked
# `added:`; the tuck rules A7.ii* and the pike rule A7.iiia follow the layout
# rules A7.i* exactly.
module:
  id: aesthetics
  title: Poor aesthetics
  fault: aesthetics
  menu_label: The AESTHETICS of the dive are poor.
  goals: [aesthetics.fundamentals]

questions:
  - id: posture_good
    text: The diver holds good DIVING POSTURE at the start and all through the APPROACH.
    terms: [diving_posture, approach]
  - id: slow_rotation
    text: The diver turns slowly in the air.
    measurable: rate of rotation of the trunk during flight
  - id: kickout_symmetric
    text: The KICKOUT out of the aerial position is even on both sides.
    terms: [extension]
  - id: kickout_smooth
    text: The KICKOUT is smooth and controlled.
    terms: [extension]
  - id: layout_deviates
    text: The LAYOUT position in the air falls short of the ideal.
    terms: [layout]
  - id: tuck_deviates
    text: The TUCK position in the air falls short of the ideal.
    terms: [tuck]
  - id: pike_deviates
    text: The PIKE position in the air falls short of the ideal.
    terms: [pike]
  - id: legs_apart_in_air
    text: The legs or feet come apart in the air.
  - id: feet_flat_in_air
    text: The feet are not pointed in the air.
  - id: muscles_relaxed
    text: >
      The body goes soft going into, holding or coming out of the aerial
      position.
  - id: twist_at_entry
    text: A TWIST shows at entry.
    terms: [twist]
  - id: entry_splash
    text: The entry throws up a lot of splash.
  - id: moves_forward_at_entry
    text: The diver travels forward through the entry, making a wash.
  - id: more_after_aesthetics
    text: You want to look at another part of this dive.
    control: true

conclusions:
  - id: aesthetics.body_positions
    text: The basic body positions need work.
  - id: aesthetics.presentation
    text: The diver needs to present the dive better.
  - id: aesthetics.arm_swing
    text: The arm swing needs work.
  - id: aesthetics.board_work
    text: The board work needs work.
  - id: aesthetics.rotation
    text: >
      The diver should either build more angular momentum at take-off or gain
      the flexibility for tighter aerial positions.
  - id: aesthetics.extension
    text: The opening out of the aerial position needs work.
  - id: aesthetics.closed_pike
    text: The dive would look better done in the CLOSED PIKE position.
  - id: aesthetics.compensating
    text: The diver may be making up in the air for poor board work.
  - id: aesthetics.perfect_position
    text: The shape held in the air is not yet right and needs practice.
  - id: aesthetics.aerial_mechanics
    text: The mechanics in the air need work.
  - id: aesthetics.see_twist
    text: Analyse this dive for the faults behind a twist at entry (fault 6).
    suggests: twist
  - id: aesthetics.rip_entry
    text: The diver needs a better entry position and a RIP ENTRY.
  - id: aesthetics.see_long
    text: Analyse this dive for the faults behind an entry LONG of vertical (fault 2).
    suggests: long
  - id: aesthetics.other_facet
    text: Correcting another part of the dive may improve how it looks.
  - id: aesthetics.choose_another
    text: Choose another fault from the menu.
    action: choose_fault
  - id: aesthetics.fundamentals
    kind: hypothesis
    text: >
      Better fundamentals will make the dive look better; work on strength and
      flexibility as well.
    advice: [aes_general]

rules:
  - id: A1.i
    label: body positions
    if: {not: posture_good}
    then: aesthetics.body_positions
    advice: [aes_body_positions]
    show: [diving_posture]
    added: Rule added (missing from the listing) for the advice A1.ia.

  - id: A1
    label: presentation, posture
    if: aesthetics.body_positions
    then: aesthetics.presentation
    added: Rule added; A11 and A13 use "enhance the presentation".

  - id: A1b
    label: presentation, approach
    if: {not: approach_smooth}
    then: aesthetics.presentation
    advice: [aes_approach_rhythm]
    show: [approach]
    added: Rule added for the advice A1a.

  - id: A2.i
    label: arm swing
    if: arms_bend_in_swing
    then: aesthetics.arm_swing
    advice: [aes_arm_swing]
    show: [arm_swing]
    added: Rule added for the advice A2.ia.

  - id: A2
    label: board work posture
    if: {any: [aesthetics.arm_swing, hurdle_piked, approach_shoulders_drop]}
    then: aesthetics.board_work
    advice: [aes_straight_lines, aes_kinesthetic]
    added: Rule added for the advice A2.iaa and A2a; A11 and A13 use "improve the board work".

  - id: A3
    label: board work power
    if: {any: [{not: press_leg_extends}, lacks_flight_height]}
    then: aesthetics.board_work
    advice: [aes_press_leg]
    added: Rule added for the advice A3a.

  - id: A4
    label: rotation
    if: slow_rotation
    then: aesthetics.rotation
    advice: [aes_rotation]

  - id: A5
    label: extension
    if: {any: [{not: kickout_symmetric}, {not: kickout_smooth}]}
    then: aesthetics.extension
    advice: [aes_more_height, aes_press_leg]

  - id: A6
    label: choice of pike
    note: >
      1989: IF pike ANDIF several somersaults ANDIF open ORIF semi-closed. Read
      as pike AND somersaults AND (open or semi-closed): the alternatives are
      the two pikes other than the closed one.
    if:
      all:
        - pike_position
        - multiple_rotations
        - {any: [open_pike, semi_closed_pike]}
    then: aesthetics.closed_pike
    advice: [aes_closed_pike]

  - id: A7.ia
    label: layout after a forward lean
    if: {all: [layout_position, max_depression_forward_lean, layout_deviates]}
    then: aesthetics.compensating
    advice: [aes_too_much_lean, aes_kinesthetic]
    show: [layout]

  - id: A7.ib
    label: layout after a backward lean
    if: {all: [layout_position, max_depression_back_lean, layout_deviates]}
    then: aesthetics.compensating
    advice: [aes_too_little_lean, aes_kinesthetic]
    show: [layout]

  - id: A7.ic
    label: layout position
    if: {all: [layout_position, layout_deviates]}
    then: aesthetics.perfect_position
    advice: [aes_aerial_awareness]
    show: [layout]
    added: Advice attached as in A7.iiic; the listing is cut here.

  - id: A7.iia
    label: tuck after a forward lean
    if: {all: [tuck_position, max_depression_forward_lean, tuck_deviates]}
    then: aesthetics.compensating
    advice: [aes_too_much_lean, aes_kinesthetic]
    show: [tuck]
    added: Rule added (cut from the listing), the tuck form of A7.ia.

  - id: A7.iib
    label: tuck after a backward lean
    if: {all: [tuck_position, max_depression_back_lean, tuck_deviates]}
    then: aesthetics.compensating
    advice: [aes_too_little_lean, aes_kinesthetic]
    show: [tuck]
    added: Rule added (cut from the listing), the tuck form of A7.ib.

  - id: A7.iic
    label: tuck position
    if: {all: [tuck_position, tuck_deviates]}
    then: aesthetics.perfect_position
    advice: [aes_aerial_awareness]
    show: [tuck]
    added: Rule added (cut from the listing), the tuck form of A7.ic.

  - id: A7.iiia
    label: pike after a forward lean
    if: {all: [pike_position, max_depression_forward_lean, pike_deviates]}
    then: aesthetics.compensating
    advice: [aes_too_much_lean, aes_kinesthetic]
    show: [pike]
    added: Rule added (cut from the listing), the pike form of A7.ia.

  - id: A7.iiib
    label: pike after a backward lean
    if: {all: [pike_position, max_depression_back_lean, pike_deviates]}
    then: aesthetics.compensating
    advice: [aes_too_little_lean, aes_kinesthetic]
    show: [pike]
    added: The start of this rule is cut from the listing; completed as A7.ib.

  - id: A7.iiic
    label: pike position
    note: >
      The listing has only "IF pike" here, which would conclude for every pike
      dive; the deviation condition of A7.ic is restored.
    if: {all: [pike_position, pike_deviates]}
    then: aesthetics.perfect_position
    advice: [aes_aerial_awareness]
    show: [pike]

  - id: A7
    label: aerial deviations
    if:
      any:
        - aesthetics.compensating
        - aesthetics.perfect_position
        - legs_apart_in_air
        - feet_flat_in_air
        - muscles_relaxed
    then: aesthetics.aerial_mechanics
    advice: [aes_aerial_form]
    show: [tuck, pike, layout]

  - id: A8
    label: twist and alignment
    if: {any: [twist_at_entry, {not: entry_alignment}]}
    then: aesthetics.see_twist

  - id: A9
    label: splash
    if: {all: [entry_splash, {not: moves_forward_at_entry}]}
    then: aesthetics.rip_entry
    advice: [aes_rip]
    show: [rip_entry]

  - id: A10
    label: wash
    if: {all: [entry_splash, moves_forward_at_entry]}
    then: aesthetics.see_long
    advice: [aes_wash]
    show: [pike_save]

  - id: A11
    label: none of the causes
    if:
      all:
        - {not: aesthetics.presentation}
        - {not: aesthetics.board_work}
        - {not: aesthetics.rotation}
        - {not: aesthetics.extension}
        - {not: aesthetics.closed_pike}
        - {not: aesthetics.aerial_mechanics}
        - {not: aesthetics.see_twist}
        - {not: aesthetics.rip_entry}
        - {not: aesthetics.see_long}
    then: aesthetics.other_facet
    advice: [aes_general]

  - id: A12
    label: look at another fault
    if: more_after_aesthetics
    then: aesthetics.choose_another

  - id: A13
    label: fundamentals
    if:
      all:
        - any:
            - aesthetics.presentation
            - aesthetics.board_work
            - aesthetics.rotation
            - aesthetics.extension
            - aesthetics.closed_pike
            - aesthetics.aerial_mechanics
            - aesthetics.see_twist
            - aesthetics.rip_entry
            - aesthetics.see_long
            - aesthetics.other_facet
        - {not: aesthetics.choose_another}
    then: aesthetics.fundamentals

advice:
  - id: aes_body_positions
    text: >
      Go back over the basic body positions. Moving the diver's limbs into
      place and short spoken cues both help, and so does practising in front
      of a mirror.
  - id: aes_approach_rhythm
    text: >
      The approach needs to be the same every time. Counting the steps gives a
      smooth, rhythmic approach.
  - id: aes_arm_swing
    text: >
      Make the arm swing quicker and start it sooner. If the arms still bend,
      narrow the swing: bring the arms down the sides of the body instead of
      circling them behind it, then carry on as usual with straight arms. A
      shallower swing may help.
  - id: aes_straight_lines
    text: >
      A dive that looks good has good posture from start to finish: the body
      should look like a set of straight lines. The diver should stand tall and
      keep the muscles firm.
    show: [hurdle]
  - id: aes_kinesthetic
    text: >
      The diver needs to feel where the body is. Go back over the basic
      positions (DIVING POSTURE and HURDLE), placing the limbs by hand and
      using short spoken cues.
  - id: aes_press_leg
    text: >
      Build strength in the PRESS LEG: have the diver jump from the press leg
      in the hurdle position and land on both feet together on a bench, fully
      straightening the press leg. Keeping the arm swing in time with the board
      adds height, and the take-off should be well stretched with as little
      forward lean as possible.
  - id: aes_rotation
    text: >
      The forward lean at take-off sets the angular momentum. Keep the arms
      straight in the board work, above all in the arm swing and the throw
      into the dive. A tighter aerial position turns faster.
  - id: aes_more_height
    text: The diver may need more height in the flight.
  - id: aes_closed_pike
    text: >
      A closed pike shows strength and suppleness; when a dive is done in the
      pike position, choose the closed pike.
  - id: aes_too_much_lean
    text: >
      Errors in the aerial position may be the diver making up for too much
      forward lean at take-off, which costs height, builds more angular
      momentum and carries the diver further from the board.
  - id: aes_too_little_lean
    text: >
      Errors in the aerial position may be the diver making up for too little
      forward lean at take-off, which gives more height but less angular
      momentum and less distance from the board.
  - id: aes_aerial_awareness
    text: >
      The diver needs to feel the aerial position. Placing the limbs by hand or
      spoken cues help. Poor positions in the air often come from thinking
      ahead to the dive: practise isometric holds of going into and out of the
      position, and an easier dive with the attention on the aerial position.
  - id: aes_aerial_form
    text: >
      A good-looking aerial position needs firm muscles, the legs squeezed
      together all the way through, and both sides moving together into and
      out of the position. The body should show straight lines.
  - id: aes_rip
    text: >
      Practise drills that line the entry up vertically, and work toward a RIP
      ENTRY.
    show: [rip_entry]
  - id: aes_wash
    text: >
      The diver reaches the water with too much horizontal speed: either the
      entry point must move further from the board or the dive needs more
      height. More height comes from a well-stretched take-off, a longer last
      step into the hurdle and a shorter hurdle. A PIKE SAVE at entry reduces
      the splash.
    show: [pike_save]
  - id: aes_general
    text: >
      A good dive joins grace and poise to athletic skill. Control and firm
      muscles last from start to finish, and every body position can be traced
      with straight lines.
