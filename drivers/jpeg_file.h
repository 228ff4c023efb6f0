#pragma once

#include <cstdint>
#include <span>
#include <string>

#include <opencv2/core.hpp>

namespace stepguard {

// Decodes a JPEG (baseline or progressive, grey or colour) to one 8-bit grey channel by
// libjpeg-turbo, as cv::imread(path, cv::IMREAD_GRAYSCALE) does: colour JPEGs give their
// luma, through the exact integer IDCT (the settings drivers/grey_converter.cpp chose to
// match cv::imdecode). Unlike GreyConverter it takes any size, for image files whose size
// is not known before they are read (chessboard views). Returns false, with the reason in
// `error`, when the data is no JPEG libjpeg can decode.
bool decode_jpeg_to_grey(std::span<const std::uint8_t> bytes, cv::Mat& out, std::string& error);

// The picture at `path` as 8-bit grey: a JPEG by decode_jpeg_to_grey(), a PNG or a PGM/PPM
// by decode_grey_image() (drivers/image_files.h), told apart by their first bytes. Returns
// an empty image, with the reason in `error`, when the file cannot be read or decoded.
cv::Mat read_grey_picture(const std::string& path, std::string& error);

}  // namespace stepguard
