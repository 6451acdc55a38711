// Running the built `sharpmesh` tool as a child process from the tool tests
// (tests/tools/*.test.cpp): a scratch directory per test process, shell quoting, the
// exit code and captured stdout/stderr, and small file helpers.
#pragma once

#include "tests/test_inputs.hpp"

#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace sharpmesh::tool_test {

namespace fs = std::filesystem;

// A scratch directory for this test process (tests/test_inputs.hpp), removed at exit.
inline const fs::path& scratch() { return sharpmesh::test::scratch_dir(); }

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

// Single-quoted for the shell.
inline std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Result {
  int code = -1;    // exit status; -1 if the tool did not exit normally (crash, signal)
  std::string out;  // its stdout
  std::string err;  // its stderr
  // The last line of stdout.
  std::string last_line() const {
    std::string s = out;
    while (!s.empty() && s.back() == '\n') s.pop_back();
    const auto nl = s.rfind('\n');
    return nl == std::string::npos ? s : s.substr(nl + 1);
  }
};

// Runs `EXECUTABLE ARGS` (ARGS already shell-quoted where needed).
inline Result run_program(const std::string& executable, const std::string& args) {
  static int counter = 0;
  const fs::path out = scratch() / ("stdout." + std::to_string(counter));
  const fs::path err = scratch() / ("stderr." + std::to_string(counter++));
  const std::string cmd =
      quote(executable) + " " + args + " >" + quote(out.string()) + " 2>" + quote(err.string());
  const int status = std::system(cmd.c_str());
  Result r;
  if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

// Runs `sharpmesh ARGS`.
inline Result run(const std::string& args) { return run_program(SHARPMESH_TOOL, args); }

// A file holding input `name`: a generated input written as .poly, or "real/<file>" of
// the third-party corpus (tests/test_inputs.hpp).
using sharpmesh::test::input_file;

inline bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

}  // namespace sharpmesh::tool_test
