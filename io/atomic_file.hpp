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

// While alive, SIGINT, SIGTERM and SIGHUP wait: for a step that must not be cut in two
// (creating and registering a temporary, the renames of a set of files that belong
// together). It blocks them in the calling thread (a handler-based program: they are
// delivered when it ends) and holds the process's write gate, which
// quiesce_and_remove_temporary_files() takes (a program whose signals are taken by a
// thread of its own, where blocking one thread is not enough: the sharpmesh tool).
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

// For a thread that waits for the terminating signals (sigwait) while every other thread
// blocks them: waits until no TerminatingSignalsBlocked is alive (no temporary half
// registered, no set of renames under way), removes the registered temporaries, and
// returns holding the write gate, so no thread starts another write; the caller then ends
// the process. Not async-signal-safe.
void quiesce_and_remove_temporary_files() noexcept;

}  // namespace sharpmesh
