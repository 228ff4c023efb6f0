#include "drivers/grey_converter.h"

#include <cstdio>
#include <cstring>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/device_error.h"
#include "drivers/jpeg_decoder.h"

namespace stepguard {

namespace {

std::string size_text(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

}  // namespace

GreyConverter::GreyConverter(CameraPixelFormat format, cv::Size frame_size)
    : format_(format), frame_size_(frame_size) {
  if (format_ == CameraPixelFormat::kMjpeg) {
    jpeg_ = std::make_unique<JpegDecoder>();
    whole_.create(frame_size_, CV_8UC1);
  }
}

GreyConverter::~GreyConverter() = default;

void GreyConverter::decode_jpeg(std::span<const std::uint8_t> data, cv::Mat& out) {
  cv::Size size;
  std::string error;
  if (!jpeg_->read_header(data, size, error)) {
    throw DeviceError("MJPEG frame cannot be decoded: " + error, false);
  }
  if (size != out.size()) {
    throw DeviceError("MJPEG frame cannot be decoded: JPEG is " + size_text(size) + ", not " +
                          size_text(out.size()),
                      false);
  }
  if (!jpeg_->decode(out, error)) {
    throw DeviceError("MJPEG frame cannot be decoded: " + error, false);
  }
}

void GreyConverter::convert(std::span<const std::uint8_t> data, std::size_t bytes_per_line,
                            cv::Mat& left, cv::Mat* right) {
  const int views = right != nullptr ? 2 : 1;
  const cv::Size view(frame_size_.width / views, frame_size_.height);
  if (left.size() != view || left.type() != CV_8UC1 ||
      (right != nullptr && (right->size() != view || right->type() != CV_8UC1))) {
    throw DeviceError("grey views are not " + size_text(view) + " 8-bit", false);
  }
  if (format_ == CameraPixelFormat::kMjpeg) {
    if (right == nullptr && left.isContinuous()) {
      decode_jpeg(data, left);
      return;
    }
    decode_jpeg(data, whole_);
    whole_.colRange(0, view.width).copyTo(left);
    if (right != nullptr) {
      whole_.colRange(view.width, 2 * view.width).copyTo(*right);
    }
    return;
  }
  const bool colour = format_ == CameraPixelFormat::kBgr24 || format_ == CameraPixelFormat::kRgb24;
  const std::size_t bytes_per_pixel = format_ == CameraPixelFormat::kYuyv ? 2 : colour ? 3 : 1;
  const std::size_t line_bytes = static_cast<std::size_t>(frame_size_.width) * bytes_per_pixel;
  if (bytes_per_line < line_bytes) {
    throw DeviceError("rows of " + std::to_string(bytes_per_line) + " bytes are shorter than " +
                          std::to_string(line_bytes),
                      false);
  }
  const std::size_t needed =
      bytes_per_line * static_cast<std::size_t>(frame_size_.height - 1) + line_bytes;
  if (data.size() < needed) {
    throw DeviceError("frame of " + std::to_string(data.size()) + " bytes is shorter than the " +
                          std::to_string(needed) + " a " + size_text(frame_size_) + " image needs",
                      false);
  }
  // The captured frame as OpenCV sees it, without a copy: rows of bytes_per_line.
  // NOLINTNEXTLINE(cppcoreguidelines-pro-type-const-cast): cv::Mat has no const view.
  auto* base = const_cast<std::uint8_t*>(data.data());
  const int type = format_ == CameraPixelFormat::kYuyv ? CV_8UC2 : colour ? CV_8UC3 : CV_8UC1;
  const cv::Mat frame(frame_size_, type, base, bytes_per_line);
  for (int v = 0; v < views; ++v) {
    const cv::Mat half = frame.colRange(v * view.width, (v + 1) * view.width);
    cv::Mat& out = v == 0 ? left : *right;
    if (format_ == CameraPixelFormat::kYuyv) {
      // Y0 U Y1 V: the luma is every other byte, channel 0 of the two-channel view.
      // OpenCV's mixChannels is vectorised and writes into the caller's image.
      const int from_to[] = {0, 0};
      cv::mixChannels(&half, 1, &out, 1, from_to, 1);
    } else if (colour) {
      // ITU-R BT.601 luma, as the cameras' own grey and YUYV's Y are.
      cv::cvtColor(half, out,
                   format_ == CameraPixelFormat::kBgr24 ? cv::COLOR_BGR2GRAY : cv::COLOR_RGB2GRAY);
    } else {
      half.copyTo(out);
    }
  }
}

}  // namespace stepguard
