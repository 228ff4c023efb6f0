#include "drivers/image_files.h"

#include <bit>

#include <png.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace stepguard {

namespace {

// Larger images than any camera or dataset the project reads: a corrupt header must not
// become a huge allocation.
constexpr std::uint32_t kMaxSidePx = 16384;

// The refusal of an image whose header gives another size than the one expected.
bool size_as_expected(std::uint32_t width, std::uint32_t height, cv::Size expected,
                      std::string& error) {
  if (expected.empty() ||
      (static_cast<int>(width) == expected.width && static_cast<int>(height) == expected.height)) {
    return true;
  }
  error = "image is " + std::to_string(width) + "x" + std::to_string(height) + ", expected " +
          std::to_string(expected.width) + "x" + std::to_string(expected.height);
  return false;
}

// ---- PNG, through libpng. libpng reports errors by longjmp, so the functions that call
// it keep only trivially destructible locals: nothing is skipped when it jumps.

struct PngInput {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t at;
};

struct PngFailure {
  char message[160];
};

void read_png_bytes(png_structp png, png_bytep out, png_size_t count) {
  auto* in = static_cast<PngInput*>(png_get_io_ptr(png));
  if (count > in->size - in->at) {
    png_error(png, "the file ends early");
  }
  std::memcpy(out, in->data + in->at, count);
  in->at += count;
}

void on_png_error(png_structp png, png_const_charp message) {
  auto* failure = static_cast<PngFailure*>(png_get_error_ptr(png));
  std::snprintf(failure->message, sizeof failure->message, "%s", message);
  png_longjmp(png, 1);
}

void on_png_warning(png_structp /*png*/, png_const_charp /*message*/) {}

struct PngLayout {
  png_uint_32 width = 0, height = 0;
  int bytes_per_pixel = 0;
  png_size_t row_bytes = 0;
};

// The header, and the transforms cv::imread(IMREAD_GRAYSCALE[ | IMREAD_ANYDEPTH]) sets
// (OpenCV 4.6, modules/imgcodecs/src/grfmt_png.cpp, PngDecoder::readData).
bool begin_png(png_structp png, png_infop info, PngInput* in, bool keep_16, PngLayout* layout) {
  if (setjmp(png_jmpbuf(png))) {
    return false;
  }
  png_set_read_fn(png, in, &read_png_bytes);
  png_read_info(png, info);
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, colour_type = 0;
  png_get_IHDR(png, info, &width, &height, &bit_depth, &colour_type, nullptr, nullptr, nullptr);
  if (width == 0 || height == 0 || width > kMaxSidePx || height > kMaxSidePx) {
    png_error(png, "image size out of range");
  }
  const bool sixteen = bit_depth == 16 && keep_16;
  if (bit_depth == 16 && !keep_16) {
    png_set_strip_16(png);
  } else if (sixteen) {
    png_set_swap(png);  // PNG stores 16-bit samples big-endian
  }
  png_set_strip_alpha(png);
  if (colour_type == PNG_COLOR_TYPE_PALETTE) {
    png_set_palette_to_rgb(png);
  }
  if ((colour_type & PNG_COLOR_MASK_COLOR) == 0 && bit_depth < 8) {
    png_set_expand_gray_1_2_4_to_8(png);
  }
  png_set_rgb_to_gray(png, 1, 0.299, 0.587);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  layout->width = width;
  layout->height = height;
  layout->bytes_per_pixel = sixteen ? 2 : 1;
  layout->row_bytes = png_get_rowbytes(png, info);
  if (png_get_channels(png, info) != 1 ||
      layout->row_bytes !=
          static_cast<png_size_t>(width) * static_cast<png_size_t>(layout->bytes_per_pixel)) {
    png_error(png, "unexpected layout after conversion to grey");
  }
  return true;
}

bool read_png_rows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) {
    return false;
  }
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

bool decode_png(std::span<const std::uint8_t> bytes, GreyDepth depth, cv::Mat& out,
                std::string& error, cv::Size expected) {
  PngFailure failure{};
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &failure, &on_png_error, &on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    error = "cannot start libpng";
    return false;
  }
  PngInput in{bytes.data(), bytes.size(), 0};
  PngLayout layout;
  bool ok = begin_png(png, info, &in, depth == GreyDepth::kAsStored, &layout);
  if (ok && !size_as_expected(layout.width, layout.height, expected, error)) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  if (ok) {
    try {
      const int type = layout.bytes_per_pixel == 2 ? CV_16UC1 : CV_8UC1;
      out.create(static_cast<int>(layout.height), static_cast<int>(layout.width), type);
      std::vector<png_bytep> rows(layout.height);
      for (png_uint_32 y = 0; y < layout.height; ++y) {
        rows[y] = out.ptr<png_byte>(static_cast<int>(y));
      }
      ok = read_png_rows(png, info, rows.data());
    } catch (...) {  // out of memory: libpng's structures are freed all the same
      png_destroy_read_struct(&png, &info, nullptr);
      throw;
    }
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) {
    error = std::string("PNG: ") + failure.message;
  }
  return ok;
}

// ---- Binary PGM and PPM, as OpenCV's PxM decoder reads them.

// The next header field: whitespace and '#' comments skipped, then decimal digits.
bool pnm_number(std::span<const std::uint8_t> bytes, std::size_t& at, std::uint32_t& value) {
  for (;;) {
    while (at < bytes.size() && bytes[at] != 0 &&
           std::strchr(" \t\r\n\v\f", bytes[at]) != nullptr) {
      ++at;
    }
    if (at < bytes.size() && bytes[at] == '#') {
      while (at < bytes.size() && bytes[at] != '\n') {
        ++at;
      }
      continue;
    }
    break;
  }
  if (at >= bytes.size() || bytes[at] < '0' || bytes[at] > '9') {
    return false;
  }
  value = 0;
  while (at < bytes.size() && bytes[at] >= '0' && bytes[at] <= '9') {
    if (value > kMaxSidePx * 16U) {
      return false;
    }
    value = value * 10 + static_cast<std::uint32_t>(bytes[at] - '0');
    ++at;
  }
  return true;
}

bool decode_pnm(std::span<const std::uint8_t> bytes, cv::Mat& out, std::string& error,
                cv::Size expected) {
  const bool colour = bytes[1] == '6';
  std::size_t at = 2;
  std::uint32_t width = 0, height = 0, maxval = 0;
  if (!pnm_number(bytes, at, width) || !pnm_number(bytes, at, height) ||
      !pnm_number(bytes, at, maxval) || at >= bytes.size()) {
    error = "PNM: unreadable header";
    return false;
  }
  ++at;  // the one whitespace character before the samples
  if (width == 0 || height == 0 || width > kMaxSidePx || height > kMaxSidePx) {
    error = "PNM: image size out of range";
    return false;
  }
  if (!size_as_expected(width, height, expected, error)) {
    return false;
  }
  if (maxval != 255) {
    error =
        "PNM: only 8-bit samples (maxval 255) are read, this has maxval " + std::to_string(maxval);
    return false;
  }
  const std::size_t channels = colour ? 3 : 1;
  const std::size_t row_bytes = width * channels;
  if (bytes.size() - at < row_bytes * height) {
    error = "PNM: the file ends early";
    return false;
  }
  out.create(static_cast<int>(height), static_cast<int>(width), CV_8UC1);
  // OpenCV's grey of RGB (imgcodecs utils.cpp, icvCvt_BGR2Gray_8u_C3C1R): 14-bit weights.
  constexpr int kShift = 14;
  constexpr int kRed = static_cast<int>(0.299 * (1 << kShift) + 0.5);
  constexpr int kGreen = static_cast<int>(0.587 * (1 << kShift) + 0.5);
  constexpr int kBlue = (1 << kShift) - kRed - kGreen;
  for (std::uint32_t y = 0; y < height; ++y) {
    const std::uint8_t* src = bytes.data() + at + y * row_bytes;
    std::uint8_t* dst = out.ptr<std::uint8_t>(static_cast<int>(y));
    if (!colour) {
      std::memcpy(dst, src, width);
      continue;
    }
    for (std::uint32_t x = 0; x < width; ++x, src += 3) {
      const int grey = src[0] * kRed + src[1] * kGreen + src[2] * kBlue + (1 << (kShift - 1));
      dst[x] = static_cast<std::uint8_t>(grey >> kShift);
    }
  }
  return true;
}

// ---- PNG encoding.

void write_png_bytes(png_structp png, png_bytep data, png_size_t count) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + count);
}

void flush_png(png_structp /*png*/) {}

bool write_png(png_structp png, png_infop info, const cv::Mat* image,
               std::vector<std::uint8_t>* out, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) {
    return false;
  }
  png_set_write_fn(png, out, &write_png_bytes, &flush_png);
  png_set_compression_level(png, 1);  // OpenCV's default: fast, the report is large
  const bool colour = image->channels() == 3;
  const bool sixteen = image->depth() == CV_16U;
  png_set_IHDR(png, info, static_cast<png_uint_32>(image->cols),
               static_cast<png_uint_32>(image->rows), sixteen ? 16 : 8,
               colour ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (colour) {
    png_set_bgr(png);
  }
  if (sixteen && std::endian::native == std::endian::little) {
    png_set_swap(png);  // PNG's samples are big-endian
  }
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}

}  // namespace

bool decode_grey_image(std::span<const std::uint8_t> bytes, GreyDepth depth, cv::Mat& out,
                       std::string& error, cv::Size expected) {
  static constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0) {
    return decode_png(bytes, depth, out, error, expected);
  }
  if (bytes.size() >= 3 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '6')) {
    return decode_pnm(bytes, out, error, expected);
  }
  error = bytes.empty() ? "empty file" : "neither PNG nor binary PGM/PPM";
  return false;
}

bool read_file_bytes(const std::string& path, std::vector<std::uint8_t>& bytes, std::string& error,
                     std::size_t max_bytes) {
  return read_regular_file(path, max_bytes, bytes, error);
}

cv::Mat read_grey_image(const std::string& path, GreyDepth depth, std::string& error) {
  std::vector<std::uint8_t> bytes;
  if (!read_file_bytes(path, bytes, error)) {
    return {};
  }
  cv::Mat image;
  if (!decode_grey_image(bytes, depth, image, error)) {
    return {};
  }
  return image;
}

std::vector<std::uint8_t> encode_png(const cv::Mat& image) {
  CV_Assert(((image.depth() == CV_8U && (image.channels() == 1 || image.channels() == 3)) ||
             (image.depth() == CV_16U && image.channels() == 1)) &&
            !image.empty());
  std::vector<std::uint8_t> out;
  PngFailure failure{};
  png_structp png =
      png_create_write_struct(PNG_LIBPNG_VER_STRING, &failure, &on_png_error, &on_png_warning);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.rows));
  for (int y = 0; y < image.rows; ++y) {
    // libpng takes non-const rows; it only reads them when writing.
    rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.ptr<png_byte>(y));
  }
  const bool ok = info != nullptr && write_png(png, info, &image, &out, rows.data());
  png_destroy_write_struct(&png, &info);
  if (!ok) {
    throw std::runtime_error(std::string("PNG encoding failed: ") + failure.message);
  }
  return out;
}

}  // namespace stepguard
