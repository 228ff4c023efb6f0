#include "drivers/jpeg_file.h"

#include <csetjmp>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

#include <jpeglib.h>

#include "drivers/image_files.h"

namespace stepguard {

namespace {

// Larger than any camera the project reads: a corrupt header must not become a huge
// allocation (the limit drivers/image_files.cpp sets).
constexpr JDIMENSION kMaxSidePx = 16384;

// libjpeg reports errors through a callback that must not return: it jumps back into
// decode(), which keeps no C++ object with a destructor alive across the setjmp.
struct JpegErrors {
  jpeg_error_mgr manager;
  std::jmp_buf resume;
  char message[JMSG_LENGTH_MAX];
};

[[noreturn]] void on_jpeg_error(j_common_ptr info) {
  auto* errors = reinterpret_cast<JpegErrors*>(info->err);
  (*info->err->format_message)(info, errors->message);
  std::longjmp(errors->resume, 1);
}

void on_jpeg_message(j_common_ptr, int) {}  // warnings on corrupt data: the image is used

// The header's size, then the pixels into `out` once it is allocated. The two steps keep
// the allocation (a cv::Mat, a C++ object) outside the frames libjpeg may jump over.
bool read_header(jpeg_decompress_struct& info, JpegErrors& errors, const std::uint8_t* data,
                 std::size_t bytes) {
  if (setjmp(errors.resume) != 0) {
    return false;
  }
  jpeg_mem_src(&info, data, static_cast<unsigned long>(bytes));
  jpeg_read_header(&info, TRUE);
  return true;
}

bool read_pixels(jpeg_decompress_struct& info, JpegErrors& errors, unsigned char* pixels,
                 std::size_t step) {
  if (setjmp(errors.resume) != 0) {
    return false;
  }
  info.out_color_space = JCS_GRAYSCALE;
  info.dct_method = JDCT_ISLOW;
  jpeg_start_decompress(&info);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = pixels + static_cast<std::size_t>(info.output_scanline) * step;
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  return true;
}

// One decompressor, destroyed however the decode ends.
struct Decompressor {
  jpeg_decompress_struct info{};
  JpegErrors errors{};

  Decompressor() {
    info.err = jpeg_std_error(&errors.manager);
    errors.manager.error_exit = &on_jpeg_error;
    errors.manager.emit_message = &on_jpeg_message;
    jpeg_create_decompress(&info);
  }
  ~Decompressor() { jpeg_destroy_decompress(&info); }
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
};

}  // namespace

bool decode_jpeg_to_grey(std::span<const std::uint8_t> bytes, cv::Mat& out, std::string& error) {
  if (bytes.size() < 3 || bytes[0] != 0xFF || bytes[1] != 0xD8) {
    error = "not a JPEG file";
    return false;
  }
  Decompressor jpeg;
  if (!read_header(jpeg.info, jpeg.errors, bytes.data(), bytes.size())) {
    error = std::string("JPEG header: ") + jpeg.errors.message;
    return false;
  }
  if (jpeg.info.image_width == 0 || jpeg.info.image_height == 0 ||
      jpeg.info.image_width > kMaxSidePx || jpeg.info.image_height > kMaxSidePx) {
    error = "JPEG of " + std::to_string(jpeg.info.image_width) + "x" +
            std::to_string(jpeg.info.image_height) + " px is beyond the sizes read";
    return false;
  }
  out.create(static_cast<int>(jpeg.info.image_height), static_cast<int>(jpeg.info.image_width),
             CV_8UC1);
  if (!read_pixels(jpeg.info, jpeg.errors, out.data, out.step[0])) {
    error = std::string("JPEG data: ") + jpeg.errors.message;
    out.release();
    return false;
  }
  return true;
}

cv::Mat read_grey_picture(const std::string& path, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "missing or unreadable file";
    return {};
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  cv::Mat image;
  const bool jpeg = bytes.size() >= 2 && bytes[0] == 0xFF && bytes[1] == 0xD8;
  const bool decoded = jpeg ? decode_jpeg_to_grey(bytes, image, error)
                            : decode_grey_image(bytes, GreyDepth::k8Bit, image, error);
  return decoded ? image : cv::Mat();
}

}  // namespace stepguard
