#include "drivers/euroc_writer.h"

#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "drivers/calibration_io.h"
#include "drivers/file_io.h"
#include "drivers/image_files.h"
#include "drivers/recording_error.h"

namespace stepguard {

namespace fs = std::filesystem;

namespace {

std::FILE* open_csv(const std::string& path, const char* header) {
  std::FILE* file = std::fopen(path.c_str(), "w");
  if (file == nullptr) {
    throw RecordingError(path + ": cannot create: " + std::strerror(errno));
  }
  std::fputs(header, file);
  return file;
}

void make_dir(const std::string& path) {
  std::error_code error;
  fs::create_directories(path, error);
  if (error) {
    throw RecordingError(path + ": cannot create: " + error.message());
  }
}

void write_text(const std::string& path, const std::string& text) {
  try {
    write_file_atomically(path, text);
  } catch (const std::runtime_error& e) {
    throw RecordingError(e.what());
  }
}

void flush_row(std::FILE* file, const std::string& path) {
  if (std::ferror(file) != 0 || std::fflush(file) != 0) {
    throw RecordingError(path + ": cannot write: " + std::strerror(errno));
  }
}

}  // namespace

std::string euroc_sensor_yaml(const StereoCalibration& calibration, int camera) {
  const CameraModel& model = camera == 0 ? calibration.left : calibration.right;
  if (model.D.size() != 4 && model.D.size() != 5) {
    throw RecordingError("sensor.yaml: the calibration has " + std::to_string(model.D.size()) +
                         " distortion terms; EuRoC's radial-tangential model holds 4 or 5 "
                         "(calibration.yaml keeps them all)");
  }
  // The body frame is cam0's; cam1 sits at the inverse of X1 = R X0 + T.
  cv::Matx44d t_bs = cv::Matx44d::eye();
  if (camera == 1) {
    const cv::Matx33d rt = calibration.R.t();
    const cv::Vec3d centre = -(rt * calibration.T);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        t_bs(r, c) = rt(r, c);
      }
      t_bs(r, 3) = centre[r];
    }
  }
  std::ostringstream out;
  out.precision(17);
  out << "# General sensor definitions.\nsensor_type: camera\ncomment: stepguard record cam"
      << camera << (camera == 0 ? " (left)" : " (right)") << "\n\n"
      << "# Sensor extrinsics wrt. the body-frame (the body frame is cam0's).\nT_BS:\n"
      << "  cols: 4\n  rows: 4\n  data: [";
  for (int i = 0; i < 16; ++i) {
    out << (i == 0 ? "" : ", ") << t_bs(i / 4, i % 4);
  }
  const cv::Matx33d& k = model.K;
  out << "]\n\n# Camera specific definitions.\nresolution: [" << calibration.image_size.width
      << ", " << calibration.image_size.height << "]\ncamera_model: pinhole\nintrinsics: ["
      << k(0, 0) << ", " << k(1, 1) << ", " << k(0, 2) << ", " << k(1, 2)
      << "] #fu, fv, cu, cv\ndistortion_model: radial-tangential\ndistortion_coefficients: [";
  for (std::size_t i = 0; i < model.D.size(); ++i) {
    out << (i == 0 ? "" : ", ") << model.D[i];
  }
  out << "]\n";
  return out.str();
}

EurocWriter::EurocWriter(const std::string& dir, const StereoCalibration& calibration)
    : dir_(dir), size_(calibration.image_size) {
  const std::string mav0 = dir_ + "/mav0";
  make_dir(mav0 + "/cam0/data");
  make_dir(mav0 + "/cam1/data");
  write_calibration_file(dir_ + "/calibration.yaml", calibration);
  const bool euroc_model = (calibration.left.D.size() == 4 || calibration.left.D.size() == 5) &&
                           (calibration.right.D.size() == 4 || calibration.right.D.size() == 5);
  if (euroc_model) {
    write_text(mav0 + "/cam0/sensor.yaml", euroc_sensor_yaml(calibration, 0));
    write_text(mav0 + "/cam1/sensor.yaml", euroc_sensor_yaml(calibration, 1));
  }
  cam0_csv_ = open_csv(mav0 + "/cam0/data.csv", "#timestamp [ns],filename\n");
  cam1_csv_ = open_csv(mav0 + "/cam1/data.csv", "#timestamp [ns],filename\n");
}

EurocWriter::~EurocWriter() {
  for (std::FILE* file : {cam0_csv_, cam1_csv_, imu_csv_}) {
    if (file != nullptr) {
      std::fclose(file);
    }
  }
}

void EurocWriter::write_image(const std::string& camera_dir, std::int64_t t_ns,
                              const cv::Mat& image) {
  const std::string path = camera_dir + "/data/" + std::to_string(t_ns) + ".png";
  const std::vector<std::uint8_t> png = encode_png(image);
  std::FILE* file = std::fopen(path.c_str(), "wb");
  const bool ok = file != nullptr && std::fwrite(png.data(), 1, png.size(), file) == png.size();
  const bool closed = file != nullptr && std::fclose(file) == 0;
  if (!ok || !closed) {
    throw RecordingError(path + ": cannot write: " + std::strerror(errno));
  }
}

void EurocWriter::write_pair(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right) {
  if (left.size() != size_ || right.size() != size_ || left.type() != CV_8UC1 ||
      right.type() != CV_8UC1) {
    throw RecordingError(dir_ + ": frame " + std::to_string(pairs_) +
                         " is not a pair of 8-bit grey images of the calibration's size");
  }
  if (t_ns <= last_t_ns_) {
    throw RecordingError(dir_ + ": frame " + std::to_string(pairs_) + " at " +
                         std::to_string(t_ns) + " ns does not follow " +
                         std::to_string(last_t_ns_));
  }
  // Images first, then the rows: a row is only ever written for an image that exists.
  write_image(dir_ + "/mav0/cam0", t_ns, left);
  write_image(dir_ + "/mav0/cam1", t_ns, right);
  std::fprintf(cam0_csv_, "%" PRId64 ",%" PRId64 ".png\n", t_ns, t_ns);
  std::fprintf(cam1_csv_, "%" PRId64 ",%" PRId64 ".png\n", t_ns, t_ns);
  flush_row(cam0_csv_, dir_ + "/mav0/cam0/data.csv");
  flush_row(cam1_csv_, dir_ + "/mav0/cam1/data.csv");
  last_t_ns_ = t_ns;
  ++pairs_;
}

void EurocWriter::set_imu(const cv::Matx33d& camera_from_imu, double rate_hz) {
  camera_from_imu_ = camera_from_imu;
  imu_rate_hz_ = rate_hz;
  imu_known_ = true;
}

void EurocWriter::write_imu(const ImuSample& s) {
  const std::string path = dir_ + "/mav0/imu0/data.csv";
  if (imu_csv_ == nullptr) {
    make_dir(dir_ + "/mav0/imu0");
    if (imu_known_) {
      // With cam0 as the body frame, the IMU's T_BS turns its axes into the camera's.
      std::ostringstream yaml;
      yaml.precision(17);  // a rotation read back must be one to 1e-6
      yaml << "# General sensor definitions.\nsensor_type: imu\ncomment: stepguard record imu0\n\n"
           << "# Sensor extrinsics wrt. the body-frame (the body frame is cam0's).\nT_BS:\n"
           << "  cols: 4\n  rows: 4\n  data: [";
      for (int i = 0; i < 16; ++i) {
        const int r = i / 4, c = i % 4;
        const double v = r < 3 && c < 3 ? camera_from_imu_(r, c) : (r == c ? 1.0 : 0.0);
        yaml << (i == 0 ? "" : ", ") << v;
      }
      yaml << "]\n";
      if (imu_rate_hz_ > 0.0) {
        yaml << "rate_hz: " << imu_rate_hz_ << "\n";
      }
      write_text(dir_ + "/mav0/imu0/sensor.yaml", yaml.str());
    }
    imu_csv_ = open_csv(path,
                        "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],"
                        "w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],"
                        "a_RS_S_z [m s^-2]\n");
  }
  std::fprintf(imu_csv_, "%" PRId64 ",%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t_ns, s.gyro_rad_s[0],
               s.gyro_rad_s[1], s.gyro_rad_s[2], s.accel_m_s2[0], s.accel_m_s2[1], s.accel_m_s2[2]);
  if (std::ferror(imu_csv_) != 0) {
    throw RecordingError(path + ": cannot write: " + std::strerror(errno));
  }
}

void EurocWriter::close() {
  const std::pair<std::FILE**, const char*> files[] = {{&cam0_csv_, "/mav0/cam0/data.csv"},
                                                       {&cam1_csv_, "/mav0/cam1/data.csv"},
                                                       {&imu_csv_, "/mav0/imu0/data.csv"}};
  for (const auto& [file, name] : files) {
    if (*file != nullptr) {
      // The indexes reach the disk before the recording is called written (its images
      // are not synced one by one: a card's fsync per frame would cost the frame rate).
      const bool synced = std::fflush(*file) == 0 && ::fsync(::fileno(*file)) == 0;
      const int sync_error = errno;
      const int result = std::fclose(*file);
      *file = nullptr;
      if (!synced || result != 0) {
        throw RecordingError(dir_ + name +
                             ": cannot close: " + std::strerror(synced ? errno : sync_error));
      }
    }
  }
}

}  // namespace stepguard
