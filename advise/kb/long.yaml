# Fault 2: the entry is LONG of vertical (1989 LONG.RLS, rules L1-L13).
#
# The 1989 listing jumps from L1 to L5: L11 and L13 use "too much forward
# lean" and "improve the hurdle height", which no listed rule concludes. Rules
# L2-L4 are added here from the advice written for them (L2a, L3a, L1a) and
# are marked `added:`.
module:
  id: long
  title: Entry long of vertical
  fault: long
  menu_label: The entry is LONG of vertical.
  goals: [long.control_angular_momentum]

questions:
  - id: takeoff_lean_forward
    text: At TAKE-OFF the body leans forward more than about 10 degrees from vertical.
    terms: [take_off]
    measurable: angle of the line from the toes to the centre of mass at take-off
  - id: head_buried_in_kickout
    text: The head stays tucked down during the KICKOUT.
    terms: [extension]
  - id: aerial_before_reach
    text: The diver goes into the TUCK or PIKE before the arms have reached the REACH position.
    terms: [tuck, pike, reach]
  - id: pike_early
    text: >
      The diver goes into the PIKE too early (for dives of fewer than two
      somersaults the diver should leave the board in the REACH position).
    terms: [pike, reach]
  - id: over_rotates
    text: The diver turns further than the dive calls for.
  - id: extended_before_entry
    text: Ankles, knees and hips are fully straight before entry.
  - id: arms_forward_after_kickout
    text: >
      After the KICKOUT the arms point out in front of the diver instead of
      straight up in line with the body.
    terms: [extension]
    note: L7.i and L7.iii asked this twice in different words; one fact serves both.
  - id: legs_bend_at_entry
    text: The legs bend at entry.
  - id: head_tucked_at_entry
    text: The diver tucks the head in at entry.
  - id: kickout_late
    text: The KICKOUT is late; the diver is already past vertical before opening out.
    terms: [extension]
  - id: arms_narrow_return
    text: The arms come forward to the STRETCH position on a narrow path.
    terms: [stretch]
  - id: kickout_overextends
    text: >
      The diver over-stretches in the KICKOUT, so the legs swing past and
      bend.
    terms: [extension]
  - id: lower_back_arches_after_kickout
    text: The lower back arches after the KICKOUT.
    terms: [extension]
  - id: entry_shoulders_not_extended
    text: The shoulders are not stretched up during the entry.
  - id: hands_reach_back_at_entry
    text: At entry the hands reach down and back toward the board (a PIKE SAVE started too early).
    terms: [pike_save]
  - id: lower_back_arches_near_entry
    text: The diver arches the lower back close to the entry.
  - id: entry_too_close
    text: The entry is too near the board tip.
    measurable: horizontal distance of the entry from the board tip
  - id: head_forward_after_kickout
    text: The head is forward after the KICKOUT.
    terms: [extension]
  - id: head_thrown_down_in_extension
    text: In the EXTENSION the diver throws the head down toward the water.
    terms: [extension]
  - id: jump_arms_to_posture_in_front
    text: >
      For the entry the arms come down to DIVING POSTURE in front of the body,
      instead of out to the sides to LAYOUT and then down to DIVING ATTENTION.
    terms: [diving_posture, layout]
  - id: jump_arms_ahead_at_entry
    text: The arms stay ahead of vertical during the entry.
  - id: no_flat_feet
    text: The diver does not take the FLAT FEET position on going into the water.
    terms: [flat_feet]
  - id: more_after_long
    text: You want to look at another part of this dive.
    control: true

conclusions:
  - id: long.pike_poorly_attained
    text: The diver goes into the aerial position badly.
  - id: long.forward_lean
    text: The diver leans too far forward.
  - id: long.hurdle_height
    text: The diver needs a higher HURDLE.
  - id: long.reduce_angular_momentum
    text: >
      A better entry into the aerial position will reduce the diver's angular
      momentum.
  - id: long.enter_later
    text: The diver should go into the aerial position later, or open out sooner, or both.
  - id: long.anticipates_long
    text: The diver already expects the entry to be long and is saving it.
  - id: long.extension_needs_work
    text: The opening out of the dive needs work.
  - id: long.entry_needs_work
    text: The entry needs work.
  - id: long.mechanics
    text: The mechanics of the dive need work.
  - id: long.other_factor
    text: >
      Something else may be making the entry long; try fault 4, the entry
      CLOSE to the board.
    suggests: close
  - id: long.choose_another
    text: Choose another fault from the menu.
    action: choose_fault
  - id: long.control_angular_momentum
    kind: hypothesis
    text: The diver needs to control how much angular momentum is built up.
    advice: [long_rotation_control]

rules:
  - id: L1
    label: take-off extension
    if:
      any:
        - {not: takeoff_full_extension}
        - max_depression_forward_lean
    then: long.pike_poorly_attained
    advice: [long_anticipation]
    added: >
      Advice attached here: the 1989 text EXTENSION_L describes exactly this
      rule's condition but was attached to none.

  - id: L2
    label: forward lean on the board
    if: {any: [max_depression_forward_lean, presses_with_upper_body]}
    then: long.forward_lean
    advice: [long_reduce_lean]
    added: Rule added (missing from the listing) from the advice L2a.

  - id: L3
    label: forward lean at take-off
    if: takeoff_lean_forward
    then: long.forward_lean
    advice: [long_step_into_hurdle, long_also_far]
    added: Rule added (missing from the listing) from the advice L1a and L3a.

  - id: L4
    label: hurdle height
    note: >
      Only the height: a short hurdle carries the diver less far out, which
      makes an entry long of vertical less likely, not more (the thesis advises
      against shortening it), so hurdle_shortened is not a cause here.
    if: {not: hurdle_height_usual}
    then: long.hurdle_height
    advice: [long_hurdle_height]
    show: [hurdle]
    added: Rule and advice added; L11 and L13 use the conclusion but no listed rule made it.

  - id: L5
    label: going into the aerial position
    if:
      any:
        - head_buried_in_kickout
        - aerial_before_reach
        - pike_early
        - long.pike_poorly_attained
    then: long.reduce_angular_momentum
    advice: [long_rotation_control]

  - id: L6
    label: over-rotation
    if: over_rotates
    then: long.enter_later
    advice: [long_rotation_control]

  - id: L7.i
    label: dive extension and entry, saves
    note: Read as dive AND (any of the saving actions), as S9.i.
    if:
      all:
        - is_dive
        - any:
            - pike_save_used
            - {not: extended_before_entry}
            - arms_forward_after_kickout
            - legs_bend_at_entry
            - head_tucked_at_entry
    then: long.anticipates_long
    advice: [long_compensating]
    show: [approach, hurdle, take_off]

  - id: L7.ii
    label: dive extension
    if:
      all:
        - is_dive
        - any:
            - kickout_late
            - arms_narrow_return
            - kickout_overextends
            - lower_back_arches_after_kickout
            - {not: extended_after_kickout}
            - cannot_spot_water
    then: long.extension_needs_work
    advice: [extension_practice, long_controlled_kickout]

  - id: L7.iii
    label: dive entry
    note: >
      1989: IF dive ORIFNOT ... Read as dive AND (any entry fault), as L7.i;
      taken literally every dive would conclude it.
    if:
      all:
        - is_dive
        - any:
            - {not: extended_before_entry}
            - entry_shoulders_not_extended
            - arms_forward_after_kickout
            - hands_reach_back_at_entry
            - lower_back_arches_near_entry
            - entry_too_close
    then: long.entry_needs_work
    show: [stretch, pike_save]

  - id: L8.i
    label: jump extension and entry, saves
    if:
      all:
        - {not: is_dive}
        - any:
            - head_back_after_kickout
            - arches_before_entry
            - {not: extended_after_kickout}
    then: long.anticipates_long
    advice: [long_compensating]
    show: [approach, hurdle, take_off]

  - id: L8.ii
    label: jump extension
    if:
      all:
        - {not: is_dive}
        - any:
            - head_forward_after_kickout
            - kickout_late
            - head_thrown_down_in_extension
            - {not: extended_after_kickout}
            - cannot_spot_water
    then: long.extension_needs_work
    advice: [extension_practice, long_controlled_kickout]

  - id: L8.iii
    label: jump entry
    note: 1989 IFNOT dive ORIF ...; read as jump AND (any entry fault), as L7.iii.
    if:
      all:
        - {not: is_dive}
        - any:
            - jump_arms_to_posture_in_front
            - {not: extended_before_entry}
            - jump_arms_ahead_at_entry
            - no_flat_feet
    then: long.entry_needs_work
    show: [jump_entry]

  - id: L9
    label: extension and entry
    if:
      any:
        - long.anticipates_long
        - long.extension_needs_work
        - long.entry_needs_work
    then: long.mechanics

  - id: L11
    label: none of the causes
    if:
      all:
        - {not: long.forward_lean}
        - {not: long.hurdle_height}
        - {not: long.reduce_angular_momentum}
        - {not: long.extension_needs_work}
        - {not: long.enter_later}
        - {not: long.mechanics}
    then: long.other_factor
    advice: [long_rotation_control]

  - id: L12
    label: look at another fault
    if: more_after_long
    then: long.choose_another

  - id: L13
    label: control the angular momentum
    if:
      all:
        - any:
            - long.forward_lean
            - long.hurdle_height
            - long.reduce_angular_momentum
            - long.extension_needs_work
            - long.enter_later
            - long.mechanics
            - long.other_factor
        - {not: long.choose_another}
    then: long.control_angular_momentum

advice:
  - id: long_anticipation
    text: >
      The diver is thinking ahead to the somersault and leaves the board before
      being fully stretched. Go back through the progressions of the dive, or
      do an easier one to build confidence; isometric holds of the take-off
      position help where they can be done.
  - id: long_reduce_lean
    text: >
      Less forward lean during the board contact gives more height. Have the
      diver think about straightening the legs completely in the hurdle and in
      the REACH.
    show: [reach]
  - id: long_step_into_hurdle
    text: >
      The diver is thinking ahead to the somersault and does not stretch fully
      before leaving the board. A longer step into the hurdle reduces the
      forward lean at take-off. Meanwhile a PIKE SAVE makes a head-first entry
      look vertical; in a jump, arching does the same.
    show: [pike_save]
  - id: long_also_far
    text: Expect this diver to enter FAR from the board as well.
  - id: long_hurdle_height
    text: >
      A higher hurdle gives the board more to work with and lets the diver
      stand taller at take-off instead of leaning into the dive. Drive the
      PRESS LEG straight and lift the HURDLE KNEE and arms together.
  - id: long_rotation_control
    text: >
      Less forward lean at take-off builds less angular momentum; aim for the
      greatest height instead, fully stretched before leaving the board. Going
      into the aerial position later, or opening out sooner, also slows the
      rotation (opening the position itself to slow down is not the answer).
      Keep the muscles firm, and open the arms out to the sides when going
      into and out of the aerial position.
  - id: long_compensating
    text: >
      The diver is already correcting for an entry they can feel will be long,
      so the real error is in the board work. Analyse the dive again, looking
      at the approach, the hurdle and the take-off.
    show: [approach, hurdle, take_off]
  - id: long_controlled_kickout
    text: >
      Keep the KICKOUT controlled: over-reaching arches the back. To stop going
      over, start the kickout sooner and slow it down; the arms may need to go
      ahead of the body and up to the STRETCH position.
