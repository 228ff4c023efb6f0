#include "drivers/jpeg_file.h"

#include <cstdio>
#include <vector>

#include "drivers/image_files.h"
#include "drivers/jpeg_decoder.h"

namespace stepguard {

namespace {

// Larger than any camera the project reads: a corrupt header must not become a huge
// allocation (the limit drivers/image_files.cpp sets).
constexpr int kMaxSidePx = 16384;

}  // namespace

bool decode_jpeg_to_grey(std::span<const std::uint8_t> bytes, cv::Mat& out, std::string& error) {
  if (bytes.size() < 3 || bytes[0] != 0xFF || bytes[1] != 0xD8) {
    error = "not a JPEG file";
    return false;
  }
  JpegDecoder jpeg;
  cv::Size size;
  if (!jpeg.read_header(bytes, size, error)) {
    return false;
  }
  if (size.width <= 0 || size.height <= 0 || size.width > kMaxSidePx || size.height > kMaxSidePx) {
    error = "JPEG of " + std::to_string(size.width) + "x" + std::to_string(size.height) +
            " px is beyond the sizes read";
    return false;
  }
  out.create(size, CV_8UC1);
  if (!jpeg.decode(out, error)) {
    out.release();
    return false;
  }
  return true;
}

cv::Mat read_grey_picture(const std::string& path, std::string& error) {
  std::vector<std::uint8_t> bytes;
  if (!read_file_bytes(path, bytes, error)) {
    return {};
  }
  cv::Mat image;
  const bool jpeg = bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8;
  const bool decoded = jpeg ? decode_jpeg_to_grey(bytes, image, error)
                            : decode_grey_image(bytes, GreyDepth::k8Bit, image, error);
  return decoded ? image : cv::Mat();
}

}  // namespace stepguard
