#include "daemon/tools/worst_frames.h"

#include <algorithm>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

#include "drivers/image_files.h"
#include "pipeline/hazards/dropoff_classifier.h"

namespace stepguard {

namespace {

cv::Scalar colour_of(DropOffState state) {
  switch (state) {
    case DropOffState::kSafe:
      return {60, 170, 40};  // BGR
    case DropOffState::kWarning:
      return {0, 170, 255};
    case DropOffState::kDanger:
      return {40, 40, 220};
    default:
      return {150, 150, 150};
  }
}

// The rectified left image in grey, the disparity coloured over it where there is one
// (warm = near), the bands' first rows, and a border and caption in the decision's colour.
std::vector<unsigned char> thumbnail(const LabelledFrame& f) {
  const cv::Mat& left = f.stages.rectified_left();
  const int max_disparity16 =
      (f.stages.matcher().range().min_disparity_px + f.stages.matcher().range().num_disparities) *
      16;
  cv::Mat disparity8;
  f.disparity.disparity16.convertTo(disparity8, CV_8U, 255.0 / max_disparity16);
  cv::Mat coloured;
  cv::applyColorMap(disparity8, coloured, cv::COLORMAP_TURBO);
  cv::Mat image;
  cv::cvtColor(left, image, cv::COLOR_GRAY2BGR);
  const int min_valid16 = f.stages.matcher().range().min_disparity_px * 16;
  for (int r = 0; r < image.rows; ++r) {
    const auto* d = f.disparity.disparity16.ptr<std::int16_t>(r);
    const auto* c = coloured.ptr<cv::Vec3b>(r);
    auto* out = image.ptr<cv::Vec3b>(r);
    for (int x = 0; x < image.cols; ++x) {
      if (d[x] > min_valid16) {
        for (int k = 0; k < 3; ++k) {
          out[x][k] = static_cast<unsigned char>((out[x][k] + c[x][k]) / 2);
        }
      }
    }
  }
  // At least 320 px wide so that a 51x38 working image can still be looked at.
  const int scale = std::max(1, (320 + image.cols - 1) / image.cols);
  if (scale > 1) {
    cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_NEAREST);
  }
  const DropOffClassifier& c = f.stages.classifier();
  for (const auto& [row, name] : {std::pair{c.upper_first_row(), "upper band"},
                                  std::pair{c.lower_first_row(), "lower band"}}) {
    const int y = row * scale;
    cv::line(image, {0, y}, {image.cols - 1, y}, {255, 255, 255}, 1);
    cv::putText(image, name, {4, y + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 255, 255}, 1,
                cv::LINE_AA);
  }
  const DropOffState decided = f.report.dropoff.state;
  cv::rectangle(image, {0, 0}, {image.cols, 20}, {0, 0, 0}, cv::FILLED);
  const std::string caption =
      "label " + std::string(to_string(f.label)) + ", decided " + std::string(to_string(decided));
  cv::putText(image, caption, {6, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45, colour_of(decided), 1,
              cv::LINE_AA);
  cv::rectangle(image, {0, 0}, {image.cols - 1, image.rows - 1}, colour_of(decided), 3);
  const std::vector<std::uint8_t> png = encode_png(image);
  return {png.begin(), png.end()};
}

}  // namespace

double error_severity(DropOffState label, DropOffState decided) {
  using S = DropOffState;
  if (label == decided) {
    return 0.0;
  }
  if (label == S::kDanger) {
    return decided == S::kSafe ? 6.0 : decided == S::kUnknown ? 5.0 : 4.0;
  }
  if (label == S::kSafe) {
    return decided == S::kDanger ? 5.0 : decided == S::kWarning ? 3.0 : 1.0;
  }
  // Labelled warning.
  return decided == S::kSafe ? 3.0 : decided == S::kDanger ? 2.0 : 1.5;
}

WorstFrames::WorstFrames(std::size_t capacity, std::int64_t event_gap_ns)
    : capacity_(capacity), event_gap_ns_(event_gap_ns) {}

void WorstFrames::offer(const std::string& scene, const LabelledFrame& f) {
  if (!f.labelled || capacity_ == 0) {
    return;
  }
  const DropOffState decided = f.report.dropoff.state;
  const double base = error_severity(f.label, decided);
  if (base == 0.0) {
    return;
  }
  WorstFrame w;
  w.scene = scene;
  w.t_ns = f.frame.t_ns;
  w.label = f.label;
  w.decided = decided;
  w.lower_share_below = f.report.dropoff.lower_ratio;
  w.upper_share_below = f.report.dropoff.upper_ratio;
  // How confidently wrong: a missed drop-off with no pixel below the floor is worse than one
  // that nearly tipped; a false alarm with much of the floor "below" it is worse too.
  const bool said_hazard = decided == DropOffState::kDanger || decided == DropOffState::kWarning;
  const double share = decided == DropOffState::kDanger || f.label == DropOffState::kDanger
                           ? w.lower_share_below
                           : w.upper_share_below;
  w.severity = base + 0.99 * std::clamp(said_hazard ? share : 1.0 - share, 0.0, 1.0);

  // One frame per event: a worse frame of the same event replaces the kept one.
  for (auto it = frames_.begin(); it != frames_.end(); ++it) {
    if (it->scene == scene && std::llabs(it->t_ns - w.t_ns) < event_gap_ns_) {
      if (it->severity >= w.severity) {
        return;
      }
      frames_.erase(it);
      break;
    }
  }
  if (frames_.size() >= capacity_ && frames_.back().severity >= w.severity) {
    return;
  }
  w.png = thumbnail(f);
  frames_.insert(std::upper_bound(frames_.begin(), frames_.end(), w,
                                  [](const WorstFrame& a, const WorstFrame& b) {
                                    return a.severity > b.severity;
                                  }),
                 std::move(w));
  if (frames_.size() > capacity_) {
    frames_.pop_back();
  }
}

}  // namespace stepguard
