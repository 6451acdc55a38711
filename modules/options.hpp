// Options of the meshing pipeline: plain documented structs with defaults (DESIGN.md,
// "Stages and the pipeline"). PipelineOptions configure the runner (modules/pipeline.hpp)
// for any list of stages; MeshOptions add what the paper's stages take
// (stages/default_pipeline.hpp).
#pragma once

#include "modules/plc.hpp"

#include <cstddef>

namespace sharpmesh {

#ifdef NDEBUG
inline constexpr bool kDebugBuild = false;
#else
inline constexpr bool kDebugBuild = true;
#endif

// Options of the pipeline runner, whatever its stages.
struct PipelineOptions {
  // Vertex limit: an insertion that would make the 3D mesh hold more than max_vertices
  // (finite) vertices throws VertexLimitError (a MeshingError naming the stage and the
  // limit) before anything is inserted, so a runaway stage ends with a consistent
  // partial mesh. 0 means no limit. The default, 50 million vertices, is several GB of
  // mesh: far beyond anything the paper's examples need.
  std::size_t max_vertices = 50'000'000;
  // Worker threads for the parallel parts of the stages (each stage runs inside a
  // tbb::task_arena of this many threads). 0: TBB's default (all cores). Results do not
  // depend on it.
  int threads = 0;
  // After every stage, check the store's invariants (MeshStore::check_invariants: exact
  // Delaunay validity of the 3D mesh, segment chains, vertex records). Costs about as much
  // as the stage; on by default in debug builds only.
  bool check_invariants = kDebugBuild;
  // Log progress through sharpmesh::logger() (info level): a line at most every
  // progress_interval seconds while a stage runs (stage, vertices, queue length, rate)
  // and one summary line per stage.
  bool log_progress = true;
  double progress_interval = 1.0;
};

// Options of the paper's pipeline (Rand & Walkington, Section 4).
struct MeshOptions {
  // The enclosing box is the bounding box of the input enlarged on every side by
  // box_margin times the length of its longest side (Plc::Options::box_margin).
  double box_margin = 0.1;
  // Step 2a: every subsegment is split into this many equal parts. 4 is the paper's
  // algorithm (Lemma 5); 2 is the practical variant of its Section 5. Only 2 and 4.
  int split_parts = 4;
  PipelineOptions pipeline;

  // The Plc::Options these options imply (box margin; other fields at their defaults).
  Plc::Options plc_options() const {
    Plc::Options o;
    o.box_margin = box_margin;
    return o;
  }
};

// Throws InputError naming the option and its value when an option is out of range
// (split_parts not 2 or 4, threads < 0, box_margin not positive and finite,
// progress_interval negative or not finite).
void validate(const MeshOptions& options);
void validate(const PipelineOptions& options);

}  // namespace sharpmesh
