#pragma once

#include <charconv>
#include <initializer_list>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "tools/scenegen/scene.h"

namespace stepguard::scenegen {

// Shortest text that reads back to the same double, so a regenerated scene is identical.
inline std::string shortest_text(double v) {
  char buf[64];
  const auto result = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, result.ptr);
}

// Reads a scene file's values, naming source:line:column and the key in every error
// (SceneError). base_dir is where the file's relative paths start (empty: the working
// directory).
class Reader {
 public:
  explicit Reader(std::string source, std::string base_dir = {})
      : source_(std::move(source)), base_dir_(std::move(base_dir)) {}
  const std::string& source() const { return source_; }
  const std::string& base_dir() const { return base_dir_; }

  [[noreturn]] void fail(const YAML::Node& node, const std::string& what) const {
    const YAML::Mark mark = node.Mark();
    std::ostringstream out;
    out << source_;
    if (mark.line >= 0) {
      out << ':' << mark.line + 1 << ':' << mark.column + 1;
    }
    out << ": " << what;
    throw SceneError(out.str());
  }

  void expect_map(const YAML::Node& node, const std::string& where) const {
    if (!node.IsMap()) {
      fail(node, where + ": expected a mapping");
    }
  }

  void check_keys(const YAML::Node& map, std::initializer_list<const char*> allowed,
                  const std::string& where) const {
    expect_map(map, where);
    for (const auto& item : map) {
      const std::string key = item.first.Scalar();
      bool known = false;
      for (const char* name : allowed) {
        known = known || key == name;
      }
      if (!known) {
        fail(item.first, "unknown key '" + key + "' in " + where);
      }
    }
  }

  template <typename T>
  void read(const YAML::Node& map, const char* key, T& out, const std::string& where) const {
    const YAML::Node node = map[key];
    if (!node) {
      return;
    }
    try {
      out = node.as<T>();
    } catch (const YAML::Exception&) {
      fail(node, where + "." + key + ": expected " + kind<T>());
    }
  }

  void read_pair(const YAML::Node& map, const char* key, double& lo, double& hi,
                 const std::string& where) const {
    const YAML::Node node = map[key];
    if (!node) {
      fail(map, where + ": missing '" + key + "'");
    }
    if (!node.IsSequence() || node.size() != 2) {
      fail(node, where + "." + key + ": expected [min, max]");
    }
    try {
      lo = node[0].as<double>();
      hi = node[1].as<double>();
    } catch (const YAML::Exception&) {
      fail(node, where + "." + key + ": expected two numbers");
    }
  }

 private:
  template <typename T>
  static std::string kind() {
    if constexpr (std::is_same_v<T, bool>) {
      return "true or false";
    } else if constexpr (std::is_same_v<T, std::string>) {
      return "a string";
    } else if constexpr (std::is_integral_v<T>) {
      return "an integer";
    } else {
      return "a number";
    }
  }

  std::string source_;
  std::string base_dir_;
};

}  // namespace stepguard::scenegen
