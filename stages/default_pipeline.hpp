// The paper's pipeline (Rand & Walkington, Section 4): Steps 0, 1a, 1b, 2a, 2b, 2c (the
// collar, MeshOptions::collar) and 3 (quality refinement, MeshOptions::quality). Users
// build other pipelines from the same stages (skip 1b, halves in 2a, no collar, their own
// stage) with Pipeline::add.
#pragma once

#include "sharpmesh/modules/options.hpp"
#include "sharpmesh/modules/pipeline.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace sharpmesh {

// Names of the default stages, in order: "0", "1a", "1b", "2a", "2b", "2c", "3".
std::vector<std::string> default_stage_names();

// Appends the default stages up to and including `until` (all when empty). Throws
// InputError naming the known stages when `until` is not one of them.
void add_default_stages(Pipeline& pipeline, const MeshOptions& options,
                        std::string_view until = {});

// A pipeline on `plc` (built with options.plc_options()) with the default stages up to
// `until`. Validates the options (InputError).
Pipeline make_default_pipeline(Plc plc, const MeshOptions& options, std::string_view until = {});

}  // namespace sharpmesh
