// Options of the meshing pipeline: plain documented structs with defaults (docs/pipeline.md,
// "Options"). PipelineOptions configure the runner (modules/pipeline.hpp)
// for any list of stages; MeshOptions add what the paper's stages take
// (stages/default_pipeline.hpp).
#pragma once

#include "sharpmesh/modules/plc.hpp"

#include <cstddef>
#include <cstdint>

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
  // mesh: far beyond anything the paper's examples need. At most kMaxVertexLimit (vertex
  // ids are 32-bit).
  std::size_t max_vertices = 50'000'000;
  static constexpr std::size_t kMaxVertexLimit = 4'000'000'000;
  // Worker threads for the parallel parts of the stages (each stage runs inside a
  // tbb::task_arena of this many threads, at most the number of cores). 0: TBB's default
  // (all cores); at most kMaxThreads. Results do not depend on it.
  int threads = 0;
  static constexpr int kMaxThreads = 1024;
  // After every stage, check the store's invariants (MeshStore::check_invariants: exact
  // Delaunay validity of the 3D mesh, segment chains, vertex records). Costs about as much
  // as the stage; on by default in debug builds only.
  bool check_invariants = kDebugBuild;
  // Log progress through sharpmesh::logger() (info level): a line at most every
  // progress_interval seconds while a stage runs (stage, vertices, queue length, rate)
  // and one summary line per stage.
  bool log_progress = true;
  double progress_interval = 1.0;
  // Log a stage that fails at error level; false: at info level, for a failure the caller
  // expects and handles (the lean strategy's direct attempt, stages/mesher.hpp).
  bool failure_is_error = true;
};

// Where Step 2c places a collar (Rand & Walkington, Step 2c and Section 5).
enum class CollarPolicy : std::uint8_t {
  everywhere,    // every input segment and vertex (the paper's analysis)
  where_needed,  // only where plain Ruppert refinement is not known to terminate (Section 5)
  none,          // no collar (Step 2c then only halves the non-end subsegments)
};

// Options of Step 2c.
struct CollarOptions {
  CollarPolicy policy = CollarPolicy::where_needed;
  // where_needed: a segment is collared when a dihedral angle between two faces at it is
  // below face_face_threshold (the paper: "any acute angle between adjacent faces is
  // protected with a collar"), or an angle between it and another segment at a shared
  // endpoint is below segment_segment_threshold, or an angle between it and a face at a
  // shared endpoint is below segment_face_threshold (the paper: "for angles involving
  // segments, this bound can be weakened as stated in [4]" -- Miller, Pav and Walkington;
  // 60 degrees is the bound of their analysis of Ruppert's algorithm, docs/collar.md). A
  // vertex is collared when a collared segment ends at it or an angle between features at
  // it is below the matching threshold. Degrees.
  double face_face_threshold = 90;
  double segment_segment_threshold = 60;
  double segment_face_threshold = 60;
  // Rules 1 and 2 place a collar point at height_factor x the subsegment length from the
  // segment (rule 1: of the longer adjacent subsegment; rule 2: of the non-end one). The
  // paper's one half puts every straight collar segment tangent to its subsegment's
  // diametral sphere, so the midpoint that splits it in Step 3 lies exactly on that sphere
  // (a tie decided by rounding: with many faces around a segment -- a wheel's hub -- the
  // subsegment then stops being a Delaunay edge). 0.55 keeps those points strictly outside
  // with a 10% margin; Lemma 7 is checked with it (docs/collar.md). In [0.5, 0.75].
  double height_factor = 0.55;
  // Strips of two faces sharing a segment, placed by rules 1 and 2 at the same chain
  // vertices and heights, make exactly coplanar and cocircular quadruples of collar points
  // (isosceles trapezoids across the wedge): the 3D mesh gets tets of zero volume up to
  // rounding there, near the collar where nothing splits them. The height factor of a
  // collar point is height_factor + height_jitter x (+1 or -1 alternating along the chain)
  // x a number in [-1, 1] that differs between the faces and sides at the segment, which
  // breaks every such symmetry (docs/collar.md, "Flat tets across a wedge"). 0: the
  // paper's heights. height_factor - height_jitter must stay >= 0.5 and
  // height_factor + height_jitter <= 0.75.
  double height_jitter = 0.025;
  // true: discard the face points of Step 2b and put the collar on a blank copy of the PLC
  // plus all segment vertices (the paper's practical variant, Section 5); false: keep the
  // Step 2b mesh (the variant the analysis covers).
  bool rebuild = true;
};

// Options of Step 3.
struct QualityOptions {
  // Radius-edge bound: tetrahedra with circumradius / shortest edge > kappa are split. The
  // paper's termination proof needs kappa > 2; 2 (TetGen's -q default) is accepted, and
  // the vertex limit guards it. Values below 2 are refused.
  double kappa = 2.0;
  // Refine only the enclosed domain: tetrahedra inside the input (not in the region
  // connected to the enclosing box, nor in a hole), and leave the box's faces and segments
  // unrefined (they are not part of the output). Set by the Mesher where the input
  // encloses volume (stages/mesher.hpp).
  bool skip_exterior = false;
  // Split tetrahedra whose smallest dihedral angle is below sliver_angle degrees too (as
  // tets above kappa, after them; 0: off, Step 3 itself). The sliver stage sets it
  // (stages/stage_slivers.hpp): slivers are proposed until the stage has inserted
  // sliver_budget vertices.
  double sliver_angle = 0;
  std::size_t sliver_budget = 0;
};

// The sliver stage after Step 3 (stages/stage_slivers.hpp).
struct SliverOptions {
  bool enabled = true;
  // Tetrahedra with a dihedral angle below this (degrees, in (0, 60]) and whose circumcenter
  // is not near the collar are split at their circumcenter (or the lower levels' point).
  double min_dihedral = 10;
  // Slivers are proposed until the stage has inserted budget x (vertices at its start) + 64
  // vertices (> 0): splitting slivers has no termination proof, so the stage stops
  // proposing them there (and drains what the lower levels still hold).
  double budget = 0.5;
  // Before splitting: move each Steiner vertex of the volume at a sliver off it where the
  // mesh stays conforming Delaunay and the changed tets stay within kappa and get less
  // flat (stages/stage_slivers.hpp).
  bool move = true;
};

// The coarsening stage after Step 3, before the sliver stage (stages/stage_coarsen.hpp).
struct CoarsenOptions {
  bool enabled = true;
  // A removal must not make the smallest dihedral angle among the tets it replaces
  // smaller than min(this, the smallest before) (degrees, in (0, 60]): coarsening does
  // not make slivers.
  double min_dihedral = 10;
};

// What the mesh covers (docs/pipeline.md, "The domain").
enum class Domain : std::uint8_t {
  automatic,  // the volume the input encloses where it encloses one (modules/enclosure.hpp),
              // else the whole enclosing box (an open input such as the paper's wheels)
  box,        // the whole enclosing box, refined everywhere (the paper's output)
  enclosed,   // the enclosed volume; an input that encloses none is refused before meshing
};

// How the mesh is made (docs/pipeline.md, "Strategies").
enum class Strategy : std::uint8_t {
  lean,   // Step 3 straight after Step 0 where no input angle is small (LeanOptions), the
          // paper's steps where one is or where that refinement cascades
  paper,  // the paper's steps 0, 1a, 1b, 2a, 2b, 2c, 3 on every input
};

// Options of the lean strategy (stages/mesher.hpp).
struct LeanOptions {
  // Ruppert's refinement alone (Step 3 right after Step 0: no set-up steps, no collar) is
  // tried when no input angle (Plc::angles().min_overall(): face-face, segment-segment,
  // segment-face) is below direct_angle degrees. Its termination is proven without small
  // angles; near them it may cascade, and then the paper's steps run instead. 45: the
  // pyramid (48.2 degrees between segments) meshes directly, while inputs at 30 degrees
  // (real/c22.mesh, the 12-spoke wheel) cascaded in every attempt measured, and an attempt
  // costs time before the guard stops it (docs/pipeline.md, "Strategies").
  double direct_angle = 45;
  // Where the paper's steps run (an input with a small angle and no `until`), first try
  // them without Steps 2a and 2b: Step 2c on the 1b segment vertices, kept only where
  // Lemma 7 holds then (modules/collar_check.hpp, checked after 2c), else the paper's
  // steps on a fresh store. 2.5-3x fewer vertices where it holds (docs/results.md,
  // "Leaving out 2a and 2b"). Lemma 6's bounds, which 2a and 2b establish, are not
  // established, so its Step 3 has no termination proof (neither has split_parts 2); on
  // the whole corpus at kappa 2 it finished wherever the paper's steps did, and on two
  // CAD parts more, every mesh conforming with Theorem 4: the default.
  bool collar_after_1b = true;
  // The attempt counts as cascading, and stops, when a point is inserted closer than
  // cascade_fraction x the input's feature gap (modules/feature_gap.hpp: the smallest
  // distance between disjoint features, at most twice the smallest local feature size)
  // to another vertex: Ruppert's refinement of an input without small angles keeps its
  // points a constant times the local feature size apart. In (0, 1].
  double cascade_fraction = 1.0 / 32;
};

// Options of the paper's pipeline (Rand & Walkington, Section 4).
struct MeshOptions {
  // The enclosing box is the bounding box of the input enlarged on every side by
  // box_margin times the length of its longest side (Plc::Options::box_margin) when the
  // mesh covers the whole box, by domain_box_margin times it when only the enclosed domain
  // is refined: the box is then only a container, and far from the input its points and
  // segments neither encroach on the input's features nor witness their feature size.
  double box_margin = 0.1;
  double domain_box_margin = 1.0;
  Domain domain = Domain::automatic;
  Strategy strategy = Strategy::lean;
  LeanOptions lean;
  // Step 2a: every subsegment is split into this many equal parts. 4 is the paper's
  // algorithm (Lemma 5); 2 is the practical variant of its Section 5, the default: on the
  // whole corpus matrix (docs/results.md, "The matrix at d2d872c"; 384 settings) every run
  // with 2 parts conformed and satisfied Theorem 4, it finished wherever 4 parts did and
  // on 19 settings more, with about half the vertices. Only 2 and 4.
  int split_parts = 2;
  // Step 2b: which mesh vertices count as witnesses of Face Encroachment. false: every
  // vertex off the face (the paper's rule); true: only vertices on features disjoint
  // from the face, as in the local feature size (not the paper's rule; it stops 2b from
  // refining two faces that meet at a tiny dihedral angle against each other; Lemma 6
  // still holds, checked by brute force in tests/stages/stage2b_lfs.test.cpp).
  bool face_witnesses_disjoint = false;
  CollarOptions collar;
  QualityOptions quality;
  CoarsenOptions coarsen;
  SliverOptions slivers;
  PipelineOptions pipeline;

  // The Plc::Options these options imply (box margin for a mesh of the whole box, or of
  // the domain only; other fields at their defaults).
  Plc::Options plc_options(bool domain_only = false) const {
    Plc::Options o;
    o.box_margin = domain_only ? domain_box_margin : box_margin;
    return o;
  }
};

// Throws InputError naming the option and its value when an option is out of range
// (split_parts not 2 or 4, threads < 0 or above kMaxThreads, max_vertices above
// kMaxVertexLimit, box_margin or domain_box_margin not positive or above
// Plc::Options::kMaxBoxMargin, lean.direct_angle outside [0, 180], lean.cascade_fraction
// outside (0, 1],
// progress_interval negative or not finite, kappa below 2 or not finite, a collar
// threshold outside (0, 180], coarsen.min_dihedral or slivers.min_dihedral outside
// (0, 60], slivers.budget not
// positive and finite).
void validate(const MeshOptions& options);
void validate(const PipelineOptions& options);

}  // namespace sharpmesh
