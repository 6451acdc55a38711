// Running a peer program (tetgen, sharpmesh-bench-cgal) as a child process and
// capturing its standard output.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sharpmesh::bench {

struct ChildResult {
  int exit_code = -1;  // the exit status, or 128 + signal number if killed
  std::string out;     // everything the child wrote to stdout
  // The child's own peak resident set (VmHWM of its program image, read just before it
  // exits), 0 if not measured. Not getrusage's ru_maxrss: on Linux that also counts the
  // parent's resident set at fork/exec time.
  std::uint64_t peak_rss_bytes = 0;
};

// Runs argv[0] (searched on PATH when it has no '/') with the arguments argv[1..],
// stdin from /dev/null, stderr to ours unless quiet_stderr. With measure_peak, the child
// is traced (ptrace, exit events only) so its VmHWM can be read as it exits; if tracing
// is refused, peak_rss_bytes stays 0. Returns nothing if the program cannot be found.
std::optional<ChildResult> run_child(const std::vector<std::string>& argv, bool quiet_stderr,
                                     bool measure_peak = false);

// The directory of the running executable (from /proc/self/exe, else argv0's).
std::string executable_dir(const char* argv0);

// The full path of an executable `name` on PATH, or nothing.
std::optional<std::string> find_on_path(const std::string& name);

// A fresh, private temporary directory (mkdtemp under TMPDIR or /tmp), removed with all
// its files when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace sharpmesh::bench
