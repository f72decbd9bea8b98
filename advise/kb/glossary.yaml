# Springboard diving terms used by the knowledge base.
#
# Every term the 1989 dictionary (thesis appendix H, DICTION.KES) defines is
# here, re-written for this project. Questions and advice write a glossary term
# in UPPER CASE; `divelab kb lint` checks that every such term is defined, and
# the `d` (definitions) command at a question looks them up.
#
#   id            key used by questions (`terms:`), rules and advice (`show:`)
#   term          the term as it appears in UPPER CASE in the texts
#   aliases       other spellings that find the same entry
#   text          the definition
#   illustration  id of the ideal-position drawing (drawn by the report stage)
#   see           related entries
terms:
  - id: aesthetics
    term: AESTHETICS
    text: >
      How the dive looks: the diver's form and control from the first step to
      the entry. Judges reward straight lines, firm muscles and clean body
      positions; slack muscles or positions only partly reached spoil it. Of
      all the faults this is the most a matter of the eye of the beholder.

  - id: approach
    term: APPROACH
    text: >
      The walk of three or four steps that starts every forward dive. It is
      unhurried and even, the body held in good DIVING POSTURE, each stride the
      length of an ordinary walking step. The arms hang straight and swing a
      hand's width (15-20 cm) clear of the body. The last step lands on the
      PRESS LEG, from which the HURDLE is taken.
    illustration: ideal_approach
    see: [diving_posture, press_leg, hurdle]

  - id: arm_swing
    term: ARM SWING
    aliases: [ARM PRESS, ARM LIFT]
    text: >
      The circle of both arms, elbows locked, that finishes the HURDLE and
      drives the take-off. From slightly behind the body the arms sweep down
      toward the knees while the knees bend (the arm press), then rise in front
      of the body, shoulder-width apart with the palms facing, while knees and
      ankles straighten into the REACH or HURDLE position (the arm lift). The
      movement is one continuous circle; the arms speed up only on the way up.
    illustration: ideal_arm_swing
    see: [hurdle, reach]

  - id: close
    term: CLOSE
    text: >
      An entry is close when the hands or feet go in within about 25 cm of the
      end of the board, or when the diver touches the board in the air. It
      comes from too little horizontal momentum off the board, most often
      because the diver leans back at TAKE-OFF. (The 1989 module heading says
      18 inches; its own definition says 10 inches, 25 cm, which is used here.)
    see: [take_off, far]

  - id: dive
    term: DIVE
    text: >
      A performance that enters the water head first. (Compare JUMP.)
    see: [jump]

  - id: diving_posture
    term: DIVING POSTURE
    aliases: [DIVING ATTENTION]
    text: >
      Standing tall with firm muscles throughout: heels, insteps, shins, knees
      and thighs together, legs straight and locked, buttocks squeezed, stomach
      drawn in toward the spine. The arms hang at the sides in line with the
      body, hands straight with the wrists and forearms, fingers together with
      the thumbs tucked in a little. Shoulders are level with the deck and in
      line with the front of the body; head and neck upright, the eyes looking
      down at about 45 degrees to the board.
    see: [approach, jump_entry]

  - id: stretch
    term: STRETCH
    aliases: [DIVE ENTRY, STRETCH POSITION]
    text: >
      The entry position for every head-first entry. The body is long and firm;
      the arms are straight above the head, squeezed against the ears, hands
      gripped as in a FLAT HAND ENTRY, and the eyes on the hands. The body goes
      in just short of vertical.
    illustration: ideal_stretch
    see: [flat_hand_entry, reach]

  - id: extension
    term: EXTENSION
    aliases: [KICKOUT, KICK-OUT, KICKOUT/EXTENSION, EXTENSION/KICKOUT]
    text: >
      Opening out of the TUCK or PIKE after the somersault, to get ready for
      the entry. Both sides of the body must move together, evenly.
    see: [tuck, pike, stretch]

  - id: far
    term: FAR
    text: >
      An entry is far when it goes in more than about 75 cm out from the end
      of the board. It comes from too much horizontal momentum, usually
      because the body leans more than 5 to 10 degrees forward of vertical at
      TAKE-OFF.
    see: [take_off, close]

  - id: flat_feet
    term: FLAT FEET
    aliases: [FLAT FOOT]
    text: >
      For a JUMP: once the feet are in the water, the straight legs are
      squeezed together and the feet flexed up as in standing. The position is
      steady and keeps the entry vertical.
    see: [jump_entry]

  - id: flat_hand_entry
    term: FLAT HAND ENTRY
    text: >
      The grip for head-first entries: palms turned up and away from the diver,
      thumbs hooked together, the fingers of the gripping hand wrapped over the
      middle of the other hand; arms straight and elbows locked.
    see: [stretch, rip_entry]

  - id: jump
    term: JUMP
    text: >
      A performance that enters the water feet first. (Compare DIVE.)
    see: [dive, jump_entry]

  - id: jump_entry
    term: JUMP ENTRY
    text: >
      The entry position for jumps is DIVING POSTURE with the toes pointed;
      once the feet are in the water the diver changes to FLAT FEET and holds
      it. To get there the diver first opens out to a LAYOUT position.
    see: [diving_posture, flat_feet, layout]

  - id: hurdle
    term: HURDLE
    text: >
      The one-footed jump to the end of the board after the APPROACH steps.
      As the PRESS LEG straightens, the HURDLE KNEE and both arms rise
      together, and the body stretches tall. The diver lands on both feet and
      makes a last ARM SWING before leaving the board. The eyes stay on the end
      of the board without the head and shoulders dropping forward. The hurdle
      covers less ground than a normal walking step.
    illustration: ideal_hurdle
    see: [approach, press_leg, hurdle_knee, arm_swing]

  - id: hurdle_knee
    term: HURDLE KNEE
    aliases: [HURDLE LEG]
    text: >
      The leg lifted in the HURDLE (the other one, the PRESS LEG, does the
      jumping). The thigh comes up to horizontal, at hip height, at a right
      angle to the body; the lower leg may fold in so the knee angle is between
      45 and 90 degrees; the toes are pointed.
    see: [press_leg, hurdle]

  - id: press_leg
    term: PRESS LEG
    text: >
      The take-off leg of the HURDLE: the diver steps onto it at the end of the
      APPROACH and drives it straight to jump. Right-handed divers usually press
      off the left leg.
    see: [hurdle_knee, hurdle]

  - id: layout
    term: LAYOUT
    text: >
      The straight position. From DIVING POSTURE the arms are lifted out to the
      sides to shoulder height, level with the board, elbows, wrists, hands and
      fingers in one straight line.
    illustration: ideal_layout
    see: [diving_posture]

  - id: long
    term: LONG
    text: >
      An entry is long when the diver goes past the intended angle: the body is
      over vertical, rotated too far forward, because of too much rotation in
      the air. Twenty degrees off vertical typically costs three to four points
      of a judge's score.
    see: [short]

  - id: pike
    term: PIKE
    text: >
      Bent at the hips with straight legs and pointed toes; the arms reach
      toward the legs in front of the body as the legs come up. There are three
      accepted arm positions: OPEN PIKE, CLOSED PIKE and SEMI-CLOSED PIKE.
    illustration: ideal_pike
    see: [open_pike, closed_pike, semi_closed_pike]

  - id: open_pike
    term: OPEN PIKE
    text: >
      A PIKE with the arms held straight out to the sides, as in the LAYOUT;
      legs straight, toes pointed.
    illustration: ideal_open_pike
    see: [pike, layout]

  - id: closed_pike
    term: CLOSED PIKE
    text: >
      A PIKE with the hands holding the backs of the legs near the knees and
      the elbows in close, the arms pulling the chest down onto the straight
      legs.
    illustration: ideal_closed_pike
    see: [pike]

  - id: semi_closed_pike
    term: SEMI-CLOSED PIKE
    text: >
      A PIKE with straight arms reaching toward the pointed toes.
    illustration: ideal_semi_closed_pike
    see: [pike]

  - id: pike_save
    term: PIKE SAVE
    text: >
      A correction under water that makes an entry look vertical: once the
      diver is in to about the waist, they bend at the hips and roll forward,
      which brings the legs in line with the hole made by the hands.
    see: [stretch]

  - id: reach
    term: REACH
    text: >
      The fully stretched position the diver should reach before leaving the
      board or throwing into the dive: arms straight above the head with the
      elbows locked; hips, knees and ankles straight; a slight forward lean.
      Done right on land, the diver can hold it three to five seconds before
      toppling forward.
    illustration: ideal_reach
    see: [take_off, arm_swing]

  - id: rip_entry
    term: RIP ENTRY
    text: >
      An entry with almost no splash. The diver keeps the whole body firm, and
      once the hands hit the water pulls the arms evenly out and down to the
      sides.
    see: [flat_hand_entry, stretch]

  - id: short
    term: SHORT
    text: >
      An entry is short when the body has not yet reached vertical as it goes
      in, because the dive rotated too little. As with LONG, twenty degrees off
      vertical typically costs three to four points.
    see: [long]

  - id: take_off
    term: TAKE-OFF
    aliases: [TAKEOFF, TAKE OFF]
    text: >
      The moment the feet leave the board (the DEPARTURE). Just before it the
      diver should be in the REACH position: fully stretched, arms above the
      head, hips, knees and ankles straight, leaning slightly forward.
    illustration: ideal_reach
    see: [reach, departure]

  # The phases of a dive on the springboard (thesis appendix A), in order.
  - id: board_contact
    term: BOARD CONTACT
    aliases: [TOUCHDOWN, BOARD CONTACT PHASE]
    text: >
      The landing of both feet on the board at the end of the HURDLE, near the
      FREE END OF THE BOARD, and the time from then until the feet leave it:
      first the BOARD DEPRESSION, then the RECOIL, ending at the DEPARTURE. In
      a standing take-off (back and inward dives) the feet never leave the
      board before it: the contact is the final press.
    see: [hurdle, board_depression, recoil, departure]

  - id: board_depression
    term: BOARD DEPRESSION
    aliases: [DEPRESSION]
    text: >
      The part of the BOARD CONTACT in which the board bends down under the
      diver, from the landing to the MAXIMUM DEFLECTION. The diver flexes and
      swings the arms down to load the board as much as possible.
    see: [board_contact, maximum_deflection]

  - id: maximum_deflection
    term: MAXIMUM DEFLECTION
    aliases: [MAXIMUM BOARD DEFLECTION, MAXIMUM DEPRESSION]
    text: >
      The lowest point the end of the board reaches under the diver, where the
      BOARD DEPRESSION turns into the RECOIL.
    see: [board_depression, recoil]

  - id: recoil
    term: RECOIL
    text: >
      The part of the BOARD CONTACT in which the board springs back up from its
      MAXIMUM DEFLECTION, throwing the diver upward, until the DEPARTURE. The
      legs and arms extend into the REACH position as it happens.
    see: [maximum_deflection, departure, reach]

  - id: departure
    term: DEPARTURE
    aliases: [BOARD DEPARTURE, SEPARATION]
    text: >
      The moment the diver leaves the board: the end of the BOARD CONTACT and
      the start of the FLIGHT. The same moment as the TAKE-OFF.
    see: [take_off, flight]

  - id: flight
    term: FLIGHT
    aliases: [FLIGHT PHASE, AERIAL PHASE]
    text: >
      The time in the air from the DEPARTURE to the ENTRY, in which the diver
      turns the somersaults and twists of the dive. Its height and its rotation
      are fixed at the DEPARTURE.
    see: [departure, entry]

  - id: entry
    term: ENTRY
    aliases: [WATER ENTRY]
    text: >
      The end of the dive: from the first touch of the water until the diver is
      under. The body should be close to vertical and straight; head first with
      the arms stretched beyond the head and the hands locked flat, feet first
      in DIVING POSTURE. It follows the FLIGHT.
    see: [flight, flat_hand_entry, diving_posture]

  - id: free_end
    term: FREE END OF THE BOARD
    aliases: [FREE END, BOARD TIP, TIP]
    text: >
      The end of the springboard that hangs out over the water beyond its
      supports; divelab measures distances from this end at rest.
    see: [board_contact]

  - id: tuck
    term: TUCK
    text: >
      The knees are pulled into the chest while the hands take hold of the
      shins, right hand on the right leg and left on the left. Elbows stay in
      at the sides, toes pointed, heels pulled toward the buttocks, and the
      head in line with the body.
    illustration: ideal_tuck
    see: [pike, layout]

  - id: twist
    term: TWIST
    aliases: [TWISTS]
    text: >
      A twist at entry: the shoulders are not square to the end of the board as
      the diver goes in, so the entry corkscrews. It is most common in twisting
      dives; a twist of more than an eighth of a turn at entry makes the dive a
      failed dive.
