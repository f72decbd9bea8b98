# A dry-land session filmed by one camera on a tripod for a minute at 60 fps
# (dive.surface: floor): three jumps from the floor (each read from its own
# synth config), each jumper walking onto the mark, standing, jumping,
# landing, straightening up and walking on out of the picture; someone who
# walks onto the mark, stands and walks on without jumping (a balk); people
# walking along the floor in the plane of the jumps. Steps and walking put
# no foot above the floor the way a flight does. `divelab synth --config
# THIS --out DIR` writes recording.mp4 and truth.json (each jump's take-off
# and landing on the recording's clock); `divelab practice DIR/recording.mp4
# --config DIR/calibration.yaml --set dive.surface=floor --out S` finds the
# jumps and analyses each.
dive:
  surface: floor               # springboard | floor
practice:
  duration_s: 60
  rate_hz: 60
  dives:                       # stand_s: s standing on the mark before the dip;
                               # landing_s: s in the landing's catch before straightening up
    - {config: floor_countermovement_jump.yaml, start_s: 8, stand_s: 1.5, landing_s: 1.2}
    - {config: floor_squat_jump.yaml, start_s: 22, stand_s: 1.5, landing_s: 1.2}
    - {config: floor_countermovement_jump.yaml, start_s: 45, stand_s: 1.5, landing_s: 1.2}
  balks:
    - {start_s: 32, stand_s: 3}
  walks:
    - {start_s: 1}
    - {start_s: 34, from_x_m: -4.8, speed_m_per_s: 1.2}
    - {start_s: 52, from_x_m: -4.8, speed_m_per_s: 1.4}
scene:
  width: 1280
  height: 720
  focal_px: 1400               # px; 6 m away: 4.3 mm per pixel in the plane
  distance_m: 6
  aim_x_m: 0.3
  aim_y_m: 1.1
  tilt_deg: 0
  distortion: []
  water_side: right            # the side the jumpers face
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
    pole_x_m: 1.5              # a pole beside the mark, in the plane of the jumps
    ids: [0, 1, 2, 3]
    heights_m: [0.3, 0.8, 1.3, 1.8]
    size_m: 0.16
    extra: [[5, 0.16, -1.4, 0.5], [6, 0.16, -1.4, 1.2]]   # [id, size_m, x_m, y_m] on a second pole
    board_tag: false           # no board
