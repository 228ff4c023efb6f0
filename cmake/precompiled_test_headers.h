// The test executables' precompiled header (stepguard_precompile_test_headers in
// CMakeLists.txt): GoogleTest, OpenCV's core and imgproc, and the standard headers nearly
// every test source parses. Precompiled, the test sources build in 30 % less time, and CI
// builds them four times (release, ASan, TSan's threaded few, armhf).
//
// Marked a system header because it is one: through a precompiled header GCC 12 reports
// its own false positives inside the standard library's inlined code (-Warray-bounds in
// std::string's operator+) against the sources that use it.
#pragma GCC system_header

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
