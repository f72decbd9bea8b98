# Fault 6: the diver TWISTS at entry (1989 TWIST.RLS).
#
# The 1989 listing stops at the heading of rule T4 (entry). Its advice T5a
# (one arm over-reaching, the grip, an uneven pull) and TWIST_C (off-centre
# board work, asymmetric actions) give T4-T7, added in the structure of the
# other modules. The appendix J session gives the order of T1-T3 and the
# final conclusion.
module:
  id: twist
  title: Twist at entry
  fault: twist
  menu_label: The diver TWISTS at entry.
  goals: [twist.symmetry]

questions:
  - id: takeoff_aligned
    text: At TAKE-OFF the hips and shoulders are square and the feet side by side.
    terms: [take_off]
  - id: hurdle_lands_centre
    text: The diver lands the HURDLE on the centre line of the board.
    terms: [hurdle]
  - id: arm_swing_symmetric
    text: The ARM SWING is even, both arms moving together.
    terms: [arm_swing]
  - id: aerial_symmetric
    text: Going into and through the dive in the air, the diver moves evenly on both sides.
  - id: entry_alignment
    text: The shoulders and hips are square to each other as the diver gets ready for entry.
  - id: kickout_legs_together
    text: In the KICKOUT the legs open out together, evenly.
    terms: [extension]
  - id: entry_one_arm_reaches
    text: At entry one arm reaches further than the other.
  - id: entry_hands_grasped
    text: At entry the hands are locked together in the FLAT HAND ENTRY grip.
    terms: [flat_hand_entry]
  - id: entry_pull_uneven
    text: Once the hands are in, the arms pull out to the sides unevenly.
  - id: more_after_twist
    text: You want to go on analysing this dive.
    control: true

conclusions:
  - id: twist.takeoff_needs_work
    text: The take-off needs work.
  - id: twist.aerial_needs_work
    text: The movements in the air need work.
  - id: twist.kickout_needs_work
    text: The kickout of the dive or jump needs work.
  - id: twist.entry_needs_work
    text: The entry needs to be even on both sides.
  - id: twist.other_facet
    text: >
      The twist may start elsewhere; look at whether the board work is done off
      the centre of the board, and at fault 5, the AESTHETICS of the dive.
    suggests: aesthetics
  - id: twist.choose_another
    text: Choose another fault from the menu.
    action: choose_fault
  - id: twist.symmetry
    kind: hypothesis
    text: >
      Make every action of the dive even on both sides and the twist at entry
      should go; keep the muscles firm from start to finish.
    advice: [twist_general]

rules:
  - id: T1
    label: take-off
    if:
      any:
        - {not: takeoff_aligned}
        - {not: hurdle_lands_centre}
        - {not: arm_swing_symmetric}
    then: twist.takeoff_needs_work
    advice: [twist_takeoff]
    show: [take_off]

  - id: T2
    label: aerial
    if: {not: aerial_symmetric}
    then: twist.aerial_needs_work
    advice: [twist_aerial]

  - id: T3
    label: kickout
    note: >
      1989: IFNOT aligned for entry ANDIFNOT legs together ORIFNOT kickout
      even. Read as misaligned AND (either kickout asymmetry): the misalignment
      is what is seen, the uneven kickout the cause this rule names.
    if:
      all:
        - {not: entry_alignment}
        - any:
            - {not: kickout_legs_together}
            - {not: kickout_symmetric}
    then: twist.kickout_needs_work
    advice: [twist_kickout]

  - id: T4
    label: entry
    note: >
      The hand grip and the arms' pull belong to a head-first entry: without
      the is_dive gate a feet-first entry (no hands grasped) always fired it.
    if:
      all:
        - is_dive
        - any:
            - entry_one_arm_reaches
            - {not: entry_hands_grasped}
            - entry_pull_uneven
    then: twist.entry_needs_work
    advice: [twist_entry]
    show: [flat_hand_entry, rip_entry]
    added: Rule added (the listing stops at its heading) for the advice T5a.

  - id: T5
    label: none of the causes
    if:
      all:
        - {not: twist.takeoff_needs_work}
        - {not: twist.aerial_needs_work}
        - {not: twist.kickout_needs_work}
        - {not: twist.entry_needs_work}
    then: twist.other_facet
    advice: [twist_general]
    added: Rule added in the structure of S11, L11 and F5.

  - id: T6
    label: go on with another fault
    if: more_after_twist
    then: twist.choose_another
    added: Rule added; the appendix J session asks this question here.

  - id: T7
    label: symmetric actions
    if:
      all:
        - any:
            - twist.takeoff_needs_work
            - twist.aerial_needs_work
            - twist.kickout_needs_work
            - twist.entry_needs_work
            - twist.other_facet
        - {not: twist.choose_another}
    then: twist.symmetry
    added: Rule added; its conclusion is the one the appendix J session ends with.

advice:
  - id: twist_takeoff
    text: >
      Everything on the board must be even on both sides; an uneven action
      there shows up as a twist at entry. A well-stretched REACH lines the body
      up for take-off. Where possible, practise isometric holds of the dive
      with the attention on even movement and firm muscles.
    show: [take_off]
  - id: twist_aerial
    text: >
      To stop the twist, the actions must be even: the throw into the dive and
      the kickout out of it must be the same on both sides.
  - id: twist_kickout
    text: >
      Build an even kickout with isometric practice of the dive on land or in
      shallow water. The arms should open out to the sides on the way to the
      entry position, especially in dives.
  - id: twist_entry
    text: >
      Keep the body firm all through the entry. A twist at entry often comes
      from one arm over-reaching; have the diver swap the gripping hand. An
      uneven action in the entry also turns the body: learn a RIP ENTRY, with
      both arms pulling down evenly to the sides.
    show: [flat_hand_entry, rip_entry]
  - id: twist_general
    text: >
      Board work off the centre line of the board can start a twist, and so can
      any uneven action on the board, going into the dive or coming out of it.
      Everything must be even on both sides with firm muscles throughout;
      isometric practice on land or in shallow water reinforces an even
      opening out.
