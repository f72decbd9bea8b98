# Analysis settings for the bundled example dive (examples/forward_jump/).
athlete:
  body_mass_kg: 70     # kg: the synthetic diver's mass
  sex: male
smoothing:
  method: spline
  spline:
    criterion: gcv
