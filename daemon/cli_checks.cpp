#include "daemon/cli_checks.h"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "config/parameters.h"

namespace stepguard {

namespace {

std::string text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

CLI::Validator finite_in(double min, double max, std::string unit, std::string key) {
  const std::string range =
      "[" + text(min) + ", " + text(max) + "]" + (unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [=](std::string& value) -> std::string {
        double number = 0.0;
        const char* end = value.data() + value.size();
        const auto [stop, error] = std::from_chars(value.data(), end, number);
        if (error != std::errc() || stop != end || !(number >= min && number <= max)) {
          return "'" + value + "' is not a number in " + range +
                 (key.empty() ? "" : " (" + key + ")");
        }
        return {};
      },
      "NUMBER in " + range);
}

}  // namespace

CLI::Validator number_in(double min, double max) {
  return finite_in(min, max, "", "");
}

CLI::Validator number_of(std::string_view key) {
  const ParameterSpec* spec = find_parameter(key);
  if (spec == nullptr || (spec->type != ParamType::kReal && spec->type != ParamType::kInteger)) {
    throw std::logic_error("number_of: " + std::string(key) + " is no numeric parameter");
  }
  return finite_in(spec->min, spec->max, std::string(spec->unit), std::string(key));
}

std::string_view unknown_verb(const CLI::App& app, int argc, char** argv) {
  if (argc < 2 || argv[1][0] == '-') {
    return {};
  }
  for (const CLI::App* verb : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (verb->check_name(argv[1])) {
      return {};
    }
  }
  return argv[1];
}

}  // namespace stepguard
