#include "sharpmesh/modules/options.hpp"

#include "sharpmesh/modules/errors.hpp"

#include <cmath>
#include <string>

namespace sharpmesh {

void validate(const PipelineOptions& options) {
  if (options.threads < 0)
    throw InputError("option threads must be 0 (all cores) or positive, got " +
                     std::to_string(options.threads));
  if (!std::isfinite(options.progress_interval) || options.progress_interval < 0)
    throw InputError("option progress_interval must be a non-negative number of seconds, got " +
                     std::to_string(options.progress_interval));
}

void validate(const MeshOptions& options) {
  if (options.split_parts != 2 && options.split_parts != 4)
    throw InputError("option split_parts must be 2 or 4, got " +
                     std::to_string(options.split_parts));
  if (!std::isfinite(options.box_margin) || !(options.box_margin > 0))
    throw InputError("option box_margin must be a positive number, got " +
                     std::to_string(options.box_margin));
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
  threshold("face_face_threshold", options.collar.face_face_threshold);
  threshold("segment_segment_threshold", options.collar.segment_segment_threshold);
  threshold("segment_face_threshold", options.collar.segment_face_threshold);
  validate(options.pipeline);
}

}  // namespace sharpmesh
