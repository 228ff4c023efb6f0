#include "drivers/row_correction_file.h"

#include <sys/stat.h>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include <yaml-cpp/yaml.h>

#include "drivers/file_io.h"

namespace stepguard {

namespace {

constexpr std::size_t kMaxCorrectionBytes = 4096;
// A kept correction beyond this is no correction the check would have made.
constexpr double kMaxKeptPx = 50.0;

void hash_bytes(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h = (h ^ p[i]) * 1099511628211ULL;  // FNV-1a
  }
}

void hash_matrix(std::uint64_t& h, const double* values, int n) {
  for (int i = 0; i < n; ++i) {
    hash_bytes(h, &values[i], sizeof(double));
  }
}

}  // namespace

std::string calibration_identity(const StereoCalibration& c) {
  std::uint64_t h = 14695981039346656037ULL;
  hash_matrix(h, c.left.K.val, 9);
  hash_matrix(h, c.right.K.val, 9);
  for (const std::vector<double>* d : {&c.left.D, &c.right.D}) {
    hash_matrix(h, d->data(), static_cast<int>(d->size()));
  }
  hash_matrix(h, c.R.val, 9);
  hash_matrix(h, c.T.val, 3);
  const int size[2] = {c.image_size.width, c.image_size.height};
  hash_bytes(h, size, sizeof size);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

void write_row_correction(const std::string& path, const std::string& calibration_id,
                          const RowOffsetModel& correction) {
  char text[512];
  std::snprintf(text, sizeof text,
                "# stepguard's online row correction (calibration_check), kept between runs.\n"
                "# dy(u, v) = shift_px + rotation * (u - cx) + scale * (v - cy), camera pixels.\n"
                "calibration: \"%s\"\n"
                "shift_px: %.17g\n"
                "rotation: %.17g\n"
                "scale: %.17g\n",
                calibration_id.c_str(), correction.shift_px, correction.rotation, correction.scale);
  write_file_atomically(path, text);
}

std::optional<RowOffsetModel> read_row_correction(const std::string& path,
                                                  const std::string& calibration_id,
                                                  std::string* why) {
  why->clear();
  struct stat info {};
  if (stat(path.c_str(), &info) != 0 && errno == ENOENT) {
    return std::nullopt;  // none kept yet
  }
  std::string bytes, error;
  if (!read_regular_file(path, kMaxCorrectionBytes, bytes, error)) {
    *why = error;
    return std::nullopt;
  }
  try {
    const YAML::Node root = YAML::Load(bytes);
    if (!root.IsMap()) {
      *why = path + ": not a map";
      return std::nullopt;
    }
    const auto id = root["calibration"];
    if (!id || !id.IsScalar() || id.as<std::string>() != calibration_id) {
      *why = path + ": kept for another calibration";
      return std::nullopt;
    }
    RowOffsetModel model;
    for (auto [key, value] :
         {std::pair{"shift_px", &model.shift_px}, std::pair{"rotation", &model.rotation},
          std::pair{"scale", &model.scale}}) {
      const YAML::Node node = root[key];
      if (!node || !node.IsScalar()) {
        *why = path + ": no " + key;
        return std::nullopt;
      }
      *value = node.as<double>();
      if (!std::isfinite(*value)) {
        *why = path + ": " + key + " is not a finite number";
        return std::nullopt;
      }
    }
    if (std::abs(model.shift_px) > kMaxKeptPx || std::abs(model.rotation) > 0.1 ||
        std::abs(model.scale) > 0.1) {
      *why = path + ": a correction beyond any the check makes";
      return std::nullopt;
    }
    return model;
  } catch (const YAML::Exception& e) {
    *why = path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
           ": " + e.msg;
    return std::nullopt;
  }
}

}  // namespace stepguard
