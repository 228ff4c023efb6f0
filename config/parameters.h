#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "config/config.h"

namespace stepguard {

// The kind of value a parameter holds, which decides how its YAML text is read.
enum class ParamType : std::uint8_t { kReal, kInteger, kBoolean, kEnum, kPath, kText };

// The YAML and documentation word for a type ("real", "integer", ...).
std::string_view to_string(ParamType type);

// One parameter's value detached from a Config. Integers are held wider than the int
// fields so that a too-large value is reported as out of range rather than wrapped; enums
// are held by name.
using ParamValue = std::variant<double, std::int64_t, bool, std::string>;

// The declaration of one configuration key: everything about it except its default,
// which is the default member initialiser of its field and is read through get() from a
// default-constructed Config. The table of all of them lives in config/parameters.cpp.
struct ParameterSpec {
  std::string_view key;  // "section.name"
  ParamType type;
  std::string_view unit;  // "m", "deg", "px", ...; empty for pure numbers and non-numbers
  double min;             // inclusive range of reals and integers; unused otherwise
  double max;
  std::span<const std::string_view> choices;  // enum names, indexed by the enumerator value
  std::string_view description;               // one line, shown in the YAML and the docs
  // A rule beyond the range (the block size's oddness): nullptr, or a function returning
  // the reason a value in range is refused, empty if it is accepted.
  std::string (*rule)(const ParamValue& value);
  // Type-checked access to the field, generated from member pointers.
  ParamValue (*get)(const Config& config);
  void (*set)(Config& config, const ParamValue& value);  // value must be valid

  std::string_view section() const { return key.substr(0, key.find('.')); }
  std::string_view name() const { return key.substr(key.find('.') + 1); }
  ParamValue default_value() const { return get(Config{}); }
};

// A section of the file: one member of Config.
struct SectionSpec {
  std::string_view name;
  std::string_view description;
};

// How the two keys of a CrossRule must relate.
enum class Relation : std::uint8_t { kGreater, kGreaterOrEqual };

// A rule between two numeric keys: `key` must relate to `other` as `relation` says. The
// issue is reported against `key`, the later of the two in the table, so that it points
// at the value a reader of the file meets second.
struct CrossRule {
  std::string_view key;
  Relation relation;
  std::string_view other;
};

// Every parameter, in file order (section by section).
std::span<const ParameterSpec> parameters();
// Every section, in file order.
std::span<const SectionSpec> sections();
// The rules between parameters.
std::span<const CrossRule> cross_rules();

// The parameter of a dotted key, or nullptr.
const ParameterSpec* find_parameter(std::string_view key);
// The section of a name, or nullptr.
const SectionSpec* find_section(std::string_view name);

// Reads a value from its text. `plain` is false for quoted YAML scalars, which are
// strings and therefore refused where a number or boolean is expected. Checks the type,
// the range, the enum names and the rule; on failure returns nothing and sets `*error`.
std::optional<ParamValue> parse_value(const ParameterSpec& spec, std::string_view text, bool plain,
                                      std::string* error);

// Checks a value already of the spec's type against its range, names and rule. Returns
// the reason it is refused, or an empty string.
std::string check_value(const ParameterSpec& spec, const ParamValue& value);

// Checks one cross-parameter rule on a Config. Returns the reason it fails, or empty.
std::string check_rule(const CrossRule& rule, const Config& config);

// The value as YAML text that reads back to the same value: shortest round-trip reals
// with a decimal point (0.78, 38.0), double-quoted strings.
std::string format_value(const ParameterSpec& spec, const ParamValue& value);

// A number in its shortest round-trip form without a forced decimal point (38, 0.78).
std::string format_number(double value);

// The range part of the documentation ("m, 0.2 .. 2.5", "one of: fail, skip").
std::string describe_range(const ParameterSpec& spec);

}  // namespace stepguard
