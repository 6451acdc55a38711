#include "sharpmesh/io/write_mesh.hpp"

#include "sharpmesh/io/detail/writers.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace sharpmesh {
namespace {

constexpr std::array<std::string_view, 4> kFormats = {"node", "vtu", "mesh", "msh"};

// The formats asked for, checked, once each, in kFormats order.
std::vector<std::string_view> chosen(const std::vector<std::string>& formats) {
  for (const auto& f : formats)
    if (std::find(kFormats.begin(), kFormats.end(), f) == kFormats.end()) {
      std::string known;
      for (auto k : kFormats) known += (known.empty() ? "" : ", ") + std::string(k);
      throw std::invalid_argument("unknown mesh format '" + f + "' (known: " + known + ")");
    }
  std::vector<std::string_view> out;
  for (auto k : kFormats)
    if (std::find(formats.begin(), formats.end(), k) != formats.end()) out.push_back(k);
  return out;
}

void add(detail::WriteSet& set, const TetMesh& mesh, const std::string& prefix,
         std::string_view format) {
  if (format == "node") detail::add_tetgen(set, mesh, prefix);
  else if (format == "vtu") detail::add_vtu(set, mesh, prefix + ".vtu");
  else if (format == "mesh") detail::add_medit(set, mesh, prefix + ".mesh");
  else detail::add_gmsh(set, mesh, prefix + ".msh");
}

}  // namespace

std::span<const std::string_view> mesh_formats() { return kFormats; }

std::vector<std::string> mesh_files(const std::string& prefix,
                                    const std::vector<std::string>& formats) {
  const TetMesh empty;
  detail::WriteSet set;
  for (auto f : chosen(formats)) add(set, empty, prefix, f);
  return set.paths();
}

std::vector<std::string> write_mesh(const TetMesh& mesh, const std::string& prefix,
                                    const std::vector<std::string>& formats) {
  const auto list = chosen(formats);
  validate(mesh);
  detail::WriteSet set;
  for (auto f : list) add(set, mesh, prefix, f);
  return set.commit();
}

}  // namespace sharpmesh
