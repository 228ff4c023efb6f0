#include "tests/fuzz/fuzz_targets.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "config/config_error.h"
#include "config/config_loader.h"
#include "drivers/calibration_io.h"
#include "drivers/euroc_imu.h"
#include "drivers/euroc_index.h"
#include "drivers/image_files.h"
#include "drivers/jpeg_file.h"
#include "drivers/labels_csv.h"
#include "drivers/recording_error.h"
#include "drivers/row_correction_file.h"
#include "drivers/tum_index.h"
#include "pipeline/geometry/calibration_check.h"
#include "pipeline/stereo/stereo_rectifier.h"

namespace stepguard::fuzz {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void finding(const std::string& what) {
  std::fprintf(stderr, "fuzz finding: %s\n", what.c_str());
  std::abort();
}

// A folder of this process's own for the inputs the readers take as files.
const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("stepguard-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d / "mav0" / "cam0" / "data");
    fs::create_directories(d / "mav0" / "cam1" / "data");
    fs::create_directories(d / "mav0" / "imu0");
    return d;
  }();
  return dir;
}

void write(const fs::path& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr || std::fwrite(data, 1, size, file) != size || std::fclose(file) != 0) {
    finding("cannot write the scratch file " + path.string());
  }
}

// Geometry that loaded must be sound, and the rectifier must take it.
void check_loaded(const StereoCalibration& c, const std::string& from) {
  if (const auto fault = check_stereo_calibration(c)) {
    finding(from + " loaded a calibration the check refuses: " + fault->what);
  }
  if (c.image_size.area() > 1280 * 1024) {
    return;  // sound, but its remap tables would take the run's time
  }
  try {
    const StereoRectifier rectifier(c, RectifierParams{c.image_size.width, c.image_size.height});
    const RectifiedGeometry& g = rectifier.geometry();
    if (!std::isfinite(g.fx_px) || !std::isfinite(g.cx_px) || !std::isfinite(g.cy_px) ||
        !(g.baseline_m > 0.0) || !std::isfinite(g.baseline_m)) {
      finding(from + " gave a rectified geometry that is not finite");
    }
  } catch (const std::invalid_argument&) {
    // Sound numbers can still be no horizontal rig (cameras swapped): refused, by name.
  } catch (const cv::Exception& e) {
    finding(from + ": OpenCV raised on a calibration the check passed: " + e.what());
  }
}

}  // namespace

void image(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  cv::Mat out;
  std::string error;
  for (const GreyDepth depth : {GreyDepth::k8Bit, GreyDepth::kAsStored}) {
    if (decode_grey_image(bytes, depth, out, error) && (out.empty() || out.channels() != 1)) {
      finding("decode_grey_image succeeded with no grey image");
    }
  }
  const cv::Size expected(64, 48);
  if (decode_grey_image(bytes, GreyDepth::k8Bit, out, error, expected) && out.size() != expected) {
    finding("decode_grey_image gave another size than the expected one");
  }
  if (decode_jpeg_to_grey(bytes, out, error) && (out.empty() || out.type() != CV_8UC1)) {
    finding("decode_jpeg_to_grey succeeded with no grey image");
  }
}

void config(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Config loaded = parse_config(text, "fuzz.yaml");
    try {
      validate(loaded, "fuzz.yaml");
    } catch (const ConfigError& e) {
      finding(std::string("a config that loaded fails validation: ") + e.what());
    }
  } catch (const ConfigError&) {
    // Refused, by file, line and key: what a bad config must give.
  }
}

void csv(const std::uint8_t* data, std::size_t size) {
  const fs::path& dir = scratch();
  const fs::path mav0 = dir / "mav0";
  for (const fs::path& file : {mav0 / "cam0" / "data.csv", mav0 / "imu0" / "data.csv",
                               dir / "labels.csv", dir / "depth.txt"}) {
    write(file, data, size);
  }
  try {
    read_euroc_image_index((mav0 / "cam0").string());
  } catch (const RecordingError&) {
  }
  try {
    read_euroc_imu(mav0.string());
  } catch (const RecordingError&) {
  }
  try {
    read_labels_csv((dir / "labels.csv").string());
  } catch (const RecordingError&) {
  }
  try {
    read_tum_index(dir.string(), "depth.txt");
  } catch (const RecordingError&) {
  }
}

void calibration(const std::uint8_t* data, std::size_t size) {
  const fs::path& dir = scratch();
  const fs::path mav0 = dir / "mav0";
  // cam0's (and imu0's) sensor.yaml, then cam1's after a line "#cam1" (else the same).
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const std::size_t split = text.find("\n#cam1\n");
  const std::string_view first = text.substr(0, split);
  const std::string_view second = split == std::string_view::npos ? text : text.substr(split + 7);
  const auto bytes = [](std::string_view part) {
    return reinterpret_cast<const std::uint8_t*>(part.data());
  };
  write(mav0 / "cam0" / "sensor.yaml", bytes(first), first.size());
  write(mav0 / "imu0" / "sensor.yaml", bytes(first), first.size());
  write(mav0 / "cam1" / "sensor.yaml", bytes(second), second.size());
  try {
    check_loaded(read_euroc_calibration(mav0.string()), "read_euroc_calibration");
  } catch (const RecordingError&) {
  }
  try {
    if (const auto r = read_euroc_camera_from_imu(mav0.string())) {
      if (check_rotation(*r, 1e-5)) {
        finding("read_euroc_camera_from_imu gave no rotation");
      }
    }
  } catch (const RecordingError&) {
  }
  const fs::path file = dir / "calibration.yaml";
  write(file, data, size);
  try {
    check_loaded(read_calibration_file(file.string()), "read_calibration_file");
  } catch (const RecordingError&) {
  }
  // The same text as the service's kept row correction (drivers/row_correction_file.h), for
  // the calibration it names: it never throws, and what it gives is finite and bounded.
  std::string id;
  const std::size_t at = text.find("calibration: \"");
  if (at != std::string_view::npos) {
    id = std::string(text.substr(at + 14, 16));
  }
  std::string why;
  if (const auto kept = read_row_correction(file.string(), id, &why)) {
    if (!std::isfinite(kept->shift_px) || !std::isfinite(kept->rotation) ||
        !std::isfinite(kept->scale) || std::abs(kept->shift_px) > 50.0 ||
        std::abs(kept->rotation) > 0.1 || std::abs(kept->scale) > 0.1) {
      finding("read_row_correction gave a correction beyond its bounds");
    }
  }
}

Target target_named(std::string_view name) {
  if (name == "image")
    return &image;
  if (name == "config")
    return &config;
  if (name == "csv")
    return &csv;
  if (name == "calibration")
    return &calibration;
  return nullptr;
}

}  // namespace stepguard::fuzz
