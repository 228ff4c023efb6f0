#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace stepguard {

// One problem found in a configuration source. A file's issues carry the 1-based position
// of the offending text; issues of the command line or of a Config built in code carry
// line 0 and column 0, meaning "no position".
struct ConfigIssue {
  std::string file;  // file path, or a source name such as "command line"
  int line = 0;      // 1-based; 0 = no position
  int column = 0;    // 1-based; 0 = no position
  std::string key;   // dotted key ("mount.tilt_deg"), a section name, or empty
  std::string message;
};

// "FILE:LINE:COL: KEY: MESSAGE", leaving out the position when there is none and the key
// when the issue concerns no key (a syntax error, an unreadable file).
std::string format_issue(const ConfigIssue& issue);

// Every issue of one configuration source at once, so a user fixes a file in one pass
// rather than one error per run. what() holds one formatted issue per line.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<ConfigIssue> issues);

  const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

}  // namespace stepguard
