// Header-only. What the two commands that run sharpmesh and TetGen as child processes
// (mesh_command.cpp, size_command.cpp) share in setting up a run: the executables they
// run and their work directory.
#pragma once

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "tools/bench/child_process.hpp"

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

}  // namespace sharpmesh::bench
