// The one declaration of every configuration key. A key's default is its field's default
// member initialiser; everything else about it (type, unit, range, description) is here,
// and the shipped YAML and the reference documentation are rendered from this table.

#include "config/parameters.h"

#include <array>
#include <cstddef>
#include <type_traits>

#include "config/imu_axes.h"
#include "pipeline/hazards/obstacle_report.h"

namespace stepguard {

namespace {

// The type of the field a member pointer designates.
template <typename C, typename T>
T member_type_of(T C::*);
template <auto Field>
using FieldType = decltype(member_type_of(Field));

// Access to config.*Section.*Field for doubles, ints, bools and strings. The member
// pointers are template arguments so that every key gets its own plain function pointer
// and a key bound to a field of the wrong section does not compile.
template <auto Section, auto Field>
ParamValue get_plain(const Config& config) {
  using T = FieldType<Field>;
  const T& field = (config.*Section).*Field;
  if constexpr (std::is_same_v<T, int>)
    return ParamValue{std::in_place_type<std::int64_t>, field};
  else
    return ParamValue{std::in_place_type<T>, field};
}

template <auto Section, auto Field>
void set_plain(Config& config, const ParamValue& value) {
  using T = FieldType<Field>;
  T& field = (config.*Section).*Field;
  if constexpr (std::is_same_v<T, int>)
    field = static_cast<int>(std::get<std::int64_t>(value));
  else
    field = std::get<T>(value);
}

// Enums are written by name; Names lists them in enumerator order.
template <auto Section, auto Field, const auto& Names>
ParamValue get_enum(const Config& config) {
  const auto index = static_cast<std::size_t>((config.*Section).*Field);
  // An enumerator missing from Names reads as a name no choice matches, so validate()
  // reports it instead of reading past the array.
  return std::string(index < Names.size() ? Names[index] : std::string_view("?"));
}

template <auto Section, auto Field, const auto& Names>
void set_enum(Config& config, const ParamValue& value) {
  const std::string& name = std::get<std::string>(value);
  for (std::size_t i = 0; i < Names.size(); ++i) {
    if (Names[i] == name) {
      (config.*Section).*Field = static_cast<FieldType<Field>>(i);
      return;
    }
  }
}

template <auto Section, auto Field>
constexpr ParameterSpec real(std::string_view key, std::string_view unit, double min, double max,
                             std::string_view description) {
  static_assert(std::is_same_v<FieldType<Field>, double>, "a real parameter binds a double");
  return {key,
          ParamType::kReal,
          unit,
          min,
          max,
          {},
          description,
          nullptr,
          &get_plain<Section, Field>,
          &set_plain<Section, Field>};
}

template <auto Section, auto Field>
constexpr ParameterSpec integer(std::string_view key, std::string_view unit, double min, double max,
                                std::string_view description,
                                std::string (*rule)(const ParamValue&) = nullptr) {
  static_assert(std::is_same_v<FieldType<Field>, int>, "an integer parameter binds an int");
  return {key,
          ParamType::kInteger,
          unit,
          min,
          max,
          {},
          description,
          rule,
          &get_plain<Section, Field>,
          &set_plain<Section, Field>};
}

template <auto Section, auto Field>
constexpr ParameterSpec boolean(std::string_view key, std::string_view description) {
  static_assert(std::is_same_v<FieldType<Field>, bool>, "a boolean parameter binds a bool");
  return {key,
          ParamType::kBoolean,
          "",
          0.0,
          0.0,
          {},
          description,
          nullptr,
          &get_plain<Section, Field>,
          &set_plain<Section, Field>};
}

template <auto Section, auto Field>
constexpr ParameterSpec path(std::string_view key, std::string_view description) {
  static_assert(std::is_same_v<FieldType<Field>, std::string>, "a path binds a std::string");
  return {key,
          ParamType::kPath,
          "",
          0.0,
          0.0,
          {},
          description,
          nullptr,
          &get_plain<Section, Field>,
          &set_plain<Section, Field>};
}

template <auto Section, auto Field>
constexpr ParameterSpec text(std::string_view key, std::string_view description,
                             std::string (*rule)(const ParamValue&) = nullptr) {
  static_assert(std::is_same_v<FieldType<Field>, std::string>, "a text binds a std::string");
  return {key,
          ParamType::kText,
          "",
          0.0,
          0.0,
          {},
          description,
          rule,
          &get_plain<Section, Field>,
          &set_plain<Section, Field>};
}

template <auto Section, auto Field, const auto& Names>
constexpr ParameterSpec enumeration(std::string_view key, std::string_view description) {
  static_assert(std::is_enum_v<FieldType<Field>>, "an enum parameter binds an enum");
  return {key,
          ParamType::kEnum,
          "",
          0.0,
          0.0,
          std::span<const std::string_view>(Names),
          description,
          nullptr,
          &get_enum<Section, Field, Names>,
          &set_enum<Section, Field, Names>};
}

// OpenCV's StereoBM needs an odd window of at least 5; 0 leaves the choice to the
// pipeline, which picks one for the working resolution.
std::string block_size_rule(const ParamValue& value) {
  const std::int64_t size = std::get<std::int64_t>(value);
  if (size == 0 || (size >= 5 && size % 2 == 1))
    return {};
  return "must be 0 (auto) or an odd number of at least 5, got " + std::to_string(size);
}

// imu.camera_axes: a right-handed turn of the IMU's axes (config/imu_axes.h).
std::string camera_axes_rule(const ParamValue& value) {
  std::string error;
  return parse_camera_axes(std::get<std::string>(value), &error) ? std::string() : error;
}

constexpr std::array<std::string_view, 5> kSourceTypeNames{"replay", "v4l2", "libcamera",
                                                           "tum-rgbd", "openni2"};
constexpr std::array<std::string_view, 2> kCameraLayoutNames{"two-devices", "side-by-side"};
constexpr std::array<std::string_view, 5> kPixelFormatNames{"grey", "yuyv", "mjpeg", "bgr24",
                                                            "rgb24"};
constexpr std::array<std::string_view, 2> kBadFrameNames{"fail", "skip"};
constexpr std::array<std::string_view, 3> kMatcherEngineNames{"opencv-bm", "guided-bm",
                                                              "opencv-sgbm"};
constexpr std::array<std::string_view, 4> kLogLevelNames{"debug", "info", "warning", "error"};

constexpr std::array kSections{
    SectionSpec{"source", "Where the frames of `stepguard run` come from."},
    SectionSpec{"recording", "Reading EuRoC/ASL-layout recordings."},
    SectionSpec{"camera",
                "Live stereo cameras (source.type: v4l2 or libcamera): devices, format, and "
                "what counts as a lost camera."},
    SectionSpec{"depth",
                "Depth cameras (source.type: tum-rgbd or openni2): intrinsics, units, the "
                "OpenNI2 device. Losses follow camera.frame_timeout_s and reopen_max_s."},
    SectionSpec{"imu",
                "The rig's IMU through Linux IIO (live sources): its gyroscope carries the ground "
                "tracker's tilt and roll between fits; recorded beside the cameras; its loss "
                "logged as a fault."},
    SectionSpec{"mount",
                "Where the stereo rig sits: height above the floor, downward tilt and roll (the "
                "ground tracker's initial guess and fallback)."},
    SectionSpec{"rectifier", "The working resolution the pipeline matches and classifies at."},
    SectionSpec{"matcher", "SAD block matching; the disparity range follows from the depths."},
    SectionSpec{"dropoff", "The drop-off classifier: floor bands in metres and thresholds."},
    SectionSpec{"accessible",
                "The directly accessible section: blocks oriented as the floor, grown from the "
                "image bottom; the free path's bearing and width."},
    SectionSpec{"staircase",
                "Staircases up and down: horizontal regions of the depth image, chained by "
                "risers of the building code, modelled by PCA."},
    SectionSpec{"obstacles",
                "What stands on the floor ahead: points above the tracked floor, clustered, the "
                "nearest per bearing sector."},
    SectionSpec{"ground",
                "Ground tracking: a Kalman filter over camera height, tilt and roll fusing each "
                "frame's fit with the motion model."},
    SectionSpec{"ground_fit",
                "The per-frame ground fit: RANSAC on the floor region, limits of a plausible "
                "floor."},
    SectionSpec{"gait",
                "The walking-rhythm model that predicts tilt and roll while the ground is unseen."},
    SectionSpec{"frozen",
                "A camera that keeps delivering the same image is the camera's fault: the same "
                "image while the rig moves, or exactly the same for long."},
    SectionSpec{"calibration_check",
                "The online calibration check: the rows' alignment and the floor's disparity "
                "bias, measured once a second; small row offsets corrected, larger ones told."},
    SectionSpec{
        "arbiter",
        "How per-frame states become cues: k of the last n to raise, held, m clean to lower."},
    SectionSpec{"audio",
                "Cues as sound: beeps by distance and side, phrases for dangers and faults."},
    SectionSpec{"haptics", "Vibration motors on GPIO lines: which lines, and the pulse rates."},
    SectionSpec{"runtime", "How the stage threads are joined."},
    SectionSpec{"state", "What the service keeps between runs."},
    SectionSpec{"log", "Logging."},
};

constexpr std::array kParameters{
    enumeration<&Config::source, &SourceParams::type, kSourceTypeNames>(
        "source.type",
        "Kind of frame source: a stereo recording (replay), live cameras through V4L2 or "
        "libcamera, or a depth camera: a TUM RGB-D sequence (tum-rgbd) or an OpenNI2 sensor"),
    path<&Config::source, &SourceParams::path>(
        "source.path",
        "Recording folder: EuRoC layout holding mav0/ (replay), TUM RGB-D layout holding "
        "depth.txt (tum-rgbd)"),
    path<&Config::source, &SourceParams::calibration_file>(
        "source.calibration_file",
        "Stereo calibration YAML; empty = the recording's sensor.yaml (v4l2 needs one)"),
    boolean<&Config::source, &SourceParams::realtime>("source.realtime",
                                                      "Pace the replay by the recorded timestamps"),
    boolean<&Config::source, &SourceParams::loop>("source.loop",
                                                  "Start the recording again at its end"),
    boolean<&Config::source, &SourceParams::keep_every_frame>(
        "source.keep_every_frame",
        "Paced replay: a pipeline behind the recording takes every frame, late, instead of "
        "the newest (never faster than recorded; the same decisions at any machine speed)"),

    real<&Config::recording, &RecordingParams::pair_tolerance_ms>(
        "recording.pair_tolerance_ms", "ms", 0.0, 100.0,
        "Left and right frames further apart than this are unpaired"),
    enumeration<&Config::recording, &RecordingParams::on_bad_frame, kBadFrameNames>(
        "recording.on_bad_frame", "What to do with an unusable frame: stop, or skip and count it"),

    path<&Config::camera, &CameraParams::left_device>(
        "camera.left_device",
        "Left camera (or the side-by-side one): a V4L2 node, or a libcamera id or index"),
    path<&Config::camera, &CameraParams::right_device>(
        "camera.right_device",
        "Right camera (two-devices layout): a V4L2 node, or a libcamera id or index"),
    enumeration<&Config::camera, &CameraParams::layout, kCameraLayoutNames>(
        "camera.layout", "One device per camera, or one device with both views side by side"),
    enumeration<&Config::camera, &CameraParams::pixel_format, kPixelFormatNames>(
        "camera.pixel_format",
        "Pixel format asked of the driver (bgr24/rgb24 by byte order); all become 8-bit grey"),
    integer<&Config::camera, &CameraParams::width_px>("camera.width_px", "px", 16, 4096,
                                                      "Width of one view as captured"),
    integer<&Config::camera, &CameraParams::height_px>("camera.height_px", "px", 16, 4096,
                                                       "Height of one view as captured"),
    real<&Config::camera, &CameraParams::fps>("camera.fps", "Hz", 1.0, 120.0,
                                              "Frame rate asked of the driver"),
    integer<&Config::camera, &CameraParams::buffers>("camera.buffers", "frames", 2, 32,
                                                     "mmap buffers per device"),
    real<&Config::camera, &CameraParams::pair_tolerance_ms>(
        "camera.pair_tolerance_ms", "ms", 0.0, 100.0,
        "Left and right frames further apart are not a pair (free-running cameras: half a "
        "frame period)"),
    real<&Config::camera, &CameraParams::frame_timeout_s>(
        "camera.frame_timeout_s", "s", 0.05, 5.0,
        "No frame from a camera for this long: it is lost, a fault"),
    real<&Config::camera, &CameraParams::reopen_max_s>(
        "camera.reopen_max_s", "s", 0.1, 60.0,
        "Longest wait between attempts to reopen a lost camera (the wait doubles from 0.1 s)"),

    text<&Config::depth, &DepthParams::device>("depth.device",
                                               "OpenNI2 device URI; empty = the first found"),
    integer<&Config::depth, &DepthParams::width_px>(
        "depth.width_px", "px", 16, 4096,
        "Depth frame width: the intrinsics' size, and the OpenNI2 mode asked"),
    integer<&Config::depth, &DepthParams::height_px>(
        "depth.height_px", "px", 16, 4096,
        "Depth frame height: the intrinsics' size, and the OpenNI2 mode asked"),
    real<&Config::depth, &DepthParams::fps>("depth.fps", "Hz", 1.0, 120.0,
                                            "Frame rate asked of an OpenNI2 device"),
    real<&Config::depth, &DepthParams::focal_px>(
        "depth.focal_px", "px", 1.0, 20000.0,
        "Focal length of the depth camera at depth.width_px (TUM's default Kinect: 525)"),
    real<&Config::depth, &DepthParams::cx_px>("depth.cx_px", "px", 0.0, 4096.0,
                                              "Principal point x at depth.width_px"),
    real<&Config::depth, &DepthParams::cy_px>("depth.cy_px", "px", 0.0, 4096.0,
                                              "Principal point y at depth.height_px"),
    real<&Config::depth, &DepthParams::units_per_m>(
        "depth.units_per_m", "1/m", 1.0, 100000.0,
        "Readings per metre in a replayed sequence's 16-bit PNGs (TUM RGB-D: 5000)"),
    real<&Config::depth, &DepthParams::rgb_tolerance_ms>(
        "depth.rgb_tolerance_ms", "ms", 0.0, 1000.0,
        "A replayed depth frame's grey view is the nearest rgb.txt frame this close"),

    boolean<&Config::imu, &ImuParams::enabled>("imu.enabled", "Read the IMU (with live cameras)"),
    text<&Config::imu, &ImuParams::device>(
        "imu.device", "IIO device: its name (e.g. bmi160), iio:deviceN, or its sysfs path"),
    real<&Config::imu, &ImuParams::rate_hz>(
        "imu.rate_hz", "Hz", 1.0, 4000.0, "Sampling rate asked of the driver (polled: read rate)"),
    text<&Config::imu, &ImuParams::trigger>(
        "imu.trigger", "IIO trigger for buffered capture; empty = the device's own"),
    real<&Config::imu, &ImuParams::timeout_s>("imu.timeout_s", "s", 0.01, 10.0,
                                              "No sample for this long: the IMU is lost"),
    text<&Config::imu, &ImuParams::camera_axes>(
        "imu.camera_axes",
        "The left camera's x (right), y (down), z (forward) as signed IMU axes, e.g. -y,-z,x",
        &camera_axes_rule),

    real<&Config::mount, &Mount::camera_height_m>(
        "mount.camera_height_m", "m", 0.2, 2.5,
        "Height of the left camera's optical centre above the floor"),
    real<&Config::mount, &Mount::tilt_deg>("mount.tilt_deg", "deg", 0.0, 90.0,
                                           "Optical axis below the horizontal, positive down"),
    real<&Config::mount, &Mount::roll_deg>(
        "mount.roll_deg", "deg", -30.0, 30.0,
        "Roll about the optical axis, positive when down leans to the image's right"),

    integer<&Config::rectifier, &RectifierParams::width_px>("rectifier.width_px", "px", 51, 1280,
                                                            "Working image width"),
    integer<&Config::rectifier, &RectifierParams::height_px>("rectifier.height_px", "px", 38, 960,
                                                             "Working image height"),

    enumeration<&Config::matcher, &MatcherParams::engine, kMatcherEngineNames>(
        "matcher.engine",
        "Block matcher: opencv-bm searches the whole depth range, guided-bm only the band "
        "the tracked floor predicts (the whole range while the ground is lost), opencv-sgbm is "
        "OpenCV's semi-global matcher, a reference for benchmarks"),
    integer<&Config::matcher, &MatcherParams::block_size_px>(
        "matcher.block_size_px", "px", 0, 51,
        "SAD window at the working resolution: 0 = auto, otherwise odd and at least 5",
        &block_size_rule),
    real<&Config::matcher, &MatcherParams::min_depth_m>(
        "matcher.min_depth_m", "m", 0.1, 10.0,
        "Nearest depth searched (sets the largest disparity)"),
    real<&Config::matcher, &MatcherParams::max_depth_m>(
        "matcher.max_depth_m", "m", 0.5, 50.0,
        "Farthest depth searched (sets the smallest disparity)"),
    integer<&Config::matcher, &MatcherParams::uniqueness_ratio>(
        "matcher.uniqueness_ratio", "%", 0, 100,
        "Margin of the best SAD over the second best, percent"),
    integer<&Config::matcher, &MatcherParams::texture_threshold>(
        "matcher.texture_threshold", "", 0, 10000,
        "Minimum summed prefiltered texture in the window"),
    integer<&Config::matcher, &MatcherParams::prefilter_cap>("matcher.prefilter_cap", "", 1, 63,
                                                             "Clip of the x-Sobel prefilter"),
    integer<&Config::matcher, &MatcherParams::speckle_window_px>(
        "matcher.speckle_window_px", "px", 0, 1000, "Speckle filter window (0 disables it)"),
    integer<&Config::matcher, &MatcherParams::speckle_range_px>(
        "matcher.speckle_range_px", "px", 0, 64, "Allowed disparity variation inside a speckle"),
    integer<&Config::matcher, &MatcherParams::lr_max_diff_px>(
        "matcher.lr_max_diff_px", "px", -1, 16,
        "guided-bm: largest left-right disagreement kept (-1 turns the test off)"),
    real<&Config::matcher, &MatcherParams::band_drop_m>(
        "matcher.band_drop_m", "m", 0.05, 5.0,
        "guided-bm: deepest point below the predicted floor searched in full; deeper ones come "
        "from the quarter-size whole-range pass"),
    real<&Config::matcher, &MatcherParams::band_rise_m>(
        "matcher.band_rise_m", "m", 0.05, 2.0,
        "guided-bm: tallest point above the predicted floor searched in full; taller ones come "
        "from the quarter-size whole-range pass"),
    boolean<&Config::matcher, &MatcherParams::band_follow_drops>(
        "matcher.band_follow_drops",
        "guided-bm: widen a row's band down to the deeper points the quarter-size pass sees (a "
        "flight down), so they are matched in full"),

    real<&Config::dropoff, &DropOffParams::danger_distance_m>(
        "dropoff.danger_distance_m", "m", 0.1, 10.0, "Floor nearer than this is the lower band"),
    real<&Config::dropoff, &DropOffParams::warning_distance_m>(
        "dropoff.warning_distance_m", "m", 0.1, 10.0,
        "Floor from danger_distance_m to this is the upper band"),
    real<&Config::dropoff, &DropOffParams::t_gl_margin_m>(
        "dropoff.t_gl_margin_m", "m", 0.0, 1.0,
        "Lower band's ground threshold T_Gl as a margin below the floor"),
    real<&Config::dropoff, &DropOffParams::t_gu_margin_m>(
        "dropoff.t_gu_margin_m", "m", 0.0, 1.0,
        "Upper band's ground threshold T_Gu as a margin below the floor"),
    real<&Config::dropoff, &DropOffParams::t_rl>("dropoff.t_rl", "share", 0.0, 1.0,
                                                 "T_Rl: below-ground share raising the lower band"),
    real<&Config::dropoff, &DropOffParams::t_ru>("dropoff.t_ru", "share", 0.0, 1.0,
                                                 "T_Ru: below-ground share raising the upper band"),
    real<&Config::dropoff, &DropOffParams::min_valid_share>(
        "dropoff.min_valid_share", "share", 0.01, 1.0,
        "A band with less valid depth than this is unknown"),
    real<&Config::dropoff, &DropOffParams::histogram_bin_m>(
        "dropoff.histogram_bin_m", "m", 0.001, 0.1, "Bin width of the height histogram"),
    real<&Config::dropoff, &DropOffParams::edge_row_share>(
        "dropoff.edge_row_share", "share", 0.0, 1.0,
        "A row whose below-ground share reaches this is past the edge"),
    real<&Config::dropoff, &DropOffParams::corridor_half_width_m>(
        "dropoff.corridor_half_width_m", "m", 0.1, 10.0,
        "The bands hold the floor this far either side of the heading (the user's path)"),
    real<&Config::dropoff, &DropOffParams::min_resolvable_px>(
        "dropoff.min_resolvable_px", "px", 0.0, 2.0,
        "Smallest disparity step the matcher resolves: a rig whose margin at the warning "
        "distance makes less is unknown, calibration check needed"),

    boolean<&Config::accessible, &AccessibleSectionParams::enabled>(
        "accessible.enabled", "Find the accessible section and the free path"),
    integer<&Config::accessible, &AccessibleSectionParams::block_px>(
        "accessible.block_px", "px", 4, 128,
        "Coarse block side at 480 rows (the paper's 32), scaled to the working size"),
    integer<&Config::accessible, &AccessibleSectionParams::fine_block_px>(
        "accessible.fine_block_px", "px", 4, 64,
        "Fine block side at 480 rows, for the section's edges"),
    real<&Config::accessible, &AccessibleSectionParams::angle_tolerance_deg>(
        "accessible.angle_tolerance_deg", "deg", 1.0, 90.0,
        "A block's gradient within this of the floor's direction (the paper's pi/8)"),
    real<&Config::accessible, &AccessibleSectionParams::gradient_ratio>(
        "accessible.gradient_ratio", "ratio", 1.05, 10.0,
        "... and within this factor of the floor's gradient magnitude"),
    real<&Config::accessible, &AccessibleSectionParams::height_tolerance_m>(
        "accessible.height_tolerance_m", "m", 0.005, 0.5,
        "... and this close to the floor, to be accessible"),
    real<&Config::accessible, &AccessibleSectionParams::min_valid_share>(
        "accessible.min_valid_share", "share", 0.05, 1.0,
        "A block with less valid depth than this is not read"),
    real<&Config::accessible, &AccessibleSectionParams::width_at_m>(
        "accessible.width_at_m", "m", 0.2, 10.0,
        "The free path's width is measured this far ahead"),

    boolean<&Config::staircase, &StaircaseParams::enabled>("staircase.enabled",
                                                           "Find and model staircases"),
    integer<&Config::staircase, &StaircaseParams::every_n_frames>(
        "staircase.every_n_frames", "frames", 1, 30,
        "Model staircases on every n-th frame (drop-offs are classified on all)"),
    integer<&Config::staircase, &StaircaseParams::cell_px>(
        "staircase.cell_px", "px", 2, 32, "Grid cell side at 240 rows, scaled to the working size"),
    real<&Config::staircase, &StaircaseParams::max_range_m>("staircase.max_range_m", "m", 0.5, 10.0,
                                                            "Cells further away are not modelled"),
    real<&Config::staircase, &StaircaseParams::horizontal_deg>(
        "staircase.horizontal_deg", "deg", 1.0, 45.0,
        "A cell whose plane tilts less than this is horizontal"),
    real<&Config::staircase, &StaircaseParams::vertical_deg>(
        "staircase.vertical_deg", "deg", 1.0, 45.0,
        "A cell whose plane is within this of vertical is a wall or a riser"),
    real<&Config::staircase, &StaircaseParams::level_tolerance_m>(
        "staircase.level_tolerance_m", "m", 0.005, 0.1,
        "Cells and regions this close in height are one level"),
    real<&Config::staircase, &StaircaseParams::riser_min_m>(
        "staircase.riser_min_m", "m", 0.02, 0.5, "H_min: the lowest riser built (IBC: 4 in)"),
    real<&Config::staircase, &StaircaseParams::riser_max_m>(
        "staircase.riser_max_m", "m", 0.05, 0.6, "H_max: the highest riser of the building code"),
    real<&Config::staircase, &StaircaseParams::riser_tolerance_m>(
        "staircase.riser_tolerance_m", "m", 0.0, 0.2,
        "H_tol: levels differ by H_min - H_tol/2 .. H_max + H_tol/2"),
    real<&Config::staircase, &StaircaseParams::min_step_width_m>(
        "staircase.min_step_width_m", "m", 0.1, 5.0,
        "A single step narrower than this is not one (a box top)"),
    real<&Config::staircase, &StaircaseParams::min_flight_width_m>(
        "staircase.min_flight_width_m", "m", 0.1, 5.0,
        "Two or more connected steps narrower than this are no flight"),
    real<&Config::staircase, &StaircaseParams::min_level_area_m2>(
        "staircase.min_level_area_m2", "m2", 0.001, 1.0, "Levels smaller than this are noise"),
    boolean<&Config::staircase, &StaircaseParams::image_cue>(
        "staircase.image_cue", "Look for stair edges in the image where depth is sparse"),
    real<&Config::staircase, &StaircaseParams::image_cue_below_share>(
        "staircase.image_cue_below_share", "share", 0.0, 1.0,
        "... when less than this share of the lower two thirds of the view has depth"),

    boolean<&Config::obstacles, &ObstacleParams::enabled>(
        "obstacles.enabled", "Find obstacles standing on the floor ahead"),
    real<&Config::obstacles, &ObstacleParams::min_height_m>(
        "obstacles.min_height_m", "m", 0.02, 1.0,
        "A point this far above the floor stands on it (the paper's 10 cm)"),
    real<&Config::obstacles, &ObstacleParams::max_height_m>(
        "obstacles.max_height_m", "m", 0.1, 5.0,
        "Points higher than this above the floor are not in the way"),
    real<&Config::obstacles, &ObstacleParams::max_range_m>(
        "obstacles.max_range_m", "m", 0.5, 10.0, "Obstacles further away are not reported"),
    integer<&Config::obstacles, &ObstacleParams::sectors>(
        "obstacles.sectors", "sectors", 1, ObstacleReport::kMaxSectors,
        "Bearing sectors across obstacles.field_deg, left to right"),
    real<&Config::obstacles, &ObstacleParams::field_deg>(
        "obstacles.field_deg", "deg", 10.0, 170.0,
        "The sectors' field centred ahead; obstacles outside it are not reported"),
    real<&Config::obstacles, &ObstacleParams::min_area_m2>(
        "obstacles.min_area_m2", "m2", 0.0005, 1.0,
        "Surface a cluster of points must cover to be an obstacle"),

    boolean<&Config::ground, &GroundTrackerParams::enabled>(
        "ground.enabled", "Track the ground per frame; off: every frame uses the mount"),
    real<&Config::ground, &GroundTrackerParams::height_noise_m>(
        "ground.height_noise_m", "m", 0.0005, 0.1, "Standard deviation of one fit's height"),
    real<&Config::ground, &GroundTrackerParams::angle_noise_deg>(
        "ground.angle_noise_deg", "deg", 0.01, 10.0,
        "Standard deviation of one fit's tilt and roll"),
    real<&Config::ground, &GroundTrackerParams::height_accel_mps2>(
        "ground.height_accel_mps2", "m/s^2", 0.01, 20.0,
        "Vertical acceleration walking gives the camera (process noise)"),
    real<&Config::ground, &GroundTrackerParams::angle_accel_dps2>(
        "ground.angle_accel_dps2", "deg/s^2", 1.0, 5000.0,
        "Angular acceleration walking gives the camera (process noise)"),
    real<&Config::ground, &GroundTrackerParams::rate_decay_s>(
        "ground.rate_decay_s", "s", 0.01, 10.0,
        "A rate is forgotten over this time, so gaps are held rather than extrapolated"),
    real<&Config::ground, &GroundTrackerParams::gate_sigma>(
        "ground.gate_sigma", "sigma", 1.0, 20.0,
        "A fit further than this from the prediction is a jump walking cannot make"),
    real<&Config::ground, &GroundTrackerParams::lost_after_s>(
        "ground.lost_after_s", "s", 0.05, 30.0,
        "Without a usable fit this long the ground is lost and the mount used"),
    real<&Config::ground, &GroundTrackerParams::max_residual_ratio>(
        "ground.max_residual_ratio", "", 0.0, 100.0,
        "A fit whose RMS residual is this many times the typical one straddles two levels and "
        "is rejected (0 = off)"),
    real<&Config::ground, &GroundTrackerParams::attitude_tolerance_deg>(
        "ground.attitude_tolerance_deg", "deg", 0.0, 15.0,
        "A fit's tilt or roll further than this from the gyroscope's or the gait model's "
        "prediction (or the near floor's own) is not the user's floor (0 = off)"),
    real<&Config::ground, &GroundTrackerParams::attitude_rate_dps>(
        "ground.attitude_rate_dps", "deg/s", 0.0, 500.0,
        "Without either prediction, that tolerance grows by this per second since the last "
        "fused fit (how fast walking turns the rig)"),
    real<&Config::ground, &GroundTrackerParams::near_floor_tolerance_m>(
        "ground.near_floor_tolerance_m", "m", 0.0, 0.2,
        "A fit this far above or below the floor seen in front of the user's feet is another "
        "level (0 = off)"),
    boolean<&Config::ground, &GroundTrackerParams::use_gait>(
        "ground.use_gait", "Predict tilt and roll with the gait model while walking"),
    boolean<&Config::ground, &GroundTrackerParams::use_gyro>(
        "ground.use_gyro", "Predict tilt and roll with the gyroscope where frames carry it"),
    real<&Config::ground, &GroundTrackerParams::gyro_noise_dps>(
        "ground.gyro_noise_dps", "deg/s", 0.01, 50.0,
        "Error of the gyroscope's mean rate over one frame interval"),
    real<&Config::ground, &GroundTrackerParams::gyro_bias_sigma_dps>(
        "ground.gyro_bias_sigma_dps", "deg/s", 0.01, 50.0,
        "How far off the gyroscope's bias can be at the start (learned from the fits)"),
    real<&Config::ground, &GroundTrackerParams::gyro_bias_drift_dps>(
        "ground.gyro_bias_drift_dps", "deg/s", 0.0, 10.0,
        "How far the gyroscope's bias wanders in a second (random walk)"),

    real<&Config::ground_fit, &GroundFitParams::contamination>(
        "ground_fit.contamination", "share", 0.0, 0.95,
        "Eq. 3's epsilon: the worst share of points off the floor"),
    real<&Config::ground_fit, &GroundFitParams::confidence>(
        "ground_fit.confidence", "share", 0.5, 0.9999,
        "Eq. 3's Upsilon: chance of drawing one all-floor sample"),
    real<&Config::ground_fit, &GroundFitParams::inlier_tolerance_m>(
        "ground_fit.inlier_tolerance_m", "m", 0.001, 0.2,
        "A point within this height of the plane supports it"),
    real<&Config::ground_fit, &GroundFitParams::min_inlier_share>(
        "ground_fit.min_inlier_share", "share", 0.05, 1.0,
        "Less support than this among the region's points is no fit"),
    integer<&Config::ground_fit, &GroundFitParams::min_points>(
        "ground_fit.min_points", "points", 3, 100000, "Fewer valid points in the region is no fit"),
    integer<&Config::ground_fit, &GroundFitParams::max_points>(
        "ground_fit.max_points", "points", 10, 100000,
        "The region is sampled on a grid down to this many points"),
    real<&Config::ground_fit, &GroundFitParams::region_distance_m>(
        "ground_fit.region_distance_m", "m", 0.2, 10.0,
        "Floor nearer than this is where ground is expected"),
    real<&Config::ground_fit, &GroundFitParams::max_height_change_m>(
        "ground_fit.max_height_change_m", "m", 0.005, 1.0,
        "A fitted height this far from the mount's is not the user's floor"),
    real<&Config::ground_fit, &GroundFitParams::max_tilt_change_deg>(
        "ground_fit.max_tilt_change_deg", "deg", 0.5, 45.0,
        "A fitted tilt this far from the mount's is not the user's floor"),
    real<&Config::ground_fit, &GroundFitParams::max_roll_change_deg>(
        "ground_fit.max_roll_change_deg", "deg", 0.5, 45.0,
        "A fitted roll this far from the mount's is not the user's floor"),
    real<&Config::ground_fit, &GroundFitParams::near_floor_share>(
        "ground_fit.near_floor_share", "share", 0.05, 1.0,
        "The region's nearest rows, this share of them, are the floor in front of the user's "
        "feet"),

    real<&Config::gait, &GaitParams::window_s>("gait.window_s", "s", 1.0, 20.0,
                                               "The rhythm is read from this much recent motion"),
    real<&Config::gait, &GaitParams::min_frequency_hz>(
        "gait.min_frequency_hz", "Hz", 0.1, 5.0, "Slowest stride (roll) frequency looked for"),
    real<&Config::gait, &GaitParams::max_frequency_hz>(
        "gait.max_frequency_hz", "Hz", 0.1, 5.0, "Fastest stride (roll) frequency looked for"),
    real<&Config::gait, &GaitParams::frequency_step_hz>("gait.frequency_step_hz", "Hz", 0.001, 0.5,
                                                        "Grid step of the frequency search"),
    integer<&Config::gait, &GaitParams::pitch_harmonic>(
        "gait.pitch_harmonic", "", 1, 4,
        "Pitch frequency over roll frequency (2 on a body, as in the paper)"),
    real<&Config::gait, &GaitParams::min_explained_share>(
        "gait.min_explained_share", "share", 0.0, 1.0,
        "The rhythm must explain this share of the motion to count as walking"),
    real<&Config::gait, &GaitParams::still_amplitude_deg>(
        "gait.still_amplitude_deg", "deg", 0.0, 10.0,
        "Motion below this (standard deviation over 1 s) is standing still"),
    real<&Config::gait, &GaitParams::fit_interval_s>("gait.fit_interval_s", "s", 0.0, 1.0,
                                                     "The rhythm is re-read at most this often"),
    real<&Config::gait, &GaitParams::max_rate_hz>(
        "gait.max_rate_hz", "Hz", 1.0, 2000.0,
        "Fastest motion sample stream (sizes the window's buffer)"),

    real<&Config::frozen, &FrozenCameraParams::same_change_grey>(
        "frozen.same_change_grey", "grey level", 0.0, 10.0,
        "Mean absolute change below this between two frames: the same image"),
    real<&Config::frozen, &FrozenCameraParams::moving_after_s>(
        "frozen.moving_after_s", "s", 0.05, 30.0,
        "The same image this long while the rig moves: the camera is frozen"),
    real<&Config::frozen, &FrozenCameraParams::still_after_s>(
        "frozen.still_after_s", "s", 0.0, 3600.0,
        "Exactly the same image this long, moving or not: frozen; 0 = never"),
    real<&Config::frozen, &FrozenCameraParams::moving_rate_dps>(
        "frozen.moving_rate_dps", "deg/s", 0.1, 360.0,
        "The gyroscope turning faster than this: the rig moves"),

    boolean<&Config::calibration_check, &CalibrationCheckParams::enabled>(
        "calibration_check.enabled", "Check the calibration online"),
    real<&Config::calibration_check, &CalibrationCheckParams::interval_s>(
        "calibration_check.interval_s", "s", 0.05, 60.0,
        "One frame is checked this often (after the first warmup_frames)"),
    integer<&Config::calibration_check, &CalibrationCheckParams::warmup_frames>(
        "calibration_check.warmup_frames", "frames", 0, 100,
        "The first frames are all checked, to decide early"),
    real<&Config::calibration_check, &CalibrationCheckParams::window_s>(
        "calibration_check.window_s", "s", 1.0, 600.0,
        "The rows' misalignment is fitted over this much of the recent walk"),
    boolean<&Config::calibration_check, &CalibrationCheckParams::correct>(
        "calibration_check.correct", "Correct a small row misalignment in rectification"),
    real<&Config::calibration_check, &CalibrationCheckParams::max_correction_px>(
        "calibration_check.max_correction_px", "px", 0.0, 10.0,
        "Row offsets up to this (camera pixels) are corrected; larger ones are told"),
    integer<&Config::calibration_check, &CalibrationCheckParams::min_samples>(
        "calibration_check.min_samples", "samples", 3, 10000,
        "Row samples in the window before the check decides"),
    real<&Config::calibration_check, &CalibrationCheckParams::floor_bias_share>(
        "calibration_check.floor_bias_share", "share", 0.1, 10.0,
        "Share of the margins' tolerance the floor's disparity bias may reach"),

    integer<&Config::arbiter, &ArbiterParams::confirm_k>(
        "arbiter.confirm_k", "frames", 1, 30,
        "Frames of the window that must agree to raise a cue"),
    integer<&Config::arbiter, &ArbiterParams::confirm_n>("arbiter.confirm_n", "frames", 1, 30,
                                                         "Length of the confirmation window"),
    real<&Config::arbiter, &ArbiterParams::hold_s>(
        "arbiter.hold_s", "s", 0.0, 10.0,
        "Minimum time a cue stays on after its last confirmation"),
    integer<&Config::arbiter, &ArbiterParams::release_m>(
        "arbiter.release_m", "frames", 1, 30,
        "Readable frames in a row calling for less before a cue is lowered"),
    real<&Config::arbiter, &ArbiterParams::fault_after_s>(
        "arbiter.fault_after_s", "s", 0.1, 30.0,
        "Unknown depth for this long becomes a \"cannot see\" fault"),
    real<&Config::arbiter, &ArbiterParams::obstacle_distance_m>(
        "arbiter.obstacle_distance_m", "m", 0.3, 10.0,
        "An obstacle nearer than this is told (the paper's 2 m safety area)"),
    real<&Config::arbiter, &ArbiterParams::stairs_distance_m>(
        "arbiter.stairs_distance_m", "m", 0.3, 10.0,
        "A staircase whose first step is nearer than this is told"),
    real<&Config::arbiter, &ArbiterParams::dark_grey_level>(
        "arbiter.dark_grey_level", "grey level", 0.0, 255.0,
        "Frames darker than this on average are not read, and told as too dark; 0 = never"),
    real<&Config::arbiter, &ArbiterParams::still_after_s>(
        "arbiter.still_after_s", "s", 0.0, 600.0,
        "Standing still this long before a told hazard holds its cue quietly; 0 = never"),
    real<&Config::arbiter, &ArbiterParams::still_distance_m>(
        "arbiter.still_distance_m", "m", 0.01, 2.0,
        "The edge moving more than this ends standing still"),
    real<&Config::arbiter, &ArbiterParams::notice_repeat_s>(
        "arbiter.notice_repeat_s", "s", 0.0, 3600.0,
        "A device lost while the cameras see (IMU, audio) is told again this often; 0 = once"),

    boolean<&Config::audio, &AudioParams::enabled>(
        "audio.enabled", "Play cues through ALSA (stepguard replay only with --audio)"),
    text<&Config::audio, &AudioParams::device>("audio.device", "ALSA PCM to play into"),
    integer<&Config::audio, &AudioParams::sample_rate_hz>("audio.sample_rate_hz", "Hz", 8000, 48000,
                                                          "Playback sample rate"),
    integer<&Config::audio, &AudioParams::period_ms>(
        "audio.period_ms", "ms", 2, 100, "ALSA period; a danger cuts in within about two"),
    real<&Config::audio, &AudioParams::volume>("audio.volume", "share", 0.0, 1.0,
                                               "Peak amplitude as a share of full scale"),
    real<&Config::audio, &AudioParams::safety_distance_m>(
        "audio.safety_distance_m", "m", 0.5, 10.0, "Beep pitch follows distance inside this"),
    real<&Config::audio, &AudioParams::near_tone_hz>("audio.near_tone_hz", "Hz", 100.0, 5000.0,
                                                     "Beep pitch at the user's feet"),
    real<&Config::audio, &AudioParams::far_tone_hz>("audio.far_tone_hz", "Hz", 100.0, 5000.0,
                                                    "Beep pitch at the safety distance and beyond"),
    real<&Config::audio, &AudioParams::beep_s>("audio.beep_s", "s", 0.02, 0.25,
                                               "Length of one beep"),
    real<&Config::audio, &AudioParams::danger_repeat_s>("audio.danger_repeat_s", "s", 0.1, 5.0,
                                                        "Beep period while a danger lasts"),
    real<&Config::audio, &AudioParams::warning_repeat_s>("audio.warning_repeat_s", "s", 0.2, 10.0,
                                                         "Beep period while a warning lasts"),
    real<&Config::audio, &AudioParams::obstacle_repeat_s>(
        "audio.obstacle_repeat_s", "s", 0.2, 10.0, "Double-beep period while an obstacle is near"),
    real<&Config::audio, &AudioParams::fault_repeat_s>(
        "audio.fault_repeat_s", "s", 1.0, 60.0, "A fault is told again this often until it clears"),
    boolean<&Config::audio, &AudioParams::speak>("audio.speak",
                                                 "Say phrases for dangers and faults"),
    real<&Config::audio, &AudioParams::phrase_cooldown_s>(
        "audio.phrase_cooldown_s", "s", 0.0, 600.0,
        "A danger back sooner than this after its phrase beeps only"),
    text<&Config::audio, &AudioParams::language>("audio.language",
                                                 "espeak-ng voice, e.g. en, de, fr"),
    text<&Config::audio, &AudioParams::danger_phrase>("audio.danger_phrase",
                                                      "Said when a danger is raised"),
    text<&Config::audio, &AudioParams::fault_phrase>(
        "audio.fault_phrase", "Said when the cameras are gone (and for a fault without a phrase)"),
    text<&Config::audio, &AudioParams::blind_phrase>(
        "audio.blind_phrase", "Said when no depth can be read for arbiter.fault_after_s"),
    text<&Config::audio, &AudioParams::dark_phrase>(
        "audio.dark_phrase", "Said when no depth can be read and the frames are dark"),
    text<&Config::audio, &AudioParams::stall_phrase>(
        "audio.stall_phrase", "Said when frames stop reaching the arbiter (a stage stuck)"),
    text<&Config::audio, &AudioParams::calibration_phrase>(
        "audio.calibration_phrase",
        "Said when the calibration check finds the rig out of line beyond correction"),
    text<&Config::audio, &AudioParams::stairs_up_phrase>("audio.stairs_up_phrase",
                                                         "Said when a staircase up is near"),
    text<&Config::audio, &AudioParams::stairs_down_phrase>("audio.stairs_down_phrase",
                                                           "Said when a staircase down is near"),
    text<&Config::audio, &AudioParams::possible_stairs_phrase>(
        "audio.possible_stairs_phrase",
        "Said when the image shows stair edges the depth cannot confirm"),
    text<&Config::audio, &AudioParams::imu_lost_phrase>(
        "audio.imu_lost_phrase", "Said when the IMU is lost (the cameras still see)"),

    boolean<&Config::haptics, &HapticParams::enabled>(
        "haptics.enabled", "Drive the motors (stepguard replay only with --haptics)"),
    text<&Config::haptics, &HapticParams::chip>("haptics.chip",
                                                "GPIO chip: name, number or /dev/gpiochipN"),
    integer<&Config::haptics, &HapticParams::left_line>("haptics.left_line", "", -1, 1023,
                                                        "Line offset of the left motor; -1 = none"),
    integer<&Config::haptics, &HapticParams::centre_line>(
        "haptics.centre_line", "", -1, 1023, "Line offset of the centre motor; -1 = none"),
    integer<&Config::haptics, &HapticParams::right_line>(
        "haptics.right_line", "", -1, 1023, "Line offset of the right motor; -1 = none"),
    boolean<&Config::haptics, &HapticParams::active_low>("haptics.active_low",
                                                         "A motor runs when its line is low"),
    real<&Config::haptics, &HapticParams::pulse_s>("haptics.pulse_s", "s", 0.02, 0.5,
                                                   "Length of one warning pulse"),
    real<&Config::haptics, &HapticParams::near_period_s>(
        "haptics.near_period_s", "s", 0.1, 5.0, "Warning pulse period at the danger distance"),
    real<&Config::haptics, &HapticParams::far_period_s>(
        "haptics.far_period_s", "s", 0.1, 5.0, "Warning pulse period at the warning distance"),

    integer<&Config::runtime, &RuntimeParams::queue_capacity>(
        "runtime.queue_capacity", "frames", 1, 16, "Frames waiting between two stages"),
    integer<&Config::runtime, &RuntimeParams::opencv_threads>(
        "runtime.opencv_threads", "threads", 1, 16,
        "Threads OpenCV may use inside one stage (the board has one core)"),
    real<&Config::runtime, &RuntimeParams::stall_s>(
        "runtime.stall_s", "s", 0.1, 60.0,
        "A stage busy with one frame this long is stalled: systemd's watchdog pings stop"),

    path<&Config::state, &StateParams::row_correction_file>(
        "state.row_correction_file",
        "Where the calibration check's row correction is kept; empty = "
        "$STATE_DIRECTORY/row-correction.yaml under systemd, else not kept"),

    enumeration<&Config::log, &LogParams::level, kLogLevelNames>("log.level",
                                                                 "Lowest severity logged"),
};

constexpr std::array kCrossRules{
    CrossRule{"matcher.max_depth_m", Relation::kGreater, "matcher.min_depth_m"},
    CrossRule{"dropoff.warning_distance_m", Relation::kGreater, "dropoff.danger_distance_m"},
    CrossRule{"arbiter.confirm_n", Relation::kGreaterOrEqual, "arbiter.confirm_k"},
    CrossRule{"obstacles.max_height_m", Relation::kGreater, "obstacles.min_height_m"},
    CrossRule{"accessible.block_px", Relation::kGreaterOrEqual, "accessible.fine_block_px"},
    CrossRule{"staircase.riser_max_m", Relation::kGreater, "staircase.riser_min_m"},
    CrossRule{"ground_fit.max_points", Relation::kGreaterOrEqual, "ground_fit.min_points"},
    // The tracker must never take a level lower than the detection margin for the user's
    // floor: that level would hide the drop the margin is there to see.
    CrossRule{"dropoff.t_gl_margin_m", Relation::kGreater, "ground_fit.max_height_change_m"},
    CrossRule{"dropoff.t_gu_margin_m", Relation::kGreater, "ground_fit.max_height_change_m"},
    CrossRule{"dropoff.t_gl_margin_m", Relation::kGreater, "ground.near_floor_tolerance_m"},
    CrossRule{"dropoff.t_gu_margin_m", Relation::kGreater, "ground.near_floor_tolerance_m"},
    CrossRule{"gait.max_frequency_hz", Relation::kGreater, "gait.min_frequency_hz"},
    CrossRule{"audio.danger_repeat_s", Relation::kGreater, "audio.beep_s"},
    CrossRule{"audio.warning_repeat_s", Relation::kGreater, "audio.beep_s"},
    CrossRule{"audio.obstacle_repeat_s", Relation::kGreater, "audio.beep_s"},
    CrossRule{"haptics.far_period_s", Relation::kGreaterOrEqual, "haptics.near_period_s"},
};

}  // namespace

std::span<const ParameterSpec> parameters() {
  return kParameters;
}
std::span<const SectionSpec> sections() {
  return kSections;
}
std::span<const CrossRule> cross_rules() {
  return kCrossRules;
}

const ParameterSpec* find_parameter(std::string_view key) {
  for (const ParameterSpec& spec : kParameters) {
    if (spec.key == key)
      return &spec;
  }
  return nullptr;
}

const SectionSpec* find_section(std::string_view name) {
  for (const SectionSpec& section : kSections) {
    if (section.name == name)
      return &section;
  }
  return nullptr;
}

}  // namespace stepguard
