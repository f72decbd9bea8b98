# A dry-land countermovement jump filmed from the side in a gym at 100 fps
# in 1280x720 (H.264): the diver stands on the floor, dips and drives up with
# an arm swing, and lands; a person walks past behind. No board and no water
# (dive.surface: floor). `divelab synth --config THIS --out DIR` writes
# video.mp4 with its ground truth; `divelab analyze DIR/video.mp4 --config
# DIR/calibration.yaml --set dive.surface=floor` analyses it.
dive:
  surface: floor               # springboard | floor
athlete:
  body_mass_kg: 62
  height_m: 1.68
motion:
  takeoff: standing            # a jump from the floor starts standing
  jump: countermovement        # countermovement | squat
  stand_s: 0.5                 # s standing still before the dip
  landing_s: 0.8               # s recorded after the toes touch down
camera:
  sample_rate_hz: 100          # frames per second of the video
noise:
  landmark_sd_m: 0             # the picture carries the noise (scene.sensor_noise_sd)
scene:
  width: 1280
  height: 720
  focal_px: 1400               # px; 6 m away: 4.3 mm per pixel in the plane
  distance_m: 6
  aim_x_m: 0.3
  aim_y_m: 1.1
  tilt_deg: 0
  distortion: []
  water_side: right            # the side the diver faces
  codec: h264
  sensor_noise_sd: 2
  exposure_s: 0.002
  blur_samples: 2
  brightness: 1.0
  markers: false
  figure: human
  bystander: true              # someone walking along the wall behind
  bystander_from_s: 0.3
  occluder: false
  seed: 7
  tags:
    family: tag36h11
    pole_x_m: 1.5              # a pole beside the diver, in the plane of the jump
    ids: [0, 1, 2, 3]
    heights_m: [0.3, 0.8, 1.3, 1.8]
    size_m: 0.16
    extra: [[5, 0.16, -1.4, 0.5], [6, 0.16, -1.4, 1.2]]   # [id, size_m, x_m, y_m] on a second pole
    board_tag: false           # no board
