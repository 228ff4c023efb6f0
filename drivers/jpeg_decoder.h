#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include <opencv2/core.hpp>

namespace stepguard {

// libjpeg-turbo decoding straight to 8-bit grey: a colour JPEG gives its luma (the
// chroma planes' IDCT, upsampling and colour conversion are skipped, most of the work on
// a Cortex-A8), through the exact integer IDCT, so the grey is cv::imdecode's
// (IMREAD_GRAYSCALE) bit for bit; the fast IDCT was up to 4 levels off. One decompressor
// is made at construction and reused: a camera's MJPEG stream decodes frame after frame
// through the same one (libjpeg still allocates its per-image work memory).
class JpegDecoder {
 public:
  JpegDecoder();
  ~JpegDecoder();
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  // Reads the header of `bytes` (which must stay alive until decode()); returns false,
  // with the reason in `error`, when it is no JPEG.
  bool read_header(std::span<const std::uint8_t> bytes, cv::Size& size, std::string& error);
  // Decodes the image whose header was read into `out`, 8-bit grey of the header's size
  // (allocated by the caller); returns false, with the reason in `error`, on corrupt data.
  bool decode(cv::Mat& out, std::string& error);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace stepguard
