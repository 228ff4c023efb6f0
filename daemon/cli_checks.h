#pragma once

#include <string_view>

#include <CLI/CLI.hpp>

namespace stepguard {

// A number option's check: a finite number in [min, max] (CLI11's own Range lets NaN
// through, and an unsigned option takes -1 as 2^64-1). CLI11 names the option in the error.
CLI::Validator number_in(double min, double max);

// The same, for an option that sets a configuration key: its declared range and unit
// (config/parameters.cpp), and the key named in the error.
CLI::Validator number_of(std::string_view key);

// The verb named on a command line when CLI11 does not know it ("A subcommand is required"
// is its word for it), else empty: argv[1] when it is not an option and no verb of `app`.
std::string_view unknown_verb(const CLI::App& app, int argc, char** argv);

}  // namespace stepguard
