# stepguard configuration: every key with its default.
#
# Rendered from the declarations in config/parameters.cpp; regenerate it with
# `stepguard check-config --print-defaults` rather than editing it by hand.
# A key left out keeps its default, so a site file needs only the keys it changes;
# single keys can be overridden with `--set section.key=value`.

# Where the frames of `stepguard run` come from.
source:
  # Kind of frame source: a stereo recording (replay), live cameras through V4L2 or libcamera, or a depth camera: a TUM RGB-D sequence (tum-rgbd) or an OpenNI2 sensor [one of: replay, v4l2, libcamera, tum-rgbd, openni2]
  type: replay
  # Recording folder: EuRoC layout holding mav0/ (replay), TUM RGB-D layout holding depth.txt (tum-rgbd) [path]
  path: ""
  # Stereo calibration YAML; empty = the recording's sensor.yaml (v4l2 needs one) [path]
  calibration_file: ""
  # Pace the replay by the recorded timestamps [true or false]
  realtime: true
  # Start the recording again at its end [true or false]
  loop: false
  # Paced replay: a pipeline behind the recording takes every frame, late, instead of the newest (never faster than recorded; the same decisions at any machine speed) [true or false]
  keep_every_frame: false

# Reading EuRoC/ASL-layout recordings.
recording:
  # Left and right frames further apart than this are unpaired [ms, 0 .. 100]
  pair_tolerance_ms: 2.0
  # What to do with an unusable frame: stop, or skip and count it [one of: fail, skip]
  on_bad_frame: fail

# Live stereo cameras (source.type: v4l2 or libcamera): devices, format, and what counts as a lost camera.
camera:
  # Left camera (or the side-by-side one): a V4L2 node, or a libcamera id or index [path]
  left_device: "/dev/video0"
  # Right camera (two-devices layout): a V4L2 node, or a libcamera id or index [path]
  right_device: "/dev/video1"
  # One device per camera, or one device with both views side by side [one of: two-devices, side-by-side]
  layout: two-devices
  # Pixel format asked of the driver (bgr24/rgb24 by byte order); all become 8-bit grey [one of: grey, yuyv, mjpeg, bgr24, rgb24]
  pixel_format: yuyv
  # Width of one view as captured [px, 16 .. 4096]
  width_px: 640
  # Height of one view as captured [px, 16 .. 4096]
  height_px: 480
  # Frame rate asked of the driver [Hz, 1 .. 120]
  fps: 30.0
  # mmap buffers per device [frames, 2 .. 32]
  buffers: 4
  # Left and right frames further apart are not a pair (free-running cameras: half a frame period) [ms, 0 .. 100]
  pair_tolerance_ms: 5.0
  # No frame from a camera for this long: it is lost, a fault [s, 0.05 .. 5]
  frame_timeout_s: 0.5
  # Longest wait between attempts to reopen a lost camera (the wait doubles from 0.1 s) [s, 0.1 .. 60]
  reopen_max_s: 2.0

# Depth cameras (source.type: tum-rgbd or openni2): intrinsics, units, the OpenNI2 device. Losses follow camera.frame_timeout_s and reopen_max_s.
depth:
  # OpenNI2 device URI; empty = the first found [text]
  device: ""
  # Depth frame width: the intrinsics' size, and the OpenNI2 mode asked [px, 16 .. 4096]
  width_px: 640
  # Depth frame height: the intrinsics' size, and the OpenNI2 mode asked [px, 16 .. 4096]
  height_px: 480
  # Frame rate asked of an OpenNI2 device [Hz, 1 .. 120]
  fps: 30.0
  # Focal length of the depth camera at depth.width_px (TUM's default Kinect: 525) [px, 1 .. 20000]
  focal_px: 525.0
  # Principal point x at depth.width_px [px, 0 .. 4096]
  cx_px: 319.5
  # Principal point y at depth.height_px [px, 0 .. 4096]
  cy_px: 239.5
  # Readings per metre in a replayed sequence's 16-bit PNGs (TUM RGB-D: 5000) [1/m, 1 .. 1e+05]
  units_per_m: 5000.0
  # A replayed depth frame's grey view is the nearest rgb.txt frame this close [ms, 0 .. 1000]
  rgb_tolerance_ms: 20.0

# The rig's IMU through Linux IIO (live sources): its gyroscope carries the ground tracker's tilt and roll between fits; recorded beside the cameras; its loss logged as a fault.
imu:
  # Read the IMU (with live cameras) [true or false]
  enabled: false
  # IIO device: its name (e.g. bmi160), iio:deviceN, or its sysfs path [text]
  device: ""
  # Sampling rate asked of the driver (polled: read rate) [Hz, 1 .. 4000]
  rate_hz: 200.0
  # IIO trigger for buffered capture; empty = the device's own [text]
  trigger: ""
  # No sample for this long: the IMU is lost [s, 0.01 .. 10]
  timeout_s: 0.5
  # The left camera's x (right), y (down), z (forward) as signed IMU axes, e.g. -y,-z,x [text]
  camera_axes: "x,y,z"

# Where the stereo rig sits: height above the floor, downward tilt and roll (the ground tracker's initial guess and fallback).
mount:
  # Height of the left camera's optical centre above the floor [m, 0.2 .. 2.5]
  camera_height_m: 0.78
  # Optical axis below the horizontal, positive down [deg, 0 .. 90]
  tilt_deg: 38.0
  # Roll about the optical axis, positive when down leans to the image's right [deg, -30 .. 30]
  roll_deg: 0.0

# The working resolution the pipeline matches and classifies at.
rectifier:
  # Working image width [px, 51 .. 1280]
  width_px: 320
  # Working image height [px, 38 .. 960]
  height_px: 240

# SAD block matching; the disparity range follows from the depths.
matcher:
  # Block matcher: opencv-bm searches the whole depth range, guided-bm only the band the tracked floor predicts (the whole range while the ground is lost), opencv-sgbm is OpenCV's semi-global matcher, a reference for benchmarks [one of: opencv-bm, guided-bm, opencv-sgbm]
  engine: guided-bm
  # SAD window at the working resolution: 0 = auto, otherwise odd and at least 5 [px, 0 .. 51]
  block_size_px: 0
  # Nearest depth searched (sets the largest disparity) [m, 0.1 .. 10]
  min_depth_m: 0.8
  # Farthest depth searched (sets the smallest disparity) [m, 0.5 .. 50]
  max_depth_m: 5.0
  # Margin of the best SAD over the second best, percent [%, 0 .. 100]
  uniqueness_ratio: 15
  # Minimum summed prefiltered texture in the window [0 .. 10000]
  texture_threshold: 10
  # Clip of the x-Sobel prefilter [1 .. 63]
  prefilter_cap: 31
  # Speckle filter window (0 disables it) [px, 0 .. 1000]
  speckle_window_px: 0
  # Allowed disparity variation inside a speckle [px, 0 .. 64]
  speckle_range_px: 2
  # guided-bm: largest left-right disagreement kept (-1 turns the test off) [px, -1 .. 16]
  lr_max_diff_px: -1
  # guided-bm: deepest point below the predicted floor searched in full; deeper ones come from the quarter-size whole-range pass [m, 0.05 .. 5]
  band_drop_m: 0.3
  # guided-bm: tallest point above the predicted floor searched in full; taller ones come from the quarter-size whole-range pass [m, 0.05 .. 2]
  band_rise_m: 0.5
  # guided-bm: widen a row's band down to the deeper points the quarter-size pass sees (a flight down), so they are matched in full [true or false]
  band_follow_drops: true

# The drop-off classifier: floor bands in metres and thresholds.
dropoff:
  # Floor nearer than this is the lower band [m, 0.1 .. 10]
  danger_distance_m: 1.0
  # Floor from danger_distance_m to this is the upper band [m, 0.1 .. 10]
  warning_distance_m: 1.69
  # Lower band's ground threshold T_Gl as a margin below the floor [m, 0 .. 1]
  t_gl_margin_m: 0.04
  # Upper band's ground threshold T_Gu as a margin below the floor [m, 0 .. 1]
  t_gu_margin_m: 0.04
  # T_Rl: below-ground share raising the lower band [share, 0 .. 1]
  t_rl: 0.02
  # T_Ru: below-ground share raising the upper band [share, 0 .. 1]
  t_ru: 0.02
  # A band with less valid depth than this is unknown [share, 0.01 .. 1]
  min_valid_share: 0.3
  # Bin width of the height histogram [m, 0.001 .. 0.1]
  histogram_bin_m: 0.01
  # A row whose below-ground share reaches this is past the edge [share, 0 .. 1]
  edge_row_share: 0.25
  # The bands hold the floor this far either side of the heading (the user's path) [m, 0.1 .. 10]
  corridor_half_width_m: 0.5
  # Smallest disparity step the matcher resolves: a rig whose margin at the warning distance makes less is unknown, calibration check needed [px, 0 .. 2]
  min_resolvable_px: 0.2

# The directly accessible section: blocks oriented as the floor, grown from the image bottom; the free path's bearing and width.
accessible:
  # Find the accessible section and the free path [true or false]
  enabled: true
  # Coarse block side at 480 rows (the paper's 32), scaled to the working size [px, 4 .. 128]
  block_px: 32
  # Fine block side at 480 rows, for the section's edges [px, 4 .. 64]
  fine_block_px: 16
  # A block's gradient within this of the floor's direction (the paper's pi/8) [deg, 1 .. 90]
  angle_tolerance_deg: 22.5
  # ... and within this factor of the floor's gradient magnitude [ratio, 1.05 .. 10]
  gradient_ratio: 2.0
  # ... and this close to the floor, to be accessible [m, 0.005 .. 0.5]
  height_tolerance_m: 0.05
  # A block with less valid depth than this is not read [share, 0.05 .. 1]
  min_valid_share: 0.5
  # The free path's width is measured this far ahead [m, 0.2 .. 10]
  width_at_m: 1.0

# Staircases up and down: horizontal regions of the depth image, chained by risers of the building code, modelled by PCA.
staircase:
  # Find and model staircases [true or false]
  enabled: true
  # Model staircases on every n-th frame (drop-offs are classified on all) [frames, 1 .. 30]
  every_n_frames: 2
  # Grid cell side at 240 rows, scaled to the working size [px, 2 .. 32]
  cell_px: 4
  # Cells further away are not modelled [m, 0.5 .. 10]
  max_range_m: 4.0
  # A cell whose plane tilts less than this is horizontal [deg, 1 .. 45]
  horizontal_deg: 12.0
  # A cell whose plane is within this of vertical is a wall or a riser [deg, 1 .. 45]
  vertical_deg: 20.0
  # Cells and regions this close in height are one level [m, 0.005 .. 0.1]
  level_tolerance_m: 0.04
  # H_min: the lowest riser built (IBC: 4 in) [m, 0.02 .. 0.5]
  riser_min_m: 0.1
  # H_max: the highest riser of the building code [m, 0.05 .. 0.6]
  riser_max_m: 0.185
  # H_tol: levels differ by H_min - H_tol/2 .. H_max + H_tol/2 [m, 0 .. 0.2]
  riser_tolerance_m: 0.06
  # A single step narrower than this is not one (a box top) [m, 0.1 .. 5]
  min_step_width_m: 0.5
  # Two or more connected steps narrower than this are no flight [m, 0.1 .. 5]
  min_flight_width_m: 0.4
  # Levels smaller than this are noise [m2, 0.001 .. 1]
  min_level_area_m2: 0.015
  # Look for stair edges in the image where depth is sparse [true or false]
  image_cue: true
  # ... when less than this share of the lower two thirds of the view has depth [share, 0 .. 1]
  image_cue_below_share: 0.3

# What stands on the floor ahead: points above the tracked floor, clustered, the nearest per bearing sector.
obstacles:
  # Find obstacles standing on the floor ahead [true or false]
  enabled: true
  # A point this far above the floor stands on it (the paper's 10 cm) [m, 0.02 .. 1]
  min_height_m: 0.1
  # Points higher than this above the floor are not in the way [m, 0.1 .. 5]
  max_height_m: 2.0
  # Obstacles further away are not reported [m, 0.5 .. 10]
  max_range_m: 5.0
  # Bearing sectors across obstacles.field_deg, left to right [sectors, 1 .. 8]
  sectors: 3
  # The sectors' field centred ahead; obstacles outside it are not reported [deg, 10 .. 170]
  field_deg: 36.0
  # Surface a cluster of points must cover to be an obstacle [m2, 5e-04 .. 1]
  min_area_m2: 0.01

# Ground tracking: a Kalman filter over camera height, tilt and roll fusing each frame's fit with the motion model.
ground:
  # Track the ground per frame; off: every frame uses the mount [true or false]
  enabled: true
  # Standard deviation of one fit's height [m, 5e-04 .. 0.1]
  height_noise_m: 0.005
  # Standard deviation of one fit's tilt and roll [deg, 0.01 .. 10]
  angle_noise_deg: 0.5
  # Vertical acceleration walking gives the camera (process noise) [m/s^2, 0.01 .. 20]
  height_accel_mps2: 1.0
  # Angular acceleration walking gives the camera (process noise) [deg/s^2, 1 .. 5000]
  angle_accel_dps2: 150.0
  # A rate is forgotten over this time, so gaps are held rather than extrapolated [s, 0.01 .. 10]
  rate_decay_s: 0.3
  # A fit further than this from the prediction is a jump walking cannot make [sigma, 1 .. 20]
  gate_sigma: 4.0
  # Without a usable fit this long the ground is lost and the mount used [s, 0.05 .. 30]
  lost_after_s: 1.0
  # A fit whose RMS residual is this many times the typical one straddles two levels and is rejected (0 = off) [0 .. 100]
  max_residual_ratio: 2.5
  # A fit's tilt or roll further than this from the gyroscope's or the gait model's prediction (or the near floor's own) is not the user's floor (0 = off) [deg, 0 .. 15]
  attitude_tolerance_deg: 4.0
  # Without either prediction, that tolerance grows by this per second since the last fused fit (how fast walking turns the rig) [deg/s, 0 .. 500]
  attitude_rate_dps: 60.0
  # A fit this far above or below the floor seen in front of the user's feet is another level (0 = off) [m, 0 .. 0.2]
  near_floor_tolerance_m: 0.03
  # Predict tilt and roll with the gait model while walking [true or false]
  use_gait: true
  # Predict tilt and roll with the gyroscope where frames carry it [true or false]
  use_gyro: true
  # Error of the gyroscope's mean rate over one frame interval [deg/s, 0.01 .. 50]
  gyro_noise_dps: 1.0
  # How far off the gyroscope's bias can be at the start (learned from the fits) [deg/s, 0.01 .. 50]
  gyro_bias_sigma_dps: 3.0
  # How far the gyroscope's bias wanders in a second (random walk) [deg/s, 0 .. 10]
  gyro_bias_drift_dps: 0.05

# The per-frame ground fit: RANSAC on the floor region, limits of a plausible floor.
ground_fit:
  # Eq. 3's epsilon: the worst share of points off the floor [share, 0 .. 0.95]
  contamination: 0.75
  # Eq. 3's Upsilon: chance of drawing one all-floor sample [share, 0.5 .. 0.9999]
  confidence: 0.99
  # A point within this height of the plane supports it [m, 0.001 .. 0.2]
  inlier_tolerance_m: 0.02
  # Less support than this among the region's points is no fit [share, 0.05 .. 1]
  min_inlier_share: 0.35
  # Fewer valid points in the region is no fit [points, 3 .. 1e+05]
  min_points: 50
  # The region is sampled on a grid down to this many points [points, 10 .. 1e+05]
  max_points: 1200
  # Floor nearer than this is where ground is expected [m, 0.2 .. 10]
  region_distance_m: 1.2
  # A fitted height this far from the mount's is not the user's floor [m, 0.005 .. 1]
  max_height_change_m: 0.03
  # A fitted tilt this far from the mount's is not the user's floor [deg, 0.5 .. 45]
  max_tilt_change_deg: 15.0
  # A fitted roll this far from the mount's is not the user's floor [deg, 0.5 .. 45]
  max_roll_change_deg: 15.0
  # The region's nearest rows, this share of them, are the floor in front of the user's feet [share, 0.05 .. 1]
  near_floor_share: 0.4

# The walking-rhythm model that predicts tilt and roll while the ground is unseen.
gait:
  # The rhythm is read from this much recent motion [s, 1 .. 20]
  window_s: 4.0
  # Slowest stride (roll) frequency looked for [Hz, 0.1 .. 5]
  min_frequency_hz: 0.6
  # Fastest stride (roll) frequency looked for [Hz, 0.1 .. 5]
  max_frequency_hz: 1.4
  # Grid step of the frequency search [Hz, 0.001 .. 0.5]
  frequency_step_hz: 0.02
  # Pitch frequency over roll frequency (2 on a body, as in the paper) [1 .. 4]
  pitch_harmonic: 2
  # The rhythm must explain this share of the motion to count as walking [share, 0 .. 1]
  min_explained_share: 0.5
  # Motion below this (standard deviation over 1 s) is standing still [deg, 0 .. 10]
  still_amplitude_deg: 0.4
  # The rhythm is re-read at most this often [s, 0 .. 1]
  fit_interval_s: 0.05
  # Fastest motion sample stream (sizes the window's buffer) [Hz, 1 .. 2000]
  max_rate_hz: 200.0

# A camera that keeps delivering the same image is the camera's fault: the same image while the rig moves, or exactly the same for long.
frozen:
  # Mean absolute change below this between two frames: the same image [grey level, 0 .. 10]
  same_change_grey: 0.05
  # The same image this long while the rig moves: the camera is frozen [s, 0.05 .. 30]
  moving_after_s: 0.5
  # Exactly the same image this long, moving or not: frozen; 0 = never [s, 0 .. 3600]
  still_after_s: 5.0
  # The gyroscope turning faster than this: the rig moves [deg/s, 0.1 .. 360]
  moving_rate_dps: 10.0

# The online calibration check: the rows' alignment and the floor's disparity bias, measured once a second; small row offsets corrected, larger ones told.
calibration_check:
  # Check the calibration online [true or false]
  enabled: true
  # One frame is checked this often (after the first warmup_frames) [s, 0.05 .. 60]
  interval_s: 1.0
  # The first frames are all checked, to decide early [frames, 0 .. 100]
  warmup_frames: 5
  # The rows' misalignment is fitted over this much of the recent walk [s, 1 .. 600]
  window_s: 10.0
  # Correct a small row misalignment in rectification [true or false]
  correct: true
  # Row offsets up to this (camera pixels) are corrected; larger ones are told [px, 0 .. 10]
  max_correction_px: 2.5
  # Row samples in the window before the check decides [samples, 3 .. 10000]
  min_samples: 40
  # Share of the margins' tolerance the floor's disparity bias may reach [share, 0.1 .. 10]
  floor_bias_share: 1.0

# How per-frame states become cues: k of the last n to raise, held, m clean to lower.
arbiter:
  # Frames of the window that must agree to raise a cue [frames, 1 .. 30]
  confirm_k: 3
  # Length of the confirmation window [frames, 1 .. 30]
  confirm_n: 5
  # Minimum time a cue stays on after its last confirmation [s, 0 .. 10]
  hold_s: 0.6
  # Readable frames in a row calling for less before a cue is lowered [frames, 1 .. 30]
  release_m: 3
  # Unknown depth for this long becomes a "cannot see" fault [s, 0.1 .. 30]
  fault_after_s: 1.0
  # An obstacle nearer than this is told (the paper's 2 m safety area) [m, 0.3 .. 10]
  obstacle_distance_m: 2.0
  # A staircase whose first step is nearer than this is told [m, 0.3 .. 10]
  stairs_distance_m: 3.0
  # Frames darker than this on average are not read, and told as too dark; 0 = never [grey level, 0 .. 255]
  dark_grey_level: 20.0
  # Standing still this long before a told hazard holds its cue quietly; 0 = never [s, 0 .. 600]
  still_after_s: 3.0
  # The edge moving more than this ends standing still [m, 0.01 .. 2]
  still_distance_m: 0.1
  # A device lost while the cameras see (IMU, audio) is told again this often; 0 = once [s, 0 .. 3600]
  notice_repeat_s: 60.0

# Cues as sound: beeps by distance and side, phrases for dangers and faults.
audio:
  # Play cues through ALSA (stepguard replay only with --audio) [true or false]
  enabled: true
  # ALSA PCM to play into [text]
  device: "default"
  # Playback sample rate [Hz, 8000 .. 48000]
  sample_rate_hz: 22050
  # ALSA period; a danger cuts in within about two [ms, 2 .. 100]
  period_ms: 10
  # Peak amplitude as a share of full scale [share, 0 .. 1]
  volume: 0.6
  # Beep pitch follows distance inside this [m, 0.5 .. 10]
  safety_distance_m: 2.0
  # Beep pitch at the user's feet [Hz, 100 .. 5000]
  near_tone_hz: 1400.0
  # Beep pitch at the safety distance and beyond [Hz, 100 .. 5000]
  far_tone_hz: 600.0
  # Length of one beep [s, 0.02 .. 0.25]
  beep_s: 0.08
  # Beep period while a danger lasts [s, 0.1 .. 5]
  danger_repeat_s: 0.3
  # Beep period while a warning lasts [s, 0.2 .. 10]
  warning_repeat_s: 1.2
  # Double-beep period while an obstacle is near [s, 0.2 .. 10]
  obstacle_repeat_s: 0.9
  # A fault is told again this often until it clears [s, 1 .. 60]
  fault_repeat_s: 4.0
  # Say phrases for dangers and faults [true or false]
  speak: true
  # A danger back sooner than this after its phrase beeps only [s, 0 .. 600]
  phrase_cooldown_s: 5.0
  # espeak-ng voice, e.g. en, de, fr [text]
  language: "en"
  # Said when a danger is raised [text]
  danger_phrase: "step down ahead"
  # Said when the cameras are gone (and for a fault without a phrase) [text]
  fault_phrase: "camera fault"
  # Said when no depth can be read for arbiter.fault_after_s [text]
  blind_phrase: "cannot see"
  # Said when no depth can be read and the frames are dark [text]
  dark_phrase: "too dark"
  # Said when frames stop reaching the arbiter (a stage stuck) [text]
  stall_phrase: "system fault"
  # Said when the calibration check finds the rig out of line beyond correction [text]
  calibration_phrase: "calibration check needed"
  # Said when a staircase up is near [text]
  stairs_up_phrase: "stairs up"
  # Said when a staircase down is near [text]
  stairs_down_phrase: "stairs down"
  # Said when the image shows stair edges the depth cannot confirm [text]
  possible_stairs_phrase: "possible stairs"
  # Said when the IMU is lost (the cameras still see) [text]
  imu_lost_phrase: "motion sensor lost"

# Vibration motors on GPIO lines: which lines, and the pulse rates.
haptics:
  # Drive the motors (stepguard replay only with --haptics) [true or false]
  enabled: true
  # GPIO chip: name, number or /dev/gpiochipN [text]
  chip: "gpiochip0"
  # Line offset of the left motor; -1 = none [-1 .. 1023]
  left_line: -1
  # Line offset of the centre motor; -1 = none [-1 .. 1023]
  centre_line: -1
  # Line offset of the right motor; -1 = none [-1 .. 1023]
  right_line: -1
  # A motor runs when its line is low [true or false]
  active_low: false
  # Length of one warning pulse [s, 0.02 .. 0.5]
  pulse_s: 0.1
  # Warning pulse period at the danger distance [s, 0.1 .. 5]
  near_period_s: 0.25
  # Warning pulse period at the warning distance [s, 0.1 .. 5]
  far_period_s: 0.8

# How the stage threads are joined.
runtime:
  # Frames waiting between two stages [frames, 1 .. 16]
  queue_capacity: 2
  # Threads OpenCV may use inside one stage (the board has one core) [threads, 1 .. 16]
  opencv_threads: 1
  # A stage busy with one frame this long is stalled: systemd's watchdog pings stop [s, 0.1 .. 60]
  stall_s: 2.0

# What the service keeps between runs.
state:
  # Where the calibration check's row correction is kept; empty = $STATE_DIRECTORY/row-correction.yaml under systemd, else not kept [path]
  row_correction_file: ""

# Logging.
log:
  # Lowest severity logged [one of: debug, info, warning, error]
  level: info
