#include "sharpmesh/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <streambuf>
#include <system_error>
#include <vector>

namespace sharpmesh {
namespace {

[[noreturn]] void throw_errno(int err, const std::string& what) {
  throw std::system_error(err, std::generic_category(), what);
}

// An output stream buffer over a POSIX file descriptor; remembers the first write error.
class FdStreamBuf : public std::streambuf {
 public:
  explicit FdStreamBuf(int fd) : fd_(fd), buffer_(kBufferSize) {
    setp(buffer_.data(), buffer_.data() + buffer_.size());
  }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type ch) override {
    if (!flush_buffer()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return flush_buffer() ? 0 : -1; }

 private:
  static constexpr std::size_t kBufferSize = 1 << 16;

  bool flush_buffer() {
    const char* p = pbase();
    std::size_t left = static_cast<std::size_t>(pptr() - pbase());
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (error_ == 0) error_ = errno;
        return false;
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    setp(buffer_.data(), buffer_.data() + buffer_.size());
    return true;
  }

  int fd_;
  int error_ = 0;
  std::vector<char> buffer_;
};

// Creates a new file beside `path` with a unique name; returns its descriptor.
int create_temporary(const std::string& path, std::string& temp_path) {
  static std::atomic<unsigned> counter{0};
  const auto stamp = static_cast<unsigned long long>(
      std::chrono::steady_clock::now().time_since_epoch().count());
  for (int attempt = 0; attempt < 100; ++attempt) {
    temp_path = path + ".tmp-" + std::to_string(::getpid()) + "-" +
                std::to_string(counter.fetch_add(1)) + "-" + std::to_string(stamp % 1000003);
    const int fd = ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) throw_errno(errno, "cannot create a temporary file beside " + path);
  }
  throw_errno(EEXIST, "cannot create a temporary file beside " + path);
}

}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& body) {
  std::string temp_path;
  const int fd = create_temporary(path, temp_path);
  auto discard = [&] {
    ::close(fd);
    ::unlink(temp_path.c_str());
  };
  try {
    FdStreamBuf buf(fd);
    std::ostream out(&buf);
    body(out);
    out.flush();
    if (buf.error() != 0) throw_errno(buf.error(), "cannot write " + path);
    if (!out) throw_errno(EIO, "cannot write " + path);
  } catch (...) {
    discard();
    throw;
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    discard();
    throw_errno(err, "cannot write " + path);
  }
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp_path.c_str());
    throw_errno(err, "cannot write " + path);
  }
  if (std::rename(temp_path.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp_path.c_str());
    throw_errno(err, "cannot write " + path);
  }
}

}  // namespace sharpmesh
