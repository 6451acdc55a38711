#include "tools/bench/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/ptrace.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace sharpmesh::bench {

namespace {

std::uint64_t vm_hwm_of(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream fields(line.substr(6));
      std::uint64_t kib = 0;
      fields >> kib;
      return kib * 1024;
    }
  }
  return 0;
}

int wait_retry(pid_t pid, int& status) {
  for (;;) {
    const pid_t r = waitpid(pid, &status, 0);
    if (r >= 0 || errno != EINTR) return r < 0 ? -1 : 0;
  }
}

}  // namespace

std::optional<ChildResult> run_child(const std::vector<std::string>& argv, bool quiet_stderr,
                                     bool measure_peak) {
  if (argv.empty()) return std::nullopt;
  std::string exe = argv[0];
  if (exe.find('/') == std::string::npos) {
    const auto found = find_on_path(exe);
    if (!found) return std::nullopt;
    exe = *found;
  }
  if (access(exe.c_str(), X_OK) != 0) return std::nullopt;

  // Everything the child needs is prepared before fork (only async-signal-safe calls
  // between fork and exec: the parent may have other threads).
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  int pipe_fd[2];
  if (pipe2(pipe_fd, O_CLOEXEC) != 0) throw std::system_error(errno, std::generic_category(), "pipe2");

  const pid_t pid = fork();
  if (pid < 0) throw std::system_error(errno, std::generic_category(), "fork");
  if (pid == 0) {
    const int null_in = open("/dev/null", O_RDONLY);
    if (null_in >= 0) dup2(null_in, STDIN_FILENO);
    if (quiet_stderr) {
      const int null_out = open("/dev/null", O_WRONLY);
      if (null_out >= 0) dup2(null_out, STDERR_FILENO);
    }
    dup2(pipe_fd[1], STDOUT_FILENO);  // dup2 clears O_CLOEXEC on the new descriptor
    if (measure_peak) ptrace(PTRACE_TRACEME, 0, nullptr, nullptr);
    execv(exe.c_str(), args.data());
    _exit(127);
  }
  close(pipe_fd[1]);

  // A reader thread drains the pipe, so a chatty child never blocks on a full pipe while
  // this thread waits for its ptrace stops.
  ChildResult result;
  std::thread reader([fd = pipe_fd[0], &out = result.out] {
    char buf[65536];
    for (;;) {
      const ssize_t got = read(fd, buf, sizeof buf);
      if (got > 0) {
        out.append(buf, static_cast<std::size_t>(got));
      } else if (got == 0 || errno != EINTR) {
        break;
      }
    }
  });

  int status = 0;
  bool traced = false;
  for (;;) {
    if (wait_retry(pid, status) != 0) {
      reader.join();
      close(pipe_fd[0]);
      throw std::system_error(errno, std::generic_category(), "waitpid");
    }
    if (WIFEXITED(status) || WIFSIGNALED(status)) break;
    if (!WIFSTOPPED(status)) continue;
    if (!traced) {
      // The stop after a traced execv: ask for the exit event only.
      traced = true;
      ptrace(PTRACE_SETOPTIONS, pid, nullptr, reinterpret_cast<void*>(PTRACE_O_TRACEEXIT));
      ptrace(PTRACE_CONT, pid, nullptr, nullptr);
    } else if ((status >> 8) == (SIGTRAP | (PTRACE_EVENT_EXIT << 8))) {
      result.peak_rss_bytes = vm_hwm_of(pid);  // its memory is still mapped here
      ptrace(PTRACE_CONT, pid, nullptr, nullptr);
    } else {
      // Any other signal stop: deliver the signal.
      ptrace(PTRACE_CONT, pid, nullptr, reinterpret_cast<void*>(static_cast<long>(WSTOPSIG(status))));
    }
  }
  reader.join();
  close(pipe_fd[0]);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::string executable_dir(const char* argv0) {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) return self.parent_path().string();
  const auto p = std::filesystem::absolute(argv0 ? argv0 : ".", ec);
  return p.parent_path().string();
}

std::optional<std::string> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  if (!path) return std::nullopt;
  std::stringstream dirs(path);
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/" + name;
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

TempDir::TempDir() {
  const char* base = std::getenv("TMPDIR");
  std::string templ = std::string(base && *base ? base : "/tmp") + "/sharpmesh-bench.XXXXXX";
  if (!mkdtemp(templ.data())) throw std::system_error(errno, std::generic_category(), "mkdtemp " + templ);
  path_ = templ;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

}  // namespace sharpmesh::bench
