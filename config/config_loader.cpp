#include "config/config_loader.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "config/parameters.h"
#include "drivers/file_io.h"

namespace stepguard {

namespace {

constexpr const char* kCommandLine = "command line";

// More values than any configuration has (the shipped one: about 200). yaml-cpp takes a few
// hundred bytes a node: the 1 MB a config file may hold could become hundreds of MB.
constexpr std::size_t kMaxYamlNodes = 10000;

// The documents of a YAML text and its nodes, counted from the parser's events without
// building them, and stopped at kMaxYamlNodes.
class YamlCensus : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> documents;  // the first node of each
  std::size_t nodes = 0;

  void OnDocumentStart(const YAML::Mark& /*mark*/) override { starting_ = true; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t /*anchor*/) override { node(mark); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t /*anchor*/) override { node(mark); }
  void OnScalar(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t /*anchor*/,
                const std::string& /*value*/) override {
    node(mark);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& /*tag*/,
                       YAML::anchor_t /*anchor*/, YAML::EmitterStyle::value /*style*/) override {
    node(mark);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& mark, const std::string& /*tag*/, YAML::anchor_t /*anchor*/,
                  YAML::EmitterStyle::value /*style*/) override {
    node(mark);
  }
  void OnMapEnd() override {}

 private:
  void node(const YAML::Mark& mark) {
    if (starting_) {
      documents.push_back(mark);
      starting_ = false;
    }
    if (++nodes > kMaxYamlNodes) {
      throw YAML::ParserException(mark, "more than " + std::to_string(kMaxYamlNodes) +
                                            " values; a configuration holds a few hundred");
    }
  }
  bool starting_ = false;
};

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// "; did you mean 'X'?" for the candidate nearest to name, if it is near enough to be a
// typo of it (two edits, or a third of the name for long ones); otherwise empty.
std::string did_you_mean(std::string_view name, const std::vector<std::string_view>& candidates) {
  std::string_view best;
  std::size_t best_distance = std::max<std::size_t>(2, name.size() / 3) + 1;
  for (std::string_view candidate : candidates) {
    const std::size_t distance = edit_distance(name, candidate);
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  return best.empty() ? std::string() : "; did you mean '" + std::string(best) + "'?";
}

// The hint for a key name that is not in `section`: a near name of the section, or the
// section the name belongs to if it was put in the wrong one.
std::string key_hint(std::string_view section, std::string_view name) {
  std::vector<std::string_view> names;
  for (const ParameterSpec& spec : parameters()) {
    if (spec.section() == section)
      names.push_back(spec.name());
  }
  std::string hint = did_you_mean(name, names);
  if (!hint.empty())
    return hint;
  for (const ParameterSpec& spec : parameters()) {
    if (spec.name() == name)
      return "; did you mean '" + std::string(spec.key) + "'?";
  }
  return {};
}

std::string section_hint(std::string_view name) {
  std::vector<std::string_view> names;
  for (const SectionSpec& section : sections())
    names.push_back(section.name);
  std::string hint = did_you_mean(name, names);
  if (!hint.empty())
    return hint;
  for (const ParameterSpec& spec : parameters()) {
    if (spec.name() == name)
      return "; '" + std::string(name) + "' is a key of section '" + std::string(spec.section()) +
             "'";
  }
  return {};
}

std::string node_kind(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Scalar:
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string expectation(const ParameterSpec& spec) {
  switch (spec.type) {
    case ParamType::kReal:
      return "a real number";
    case ParamType::kInteger:
      return "an integer";
    case ParamType::kBoolean:
      return "true or false";
    case ParamType::kEnum:
      return describe_range(spec);
    case ParamType::kPath:
      return "a path";
    case ParamType::kText:
      return "text";
  }
  return {};
}

// Reads one YAML document into a Config, collecting every issue on the way.
class FileReader {
 public:
  FileReader(std::string source, const Config& base) : source_(std::move(source)), config_(base) {}

  Config read(const std::string& text);

 private:
  void add(const YAML::Mark& mark, std::string key, std::string message);
  void read_root(const YAML::Node& root);
  void read_section(const SectionSpec& section, const YAML::Node& node);
  void read_value(const ParameterSpec& spec, const YAML::Mark& key_mark, const YAML::Node& value);
  void check_rules();

  std::string source_;
  Config config_;
  std::vector<ConfigIssue> issues_;
  std::map<std::string, YAML::Mark, std::less<>> set_keys_;  // at the mark of their key
  std::set<std::string, std::less<>> refused_keys_;
};

void FileReader::add(const YAML::Mark& mark, std::string key, std::string message) {
  // yaml-cpp counts from 0 and uses -1 for "no position".
  const bool positioned = mark.line >= 0 && mark.column >= 0;
  issues_.push_back({source_, positioned ? mark.line + 1 : 0, positioned ? mark.column + 1 : 0,
                     std::move(key), std::move(message)});
}

Config FileReader::read(const std::string& text) {
  YAML::Node root;
  YamlCensus census;
  try {
    // The first two documents' events only: yaml-cpp 0.7's LoadAll can loop for ever,
    // allocating, on a malformed text (tests/fuzz/regressions/config; fixed upstream after
    // 0.8 by jbeder/yaml-cpp#1319), and a second document is all there is to know of more.
    std::istringstream stream(text);
    YAML::Parser parser(stream);
    for (int document = 0; document < 2 && parser.HandleNextDocument(census); ++document) {
    }
    root = YAML::Load(text);
  } catch (const YAML::ParserException& error) {
    add(error.mark, "", error.msg);
    throw ConfigError(std::move(issues_));
  } catch (const YAML::Exception& error) {
    add(error.mark, "", error.msg);
    throw ConfigError(std::move(issues_));
  }
  if (census.documents.size() > 1)
    add(census.documents[1], "", "a second YAML document starts here; the configuration is one");
  read_root(root);
  check_rules();
  if (!issues_.empty()) {
    // Rules are checked last but belong where their key is, as a compiler lists errors.
    std::stable_sort(issues_.begin(), issues_.end(), [](const auto& a, const auto& b) {
      return std::pair(a.line, a.column) < std::pair(b.line, b.column);
    });
    throw ConfigError(std::move(issues_));
  }
  return config_;
}

void FileReader::read_root(const YAML::Node& root) {
  if (root.IsNull())  // an empty file, or comments only
    return;
  if (!root.IsMap()) {
    add(root.Mark(), "", "the top level must be a map of sections, got " + node_kind(root));
    return;
  }
  // yaml-cpp keeps every entry of a repeated key but looks up only the first, so a repeat
  // would silently lose one of the two: refuse it.
  std::map<std::string, int, std::less<>> seen;
  for (const auto& entry : root) {
    const YAML::Node& name_node = entry.first;
    if (!name_node.IsScalar()) {
      add(name_node.Mark(), "", "a section name must be a word, got " + node_kind(name_node));
      continue;
    }
    const std::string& name = name_node.Scalar();
    const SectionSpec* section = find_section(name);
    if (!section) {
      add(name_node.Mark(), name, "unknown section" + section_hint(name));
      continue;
    }
    const auto [first, inserted] = seen.emplace(name, name_node.Mark().line + 1);
    if (!inserted) {
      add(name_node.Mark(), name,
          "duplicate section (first at line " + std::to_string(first->second) + ")");
      continue;
    }
    read_section(*section, entry.second);
  }
}

void FileReader::read_section(const SectionSpec& section, const YAML::Node& node) {
  // A section whose keys are all commented out is null, and means "all defaults".
  if (node.IsNull())
    return;
  if (!node.IsMap()) {
    add(node.Mark(), std::string(section.name),
        "a section must be a map of keys, got " + node_kind(node));
    return;
  }
  std::map<std::string, int, std::less<>> seen;
  for (const auto& entry : node) {
    const YAML::Node& name_node = entry.first;
    if (!name_node.IsScalar()) {
      add(name_node.Mark(), std::string(section.name),
          "a key must be a word, got " + node_kind(name_node));
      continue;
    }
    const std::string& name = name_node.Scalar();
    std::string key = std::string(section.name) + "." + name;
    const ParameterSpec* spec = find_parameter(key);
    if (!spec) {
      add(name_node.Mark(), key, "unknown key" + key_hint(section.name, name));
      continue;
    }
    const auto [first, inserted] = seen.emplace(name, name_node.Mark().line + 1);
    if (!inserted) {
      add(name_node.Mark(), key,
          "duplicate key (first at line " + std::to_string(first->second) + ")");
      refused_keys_.insert(key);
      continue;
    }
    read_value(*spec, name_node.Mark(), entry.second);
  }
}

void FileReader::read_value(const ParameterSpec& spec, const YAML::Mark& key_mark,
                            const YAML::Node& value) {
  std::string key(spec.key);
  std::string error;
  std::optional<ParamValue> parsed;
  YAML::Mark mark = value.Mark();
  if (value.IsNull()) {
    // The mark of an empty value is the next token's, so point at the key instead.
    mark = key_mark;
    error = spec.type == ParamType::kPath   ? "has no value; write \"\" for an empty path"
            : spec.type == ParamType::kText ? "has no value; write \"\" for no text"
                                            : "has no value";
  } else if (!value.IsScalar()) {
    error = "expects " + expectation(spec) + ", got " + node_kind(value);
  } else {
    // yaml-cpp tags plain scalars "?" and quoted ones "!": strings, as !!str is. The core
    // schema's !!float, !!int and !!bool name what a plain scalar would be read as.
    const std::string& tag = value.Tag();
    const bool plain = tag == "?" || tag == "tag:yaml.org,2002:float" ||
                       tag == "tag:yaml.org,2002:int" || tag == "tag:yaml.org,2002:bool";
    parsed = parse_value(spec, value.Scalar(), plain, &error);
  }
  if (!parsed) {
    add(mark, key, error);
    refused_keys_.insert(key);
    return;
  }
  spec.set(config_, *parsed);
  set_keys_.emplace(key, key_mark);
}

void FileReader::check_rules() {
  for (const CrossRule& rule : cross_rules()) {
    // A refused value was replaced by its default; a rule on it would report a conflict
    // the user did not write.
    if (refused_keys_.count(rule.key) || refused_keys_.count(rule.other))
      continue;
    std::string why = check_rule(rule, config_);
    if (why.empty())
      continue;
    auto where = set_keys_.find(rule.key);
    if (where == set_keys_.end())
      where = set_keys_.find(rule.other);
    add(where != set_keys_.end() ? where->second : YAML::Mark::null_mark(), std::string(rule.key),
        std::move(why));
  }
}

std::string trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos)
    return {};
  const auto last = text.find_last_not_of(" \t");
  return std::string(text.substr(first, last - first + 1));
}

std::optional<ConfigIssue> apply_one(Config& config, const std::string& assignment) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos)
    return ConfigIssue{kCommandLine, 0, 0, assignment,
                       "expected KEY=VALUE, e.g. mount.tilt_deg=35"};
  std::string key = trim(std::string_view(assignment).substr(0, equals));
  const ParameterSpec* spec = find_parameter(key);
  if (!spec) {
    std::vector<std::string_view> keys;
    for (const ParameterSpec& candidate : parameters())
      keys.push_back(candidate.key);
    std::string hint = did_you_mean(key, keys);
    if (hint.empty()) {
      const auto dot = key.find('.');
      hint = key_hint(dot == std::string::npos ? "" : std::string_view(key).substr(0, dot),
                      dot == std::string::npos ? key : std::string_view(key).substr(dot + 1));
    }
    return ConfigIssue{kCommandLine, 0, 0, key, "unknown key" + hint};
  }
  // The shell has already removed any quotes, so the value is taken as a plain scalar.
  std::string error;
  const std::optional<ParamValue> value =
      parse_value(*spec, std::string_view(assignment).substr(equals + 1), true, &error);
  if (!value)
    return ConfigIssue{kCommandLine, 0, 0, key, error};
  spec->set(config, *value);
  return std::nullopt;
}

std::vector<ConfigIssue> validation_issues(const Config& config, const std::string& source_name) {
  std::vector<ConfigIssue> issues;
  std::set<std::string_view> refused;
  for (const ParameterSpec& spec : parameters()) {
    std::string why = check_value(spec, spec.get(config));
    if (!why.empty()) {
      issues.push_back({source_name, 0, 0, std::string(spec.key), std::move(why)});
      refused.insert(spec.key);
    }
  }
  for (const CrossRule& rule : cross_rules()) {
    if (refused.count(rule.key) || refused.count(rule.other))
      continue;
    std::string why = check_rule(rule, config);
    if (!why.empty())
      issues.push_back({source_name, 0, 0, std::string(rule.key), std::move(why)});
  }
  return issues;
}

}  // namespace

Config load_config_file(const std::string& path) {
  return load_config_file(path, Config{});
}

Config load_config_file(const std::string& path, const Config& base) {
  std::string text;
  std::string error;
  if (!read_regular_file(path, kMaxConfigBytes, text, error))
    throw ConfigError({{path, 0, 0, "", "cannot read: " + error}});
  return FileReader(path, base).read(text);
}

Config parse_config(const std::string& yaml_text, const std::string& source_name) {
  return FileReader(source_name, Config{}).read(yaml_text);
}

Config parse_config(const std::string& yaml_text, const std::string& source_name,
                    const Config& base) {
  return FileReader(source_name, base).read(yaml_text);
}

void apply_override(Config& config, const std::string& assignment) {
  if (std::optional<ConfigIssue> issue = apply_one(config, assignment))
    throw ConfigError({std::move(*issue)});
}

void apply_overrides(Config& config, std::span<const std::string> assignments) {
  std::vector<ConfigIssue> issues;
  for (const std::string& assignment : assignments) {
    if (std::optional<ConfigIssue> issue = apply_one(config, assignment))
      issues.push_back(std::move(*issue));
  }
  for (ConfigIssue& issue : validation_issues(config, kCommandLine))
    issues.push_back(std::move(issue));
  if (!issues.empty())
    throw ConfigError(std::move(issues));
}

void validate(const Config& config, const std::string& source_name) {
  std::vector<ConfigIssue> issues = validation_issues(config, source_name);
  if (!issues.empty())
    throw ConfigError(std::move(issues));
}

}  // namespace stepguard
