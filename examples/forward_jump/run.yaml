# effective configuration of this run
athlete:
  body_mass_kg: 70
  height_m: 1.75
  mass_fractions: [0.10000000000000001, 0.57799999999999996, 0.20000000000000001, 0.092999999999999999, 0.029000000000000001]
motion:
  hurdle_s: 0.40000000000000002
  touchdown_vy_m_per_s: -3.6000000000000001
  hurdle_vx_m_per_s: 0.29999999999999999
  flight_s: 0.45000000000000001
board:
  stiffness_n_per_m: 7000
  effective_mass_kg: 13.75
  track_tip: true
camera:
  sample_rate_hz: 100
  start_time_s: 0
  time_jitter_s: 0
noise:
  landmark_sd_m: 0.002
  board_sd_m: 0.001
  seed: 1
