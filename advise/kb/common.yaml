# Advice used by more than one module.
advice:
  - id: approach_consistency
    text: >
      Work on a repeatable approach. The diver may have to move the starting
      mark for the board work; a counted rhythm from the first step to the
      hurdle helps. Every attempt should start from the same spot, on the same
      foot, with the same number of steps.
    show: [approach]

  - id: extension_practice
    text: >
      Practise opening out with the muscles held firm, on dry land first and
      then into the pool. For dives: stand on the board in the position used
      in the air, roll forward, and open out to the STRETCH position.
    show: [stretch]
