#include "sharpmesh/modules/enclosure.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace sharpmesh {

Enclosure enclosure(const Plc& plc) {
  // Every (triangle, edge) incidence as (edge key, triangle), sorted by key: the
  // triangles of an edge are then one run, and an edge is named by its run.
  struct Incidence {
    std::uint64_t edge;
    std::uint32_t triangle;
  };
  std::vector<Incidence> inc;
  std::uint32_t num_triangles = 0;
  for (Index f = 0; f < plc.num_faces(); ++f) {
    if (plc.face(f).box) continue;
    for (const auto& t : plc.face_triangles(f)) {
      for (int i = 0; i < 3; ++i) {
        const auto [a, b] = std::minmax(t[i], t[(i + 1) % 3]);
        inc.push_back({(std::uint64_t{a} << 32) | b, num_triangles});
      }
      ++num_triangles;
    }
  }
  std::sort(inc.begin(), inc.end(), [](const Incidence& x, const Incidence& y) {
    return x.edge != y.edge ? x.edge < y.edge : x.triangle < y.triangle;
  });
  // Runs: edge e's triangles are inc[run_start[e] .. run_start[e + 1]).
  std::vector<std::uint32_t> run_start;
  std::vector<std::array<std::uint32_t, 3>> edges_of(num_triangles);
  std::vector<std::uint8_t> filled(num_triangles, 0);
  for (std::size_t i = 0; i < inc.size(); ++i) {
    if (i == 0 || inc[i].edge != inc[i - 1].edge) run_start.push_back(static_cast<std::uint32_t>(i));
    const std::uint32_t t = inc[i].triangle;
    edges_of[t][filled[t]++] = static_cast<std::uint32_t>(run_start.size() - 1);
  }
  run_start.push_back(static_cast<std::uint32_t>(inc.size()));

  const std::size_t num_edges = run_start.size() - 1;
  std::vector<std::uint32_t> degree(num_edges);
  std::vector<std::uint32_t> stack;  // edges of degree 1
  for (std::size_t e = 0; e < num_edges; ++e) {
    degree[e] = run_start[e + 1] - run_start[e];
    if (degree[e] == 1) stack.push_back(static_cast<std::uint32_t>(e));
  }
  std::vector<std::uint8_t> removed(num_triangles, 0);
  std::size_t left = num_triangles;
  while (!stack.empty()) {
    const std::uint32_t e = stack.back();
    stack.pop_back();
    if (degree[e] != 1) continue;  // its last triangle went with another free edge
    std::uint32_t t = 0;
    for (std::uint32_t i = run_start[e]; i < run_start[e + 1]; ++i)
      if (!removed[inc[i].triangle]) t = inc[i].triangle;
    removed[t] = 1;
    --left;
    for (const std::uint32_t g : edges_of[t])
      if (--degree[g] == 1) stack.push_back(g);
  }
  return {num_triangles, left};
}

}  // namespace sharpmesh
