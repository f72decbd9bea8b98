# divelab configuration: every key, its default, its unit and what it trades off.
# A config file may set any subset; unknown keys are errors.

athlete:
  name: ""                 # who dives, for the report ("" unknown)
  body_mass_kg: 70         # kg, 15..200: the diver's body mass
  height_m: 0              # m, 0 (unknown) or 1.0..2.5: standing height; without calibration
                           #   targets it gives a scale from the body's proportions (calibration.scale)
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
                           #   a longer gap of a far-side landmark is filled from its near-side
                           #   counterpart (see far_side); of a near-side one an error naming the
                           #   landmark and frames (a pose model's track: the counterpart stands
                           #   in, or the frames count as without a pose)
  silhouette_window_s: 0.3 # s, (0, 2]: the seen frames this close either side of a run of lost
                           #   frames relate the silhouette's centroid to the CG there
  near_side: right         # right | left | auto: the body side facing the camera (our *_r
                           #   landmarks by divelab's convention; auto: the more confident side)
  far_side: substitute     # substitute | error: a far-side landmark hidden longer than max_gap_s
  reject_outliers: true    # drop samples that contradict the segment lengths or their neighbours
  max_segment_stretch: 0.35  # 0..2: a segment longer than (1 + this) x its median is impossible
  min_segment_fraction: 0.3  # 0..1: ... or shorter than this fraction of its median
  max_jump_m: 0.25         # m, 0..5: a sample this far from the median of its 4 neighbours in time,
                           #   beyond what the motion allows (below), is an outlier
  max_landmark_acceleration_m_per_s2: 400  # m/s^2, 0..2000: the motion's allowance, 1.25 a dt^2,
                           #   in quadrature with max_jump_m (0.255 m in all at 100 frames/s, 0.84 m
                           #   at 25: a fast arm at a broadcast rate is kept)
  min_landmarks_for_pose: 8  # 1..16: frames with fewer trusted landmarks count as without a pose
  min_leg_drop_fraction: 0.35  # 0..1 (body model only; 0 = off): before take-off, a leg whose ankle
                           #   is less than this share of the leg's length below the hip was misread
                           #   (a pose model taking the raised arms for the legs): left to the fit
  max_flight_pose_jump_deg: 30  # deg, 0..180 (body model only; 0 = off): a flight frame whose trunk
                           #   or hip departs this far from its neighbours' midpoint, or a stretch
                           #   mostly of such frames, counts as without a pose (bridged by the fit)

smoothing:
  method: auto             # auto | model | spline | butterworth: model = the body-model fit of the
                           #   whole clip (below); spline (quintic, GCVSPL-style) or butterworth
                           #   (4th-order zero lag) smooth each landmark coordinate on its own;
                           #   auto = the model when most samples have a confidence below 1 (a
                           #   pose model's, an import's likelihoods), else the spline (markers)
  model:                   # the body-model fit (smoothing.method model, or auto on a pose track)
    loss_scale_m: 0.03     # m, > 0: landmark residuals beyond this count linearly (Huber)
    cutoff_candidates_hz: [2.5, 3.5, 5, 7, 10]  # Hz: smoothness weights tried, as equivalent
                           #   cut-offs; one value = no cross-validation
    cv_block_frames: 8     # 1..100: frames left out together by the cross-validation
    cv_folds: 3            # 2..20: every cv_folds-th block is left out in one fit
    jackknife_groups: 4    # 0 or 2..20: the fit made again without each group of blocks, for the
                           #   patterns' uncertainty (the timing gain's sd); 0 = none
    length_prior_sd_fraction: 0.05  # > 0: sd of the segment lengths about the clip's robust lengths
    hip_min_deg: -30       # deg: hip range (flexion positive), -180..180
    hip_max_deg: 170
    knee_min_deg: -10      # deg: knee range (flexion positive; a few degrees past straight)
    knee_max_deg: 160
    ankle_min_deg: -40     # deg: ankle range (0: foot at right angles to the shank; pointed positive)
    ankle_max_deg: 105
    elbow_min_deg: -10     # deg: elbow range
    elbow_max_deg: 160
    joint_range_sd_deg: 3  # deg, > 0: sd of the barrier beyond a joint's range
    side_difference_sd_deg: 10  # deg, >= 0: sd of a left leg segment's angle about the right's
                           #   (arms: three times this; robust); 0 = no prior
    flight_acceleration_sd_m_per_s2: 0.5  # m/s^2, >= 0: in flight the CG falls at g within this
                           #   (0 = no prior)
    flight_angular_momentum_rate_sd: 5  # kg m^2/s^2, >= 0: in flight (no twist) the angular
                           #   momentum about the CG is constant within this rate (0 = no prior)
    contact_toe_sd_m: 0.02  # m, >= 0: in contact the toes follow the tracked board tip within
                           #   this (0 = no prior; no prior without a tracked tip)
    contact_force_sd_m_per_s2: 5  # m/s^2, >= 0: in contact the CG's vertical acceleration follows
                           #   the board's force, (-k y - m y'') / M - g of the tracked tip, within
                           #   this; k and m fitted with the body (0 = no prior; none without a tip)
    contact_board_sd_fraction: 0.3  # > 0: sd of that k and m about the configured board's (board.*)
    cg_systematic_sd_m: 0.015  # m, 0..0.2: the fitted CG's height is known no better than this (a
                           #   pose model's keypoints sit off the joints by amounts that change
                           #   with the pose); flight.cg_systematic_sd_m when that is larger
    max_iterations: 100    # 1..10000: solver iterations per fit
    threads: 2             # 1..256: solver threads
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
  min_contact_frames: 3    # frames, 2..1000: shortest run that counts as board contact
  min_board_depression_m: 0.05  # m, 0..0.5: with a tracked board tip, the phases come from the
                           #   board when it goes at least this far below rest (else from the toes)
  board_rest_tolerance_m: 0.015  # m: the tip counts as unloaded within this of its rest level
  board_takeoff_lift_m: -1  # m, 0..0.1: take-off where the tip rises through rest + this
                           #   (-1: m_b g / k of the configured board at its contact point)
  max_toe_beyond_tip_m: 0.25  # m, 0..2: without a board track, toes farther beyond the tip are
                           #   off the board (0: no check)
  max_board_depression_m: 0.6  # m: without a board track, toes lower than this are in the water
  approach: auto           # auto | hurdle | standing: how the diver gets onto the board (a dive
                           #   code of a back or inward dive sets standing)

flight:
  min_frames: 5            # frames, 3..10000: fewest flight samples for the parabola fit
  skip_frames: 1           # frames, 0..20: samples ignored right after take-off
  min_cg_confidence: 0.5   # 0..1: flight frames whose CG confidence is lower are skipped (the
                           #   pose lost in a tuck, a misread frame)
  robust_cutoff_sd: 4.685  # 0 or 2..20: Tukey biweight cut-off in robust standard deviations
                           #   (0: plain least squares)
  max_entry_prediction_s: 0.25  # s, 0..3: an entry predicted further than this past the last frame
                           #   with a pose has no distance or body angle (the diver opens in between)
  cg_systematic_sd_m: 0.01 # m, 0..0.2: the CG's height is known no better than this (the segment
                           #   model's CG against a body's own; a pose model's keypoints off the
                           #   joint centres): added to the take-off and apex heights' sd, and,
                           #   as an offset that may change over the fitted span, to the velocity's

rotation:
  inertia: table           # table (the anthropometric table's radii of gyration) | rods (m L^2/12)
  inertia_sd_fraction: 0.05  # 0..0.5: the inertia model's own uncertainty (Dempster's and de Leva's
                           #   radii differ by about this for one body), in the angular momentum's sd

dive:
  code: ""                 # FINA dive number, e.g. 105B, 201A, 5337D ("" unknown; --dive sets it)
  date: ""                 # YYYY-MM-DD, the day of the dive, for the report ("" unknown)
  surface: springboard     # springboard | floor: a dry-land jump (no board; take-off, flight and
                           #   landing on a rigid floor at y = 0; see README "Dry-land jumps")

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
  height_above_water_m: 0  # m: the board's top surface above the water (1 or 3; 0 unknown: the
                           #   flight then ends with the recording; with it, at the entry)
  model: table             # table (interpolated measurements) | fe (finite-element beam) | lumped
  fulcrum: centered        # a named setting of the board file, or metres from the free end
  contact_m: 0.2           # m from the free end where the toes land
  extrapolate: false       # allow table lookups outside the measured range (linear)
  use_damping: true        # use the table's damping (the thesis neglected it)
  stiffness_n_per_m: 7490  # N/m, for model lumped (the thesis's program value)
  effective_mass_kg: 13.75 # kg, for model lumped
  damping_n_s_per_m: 0     # N s/m, for model lumped
  beam:
    subdivisions: 4        # 1..200: finite elements per geometry element (at most 420 in
                           #   all: 32 for the shipped 13-element boards; 8 converge the modes)
    mass_matrix: consistent  # consistent | lumped
    total_mass_kg: 61      # kg: scale the sections to this board mass (0: density x areas)

simulate:
  contact_mass_fraction: 1.0e-05  # 0..1: share of the board mass the feet meet at touchdown
  check:                   # the simulation against the video; a miss withholds the timing advice
    max_takeoff_vy_error: 0.1  # (0, 1]: take-off vertical velocity against the flight parabola's
    max_takeoff_time_error_s: 0.05  # s, (0, 1]: take-off time against the video's
    max_depression_error: 0.25  # (0, 1]: maximum depression against the tracked tip's
  depart_on_zero_force: true   # take-off when the contact force reaches zero
  depart_at_board_rest: true   # ... or when the board is back at rest moving up
  flight_after_takeoff_s: 0.3  # s, 0..5: flight recorded by divelab simulate
  output_step_s: 0.01      # s, 1e-4..0.1: sample spacing of simulation.csv
  relative_tolerance: 1.0e-07  # 1e-12..1e-2: CVODE relative tolerance
  absolute_tolerance: 1.0e-09  # 1e-15..1e-2: CVODE absolute tolerance (m, m/s)
  max_duration_s: 3        # s, 0.01..10: give up when no take-off within this time
  outside_data: error      # error | zero: movement patterns needed outside the recording

optimise:
  mode: contact            # contact (from the observed touchdown) | hurdle (from the hurdle flight)
  shift_range_s: 0.1       # s, 0..0.5: each pattern is shifted within +- this
  step_s: 0                # s, 0 or 1e-4..0.5: grid step (0: one frame of the recording, but
                           #   at most 10 steps each way); a joint search takes at most 20
  search: coarse_to_fine   # grid | coarse_to_fine | coordinate: the joint search over all patterns'
                           #   shifts (grid: every point, 21^4 runs for +-10 frames; coarse_to_fine:
                           #   every 4th step, then hill climbs at halving strides; coordinate:
                           #   the Jacobi and Gauss-Seidel searches only). optimise.exhaustive
                           #   true | false, the older key, means grid | coordinate
  coarse_starts: 8         # 1..1000: coarse_to_fine climbs from this many of the coarse grid's best
  refine: true             # sub-frame refinement from the best grid point
  max_refinement_gain_m: 0.02  # m, 0..0.5: the refinement's answer is kept only when it adds at most this to the best grid point's height
  threads: 0               # 0..256: worker threads for the joint search (0: all cores)
  max_sweeps: 20           # 1..1000: Gauss-Seidel sweeps at most
  grid_relative_tolerance: 3.0e-05  # CVODE tolerance while screening the joint search (h to ~0.5 mm)
  confirm_best: 16         # 1..10000: screened points re-simulated at the full tolerance
  body_margin_m: 0.01      # m, <= 1: each segment pair's relative displacement in the contact must
                           #   stay within the recording's range plus this (negative: no check)

# --- only for a bare movement-pattern file as the input of simulate / optimise ---
performance:
  masses_kg: []            # kg, 0.1..150 each, five values (arms .. feet), 15..200 together;
                           #   empty: from the file's comment line
  touchdown_y_m: []        # m, -1..3: the five segments' centre-of-mass heights at touchdown
  touchdown_vy_m_per_s: [] # m/s, -10..0.5: their vertical velocities at touchdown (landing)
  feet_height_m: 0.05      # m, 0..0.3: feet centre of mass above the toes on the board

advise:
  min_observation_confidence: 0.5  # 0..1: observations below this are not used as answers
  knowledge_base: ""       # folder with kb.yaml, relative to this file ("": the shipped advise/kb)
  observations:            # thresholds of the answers from the video (fact: TRUE if ...);
                           #   'estimate' marks a coaching estimate to tune on labelled dives
    layout_position:
      min_deg: 160                 # deg 120..180: hip and knee both at least this through the aerial position (FINA straight position; 160 estimate)
    pike_position:
      max_hip_deg: 110             # deg 60..150: hip angle of the held position below this (FINA pike; estimate)
      min_knee_deg: 155            # deg 120..180: knee angle at the held pike at least this (FINA pike (legs straight); estimate)
    tuck_position:
      max_knee_deg: 90             # deg 40..140: knee angle of the held position below this (FINA tuck; estimate)
      max_hip_deg: 90              # deg 40..140: hip angle of the held position below this (FINA tuck; estimate)
    open_pike:
      max_arm_length_fraction: 0.5 # fraction 0.2..0.9: near arm's image shorter than this share of its full length in the pike (out of the plane) (thesis OPEN PIKE (arms out to the sides); side-view proxy, estimate)
    closed_pike:
      max_wrist_knee_m: 0.15       # m 0.03..0.5: near wrist within this of the knee in the pike (thesis CLOSED PIKE; estimate)
      max_elbow_deg: 150           # deg 90..180: and the elbow bent below this (thesis CLOSED PIKE; estimate)
    semi_closed_pike:
      max_fingertip_leg_m: 0.15    # m 0.03..0.5: near fingertip within this of the lower leg (knee-ankle-toe) (thesis SEMI-CLOSED PIKE; estimate)
      min_elbow_deg: 160           # deg 120..180: and the elbow straight, at least this (thesis SEMI-CLOSED PIKE; estimate)
    arms_bend_in_swing:
      elbow_deg: 155               # deg 100..180: smallest elbow angle of the final arm swing below this (thesis ARM SWING (elbows locked); estimate)
    arms_short_of_vertical_at_reach:
      alpha_deg: 20                # deg 0..60: upper arm more than this ahead of vertical at take-off (thesis REACH (arms above the head, slightly forward); estimate)
    throws_with_straight_arms:
      elbow_deg: 155               # deg 100..180: elbow at least this through the throw (take-off -0.1 s to +0.15 s) (thesis S7/S8; estimate)
    takeoff_arms_behind_head:
      phi_deg: 195                 # deg 180..240: shoulder flexion past overhead beyond this at take-off (thesis S1; estimate)
      alpha_deg: -10               # deg -45..0: or the upper arm behind vertical by more than this (thesis S1; estimate)
    takeoff_back_arched:
      hip_deg: 190                 # deg 180..220: hip (trunk-thigh) angle beyond this at take-off (estimate)
    takeoff_head_back:
      head_deg: -20                # deg -60..0: head tipped back more than this at take-off (estimate; REACH head neutral)
    takeoff_full_extension:
      hip_deg: 170                 # deg 140..190: hip at least this in the last contact frames (thesis REACH; Sanders & Wilson 1988; estimate)
      knee_deg: 170                # deg 140..185: knee at least this (thesis REACH; estimate)
      ankle_deg: 130               # deg 100..170: ankle at least this (pointed) (thesis REACH; estimate)
    max_depression_back_lean:
      lean_deg: -10                # deg -30..0: trunk leaning back more than this at maximum depression (thesis S1: more than about 10 degrees behind vertical)
      hip_deg: 190                 # deg 180..220: or the hip arched beyond this (estimate)
    max_depression_forward_lean:
      lean_deg: 10                 # deg 0..30: trunk leaning forward more than this at maximum depression (thesis S2/F2/F4: more than about 10 degrees ahead of vertical)
      hip_deg: 150                 # deg 100..175: or the hips bent below this (estimate)
    lacks_flight_height:
      min_takeoff_vy_m_per_s: 4    # m/s 2..7: take-off vertical velocity below this (estimate; used when no athlete is named)
    multiple_rotations:
      deg: 450                     # deg 360..720: somersault rotation from take-off to entry above this (estimate (more than one somersault))
    hurdle_leg_drives_back:
      thigh_deg: 90                # deg 60..120: hurdle thigh raised at least this from hanging (horizontal = 90) at the hurdle's top (thesis S3)
      lean_deg: -5                 # deg -30..10: with the trunk leaning back more than this (thesis S3; estimate)
    hurdle_leg_kicks_out:
      knee_deg: 150                # deg 120..180: hurdle leg straight beyond this in the descent (thesis S3; estimate)
      ankle_ahead_m: 0.25          # m 0.1..0.6: with its ankle this far ahead of the hip (thesis S3; estimate)
    hurdle_lands_near_tip:
      max_distance_m: 0.1          # m 0.03..0.3: toes this close to the tip at touchdown (thesis S5/F1: within about 10 cm of the end)
    rotations_incomplete:
      deg: 15                      # deg 5..45: the body short of the dive's rotation at the entry by more than this (thesis: 20 degrees off vertical costs points; 15 estimate)
    throw_late:
      rate_deg_per_s: 200          # deg/s 50..600: the throw starts when the trunk turns faster than this; late if after take-off (estimate)
    takeoff_knees_bent:
      knee_deg: 165                # deg 140..180: knee below this in the last contact frames (thesis F3/S7; estimate)
    aerial_loose:
      pike_hip_deg: 70             # deg 30..120: a pike's held hip angle above this (FINA (as compact as possible); estimate)
      tuck_knee_deg: 60            # deg 30..120: a tuck's held knee angle above this (FINA; estimate)
      tuck_hip_deg: 70             # deg 30..120: or its hip angle above this (FINA; estimate)
    head_back_in_flight:
      head_deg: -20                # deg -60..0: head tipped back beyond this for 50 ms between take-off and the kickout (estimate)
    extended_after_kickout:
      hip_deg: 170                 # deg 140..190: hip at least this from the end of the kickout to the entry (FINA entry; estimate)
      knee_deg: 170                # deg 140..185: knee at least this (FINA entry; estimate)
      ankle_deg: 140               # deg 100..170: ankle at least this (FINA (toes pointed); estimate)
    entry_head_up_or_arched:
      head_deg: -15                # deg -60..0: head tipped back beyond this at water contact (FINA head-first entry; estimate)
      hip_deg: 190                 # deg 180..220: or the hip arched beyond this (estimate)
    stretch_arms_reach_forward:
      deg: 25                      # deg 5..60: arms more than this out of line with the trunk after the kickout (estimate)
    entry_far_forward:
      distance_m: 0.75             # m 0.4..1.5: entry farther than this from the tip (thesis FAR: more than 30 in (75 cm) from the free end)
    kickout_early:
      deg: 15                      # deg 5..45: after a kickout, the entry short of vertical by more than this (thesis 20-degree criterion; estimate)
    stretch_too_quick:
      min_duration_s: 0.1          # s 0.03..0.3: the kickout (hip from 110 to 170 degrees) faster than this (estimate)
    head_back_after_kickout:
      head_deg: -20                # deg -60..0: head tipped back beyond this after the kickout (estimate)
    arches_before_entry:
      hip_deg: 190                 # deg 180..220: hip beyond this in the last 0.2 s before the water (estimate)
    arms_stay_in_reach:
      phi_deg: 150                 # deg 120..180: a jump's arms stay above this (shoulder flexion) from take-off to the entry (thesis JUMP ENTRY; estimate)
    arms_behind_vertical_entry:
      alpha_deg: -10               # deg -45..0: a jump's arms behind vertical by more than this in the last 0.3 s (estimate)
    arches_on_entry:
      hip_deg: 190                 # deg 180..220: a jump's hip beyond this at water contact (estimate)
    takeoff_lean_back:
      lean_deg: 0                  # deg -20..10: whole body (toes to CG) leaning back beyond this at take-off (negative: behind vertical) (thesis CLOSE (a backward lean); estimate)
    takeoff_lean_forward:
      lean_deg: 10                 # deg 0..30: whole body (toes to CG) leaning forward more than this at take-off (thesis FAR (5-10 degrees forward); Sanders & Wilson 1988)
    head_buried_in_kickout:
      head_deg: 30                 # deg 10..60: head flexed beyond this during the kickout (estimate)
    aerial_before_reach:
      hip_deg: 160                 # deg 130..175: the pike or tuck begins (hip below this) before the arms reach overhead (thesis L5; estimate)
      phi_deg: 160                 # deg 130..180: arms overhead = shoulder flexion at least this (thesis L5; estimate)
    pike_early:
      hip_deg: 160                 # deg 120..180: hip below this at take-off (thesis L5; Sanders & Wilson 1988)
    over_rotates:
      deg: 15                      # deg 5..45: the body past the dive's rotation at the entry by more than this (thesis 20-degree criterion; estimate)
    extended_before_entry:
      hip_deg: 170                 # deg 140..190: hip at least this in the last 0.2 s before the water (FINA entry; estimate)
      knee_deg: 170                # deg 140..185: knee at least this (FINA entry; estimate)
      ankle_deg: 140               # deg 100..170: ankle at least this (FINA entry; estimate)
    arms_forward_after_kickout:
      deg: 20                      # deg 5..60: arms more than this out of line with the trunk after the kickout (FINA head-first entry; estimate)
    legs_bend_at_entry:
      knee_deg: 160                # deg 130..180: knee below this when the hips reach the water (FINA; estimate)
    head_tucked_at_entry:
      head_deg: 20                 # deg 5..60: head flexed beyond this at water contact (estimate)
    kickout_late:
      deg: 180                     # deg 90..270: somersault angle at the kickout's start beyond this (thesis L7 (past vertical before opening))
    kickout_overextends:
      hip_deg: 190                 # deg 180..220: hip beyond this after the kickout ... (thesis L7; estimate)
      knee_deg: 160                # deg 130..180: ... then the knees bending below this within 0.2 s (thesis L7; estimate)
    lower_back_arches_after_kickout:
      hip_deg: 190                 # deg 180..220: hip beyond this after the kickout (estimate)
    lower_back_arches_near_entry:
      hip_deg: 190                 # deg 180..220: hip beyond this in the last 0.2 s before the water (estimate)
    head_forward_after_kickout:
      head_deg: 20                 # deg 5..60: head bent forward beyond this after the kickout, or from the apex of a straight flight (FINA feet-first entries: head erect; estimate)
    head_thrown_down_in_extension:
      rate_deg_per_s: 300          # deg/s 100..1000: the head bending forward faster than this in the opening for the entry (estimate)
    jump_arms_ahead_at_entry:
      phi_deg: 20                  # deg 5..60: a jump's arms raised forward more than this at water contact (FINA feet-first entries: arms at the sides; estimate)
    entry_shoulders_not_extended:
      phi_deg: 170                 # deg 140..180: a head-first entry's arms short of this shoulder flexion at water contact (estimate)
    hands_reach_back_at_entry:
      behind_m: 0.1                # m 0.02..0.4: fingertip this far behind the shoulder (toward the board) at water contact (thesis L7; estimate)
      hip_deg: 165                 # deg 130..180: with the hips bent below this (thesis L7; estimate)
    hurdle_piked:
      lean_deg: 15                 # deg 0..40: trunk leaning forward beyond this at the hurdle's top (estimate)
      hip_deg: 160                 # deg 120..180: or the press-leg hip below this (estimate)
    hurdle_knee_low:
      thigh_deg: 80                # deg 40..110: hurdle thigh never raised this far (horizontal = 90) (thesis F2 (thigh to waist height))
    hurdle_arms_short_of_vertical:
      alpha_deg: 20                # deg 0..60: arms never within this of vertical in the hurdle (thesis F2; estimate)
    reach_arms_ahead:
      alpha_deg: 20                # deg 0..60: upper arm more than this ahead of vertical at take-off (thesis F3; estimate)
    push_late:
      fraction: 0.75               # fraction 0.3..1: the legs' deepest bend comes after this share of the depression (thesis C3 and chapter 2; estimate)
    feet_leave_early:
      board_m: -0.05               # m -0.3..0: board tip still below this at take-off ... (thesis CLOSE; estimate)
      knee_deg: 165                # deg 140..180: ... with the knees bent below this (thesis CLOSE; estimate)
    slow_rotation:
      deg: 15                      # deg 5..45: the rotation too slow: the entry short by more than this (estimate)
    tuck_deviates:
      knee_deg: 50                 # deg 20..100: a tuck's held knee angle above this (thesis TUCK; estimate)
      hip_deg: 50                  # deg 20..100: or its hip angle above this (thesis TUCK; estimate)
    pike_deviates:
      knee_deg: 170                # deg 140..180: a pike's knees bent below this (thesis PIKE; estimate)
      hip_deg: 60                  # deg 20..110: or its hip angle above this (thesis PIKE; estimate)
    feet_flat_in_air:
      ankle_deg: 130               # deg 100..170: ankle below this in the aerial position (FINA (toes pointed); estimate)
    entry_too_close:
      distance_m: 0.25             # m 0.05..0.6: entry nearer than this to the tip (thesis CLOSE: within 10 in (25 cm) of the end)
    moves_forward_at_entry:
      vx_m_per_s: 1                # m/s 0.3..3: the CG moving toward the water faster than this at the entry (thesis A10; estimate)
    approach_leans_back:
      lean_deg: -5                 # deg -30..0: trunk leaning back more than this over the approach (estimate)
    approach_leans_forward:
      lean_deg: 10                 # deg 0..30: trunk leaning forward more than this over the approach (estimate)
    press_leg_extends:
      knee_deg: 170                # deg 140..185: press leg's knee at least this at the press-off (thesis HURDLE; estimate)

# --- the athlete's history (used when an athlete is named: athlete.name, --athlete, a manifest) ---
history:
  use: true                # compare with, and add to, the athlete store
  store: ""                # the store's folder ("" = $XDG_DATA_HOME/divelab/athletes or
                           #   ~/.local/share/divelab/athletes; --athletes sets it)
  min_dives: 2             # 1..100: earlier dives of the same dive and board that make a "usual";
                           #   with fewer, the questions relative to it stay open
  flight_fraction_of_usual: 0.9  # 0.5..1: lacks_flight_height below this x the median CG rise
  hurdle_tolerance_m: 0.03 # m, 0..0.3: hurdle_height_usual from the mean hurdle drop less
                           #   max(1 sd, this)

# --- divelab practice: the dives of one long recording (static camera) ---
practice:
  scan:
    rate_hz: 15              # Hz, 4..120: frames looked at per second (small, against a background model)
    width_px: 320            # px, 160..1920: the width they are looked at in
    min_person_height_m: 1.1 # m, 0.3..2: someone on the board reaches this far above it (a walker
                             #   behind a 1 m board shows only head and shoulders above it)
    max_flight_s: 2.5        # s, 0.5..5: the longest time from leaving the board to the water
    min_on_board_s: 0.2      # s, 0..5: the shortest time on the board before a take-off
    max_jump_flight_s: 1.2   # s, 0.2..3: dive.surface floor: the longest time a jump's feet are
                             #   off the floor (longer: someone behind the plane, or on a box)
  clip:
    before_takeoff_s: 2.0    # s, 0.5..30: each dive's clip starts this long before the take-off found
    after_entry_s: 1.0       # s, 0..30: ... and ends this long after the entry found
                             # (the scan needs board.height_above_water_m: the water's level)
  live:                      # divelab practice SOURCE --live (a camera or a stream)
    segment_s: 2.0           # s, 0.5..60: the recording's segments (a copied stream is cut at
                             #   its key frames, so at least a GOP); a dive is seen this late at most
    stall_s: 10.0            # s, 1..600: no data for this long and the source is taken as gone

# --- video input and calibration (divelab calibrate) ---
video:
  frame_rate_hz: 0         # Hz, 0..10000: the true frame rate when the container's is wrong (0: trust the container)
  start_s: 0               # s: ignore frames before this time
  end_s: 0                 # s: ... and after this time (0: to the end)
  start_frame: 0           # first frame used
  end_frame: -1            # frame after the last used (-1: to the end)

calibration:
  family: tag36h11         # AprilTag family: tag36h11 | tag25h9 | tag16h5 | tagStandard41h12 | tagCircle21h7
  water_side: right        # right | left: where the plane's +x (toward the water) points in the image
  camera: static           # static (one homography from all frames) | moving (one per frame, from
                           #   tags in every frame) | registered (a camera that pans, tilts or zooms:
                           #   each frame registered to the first, the tags calibrating the first's pixels)
  registration:            # calibration.camera: registered
    features: 3000         # 200..50000: ORB features looked for in each frame
    ransac_threshold_px: 1.5  # px, 0..10: a match farther off the frame's homography is an outlier
    min_inliers: 40        # 8..5000: fewer agreeing matches and the frame cannot be registered
  board_line:              # a springboard with no board tag: its free end followed in the picture
    enabled: true          # false: the phases from the toes and the CG alone
    near_m: 0.3            # m behind the tip at rest: the columns matched (clear of the feet)...
    far_m: 0.9             #   ...to here (0 < near_m < far_m <= 3), where the board stays straight
    columns: 7             # 3..50 columns between them
    search_down_m: 0.85    # m, 0..2: how far below its rest the board is looked for
    search_up_m: 0.35      # m, 0..1: how far above (the recoil)
    strip_half_height_m: 0.15  # m, 0.03..0.5: each column's strip, the board and around it
    min_score: 0.75        # 0..1: a column matched worse (a body in front of it) is left out
    min_columns: 3         # 2..columns: fewer columns that agree and the frame has no tip
  scale: auto              # auto | tags | gravity | stature | length: where metres come from (auto:
                           #   the tags when listed, else the flight's fall, with calibration.length
                           #   or else athlete.height_m beside it as a check, combined when they agree)
  length:                  # a known length in the plane of the dive (a line calibration)
    metres: 0              # m, 0.1..100: the distance between its two ends (0: none given)
    from_px: [0, 0]        # px: one end in the picture (a frame of the video, as a viewer's cursor shows)
    to_px: [0, 0]          # px: the other end (at least 20 px away)
    sd_m: 0.005            # m: the length's own uncertainty
    point_sd_px: 1.0       # px, 0..50: each end's uncertainty as picked
  frame_step: 5            # 1..10000: a static camera looks for its fixed tags in every n-th frame
                           #   (board tags are followed in every frame)
  ransac_threshold_px: 2.0 # px, 0.01..100: corner outlier threshold of the robust fit
  max_tag_error_px: 1.0    # px, 0.01..100: a tag reprojecting worse is reported inconsistent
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
    quad_decimate: 1.0     # 1..8: larger is faster but misses small tags
    quad_sigma: 0.0        # px, 0..10: Gaussian blur before quad detection (noisy video: 0.8)
    threads: 1             # 1..64: libapriltag worker threads
    refine_edges: true     # sub-pixel edge refinement
    min_decision_margin: 20  # 0..1000: weaker detections are dropped
    max_hamming: 1         # 0..3: bit errors corrected
  board_follow:            # a board tag partly hidden (a heel over a corner at the bottom of the press)
    enabled: true          # follow it by its last decoded appearance (template matching) where it is not decoded
    min_correlation: 0.9   # 0..1: the match's normalised correlation (whole tag or one half) it needs
    max_frames: 40         # 1..1000: at most this many frames after it was last decoded
    max_turn_deg: 8        # deg, 0..30: turns of the tag tried either way (the tip turns as the board bends)

# --- landmarks from video or from other tools (divelab digitize, divelab import) ---
import:
  plane:                   # the plane of the dive in a 3-D (TRC) file's coordinates and units
    origin: [0, 0, 0]      # the board tip at rest
    forward: [1, 0, 0]     # toward the water
    up: [0, 1, 0]          # vertical
  frame_rate_hz: 0         # Hz, for files without times (DeepLabCut)
  min_confidence: 0.2      # 0..1: DeepLabCut likelihoods below this count as missing
  units: ""                # m | cm | mm | px: the unit of Kinovea coordinate columns whose header names none ("": such a column is an error)

digitize:
  backend: blazepose       # blazepose (markerless, MediaPipe's BlazePose) | markers (coloured markers on the body)
  overlay: true            # write landmarks/overlay.mp4 (the video with the landmarks drawn; analyze
                           #   only when the report does not write its own overlay.mp4)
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
    near_side: auto        # right | left | auto: the body side facing the camera (our *_r landmarks);
                           #   auto: the side the model sees better over the clip (a diver facing
                           #   the board shows the camera the other side)
    min_person_area: 0.002 # 0..1: fraction of the frame a moving region must cover to be a person
    foreground_threshold: 30  # 0..255: colour difference from the median background that counts as motion
    search_every_frames: 4  # >= 1: while nobody is found, search afresh on every n-th frame only (a search: up to 24 model runs)
    background_frames: 31  # >= 3: frames sampled over the video for the median background
    detector: true         # find the person with BlazePose's person detector (pose_detection.tflite) first
    min_detector_score: 0.5  # 0..1: the detector's person score a candidate needs to be tried
    prediction: physics    # physics (centre on a parabola, turn at a constant rate) | constant_speed
    track_horizon_s: 0.5   # s, (0, 5]: a lost track is searched for along its predicted path this long
  silhouette:              # where the pose model lost the diver: the silhouette (background subtraction)
    enabled: true          #   gives a CG there, with a larger sd (see README, "The silhouette where the pose fails")
    background_frames: 15  # >= 3: pictures sampled over the clip whose per-pixel median is the background
    min_difference: 25     # (0, 255): least colour difference from the background that counts as the body
    reference_window_s: 0.3  # s, (0, 2]: seen frames this close to a lost one are measured too
