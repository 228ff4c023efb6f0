// Reading, checking and writing parameter values: the rules every key shares, applied
// with the facts of its declaration in config/parameters.cpp.

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <system_error>
#include <utility>

#include "config/parameters.h"

namespace stepguard {

namespace {

std::string quote_text(std::string_view text) {
  return text.empty() ? std::string("nothing") : "'" + std::string(text) + "'";
}

// Reals as YAML's core schema writes them, without the non-finite words: a stepguard
// parameter is never infinite.
std::optional<double> read_real(std::string_view text) {
  if (!text.empty() && text.front() == '+')
    text.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc{} || end != text.data() + text.size() ||
      !std::isfinite(value))
    return std::nullopt;
  return value;
}

double as_number(const ParamValue& value) {
  if (const auto* real_value = std::get_if<double>(&value))
    return *real_value;
  return static_cast<double>(std::get<std::int64_t>(value));
}

std::string range_text(const ParameterSpec& spec) {
  std::string text = format_number(spec.min) + " .. " + format_number(spec.max);
  if (!spec.unit.empty())
    text += " " + std::string(spec.unit);
  return text;
}

std::string with_unit(const ParameterSpec& spec, double value) {
  std::string text = format_number(value);
  if (!spec.unit.empty())
    text += " " + std::string(spec.unit);
  return text;
}

std::string choices_text(const ParameterSpec& spec) {
  std::string text;
  for (std::string_view choice : spec.choices)
    text += (text.empty() ? "" : ", ") + std::string(choice);
  return text;
}

}  // namespace

std::string_view to_string(ParamType type) {
  switch (type) {
    case ParamType::kReal:
      return "real";
    case ParamType::kInteger:
      return "integer";
    case ParamType::kBoolean:
      return "boolean";
    case ParamType::kEnum:
      return "enum";
    case ParamType::kPath:
      return "path";
    case ParamType::kText:
      return "text";
  }
  return "?";
}

std::optional<ParamValue> parse_value(const ParameterSpec& spec, std::string_view text, bool plain,
                                      std::string* error) {
  std::optional<ParamValue> value;
  switch (spec.type) {
    case ParamType::kReal:
      if (plain) {
        if (const std::optional<double> real_value = read_real(text))
          value = *real_value;
      }
      if (!value)
        *error = "expects a real number, got " +
                 (plain ? quote_text(text) : "the string \"" + std::string(text) + "\"");
      break;
    case ParamType::kInteger: {
      std::string_view digits = text;
      if (!digits.empty() && digits.front() == '+')
        digits.remove_prefix(1);
      std::int64_t integer_value = 0;
      const auto [end, ec] =
          std::from_chars(digits.data(), digits.data() + digits.size(), integer_value);
      const bool whole = !digits.empty() && end == digits.data() + digits.size();
      if (!plain) {
        *error = "expects an integer, got the string \"" + std::string(text) + "\"";
      } else if (whole && ec == std::errc::result_out_of_range) {
        *error = std::string(text) + " is out of range " + range_text(spec);
      } else if (whole && ec == std::errc{}) {
        value = integer_value;
      } else {
        *error = "expects an integer, got " + quote_text(text);
      }
      break;
    }
    case ParamType::kBoolean:
      // YAML 1.1's yes/no/on/off are refused: true and false alone are unambiguous.
      if (plain && (text == "true" || text == "false"))
        value = text == "true";
      else
        *error = "expects true or false, got " +
                 (plain ? quote_text(text) : "the string \"" + std::string(text) + "\"");
      break;
    case ParamType::kEnum:
    case ParamType::kPath:
    case ParamType::kText:
      value = std::string(text);
      break;
  }
  if (!value)
    return std::nullopt;
  std::string why = check_value(spec, *value);
  if (!why.empty()) {
    *error = std::move(why);
    return std::nullopt;
  }
  return value;
}

std::string check_value(const ParameterSpec& spec, const ParamValue& value) {
  switch (spec.type) {
    case ParamType::kReal:
    case ParamType::kInteger: {
      const double number = as_number(value);
      if (!(number >= spec.min && number <= spec.max))
        return format_number(number) + " is out of range " + range_text(spec);
      break;
    }
    case ParamType::kEnum: {
      const std::string& name = std::get<std::string>(value);
      bool known = false;
      for (std::string_view choice : spec.choices)
        known = known || choice == name;
      if (!known)
        return "unknown value " + quote_text(name) + "; expected one of: " + choices_text(spec);
      break;
    }
    case ParamType::kBoolean:
    case ParamType::kPath:
    case ParamType::kText:
      break;
  }
  return spec.rule ? spec.rule(value) : std::string();
}

std::string check_rule(const CrossRule& rule, const Config& config) {
  const ParameterSpec* spec = find_parameter(rule.key);
  const ParameterSpec* other = find_parameter(rule.other);
  const double value = as_number(spec->get(config));
  const double bound = as_number(other->get(config));
  const bool ok = rule.relation == Relation::kGreater ? value > bound : value >= bound;
  if (ok)
    return {};
  const char* relation =
      rule.relation == Relation::kGreater ? "must be greater than " : "must be at least ";
  return relation + std::string(rule.other) + " (" + with_unit(*other, bound) + "), got " +
         with_unit(*spec, value);
}

std::string format_number(double value) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string format_value(const ParameterSpec& spec, const ParamValue& value) {
  switch (spec.type) {
    case ParamType::kReal: {
      std::string text = format_number(std::get<double>(value));
      // A decimal point tells the reader that fractions are accepted.
      if (text.find_first_of(".e") == std::string::npos)
        text += ".0";
      return text;
    }
    case ParamType::kInteger:
      return std::to_string(std::get<std::int64_t>(value));
    case ParamType::kBoolean:
      return std::get<bool>(value) ? "true" : "false";
    case ParamType::kEnum:
      return std::get<std::string>(value);
    case ParamType::kPath:
    case ParamType::kText: {
      std::string text = "\"";
      // Double quotes because a path may hold anything; escapes as YAML reads them.
      static constexpr char kHex[] = "0123456789abcdef";
      for (char c : std::get<std::string>(value)) {
        const auto byte = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
          text += '\\';
          text += c;
        } else if (byte < 0x20 || byte == 0x7f) {
          text += "\\x";
          text += kHex[byte >> 4];
          text += kHex[byte & 0xf];
        } else {
          text += c;
        }
      }
      return text + "\"";
    }
  }
  return {};
}

std::string describe_range(const ParameterSpec& spec) {
  switch (spec.type) {
    case ParamType::kReal:
    case ParamType::kInteger:
      return spec.unit.empty() ? range_text(spec)
                               : std::string(spec.unit) + ", " + format_number(spec.min) + " .. " +
                                     format_number(spec.max);
    case ParamType::kBoolean:
      return "true or false";
    case ParamType::kEnum:
      return "one of: " + choices_text(spec);
    case ParamType::kPath:
      return "path";
    case ParamType::kText:
      return "text";
  }
  return {};
}

}  // namespace stepguard
