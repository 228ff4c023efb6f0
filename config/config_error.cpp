#include "config/config_error.h"

#include <utility>

namespace stepguard {

namespace {

std::string format_all(const std::vector<ConfigIssue>& issues) {
  std::string text;
  for (const ConfigIssue& issue : issues) {
    if (!text.empty())
      text += '\n';
    text += format_issue(issue);
  }
  return text;
}

}  // namespace

std::string format_issue(const ConfigIssue& issue) {
  std::string text = issue.file;
  if (issue.line > 0)
    text += ':' + std::to_string(issue.line) + ':' + std::to_string(issue.column);
  text += ": ";
  if (!issue.key.empty())
    text += issue.key + ": ";
  text += issue.message;
  return text;
}

ConfigError::ConfigError(std::vector<ConfigIssue> issues)
    : std::runtime_error(format_all(issues)), issues_(std::move(issues)) {}

}  // namespace stepguard
