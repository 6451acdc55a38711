// Plc::build's steps (implementation detail, shared by plc_builder.cpp, plc_validate.cpp
// and plc_angles.cpp).
#pragma once

#include "sharpmesh/modules/plc.hpp"

namespace sharpmesh {

class PlcBuilder {
 public:
  static Plc build(const PlcInput& input, const Plc::Options& options);

  // Incidence arrays and hash tables from points, segments and faces (and face_tris_).
  static void build_incidence(Plc& plc);
  // Throws InputError when two input features meet other than in a shared vertex or a
  // shared segment (exact; plc_validate.cpp).
  static void validate_intersections(const Plc& plc, const PlcInput& input);
  // Fills plc.angles_ (plc_angles.cpp).
  static void compute_angles(Plc& plc);
};

}  // namespace sharpmesh
