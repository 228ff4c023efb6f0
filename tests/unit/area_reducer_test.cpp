#include "pipeline/stereo/area_reducer.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace stepguard::area_reducer_test {
namespace {

// The reduction must be OpenCV's INTER_AREA (the paper's "pixel area relation"), give or
// take rounding, at every size the pipeline uses.
TEST(AreaReducer, MatchesOpenCvInterArea) {
  cv::Mat in(480, 640, CV_8UC1);
  cv::RNG rng(7);
  rng.fill(in, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(in, in, cv::Size(3, 3), 0.8);
  for (const cv::Size out : {cv::Size(320, 240), cv::Size(160, 120), cv::Size(102, 76),
                             cv::Size(51, 38), cv::Size(500, 400), cv::Size(640, 480)}) {
    AreaReducer reducer(in.size(), out);
    cv::Mat ours, theirs;
    reducer.reduce(in, ours);
    cv::resize(in, theirs, out, 0, 0, cv::INTER_AREA);
    EXPECT_LE(cv::norm(ours, theirs, cv::NORM_INF), 1.0) << out;
  }
}

TEST(AreaReducer, AveragesTheCoveredArea) {
  cv::Mat in = (cv::Mat_<uchar>(2, 4) << 0, 100, 200, 50, 10, 30, 60, 90);
  AreaReducer reducer(in.size(), cv::Size(2, 1));
  cv::Mat out;
  reducer.reduce(in, out);
  EXPECT_EQ(out.at<uchar>(0, 0), 35);   // (0 + 100 + 10 + 30) / 4
  EXPECT_EQ(out.at<uchar>(0, 1), 100);  // (200 + 50 + 60 + 90) / 4
}

// Whole factors are the rounded mean of each k x k block exactly, whichever path computes
// it: registers where the build has them (x86-64), scalar code on the armhf baseline, a
// shift for powers of two and a division otherwise; widths that leave a tail included.
TEST(AreaReducer, WholeFactorsAreTheRoundedBlockMeanExactly) {
  cv::RNG rng(3);
  for (const int k : {2, 3, 4, 8}) {
    for (const int out_width : {40, 37}) {
      const cv::Size out_size(out_width, 12);
      cv::Mat in(out_size.height * k, out_size.width * k, CV_8UC1);
      rng.fill(in, cv::RNG::UNIFORM, 0, 256);
      AreaReducer reducer(in.size(), out_size);
      cv::Mat out;
      reducer.reduce(in, out);
      int wrong = 0;
      for (int y = 0; y < out_size.height; ++y) {
        for (int x = 0; x < out_size.width; ++x) {
          int sum = 0;
          for (int dy = 0; dy < k; ++dy) {
            for (int dx = 0; dx < k; ++dx) {
              sum += in.at<uchar>(k * y + dy, k * x + dx);
            }
          }
          wrong += out.at<uchar>(y, x) != (sum + k * k / 2) / (k * k);
        }
      }
      EXPECT_EQ(wrong, 0) << "k " << k << ", width " << out_width;
    }
  }
}

}  // namespace
}  // namespace stepguard::area_reducer_test
