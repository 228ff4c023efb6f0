#include "drivers/image_files.h"
#include "support/test_paths.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace stepguard::image_files_test {
namespace {

namespace fs = std::filesystem;

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

std::vector<std::uint8_t> file_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every image of the shared data the tools read (colour and grey PNG, PPM, PGM) decodes to
// the pixels cv::imread gives, at 8 bits and at the depth stored.
TEST(ImageFiles, DecodeTheSharedDataAsOpenCvDoes) {
  int files = 0;
  const fs::path root = fs::path(STEPGUARD_SHARED_DATA_DIR) / "middlebury";
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".png" && ext != ".ppm" && ext != ".pgm") {
      continue;
    }
    std::string error;
    const cv::Mat grey = read_grey_image(entry.path().string(), GreyDepth::k8Bit, error);
    EXPECT_TRUE(same(grey, cv::imread(entry.path().string(), cv::IMREAD_GRAYSCALE)))
        << entry.path() << " " << error;
    const cv::Mat stored = read_grey_image(entry.path().string(), GreyDepth::kAsStored, error);
    EXPECT_TRUE(
        same(stored, cv::imread(entry.path().string(), cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH)))
        << entry.path() << " " << error;
    ++files;
  }
  EXPECT_GE(files, 15);
}

// The PNG variants a recording or a ground truth may hold: 16-bit grey (kept or reduced),
// colour with alpha, 16-bit colour, one bit per pixel.
TEST(ImageFiles, DecodePngVariantsAsOpenCvDoes) {
  cv::RNG rng(5);
  cv::Mat grey16(37, 53, CV_16UC1), bgra(37, 53, CV_8UC4), bgr16(37, 53, CV_16UC3),
      bilevel(37, 53, CV_8UC1);
  rng.fill(grey16, cv::RNG::UNIFORM, 0, 65535);
  rng.fill(bgra, cv::RNG::UNIFORM, 0, 255);
  rng.fill(bgr16, cv::RNG::UNIFORM, 0, 65535);
  rng.fill(bilevel, cv::RNG::UNIFORM, 0, 2);
  bilevel *= 255;
  const fs::path dir =
      fs::temp_directory_path() / ("stepguard-image-files-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  struct Case {
    const char* name;
    cv::Mat image;
    std::vector<int> flags;
  };
  const Case cases[] = {{"grey16.png", grey16, {}},
                        {"bgra.png", bgra, {}},
                        {"bgr16.png", bgr16, {}},
                        {"bilevel.png", bilevel, {cv::IMWRITE_PNG_BILEVEL, 1}}};
  for (const Case& c : cases) {
    const std::string path = (dir / c.name).string();
    ASSERT_TRUE(cv::imwrite(path, c.image, c.flags));
    std::string error;
    EXPECT_TRUE(same(read_grey_image(path, GreyDepth::k8Bit, error),
                     cv::imread(path, cv::IMREAD_GRAYSCALE)))
        << c.name << " " << error;
    EXPECT_TRUE(same(read_grey_image(path, GreyDepth::kAsStored, error),
                     cv::imread(path, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH)))
        << c.name << " " << error;
  }
  // A reused buffer of the right size is filled in place.
  cv::Mat reused(grey16.size(), CV_16UC1);
  const std::uint8_t* before = reused.data;
  std::string error;
  ASSERT_TRUE(
      decode_grey_image(file_bytes(dir / "grey16.png"), GreyDepth::kAsStored, reused, error));
  EXPECT_EQ(reused.data, before);
  EXPECT_TRUE(same(reused, grey16));
  fs::remove_all(dir);
}

TEST(ImageFiles, EncodedPngDecodesToTheSameImage) {
  cv::RNG rng(9);
  cv::Mat grey(31, 47, CV_8UC1), bgr(31, 47, CV_8UC3);
  rng.fill(grey, cv::RNG::UNIFORM, 0, 255);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 255);
  for (const cv::Mat& image : {grey, bgr}) {
    const std::vector<std::uint8_t> png = encode_png(image);
    EXPECT_TRUE(same(cv::imdecode(png, cv::IMREAD_UNCHANGED), image)) << image.channels();
  }
}

// A broken file is refused with its reason, never decoded to something.
TEST(ImageFiles, ABrokenFileIsRefusedWithItsReason) {
  cv::Mat image(8, 8, CV_8UC1);
  std::vector<std::uint8_t> png = encode_png(image);
  png.resize(png.size() / 2);
  cv::Mat out;
  std::string error;
  EXPECT_FALSE(decode_grey_image(png, GreyDepth::k8Bit, out, error));
  EXPECT_NE(error.find("PNG"), std::string::npos) << error;
  const std::string text = "not an image";
  EXPECT_FALSE(decode_grey_image({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()},
                                 GreyDepth::k8Bit, out, error));
  EXPECT_NE(error.find("neither PNG nor"), std::string::npos) << error;
  const std::string deep = "P5\n2 2\n65535\n12345678";
  EXPECT_FALSE(decode_grey_image({reinterpret_cast<const std::uint8_t*>(deep.data()), deep.size()},
                                 GreyDepth::k8Bit, out, error));
  EXPECT_NE(error.find("maxval 65535"), std::string::npos) << error;
  const std::string short_pgm = "P5\n# a comment\n4 4\n255\nabc";
  EXPECT_FALSE(
      decode_grey_image({reinterpret_cast<const std::uint8_t*>(short_pgm.data()), short_pgm.size()},
                        GreyDepth::k8Bit, out, error));
  EXPECT_NE(error.find("ends early"), std::string::npos) << error;
  EXPECT_TRUE(read_grey_image("/nonexistent/stepguard.png", GreyDepth::k8Bit, error).empty());
  EXPECT_EQ(error, "No such file or directory");
}

}  // namespace
}  // namespace stepguard::image_files_test
