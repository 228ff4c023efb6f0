#include "drivers/grey_converter.h"

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

#include <jpeglib.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "drivers/device_error.h"

namespace stepguard {

namespace {

std::string size_text(cv::Size size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

// libjpeg reports errors through a callback that must not return; it jumps back to the
// decode call, which turns the message into an exception outside libjpeg's frames.
struct JpegErrors {
  jpeg_error_mgr manager;
  std::jmp_buf resume;
  char message[JMSG_LENGTH_MAX];
};

[[noreturn]] void jpeg_error_exit(j_common_ptr info) {
  auto* errors = reinterpret_cast<JpegErrors*>(info->err);
  (*info->err->format_message)(info, errors->message);
  std::longjmp(errors->resume, 1);
}

void jpeg_quiet(j_common_ptr, int) {}  // corrupt-data warnings: the frame is used or refused

// Decodes into `out` (of the JPEG's size) without any C++ object alive across setjmp.
// Returns false with the reason in errors.message.
bool decode_grey_jpeg(jpeg_decompress_struct& info, JpegErrors& errors, const std::uint8_t* data,
                      std::size_t bytes, cv::Mat& out) {
  if (setjmp(errors.resume) != 0) {
    jpeg_abort_decompress(&info);
    return false;
  }
  jpeg_mem_src(&info, data, static_cast<unsigned long>(bytes));
  jpeg_read_header(&info, TRUE);
  if (static_cast<int>(info.image_width) != out.cols ||
      static_cast<int>(info.image_height) != out.rows) {
    std::snprintf(errors.message, sizeof errors.message, "JPEG is %ux%u, not %dx%d",
                  info.image_width, info.image_height, out.cols, out.rows);
    jpeg_abort_decompress(&info);
    return false;
  }
  // Luma only: a YCbCr JPEG decoded to grey skips the chroma planes' IDCT, upsampling and
  // colour conversion, most of the work on a Cortex-A8. The exact integer IDCT (NEON in
  // libjpeg-turbo) gives the grey cv::imdecode gives; the fast one was 4 levels off.
  info.out_color_space = JCS_GRAYSCALE;
  info.dct_method = JDCT_ISLOW;
  jpeg_start_decompress(&info);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = out.ptr<JSAMPLE>(static_cast<int>(info.output_scanline));
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  return true;
}

}  // namespace

struct GreyConverter::Jpeg {
  jpeg_decompress_struct info{};
  JpegErrors errors{};

  Jpeg() {
    info.err = jpeg_std_error(&errors.manager);
    errors.manager.error_exit = &jpeg_error_exit;
    errors.manager.emit_message = &jpeg_quiet;
    jpeg_create_decompress(&info);
  }
  ~Jpeg() { jpeg_destroy_decompress(&info); }
  Jpeg(const Jpeg&) = delete;
  Jpeg& operator=(const Jpeg&) = delete;
};

GreyConverter::GreyConverter(CameraPixelFormat format, cv::Size frame_size)
    : format_(format), frame_size_(frame_size) {
  if (format_ == CameraPixelFormat::kMjpeg) {
    jpeg_ = std::make_unique<Jpeg>();
    whole_.create(frame_size_, CV_8UC1);
  }
}

GreyConverter::~GreyConverter() = default;

void GreyConverter::decode_jpeg(std::span<const std::uint8_t> data, cv::Mat& out) {
  if (!decode_grey_jpeg(jpeg_->info, jpeg_->errors, data.data(), data.size(), out)) {
    throw DeviceError(std::string("MJPEG frame cannot be decoded: ") + jpeg_->errors.message,
                      false);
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
