// Header-only, POSIX. Running a program as a child process with a timeout, its output in
// a log file, and the small file helpers the benchmarks that drive our own tools use
// (`sharpmesh-bench mesh`, mesh_command.cpp; `sharpmesh-bench size`, size_command.cpp).
//
// Unlike run_child (child_process.hpp), which captures a peer's stdout in memory and can
// measure its VmHWM by tracing it, run_timed kills a child that runs too long, so it suits
// meshing runs that may not terminate.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/ptrace.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tools/bench/stats.hpp"

namespace sharpmesh::bench {

// ---- a child process with a timeout ----

struct TimedRun {
  bool started = false;
  bool timed_out = false;
  int exit_code = -1;  // exit status, or 128 + signal
  double wall_seconds = kUnknown;
  double cpu_seconds = kUnknown;  // the child's user + system time (wait4's rusage)
  double peak_mb = kUnknown;      // the child's ru_maxrss (Linux: includes our RSS at fork)
  // With measure_peak: the child's own VmHWM as it exits (MiB), else kUnknown.
  double peak_hwm_mb = kUnknown;
};

// The VmHWM of process pid (/proc/PID/status) in MiB, kUnknown if unreadable.
inline double vm_hwm_mb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream fields(line.substr(6));
      double kib = 0;
      if (fields >> kib) return kib / 1024.0;
    }
  }
  return kUnknown;
}

// Runs argv with stdin from /dev/null and stdout+stderr to log_path, in its own process
// group; after timeout seconds the group is killed (SIGKILL). Wall time is measured from
// fork to reap (steady clock). With measure_peak the child is traced (ptrace, its exit
// event only, as run_child does) so its own VmHWM can be read as it exits: ru_maxrss also
// counts our resident set at fork time. If tracing is refused, peak_hwm_mb stays unknown.
inline TimedRun run_timed(const std::vector<std::string>& argv, const std::string& log_path, double timeout,
                          bool measure_peak = false) {
  TimedRun r;
  // Everything the child needs is prepared before fork.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) return r;
  if (pid == 0) {
    ::setpgid(0, 0);
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in >= 0) ::dup2(in, 0);
    if (out >= 0) {
      ::dup2(out, 1);
      ::dup2(out, 2);
    }
    if (measure_peak) ::ptrace(PTRACE_TRACEME, 0, nullptr, nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  r.started = true;
  int status = 0;
  struct rusage usage {};
  bool traced = false;
  // A ptrace stop of the traced child: the stop after its execvp (ask for the exit event
  // only), its exit event (read its VmHWM while its memory is still mapped), or a signal
  // (deliver it).
  const auto resume = [&] {
    if (!traced) {
      traced = true;
      ::ptrace(PTRACE_SETOPTIONS, pid, nullptr, reinterpret_cast<void*>(PTRACE_O_TRACEEXIT));
      ::ptrace(PTRACE_CONT, pid, nullptr, nullptr);
    } else if ((status >> 8) == (SIGTRAP | (PTRACE_EVENT_EXIT << 8))) {
      r.peak_hwm_mb = vm_hwm_mb(pid);
      ::ptrace(PTRACE_CONT, pid, nullptr, nullptr);
    } else {
      ::ptrace(PTRACE_CONT, pid, nullptr, reinterpret_cast<void*>(static_cast<long>(WSTOPSIG(status))));
    }
  };
  for (;;) {
    const pid_t w = ::wait4(pid, &status, WNOHANG, &usage);
    if (w == pid && WIFSTOPPED(status)) {
      resume();
      continue;
    }
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (elapsed > timeout) {
      r.timed_out = true;
      if (measure_peak) r.peak_hwm_mb = vm_hwm_mb(pid);  // its peak until now
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
      for (;;) {
        const pid_t k = ::wait4(pid, &status, 0, &usage);
        if (k < 0 && errno == EINTR) continue;
        if (k == pid && WIFSTOPPED(status)) {  // its exit event, or a stop that raced with the kill
          ::ptrace(PTRACE_CONT, pid, nullptr, nullptr);
          continue;
        }
        break;
      }
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(elapsed < 1 ? 2 : 20));
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status)) r.exit_code = 128 + WTERMSIG(status);
  const auto secs = [](const timeval& tv) { return static_cast<double>(tv.tv_sec) + 1e-6 * static_cast<double>(tv.tv_usec); };
  r.cpu_seconds = secs(usage.ru_utime) + secs(usage.ru_stime);
  r.peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // KiB -> MiB
  if (r.exit_code == 127) r.started = false;
  return r;
}

// "yes" (exit 0), "timeout" or "error" (not started, non-zero exit, killed by a signal).
inline std::string terminated_of(const TimedRun& r) {
  if (!r.started) return "error";
  if (r.timed_out) return "timeout";
  return r.exit_code == 0 ? "yes" : "error";
}

// ---- files ----

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The last non-empty line of text (without its line end).
inline std::string last_line(const std::string& text) {
  auto end = text.find_last_not_of("\n\r ");
  if (end == std::string::npos) return "";
  const auto begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1, end - (begin == std::string::npos ? 0 : begin + 1) + 1);
}

// The first number of the first non-comment line of a TetGen file (.node, .ele, .poly):
// its count of points or tets; kUnknown if there is none.
inline double header_count(const std::string& path) {
  std::ifstream in(path);
  double n = kUnknown;
  for (std::string line; std::getline(in, line);) {
    const auto p = line.find_first_not_of(" \t\r");
    if (p == std::string::npos || line[p] == '#') continue;
    std::istringstream ls(line);
    ls >> n;
    break;
  }
  return n;
}

// Tokens of the non-comment lines of a TetGen file (.poly, .node, .ele).
inline std::vector<std::vector<std::string>> poly_lines(const std::string& text) {
  std::vector<std::vector<std::string>> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream ls(line);
    std::vector<std::string> tokens;
    for (std::string t; ls >> t;) tokens.push_back(t);
    if (!tokens.empty()) lines.push_back(std::move(tokens));
  }
  return lines;
}

}  // namespace sharpmesh::bench
