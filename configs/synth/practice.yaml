# A practice filmed by one camera on a tripod for three minutes at 60 fps:
# five dives (each read from its own synth config: its motion, athlete and
# board) with idle time between them, a diver who walks out to the tip and
# back without diving (a balk), divers climbing out of the water, and people
# walking along the deck. `divelab synth --config THIS --out DIR` writes
# recording.mp4 and truth.json (each event's times on the recording's clock);
# `divelab practice DIR/recording.mp4 --config DIR/calibration.yaml --out S`
# finds the dives in it and analyses each.
practice:
  duration_s: 180
  rate_hz: 60
  dives:
    - {config: forward_dive_pike.yaml, start_s: 12}
    - {config: back_dive_pike.yaml, start_s: 42}
    - {config: forward_dive_tuck.yaml, start_s: 92}
    - {config: forward_1_5_tuck.yaml, start_s: 122}
    - {config: forward_layout_jump.yaml, start_s: 155}
  balks:
    - {start_s: 60, stand_s: 3}
  climb_outs:
    - {start_s: 19}
    - {start_s: 49}
    - {start_s: 128, x_m: 3.0}
  walks:
    - {start_s: 3}
    - {start_s: 76, from_x_m: -4.8, speed_m_per_s: 1.2}
    - {start_s: 140}
scene:
  width: 1280
  height: 720
  focal_px: 1400               # px; 10 m away: 7.1 mm per pixel in the plane
  distance_m: 10
  aim_x_m: 0.0
  aim_y_m: 1.0
  tilt_deg: 0
  distortion: []
  water_side: right
  codec: h264
  sensor_noise_sd: 2
  exposure_s: 0.002
  blur_samples: 2
  brightness: 1.0
  markers: false
  figure: human
  bystander: false
  occluder: false
  seed: 7
  tags:
    family: tag36h11
    pole_x_m: 1.8
    ids: [0, 1, 2, 3, 4]
    heights_m: [-0.6, 0.0, 0.6, 1.2, 1.8]
    size_m: 0.2
    extra: [[5, 0.2, -3.6, 0.5], [6, 0.2, -3.6, 1.1]]
    board_tag: true
    board_tag_id: 20
    board_tag_size_m: 0.16
