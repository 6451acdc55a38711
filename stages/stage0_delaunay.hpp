// Step 0 (Rand & Walkington, Section 4): the Delaunay tetrahedralization of the input
// points plus 26 points of the enclosing box -- its 8 corners, the midpoints of its 12
// edges and the centres of its 6 faces (Table 1: "the 1556 input points plus 26 points
// for the initial bounding box"). The edge midpoints are owned by the box segments and
// the face centres by the box faces; all 26 are of kind box.
#pragma once

#include "sharpmesh/modules/stage.hpp"

#include <memory>

namespace sharpmesh {

class Stage0Delaunay : public Stage {
 public:
  std::string_view name() const override { return "0"; }
  // Counters: "input points", "box points". Throws std::logic_error when run on a store
  // that already has vertices.
  StageReport run(MeshStore& store, const RunContext& context) override;
};

std::unique_ptr<Stage> make_stage0();

}  // namespace sharpmesh
