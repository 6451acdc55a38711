#include "sharpmesh/io/tet_mesh.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sharpmesh {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("TetMesh: " + what);
}

void check_size(std::size_t size, std::size_t expected, const char* name, const char* per) {
  if (size != 0 && size != expected)
    fail(std::string(name) + " has " + std::to_string(size) + " entries, expected 0 or " +
         std::to_string(expected) + " (one per " + per + ")");
}

template <std::size_t N>
void check_simplex(const std::array<std::uint32_t, N>& v, std::size_t num_points,
                   const char* what, std::size_t index) {
  for (std::size_t i = 0; i < N; ++i) {
    if (v[i] >= num_points)
      fail(std::string(what) + " " + std::to_string(index) + " has vertex id " +
           std::to_string(v[i]) + ", but there are " + std::to_string(num_points) +
           " points");
    for (std::size_t j = 0; j < i; ++j)
      if (v[i] == v[j])
        fail(std::string(what) + " " + std::to_string(index) + " repeats vertex " +
             std::to_string(v[i]));
  }
}

}  // namespace

void validate(const TetMesh& mesh) {
  const std::size_t np = mesh.points.size();
  const std::size_t nt = mesh.tets.size();
  if (np > std::size_t(0x7fffffff)) fail("too many points for the output formats");
  check_size(mesh.tet_region.size(), nt, "tet_region", "tet");
  check_size(mesh.tet_quality.size(), nt, "tet_quality", "tet");
  check_size(mesh.point_owner_dim.size(), np, "point_owner_dim", "point");
  check_size(mesh.point_owner_id.size(), np, "point_owner_id", "point");
  check_size(mesh.point_kind.size(), np, "point_kind", "point");
  check_size(mesh.point_marker.size(), np, "point_marker", "point");
  if (mesh.point_owner_dim.empty() != mesh.point_owner_id.empty())
    fail("point_owner_dim and point_owner_id must be given both or neither");

  for (std::size_t i = 0; i < np; ++i) {
    const auto& p = mesh.points[i];
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      fail("point " + std::to_string(i) + " has a non-finite coordinate");
  }
  for (std::size_t i = 0; i < mesh.point_owner_dim.size(); ++i)
    if (mesh.point_owner_dim[i] < 0 || mesh.point_owner_dim[i] > 3)
      fail("point " + std::to_string(i) + " has owner_dim " +
           std::to_string(mesh.point_owner_dim[i]) + " (expected 0..3)");
  for (std::size_t i = 0; i < mesh.point_kind.size(); ++i) {
    const auto k = static_cast<int>(mesh.point_kind[i]);
    if (k < 0 || k > 3)
      fail("point " + std::to_string(i) + " has kind " + std::to_string(k) +
           " (expected 0..3)");
  }
  for (std::size_t i = 0; i < nt; ++i) check_simplex(mesh.tets[i], np, "tet", i);
  for (std::size_t i = 0; i < mesh.faces.size(); ++i)
    check_simplex(mesh.faces[i].v, np, "face", i);
  for (std::size_t i = 0; i < mesh.edges.size(); ++i)
    check_simplex(mesh.edges[i].v, np, "edge", i);
}

}  // namespace sharpmesh
