// What a config file may hold before it is read: a regular file of at most 1 MB, of at most
// 10,000 values, and one document; each refused by name, at once, in bounded memory.

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "config/config_error.h"
#include "config/config_loader.h"
#include "support/test_paths.h"

namespace stepguard::config_limits_test {
namespace {

namespace fs = std::filesystem;

// The error of loading `path`, or "" when it loads.
std::string load_error(const std::string& path) {
  try {
    load_config_file(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string parse_error(const std::string& text) {
  try {
    parse_config(text, "site.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigLimits, OnlyRegularFilesAreRead) {
  EXPECT_EQ(load_error("/dev/zero"),
            "/dev/zero: cannot read: is a character device, not a regular file");
  const fs::path fifo =
      fs::temp_directory_path() / ("stepguard-fifo-" + std::to_string(::getpid()));
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(load_error(fifo.string()),
            fifo.string() + ": cannot read: is a FIFO, not a regular file");
  fs::remove(fifo);
  EXPECT_EQ(
      load_error(fs::temp_directory_path().string()),
      fs::temp_directory_path().string() + ": cannot read: is a directory, not a regular file");
}

TEST(ConfigLimits, AFileAboveAMegabyteIsRefusedUnread) {
  const fs::path path = fs::temp_directory_path() / ("stepguard-big-" + std::to_string(::getpid()));
  {
    std::ofstream out(path);
    out << "mount:\n  tilt_deg: 35\n# " << std::string(1 << 20, 'x') << "\n";
  }
  EXPECT_NE(load_error(path.string()).find("is 1048601 bytes, above the 1048576 bytes"),
            std::string::npos)
      << load_error(path.string());
  fs::remove(path);
}

TEST(ConfigLimits, MoreThanTenThousandValuesAreRefused) {
  std::string list = "mount:\n  tilt_deg: [";
  for (int i = 0; i < 20000; ++i) {
    list += "1,";
  }
  list += "1]\n";
  EXPECT_NE(parse_error(list).find("site.yaml:2:"), std::string::npos) << parse_error(list);
  EXPECT_NE(parse_error(list).find("more than 10000 values"), std::string::npos);
}

// 57 bytes on which yaml-cpp 0.7's LoadAll loops, allocating, for ever (a fuzz finding).
TEST(ConfigLimits, ATextYamlCppWouldLoopOnIsRefused) {
  std::ifstream in(STEPGUARD_SOURCE_DIR
                   "/tests/fuzz/regressions/config/loadall-loops-for-ever.yaml",
                   std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(text.size(), 57U);
  EXPECT_NE(parse_error(text), "");
}

}  // namespace
}  // namespace stepguard::config_limits_test
