# A forward two and a half somersaults in the pike position (105B) from the
# 1 m springboard, filmed from the side at 60 fps in 1280x720 (H.264), with
# two people who are not the diver: one standing on the deck beside the
# entry, and one walking across the deck after the entry. A markerless track
# must keep the diver through the turns and never take either for them.
# `divelab synth --config THIS --out DIR` writes video.mp4 with its ground
# truth (landmarks.csv in m and px, segments.csv, truth.json, calibration.yaml).
athlete:
  body_mass_kg: 70
  height_m: 1.75
motion:
  hurdle_s: 0.40
  touchdown_vy_m_per_s: -4.0
  flight_s: 1.7                # the video goes on 0.2 s after the entry
  flight_position: pike        # hold | layout | pike | tuck
  position_reached_s: 0.15     # s after take-off
  kickout_s: 1.05              # s after take-off the opening for the entry starts (0: never)
  entry: head                  # head | feet
  takeoff_angular_momentum_kg_m2_per_s: 80   # kg m^2/s: two and a half somersaults to the entry
  takeoff_lean_deg: 25         # deg: the body leans out over the recoil
board:
  stiffness_n_per_m: 7000
  effective_mass_kg: 13.75
camera:
  sample_rate_hz: 60           # frames per second of the video (a common camera)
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
  markers: false
  bystander: true             # walking across the deck after the entry
  bystander_from_s: 2.12       # s after the start: the diver is in the water by then
  deck_person: true            # standing still on the deck beside the entry
  deck_person_x_m: 1.3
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
