#include "sharpmesh/modules/options.hpp"

#include "sharpmesh/modules/errors.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

namespace sharpmesh {
namespace {

// A value in a message: the shortest form that reads back ("1e-300", not "0.000000").
std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  for (int digits = 1; digits < 17; ++digits) {
    char shorter[32];
    std::snprintf(shorter, sizeof shorter, "%.*g", digits, x);
    if (std::strtod(shorter, nullptr) == x) return shorter;
  }
  return buf;
}

}  // namespace

void validate(const PipelineOptions& options) {
  if (options.threads < 0 || options.threads > PipelineOptions::kMaxThreads)
    throw InputError("option threads must be 0 (all cores) or a number of threads up to " +
                     std::to_string(PipelineOptions::kMaxThreads) + ", got " +
                     std::to_string(options.threads));
  if (options.max_vertices > PipelineOptions::kMaxVertexLimit)
    throw InputError("option max_vertices must be at most " +
                     std::to_string(PipelineOptions::kMaxVertexLimit) +
                     " (vertex ids are 32-bit; 0: no limit), got " +
                     std::to_string(options.max_vertices));
  if (!std::isfinite(options.progress_interval) || options.progress_interval < 0)
    throw InputError("option progress_interval must be a non-negative number of seconds, got " +
                     std::to_string(options.progress_interval));
}

void validate(const MeshOptions& options) {
  if (options.split_parts != 2 && options.split_parts != 4)
    throw InputError("option split_parts must be 2 or 4, got " +
                     std::to_string(options.split_parts));
  for (const auto& [name, margin] : {std::pair{"box_margin", options.box_margin},
                                     std::pair{"domain_box_margin", options.domain_box_margin}})
    if (!(margin > 0) || !(margin <= Plc::Options::kMaxBoxMargin))
      throw InputError(std::string("option ") + name + " must be a positive number at most " +
                       number(Plc::Options::kMaxBoxMargin) + ", got " + number(margin));
  if (!(options.lean.direct_angle >= 0 && options.lean.direct_angle <= 180))
    throw InputError("option lean.direct_angle must be an angle in [0, 180] degrees, got " +
                     number(options.lean.direct_angle));
  if (!(options.lean.cascade_fraction > 0 && options.lean.cascade_fraction <= 1))
    throw InputError("option lean.cascade_fraction must be in (0, 1], got " +
                     number(options.lean.cascade_fraction));
  if (!std::isfinite(options.quality.kappa) || !(options.quality.kappa >= 2))
    throw InputError("option kappa (radius-edge bound) must be a number >= 2, got " +
                     std::to_string(options.quality.kappa));
  const auto threshold = [](const char* name, double v) {
    if (!std::isfinite(v) || !(v > 0) || v > 180)
      throw InputError(std::string("option ") + name + " must be an angle in (0, 180] degrees, got " +
                       std::to_string(v));
  };
  if (!(options.collar.height_factor >= 0.5 && options.collar.height_factor <= 0.75))
    throw InputError("option collar height_factor must be in [0.5, 0.75], got " +
                     std::to_string(options.collar.height_factor));
  if (!(options.collar.height_jitter >= 0 &&
        options.collar.height_factor - options.collar.height_jitter >= 0.5 &&
        options.collar.height_factor + options.collar.height_jitter <= 0.75))
    throw InputError("option collar height_jitter must be >= 0 and keep height_factor -/+ it in "
                     "[0.5, 0.75], got " + std::to_string(options.collar.height_jitter));
  threshold("face_face_threshold", options.collar.face_face_threshold);
  threshold("segment_segment_threshold", options.collar.segment_segment_threshold);
  threshold("segment_face_threshold", options.collar.segment_face_threshold);
  if (!(options.coarsen.min_dihedral > 0 && options.coarsen.min_dihedral <= 60))
    throw InputError("option coarsen.min_dihedral must be an angle in (0, 60] degrees, got " +
                     number(options.coarsen.min_dihedral));
  if (!(options.slivers.min_dihedral > 0 && options.slivers.min_dihedral <= 60))
    throw InputError("option slivers.min_dihedral must be an angle in (0, 60] degrees, got " +
                     number(options.slivers.min_dihedral));
  if (!(options.slivers.budget > 0) || !std::isfinite(options.slivers.budget))
    throw InputError("option slivers.budget must be a positive number, got " +
                     number(options.slivers.budget));
  validate(options.pipeline);
}

}  // namespace sharpmesh
