#include "tools/scenegen/photo_texture.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

PhotoTexture::PhotoTexture(const std::string& path, const std::vector<int>& crop_px,
                           double m_per_px)
    : inv_m_per_px_(1.0 / m_per_px) {
  cv::Mat grey;
  try {
    grey = cv::imread(path, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw SceneError("impairments.texture_image: cannot read " + path + ": " + e.what());
  }
  if (grey.empty()) {
    throw SceneError("impairments.texture_image: cannot read " + path);
  }
  if (crop_px.size() == 4) {
    const cv::Rect crop(crop_px[0], crop_px[1], crop_px[2], crop_px[3]);
    if ((crop & cv::Rect(0, 0, grey.cols, grey.rows)) != crop) {
      throw SceneError("impairments.texture_crop_px: the crop leaves " + path + " (" +
                       std::to_string(grey.cols) + " x " + std::to_string(grey.rows) + ")");
    }
    grey = grey(crop).clone();
  }
  if (grey.cols < 16 || grey.rows < 16) {
    throw SceneError("impairments.texture_image: " + path + " is smaller than 16 x 16");
  }
  cv::Mat value;
  grey.convertTo(value, CV_32F);
  // The photograph's light falls off over a tenth of its size and more; the surface's
  // texture is finer. Dividing by the blurred image, rather than subtracting it, keeps a
  // dim corner's texture as strong as a lit one's.
  const double sigma = std::max(4.0, std::min(grey.cols, grey.rows) / 10.0);
  cv::Mat shading;
  cv::GaussianBlur(value, shading, cv::Size(0, 0), sigma, 0.0, cv::BORDER_REFLECT);
  cv::Mat texture = value / cv::max(shading, 1.0) - 1.0;
  cv::Scalar mean, stddev;
  cv::meanStdDev(texture, mean, stddev);
  if (!(stddev[0] > 1e-4)) {
    throw SceneError("impairments.texture_image: " + path + " has no texture (it is uniform)");
  }
  texture -= mean[0];
  width_ = static_cast<std::size_t>(texture.cols);
  height_ = static_cast<std::size_t>(texture.rows);
  pixels_.resize(width_ * height_);
  for (int y = 0; y < texture.rows; ++y) {
    const float* row = texture.ptr<float>(y);
    std::copy(row, row + texture.cols,
              pixels_.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(y) * width_));
  }
}

}  // namespace stepguard::scenegen
