#include "tools/scenegen/sequence.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "tools/scenegen/imu.h"
#include "tools/scenegen/labels.h"
#include "tools/scenegen/motion.h"
#include "tools/scenegen/render.h"
#include "tools/scenegen/scene_yaml.h"

namespace stepguard::scenegen {

namespace fs = std::filesystem;

namespace {

std::string number_text(double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, result.ptr);
}

std::string fixed(double v, int decimals) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::fixed, decimals);
  return std::string(buf, result.ptr);
}

void make_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    throw OutputError("cannot create directory " + dir.string() + ": " + ec.message());
  }
}

std::ofstream open_out(const fs::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw OutputError("cannot write " + path.string());
  }
  return out;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out = open_out(path);
  out << text;
  if (!out.flush()) {
    throw OutputError("cannot write " + path.string());
  }
}

// An image in the format its extension names.
void write_image(const fs::path& path, const cv::Mat& image, const std::vector<int>& params) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image, params);
  } catch (const cv::Exception& e) {
    throw OutputError("cannot write " + path.string() + ": " + e.what());
  }
  if (!ok) {
    throw OutputError("cannot write " + path.string());
  }
}

void write_png(const fs::path& path, const cv::Mat& image) {
  // Fast compression: the noise-like texture barely compresses and the time is better
  // spent rendering.
  write_image(path, image, {cv::IMWRITE_PNG_COMPRESSION, 1});
}

// A camera view: PNG, as EuRoC and TUM store them, or binary PGM (OpenCV's PxM encoder
// writes P5), which a replay reads without decoding: the walks the integration tests replay
// hundreds of times spent most of their replay time in inflate and PNG's row filters.
std::string write_view(const fs::path& stem, const cv::Mat& image, bool pgm) {
  const std::string extension = pgm ? ".pgm" : ".png";
  fs::path path = stem;
  path += extension;
  if (pgm) {
    write_image(path, image, {});
  } else {
    write_png(path, image);
  }
  return extension;
}

cv::Mat disparity_png(const cv::Mat& disparity) {
  cv::Mat out;
  disparity.convertTo(out, CV_16U, 256.0);  // rounds; 0 stays "no surface"
  return out;
}

// Seconds with nine decimals: TUM's format (its files carry six), exact in nanoseconds.
std::string tum_seconds(std::int64_t t_ns) {
  std::string frac = std::to_string(t_ns % 1'000'000'000);
  return std::to_string(t_ns / 1'000'000'000) + "." + std::string(9 - frac.size(), '0') + frac;
}

// The rig at t_s into the walk: over the floor under its foot point, turned and lifted by
// the walking motion.
CameraPose rig_pose_at(const Scene& scene, const Renderer& renderer, double foot_x_m, double t_s) {
  CameraPose pose = renderer.pose_at(foot_x_m, walk_z_at(scene.walk, t_s));
  const MotionOffset motion = motion_at(scene, t_s);
  pose.position.y += motion.height_m;
  pose.tilt_deg += motion.tilt_deg;
  pose.roll_deg += motion.roll_deg;
  return pose;
}

}  // namespace

cv::Mat tum_depth_image(const cv::Mat& disparity, double focal_px, double baseline_m,
                        std::uint64_t seed) {
  constexpr double kSensorFocalBaseline = 580.0 * 0.075;
  constexpr double kStepPx = 1.0 / 8.0;
  constexpr double kNoisePx = 1.0 / 16.0;
  constexpr double kUnitsPerM = 5000.0;
  cv::RNG rng(seed);
  cv::Mat depth(disparity.size(), CV_16UC1, cv::Scalar(0));
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    auto* out = depth.ptr<std::uint16_t>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      if (d[x] <= 0.0F) {
        continue;
      }
      const double z = focal_px * baseline_m / static_cast<double>(d[x]);
      const double measured =
          std::round((kSensorFocalBaseline / z + rng.gaussian(kNoisePx)) / kStepPx) * kStepPx;
      const double z_measured = measured > 0.0 ? kSensorFocalBaseline / measured : 0.0;
      if (z_measured >= 0.5 && z_measured <= 5.0) {
        out[x] = static_cast<std::uint16_t>(std::lround(z_measured * kUnitsPerM));
      }
    }
  }
  return depth;
}

std::string sensor_yaml(const Scene& scene, int camera) {
  const Rig& rig = scene.rig;
  const double tx = camera == 0 ? 0.0 : rig.baseline_m;
  std::ostringstream out;
  out << "# General sensor definitions.\n"
      << "sensor_type: camera\n"
      << "comment: stepguard-scenegen synthetic cam" << camera
      << (camera == 0 ? " (left)" : " (right)") << ", ideal rectified pinhole\n\n"
      << "# Sensor extrinsics wrt. the body-frame (the body frame is cam0's).\n"
      << "T_BS:\n"
      << "  cols: 4\n"
      << "  rows: 4\n"
      << "  data: [1.0, 0.0, 0.0, " << number_text(tx) << ",\n"
      << "         0.0, 1.0, 0.0, 0.0,\n"
      << "         0.0, 0.0, 1.0, 0.0,\n"
      << "         0.0, 0.0, 0.0, 1.0]\n\n"
      << "# Camera specific definitions.\n"
      << "rate_hz: " << number_text(rig.rate_hz) << "\n"
      << "resolution: [" << rig.width << ", " << rig.height << "]\n"
      << "camera_model: pinhole\n"
      << "intrinsics: [" << number_text(rig.focal_px) << ", " << number_text(rig.focal_px) << ", "
      << number_text(rig.cx()) << ", " << number_text(rig.cy()) << "] #fu, fv, cu, cv\n"
      << "distortion_model: radial-tangential\n"
      << "distortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n";
  return out.str();
}

SequenceSummary write_sequence(const Scene& scene, const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  validate(scene);
  const Renderer renderer(scene);
  const std::vector<FrameTruth> truth = walk_truth(scene, renderer.terrain());

  const fs::path root(out_dir);
  const fs::path cam0 = root / "mav0" / "cam0";
  const fs::path cam1 = root / "mav0" / "cam1";
  const fs::path gt = root / "ground_truth" / "disparity";
  make_dir(cam0 / "data");
  make_dir(cam1 / "data");
  if (scene.output.ground_truth) {
    make_dir(gt);
  }
  write_text(cam0 / "sensor.yaml", sensor_yaml(scene, 0));
  write_text(cam1 / "sensor.yaml", sensor_yaml(scene, 1));
  write_text(root / "scene.yaml", scene_to_yaml(scene));

  std::ofstream csv0 = open_out(cam0 / "data.csv");
  std::ofstream csv1 = open_out(cam1 / "data.csv");
  std::ofstream labels = open_out(root / "labels.csv");
  csv0 << "#timestamp [ns],filename\n";
  csv1 << "#timestamp [ns],filename\n";
  labels << "#timestamp [ns],frame,label,edge_distance_m\n";
  // The rig's pose over the floor under the walker, frame by frame (what ground tracking
  // should find).
  make_dir(root / "ground_truth");
  std::ofstream mounts = open_out(root / "ground_truth" / "mount.csv");
  mounts << "#timestamp [ns],camera_height_m,tilt_deg,roll_deg\n";

  const bool tum = scene.output.tum_rgbd;
  std::ofstream rgb_txt, depth_txt;
  if (tum) {
    make_dir(root / "rgb");
    make_dir(root / "depth");
    rgb_txt = open_out(root / "rgb.txt");
    depth_txt = open_out(root / "depth.txt");
    rgb_txt << "# color images\n# file: '" << scene.name << "'\n# timestamp filename\n";
    depth_txt << "# depth maps\n# file: '" << scene.name << "'\n# timestamp filename\n";
  }

  const std::vector<int>& omitted = scene.output.omit_right_frames;
  SequenceSummary summary;
  for (const FrameTruth& frame : truth) {
    const double t_s = static_cast<double>(frame.t_ns - kFirstTimestampNs) * 1e-9;
    CameraPose pose = renderer.pose_at(frame.foot_x_m, frame.foot_z_m);
    const MotionOffset motion = motion_at(scene, t_s);
    pose.position.y += motion.height_m;
    pose.tilt_deg += motion.tilt_deg;
    pose.roll_deg += motion.roll_deg;
    // A moving rig is rendered where it is while each row is exposed (motion blur and
    // rolling shutter, scene.impairments); a still one at the frame's pose.
    const PoseAtOffset pose_during = [&scene, &renderer, &frame, &pose, t_s](double dt_s) {
      return dt_s == 0.0 ? pose : rig_pose_at(scene, renderer, frame.foot_x_m, t_s + dt_s);
    };
    const StereoPair pair = renderer.render(pose_during, static_cast<std::uint64_t>(frame.index));
    const std::string t0 = std::to_string(frame.t_ns);
    const bool pgm = scene.output.pgm_views;
    csv0 << t0 << ',' << t0 << write_view(cam0 / "data" / t0, pair.left, pgm) << '\n';
    if (std::find(omitted.begin(), omitted.end(), frame.index) == omitted.end()) {
      const std::string t1 = std::to_string(frame.t_ns + scene.output.right_offset_ns);
      csv1 << t1 << ',' << t1 << write_view(cam1 / "data" / t1, pair.right, pgm) << '\n';
      ++summary.right_frames;
    }
    if (scene.output.ground_truth) {
      write_png(gt / (t0 + ".png"), disparity_png(pair.disparity));
    }
    if (tum) {
      const std::string t = tum_seconds(frame.t_ns);
      const std::string rgb = write_view(root / "rgb" / t, pair.left, pgm);
      write_png(root / "depth" / (t + ".png"),
                tum_depth_image(pair.disparity, scene.rig.focal_px, scene.rig.baseline_m,
                                scene.seed * 1'000'003U + static_cast<std::uint64_t>(frame.index)));
      rgb_txt << t << " rgb/" << t << rgb << '\n';
      depth_txt << t << " depth/" << t << ".png\n";
    }
    mounts << t0 << ',' << fixed(scene.rig.camera_height_m + motion.height_m, 5) << ','
           << fixed(pose.tilt_deg, 4) << ',' << fixed(pose.roll_deg, 4) << '\n';
    labels << t0 << ',' << frame.index << ',' << to_string(frame.label) << ','
           << (frame.edge_distance_m ? fixed(*frame.edge_distance_m, 4) : std::string("-1"))
           << '\n';
    ++summary.frames;
    switch (frame.label) {
      case Label::kSafe:
        ++summary.safe;
        break;
      case Label::kWarning:
        ++summary.warning;
        break;
      case Label::kDanger:
        ++summary.danger;
        break;
    }
  }
  if (scene.imu.rate_hz > 0.0 && !truth.empty()) {
    write_imu(scene, truth.front().t_ns, truth.back().t_ns, (root / "mav0").string());
  }
  for (std::ofstream* out : {&csv0, &csv1, &labels, &rgb_txt, &depth_txt}) {
    if (out->is_open() && !out->flush()) {
      throw OutputError("cannot write the CSV files in " + out_dir);
    }
  }
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

std::string summary_line(const Scene& scene, const SequenceSummary& summary,
                         const std::string& out_dir) {
  std::ostringstream out;
  out << scene.name << ": " << summary.frames << " frames (" << summary.right_frames
      << " right), safe " << summary.safe << ", warning " << summary.warning << ", danger "
      << summary.danger << " -> " << out_dir << " (" << fixed(summary.seconds, 1) << " s)";
  return out.str();
}

}  // namespace stepguard::scenegen
