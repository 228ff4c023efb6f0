#include "pipeline/area_reducer.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace stepguard {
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

}  // namespace
}  // namespace stepguard
