// Writing a file so that a failure never leaves a half-written file over a good one
// (docs/architecture.md, "Bad input"): the body writes into a temporary file in the same directory,
// which is flushed, synced and then renamed over the target in one step.
#pragma once

#include <csignal>
#include <functional>
#include <ostream>
#include <string>

namespace sharpmesh {

// Calls `body` with a stream writing to a new temporary file beside `path`, then
// renames that file to `path` (atomic on POSIX file systems). The stream is binary (no
// newline translation). If `body` throws, or writing, syncing or renaming fails, the
// temporary file is removed, `path` is left as it was, and the exception propagates;
// I/O failures are reported as std::system_error naming the path and the OS error.
//
// The temporary file is named PATH.tmp-PID-COUNT-STAMP. Before writing, temporaries of
// PATH left by a process that no longer exists (a run killed by SIGKILL or a crash) are
// removed.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& body);

// While alive, SIGINT, SIGTERM and SIGHUP wait (blocked in the calling thread, delivered
// when it ends): for a sequence of renames that must not be cut in two, such as the
// commit of a set of files that belong together.
class TerminatingSignalsBlocked {
 public:
  TerminatingSignalsBlocked();
  ~TerminatingSignalsBlocked();
  TerminatingSignalsBlocked(const TerminatingSignalsBlocked&) = delete;
  TerminatingSignalsBlocked& operator=(const TerminatingSignalsBlocked&) = delete;

 private:
  sigset_t old_;
};

// Removes every temporary file that write_file_atomically calls (of any thread) have open
// at this moment. Async-signal-safe (it only reads atomics and calls unlink), so that a
// program's SIGINT or SIGTERM handler can call it before the process ends; the library
// installs no handler itself (the sharpmesh tool does, tools/sharpmesh/main.cpp).
void remove_temporary_files() noexcept;

}  // namespace sharpmesh
