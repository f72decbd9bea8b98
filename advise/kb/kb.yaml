# The divelab coaching knowledge base: index.
#
# The knowledge (not the wording) comes from the 1989 springboard thesis,
# chapter 3 and appendices H, J and K. Files are read in this order; the order
# fixes the order in which rules are tried, so it is part of the knowledge.
files:
  - glossary.yaml
  - common.yaml
  - position.yaml
  - short.yaml
  - long.yaml
  - far.yaml
  - close.yaml
  - aesthetics.yaml
  - twist.yaml
  - exit.yaml

# The module a consultation starts with (it settles the dive position).
start: position

# The fault menu shown after the position is known and whenever the coach asks
# to look at another part of the dive. Each option is a module's `fault`.
menu:
  prompt: Which fault stands out most in this dive?
  options: [short, long, far, close, aesthetics, twist, exit]
