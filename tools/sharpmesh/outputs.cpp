#include "tools/sharpmesh/outputs.hpp"

#include "tools/sharpmesh/commands.hpp"

#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace sharpmesh::cli {

namespace fs = std::filesystem;

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  const fs::path pa = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path pb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return pa == pb;
}

std::pair<std::string, std::string> overwritten_input(const std::vector<std::string>& outputs,
                                                      const std::vector<std::string>& inputs) {
  for (const std::string& out : outputs)
    for (const std::string& in : inputs)
      if (same_file(out, in)) return {out, in};
  return {};
}

std::string next_tetgen_prefix(const std::string& stem) {
  const std::size_t dot = stem.rfind('.');
  if (dot != std::string::npos && dot + 1 < stem.size() && stem.size() - dot <= 10) {
    bool digits = true;
    for (std::size_t i = dot + 1; i < stem.size(); ++i)
      digits = digits && std::isdigit(static_cast<unsigned char>(stem[i]));
    if (digits) return stem.substr(0, dot + 1) + std::to_string(std::stoll(stem.substr(dot + 1)) + 1);
  }
  return stem + ".1";
}

void check_can_write(const std::vector<std::string>& outputs) {
  for (const std::string& out : outputs) {
    std::error_code ec;
    if (fs::is_directory(out, ec)) throw OutputError("cannot write " + out + ": it is a directory");
    fs::path dir = fs::path(out).parent_path();
    if (dir.empty()) dir = ".";
    const fs::file_status st = fs::status(dir, ec);
    if (!fs::exists(st))
      throw OutputError("cannot write " + out + ": its directory " + dir.string() +
                        " does not exist");
    if (!fs::is_directory(st))
      throw OutputError("cannot write " + out + ": " + dir.string() + " is not a directory");
    if (::access(dir.c_str(), W_OK | X_OK) != 0)
      throw OutputError("cannot write " + out + ": " + dir.string() + ": " + std::strerror(errno));
  }
}

}  // namespace sharpmesh::cli
