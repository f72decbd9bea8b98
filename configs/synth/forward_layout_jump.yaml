# A forward jump in the layout position (feet first) from the 1 m springboard, filmed from the
# side at 100 fps in 1280x720 (H.264). `divelab synth --config THIS --out DIR`
# writes video.mp4 with its ground truth (landmarks.csv in m and px,
# segments.csv, truth.json, calibration.yaml for `divelab calibrate`).
athlete:
  body_mass_kg: 70
  height_m: 1.75
motion:
  hurdle_s: 0.40
  touchdown_vy_m_per_s: -3.6
  flight_s: 1.3
  flight_position: layout       # hold | layout | pike | tuck
  position_reached_s: 0.18     # s after take-off
  kickout_s: 0                 # s after take-off the opening for the entry starts (0: never)
  entry: feet                  # head | feet
  takeoff_angular_momentum_kg_m2_per_s: 0    # a jump: no rotation
  takeoff_lean_deg: 12         # deg: the body leans out over the recoil
board:
  stiffness_n_per_m: 7000
  effective_mass_kg: 13.75
camera:
  sample_rate_hz: 100          # frames per second of the video
noise:
  landmark_sd_m: 0             # the picture carries the noise (scene.sensor_noise_sd)
scene:
  width: 1280
  height: 720
  focal_px: 1400               # px; 10 m away: 7.1 mm per pixel in the plane
  distance_m: 10
  aim_x_m: 0.0
  aim_y_m: 1.0
  tilt_deg: 0
  distortion: []               # OpenCV k1, k2, p1, p2[, k3]
  water_side: right
  codec: h264
  sensor_noise_sd: 2
  exposure_s: 0.002
  blur_samples: 2
  brightness: 1.0
  markers: true               # coloured joint markers (for the marker digitiser)
  figure: human                # human | capsule: the diver drawn as a person (a face, hands, feet,
                               #   a swimsuit) or as capsules; the same landmarks either way
  bystander: false
  occluder: false
  seed: 7
  tags:
    family: tag36h11
    pole_x_m: 1.8              # a pole beside the board, tags every 0.6 m
    ids: [0, 1, 2, 3, 4]
    heights_m: [-0.6, 0.0, 0.6, 1.2, 1.8]
    size_m: 0.2
    extra: [[5, 0.2, -3.6, 0.5], [6, 0.2, -3.6, 1.1]]   # [id, size_m, x_m, y_m] on the stand
    board_tag: true            # a tag on a plate under the tip tracks the board
    board_tag_id: 20
    board_tag_size_m: 0.16
