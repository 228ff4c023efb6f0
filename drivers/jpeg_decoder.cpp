#include "drivers/jpeg_decoder.h"

#include <csetjmp>
#include <cstdio>

#include <jpeglib.h>

namespace stepguard {

// libjpeg reports errors through a callback that must not return: it jumps back into the
// call below, which keeps no C++ object with a destructor alive across the setjmp. Not in
// the anonymous namespace: JpegDecoder::State, which has external linkage, holds one.
struct JpegErrors {
  jpeg_error_mgr manager;  // first: libjpeg's err pointer is this struct's address
  std::jmp_buf resume;
  char message[JMSG_LENGTH_MAX];
};

namespace {

[[noreturn]] void on_jpeg_error(j_common_ptr info) {
  // Through void*: jpeg_error_mgr is less aligned than the struct holding it (a jmp_buf
  // wants 8 bytes on ARM), and the cast is right because manager is the first member.
  auto* errors = static_cast<JpegErrors*>(static_cast<void*>(info->err));
  (*info->err->format_message)(info, errors->message);
  std::longjmp(errors->resume, 1);
}

void on_jpeg_message(j_common_ptr, int) {}  // warnings on corrupt data: the image is used

bool header(jpeg_decompress_struct& info, JpegErrors& errors, const std::uint8_t* data,
            std::size_t bytes) {
  if (setjmp(errors.resume) != 0) {
    jpeg_abort_decompress(&info);
    return false;
  }
  jpeg_mem_src(&info, data, static_cast<unsigned long>(bytes));
  jpeg_read_header(&info, TRUE);
  return true;
}

bool pixels(jpeg_decompress_struct& info, JpegErrors& errors, unsigned char* out,
            std::size_t step) {
  if (setjmp(errors.resume) != 0) {
    jpeg_abort_decompress(&info);
    return false;
  }
  info.out_color_space = JCS_GRAYSCALE;
  info.dct_method = JDCT_ISLOW;
  jpeg_start_decompress(&info);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = out + static_cast<std::size_t>(info.output_scanline) * step;
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  return true;
}

}  // namespace

struct JpegDecoder::State {
  jpeg_decompress_struct info{};
  JpegErrors errors{};
  bool header_read = false;
};

JpegDecoder::JpegDecoder() : state_(std::make_unique<State>()) {
  state_->info.err = jpeg_std_error(&state_->errors.manager);
  state_->errors.manager.error_exit = &on_jpeg_error;
  state_->errors.manager.emit_message = &on_jpeg_message;
  jpeg_create_decompress(&state_->info);
}

JpegDecoder::~JpegDecoder() {
  jpeg_destroy_decompress(&state_->info);
}

bool JpegDecoder::read_header(std::span<const std::uint8_t> bytes, cv::Size& size,
                              std::string& error) {
  // A header read and never decoded (a frame refused for its size) leaves libjpeg
  // mid-image: back to its start state first.
  jpeg_abort_decompress(&state_->info);
  state_->header_read = false;
  if (bytes.size() < 3 || bytes[0] != 0xFF || bytes[1] != 0xD8) {
    error = "not a JPEG";
    return false;
  }
  if (!header(state_->info, state_->errors, bytes.data(), bytes.size())) {
    error = std::string("JPEG header: ") + state_->errors.message;
    return false;
  }
  size = cv::Size(static_cast<int>(state_->info.image_width),
                  static_cast<int>(state_->info.image_height));
  state_->header_read = true;
  return true;
}

bool JpegDecoder::decode(cv::Mat& out, std::string& error) {
  if (!state_->header_read || out.type() != CV_8UC1 ||
      out.cols != static_cast<int>(state_->info.image_width) ||
      out.rows != static_cast<int>(state_->info.image_height)) {
    error = "JPEG: no header read, or the image is not 8-bit grey of its size";
    return false;
  }
  state_->header_read = false;
  if (!pixels(state_->info, state_->errors, out.data, out.step[0])) {
    error = std::string("JPEG data: ") + state_->errors.message;
    return false;
  }
  return true;
}

}  // namespace stepguard
