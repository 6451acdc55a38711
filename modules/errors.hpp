// Errors the library reports to its callers. The tool maps InputError to exit code 2 and
// MeshingError to exit code 1 (docs/tool.md, exit codes).
#pragma once

#include <stdexcept>
#include <string>

namespace sharpmesh {

// Bad input: an unreadable or malformed file, or a PLC that fails validation. The
// message names the file, the line or the feature ids and the measured quantity.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, int line, const std::string& what)
      : std::runtime_error(format(file, line, what)), file_(std::move(file)), line_(line) {}
  explicit InputError(const std::string& what) : std::runtime_error(what), line_(0) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }  // 0 when no line applies

 private:
  static std::string format(const std::string& file, int line, const std::string& what) {
    std::string s = file.empty() ? std::string("<input>") : file;
    if (line > 0) {
      s += ':';
      s += std::to_string(line);
    }
    s += ": ";
    s += what;
    return s;
  }
  std::string file_;
  int line_;
};

// Meshing could not complete (for example the vertex limit was reached).
class MeshingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sharpmesh
