# Duraflex Model A springboard, the board of the thesis (its Table 2-2, appendix E).
# Positions along the board are measured from the FREE END (the tip), in metres.
# The fulcrum setting is given as the fulcrum's distance from the free end; the thesis's
# three settings are ahead = 2.59 m, centered = 2.88 m, back = 3.17 m (a 0.58 m range).
name: Duraflex Model A
length_m: 4.88             # free end to hinge
width_m: 0.50
nominal_mass_kg: 61        # the makers' figure; the tabulated sections integrate to ~95.6 kg
fulcrum_settings_m: {ahead: 2.59, centered: 2.88, back: 3.17}

# Finite-element geometry: 13 elements from the free end (thesis Table 2-2).
beam:
  youngs_modulus_pa: 69.0e9   # aluminium alloy 6070-T6
  density_kg_per_m3: 2710
  # x_start_m, x_end_m, second moment of area (m^4), cross-section area (m^2)
  elements:
    - [0.00, 0.20, 41.12e-8, 53.97e-4]
    - [0.20, 0.40, 42.67e-8, 56.02e-4]
    - [0.40, 0.60, 45.16e-8, 58.07e-4]
    - [0.60, 0.80, 48.78e-8, 60.12e-4]
    - [0.80, 1.00, 53.17e-8, 62.18e-4]
    - [1.00, 1.38, 63.49e-8, 65.15e-4]
    - [1.38, 1.88, 85.21e-8, 69.67e-4]
    - [1.88, 2.38, 121.50e-8, 74.80e-4]
    - [2.38, 2.88, 162.63e-8, 79.08e-4]
    - [2.88, 3.38, 162.63e-8, 79.08e-4]
    - [3.38, 3.88, 162.63e-8, 79.08e-4]
    - [3.88, 4.38, 162.63e-8, 79.08e-4]
    - [4.38, 4.88, 162.63e-8, 79.08e-4]

# Measurements (thesis appendix E). A user describes their own board the same way:
# load-deflection tests give the stiffness by regression; free-vibration tests (period and
# the slope of log peak amplitude against time) give the effective mass and damping.
measurements:
  static:   # load (N) against deflection (m) at the load point, per fulcrum and position
    - {fulcrum_m: 2.59, x_m: 0.2, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.022, 0.047, 0.068, 0.090]}
    - {fulcrum_m: 2.59, x_m: 0.4, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.019, 0.039, 0.056, 0.073]}
    - {fulcrum_m: 2.59, x_m: 0.6, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.015, 0.029, 0.043, 0.056]}
    - {fulcrum_m: 2.59, x_m: 0.8, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.013, 0.024, 0.034, 0.043]}
    - {fulcrum_m: 2.88, x_m: 0.2, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.023, 0.049, 0.075, 0.101]}
    - {fulcrum_m: 2.88, x_m: 0.4, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.021, 0.039, 0.061, 0.083]}
    - {fulcrum_m: 2.88, x_m: 0.6, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.017, 0.033, 0.049, 0.066]}
    - {fulcrum_m: 2.88, x_m: 0.8, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.013, 0.024, 0.037, 0.051]}
    - {fulcrum_m: 3.17, x_m: 0.2, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.033, 0.063, 0.094, 0.125]}
    - {fulcrum_m: 3.17, x_m: 0.4, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.025, 0.050, 0.067, 0.102]}
    - {fulcrum_m: 3.17, x_m: 0.6, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.022, 0.043, 0.063, 0.083]}
    - {fulcrum_m: 3.17, x_m: 0.8, loads_n: [0, 200, 400, 600, 800], deflections_m: [0, 0.014, 0.031, 0.046, 0.063]}
  vibration:  # released from a deflected position: period (s), log-amplitude decay slope (1/s),
              # and the dynamic stiffness of that test (N/m), thesis Table E-2
    - {fulcrum_m: 2.59, x_m: 0.2, period_s: 0.20, decay_slope_per_s: -0.154, stiffness_n_per_m: 8975}
    - {fulcrum_m: 2.88, x_m: 0.2, period_s: 0.21, decay_slope_per_s: -0.108, stiffness_n_per_m: 7850}
    - {fulcrum_m: 3.17, x_m: 0.2, period_s: 0.24, decay_slope_per_s: -0.105, stiffness_n_per_m: 6425}
    - {fulcrum_m: 2.59, x_m: 0.4, period_s: 0.20, decay_slope_per_s: -0.158, stiffness_n_per_m: 10950}
    - {fulcrum_m: 2.88, x_m: 0.4, period_s: 0.22, decay_slope_per_s: -0.134, stiffness_n_per_m: 9550}
    - {fulcrum_m: 3.17, x_m: 0.4, period_s: 0.24, decay_slope_per_s: -0.096, stiffness_n_per_m: 8000}
    - {fulcrum_m: 2.59, x_m: 0.6, period_s: 0.20, decay_slope_per_s: -0.228, stiffness_n_per_m: 14750}
    - {fulcrum_m: 2.88, x_m: 0.6, period_s: 0.22, decay_slope_per_s: -0.109, stiffness_n_per_m: 12150}
    - {fulcrum_m: 3.17, x_m: 0.6, period_s: 0.25, decay_slope_per_s: -0.075, stiffness_n_per_m: 9800}
    - {fulcrum_m: 2.59, x_m: 0.8, period_s: 0.20, decay_slope_per_s: -0.176, stiffness_n_per_m: 18975}
    - {fulcrum_m: 2.88, x_m: 0.8, period_s: 0.22, decay_slope_per_s: -0.133, stiffness_n_per_m: 15700}
    - {fulcrum_m: 3.17, x_m: 0.8, period_s: 0.25, decay_slope_per_s: -0.104, stiffness_n_per_m: 12525}
