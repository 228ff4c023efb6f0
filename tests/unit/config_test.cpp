#include <gtest/gtest.h>

#include <cstddef>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "config/config.h"
#include "config/config_error.h"
#include "config/config_loader.h"
#include "config/config_render.h"
#include "config/parameters.h"
#include "support/test_paths.h"

namespace stepguard::config_test {
namespace {

// Every field of Config, named here independently of the parameter table, so that the
// table can be checked against the structs rather than against itself.
struct FieldProbe {
  const char* key;
  bool (*equal)(const Config& a, const Config& b);
};

// One line per section reads better than one line per field.
// clang-format off
#define STEPGUARD_FIELD(section, field) \
  FieldProbe{#section "." #field, \
             [](const Config& a, const Config& b) { return a.section.field == b.section.field; }}

const std::vector<FieldProbe>& field_probes() {
  static const std::vector<FieldProbe> probes = {
      STEPGUARD_FIELD(source, type), STEPGUARD_FIELD(source, path),
      STEPGUARD_FIELD(source, calibration_file), STEPGUARD_FIELD(source, realtime),
      STEPGUARD_FIELD(source, loop), STEPGUARD_FIELD(source, keep_every_frame),
      STEPGUARD_FIELD(recording, pair_tolerance_ms), STEPGUARD_FIELD(recording, on_bad_frame),
      STEPGUARD_FIELD(camera, left_device), STEPGUARD_FIELD(camera, right_device),
      STEPGUARD_FIELD(camera, layout), STEPGUARD_FIELD(camera, pixel_format),
      STEPGUARD_FIELD(camera, width_px), STEPGUARD_FIELD(camera, height_px),
      STEPGUARD_FIELD(camera, fps), STEPGUARD_FIELD(camera, buffers),
      STEPGUARD_FIELD(camera, pair_tolerance_ms), STEPGUARD_FIELD(camera, frame_timeout_s),
      STEPGUARD_FIELD(camera, reopen_max_s),
      STEPGUARD_FIELD(depth, device), STEPGUARD_FIELD(depth, width_px),
      STEPGUARD_FIELD(depth, height_px), STEPGUARD_FIELD(depth, fps),
      STEPGUARD_FIELD(depth, focal_px), STEPGUARD_FIELD(depth, cx_px),
      STEPGUARD_FIELD(depth, cy_px), STEPGUARD_FIELD(depth, units_per_m),
      STEPGUARD_FIELD(depth, rgb_tolerance_ms),
      STEPGUARD_FIELD(imu, enabled), STEPGUARD_FIELD(imu, device), STEPGUARD_FIELD(imu, rate_hz),
      STEPGUARD_FIELD(imu, trigger), STEPGUARD_FIELD(imu, timeout_s),
      STEPGUARD_FIELD(imu, camera_axes),
      STEPGUARD_FIELD(mount, camera_height_m), STEPGUARD_FIELD(mount, tilt_deg),
      STEPGUARD_FIELD(mount, roll_deg),
      STEPGUARD_FIELD(rectifier, width_px), STEPGUARD_FIELD(rectifier, height_px),
      STEPGUARD_FIELD(matcher, engine),
      STEPGUARD_FIELD(matcher, block_size_px), STEPGUARD_FIELD(matcher, min_depth_m),
      STEPGUARD_FIELD(matcher, max_depth_m), STEPGUARD_FIELD(matcher, uniqueness_ratio),
      STEPGUARD_FIELD(matcher, texture_threshold), STEPGUARD_FIELD(matcher, prefilter_cap),
      STEPGUARD_FIELD(matcher, speckle_window_px), STEPGUARD_FIELD(matcher, speckle_range_px),
      STEPGUARD_FIELD(matcher, lr_max_diff_px), STEPGUARD_FIELD(matcher, band_drop_m),
      STEPGUARD_FIELD(matcher, band_rise_m), STEPGUARD_FIELD(matcher, band_follow_drops),
      STEPGUARD_FIELD(dropoff, danger_distance_m), STEPGUARD_FIELD(dropoff, warning_distance_m),
      STEPGUARD_FIELD(dropoff, t_gl_margin_m), STEPGUARD_FIELD(dropoff, t_gu_margin_m),
      STEPGUARD_FIELD(dropoff, t_rl), STEPGUARD_FIELD(dropoff, t_ru),
      STEPGUARD_FIELD(dropoff, min_valid_share), STEPGUARD_FIELD(dropoff, histogram_bin_m),
      STEPGUARD_FIELD(dropoff, edge_row_share), STEPGUARD_FIELD(dropoff, corridor_half_width_m),
      STEPGUARD_FIELD(dropoff, min_resolvable_px),
      STEPGUARD_FIELD(accessible, enabled), STEPGUARD_FIELD(accessible, block_px),
      STEPGUARD_FIELD(accessible, fine_block_px), STEPGUARD_FIELD(accessible, angle_tolerance_deg),
      STEPGUARD_FIELD(accessible, gradient_ratio), STEPGUARD_FIELD(accessible, height_tolerance_m),
      STEPGUARD_FIELD(accessible, min_valid_share), STEPGUARD_FIELD(accessible, width_at_m),
      STEPGUARD_FIELD(staircase, enabled), STEPGUARD_FIELD(staircase, every_n_frames),
      STEPGUARD_FIELD(staircase, cell_px), STEPGUARD_FIELD(staircase, max_range_m),
      STEPGUARD_FIELD(staircase, horizontal_deg), STEPGUARD_FIELD(staircase, vertical_deg),
      STEPGUARD_FIELD(staircase, level_tolerance_m),
      STEPGUARD_FIELD(staircase, riser_min_m), STEPGUARD_FIELD(staircase, riser_max_m),
      STEPGUARD_FIELD(staircase, riser_tolerance_m), STEPGUARD_FIELD(staircase, min_step_width_m),
      STEPGUARD_FIELD(staircase, min_flight_width_m),
      STEPGUARD_FIELD(staircase, min_level_area_m2), STEPGUARD_FIELD(staircase, image_cue),
      STEPGUARD_FIELD(staircase, image_cue_below_share),
      STEPGUARD_FIELD(obstacles, enabled), STEPGUARD_FIELD(obstacles, min_height_m),
      STEPGUARD_FIELD(obstacles, max_height_m), STEPGUARD_FIELD(obstacles, max_range_m),
      STEPGUARD_FIELD(obstacles, sectors), STEPGUARD_FIELD(obstacles, field_deg),
      STEPGUARD_FIELD(obstacles, min_area_m2),
      STEPGUARD_FIELD(ground, enabled), STEPGUARD_FIELD(ground, height_noise_m),
      STEPGUARD_FIELD(ground, angle_noise_deg), STEPGUARD_FIELD(ground, height_accel_mps2),
      STEPGUARD_FIELD(ground, angle_accel_dps2), STEPGUARD_FIELD(ground, rate_decay_s),
      STEPGUARD_FIELD(ground, gate_sigma),
      STEPGUARD_FIELD(ground, lost_after_s), STEPGUARD_FIELD(ground, max_residual_ratio),
      STEPGUARD_FIELD(ground, attitude_tolerance_deg), STEPGUARD_FIELD(ground, attitude_rate_dps),
      STEPGUARD_FIELD(ground, near_floor_tolerance_m),
      STEPGUARD_FIELD(ground, use_gait), STEPGUARD_FIELD(ground, use_gyro),
      STEPGUARD_FIELD(ground, gyro_noise_dps), STEPGUARD_FIELD(ground, gyro_bias_sigma_dps),
      STEPGUARD_FIELD(ground, gyro_bias_drift_dps),
      STEPGUARD_FIELD(ground_fit, contamination), STEPGUARD_FIELD(ground_fit, confidence),
      STEPGUARD_FIELD(ground_fit, inlier_tolerance_m), STEPGUARD_FIELD(ground_fit, min_inlier_share),
      STEPGUARD_FIELD(ground_fit, min_points), STEPGUARD_FIELD(ground_fit, max_points),
      STEPGUARD_FIELD(ground_fit, region_distance_m),
      STEPGUARD_FIELD(ground_fit, max_height_change_m),
      STEPGUARD_FIELD(ground_fit, max_tilt_change_deg),
      STEPGUARD_FIELD(ground_fit, max_roll_change_deg),
      STEPGUARD_FIELD(ground_fit, near_floor_share),
      STEPGUARD_FIELD(gait, window_s), STEPGUARD_FIELD(gait, min_frequency_hz),
      STEPGUARD_FIELD(gait, max_frequency_hz), STEPGUARD_FIELD(gait, frequency_step_hz),
      STEPGUARD_FIELD(gait, pitch_harmonic), STEPGUARD_FIELD(gait, min_explained_share),
      STEPGUARD_FIELD(gait, still_amplitude_deg), STEPGUARD_FIELD(gait, fit_interval_s),
      STEPGUARD_FIELD(gait, max_rate_hz),
      STEPGUARD_FIELD(frozen, same_change_grey), STEPGUARD_FIELD(frozen, moving_after_s),
      STEPGUARD_FIELD(frozen, still_after_s), STEPGUARD_FIELD(frozen, moving_rate_dps),
      STEPGUARD_FIELD(calibration_check, enabled), STEPGUARD_FIELD(calibration_check, interval_s),
      STEPGUARD_FIELD(calibration_check, warmup_frames),
      STEPGUARD_FIELD(calibration_check, window_s), STEPGUARD_FIELD(calibration_check, correct),
      STEPGUARD_FIELD(calibration_check, max_correction_px),
      STEPGUARD_FIELD(calibration_check, min_samples),
      STEPGUARD_FIELD(calibration_check, floor_bias_share),
      STEPGUARD_FIELD(arbiter, confirm_k), STEPGUARD_FIELD(arbiter, confirm_n),
      STEPGUARD_FIELD(arbiter, hold_s), STEPGUARD_FIELD(arbiter, release_m),
      STEPGUARD_FIELD(arbiter, fault_after_s), STEPGUARD_FIELD(arbiter, obstacle_distance_m),
      STEPGUARD_FIELD(arbiter, stairs_distance_m),
      STEPGUARD_FIELD(arbiter, dark_grey_level),
      STEPGUARD_FIELD(arbiter, still_after_s), STEPGUARD_FIELD(arbiter, still_distance_m),
      STEPGUARD_FIELD(arbiter, notice_repeat_s),
      STEPGUARD_FIELD(audio, enabled), STEPGUARD_FIELD(audio, device),
      STEPGUARD_FIELD(audio, sample_rate_hz), STEPGUARD_FIELD(audio, period_ms),
      STEPGUARD_FIELD(audio, volume), STEPGUARD_FIELD(audio, safety_distance_m),
      STEPGUARD_FIELD(audio, near_tone_hz), STEPGUARD_FIELD(audio, far_tone_hz),
      STEPGUARD_FIELD(audio, beep_s), STEPGUARD_FIELD(audio, danger_repeat_s),
      STEPGUARD_FIELD(audio, warning_repeat_s), STEPGUARD_FIELD(audio, obstacle_repeat_s),
      STEPGUARD_FIELD(audio, fault_repeat_s),
      STEPGUARD_FIELD(audio, speak), STEPGUARD_FIELD(audio, phrase_cooldown_s),
      STEPGUARD_FIELD(audio, language),
      STEPGUARD_FIELD(audio, danger_phrase), STEPGUARD_FIELD(audio, fault_phrase),
      STEPGUARD_FIELD(audio, blind_phrase), STEPGUARD_FIELD(audio, dark_phrase),
      STEPGUARD_FIELD(audio, stall_phrase), STEPGUARD_FIELD(audio, calibration_phrase),
      STEPGUARD_FIELD(audio, stairs_up_phrase),
      STEPGUARD_FIELD(audio, stairs_down_phrase), STEPGUARD_FIELD(audio, possible_stairs_phrase),
      STEPGUARD_FIELD(audio, imu_lost_phrase),
      STEPGUARD_FIELD(haptics, enabled), STEPGUARD_FIELD(haptics, chip),
      STEPGUARD_FIELD(haptics, left_line), STEPGUARD_FIELD(haptics, centre_line),
      STEPGUARD_FIELD(haptics, right_line), STEPGUARD_FIELD(haptics, active_low),
      STEPGUARD_FIELD(haptics, pulse_s), STEPGUARD_FIELD(haptics, near_period_s),
      STEPGUARD_FIELD(haptics, far_period_s),
      STEPGUARD_FIELD(runtime, queue_capacity),
      STEPGUARD_FIELD(runtime, opencv_threads),
      STEPGUARD_FIELD(runtime, stall_s),
      STEPGUARD_FIELD(state, row_correction_file),
      STEPGUARD_FIELD(log, level),
  };
  return probes;
}
// clang-format on

#undef STEPGUARD_FIELD

// The number of members of an aggregate, found by initialising it with ever more
// arguments; it catches a field added to a struct without a declaration or a probe.
struct AnyValue {
  template <typename T>
  operator T() const;  // only ever used unevaluated
};

template <typename T, typename... Args>
constexpr std::size_t field_count() {
  if constexpr (requires { T{Args{}..., AnyValue{}}; })
    return field_count<T, Args..., AnyValue>();
  else
    return sizeof...(Args);
}

std::vector<std::string> differing_fields(const Config& a, const Config& b) {
  std::vector<std::string> keys;
  for (const FieldProbe& probe : field_probes()) {
    if (!probe.equal(a, b))
      keys.emplace_back(probe.key);
  }
  return keys;
}

void expect_config_eq(const Config& actual, const Config& expected) {
  for (const FieldProbe& probe : field_probes())
    EXPECT_TRUE(probe.equal(actual, expected)) << probe.key;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The issues parse_config raises for a text; none (and a test failure) if it loads.
std::vector<ConfigIssue> issues_of(const std::string& yaml) {
  try {
    parse_config(yaml, "site.yaml");
  } catch (const ConfigError& error) {
    return error.issues();
  }
  ADD_FAILURE() << "no ConfigError for:\n" << yaml;
  return {};
}

// The one issue of a text, as formatted by ConfigError.
std::string only_issue(const std::string& yaml) {
  const std::vector<ConfigIssue> issues = issues_of(yaml);
  EXPECT_EQ(issues.size(), 1u) << yaml;
  return issues.empty() ? std::string() : format_issue(issues.front());
}

std::string override_error(const std::string& assignment) {
  Config config;
  try {
    apply_override(config, assignment);
  } catch (const ConfigError& error) {
    EXPECT_EQ(differing_fields(config, Config{}), std::vector<std::string>{});
    return error.what();
  }
  ADD_FAILURE() << "no ConfigError for " << assignment;
  return {};
}

// A valid value other than the spec's default.
ParamValue other_value(const ParameterSpec& spec) {
  const ParamValue fallback = spec.default_value();
  switch (spec.type) {
    case ParamType::kReal:
      return std::get<double>(fallback) == spec.max ? spec.min : spec.max;
    case ParamType::kInteger: {
      const auto max = static_cast<std::int64_t>(spec.max);
      return std::get<std::int64_t>(fallback) == max ? static_cast<std::int64_t>(spec.min) : max;
    }
    case ParamType::kBoolean:
      return !std::get<bool>(fallback);
    case ParamType::kEnum:
      for (std::string_view choice : spec.choices) {
        if (choice != std::get<std::string>(fallback))
          return std::string(choice);
      }
      return fallback;
    case ParamType::kPath:
      return std::string("/some/where");
    case ParamType::kText:
      // A text with a rule (imu.camera_axes) takes a value the rule accepts.
      return std::string(spec.rule != nullptr ? "-y,-z,x" : "some words");
  }
  return fallback;
}

const std::string kShippedYaml = STEPGUARD_SOURCE_DIR "/config/stepguard.yaml";

TEST(ConfigParameters, TableDeclaresEveryFieldOnce) {
  std::vector<std::string> declared;
  for (const ParameterSpec& spec : parameters())
    declared.emplace_back(spec.key);
  std::vector<std::string> fields;
  for (const FieldProbe& probe : field_probes())
    fields.emplace_back(probe.key);
  EXPECT_EQ(declared, fields);

  EXPECT_EQ(field_count<Config>(), sections().size());
  const std::vector<std::pair<std::string_view, std::size_t>> counts = {
      {"source", field_count<SourceParams>()},
      {"recording", field_count<RecordingParams>()},
      {"camera", field_count<CameraParams>()},
      {"depth", field_count<DepthParams>()},
      {"imu", field_count<ImuParams>()},
      {"mount", field_count<Mount>()},
      {"rectifier", field_count<RectifierParams>()},
      {"matcher", field_count<MatcherParams>()},
      {"dropoff", field_count<DropOffParams>()},
      {"accessible", field_count<AccessibleSectionParams>()},
      {"staircase", field_count<StaircaseParams>()},
      {"obstacles", field_count<ObstacleParams>()},
      {"ground", field_count<GroundTrackerParams>()},
      {"ground_fit", field_count<GroundFitParams>()},
      {"gait", field_count<GaitParams>()},
      {"frozen", field_count<FrozenCameraParams>()},
      {"calibration_check", field_count<CalibrationCheckParams>()},
      {"arbiter", field_count<ArbiterParams>()},
      {"audio", field_count<AudioParams>()},
      {"haptics", field_count<HapticParams>()},
      {"runtime", field_count<RuntimeParams>()},
      {"state", field_count<StateParams>()},
      {"log", field_count<LogParams>()},
  };
  ASSERT_EQ(counts.size(), sections().size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    EXPECT_EQ(sections()[i].name, counts[i].first);
    std::size_t specs = 0;
    for (const ParameterSpec& spec : parameters())
      specs += spec.section() == counts[i].first ? 1u : 0u;
    EXPECT_EQ(specs, counts[i].second) << counts[i].first;
  }
}

TEST(ConfigParameters, EachKeyWritesItsOwnField) {
  for (const ParameterSpec& spec : parameters()) {
    if (spec.type == ParamType::kEnum && spec.choices.size() == 1)
      continue;  // source.type has a single choice: nothing else to write
    Config config;
    const ParamValue value = other_value(spec);
    ASSERT_EQ(check_value(spec, value), "") << spec.key;
    spec.set(config, value);
    EXPECT_EQ(spec.get(config), value) << spec.key;
    EXPECT_EQ(differing_fields(config, Config{}), std::vector<std::string>{std::string(spec.key)});
  }
}

TEST(ConfigParameters, EveryNumberHasARangeHoldingItsDefault) {
  for (const ParameterSpec& spec : parameters()) {
    EXPECT_FALSE(spec.description.empty()) << spec.key;
    if (spec.type == ParamType::kReal || spec.type == ParamType::kInteger) {
      EXPECT_LT(spec.min, spec.max) << spec.key;
    }
  }
  EXPECT_NO_THROW(validate(Config{}, "defaults"));
}

TEST(ConfigDefaults, ShippedYamlIsTheRenderedDefaults) {
  EXPECT_EQ(read_text(kShippedYaml), render_default_yaml())
      << "regenerate config/stepguard.yaml with `stepguard check-config --print-defaults`";
}

TEST(ConfigDefaults, ShippedYamlLoadsToDefaults) {
  expect_config_eq(load_config_file(kShippedYaml), Config{});
}

TEST(ConfigDefaults, ReferenceDocIsRendered) {
  EXPECT_EQ(read_text(STEPGUARD_SOURCE_DIR "/docs/configuration.md"), render_reference_markdown());
}

TEST(ConfigDefaults, ManualPageIsRendered) {
  EXPECT_EQ(read_text(STEPGUARD_SOURCE_DIR "/docs/stepguard.yaml.5"), render_manual_page())
      << "regenerate docs/stepguard.yaml.5 with `stepguard check-config --print-man`";
}

TEST(ConfigDefaults, ManualPageEscapesRoff) {
  const std::string page = render_manual_page();
  // Every key is an entry, its name with roff's minus for '-' never a hyphen.
  for (const ParameterSpec& spec : parameters()) {
    std::string key;
    for (const char c : spec.key)
      key += c == '-' ? std::string("\\-") : std::string(1, c);
    EXPECT_NE(page.find(".TP\n.B " + key + "\n"), std::string::npos) << spec.key;
  }
  // No text line starts with a control character, and no hyphen is left unescaped.
  std::size_t begin = 0;
  while (begin < page.size()) {
    const std::size_t end = page.find('\n', begin);
    const std::string line = page.substr(begin, end - begin);
    begin = end == std::string::npos ? page.size() : end + 1;
    if (line.empty() || line[0] == '.')
      continue;
    EXPECT_NE(line[0], '\'') << line;
    for (std::size_t i = 0; i < line.size(); ++i) {
      if (line[i] == '-') {
        EXPECT_TRUE(i > 0 && line[i - 1] == '\\') << "bare hyphen in: " << line;
      }
    }
  }
}

TEST(ConfigDefaults, EmptyFileGivesDefaults) {
  expect_config_eq(parse_config("", "empty.yaml"), Config{});
  expect_config_eq(parse_config("# nothing here\n", "empty.yaml"), Config{});
  expect_config_eq(parse_config("mount:\n  # tilt_deg: 40\n", "empty.yaml"), Config{});
}

TEST(ConfigDefaults, YamlCommentsEachKeyAndRoundTripsReals) {
  const std::string yaml = render_default_yaml();
  EXPECT_NE(yaml.find("\nmount:\n  # Height of the left camera's optical centre above the floor "
                      "[m, 0.2 .. 2.5]\n  camera_height_m: 0.78\n"),
            std::string::npos);
  EXPECT_NE(yaml.find("\n  tilt_deg: 38.0\n"), std::string::npos);
  const ParameterSpec& tilt = *find_parameter("mount.tilt_deg");
  EXPECT_EQ(format_value(tilt, 0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(format_value(tilt, 1e-7), "1e-07");
  for (const ParameterSpec& spec : parameters()) {
    std::string error;
    const bool quoted = spec.type == ParamType::kPath || spec.type == ParamType::kText;
    const auto value = parse_value(spec, format_value(spec, spec.default_value()), !quoted, &error);
    if (!quoted) {  // paths and texts are written quoted
      EXPECT_EQ(value, spec.default_value()) << spec.key << ": " << error;
    }
  }
}

TEST(ConfigLoad, NonDefaultFileLoadsEveryValue) {
  const Config config = parse_config(R"(source:
  type: v4l2
  path: /data/MH_01_easy
  calibration_file: "cal/stereo rig.yaml"
  realtime: false
  loop: true
  keep_every_frame: true
recording: {pair_tolerance_ms: 5.5, on_bad_frame: skip}
camera:
  left_device: /dev/v4l/by-path/left
  right_device: /dev/v4l/by-path/right
  layout: side-by-side
  pixel_format: mjpeg
  width_px: 752
  height_px: 360
  fps: 20
  buffers: 6
  pair_tolerance_ms: 16.5
  frame_timeout_s: 0.8
  reopen_max_s: 5
depth: {device: "Dummy", width_px: 320, height_px: 240, fps: 15, focal_px: 262.5,
        cx_px: 159.5, cy_px: 119.5, units_per_m: 1000, rgb_tolerance_ms: 10}
imu: {enabled: true, device: bmi160, rate_hz: 400, trigger: bmi160-dev0, timeout_s: 0.2,
      camera_axes: "-y,-z,x"}
mount:
  camera_height_m: 1.1
  tilt_deg: 45
  roll_deg: -2.5
rectifier: {width_px: 640, height_px: 480}
matcher:
  block_size_px: 9
  min_depth_m: 0.4
  max_depth_m: 8.5
  uniqueness_ratio: 20
  texture_threshold: 20
  prefilter_cap: 63
  speckle_window_px: 100
  speckle_range_px: 4
  engine: opencv-sgbm
  lr_max_diff_px: 2
  band_drop_m: 0.8
  band_rise_m: 0.4
  band_follow_drops: false
dropoff:
  danger_distance_m: 1.2
  warning_distance_m: 2.0
  t_gl_margin_m: 0.05
  t_gu_margin_m: 0.06
  t_rl: 0.03
  t_ru: 0.04
  min_valid_share: 0.5
  histogram_bin_m: 0.02
  edge_row_share: 0.3
  corridor_half_width_m: 0.8
  min_resolvable_px: 0.3
accessible:
  enabled: false
  block_px: 24
  fine_block_px: 12
  angle_tolerance_deg: 30
  gradient_ratio: 1.5
  height_tolerance_m: 0.08
  min_valid_share: 0.4
  width_at_m: 1.2
staircase:
  enabled: false
  every_n_frames: 3
  cell_px: 6
  max_range_m: 3.5
  horizontal_deg: 10
  vertical_deg: 15
  level_tolerance_m: 0.03
  riser_min_m: 0.12
  riser_max_m: 0.2
  riser_tolerance_m: 0.05
  min_step_width_m: 0.6
  min_flight_width_m: 0.45
  min_level_area_m2: 0.02
  image_cue: false
  image_cue_below_share: 0.2
obstacles:
  enabled: false
  min_height_m: 0.15
  max_height_m: 1.8
  max_range_m: 4.0
  sectors: 5
  field_deg: 50
  min_area_m2: 0.02
ground:
  enabled: false
  height_noise_m: 0.008
  angle_noise_deg: 0.7
  height_accel_mps2: 2.0
  angle_accel_dps2: 200.0
  rate_decay_s: 0.5
  gate_sigma: 5.0
  lost_after_s: 2.0
  max_residual_ratio: 4.0
  attitude_tolerance_deg: 5.0
  attitude_rate_dps: 80.0
  near_floor_tolerance_m: 0.025
  use_gait: false
  use_gyro: false
  gyro_noise_dps: 2.0
  gyro_bias_sigma_dps: 5.0
  gyro_bias_drift_dps: 0.1
ground_fit:
  contamination: 0.6
  confidence: 0.995
  inlier_tolerance_m: 0.03
  min_inlier_share: 0.4
  min_points: 80
  max_points: 2000
  region_distance_m: 1.4
  max_height_change_m: 0.02
  max_tilt_change_deg: 12.0
  max_roll_change_deg: 10.0
  near_floor_share: 0.3
gait: {window_s: 5.0, min_frequency_hz: 0.5, max_frequency_hz: 1.6, frequency_step_hz: 0.01,
       pitch_harmonic: 1, min_explained_share: 0.6, still_amplitude_deg: 0.5,
       fit_interval_s: 0.1, max_rate_hz: 400.0}
frozen: {same_change_grey: 0.2, moving_after_s: 0.8, still_after_s: 12.0, moving_rate_dps: 5.0}
calibration_check: {enabled: false, interval_s: 2.0, warmup_frames: 3, window_s: 20.0,
                    correct: false, max_correction_px: 1.5, min_samples: 200,
                    floor_bias_share: 0.5}
arbiter: {confirm_k: 2, confirm_n: 4, hold_s: 1.5, release_m: 5, fault_after_s: 2.5,
          obstacle_distance_m: 1.5, stairs_distance_m: 2.5, dark_grey_level: 12.5, still_after_s: 5.0, still_distance_m: 0.2,
          notice_repeat_s: 30}
audio:
  enabled: false
  device: "plughw:1,0"
  sample_rate_hz: 48000
  period_ms: 5
  volume: 0.4
  safety_distance_m: 3
  near_tone_hz: 2000
  far_tone_hz: 400
  beep_s: 0.05
  danger_repeat_s: 0.25
  warning_repeat_s: 1.0
  obstacle_repeat_s: 0.7
  fault_repeat_s: 6
  speak: false
  phrase_cooldown_s: 10
  language: de
  danger_phrase: "Stufe"
  fault_phrase: Kamerafehler
  blind_phrase: "Keine Sicht"
  dark_phrase: zu dunkel
  stall_phrase: Systemfehler
  calibration_phrase: "Kalibrierung pruefen"
  stairs_up_phrase: "Treppe hoch"
  stairs_down_phrase: "Treppe runter"
  possible_stairs_phrase: "vielleicht Treppe"
  imu_lost_phrase: "Bewegungssensor weg"
haptics:
  enabled: false
  chip: /dev/gpiochip2
  left_line: 17
  centre_line: 18
  right_line: 27
  active_low: true
  pulse_s: 0.05
  near_period_s: 0.2
  far_period_s: 1.0
runtime: {queue_capacity: 4, opencv_threads: 2, stall_s: 5.0}
state: {row_correction_file: /var/lib/site/rows.yaml}
log: {level: debug}
)",
                                     "site.yaml");
  // clang-format off
  Config expected;
  expected.source = {.type = SourceType::kV4l2, .path = "/data/MH_01_easy",
                     .calibration_file = "cal/stereo rig.yaml", .realtime = false, .loop = true,
                     .keep_every_frame = true};
  expected.recording = {.pair_tolerance_ms = 5.5, .on_bad_frame = BadFramePolicy::kSkip};
  expected.camera = {.left_device = "/dev/v4l/by-path/left",
                     .right_device = "/dev/v4l/by-path/right", .layout = CameraLayout::kSideBySide,
                     .pixel_format = CameraPixelFormat::kMjpeg, .width_px = 752, .height_px = 360,
                     .fps = 20.0, .buffers = 6, .pair_tolerance_ms = 16.5, .frame_timeout_s = 0.8,
                     .reopen_max_s = 5.0};
  expected.depth = {.device = "Dummy", .width_px = 320, .height_px = 240, .fps = 15.0,
                    .focal_px = 262.5, .cx_px = 159.5, .cy_px = 119.5, .units_per_m = 1000.0,
                    .rgb_tolerance_ms = 10.0};
  expected.imu = {.enabled = true, .device = "bmi160", .rate_hz = 400.0, .trigger = "bmi160-dev0",
                  .timeout_s = 0.2, .camera_axes = "-y,-z,x"};
  expected.mount = {.camera_height_m = 1.1, .tilt_deg = 45.0, .roll_deg = -2.5};
  expected.rectifier = {.width_px = 640, .height_px = 480};
  expected.matcher = {.block_size_px = 9, .min_depth_m = 0.4, .max_depth_m = 8.5,
                      .uniqueness_ratio = 20, .texture_threshold = 20, .prefilter_cap = 63,
                      .speckle_window_px = 100, .speckle_range_px = 4};
  expected.matcher.engine = MatcherEngine::kOpenCvSgbm;
  expected.matcher.lr_max_diff_px = 2;
  expected.matcher.band_drop_m = 0.8;
  expected.matcher.band_rise_m = 0.4;
  expected.matcher.band_follow_drops = false;
  expected.dropoff = {.danger_distance_m = 1.2, .warning_distance_m = 2.0, .t_gl_margin_m = 0.05,
                      .t_gu_margin_m = 0.06, .t_rl = 0.03, .t_ru = 0.04, .min_valid_share = 0.5,
                      .histogram_bin_m = 0.02, .edge_row_share = 0.3, .corridor_half_width_m = 0.8,
                      .min_resolvable_px = 0.3};
  expected.accessible = {.enabled = false, .block_px = 24, .fine_block_px = 12,
                         .angle_tolerance_deg = 30.0, .gradient_ratio = 1.5,
                         .height_tolerance_m = 0.08, .min_valid_share = 0.4, .width_at_m = 1.2};
  expected.staircase = {.enabled = false, .every_n_frames = 3, .cell_px = 6, .max_range_m = 3.5,
                        .horizontal_deg = 10.0, .vertical_deg = 15.0, .level_tolerance_m = 0.03, .riser_min_m = 0.12,
                        .riser_max_m = 0.2, .riser_tolerance_m = 0.05, .min_step_width_m = 0.6,
                        .min_flight_width_m = 0.45,
                        .min_level_area_m2 = 0.02, .image_cue = false,
                        .image_cue_below_share = 0.2};
  expected.obstacles = {.enabled = false, .min_height_m = 0.15, .max_height_m = 1.8,
                        .max_range_m = 4.0, .sectors = 5, .field_deg = 50.0,
                        .min_area_m2 = 0.02};
  expected.ground = {.enabled = false, .height_noise_m = 0.008, .angle_noise_deg = 0.7,
                     .height_accel_mps2 = 2.0, .angle_accel_dps2 = 200.0, .rate_decay_s = 0.5, .gate_sigma = 5.0,
                     .lost_after_s = 2.0, .max_residual_ratio = 4.0,
                     .attitude_tolerance_deg = 5.0, .attitude_rate_dps = 80.0,
                     .near_floor_tolerance_m = 0.025, .use_gait = false,
                     .use_gyro = false, .gyro_noise_dps = 2.0, .gyro_bias_sigma_dps = 5.0,
                     .gyro_bias_drift_dps = 0.1};
  expected.ground_fit = {.contamination = 0.6, .confidence = 0.995, .inlier_tolerance_m = 0.03,
                         .min_inlier_share = 0.4, .min_points = 80, .max_points = 2000,
                         .region_distance_m = 1.4, .max_height_change_m = 0.02,
                         .max_tilt_change_deg = 12.0, .max_roll_change_deg = 10.0,
                         .near_floor_share = 0.3};
  expected.gait = {.window_s = 5.0, .min_frequency_hz = 0.5, .max_frequency_hz = 1.6,
                   .frequency_step_hz = 0.01, .pitch_harmonic = 1, .min_explained_share = 0.6,
                   .still_amplitude_deg = 0.5, .fit_interval_s = 0.1, .max_rate_hz = 400.0};
  expected.arbiter = {.confirm_k = 2, .confirm_n = 4, .hold_s = 1.5, .release_m = 5,
                      .fault_after_s = 2.5, .obstacle_distance_m = 1.5, .stairs_distance_m = 2.5,
                      .dark_grey_level = 12.5, .still_after_s = 5.0,
                      .still_distance_m = 0.2, .notice_repeat_s = 30.0};
  expected.audio = {.enabled = false, .device = "plughw:1,0", .sample_rate_hz = 48000,
                    .period_ms = 5, .volume = 0.4, .safety_distance_m = 3.0,
                    .near_tone_hz = 2000.0, .far_tone_hz = 400.0, .beep_s = 0.05,
                    .danger_repeat_s = 0.25, .warning_repeat_s = 1.0, .obstacle_repeat_s = 0.7,
                    .fault_repeat_s = 6.0,
                    .speak = false, .phrase_cooldown_s = 10.0, .language = "de", .danger_phrase = "Stufe",
                    .fault_phrase = "Kamerafehler", .blind_phrase = "Keine Sicht",
                    .dark_phrase = "zu dunkel", .stall_phrase = "Systemfehler",
                    .calibration_phrase = "Kalibrierung pruefen",
                    .stairs_up_phrase = "Treppe hoch", .stairs_down_phrase = "Treppe runter",
                    .possible_stairs_phrase = "vielleicht Treppe",
                    .imu_lost_phrase = "Bewegungssensor weg"};
  expected.haptics = {.enabled = false, .chip = "/dev/gpiochip2", .left_line = 17,
                      .centre_line = 18, .right_line = 27, .active_low = true, .pulse_s = 0.05,
                      .near_period_s = 0.2, .far_period_s = 1.0};
  expected.frozen = {.same_change_grey = 0.2, .moving_after_s = 0.8, .still_after_s = 12.0,
                     .moving_rate_dps = 5.0};
  expected.calibration_check = {.enabled = false, .interval_s = 2.0, .warmup_frames = 3,
                                .window_s = 20.0, .correct = false, .max_correction_px = 1.5,
                                .min_samples = 200, .floor_bias_share = 0.5};
  expected.runtime = {.queue_capacity = 4, .opencv_threads = 2, .stall_s = 5.0};
  expected.state = {.row_correction_file = "/var/lib/site/rows.yaml"};
  expected.log = {.level = LogLevel::kDebug};
  // clang-format on
  expect_config_eq(config, expected);
  // Every field moved off its default.
  EXPECT_EQ(differing_fields(config, Config{}).size(), field_probes().size())
      << ::testing::PrintToString(differing_fields(config, Config{}));
}

TEST(ConfigLoad, AbsentKeysKeepDefaults) {
  const Config config = parse_config("mount:\n  tilt_deg: 30\nlog:\n", "site.yaml");
  EXPECT_EQ(config.mount.tilt_deg, 30.0);
  EXPECT_EQ(differing_fields(config, Config{}), std::vector<std::string>{"mount.tilt_deg"});
}

TEST(ConfigErrors, UnreadableFileIsNamed) {
  const std::string missing = ::testing::TempDir() + "stepguard-missing.yaml";
  try {
    load_config_file(missing);
    FAIL() << "loaded a missing file";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()), missing + ": cannot read: No such file or directory");
    ASSERT_EQ(error.issues().size(), 1u);
    EXPECT_EQ(error.issues()[0].line, 0);
  }
  EXPECT_THROW(load_config_file(::testing::TempDir()), ConfigError);
}

TEST(ConfigErrors, SyntaxErrorHasItsPosition) {
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: [35,\nlog:\n  level: info\n"),
            "site.yaml:4:8: end of sequence flow not found");
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: 35\n   camera_height_m: 1\n"),
            "site.yaml:3:19: illegal map value");
}

TEST(ConfigErrors, TopLevelMustBeAMap) {
  EXPECT_EQ(only_issue("- mount\n- log\n"),
            "site.yaml:1:1: the top level must be a map of sections, got a list");
  EXPECT_EQ(only_issue("hello\n"),
            "site.yaml:1:1: the top level must be a map of sections, got 'hello'");
}

TEST(ConfigErrors, UnknownSection) {
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: 30\nlidar:\n  x: 1\n"),
            "site.yaml:3:1: lidar: unknown section");
  EXPECT_EQ(only_issue("mout:\n  tilt_deg: 30\n"),
            "site.yaml:1:1: mout: unknown section; did you mean 'mount'?");
  EXPECT_EQ(only_issue("tilt_deg: 30\n"),
            "site.yaml:1:1: tilt_deg: unknown section; 'tilt_deg' is a key of section 'mount'");
}

TEST(ConfigErrors, UnknownKeyAtItsOwnMark) {
  EXPECT_EQ(only_issue("mount:\n  camera_height_m: 0.9\n  tilt_dg: 35\n"),
            "site.yaml:3:3: mount.tilt_dg: unknown key; did you mean 'tilt_deg'?");
  EXPECT_EQ(only_issue("mount:\n    colour: red\n"), "site.yaml:2:5: mount.colour: unknown key");
  EXPECT_EQ(only_issue("matcher:\n  tilt_deg: 35\n"),
            "site.yaml:2:3: matcher.tilt_deg: unknown key; did you mean 'mount.tilt_deg'?");
}

TEST(ConfigErrors, SectionMustBeAMap) {
  EXPECT_EQ(only_issue("mount: 0.78\n"),
            "site.yaml:1:8: mount: a section must be a map of keys, got '0.78'");
  EXPECT_EQ(only_issue("log:\n  - debug\n"),
            "site.yaml:2:3: log: a section must be a map of keys, got a list");
}

TEST(ConfigErrors, WrongTypes) {
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: steep\n"),
            "site.yaml:2:13: mount.tilt_deg: expects a real number, got 'steep'");
  EXPECT_EQ(only_issue("rectifier:\n  width_px: 320.5\n"),
            "site.yaml:2:13: rectifier.width_px: expects an integer, got '320.5'");
  EXPECT_EQ(only_issue("source:\n  loop: maybe\n"),
            "site.yaml:2:9: source.loop: expects true or false, got 'maybe'");
  EXPECT_EQ(only_issue("source:\n  loop: yes\n"),
            "site.yaml:2:9: source.loop: expects true or false, got 'yes'");
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: [30, 40]\n"),
            "site.yaml:2:13: mount.tilt_deg: expects a real number, got a list");
  EXPECT_EQ(only_issue("source:\n  path: {a: 1}\n"),
            "site.yaml:2:9: source.path: expects a path, got a map");
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: \"35\"\n"),
            "site.yaml:2:13: mount.tilt_deg: expects a real number, got the string \"35\"");
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: .inf\n"),
            "site.yaml:2:13: mount.tilt_deg: expects a real number, got '.inf'");
  EXPECT_EQ(only_issue("mount:\n  tilt_deg:\n  camera_height_m: 1\n"),
            "site.yaml:2:3: mount.tilt_deg: has no value");
}

TEST(ConfigErrors, OutOfRangeGivesRangeAndUnit) {
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: 120\n"),
            "site.yaml:2:13: mount.tilt_deg: 120 is out of range 0 .. 90 deg");
  EXPECT_EQ(only_issue("runtime:\n  queue_capacity: 0\n"),
            "site.yaml:2:19: runtime.queue_capacity: 0 is out of range 1 .. 16 frames");
  EXPECT_EQ(only_issue("matcher:\n  texture_threshold: 20000\n"),
            "site.yaml:2:22: matcher.texture_threshold: 20000 is out of range 0 .. 10000");
  EXPECT_EQ(only_issue("runtime:\n  queue_capacity: 99999999999999999999\n"),
            "site.yaml:2:19: runtime.queue_capacity: 99999999999999999999 is out of range 1 .. "
            "16 frames");
}

TEST(ConfigErrors, UnknownEnumNameListsTheAllowed) {
  EXPECT_EQ(only_issue("log:\n  level: verbose\n"),
            "site.yaml:2:10: log.level: unknown value 'verbose'; expected one of: debug, info, "
            "warning, error");
  EXPECT_EQ(only_issue("recording:\n  on_bad_frame: ignore\n"),
            "site.yaml:2:17: recording.on_bad_frame: unknown value 'ignore'; expected one of: "
            "fail, skip");
}

TEST(ConfigErrors, BlockSizeMustBeZeroOrOddFromFive) {
  EXPECT_EQ(only_issue("matcher:\n  block_size_px: 8\n"),
            "site.yaml:2:18: matcher.block_size_px: must be 0 (auto) or an odd number of at "
            "least 5, got 8");
  EXPECT_EQ(issues_of("matcher:\n  block_size_px: 3\n").size(), 1u);
  EXPECT_EQ(parse_config("matcher:\n  block_size_px: 5\n", "site.yaml").matcher.block_size_px, 5);
}

TEST(ConfigErrors, ImuAxesMustBeATurnOfTheAxes) {
  EXPECT_EQ(only_issue("imu:\n  camera_axes: \"x,x,z\"\n"),
            "site.yaml:2:16: imu.camera_axes: 'x,x,z': the IMU's x axis is named twice");
  EXPECT_EQ(only_issue("imu:\n  camera_axes: \"y,x,z\"\n"),
            "site.yaml:2:16: imu.camera_axes: 'y,x,z': a mirror image, not a turn of the axes "
            "(flip one sign)");
  EXPECT_EQ(parse_config("imu:\n  camera_axes: \"y,-x,z\"\n", "site.yaml").imu.camera_axes,
            "y,-x,z");
}

TEST(ConfigErrors, CrossRulesNameTheLaterKey) {
  EXPECT_EQ(only_issue("dropoff:\n  danger_distance_m: 1.5\n  warning_distance_m: 1.2\n"),
            "site.yaml:3:3: dropoff.warning_distance_m: must be greater than "
            "dropoff.danger_distance_m (1.5 m), got 1.2 m");
  // Only the earlier key is in the file: the issue points at it.
  EXPECT_EQ(only_issue("dropoff:\n  danger_distance_m: 1.69\n"),
            "site.yaml:2:3: dropoff.warning_distance_m: must be greater than "
            "dropoff.danger_distance_m (1.69 m), got 1.69 m");
  EXPECT_EQ(only_issue("arbiter:\n  confirm_k: 6\n"),
            "site.yaml:2:3: arbiter.confirm_n: must be at least arbiter.confirm_k (6 frames), "
            "got 5 frames");
  EXPECT_EQ(only_issue("matcher:\n  max_depth_m: 0.5\n"),
            "site.yaml:2:3: matcher.max_depth_m: must be greater than matcher.min_depth_m (0.8 "
            "m), got 0.5 m");
  EXPECT_EQ(parse_config("arbiter:\n  confirm_k: 5\n", "site.yaml").arbiter.confirm_k, 5);
  // A refused value is not also reported as a conflict with its default's neighbour.
  EXPECT_EQ(only_issue("dropoff:\n  danger_distance_m: 20\n"),
            "site.yaml:2:22: dropoff.danger_distance_m: 20 is out of range 0.1 .. 10 m");
}

TEST(ConfigErrors, DuplicateKeysAndSections) {
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: 30\n  tilt_deg: 40\n"),
            "site.yaml:3:3: mount.tilt_deg: duplicate key (first at line 2)");
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: 30\nlog:\n  level: info\nmount:\n  tilt_deg: 40\n"),
            "site.yaml:5:1: mount: duplicate section (first at line 1)");
}

TEST(ConfigErrors, SecondDocumentIsRefused) {
  EXPECT_EQ(only_issue("mount:\n  tilt_deg: 30\n---\nlog:\n  level: info\n"),
            "site.yaml:4:1: a second YAML document starts here; the configuration is one");
}

TEST(ConfigErrors, AllIssuesOfAFileAreCollected) {
  try {
    parse_config("mount:\n  tilt_deg: 120\n  tilt_dg: 1\nlog:\n  level: loud\n", "site.yaml");
    FAIL() << "loaded a broken file";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()),
              "site.yaml:2:13: mount.tilt_deg: 120 is out of range 0 .. 90 deg\n"
              "site.yaml:3:3: mount.tilt_dg: unknown key; did you mean 'tilt_deg'?\n"
              "site.yaml:5:10: log.level: unknown value 'loud'; expected one of: debug, info, "
              "warning, error");
    EXPECT_EQ(error.issues().size(), 3u);
  }
}

TEST(ConfigErrors, IssueFormat) {
  EXPECT_EQ(format_issue({"a.yaml", 2, 7, "mount.tilt_deg", "bad"}),
            "a.yaml:2:7: mount.tilt_deg: bad");
  EXPECT_EQ(format_issue({"a.yaml", 0, 0, "", "cannot read"}), "a.yaml: cannot read");
  EXPECT_EQ(format_issue({"command line", 0, 0, "log.level", "bad"}),
            "command line: log.level: bad");
}

TEST(ConfigOverride, SetsOneValue) {
  Config config;
  apply_override(config, "mount.tilt_deg=35");
  EXPECT_EQ(config.mount.tilt_deg, 35.0);
  apply_override(config, "source.path=/data/with space");
  apply_override(config, "log.level=debug");
  apply_override(config, "source.loop=true");
  EXPECT_EQ(config.source.path, "/data/with space");
  EXPECT_EQ(config.log.level, LogLevel::kDebug);
  EXPECT_TRUE(config.source.loop);
  EXPECT_EQ(
      differing_fields(config, Config{}),
      (std::vector<std::string>{"source.path", "source.loop", "mount.tilt_deg", "log.level"}));
}

TEST(ConfigOverride, ErrorsNameTheCommandLine) {
  EXPECT_EQ(override_error("mount.tilt_deg=steep"),
            "command line: mount.tilt_deg: expects a real number, got 'steep'");
  EXPECT_EQ(override_error("mount.tilt_deg=95"),
            "command line: mount.tilt_deg: 95 is out of range 0 .. 90 deg");
  EXPECT_EQ(override_error("mount.tilt_deg="),
            "command line: mount.tilt_deg: expects a real number, got nothing");
  EXPECT_EQ(override_error("mount.tilt_dg=3"),
            "command line: mount.tilt_dg: unknown key; did you mean 'mount.tilt_deg'?");
  EXPECT_EQ(override_error("tilt_deg=3"),
            "command line: tilt_deg: unknown key; did you mean 'mount.tilt_deg'?");
  EXPECT_EQ(override_error("mount.tilt_deg"),
            "command line: mount.tilt_deg: expected KEY=VALUE, e.g. mount.tilt_deg=35");
  EXPECT_EQ(override_error("matcher.block_size_px=6"),
            "command line: matcher.block_size_px: must be 0 (auto) or an odd number of at least "
            "5, got 6");
}

TEST(ConfigOverride, CrossRulesAreCheckedByValidate) {
  Config config;
  apply_override(config, "dropoff.danger_distance_m=2");
  try {
    validate(config, "command line");
    FAIL() << "validated warning_distance_m below danger_distance_m";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()),
              "command line: dropoff.warning_distance_m: must be greater than "
              "dropoff.danger_distance_m (2 m), got 1.69 m");
  }
  apply_override(config, "dropoff.warning_distance_m=3");
  EXPECT_NO_THROW(validate(config, "command line"));
}

TEST(ConfigOverride, AllOverrideIssuesAreCollected) {
  Config config;
  const std::vector<std::string> assignments = {"mount.tilt_deg=100", "log.level=loud",
                                                "arbiter.confirm_k=9", "runtime.queue_capacity=3"};
  try {
    apply_overrides(config, assignments);
    FAIL() << "applied broken overrides";
  } catch (const ConfigError& error) {
    ASSERT_EQ(error.issues().size(), 3u) << error.what();
    EXPECT_EQ(error.issues()[0].key, "mount.tilt_deg");
    EXPECT_EQ(error.issues()[1].key, "log.level");
    EXPECT_EQ(error.issues()[2].key, "arbiter.confirm_n");
  }
  EXPECT_EQ(config.runtime.queue_capacity, 3);
}

TEST(ConfigValidate, ChecksAConfigBuiltInCode) {
  Config config;
  config.rectifier.width_px = 10;
  config.matcher.block_size_px = 4;
  try {
    validate(config, "code");
    FAIL() << "validated an out-of-range width";
  } catch (const ConfigError& error) {
    EXPECT_EQ(std::string(error.what()),
              "code: rectifier.width_px: 10 is out of range 51 .. 1280 px\n"
              "code: matcher.block_size_px: must be 0 (auto) or an odd number of at least 5, "
              "got 4");
  }
}

}  // namespace
}  // namespace stepguard::config_test

namespace stepguard::config_test {
namespace {

TEST(ConfigLayers, ALaterFileOverridesOnlyTheKeysItSets) {
  const Config site = parse_config("mount:\n  camera_height_m: 0.9\n  tilt_deg: 40\n", "site.yaml");
  const Config layered =
      parse_config("mount:\n  tilt_deg: 35\ndropoff:\n  t_rl: 0.05\n", "trained.yaml", site);
  EXPECT_DOUBLE_EQ(layered.mount.camera_height_m, 0.9);
  EXPECT_DOUBLE_EQ(layered.mount.tilt_deg, 35.0);
  EXPECT_DOUBLE_EQ(layered.dropoff.t_rl, 0.05);
  EXPECT_DOUBLE_EQ(layered.dropoff.t_ru, Config{}.dropoff.t_ru);
}

}  // namespace
}  // namespace stepguard::config_test
