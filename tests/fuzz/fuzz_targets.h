#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace stepguard::fuzz {

// The fuzz targets: each feeds one input to a parser as the service or a verb would, and
// aborts (a finding) only when a parser crashes or breaks its promise: a config that loads
// but fails validation, a calibration that loads but is no geometry. Run by libFuzzer
// (tests/fuzz/fuzz_main.cpp, scripts/fuzz) and, on the seed corpus and every regression
// input, by the unit tests (tests/unit/fuzz_corpus_test.cpp).

// PNG, PGM/PPM and JPEG decoding, to 8 bits and as stored, with and without an expected
// size.
void image(const std::uint8_t* data, std::size_t size);
// A YAML config file, read as `stepguard -c` reads one.
void config(const std::uint8_t* data, std::size_t size);
// A recording's indexes: a camera's data.csv, imu0/data.csv, labels.csv, a TUM index.
void csv(const std::uint8_t* data, std::size_t size);
// Calibrations: EuRoC sensor.yaml files (cam0's and imu0's, then cam1's after a line
// "#cam1"; the same text for both without one), a calibration file of stepguard
// calibrate, and the service's kept row correction.
void calibration(const std::uint8_t* data, std::size_t size);

// A target by its name ("image", "config", "csv", "calibration"), or nullptr.
using Target = void (*)(const std::uint8_t*, std::size_t);
Target target_named(std::string_view name);

}  // namespace stepguard::fuzz
