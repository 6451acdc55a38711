// Shared helpers of the stage tests: corpus inputs and running the default pipeline.
#pragma once

#include "sharpmesh/stages/default_pipeline.hpp"
#include "lemma_checks.hpp"

#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

namespace sharpmesh::test {

// Small inputs that every segment stage is checked on: generated ones (tools/gen), run
// everywhere, and real ones (the third-party corpus), run by the needs:corpus test cases.
inline std::vector<std::string> small_generated() {
  return {"pyramid",      "cube",
          "needle",       "fan",
          "comb",         "cube_slit2deg",
          "tjunction",
          "lshape_hole",  "nested_cubes",
          "wheel12",      "wheel20",
          "coplanar_squares_1e-2", "coplanar_squares_1e-3"};
}
inline std::vector<std::string> small_real() {
  return {"real/example.poly", "real/slit-1.smesh", "real/wedge-1.smesh", "real/schonhardt.off"};
  // Not real/step.off: two of its segments meet at an angle of about 1e-6 rad, and 1b
  // then needs millions of points (Lemma 4 bounds a subsegment at distance x from the
  // vertex by sqrt(2) x sin(angle)); it is the vertex-limit case of the tool's tests.
}

inline MeshOptions quiet_options(int split_parts = 4) {
  MeshOptions o;
  o.split_parts = split_parts;
  o.pipeline.log_progress = false;
  o.pipeline.check_invariants = true;
  return o;
}

// Sharper inputs, heavier in 1b and 2a (about 8000 and 4700 vertices after 1b: Lemma 4
// grades the subsegments near 2.5 degree and 1 degree angles), checked in the 1b tests.
inline std::vector<std::string> sharp_generated() { return {"cone"}; }
inline std::vector<std::string> sharp_real() { return {"real/spike-1-10.smesh"}; }

// The default pipeline on `plc`, run up to and including `until`.
inline Pipeline run_until(const Plc& plc, const std::string& until,
                          const MeshOptions& options = quiet_options()) {
  Pipeline p = make_default_pipeline(plc, options, until);
  p.run();
  return p;
}

// The default pipeline on input `name`, run up to `until`, computed once per test
// executable (several test cases check different properties of the same result).
inline const Pipeline& cached_run(const std::string& name, const std::string& until,
                                  int split_parts = 4) {
  static std::map<std::tuple<std::string, std::string, int>, std::unique_ptr<Pipeline>> cache;
  auto& slot = cache[{name, until, split_parts}];
  if (!slot) slot = std::make_unique<Pipeline>(run_until(load_plc(name), until, quiet_options(split_parts)));
  return *slot;
}

}  // namespace sharpmesh::test
