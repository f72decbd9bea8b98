# divelab configuration: every key, its default, its unit and what it trades off.
# A config file may set any subset; unknown keys are errors.

athlete:
  body_mass_kg: 70         # kg, 15..200: the diver's body mass
  sex: male                # male | female: selects the de Leva table
  facing: auto             # auto | positive_x | negative_x: the way the diver faces
                           #   (auto: where the toes point); sets the sign of joint angles

anthropometrics:
  table: dempster          # dempster (Dempster via Winter, the thesis's) | de_leva (de Leva 1996, by sex)
  hand_knuckle_fraction: 0.57  # 0.3..1: knuckle position on wrist -> fingertip (fingers
                           #   extended); the tables' hand ends at the knuckle, ours at the fingertip

input:
  min_confidence: 0.2      # 0..1: samples with lower landmark confidence count as missing
  max_gap_s: 0.1           # s, 0..1: longest run of missing samples bridged by the smoother;
                           #   longer gaps are an error naming the landmark and frames

smoothing:
  method: spline           # spline (quintic, GCVSPL-style) | butterworth (4th-order zero lag)
  spline:
    criterion: gcv         # gcv (generalised cross-validation) | known_variance | fixed
    noise_sd_m: 0.002      # m, > 0: noise standard deviation, for criterion known_variance
    fixed_cutoff_hz: 6     # Hz, > 0: for criterion fixed, the smoothing as an equivalent
                           #   low-pass cut-off (lambda = 1 / (h (2 pi f)^6), h = mean step)
    lambda_s5: 0           # s^5, >= 0: for criterion fixed, lambda itself (0: use fixed_cutoff_hz)
    min_cutoff_fraction: 0.0033333333333333335  # of the sampling rate: strongest smoothing searched
    max_cutoff_fraction: 0.5  # of the sampling rate: weakest smoothing searched
  butterworth:
    cutoff: residual       # residual (Winter's residual analysis) | fixed
    cutoff_hz: 6           # Hz: the cut-off when cutoff is fixed
    residual_min_hz: 0.5   # Hz: lowest cut-off examined by the residual analysis
    residual_max_hz: 0     # Hz: highest cut-off examined (0: a quarter of the sampling rate)
    residual_fit_from_fraction: 0.6  # 0..1: the noise line is fitted above this part of the range

phases:
  toe_height_on_board_m: 0  # m, 0..0.1: height of the toe landmark above the board surface when
                           #   the foot stands on it (0 for a toe-tip marker, ~0.015 for a pose
                           #   model's foot-index point); touchdown is interpolated at this height
  toe_contact_height_m: 0.03  # m: the feet count as on the board while the lower toe is within
                           #   this of its on-board height (board tip if tracked, else y = 0)
  takeoff_acceleration_tolerance_m_per_s2: 1  # m/s^2: take-off is where the contact force
                           #   (CG acceleration above free fall) falls to zero; used when the recoil
                           #   shows more than this excess, otherwise the toes alone decide
  min_contact_frames: 3    # frames, >= 2: shortest run that counts as board contact

flight:
  min_frames: 5            # frames, >= 3: fewest flight samples for the parabola fit
  skip_frames: 1           # frames, 0..20: samples ignored right after take-off

estimation:
  segment_masses: true     # estimate the five segment masses from the flight phase
  mass_bound_fraction: 0.25  # 0..1: each mass stays within this fraction of its table value
  use_horizontal: true     # also require constant horizontal CG velocity in flight
  apply_segment_masses: false  # use the estimated masses for the CG and everything after
  board: true              # estimate board stiffness and effective mass (needs board_tip_y_m)
  board_edge_frames: 2     # frames, 0..20: contact samples ignored at touchdown and take-off

# --- the springboard and the diver-board simulation (divelab board / simulate / optimise) ---
board:
  file: configs/boards/duraflex_model_a.yaml  # board description (relative: beside the config,
                           #   the current folder, or the divelab data root)
  model: table             # table (interpolated measurements) | fe (finite-element beam) | lumped
  fulcrum: centered        # a named setting of the board file, or metres from the free end
  contact_m: 0.2           # m from the free end where the toes land
  extrapolate: false       # allow table lookups outside the measured range (linear)
  use_damping: true        # use the table's damping (the thesis neglected it)
  stiffness_n_per_m: 7490  # N/m, for model lumped (the thesis's program value)
  effective_mass_kg: 13.75 # kg, for model lumped
  damping_n_s_per_m: 0     # N s/m, for model lumped
  beam:
    subdivisions: 4        # 1..200: finite elements per geometry element
    mass_matrix: consistent  # consistent | lumped
    total_mass_kg: 61      # kg: scale the sections to this board mass (0: density x areas)

simulate:
  contact_mass_fraction: 1.0e-05  # 0..1: share of the board mass the feet meet at touchdown
  depart_on_zero_force: true   # take-off when the contact force reaches zero
  depart_at_board_rest: true   # ... or when the board is back at rest moving up
  flight_after_takeoff_s: 0.3  # s of flight recorded by divelab simulate
  output_step_s: 0.01      # s: sample spacing of simulation.csv
  relative_tolerance: 1.0e-07  # CVODE relative tolerance
  absolute_tolerance: 1.0e-09  # CVODE absolute tolerance (m, m/s)
  max_duration_s: 3        # s: give up when no take-off within this time
  outside_data: error      # error | zero: movement patterns needed outside the recording

optimise:
  mode: contact            # contact (from the observed touchdown) | hurdle (from the hurdle flight)
  shift_range_s: 0.1       # s, 0..0.5: each pattern is shifted within +- this
  step_s: 0                # s: grid step (0: one frame of the recording)
  exhaustive: true         # the joint grid over all patterns (21^4 runs for +-10 frames)
  refine: true             # sub-frame refinement from the best grid point
  threads: 0               # worker threads for the grid (0: all cores)
  max_sweeps: 20           # Gauss-Seidel sweeps at most
  grid_relative_tolerance: 3.0e-05  # CVODE tolerance while screening the grid (h to ~0.5 mm)
  confirm_best: 16         # grid points re-simulated at the full tolerance

# --- only for a bare movement-pattern file as the input of simulate / optimise ---
performance:
  masses_kg: []            # kg, five values (arms .. feet); empty: from the file's comment line
  touchdown_y_m: []        # m: the five segments' centre-of-mass heights at touchdown
  touchdown_vy_m_per_s: [] # m/s: their vertical velocities at touchdown
  feet_height_m: 0.05      # m: feet centre of mass above the toes on the board

advise:
  min_observation_confidence: 0.5  # 0..1: observations below this are not used as answers
  knowledge_base: ""       # folder with kb.yaml, relative to this file ("": the shipped advise/kb)

# --- video input and calibration (divelab calibrate) ---
video:
  frame_rate_hz: 0         # Hz: the true frame rate when the container's is wrong (0: trust the container)
  start_s: 0               # s: ignore frames before this time
  end_s: 0                 # s: ... and after this time (0: to the end)
  start_frame: 0           # first frame used
  end_frame: -1            # frame after the last used (-1: to the end)

calibration:
  family: tag36h11         # AprilTag family: tag36h11 | tag25h9 | tag16h5 | tagStandard41h12 | tagCircle21h7
  water_side: right        # right | left: where the plane's +x (toward the water) points in the image
  camera: static           # static (one homography from all frames) | moving (one per frame)
  frame_step: 1            # a static camera uses every n-th frame
  ransac_threshold_px: 2.0 # px: corner outlier threshold of the robust fit
  max_tag_error_px: 1.0    # px: a tag reprojecting worse is reported inconsistent
  size_tolerance: 0.02     # relative: measured vs configured tag size before a warning
  # tags:                   # the targets in the plane of the dive (required by divelab calibrate):
  #   - {id: 0, size_m: 0.2, x_m: 1.8, y_m: 0.0, rotation_deg: 0}   # size_m: the black square's edge
  # board_tags:             # tags on the board; the tip is tip_offset_m from the tag centre, at rest:
  #   - {id: 20, size_m: 0.16, tip_offset_m: [0.2, 0.12]}
  # board_tip: {x_m: 0, y_m: 0}  # the tip at rest when no board tag, in the tags' frame (or x_px, y_px);
  #                               by default the tags' positions are measured from the tip
  intrinsics:              # lens model for undistorting points (fx 0: none)
    fx: 0                  # px
    fy: 0                  # px (0: = fx)
    cx: 0                  # px
    cy: 0                  # px
    distortion: []         # OpenCV k1, k2, p1, p2[, k3]
  detector:
    quad_decimate: 1.0     # >= 1: larger is faster but misses small tags
    quad_sigma: 0.0        # Gaussian blur before quad detection (noisy video: 0.8)
    threads: 1             # libapriltag worker threads
    refine_edges: true     # sub-pixel edge refinement
    min_decision_margin: 20  # weaker detections are dropped
    max_hamming: 1         # bit errors corrected

# --- landmarks from video or from other tools (divelab digitize, divelab import) ---
import:
  plane:                   # the plane of the dive in a 3-D (TRC) file's coordinates and units
    origin: [0, 0, 0]      # the board tip at rest
    forward: [1, 0, 0]     # toward the water
    up: [0, 1, 0]          # vertical
  frame_rate_hz: 0         # Hz, for files without times (DeepLabCut)
  min_confidence: 0.2      # 0..1: DeepLabCut likelihoods below this count as missing

digitize:
  backend: markers         # markers (coloured markers on the body) | blazepose (markerless, MediaPipe's BlazePose)
  tracking:
    max_gap_s: 0.1         # s: longer gaps are left as gaps (with a warning naming the frames)
    fix_swaps: true        # exchange left and right limbs where that is far more continuous
    swap_ratio: 0.5        # 0..1: swap when the swapped cost is below this fraction of the kept one
  markers:
    hues: [0, 11.25, 22.5, 33.75, 45, 56.25, 67.5, 78.75, 90, 101.25, 112.5, 123.75, 135, 146.25, 157.5, 168.75]  # OpenCV hue per landmark (file order)
    hue_tolerance: 4       # hue units
    min_saturation: 150    # 0..255
    min_value: 60          # 0..255
    min_area_px: 8         # px^2
    max_area_px: 400       # px^2
    max_jump_px: 80        # px per frame
    max_length_change: 0.35  # a blob at the wrong distance from every chain neighbour is dropped
  pose:                    # the BlazePose backend (models fetched by scripts/setup into models/)
    model: full            # lite | full | heavy: faster against more accurate
    model_dir: ""          # folder of pose_landmark_<model>.tflite; "" = <divelab>/models
    threads: 0             # OpenCV worker threads; 0 = all cores
    min_presence: 0.5      # 0..1: the model's person score below this = person lost, searched for afresh
    min_detection_score: 0.9  # min_presence..1: score a fresh detection needs (moving objects can fool one pass)
    min_detection_visibility: 0.5  # 0..1: and the mean visibility x presence of its 33 landmarks it needs
    crop_scale: 1.25       # 1..3: model crop side / body size
    refine_with_heatmap: true  # refine positions from the model's 64x64 heatmaps
    near_side: right       # right | left | auto: the body side facing the camera (our *_r landmarks)
    min_person_area: 0.002 # 0..1: fraction of the frame a moving region must cover to be a person
    foreground_threshold: 30  # 0..255: colour difference from the median background that counts as motion
    search_every_frames: 4  # >= 1: while nobody is found, search afresh on every n-th frame only (a search: up to 24 model runs)
    background_frames: 31  # >= 3: frames sampled over the video for the median background
