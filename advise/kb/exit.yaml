# Menu option 7: end the consultation, after confirming (1989 DCHECK.RLS).
# The confirmation is asked afresh each time the option is chosen.
module:
  id: exit
  title: End the consultation
  fault: exit
  menu_label: End the consultation.
  goals: [exit.ended]

questions:
  - id: confirm_exit
    text: You want to end this consultation now.
    control: true
    # Choosing the option is already a wish to stop; without an answer, stop.
    default: yes
    scope: visit

conclusions:
  - id: exit.back_to_menu
    text: Choose one of the six faults from the menu.
    action: choose_fault
  - id: exit.ended
    kind: hypothesis
    text: The consultation ended at your request.

rules:
  - id: E1
    label: not confirmed
    if: {not: confirm_exit}
    then: exit.back_to_menu

  - id: E2
    label: confirmed
    if: {not: exit.back_to_menu}
    then: exit.ended
