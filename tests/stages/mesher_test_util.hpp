// Shared helpers of the tests that run the Mesher (stages/mesher.hpp): quiet options, and
// the quality report over the tets the mesh is made of.
#pragma once

#include "sharpmesh/modules/quality_report.hpp"
#include "sharpmesh/modules/regions.hpp"
#include "sharpmesh/stages/mesher.hpp"

#include <vector>

namespace sharpmesh::test {

inline MeshOptions quiet() {
  MeshOptions o;
  o.pipeline.log_progress = false;
  return o;
}

// quality_report over the tets Step 3 refined: the domain's when the plan is domain-only.
inline QualityReport mesher_quality(const Mesher& m, double kappa) {
  const MeshStore& store = m.pipeline().store();
  std::vector<char> excluded;
  if (m.plan().domain_only) excluded = compute_regions(store).dropped_tet_flags(store.delaunay());
  return quality_report(store, kappa, excluded);
}

}  // namespace sharpmesh::test
