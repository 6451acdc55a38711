// Step 2b (Rand & Walkington, Section 4): estimate the local feature size on all segments.
// A RefinementStage with the chain [face triangles, subsegments] -- triangles first, then
// segments longest first (the paper's queue priority):
//  - subsegments (modules/subsegment_level.hpp, WitnessRule::fs1_or_lfs): encroached when
//    an endpoint q has a Delaunay neighbour p that is a 1-feature-size or a local-feature-
//    size witness for s with |p - q| < |s|, or by End Segment Balance; midpoint splits,
//    end segments at an input vertex split together (Step 1b's level and split code);
//  - face triangles (FaceTriangleLevel): a triangle t of a face mesh, inside its face, is
//    encroached when one of its vertices q has a 3D Delaunay neighbour p that does not lie
//    on t's face with |p - q| < 2 r_t; its split point is its circumcenter c, inserted on
//    the face. Rejection (the paper's rule against two acutely adjacent faces splitting
//    each other forever): c is not inserted if one of its prospective 3D Delaunay
//    neighbours p is an endpoint of a subsegment s on t's face with |c - p| < |s|; and a
//    circumcenter that is not strictly inside the face is never inserted. Both are
//    counted as rejections of the face-triangle level.
// Establishes Lemma 6: |s| <= 5/3 lfs(s) and |s| <= sqrt(2) fs_1(s) for every subsegment.
#pragma once

#include "sharpmesh/modules/face_meshes.hpp"
#include "sharpmesh/modules/refinement_stage.hpp"
#include "sharpmesh/modules/subsegment_level.hpp"

#include <array>
#include <map>
#include <memory>
#include <queue>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

namespace sharpmesh {

// Which Delaunay neighbours p of a corner of triangle t (face f) encroach t.
//  - off_face: p does not lie on f (the paper's Face Encroachment rule);
//  - disjoint: p's feature (closure) is disjoint from f's, as in the definition of the
//    local feature size. Points of an adjacent face (sharing a segment or vertex with f)
//    do not count: at a small dihedral angle the paper's rule refines both faces to the
//    distance between them, d sin(theta) at distance d from the shared segment, down to
//    where the rejection rule stops it (the needle, a 1 degree wedge: 865,056 vertices
//    after 2b against 6,525 with this rule, the same 512 subsegment splits). Not the
//    paper's algorithm; Lemma 6 is checked under it by the tests.
enum class FaceWitnesses : std::uint8_t { off_face, disjoint };

class FaceTriangleLevel : public RefinementLevel {
 public:
  enum class Verdict : std::uint8_t { none, encroached };

  // remember_rejections = false decides every rejection with a new conflict region (the
  // reference the memo is tested against; same insertions, same counts, slower).
  // shortcuts = false turns off the other shortcuts (reference for the tests; same
  // insertions, same counts, slower): the nearest off-face neighbour of a corner found
  // once per insertion, no conflict region for a circumcenter farther from every segment
  // of its face than the segment's longest subsegment, and a new vertex's neighbours
  // looked at only on the faces the vertex is not on.
  explicit FaceTriangleLevel(bool remember_rejections = true, bool shortcuts = true,
                             FaceWitnesses witnesses = FaceWitnesses::off_face)
      : remember_rejections_(remember_rejections), shortcuts_(shortcuts), rule_(witnesses) {}

  std::string_view name() const override { return "face triangles"; }
  void initialize(const MeshStore& store) override;
  std::size_t queue_size() const override { return queue_.size(); }
  std::optional<Refinement> next(const MeshStore& store) override;
  // Drops a circumcenter outside its face or near a subsegment endpoint of its face. A
  // triangle whose circumcenter was dropped comes back whenever a new vertex encroaches
  // it; its verdict is then known without a new conflict region while nothing it
  // depended on changed (see Rejected): same vertices inserted, same decisions.
  Conflict screen(const MeshStore& store, const Refinement& r) override;
  void defer() override;
  void inserted(const MeshStore& store, const Insertion& insertion) override;
  // Counters: "circumcenters outside the face", "circumcenters near a segment endpoint"
  // (every rejection, repeats included), "distinct triangles rejected" (triangles rejected
  // at least once), "rejections known without a conflict region" (repeats decided by the
  // memo), "face triangle stale pops".
  void report(StageReport& report) const override;

  // Whether live face triangle t is encroached (Face Encroachment rule).
  static bool encroached(const MeshStore& store, const FaceTriangleRef& t,
                         FaceWitnesses rule = FaceWitnesses::off_face);
  // Whether p may encroach a triangle of face f under `rule`.
  static bool is_witness(const MeshStore& store, Index p, Index f, FaceWitnesses rule);
  // Why t's circumcenter c would be rejected: 0 none, 1 not strictly inside the face,
  // 2 a prospective neighbour is an endpoint p of a subsegment s on the face with
  // |c - p| < |s|.
  static int rejection(const MeshStore& store, Index face, const Vec3& c);

  // What a rejection depended on. The outside-the-face verdict lasts as long as the
  // triangle (its circumcenter and face are fixed). The segment-endpoint verdict -- p, a
  // prospective neighbour of c, ends subsegment s of the face with |c - p| < |s| -- lasts
  // while s is a subsegment and p is still a prospective neighbour of c, which it is as
  // long as one of the tets of c's conflict region incident to p is still alive: the
  // same four vertices, so the same perturbed circumsphere containing c.
  struct Rejected {
    int reason = 0;             // as rejection()
    Index witness = kNoIndex;   // p
    Subsegment subsegment;      // s
    // Up to kKeptTets of those tets at p (id, sorted vertices): fewer kept means the
    // verdict is recomputed sooner, never a different verdict.
    static constexpr int kKeptTets = 2;
    int num_tets = 0;
    std::array<std::pair<std::uint32_t, std::array<std::uint32_t, 4>>, kKeptTets> tets{};
  };
  static int rejection(const MeshStore& store, Index face, const Vec3& c, Index hint,
                       Rejected& why);

  // Per segment, an upper bound on its subsegments' lengths (the longest, recomputed after
  // the segment was split), to skip the conflict region of a circumcenter that no
  // subsegment endpoint of its face can reject.
  class SegmentBounds {
   public:
    // True if c is farther than the longest subsegment of every segment of the face (plus
    // a tolerance of 1e-9 of the box diagonal for rounding) from that segment: then no
    // endpoint p of a subsegment s of the face has |c - p| < |s|. False for faces with
    // more than kMaxSegments segments (not worth it).
    bool far_from_segments(const MeshStore& store, Index face, const Vec3& c);
    void split(Index segment) {
      if (segment < dirty_.size()) dirty_[segment] = 1;
    }
    void clear() { longest_.clear(), dirty_.clear(); }
    static constexpr std::size_t kMaxSegments = 64;

   private:
    std::vector<double> longest_;
    std::vector<std::uint8_t> dirty_;
    double tolerance_ = 0;
  };
  static int rejection(const MeshStore& store, Index face, const Vec3& c, Index hint,
                       Rejected& why, SegmentBounds* bounds);

 private:
  // A corner q of a queued triangle and the neighbour p of q that encroached it.
  struct Witness {
    Index q = kNoIndex, p = kNoIndex;
  };
  struct Entry {
    double radius;
    Index face;
    std::array<Index, 3> corners;  // sorted store ids: a deterministic tie-break
    FaceTriangleRef ref;
    Witness witness;  // kNoIndex q if not recorded
  };
  // True if e's triangle is alive and its witness is still a Delaunay edge (then it is
  // still encroached); false says nothing.
  static bool still_encroached(const MeshStore& store, const Entry& e);
  struct Before {  // largest circumradius first, then by face and corners
    bool operator()(const Entry& x, const Entry& y) const {
      if (x.radius != y.radius) return x.radius < y.radius;
      if (x.face != y.face) return x.face > y.face;
      return x.corners > y.corners;
    }
  };
  // Per corner q and face f, the squared distance from q to its nearest 3D Delaunay
  // neighbour not on f (infinity if none), computed once while the mesh does not change
  // (one inserted() call): t is encroached iff some corner's is < (2 r_t)^2.
  class NearestOffFace {
   public:
    // Forgets everything; v's neighbours are `neighbors` (an insertion's new vertex).
    void clear(Index v, const std::vector<Index>& neighbors, FaceWitnesses rule) {
      items_.clear();
      seed_vertex_ = v;
      seed_neighbors_ = &neighbors;
      rule_ = rule;
    }
    // (nearest: that neighbour, kNoIndex if none.)
    double get(const MeshStore& store, Index q, Index face, Index* nearest = nullptr);
    Index seed_vertex() const { return seed_vertex_; }

   private:
    FaceWitnesses rule_ = FaceWitnesses::off_face;
    Index seed_vertex_ = kNoIndex;
    const std::vector<Index>* seed_neighbors_ = nullptr;
    struct Item {
      Index q, face, p;
      double d2;
    };
    std::vector<Item> items_;  // few: the triangles of one insertion share their corners
  };
  bool encroached(const MeshStore& store, const FaceTriangleRef& t, NearestOffFace& nearest,
                  Witness& witness);
  // Circumradius of live triangle t of face `face` (per slot and generation, computed once
  // when shortcuts are on; the same double as FaceTriangulation::circumradius).
  double radius(const FaceMeshes& fm, Index face, FaceTriangulation::TriangleId t);
  std::vector<std::vector<std::pair<std::uint64_t, double>>> radii_;  // (generation + 1, r)
  // Queues t if it is not queued and is encroached (known_bad: the caller established it,
  // with `witness` if known).
  void push(const MeshStore& store, const FaceTriangleRef& t, bool known_bad,
            NearestOffFace* nearest, Witness witness);
  bool is_queued(const FaceTriangleRef& t) const;
  void set_queued(const FaceTriangleRef& t, bool queued);

  std::priority_queue<Entry, std::vector<Entry>, Before> queue_;
  Entry last_{};
  using Key = std::tuple<Index, std::uint32_t, std::uint32_t>;  // face, slot, generation
  // Per face and triangle slot, 1 + the generation of the slot's triangle in the queue
  // (0: none). Each triangle is queued at most once.
  std::vector<std::vector<std::uint64_t>> queued_;
  NearestOffFace nearest_;
  std::vector<FaceTriangleRef> scratch_;
  bool remember_rejections_ = true;
  bool shortcuts_ = true;
  FaceWitnesses rule_ = FaceWitnesses::off_face;
  SegmentBounds bounds_;
  std::map<Key, Rejected> rejected_;  // triangles rejected at least once (dead ones purged
  std::size_t purge_at_ = 4096;       // when the map doubles)
  void purge_dead(const MeshStore& store);
  static bool still_rejected(const MeshStore& store, const Rejected& r);
  std::uint64_t outside_ = 0, near_endpoint_ = 0, stale_ = 0, distinct_rejected_ = 0,
                memo_rejections_ = 0;
};

// The subsegment level options of Step 2b: both witness kinds, balance, common length.
SubsegmentLevelOptions stage2b_level_options();

// RefinementStage "2b": [FaceTriangleLevel, SubsegmentLevel(options)].
std::unique_ptr<Stage> make_stage2b(SubsegmentLevelOptions options = stage2b_level_options(),
                                    FaceWitnesses face_witnesses = FaceWitnesses::off_face);

}  // namespace sharpmesh
