#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "drivers/file_io.h"

namespace stepguard {

// How many bits a decoded grey image keeps.
enum class GreyDepth {
  k8Bit,     // 16-bit files reduced to their high byte (cv::IMREAD_GRAYSCALE)
  kAsStored  // 16-bit files kept as CV_16U (cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH)
};

// Decodes a PNG or a binary PGM/PPM (P5/P6, maxval 255) into one channel, as cv::imread
// does bit for bit: colour becomes grey by the same fixed-point weights (libpng's for
// PNG, OpenCV's for PPM), alpha is dropped, palettes and low bit depths are expanded.
// Without OpenCV's imgcodecs, whose Debian build links GDAL and a dozen more libraries:
// loaded into the service they were three quarters of its resident memory
// (docs/performance.md). `out` is reused when it already has the decoded size and type.
// Returns false, with the reason in `error`, on a file it cannot decode. With `expected`
// given, an image of another size is refused from its header, before its pixels are
// allocated: a 16384x16384 PNG of 261 KB would otherwise take 290 MB.
bool decode_grey_image(std::span<const std::uint8_t> bytes, GreyDepth depth, cv::Mat& out,
                       std::string& error, cv::Size expected = {});

// The whole regular file at `path`, of at most max_bytes (drivers/file_io.h); false, with
// the reason in `error`, when it cannot be read.
bool read_file_bytes(const std::string& path, std::vector<std::uint8_t>& bytes, std::string& error,
                     std::size_t max_bytes = kMaxImageFileBytes);

// The file at `path`, decoded by decode_grey_image(). Returns an empty image, with the
// reason in `error`, when the file cannot be read or decoded.
cv::Mat read_grey_image(const std::string& path, GreyDepth depth, std::string& error);

// A PNG of an 8-bit grey or BGR image, or a 16-bit grey one (cv::imencode(".png") without
// imgcodecs).
std::vector<std::uint8_t> encode_png(const cv::Mat& image);

}  // namespace stepguard
