#include "drivers/replay_source.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "drivers/recording_error.h"

namespace stepguard::replay_source_test {
namespace {

namespace fs = std::filesystem;

// Writes a small EuRoC-layout recording: n frames at 20 Hz, 64x48 grey images.
class ReplaySourceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("stepguard-replay-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(int frames, const std::vector<int>& skip_right = {}) {
    for (const char* cam : {"cam0", "cam1"}) {
      fs::create_directories(dir_ / "mav0" / cam / "data");
      std::ofstream csv(dir_ / "mav0" / cam / "data.csv");
      csv << "#timestamp [ns],filename\n";
      for (int i = 0; i < frames; ++i) {
        if (std::string(cam) == "cam1" &&
            std::find(skip_right.begin(), skip_right.end(), i) != skip_right.end()) {
          continue;
        }
        const std::int64_t t = t0_ + i * 50'000'000LL;
        csv << t << "," << t << ".png\n";
        cv::Mat image(48, 64, CV_8UC1, cv::Scalar(i));
        cv::imwrite((dir_ / "mav0" / cam / "data" / (std::to_string(t) + ".png")).string(), image);
      }
    }
  }

  std::string image(const char* cam, int i) const {
    return (dir_ / "mav0" / cam / "data" / (std::to_string(t0_ + i * 50'000'000LL) + ".png"))
        .string();
  }

  ReplaySource open(BadFramePolicy policy, std::vector<std::string>* warnings = nullptr) {
    RecordingParams params;
    params.on_bad_frame = policy;
    return ReplaySource(dir_.string(), params, ReplayOptions{false, false, 0},
                        [warnings](std::string_view m) {
                          if (warnings) {
                            warnings->emplace_back(m);
                          }
                        });
  }

  fs::path dir_;
  std::int64_t t0_ = 1'600'000'000'000'000'000LL;
};

TEST_F(ReplaySourceTest, DeliversEveryPairInOrderIntoTheSameBuffers) {
  write(5);
  ReplaySource source = open(BadFramePolicy::kFail);
  EXPECT_EQ(source.frame_size(), cv::Size(64, 48));
  StereoFrame frame;
  frame.left.create(48, 64, CV_8UC1);
  frame.right.create(48, 64, CV_8UC1);
  const uchar* buffer = frame.left.data;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(source.read(frame));
    EXPECT_EQ(frame.index, static_cast<std::uint64_t>(i));
    EXPECT_EQ(frame.t_ns, t0_ + i * 50'000'000LL);
    EXPECT_EQ(frame.left.at<uchar>(0, 0), i);
    EXPECT_EQ(frame.left.data, buffer);  // copied into the slot, never reallocated
  }
  EXPECT_FALSE(source.read(frame));
}

TEST_F(ReplaySourceTest, UnpairedFramesAreCountedAndNamed) {
  write(6, {2, 4});
  std::vector<std::string> warnings;
  ReplaySource source = open(BadFramePolicy::kFail, &warnings);
  EXPECT_EQ(source.stats().pairs, 4U);
  EXPECT_EQ(source.stats().unpaired_left, 2U);
  ASSERT_EQ(warnings.size(), 2U);
  EXPECT_NE(warnings[0].find("cam0/data.csv:4"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[0].find("unpaired"), std::string::npos);
}

TEST_F(ReplaySourceTest, MissingImageNamesFileRowAndFrame) {
  write(4);
  fs::remove(image("cam1", 2));
  ReplaySource source = open(BadFramePolicy::kFail);
  StereoFrame frame;
  ASSERT_TRUE(source.read(frame));
  ASSERT_TRUE(source.read(frame));
  try {
    source.read(frame);
    FAIL() << "expected a RecordingError";
  } catch (const RecordingError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(image("cam1", 2)), std::string::npos) << what;
    EXPECT_NE(what.find("data.csv row 4"), std::string::npos) << what;
    EXPECT_NE(what.find("frame 2"), std::string::npos) << what;
  }
}

TEST_F(ReplaySourceTest, CorruptImageIsSkippedAndCountedWhenAsked) {
  write(4);
  std::ofstream(image("cam0", 1), std::ios::out | std::ios::trunc) << "not a png";
  std::vector<std::string> warnings;
  ReplaySource source = open(BadFramePolicy::kSkip, &warnings);
  StereoFrame frame;
  std::vector<std::uint64_t> delivered;
  while (source.read(frame)) {
    delivered.push_back(frame.index);
  }
  EXPECT_EQ(delivered, (std::vector<std::uint64_t>{0, 2, 3}));
  EXPECT_EQ(source.stats().skipped_frames, 1U);
  ASSERT_EQ(warnings.size(), 1U);
  EXPECT_NE(warnings[0].find("cannot decode"), std::string::npos) << warnings[0];
}

TEST_F(ReplaySourceTest, SizeMismatchIsAnError) {
  write(3);
  cv::imwrite(image("cam1", 1), cv::Mat(40, 64, CV_8UC1, cv::Scalar(0)));
  ReplaySource source = open(BadFramePolicy::kFail);
  StereoFrame frame;
  ASSERT_TRUE(source.read(frame));
  EXPECT_THROW(
      {
        try {
          source.read(frame);
        } catch (const RecordingError& e) {
          EXPECT_NE(std::string(e.what()).find("64x40"), std::string::npos) << e.what();
          throw;
        }
      },
      RecordingError);
}

TEST_F(ReplaySourceTest, NonMonotonicTimestampNamesTheRow) {
  write(3);
  std::ofstream csv(dir_ / "mav0" / "cam0" / "data.csv", std::ios::app);
  csv << t0_ << "," << t0_ << ".png\n";  // row 5 goes back in time
  csv.close();
  try {
    open(BadFramePolicy::kFail);
    FAIL() << "expected a RecordingError";
  } catch (const RecordingError& e) {
    EXPECT_NE(std::string(e.what()).find("cam0/data.csv:5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not increase"), std::string::npos);
  }
  std::vector<std::string> warnings;
  ReplaySource source = open(BadFramePolicy::kSkip, &warnings);
  EXPECT_EQ(source.stats().pairs, 3U);
  EXPECT_EQ(source.stats().rejected_rows, 1U);
}

TEST_F(ReplaySourceTest, CancelWakesAPacedReadWaitingForAFarFrame) {
  write(2);
  // The second frame is an hour after the first.
  std::ofstream(dir_ / "mav0" / "cam0" / "data.csv", std::ios::out | std::ios::trunc)
      << "#timestamp [ns],filename\n"
      << t0_ << "," << t0_ << ".png\n"
      << t0_ + 3'600'000'000'000LL << "," << t0_ + 50'000'000LL << ".png\n";
  std::ofstream(dir_ / "mav0" / "cam1" / "data.csv", std::ios::out | std::ios::trunc)
      << "#timestamp [ns],filename\n"
      << t0_ << "," << t0_ << ".png\n"
      << t0_ + 3'600'000'000'000LL << "," << t0_ + 50'000'000LL << ".png\n";
  ReplaySource source(dir_.string(), RecordingParams{}, ReplayOptions{true, false, 0});
  StereoFrame frame;
  ASSERT_TRUE(source.read(frame));
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    source.cancel();
  });
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(source.read(frame));
  stopper.join();
  // Cancelled 0.1 s in, an hour before the frame: a bound for a hang, not a timing.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
}

TEST_F(ReplaySourceTest, MissingIndexIsAnError) {
  fs::create_directories(dir_ / "mav0" / "cam0");
  EXPECT_THROW(open(BadFramePolicy::kFail), RecordingError);
}

}  // namespace
}  // namespace stepguard::replay_source_test
