#pragma once

#include <stdexcept>
#include <string>

namespace stepguard {

// A recording that cannot be read as asked: the message names the file, and the row or
// frame, that failed.
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace stepguard
