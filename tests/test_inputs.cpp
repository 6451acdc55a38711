#include "tests/test_inputs.hpp"

#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/io/write_poly.hpp"
#include "tools/gen/generators.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

namespace sharpmesh::test {
namespace {

namespace fs = std::filesystem;

bool succeeds(const std::string& command) {
  return std::system((command + " >/dev/null 2>&1 </dev/null").c_str()) == 0;
}

constexpr std::string_view kRealPrefix = "real/";

}  // namespace

const fs::path& scratch_dir() {
  struct Dir {
    fs::path path;
    Dir() {
      path = fs::temp_directory_path() / ("sharpmesh-test-" + std::to_string(::getpid()));
      fs::remove_all(path);
      fs::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

std::optional<std::string> corpus_dir() {
  const std::string dir = SHARPMESH_CORPUS_DIR;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(fs::path(dir) / "real", ec)) return std::nullopt;
  return dir;
}

std::string corpus_path(std::string_view relative) {
  const auto dir = corpus_dir();
  if (!dir) {
    throw std::runtime_error("the test corpus is absent (SHARPMESH_CORPUS_DIR='" +
                             std::string(SHARPMESH_CORPUS_DIR) + "'), needed for " +
                             std::string(relative) +
                             ": only a test case in the needs:corpus suite may read it");
  }
  return *dir + "/" + std::string(relative);
}

PlcInput test_input(std::string_view name) {
  if (name.starts_with(kRealPrefix)) return read_input(corpus_path(name));
  return gen::example(name);
}

Plc test_plc(std::string_view name, double box_margin) {
  Plc::Options o;
  o.box_margin = box_margin;
  return Plc::build(test_input(name), o);
}

std::string input_file(std::string_view name) {
  if (name.starts_with(kRealPrefix)) return corpus_path(name);
  static std::mutex mutex;
  static std::map<std::string, std::string, std::less<>> written;
  const std::lock_guard lock(mutex);
  if (const auto it = written.find(name); it != written.end()) return it->second;
  const std::string path = (scratch_dir() / (std::string(name) + ".poly")).string();
  write_poly(Plc::build(gen::example(name)), path);
  written.emplace(std::string(name), path);
  return path;
}

std::optional<std::string> python_with(std::string_view module) {
  for (std::string py : {"python3", "/usr/bin/python3"})
    if (succeeds(py + " -c 'import " + std::string(module) + "'")) return py;
  return std::nullopt;
}

Availability resource(std::string_view name) {
  if (name == "corpus") {
    if (corpus_dir()) return {true, {}};
    return {false, "the third-party test corpus is not at SHARPMESH_CORPUS_DIR='" +
                       std::string(SHARPMESH_CORPUS_DIR) +
                       "' (configure with -DSHARPMESH_CORPUS_DIR=<dir holding real/>)"};
  }
  if (name == "gmsh" || name == "tetgen") {
    if (succeeds("command -v " + std::string(name))) return {true, {}};
    return {false, std::string(name) + " is not installed (tools/install-deps.sh installs it)"};
  }
  if (name == "meshio" || name == "vtk") {
    if (python_with(name)) return {true, {}};
    return {false, "no python3 imports " + std::string(name) +
                       " (tools/install-deps.sh installs python3-meshio and python3-vtk9)"};
  }
  return {false, "unknown test resource '" + std::string(name) + "'"};
}

}  // namespace sharpmesh::test
