#include "daemon/logger.h"

#include <sys/stat.h>
#include <sys/uio.h>
#include <syslog.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

#include <systemd/sd-journal.h>

namespace stepguard {

namespace {

int priority(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return LOG_DEBUG;
    case LogLevel::kInfo:
      return LOG_INFO;
    case LogLevel::kWarning:
      return LOG_WARNING;
    case LogLevel::kError:
      return LOG_ERR;
  }
  return LOG_INFO;
}

const char* level_name(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarning:
      return "warning";
    case LogLevel::kError:
      return "error";
  }
  return "info";
}

}  // namespace

bool stderr_is_journal() {
  // systemd sets JOURNAL_STREAM=<device>:<inode> of the stream it connected stderr to.
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) {
    return false;
  }
  struct stat st {};
  if (fstat(2, &st) != 0) {
    return false;
  }
  unsigned long long device = 0, inode = 0;
  if (std::sscanf(stream, "%llu:%llu", &device, &inode) != 2) {
    return false;
  }
  return device == st.st_dev && inode == st.st_ino;
}

Logger::Logger(LogLevel level) : level_(level), journal_(stderr_is_journal()) {}

void Logger::log(LogLevel level, std::string_view message, std::initializer_list<LogField> fields) {
  if (!enabled(level)) {
    return;
  }
  if (journal_) {
    std::vector<std::string> entries;
    entries.reserve(fields.size() + 3);
    entries.push_back("MESSAGE=" + std::string(message));
    entries.push_back("PRIORITY=" + std::to_string(priority(level)));
    entries.push_back("SYSLOG_IDENTIFIER=stepguard");
    for (const LogField& field : fields) {
      entries.push_back(std::string(field.name) + "=" + field.value);
    }
    std::vector<iovec> iov(entries.size());
    for (std::size_t i = 0; i < entries.size(); ++i) {
      iov[i].iov_base = entries[i].data();
      iov[i].iov_len = entries[i].size();
    }
    sd_journal_sendv(iov.data(), static_cast<int>(iov.size()));
    return;
  }
  std::string line = "stepguard: ";
  line += level_name(level);
  line += ": ";
  line += message;
  if (fields.size() > 0) {
    line += " (";
    bool first = true;
    for (const LogField& field : fields) {
      if (!first) {
        line += ' ';
      }
      first = false;
      line += field.name;
      line += '=';
      line += field.value;
    }
    line += ')';
  }
  line += '\n';
  std::fputs(line.c_str(), stderr);
}

}  // namespace stepguard
