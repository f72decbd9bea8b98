# Stiffness sweep: the bundled example jump on boards from 5000 to 11000 N/m
# (the effective mass of the centered Duraflex at 0.2 m), with the timing
# optimised for each (Jacobi, Gauss-Seidel and refinement; no full grid).
experiment:
  name: stiffness sweep
  landmarks: ../../examples/forward_jump/landmarks.csv
  sweep:
    key: board.stiffness_n_per_m
    values: [5000, 6500, 8000, 9500, 11000]
  optimise: true
board:
  model: table
  fulcrum: centered
  contact_m: 0.2
optimise:
  shift_range_s: 0.05
  search: coordinate
