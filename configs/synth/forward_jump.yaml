# A forward jump on a 1 m springboard, the demo example (examples/forward_jump/).
# Made with: divelab synth --config configs/synth/forward_jump.yaml --out examples/forward_jump
athlete:
  body_mass_kg: 70         # kg
  height_m: 1.75           # m: segment lengths are fractions of height
  mass_fractions: [0.100, 0.578, 0.200, 0.093, 0.029]  # arms, head_and_torso, upper_legs,
                           #   lower_legs, feet: the true masses (Dempster's here)
  proportions: {legs: 1.0, trunk: 1.0, arms: 1.0}  # 0.8..1.2: those lengths times these at the
                           #   same height (1: the average body's)
motion:
  hurdle_s: 0.40           # s of hurdle flight recorded before touchdown
  touchdown_vy_m_per_s: -3.6  # m/s: CG vertical velocity at touchdown (< 0)
  hurdle_vx_m_per_s: 0.3   # m/s: horizontal CG velocity in the hurdle
  flight_s: 0.45           # s of flight recorded after take-off
board:
  stiffness_n_per_m: 7000  # N/m: the thesis's estimate for its forward layout jump (app. C.2)
  effective_mass_kg: 13.75 # kg
  track_tip: true          # write the board tip column board_tip_y_m
camera:
  sample_rate_hz: 100      # Hz (the thesis filmed at 100-102 fps)
  start_time_s: 0          # s: time of the first frame
  time_jitter_s: 0         # s: random jitter of the sample times (< 0.4 / rate)
noise:
  landmark_sd_m: 0.002     # m: Gaussian digitising noise on every landmark coordinate
  board_sd_m: 0.001        # m: noise on the board tip
  seed: 1                  # random seed: the same seed gives the same file
