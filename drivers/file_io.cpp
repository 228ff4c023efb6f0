#include "drivers/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace stepguard {

namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode))
    return "a directory";
  if (S_ISFIFO(mode))
    return "a FIFO";
  if (S_ISCHR(mode))
    return "a character device";
  if (S_ISBLK(mode))
    return "a block device";
  if (S_ISSOCK(mode))
    return "a socket";
  return "not a regular file";
}

// Closes a descriptor on every path out.
struct Descriptor {
  int fd = -1;
  ~Descriptor() {
    if (fd >= 0)
      ::close(fd);
  }
};

template <typename Buffer>
bool read_bounded(const std::string& path, std::size_t max_bytes, Buffer& out, std::string& error) {
  // O_NONBLOCK: opening a FIFO with no writer would block forever; it is refused below.
  Descriptor file{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY)};
  if (file.fd < 0) {
    error = std::strerror(errno);
    return false;
  }
  struct stat status {};
  if (::fstat(file.fd, &status) != 0) {
    error = std::strerror(errno);
    return false;
  }
  if (!S_ISREG(status.st_mode)) {
    error = "is " + kind_of(status.st_mode) + ", not a regular file";
    return false;
  }
  const auto size = static_cast<std::size_t>(status.st_size);
  if (size > max_bytes) {
    error = "is " + std::to_string(size) + " bytes, above the " + std::to_string(max_bytes) +
            " bytes this kind of file may hold";
    return false;
  }
  // One byte more than the size: a file that grows while it is read is still bounded.
  out.resize(size + 1);
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t n = ::read(file.fd, out.data() + got, out.size() - got);
    if (n < 0 && errno == EINTR)
      continue;
    if (n < 0) {
      error = std::string("read error: ") + std::strerror(errno);
      return false;
    }
    if (n == 0)
      break;
    got += static_cast<std::size_t>(n);
  }
  if (got > max_bytes) {
    error = "grew above the " + std::to_string(max_bytes) + " bytes this kind of file may hold";
    return false;
  }
  out.resize(got);
  return true;
}

// error 0: a write failed earlier, its errno overwritten since (stdio keeps only a flag).
[[noreturn]] void fail(const std::string& path, const std::string& step, int error) {
  throw std::runtime_error(path + ": cannot write (" + step + "): " +
                           (error != 0 ? std::strerror(error)
                                       : "a write failed: the disk is full, or the device failed"));
}

}  // namespace

std::size_t max_image_file_bytes(int width_px, int height_px) {
  const std::size_t pixels = static_cast<std::size_t>(width_px > 0 ? width_px : 0) *
                             static_cast<std::size_t>(height_px > 0 ? height_px : 0);
  return 8 * pixels + (std::size_t{1} << 20);
}

bool read_regular_file(const std::string& path, std::size_t max_bytes, std::string& out,
                       std::string& error) {
  return read_bounded(path, max_bytes, out, error);
}

bool read_regular_file(const std::string& path, std::size_t max_bytes,
                       std::vector<std::uint8_t>& out, std::string& error) {
  return read_bounded(path, max_bytes, out, error);
}

AtomicFile::AtomicFile(std::string path)
    : path_(std::move(path)), temporary_path_(path_ + ".tmp-" + std::to_string(::getpid())) {
  file_ = std::fopen(temporary_path_.c_str(), "wbx");
  if (file_ == nullptr && errno == EEXIST) {  // left by a process of the same id that died
    std::remove(temporary_path_.c_str());
    file_ = std::fopen(temporary_path_.c_str(), "wbx");
  }
  if (file_ == nullptr) {
    fail(path_, "create " + temporary_path_, errno);
  }
}

AtomicFile::~AtomicFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::remove(temporary_path_.c_str());
  }
}

bool AtomicFile::write(std::string_view bytes) {
  return std::fwrite(bytes.data(), 1, bytes.size(), file_) == bytes.size();
}

void AtomicFile::commit() {
  if (file_ == nullptr) {
    throw std::logic_error(path_ + ": committed twice");
  }
  std::FILE* file = file_;
  file_ = nullptr;
  const auto give_up = [&](const char* step, int error) {
    std::remove(temporary_path_.c_str());
    fail(path_, step, error);
  };
  // The flush first: it retries what the buffer holds, and its errno is the cause (ENOSPC);
  // the error flag then tells of a write that failed before, its errno long gone.
  if (std::fflush(file) != 0) {
    const int error = errno;
    std::fclose(file);
    give_up("write", error);
  }
  if (std::ferror(file) != 0) {
    std::fclose(file);
    give_up("write", 0);
  }
  if (::fsync(::fileno(file)) != 0) {
    const int error = errno;
    std::fclose(file);
    give_up("fsync", error);
  }
  if (std::fclose(file) != 0) {
    give_up("close", errno);
  }
  if (std::rename(temporary_path_.c_str(), path_.c_str()) != 0) {
    give_up("rename", errno);
  }
  // The rename itself is durable once the folder is.
  const std::size_t slash = path_.rfind('/');
  const std::string folder = slash == std::string::npos ? "." : path_.substr(0, slash + 1);
  Descriptor dir{::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC)};
  if (dir.fd >= 0 && ::fsync(dir.fd) != 0 && errno != EINVAL) {
    fail(path_, "fsync of its folder", errno);
  }
}

OutputFile::OutputFile(const std::string& path) : path_(path) {
  struct stat status {};
  if (path == "-") {
    in_place_ = stdout;
  } else if (::stat(path.c_str(), &status) == 0 && !S_ISREG(status.st_mode)) {
    if (S_ISDIR(status.st_mode)) {
      throw std::runtime_error(path + ": cannot write: is a directory");
    }
    in_place_ = std::fopen(path.c_str(), "w");
    if (in_place_ == nullptr) {
      fail(path, "open", errno);
    }
  } else {
    atomic_ = std::make_unique<AtomicFile>(path);
  }
}

OutputFile::~OutputFile() {
  if (in_place_ != nullptr && in_place_ != stdout) {
    std::fclose(in_place_);
  }
}

std::FILE* OutputFile::stream() const {
  return atomic_ ? atomic_->stream() : in_place_;
}

void OutputFile::finish() {
  if (atomic_) {
    atomic_->commit();
    return;
  }
  std::FILE* file = in_place_;
  if (file == nullptr) {
    throw std::logic_error(path_ + ": finished twice");
  }
  errno = 0;
  const bool flushed = std::fflush(file) == 0;
  const int error = !flushed ? errno : 0;  // see AtomicFile::commit()
  const bool ok = flushed && std::ferror(file) == 0;
  if (file != stdout) {
    in_place_ = nullptr;
    if (std::fclose(file) != 0 && ok) {
      fail(path_ == "-" ? "standard output" : path_, "close", errno);
    }
  }
  if (!ok) {
    fail(path_ == "-" ? "standard output" : path_, "write", error);
  }
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  AtomicFile file(path);
  file.write(bytes);
  file.commit();
}

}  // namespace stepguard
