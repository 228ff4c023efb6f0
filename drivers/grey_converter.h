#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include <opencv2/core.hpp>

#include "drivers/camera_params.h"
#include "drivers/jpeg_decoder.h"

namespace stepguard {

// Turns one captured frame into 8-bit grey views, at the frame's own size: GREY is
// copied row by row (drivers may pad rows), YUYV keeps its luma bytes, packed BGR/RGB
// becomes BT.601 luma, MJPEG is decoded by libjpeg-turbo straight to grey (no chroma
// work). With `right` given, the frame holds
// both views side by side and each half goes to its view. The views must be allocated by
// the caller (the queue slots' images, reused frame after frame); GREY, YUYV and BGR/RGB
// allocate nothing, MJPEG allocates libjpeg's per-image work memory. A frame that does not fit
// (short, undecodable, another size) throws DeviceError naming what was wrong.
class GreyConverter {
 public:
  // `frame_size` is the whole captured frame (both views when side by side).
  GreyConverter(CameraPixelFormat format, cv::Size frame_size);
  ~GreyConverter();
  GreyConverter(const GreyConverter&) = delete;
  GreyConverter& operator=(const GreyConverter&) = delete;

  void convert(std::span<const std::uint8_t> data, std::size_t bytes_per_line, cv::Mat& left,
               cv::Mat* right = nullptr);

 private:
  void decode_jpeg(std::span<const std::uint8_t> data, cv::Mat& out);

  CameraPixelFormat format_;
  cv::Size frame_size_;
  cv::Mat whole_;                      // a decoded MJPEG frame before it is split
  std::unique_ptr<JpegDecoder> jpeg_;  // MJPEG only
};

}  // namespace stepguard
