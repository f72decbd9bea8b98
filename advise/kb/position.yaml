# Dive position: which forward dives the analysis covers (1989 BASIC.RLS).
# The consultation starts here. Establishing the position opens the fault menu;
# a position the knowledge base does not cover ends the consultation.
module:
  id: position
  title: Dive position
  goals: [position.out_of_scope]

questions:
  - id: layout_position
    text: The dive is done in the LAYOUT position (straight body in the air).
    terms: [layout]
    measurable: hip and knee angles during flight, both near 180 degrees

  - id: pike_position
    text: The dive is done in the PIKE position (bent at the hips, legs straight).
    terms: [pike]
    measurable: hip angle well closed with knees straight during flight

  - id: open_pike
    text: The pike is an OPEN PIKE, arms straight out to the sides.
    terms: [open_pike]

  - id: closed_pike
    text: The pike is a CLOSED PIKE, hands holding the backs of the legs.
    terms: [closed_pike]

  - id: semi_closed_pike
    text: The pike is a SEMI-CLOSED PIKE, straight arms reaching for the toes.
    terms: [semi_closed_pike]

  - id: tuck_position
    text: The dive is done in the TUCK position (knees pulled to the chest).
    terms: [tuck]
    measurable: hip and knee angles both well closed during flight

conclusions:
  - id: position.forward_layout
    text: The analysis focuses on forward jumps and dives in the LAYOUT position.
    action: choose_fault
  - id: position.forward_pike
    text: The analysis focuses on forward jumps and dives in the PIKE position.
    action: choose_fault
  - id: position.forward_tuck
    text: The analysis focuses on forward jumps and dives in the TUCK position.
    action: choose_fault
  - id: position.out_of_scope
    kind: hypothesis
    text: >
      This knowledge base covers forward jumps and dives in the layout, pike and
      tuck positions only; this performance is outside it.

rules:
  - id: B1
    label: layout
    if: layout_position
    then: position.forward_layout
    # A dive has one position: settling it answers the other two.
    also_false: [pike_position, tuck_position]

  - id: B2
    label: pike
    # 1989: IF pike ANDIF open ORIF closed ORIF semi-closed. Read as pike AND
    # (any of the three forms): the forms only make sense for a pike.
    if: {all: [pike_position, {any: [open_pike, closed_pike, semi_closed_pike]}]}
    then: position.forward_pike
    also_false: [tuck_position]

  - id: B3
    label: tuck
    if: tuck_position
    then: position.forward_tuck

  - id: B4
    label: outside the knowledge base
    if:
      all:
        - {not: position.forward_layout}
        - {not: position.forward_pike}
        - {not: position.forward_tuck}
    then: position.out_of_scope
