#include "daemon/tools/calibration_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <stdexcept>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>

#include "alerts/arbiter.h"
#include "daemon/service.h"
#include "daemon/tools/labelled_replay.h"
#include "drivers/replay_source.h"
#include "pipeline/evaluation/classification_metrics.h"
#include "pipeline/geometry/ground_geometry.h"
#include "pipeline/runtime/stereo_stages.h"

namespace stepguard {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

cv::Matx33d rotation_about_x(double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}

// Bilinear sample of a CV_32FC1 map; (x, y) clamped inside.
double sample(const cv::Mat& map, double x, double y) {
  x = std::clamp(x, 0.0, map.cols - 1.001);
  y = std::clamp(y, 0.0, map.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = map.ptr<float>(y0) + x0;
  const float* r1 = map.ptr<float>(y0 + 1) + x0;
  const double a = r0[0], b = r0[1], c = r1[0], d = r1[1];
  return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
}

void print_health(const CalibrationHealth& h, double t_s) {
  char floor[32] = "  n/a   ";
  if (h.floor_bias_px >= 0.0) {
    std::snprintf(floor, sizeof floor, "%5.3f px", h.floor_bias_px);
  }
  std::printf(
      "  %7.2f s  %-12.*s samples %5d  shift %+7.3f px  rotation %+7.4f deg  scale %+7.3f %%  "
      "max offset %6.3f px  scale bias %6.3f px  floor bias %s  (tolerates %.3f px)\n",
      t_s, static_cast<int>(to_string(h.state).size()), to_string(h.state).data(), h.samples,
      h.measured.shift_px, h.measured.rotation / kDegToRad, 100.0 * h.measured.scale,
      h.max_offset_px, h.scale_bias_px, floor, h.tolerance_px);
}

// One recording checked with one calibration: what the check said, and what the user was told.
struct FaultRun {
  ConfusionMatrix frames;
  std::optional<CalibrationHealth> at_10_s;  // the first look 10 s or more into the walk
  CalibrationHealth last;
  double notice_s = -1.0;    // first look that said kNeedsCheck, from the walk's start
  int false_alarm_cues = 0;  // danger or warning cues raised on frames labelled safe ...
  int false_alarm_cues_before_notice = 0;  // ... before the notice
  double walk_s = 0.0;
};

FaultRun run_fault(const Config& config, const std::string& dir,
                   const StereoCalibration& calibration) {
  FaultRun run;
  Arbiter arbiter(config.arbiter);
  std::int64_t first_t = -1;
  std::uint32_t checks = 0;
  replay_labelled(
      config, dir,
      [&](const LabelledFrame& f) {
        if (first_t < 0) {
          first_t = f.report.t_ns;
        }
        const double t_s = static_cast<double>(f.report.t_ns - first_t) * 1e-9;
        run.walk_s = t_s;
        const CalibrationHealth& h = f.report.calibration;
        if (h.checks != checks) {
          checks = h.checks;
          run.last = h;
          if (!run.at_10_s && t_s >= 10.0) {
            run.at_10_s = h;
          }
          if (run.notice_s < 0.0 && h.state == CalibrationState::kNeedsCheck) {
            run.notice_s = t_s;
          }
        }
        if (f.labelled) {
          run.frames.add(f.label, f.report.dropoff.state);
        }
        if (const auto event = arbiter.update(f.report, f.report.t_mono_ns)) {
          const bool alarm = event->cue == Cue::kDanger || event->cue == Cue::kWarning;
          if (alarm && f.labelled && f.label == DropOffState::kSafe) {
            ++run.false_alarm_cues;
            run.false_alarm_cues_before_notice += run.notice_s < 0.0 ? 1 : 0;
          }
        }
      },
      &calibration);
  return run;
}

double share(std::uint64_t part, std::uint64_t whole) {
  return whole == 0 ? std::nan("") : static_cast<double>(part) / static_cast<double>(whole);
}

int run_faults(const Config& config, const CalibrationCheckRequest& request) {
  int failed = 0;
  for (const std::string& dir : request.recordings) {
    SourceParams source = config.source;
    source.path = dir;
    if (!request.calibration.empty()) {
      source.calibration_file = request.calibration;
    }
    const StereoCalibration truth = calibration_for(source);
    // The truth below takes the recorded rig as rectified already (a rendered walk's): a
    // point at raw left (x, y) at raw right (x - d, y). A real rig's would need its own maps.
    const bool rectified =
        cv::norm(truth.left.K, truth.right.K, cv::NORM_INF) < 1e-9 &&
        cv::norm(truth.R, cv::Matx33d::eye(), cv::NORM_INF) < 1e-9 &&
        std::abs(truth.T[1]) < 1e-12 && std::abs(truth.T[2]) < 1e-12 &&
        std::all_of(truth.left.D.begin(), truth.left.D.end(), [](double k) { return k == 0.0; }) &&
        std::all_of(truth.right.D.begin(), truth.right.D.end(), [](double k) { return k == 0.0; });
    if (!rectified) {
      throw std::invalid_argument(dir +
                                  ": --faults needs a rectified rig (a rendered walk's): "
                                  "the truth of a made-wrong calibration is computed against it");
    }
    Config off = config;
    off.calibration_check.enabled = false;
    std::printf("stepguard calibrate check --faults: %s at %dx%d (corrects up to %.2f px)\n",
                dir.c_str(), config.rectifier.width_px, config.rectifier.height_px,
                config.calibration_check.max_correction_px);
    std::printf("  %-22s %8s %8s %8s  %-12s %9s %9s %8s %8s %9s %6s  %s\n", "fault", "truth px",
                "meas px", "error", "verdict", "fd off", "fd on", "rec off", "rec on", "notice s",
                "cues", "result");
    for (const CalibrationDrift& fault : calibration_drift_cases()) {
      const StereoCalibration used = apply_drift(truth, fault);
      const RowOffsetModel true_model = true_row_offsets(truth, used, config.mount);
      const double truth_px = true_model.max_abs_px(truth.image_size);
      const FaultRun without = run_fault(off, dir, used);
      const FaultRun with = run_fault(config, dir, used);
      const CalibrationHealth& measured = with.at_10_s ? *with.at_10_s : with.last;
      const double error = std::abs(measured.max_offset_px - truth_px);
      const BinaryCounts on = with.frames.danger_vs_safe();
      const BinaryCounts off_counts = without.frames.danger_vs_safe();
      const double fd_on = share(on.fp, on.fp + on.tn);
      const double fd_off = share(off_counts.fp, off_counts.fp + off_counts.tn);
      const double recall_on = share(on.tp, on.tp + on.fn);
      const double recall_off = share(off_counts.tp, off_counts.tp + off_counts.fn);
      // The bar: measured within 0.1 px or 20 %; up to the correctable offset, false
      // danger at most 1 %; beyond it, the notice within 10 s and no false alarm before it.
      const bool measured_ok = error <= std::max(0.1, 0.2 * truth_px);
      const bool correctable = truth_px <= config.calibration_check.max_correction_px;
      const bool outcome_ok = correctable ? !(fd_on > 0.01)
                                          : with.notice_s >= 0.0 && with.notice_s <= 10.0 &&
                                                with.false_alarm_cues_before_notice == 0;
      const bool ok = measured_ok && outcome_ok;
      failed += ok ? 0 : 1;
      const auto rate = [](double r) {
        char text[16] = "-";
        if (!std::isnan(r)) {
          std::snprintf(text, sizeof text, "%.4f", r);
        }
        return std::string(text);
      };
      std::printf("  %-22s %8.3f %8.3f %8.3f  %-12.*s %9s %9s %8s %8s %9.2f %6d  %s\n",
                  fault.name().c_str(), truth_px, measured.max_offset_px, error,
                  static_cast<int>(to_string(with.last.state).size()),
                  to_string(with.last.state).data(), rate(fd_off).c_str(), rate(fd_on).c_str(),
                  rate(recall_off).c_str(), rate(recall_on).c_str(), with.notice_s,
                  with.false_alarm_cues_before_notice, ok ? "ok" : "MISSED");
    }
    std::printf(
        "  (truth/meas px: the rows' largest offset over the view; fd: false danger on safe "
        "frames, check off/on; rec: danger recall; notice s: first \"calibration check "
        "needed\", -1 none; cues: false danger or warning cues before it)\n");
  }
  return failed == 0 ? 0 : 1;
}

int run_check(const Config& config, const CalibrationCheckRequest& request) {
  for (const std::string& dir : request.recordings) {
    SourceParams source = config.source;
    source.path = dir;
    if (!request.calibration.empty()) {
      source.calibration_file = request.calibration;
    }
    const StereoCalibration calibration = calibration_for(source);
    ReplaySource replay(
        dir, config.recording,
        ReplayOptions{false, false, static_cast<std::uint64_t>(std::max(0, request.max_frames))});
    StereoStages stages(pipeline_params(config, calibration));
    StereoFrame frame;
    DisparityFrame disparity;
    HazardReport report;
    std::printf("stepguard calibrate check: %s at %dx%d, one look every %.2f s\n", dir.c_str(),
                config.rectifier.width_px, config.rectifier.height_px,
                config.calibration_check.interval_s);
    std::uint32_t checks = 0;
    std::int64_t first_t = -1;
    while (replay.read(frame)) {
      stages.match(frame, disparity);
      stages.perceive(disparity, report);
      first_t = first_t < 0 ? frame.t_ns : first_t;
      if (report.calibration.checks != checks) {
        checks = report.calibration.checks;
        print_health(report.calibration, static_cast<double>(frame.t_ns - first_t) * 1e-9);
      }
    }
    const CalibrationHealth& h = report.calibration;
    std::printf(
        "  verdict: %.*s after %u looks: rows off by up to %.3f px (shift %+.3f px, "
        "rotation %+.4f deg, scale %+.3f %%), correction in force %+.3f px\n",
        static_cast<int>(to_string(h.state).size()), to_string(h.state).data(), h.checks,
        h.max_offset_px, h.measured.shift_px, h.measured.rotation / kDegToRad,
        100.0 * h.measured.scale, stages.row_correction().shift_px);
  }
  return 0;
}

}  // namespace

std::string CalibrationDrift::name() const {
  char text[64];
  switch (kind) {
    case Kind::kNone:
      return "none";
    case Kind::kVerticalOffset:
      std::snprintf(text, sizeof text, "vertical %.2f px", amount);
      return text;
    case Kind::kBaselineRotation:
      std::snprintf(text, sizeof text, "rotation %.2f deg", amount);
      return text;
    case Kind::kFocalMismatch:
      std::snprintf(text, sizeof text, "focal %.1f %%", 100.0 * amount);
      return text;
  }
  return "none";
}

std::vector<CalibrationDrift> calibration_drift_cases() {
  using K = CalibrationDrift::Kind;
  return {{K::kNone, 0.0},
          {K::kVerticalOffset, 0.25},
          {K::kVerticalOffset, 0.5},
          {K::kVerticalOffset, 1.0},
          {K::kVerticalOffset, 2.0},
          {K::kVerticalOffset, 3.0},
          {K::kBaselineRotation, 0.1},
          {K::kBaselineRotation, 0.5},
          {K::kBaselineRotation, 1.0},
          {K::kFocalMismatch, 0.005},
          {K::kFocalMismatch, 0.01},
          {K::kFocalMismatch, 0.02}};
}

StereoCalibration apply_drift(const StereoCalibration& calibration, const CalibrationDrift& fault) {
  StereoCalibration used = calibration;
  switch (fault.kind) {
    case CalibrationDrift::Kind::kNone:
      break;
    case CalibrationDrift::Kind::kVerticalOffset:
      used.right.K(1, 2) -= fault.amount;
      break;
    case CalibrationDrift::Kind::kBaselineRotation:
      used.R = rotation_about_x(fault.amount * kDegToRad) * used.R;
      break;
    case CalibrationDrift::Kind::kFocalMismatch:
      used.right.K(0, 0) *= 1.0 + fault.amount;
      used.right.K(1, 1) *= 1.0 + fault.amount;
      break;
  }
  return used;
}

RowOffsetModel true_row_offsets(const StereoCalibration& truth, const StereoCalibration& used,
                                const Mount& mount) {
  const cv::Size size = used.image_size;
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(used.left.K, used.left.D, used.right.K, used.right.D, size, used.R, used.T, R1,
                    R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0.0, size);
  cv::Mat lx, ly, rx, ry;
  cv::initUndistortRectifyMap(used.left.K, used.left.D, R1, P1, size, CV_32FC1, lx, ly);
  cv::initUndistortRectifyMap(used.right.K, used.right.D, R2, P2, size, CV_32FC1, rx, ry);
  const double cx = P1.at<double>(0, 2), cy = P1.at<double>(1, 2);
  // The true rig is rectified: a point at raw left (x, y) is at raw right (x - d, y).
  RectifiedGeometry true_geometry;
  true_geometry.size = size;
  true_geometry.fx_px = truth.left.K(0, 0);
  true_geometry.fy_px = truth.left.K(1, 1);
  true_geometry.cx_px = truth.left.K(0, 2);
  true_geometry.cy_px = truth.left.K(1, 2);
  true_geometry.baseline_m = std::abs(truth.T[0]);
  const DisparityPlane floor = floor_disparity_plane(mount, true_geometry);
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int gy = 0; gy < 12; ++gy) {
    for (int gx = 0; gx < 16; ++gx) {
      const double u = (gx + 0.5) * size.width / 16.0;
      const double v = (gy + 0.5) * size.height / 12.0;
      const double xl = sample(lx, u, v), yl = sample(ly, u, v);
      const double d = std::max(1.0, floor.at(xl, yl));
      const double xr = xl - d, yr = yl;
      // Where the used rectification puts (xr, yr) of the right view: Newton on its map.
      double ur = u - d, vr = v;
      for (int it = 0; it < 20; ++it) {
        const double ex = sample(rx, ur, vr) - xr, ey = sample(ry, ur, vr) - yr;
        const double h = 0.5;
        const double a = (sample(rx, ur + h, vr) - sample(rx, ur - h, vr)) / (2 * h);
        const double b = (sample(rx, ur, vr + h) - sample(rx, ur, vr - h)) / (2 * h);
        const double c = (sample(ry, ur + h, vr) - sample(ry, ur - h, vr)) / (2 * h);
        const double e = (sample(ry, ur, vr + h) - sample(ry, ur, vr - h)) / (2 * h);
        const double det = a * e - b * c;
        if (std::abs(det) < 1e-9) {
          break;
        }
        ur -= (e * ex - b * ey) / det;
        vr -= (-c * ex + a * ey) / det;
      }
      // Only where the point is in the right view, and the map was inverted.
      const double miss = std::hypot(sample(rx, ur, vr) - xr, sample(ry, ur, vr) - yr);
      if (ur < 1.0 || ur > size.width - 2.0 || vr < 1.0 || vr > size.height - 2.0 ||
          !(miss < 0.01)) {
        continue;
      }
      const Eigen::Vector3d x(1.0, u - cx, v - cy);
      normal += x * x.transpose();
      rhs += (vr - v) * x;
    }
  }
  const Eigen::Vector3d m = normal.ldlt().solve(rhs);
  return {m[0], m[1], m[2]};
}

int run_calibrate_check(const Config& config, const CalibrationCheckRequest& request) {
  apply_process_settings(config);
  if (request.recordings.empty()) {
    throw std::invalid_argument("calibrate check: name a recording");
  }
  return request.faults ? run_faults(config, request) : run_check(config, request);
}

}  // namespace stepguard
