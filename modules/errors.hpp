// Errors the library reports to its callers. The tool maps InputError and PrecisionError
// to exit code 2 and other MeshingErrors to exit code 1 (docs/tool.md, exit codes).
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

// The refinement reached the resolution of double precision: a point it constructs rounds
// onto a vertex that exists, onto a chain neighbour, or coincides with another in a face's
// frame. That happens when input features are closer than the arithmetic can separate, so
// the tool reports it as bad input (exit 2), naming the features; Plc::build refuses the
// cases it can foresee (segments and box gaps too short, docs/plc.md "Scale").
class PrecisionError : public MeshingError {
 public:
  using MeshingError::MeshingError;
};

}  // namespace sharpmesh
