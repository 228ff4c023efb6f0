// The fuzz targets (tests/fuzz/fuzz_targets.h) on their seed corpus, on every input that
// once was a finding (tests/fuzz/regressions), and on real files of ../shared/data: what
// scripts/fuzz explores from, run in every build (ASan and UBSan included). A finding
// aborts the test program.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "support/test_paths.h"
#include "tests/fuzz/fuzz_targets.h"

namespace stepguard::fuzz_corpus_test {
namespace {

namespace fs = std::filesystem;

// Feeds every file of `dir` (its README aside) to the target; the count fed.
int feed(const char* target, const fs::path& dir) {
  const fuzz::Target run = fuzz::target_named(target);
  if (run == nullptr || !fs::is_directory(dir)) {
    return 0;
  }
  int fed = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file() || entry.path().filename() == "README") {
      continue;
    }
    std::ifstream in(entry.path(), std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    SCOPED_TRACE(entry.path().string());
    run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    ++fed;
  }
  return fed;
}

class FuzzCorpus : public ::testing::TestWithParam<const char*> {};

TEST_P(FuzzCorpus, EverySeedAndRegressionPasses) {
  const fs::path fuzz = fs::path(STEPGUARD_SOURCE_DIR) / "tests" / "fuzz";
  EXPECT_GT(feed(GetParam(), fuzz / "corpus" / GetParam()), 0) << "no seeds";
  feed(GetParam(), fuzz / "regressions" / GetParam());
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzCorpus,
                         ::testing::Values("image", "config", "csv", "calibration"));

TEST(FuzzCorpus, RealFilesPass) {
  const fs::path data = STEPGUARD_SHARED_DATA_DIR;
  EXPECT_GT(feed("image", data / "middlebury" / "tsukuba"), 0);
  EXPECT_GT(feed("image", data / "calib" / "opencv-chessboard"), 0);
  EXPECT_GT(feed("config", fs::path(STEPGUARD_SOURCE_DIR) / "config"), 0);
  EXPECT_GT(feed("calibration", data / "calib" / "opencv-chessboard"), 0);
}

}  // namespace
}  // namespace stepguard::fuzz_corpus_test
