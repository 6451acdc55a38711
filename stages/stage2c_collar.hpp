// Step 2c (Rand & Walkington, Section 4 "Step 2c", and Section 5): the collar
// (docs/collar.md, "Step 2c" and "Where-needed policy").
//
// 1. Every non-end subsegment is split at its midpoint (one batch, computed per segment in
//    parallel, as a SegmentPass): after Step 2a every end segment has |s| < fs_1(s), and
//    halving the others gives it for them too (the paper's condition against a tangled
//    collar).
// 2. Optionally (CollarOptions::rebuild, the default) the face and volume points of
//    Step 2b are discarded: the collar goes onto "a blank copy of the input PLC" plus all
//    segment vertices (the paper's practical variant, Section 5).
// 3. The policy chooses the collared segments and vertices (collar_placement) and the
//    store records them.
// 4. In every face, the collar points of the paper's three rules, computed per face in
//    parallel from a read-only store and inserted in one batch:
//    rule 1: at a vertex q between non-end subsegments s, s' of a collared segment A,
//            p = q + max(|s|, |s'|)/2 n, n the unit normal of A in the face, into it;
//    rule 2: at q1 between the end subsegment (q0, q1) and the non-end (q1, q2), p on the
//            line parallel to A at distance |q1 q2|/2 into the face and on the circle of
//            radius r about q0 (r the common end length at q0), on q1's side;
//    rule 3: around a collared input vertex q0, in every wedge of the face at q0 (between
//            consecutive segments of the face at q0, counterclockwise about the normal),
//            points of that circle so that every arc between consecutive circle points is
//            strictly below 90 degrees; then (our addition, for Lemma 7 (iii) in 3D) every
//            arc whose collar triangle (q0, c, c') has a vertex strictly inside its
//            circumball -- a vertex on another face or segment through q0, or a collar
//            point planned there -- is split, round after round until none has: at the
//            mirror of the intruding point (its rotation about a segment at q0 shared with
//            its face, onto this face's circle) when it is a circle point of such a face,
//            else at the midpoint; the arc (q1, p(q1)) next to a strip is never split
//            (its points would lie inside the strip; docs/collar.md, "Sectors that share
//            a segment").
// 5. The pieces (modules/collar.hpp): a strip per non-end subsegment of a collared segment,
//    per side of it in each face containing it, chain [p(base_a), p(base_b)]; a sector per
//    wedge at a collared vertex, chain [q1, (rule-2 point of the first segment if it is
//    collared), arc points, (rule-2 point of the next segment if collared), q1'], added in
//    face order (strips by segment id, side, chain order; then sectors by vertex id and
//    wedge).
// Afterwards Lemma 7 holds (modules/collar_check.hpp checks it).
#pragma once

#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/options.hpp"
#include "sharpmesh/modules/stage.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace sharpmesh {

// The smallest angle of each kind involving an input segment (degrees; 180 when the
// segment has no pair of that kind). Kinds as in PlcAngles (modules/plc.hpp): face-face =
// dihedral angle of two different faces at the segment; segment-segment = angle with
// another segment at a shared endpoint; segment-face = angle with the plane of a face at a
// shared endpoint that does not contain the segment, counted when the segment's projection
// points into the face there. Box segments: all 180 (the box is never collared).
struct SegmentAngles {
  double face_face = 180;
  double segment_segment = 180;
  double segment_face = 180;
};
// at_vertex, when given, receives per Plc vertex the smallest segment-segment and
// segment-face angle at it (face_face unused: 180).
std::vector<SegmentAngles> segment_angles(const Plc& plc,
                                          std::vector<SegmentAngles>* at_vertex = nullptr);

// Where the collar goes: one flag per Plc segment and per Plc vertex.
struct CollarPlacement {
  std::vector<std::uint8_t> segments;
  std::vector<std::uint8_t> vertices;
  std::size_t num_segments() const;
  std::size_t num_vertices() const;
};

// The policy's choice, a function of the Plc alone:
//  - everywhere: every input segment, and every input vertex that ends an input segment
//    (a vertex on no segment has no end length to give its circle a radius);
//  - where_needed: a segment whose face-face (dihedral) angle is below
//    options.face_face_threshold; a vertex when a collared segment ends at it or a
//    segment-segment / segment-face angle at it is below its threshold (such an angle is
//    protected by the vertex's sectors alone, as in the paper's wheel, where only the hub
//    is collared);
//  - none: nothing.
// Box segments and vertices are never collared; a collared segment's endpoints always are.
CollarPlacement collar_placement(const Plc& plc, const CollarOptions& options);

class Stage2cCollar : public Stage {
 public:
  explicit Stage2cCollar(CollarOptions options = {});
  std::string_view name() const override { return "2c"; }
  const CollarOptions& options() const { return options_; }
  // Counters: "2b points discarded", "halving points on input segments", "halving points
  // on box segments", "collared segments", "collared vertices", "faces with a collar",
  // "collar points" (= rule 1 + rule 2 + arc points), "rule 1 points", "rule 2 points",
  // "arc points", "arc points for empty circumballs" (those of the splitting rounds,
  // included in "arc points"), "arc points mirrored across a shared segment" (of those,
  // the mirrors), "arc refinement rounds", "sector end arcs left with a vertex in their
  // ball" (arcs next to a strip, not split; Lemma 7 (iii) fails there; logged), "strips",
  // "sectors", "collar segments", "vertices with unequal end lengths".
  // Throws MeshingError naming the segment when a segment has fewer than 3 subsegments
  // (Step 1a gives every segment at least 3), and naming the face and vertex when a collar
  // point would not lie strictly inside its face or two rule-2 points cross in a wedge (by
  // Lemma 6 neither happens after Step 2b) or the arc halving does not empty a collar
  // triangle's ball within 60 rounds; std::logic_error when the store already has a
  // collar.
  StageReport run(MeshStore& store, const RunContext& context) override;

 private:
  CollarOptions options_;
};

std::unique_ptr<Stage> make_stage2c(const CollarOptions& options = {});

}  // namespace sharpmesh
