# Fault 1: the entry is SHORT of vertical (1989 SHORT.RLS, rules S1-S13).
#
# Condition grouping: the 1989 chains (IF a ANDIF b ORIF c ...) do not say how
# they group. Each rule below is grouped by its meaning; where the reading is a
# decision, a `note:` says so.
module:
  id: short
  title: Entry short of vertical
  fault: short
  menu_label: The entry is SHORT of vertical.
  goals: [short.increase_angular_momentum]

questions:
  - id: arms_bend_in_swing
    text: The arms bend at the elbows during the ARM SWING.
    terms: [arm_swing]
    measurable: elbow angle during the arm swing of the board contact
  - id: arms_short_of_vertical_at_reach
    text: In the REACH position the arms stop short of pointing straight up.
    terms: [reach]
    measurable: shoulder angle at take-off
  - id: throws_with_straight_arms
    text: The diver throws into the dive with the arms straight.
  - id: takeoff_arms_behind_head
    text: At TAKE-OFF the diver over-stretches, the arms pulled back behind the head.
    terms: [take_off]
  - id: takeoff_back_arched
    text: The back is arched at TAKE-OFF.
    terms: [take_off]
  - id: takeoff_head_back
    text: The head is tipped back at TAKE-OFF.
    terms: [take_off]
  - id: takeoff_full_extension
    text: Ankles, knees and hips are all fully straightened before TAKE-OFF.
    terms: [take_off]
    measurable: hip, knee and ankle angles at take-off
  - id: max_depression_back_lean
    text: >
      When the board is at its lowest the diver leans back more than about 10
      degrees behind vertical, or arches.
    measurable: trunk lean at maximum board depression
  - id: lacks_flight_height
    text: The diver gets too little height in the flight.
    measurable: flight height of the centre of mass
  - id: multiple_rotations
    text: The dive has more than one somersault.
  - id: max_depression_forward_lean
    text: >
      When the board is at its lowest the diver leans forward more than about
      10 degrees ahead of vertical, or is bent at the hips.
    measurable: trunk lean and hip angle at maximum board depression
  - id: presses_with_upper_body
    text: The diver pushes the board down with the upper body instead of the legs.
  - id: hurdle_leg_drives_back
    text: The HURDLE KNEE is driven through so hard that the diver tips backward.
    terms: [hurdle_knee]
  - id: hurdle_leg_kicks_out
    text: The diver kicks the HURDLE LEG out forward instead of stepping down with it.
    terms: [hurdle_knee]
  - id: hurdle_height_usual
    text: The HURDLE is at least as high as the diver's usual hurdle.
    terms: [hurdle]
    measurable: rise of the centre of mass in the hurdle flight
  - id: final_step_too_long
    text: The last APPROACH step is very long, more than twice a normal walking step.
    terms: [approach]
  - id: hurdle_shortened
    text: The diver cuts the HURDLE short.
    terms: [hurdle]
  - id: approach_leans_back
    text: The diver leans back or arches the back during the APPROACH.
    terms: [approach]
  - id: hurdle_lands_near_tip
    text: The diver lands the HURDLE within about 10 cm of the end of the board, every time.
    terms: [hurdle]
    measurable: toe position at touchdown relative to the board tip
  - id: approach_smooth
    text: The APPROACH is smooth and under control.
    terms: [approach]
  - id: rotations_incomplete
    text: The diver does not finish the somersaults the dive calls for.
  - id: arm_throw_slow
    text: The arms move slowly when throwing into the dive.
  - id: throw_late
    text: The throw into the dive comes late.
  - id: takeoff_knees_bent
    text: The knees are still bent when the feet leave the board.
    measurable: knee angle at take-off
  - id: aerial_loose
    text: The TUCK or PIKE is loose rather than tight.
    terms: [tuck, pike]
  - id: eyes_closed
    text: The diver's eyes are shut in the air or during the KICKOUT.
    terms: [extension]
  - id: is_dive
    text: The performance is a DIVE (head-first entry) rather than a JUMP.
    terms: [dive, jump]
  - id: pike_save_used
    text: The diver does a PIKE SAVE at entry.
    terms: [pike_save]
  - id: extension_arms_open_forward
    text: During the EXTENSION the arms open out forward, away from the board.
    terms: [extension]
  - id: head_back_in_flight
    text: The diver lifts or tips back the head during the flight.
    note: >
      S9.i (raises the head in flight) and S10.i (extends the head back in
      flight) asked the same thing for dives and jumps; one fact serves both.
  - id: stretch_arms_close
    text: >
      The arms travel to the STRETCH position close in along the body instead
      of out to the sides.
    terms: [stretch]
  - id: extended_after_kickout
    text: Ankles, knees and hips are fully straight after the KICKOUT.
    terms: [extension]
  - id: entry_head_up_or_arched
    text: The head comes up or the back arches at entry.
  - id: stretch_arms_reach_forward
    text: >
      On the way to the STRETCH position the arms reach forward, away from the
      water.
    terms: [stretch]
  - id: entry_shoulders_back
    text: The shoulders pull back as the diver goes into the water.
  - id: entry_far_forward
    text: The diver goes in too far out from the end of the board.
    measurable: horizontal distance of the entry from the board tip
  - id: entry_shallow
    text: The dive goes in shallow.
  - id: kickout_early
    text: The KICKOUT comes too early.
    terms: [extension]
  - id: stretch_too_quick
    text: The diver snaps into the STRETCH position too quickly.
    terms: [stretch]
  - id: head_back_after_kickout
    text: The head is tipped back after the KICKOUT or at entry.
    terms: [extension]
  - id: arches_before_entry
    text: The diver over-stretches and arches the back before entry.
  - id: extension_arms_forward_up
    text: The arms swing forward and up during the EXTENSION.
    terms: [extension]
  - id: arms_stay_in_reach
    text: The arms go up to the REACH position and stay there.
    terms: [reach]
  - id: arms_behind_vertical_entry
    text: >
      Getting ready for entry, the arms go back past vertical instead of
      travelling out to the sides and up.
  - id: arches_on_entry
    text: The diver arches on going into the water.
  - id: more_after_short
    text: You want to look at another part of this dive.
    control: true

conclusions:
  - id: short.arm_swing_needs_work
    text: The arm swing needs work.
  - id: short.backward_lean
    text: The diver builds up too much backward lean.
  - id: short.forward_lean
    text: The diver leans too far forward at take-off.
  - id: short.adjust_start
    text: The diver needs to move the starting mark of the approach.
  - id: short.improve_approach
    text: The approach needs work.
  - id: short.lacks_angular_momentum
    text: The diver does not build up enough angular momentum at take-off.
  - id: short.potential_not_used
    text: The diver does not get all the angular momentum the take-off could give.
  - id: short.rotation_slowed
    text: The diver slows the rotation down in the air.
  - id: cannot_spot_water
    text: The diver cannot see the water to time the opening out.
  - id: short.anticipates_short
    text: The diver already expects the entry to be short and is saving it.
  - id: short.fears_depth
    text: >
      The diver may be afraid of going deep into the water or of going over
      onto the back.
  - id: short.extension_entry_needs_work
    text: The opening out of the dive or the entry needs work.
  - id: short.other_facet
    text: >
      Something else about the dive may need correcting; try fault 3, the
      entry FAR from the board.
    suggests: far
  - id: short.choose_another
    text: Choose another fault from the menu.
    action: choose_fault
  - id: short.increase_angular_momentum
    kind: hypothesis
    text: The diver needs more angular momentum.
    advice: [short_general]

rules:
  - id: S1.i
    label: arm press
    if:
      any:
        - arms_bend_in_swing
        - arms_short_of_vertical_at_reach
        - {not: throws_with_straight_arms}
    then: short.arm_swing_needs_work
    advice: [short_arm_swing]

  - id: S1
    label: take-off extension
    if:
      any:
        - takeoff_arms_behind_head
        - takeoff_back_arched
        - takeoff_head_back
        - short.arm_swing_needs_work
        - {not: takeoff_full_extension}
        - max_depression_back_lean
    then: short.backward_lean
    advice: [short_takeoff_extension]
    show: [take_off]

  - id: S2
    label: forward lean at take-off
    note: >
      1989: IF lacks height ANDIF multiple rotations ANDIF forward lean at
      maximum depression ORIF presses with the upper body. Read as height AND
      rotations AND (either way of leaning into the board): the last two are
      the two forms of the forward lean.
    if:
      all:
        - lacks_flight_height
        - multiple_rotations
        - {any: [max_depression_forward_lean, presses_with_upper_body]}
    then: short.forward_lean
    advice: [short_height_sacrificed]

  - id: S3
    label: hurdle
    if:
      any:
        - hurdle_leg_drives_back
        - hurdle_leg_kicks_out
        - {not: hurdle_height_usual}
        - final_step_too_long
        - hurdle_shortened
    then: short.backward_lean
    advice: [short_hurdle]
    show: [hurdle]

  - id: S4
    label: approach
    if: {any: [approach_leans_back, final_step_too_long]}
    then: short.backward_lean
    advice: [short_hurried_approach]
    show: [approach]

  - id: S5
    label: poor landing position
    note: >
      The 1989 rule did not ask about the approach, so whenever S6 held S5
      held too and, tried first, always pre-empted it (S6 could never fire).
      By their meaning S5 is the smooth approach that still lands off the
      mark (move the mark) and S6 the uneven approach (fix the approach); the
      smooth approach is added to S5.
    if:
      all:
        - {not: short.backward_lean}
        - {not: short.forward_lean}
        - approach_smooth
        - {not: hurdle_lands_near_tip}
    then: short.adjust_start
    advice: [approach_consistency]
    added: Advice attached here; the 1989 rule showed none.

  - id: S6
    label: approach consistency
    if:
      all:
        - {not: short.backward_lean}
        - {not: short.forward_lean}
        - {not: approach_smooth}
        - {not: hurdle_lands_near_tip}
    then: short.improve_approach
    advice: [approach_consistency]

  - id: S7/8.i
    label: lack of angular momentum
    if: {all: [rotations_incomplete, {not: short.backward_lean}]}
    then: short.lacks_angular_momentum

  - id: S7
    label: throw into the dive
    note: Read as lacks angular momentum AND (any of the three take-off faults).
    if:
      all:
        - short.lacks_angular_momentum
        - {any: [arm_throw_slow, throw_late, takeoff_knees_bent]}
    then: short.potential_not_used
    advice: [short_angular_momentum]
    added: The 1989 advice S7/8.ia was written for S7 and S8 but not attached; attached here.

  - id: S8
    label: aerial position
    if:
      all:
        - short.lacks_angular_momentum
        - {not: layout_position}
        - aerial_loose
    then: short.rotation_slowed
    advice: [short_angular_momentum]
    added: Advice attached as for S7.

  - id: S9/10.i
    label: eyes closed
    if: eyes_closed
    then: cannot_spot_water
    note: The LONG module's rule L7/8.i is the same rule; it is kept once, here.

  - id: S9.i
    label: dive extension and entry, saves
    note: >
      1989: IF dive ANDIF pike save ORIF ... Read as dive AND (any of the
      saving actions): the saves listed are those of a head-first entry.
    if:
      all:
        - is_dive
        - any:
            - pike_save_used
            - extension_arms_open_forward
            - head_back_in_flight
            - stretch_arms_close
            - {not: extended_after_kickout}
            - entry_head_up_or_arched
            - stretch_arms_reach_forward
            - entry_shoulders_back
    then: short.anticipates_short
    advice: [short_compensating]
    show: [approach, hurdle, take_off]

  - id: S9.ii
    label: shallow entry
    if: {any: [entry_far_forward, entry_shallow]}
    then: short.fears_depth

  - id: S9
    label: dive extension and entry
    note: Read as dive AND (any of the extension faults), as S9.i.
    if:
      all:
        - is_dive
        - any:
            - short.anticipates_short
            - kickout_early
            - stretch_too_quick
            - cannot_spot_water
            - short.fears_depth
    then: short.extension_entry_needs_work
    advice: [extension_practice, short_spot, short_vertical_descent]
    show: [pike_save, stretch]

  - id: S10.i
    label: jump extension and entry, saves
    note: >
      1989: IFNOT dive ORIF head back ORIF ... Taken literally every jump would
      conclude this; read as jump AND (any of the saving actions), the jump
      counterpart of S9.i.
    if:
      all:
        - {not: is_dive}
        - any:
            - head_back_after_kickout
            - arches_before_entry
            - {not: extended_after_kickout}
            - head_back_in_flight
    then: short.anticipates_short
    advice: [short_compensating]
    show: [approach, hurdle, take_off]

  - id: S10
    label: jump extension and entry
    note: Read as jump AND (any of the extension faults), as S10.i.
    if:
      all:
        - {not: is_dive}
        - any:
            - short.anticipates_short
            - kickout_early
            - extension_arms_forward_up
            - arms_stay_in_reach
            - arms_behind_vertical_entry
            - cannot_spot_water
            - arches_on_entry
    then: short.extension_entry_needs_work
    advice: [extension_practice, short_jump_kickout]
    show: [jump_entry]

  - id: S11
    label: none of the causes
    if:
      all:
        - {not: short.backward_lean}
        - {not: short.forward_lean}
        - {not: short.adjust_start}
        - {not: short.improve_approach}
        - {not: short.potential_not_used}
        - {not: short.rotation_slowed}
        - {not: short.extension_entry_needs_work}
    then: short.other_facet

  - id: S12
    label: look at another fault
    if: more_after_short
    then: short.choose_another

  - id: S13
    label: needs more angular momentum
    if:
      all:
        - any:
            - short.backward_lean
            - short.forward_lean
            - short.adjust_start
            - short.improve_approach
            - short.potential_not_used
            - short.rotation_slowed
            - short.extension_entry_needs_work
            - short.other_facet
        - {not: short.choose_another}
    then: short.increase_angular_momentum

advice:
  - id: short_general
    text: >
      A short entry comes from too little angular momentum or too little height
      to finish the rotation; entering far from the board can cost that height.
      Go back over the basics (approach, hurdle, take-off position), and
      consider a dive of lower difficulty while they are fixed.
  - id: short_arm_swing
    text: >
      If the arms bend in the swing, start the swing earlier; a higher hurdle
      may also give it more time. A narrower swing helps: bring the arms down
      the sides of the body instead of circling them behind it, then carry on
      as usual with straight arms. A shallower swing may be needed too.
  - id: short_takeoff_extension
    text: >
      Look again at the arm swing and the REACH position. Legs, ankles and toes
      must straighten fully. On land the diver should be able to hold the reach
      for three to five seconds before toppling forward.
  - id: short_height_sacrificed
    text: >
      The diver is chasing the somersaults at the cost of height. Go back to a
      dive with fewer somersaults and aim for the greatest height the diver can
      reach.
  - id: short_hurdle
    text: >
      The diver is chasing height. Put the emphasis on a correct approach and
      hurdle into a well-stretched take-off. With advanced dives, fix the
      hurdle on easier ones first. A beginner can slow the hurdle down and give
      each movement a count. Practising in shallow water builds balance and the
      feel of the movement.
    show: [hurdle]
  - id: short_hurried_approach
    text: This usually comes from rushing the approach.
  - id: short_angular_momentum
    text: >
      More lean forward at take-off gives more angular momentum. Keep the arms
      straight through the board work, above all in the arm swing and in the
      throw. A tighter position in the air turns faster; keep the muscles firm
      all the way. Stronger legs help (start a dry-land weight programme). If
      the diver keeps balance and rhythm on the board, move the fulcrum back.
  - id: short_compensating
    text: >
      The diver is already correcting for an entry they can feel will be short,
      so the real error is in the board work. Analyse the dive again, looking
      at the approach, the hurdle and the take-off.
    show: [approach, hurdle, take_off]
  - id: short_spot
    text: >
      The diver needs a fixed point to sight on to start opening out. Calling
      the opening out from the side helps until the diver has the feel of it.
  - id: short_vertical_descent
    text: >
      Practise going in vertically (standing fall-ins). Arching back and
      pressing the arms ahead lines up the entry; a PIKE SAVE makes it look
      close to vertical.
    show: [pike_save]
  - id: short_jump_kickout
    text: >
      The KICKOUT may be too forceful, or the point of entry may need to be
      nearer the board.
