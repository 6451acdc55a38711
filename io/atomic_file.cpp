#include "sharpmesh/io/atomic_file.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <mutex>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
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

// The temporary files open right now, for remove_temporary_files(), which a signal
// handler calls: fixed slots of lock-free atomics and plain char arrays, so reading them
// needs neither a lock nor an allocation. State 0: free, 1: being filled, 2: live.
struct TempSlot {
  std::atomic<int> state{0};
  char path[4096];
};
constexpr int kTempSlots = 64;  // nested write sets hold at most a dozen at once
TempSlot g_temp_slots[kTempSlots];
static_assert(std::atomic<int>::is_always_lock_free);

int register_temporary(const std::string& temp_path) {
  if (temp_path.size() >= sizeof(TempSlot::path)) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    int expected = 0;
    if (!g_temp_slots[i].state.compare_exchange_strong(expected, 1)) continue;
    std::memcpy(g_temp_slots[i].path, temp_path.c_str(), temp_path.size() + 1);
    g_temp_slots[i].state.store(2);
    return i;
  }
  return -1;  // not tracked: a signal would leave it, and the next run removes it
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_temp_slots[slot].state.store(0);
}

// The temporaries are named TARGET.tmp-PID-COUNT-STAMP. One whose process is gone was left
// by a run that was killed (SIGKILL, a crash, a power cut): writing TARGET again removes
// it. A live process's temporaries are left alone, whoever it is.
void remove_stale_temporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const std::string prefix = target.filename().string() + ".tmp-";
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    // PID-COUNT-STAMP: three runs of digits.
    const std::string rest = name.substr(prefix.size());
    int fields = 1;
    bool ok = std::isdigit(static_cast<unsigned char>(rest.front())) != 0;
    for (std::size_t i = 0; ok && i < rest.size(); ++i) {
      if (rest[i] == '-') {
        ok = i + 1 < rest.size() && rest[i - 1] != '-';
        ++fields;
      } else {
        ok = std::isdigit(static_cast<unsigned char>(rest[i])) != 0;
      }
    }
    if (!ok || fields != 3) continue;
    const long pid = std::strtol(rest.c_str(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours
    fs::remove(it->path(), ec);
    ec.clear();
  }
}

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

namespace {
std::recursive_mutex& write_gate() {
  static std::recursive_mutex gate;
  return gate;
}
}  // namespace

TerminatingSignalsBlocked::TerminatingSignalsBlocked() {
  write_gate().lock();
  sigset_t block;
  sigemptyset(&block);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&block, sig);
  pthread_sigmask(SIG_BLOCK, &block, &old_);
}

TerminatingSignalsBlocked::~TerminatingSignalsBlocked() {
  pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  write_gate().unlock();
}

void quiesce_and_remove_temporary_files() noexcept {
  write_gate().lock();  // never released: the process is about to end
  remove_temporary_files();
}

void remove_temporary_files() noexcept {
  for (TempSlot& slot : g_temp_slots)
    if (slot.state.load() == 2) ::unlink(slot.path);
}

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& body) {
  remove_stale_temporaries(path);
  std::string temp_path;
  // The terminating signals wait while the temporary is created and registered: one
  // arriving between the two would leave a file remove_temporary_files() does not know.
  std::optional<TerminatingSignalsBlocked> blocked(std::in_place);
  const int fd = create_temporary(path, temp_path);
  struct Registration {
    int slot;
    ~Registration() { unregister_temporary(slot); }
  } registration{register_temporary(temp_path)};
  blocked.reset();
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
