#include "sharpmesh/stages/default_pipeline.hpp"

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/stages/stage0_delaunay.hpp"
#include "sharpmesh/stages/stage1a_groom.hpp"
#include "sharpmesh/stages/stage1b_fs1.hpp"
#include "sharpmesh/stages/stage2a_split.hpp"
#include "sharpmesh/stages/stage2b_lfs.hpp"
#include "sharpmesh/stages/stage2c_collar.hpp"
#include "sharpmesh/stages/stage3_quality.hpp"

#include <algorithm>

namespace sharpmesh {

std::vector<std::string> default_stage_names() { return {"0", "1a", "1b", "2a", "2b", "2c", "3"}; }

void add_default_stages(Pipeline& pipeline, const MeshOptions& options, std::string_view until) {
  validate(options);
  const std::vector<std::string> names = default_stage_names();
  std::size_t last = names.size() - 1;
  if (!until.empty()) {
    const auto it = std::find(names.begin(), names.end(), until);
    if (it == names.end()) {
      std::string known;
      for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
      throw InputError("unknown stage \"" + std::string(until) + "\" (stages: " + known + ")");
    }
    last = static_cast<std::size_t>(it - names.begin());
  }
  for (std::size_t i = 0; i <= last; ++i) {
    const std::string& n = names[i];
    if (n == "0") pipeline.add(make_stage0());
    else if (n == "1a") pipeline.add(make_stage1a());
    else if (n == "1b") pipeline.add(make_stage1b());
    else if (n == "2a") pipeline.add(make_stage2a(options.split_parts));
    else if (n == "2b")
      pipeline.add(make_stage2b(stage2b_level_options(), options.face_witnesses_disjoint
                                                             ? FaceWitnesses::disjoint
                                                             : FaceWitnesses::off_face));
    else if (n == "2c") pipeline.add(make_stage2c(options.collar));
    else if (n == "3") pipeline.add(make_stage3(options.quality));
  }
}

Pipeline make_default_pipeline(Plc plc, const MeshOptions& options, std::string_view until) {
  validate(options);
  Pipeline pipeline(std::move(plc), options.pipeline);
  add_default_stages(pipeline, options, until);
  return pipeline;
}

}  // namespace sharpmesh
