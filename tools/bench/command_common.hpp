// Header-only. What the two commands that run sharpmesh and TetGen as child processes
// (mesh_command.cpp, size_command.cpp) share in setting up a run: the executables they
// run, their work directory, the corpus files they read and where their JSON lines go.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "tools/bench/child_process.hpp"
#include "tools/bench/json.hpp"

namespace sharpmesh::bench {

// The sharpmesh executable `sharpmesh-bench COMMAND` runs: `tool` (--tool), else the
// sharpmesh beside sharpmesh-bench. Nothing if it is not executable, which it says on
// stderr ("sharpmesh-bench COMMAND: no sharpmesh executable at PATH (--tool)").
inline std::optional<std::string> sharpmesh_executable(const std::string& tool, const char* argv0,
                                                       const char* command) {
  std::string path = tool.empty() ? executable_dir(argv0) + "/sharpmesh" : tool;
  if (::access(path.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "sharpmesh-bench %s: no sharpmesh executable at %s (--tool)\n", command, path.c_str());
    return std::nullopt;
  }
  return path;
}

// TetGen as --tetgen names it: a name without '/' is searched on PATH (nothing if it is
// not there), a path is taken as given (unchecked: what a missing TetGen means is the
// command's to say).
inline std::optional<std::string> tetgen_executable(const std::string& tetgen) {
  return tetgen.find('/') == std::string::npos ? find_on_path(tetgen) : std::optional(tetgen);
}

// The work directory: `work` (--work), created with its parents; if empty, a fresh
// temporary one that `tmp` then holds (and removes with all its files as it dies).
inline std::string work_directory(const std::string& work, std::unique_ptr<TempDir>& tmp) {
  if (!work.empty()) {
    std::filesystem::create_directories(work);
    return work;
  }
  tmp = std::make_unique<TempDir>();
  return tmp->path();
}

// The input formats of a corpus's real/ folder (docs/benchmarks.md).
inline const std::vector<std::string> kRealExtensions{".poly", ".smesh", ".off", ".stl", ".obj", ".mesh"};

// The regular files of `dir` whose extension is one of `extensions`, sorted; none if
// `dir` cannot be read.
inline std::vector<std::filesystem::path> files_with_extensions(const std::filesystem::path& dir,
                                                               const std::vector<std::string>& extensions) {
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    if (!e.is_regular_file()) continue;
    const std::string ext = e.path().extension().string();
    if (std::find(extensions.begin(), extensions.end(), ext) != extensions.end()) found.push_back(e.path());
  }
  std::sort(found.begin(), found.end());
  return found;
}

// The commands' JSON lines, one a row: each on stdout, flushed at once, and with --json
// (a non-empty path) in that file too, flushed likewise, so a killed run keeps its rows.
class JsonLines {
 public:
  explicit JsonLines(const std::string& path) {
    if (!path.empty()) file_.open(path);
  }
  void write(const JsonObject& row) {
    const std::string line = row.str();
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
    if (file_) file_ << line << '\n' << std::flush;
  }

 private:
  std::ofstream file_;
};

}  // namespace sharpmesh::bench
