#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

#include "config/config.h"

namespace stepguard {

// A structured field of a log event, as journald stores it (NAME=value); a tester filters
// on them with journalctl HAZARD=danger.
struct LogField {
  const char* name;
  std::string value;
};

// Writes log events to journald with their fields when the process runs under systemd
// (stderr is the journal stream named by JOURNAL_STREAM), otherwise to stderr as one line.
class Logger {
 public:
  explicit Logger(LogLevel level);

  void set_level(LogLevel level) { level_ = level; }
  bool enabled(LogLevel level) const { return level >= level_; }
  bool to_journal() const { return journal_; }

  void log(LogLevel level, std::string_view message, std::initializer_list<LogField> fields = {});

  void debug(std::string_view m, std::initializer_list<LogField> f = {}) {
    log(LogLevel::kDebug, m, f);
  }
  void info(std::string_view m, std::initializer_list<LogField> f = {}) {
    log(LogLevel::kInfo, m, f);
  }
  void warning(std::string_view m, std::initializer_list<LogField> f = {}) {
    log(LogLevel::kWarning, m, f);
  }
  void error(std::string_view m, std::initializer_list<LogField> f = {}) {
    log(LogLevel::kError, m, f);
  }

 private:
  LogLevel level_;
  bool journal_ = false;
};

// Whether stderr is the journal stream systemd set up for this process.
bool stderr_is_journal();

}  // namespace stepguard
