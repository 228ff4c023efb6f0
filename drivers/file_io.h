#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace stepguard {

// The most each kind of input file may hold. A file above its cap is refused before it is
// read: on a 512 MB board, a config of /dev/zero or a 2 GiB "image" would otherwise end the
// service by the kernel's OOM killer.
inline constexpr std::size_t kMaxConfigBytes = std::size_t{1} << 20;      // the shipped: 20 KB
inline constexpr std::size_t kMaxSensorYamlBytes = std::size_t{1} << 20;  // EuRoC's: 1 KB
inline constexpr std::size_t kMaxIndexBytes = std::size_t{64} << 20;      // 1 M rows of data.csv
inline constexpr std::size_t kMaxImageFileBytes = std::size_t{64}
                                                  << 20;  // before the size is known

// The cap of an image file of a known size: 16-bit RGBA samples, stored, plus its chunks.
std::size_t max_image_file_bytes(int width_px, int height_px);

// Reads the whole of a regular file of at most max_bytes into `out` (its capacity reused:
// no allocation when it already holds enough). Refuses, by returning false with the reason
// in `error`, a file that is missing, not a regular file (a directory, a FIFO, a device:
// opened without blocking, never read) or larger than max_bytes.
bool read_regular_file(const std::string& path, std::size_t max_bytes, std::string& out,
                       std::string& error);
bool read_regular_file(const std::string& path, std::size_t max_bytes,
                       std::vector<std::uint8_t>& out, std::string& error);

// A file written whole or not at all: its bytes go to a temporary file beside it, which
// commit() flushes, fsyncs, closes and renames over `path` (then fsyncs the folder), checking
// each step. A full disk is an error of commit(), never a truncated file with a "wrote"
// message. Destroyed without commit(), it removes the temporary file.
class AtomicFile {
 public:
  // Creates the temporary file; throws std::runtime_error naming `path` when it cannot.
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // The stream to write to (fprintf, fwrite).
  std::FILE* stream() const { return file_; }
  // Writes bytes; false once any write has failed (the error is reported by commit()).
  bool write(std::string_view bytes);
  // Makes the file `path`; throws std::runtime_error naming it and the failed step.
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string temporary_path_;
  std::FILE* file_ = nullptr;
};

// An output named on a command line: "-" for stdout; a path that is no regular file (a
// FIFO, /dev/null) written in place; any other path written atomically (AtomicFile).
// finish() checks every step of the writing and throws std::runtime_error naming the path:
// a verb that wrote nothing readable must not exit 0.
class OutputFile {
 public:
  explicit OutputFile(const std::string& path);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::FILE* stream() const;
  void finish();

 private:
  std::string path_;
  std::unique_ptr<AtomicFile> atomic_;
  std::FILE* in_place_ = nullptr;  // stdout, or a file that is not a regular one
};

// Writes a whole file atomically (AtomicFile); throws std::runtime_error naming it.
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace stepguard
