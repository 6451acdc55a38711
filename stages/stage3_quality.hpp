// Step 3 (Rand & Walkington, Section 4, Step 3; Lemma 8, Propositions 2 and 3; issue 6):
// quality refinement away from the collar, as a RefinementStage with the chain
//   [collar segments, subsegments not protected by a collar, face triangles, tetrahedra]
// -- lower dimensions first, as in Ruppert's and Shewchuk's algorithms; each level is
// drained before the next one takes a step (modules/refinement_stage.hpp).
//  - CollarLevel: collar segments to split (MeshStore::split_collar_segment: midpoint,
//    arc midpoint for sectors with the child disks of Figure 7). A face circumcenter in
//    the protecting disk of a collar segment of its face splits that collar segment
//    instead (veto, retry). After every insertion, a collar triangle whose circumball
//    now holds the new vertex has its collar segment queued (so collars of adjacent faces
//    line up again; Lemma 8 holds whenever this queue is empty).
//  - UnprotectedSubsegmentLevel: Ruppert's rule for subsegments of uncollared segments:
//    encroached when a vertex lies strictly inside the diametral sphere or the subsegment
//    is not an edge of the 3D mesh; midpoint split; a later level's point strictly inside
//    such a diametral sphere splits the subsegment instead.
//  - QualityFaceLevel: face triangles outside the collar, encroached when they are not a
//    face of the 3D mesh or a vertex lies strictly inside their circumball; circumcenter
//    split. A circumcenter that is not strictly inside the face is resolved by the lower
//    levels (Proposition 2: it lies in a protecting disk or encroaches a subsegment) or,
//    if neither vetoes it, dropped and counted. A tetrahedron circumcenter strictly inside
//    such a circumball splits the triangle instead.
//  - TetLevel: tetrahedra with radius-edge ratio > kappa, worst first (by buckets of 1/8
//    octave of the ratio, oldest first within a bucket); circumcenter split,
//    rejected when it lies in the circumball of a collar simplex (the paper's rejection
//    rule), dropped when it is not strictly inside the enclosing box.
// Establishes Theorem 4: at the end every tetrahedron with ratio > kappa has its
// circumcenter in the circumball of a collar simplex (modules/quality_report.hpp).
// docs/collar.md ("Step 3") gives the candidate sets and why they are complete.
#pragma once

#include "sharpmesh/modules/bucket_queue.hpp"
#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/options.hpp"
#include "sharpmesh/modules/refinement_stage.hpp"
#include "sharpmesh/modules/regions.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <queue>
#include <set>
#include <span>
#include <tuple>
#include <vector>

namespace sharpmesh {

namespace detail {
// State shared by the levels of one Step 3 stage: the 3D conflict region of the proposal
// being screened (computed once per proposal, not once per level), and the face
// circumcenters dropped as unresolved (so a face triangle whose split cannot be made is
// not forced again by every tetrahedron that encroaches it).
struct Stage3Shared {
  // The vertices that would become Delaunay neighbours of p (sorted) and whether p equals
  // a vertex. Cached for the last p while the store's vertex count is unchanged.
  const std::vector<Index>& prospective(const MeshStore& store, const Vec3& p, Index hint);
  bool duplicate(const MeshStore& store, const Vec3& p, Index hint);

  // A triangle of p's cavity (the tets whose circumball holds p) with its three corners on
  // input faces (no volume vertex), as sorted store ids, and how many cavity tets have it
  // as a facet: 2 = inside the cavity (inserting p destroys it), 1 = on its boundary.
  struct CavityFacet {
    std::array<Index, 3> v;
    int count;
  };
  // The cavity facets of p (cached like prospective()). Every face triangle whose
  // circumball strictly holds p is among them when it is a face of the 3D mesh (nested
  // caps: that ball lies in the union of the circumballs of its two tets, so one of them
  // is in the cavity); so is every face triangle that inserting p removes from the mesh.
  const std::vector<CavityFacet>& cavity_face_facets(const MeshStore& store, const Vec3& p,
                                                     Index hint);
  // The conflict region of p when it is the cached one and the mesh has not changed since
  // (so MeshStore::insert need not search the cavity again); nullptr otherwise.
  const Delaunay3::ConflictRegion* current_region(const MeshStore& store, const Vec3& p) const;
  // Inserts p through the cached conflict region when it is current (computing the
  // cavity's facets first, for facets_of_insertion), else plainly.
  Insertion insert(MeshStore& store, const PointRequest& p);

  // The cavity facets of the insertion of store vertex v when v was inserted by insert()
  // through the cached conflict region; nullptr otherwise.
  const std::vector<CavityFacet>* facets_of_insertion(const MeshStore& store, Index v);

  std::set<std::tuple<Index, double, double, double>> unresolved_face_points;

  // Whether face point p of face f lies strictly inside the collar region of f (inside a
  // piece: a strip's quadrilateral, a sector's fan), where no face proposal belongs: the
  // collar level computes it for its veto's candidate pieces, the subsegment level's
  // final check asks for it (recomputed if the cached point is not p).
  bool in_collar_region(const MeshStore& store, Index f, const Vec3& p, Index hint);
  // Records the answer for (f, p) computed from the pieces `pieces` (the collar veto's
  // candidates); returns it.
  bool set_collar_region(const MeshStore& store, Index f, const Vec3& p,
                         std::span<const Index> pieces);

 private:
  void compute(const MeshStore& store, const Vec3& p, Index hint);
  void compute_facets(const MeshStore& store);
  Vec3 point_ = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  std::size_t vertices_ = 0;
  bool duplicate_ = false;
  Delaunay3::ConflictRegion region_;  // its vertices are the prospective neighbours
  std::vector<CavityFacet> facets_;
  bool facets_valid_ = false;
  Vec3 region_point_ = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  Index region_face_ = kNoIndex;
  std::size_t region_vertices_ = 0;
  bool in_region_ = false;
};
}  // namespace detail

// The 3D point a PointRequest denotes (segment points from the Plc endpoints and t, as the
// store computes them).
Vec3 request_position(const MeshStore& store, const PointRequest& r);

// Whether subsegment s is protected by the collar (never split by Step 3; a collar simplex):
// CollarRecords::is_collar_subsegment (modules/collar.hpp: its segment is collared and lies
// in a face, or it is the end subsegment of a segment at a collared vertex).
bool is_protected_subsegment(const MeshStore& store, const Subsegment& s);

class CollarLevel : public RefinementLevel {
 public:
  using QueueEmptyObserver = std::function<void(const MeshStore&)>;

  explicit CollarLevel(std::shared_ptr<detail::Stage3Shared> shared = nullptr);
  std::string_view name() const override { return "collar segments"; }
  void initialize(const MeshStore& store) override;
  std::size_t queue_size() const override { return queue_.size(); }
  std::optional<Refinement> next(const MeshStore& store) override;
  void defer() override;
  // Face proposals (owner a face f) inside the protecting disk of a collar segment of f:
  // that collar segment is queued, retry.
  Conflict veto(const MeshStore& store, const Refinement& r) override;
  // Splits the collar segment of the last next() through MeshStore::split_collar_segment.
  Insertion apply(MeshStore& store, const PointRequest& p) override;
  void inserted(const MeshStore& store, const Insertion& insertion) override;
  // Counters: "collar splits vetoed by face points", "collar splits for encroached collar
  // triangles", "collared subsegment encroached", "collar stale pops".
  void report(StageReport& report) const override;

  // Test hook (Lemma 8): called with the store whenever the queue has become empty after
  // having held something (after the insertion or the stale pops that emptied it).
  void set_queue_empty_observer(QueueEmptyObserver observer) { observer_ = std::move(observer); }

  // Queues collar segment s (no-op if already queued). Returns whether it was queued now.
  bool push(const MeshStore& store, const CollarSegmentRef& s);
  // The collar segment to split for collar triangle t of piece `piece` whose circumball
  // is encroached: its longest chain edge, else the longest chain edge of the piece at one
  // of its chain vertices; {kNoIndex, kNoIndex} if none.
  static CollarSegmentRef segment_for_triangle(const MeshStore& store, Index piece,
                                               const std::array<Index, 3>& t);

 private:
  struct Entry {
    double length;
    Index piece;
    Index a, b;  // endpoints (chain order)
  };
  struct Before {  // longest first, then piece, then endpoints
    bool operator()(const Entry& x, const Entry& y) const {
      if (x.length != y.length) return x.length < y.length;
      if (x.piece != y.piece) return x.piece > y.piece;
      if (x.a != y.a) return x.a > y.a;
      return x.b > y.b;
    }
  };
  // The current ref of the chain edge (a, b) of piece p, or edge kNoIndex when stale.
  static CollarSegmentRef find(const MeshStore& store, Index piece, Index a, Index b);
  void note_if_emptied(const MeshStore& store);

  std::shared_ptr<detail::Stage3Shared> shared_;
  std::priority_queue<Entry, std::vector<Entry>, Before> queue_;
  std::set<std::tuple<Index, Index, Index>> queued_;
  Entry last_{};
  CollarSegmentRef last_ref_{};
  bool had_work_ = false;
  QueueEmptyObserver observer_;
  std::uint64_t vetoed_ = 0, triangle_splits_ = 0, collared_encroached_ = 0, stale_ = 0;
};

class UnprotectedSubsegmentLevel : public RefinementLevel {
 public:
  // skip_box: leave the box's subsegments alone (a mesh of the enclosed domain only:
  // QualityOptions::skip_exterior; the box is then only a container).
  explicit UnprotectedSubsegmentLevel(std::shared_ptr<detail::Stage3Shared> shared = nullptr,
                                      bool skip_box = false);
  std::string_view name() const override { return "subsegments"; }
  void initialize(const MeshStore& store) override;
  std::size_t queue_size() const override { return queue_.size(); }
  std::optional<Refinement> next(const MeshStore& store) override;
  void defer() override;
  // Face and volume proposals strictly inside the diametral sphere of an unprotected
  // subsegment: the subsegment is queued, retry. Being the last level before the face
  // level, it also drops a face circumcenter that no lower level resolved and that is not
  // strictly inside its face (counted "face circumcenters outside, unresolved").
  Conflict veto(const MeshStore& store, const Refinement& r) override;
  void inserted(const MeshStore& store, const Insertion& insertion) override;
  // A face circumcenter strictly inside the collar region of its face (which Proposition 2
  // rules out when the face mesh respects the pieces) is dropped too (counted "face
  // circumcenters in the collar region").
  // Counters: "subsegment splits forced by proposals", "face circumcenters outside,
  // unresolved", "face circumcenters in the collar region", "subsegment stale pops".
  void report(StageReport& report) const override;

  // Ruppert's rule: s is unprotected and is not an edge of the 3D mesh or a Delaunay
  // neighbour of one of its endpoints lies strictly inside its diametral sphere (exact).
  static bool encroached(const MeshStore& store, const Subsegment& s);

 private:
  struct Entry {
    double length;
    Index segment;
    double t;
    Index a, b;
  };
  struct Before {
    bool operator()(const Entry& x, const Entry& y) const {
      if (x.length != y.length) return x.length < y.length;
      if (x.segment != y.segment) return x.segment > y.segment;
      return x.t > y.t;
    }
  };
  void push(const MeshStore& store, const Subsegment& s);

  std::shared_ptr<detail::Stage3Shared> shared_;
  std::priority_queue<Entry, std::vector<Entry>, Before> queue_;
  std::set<std::tuple<Index, Index, Index>> forced_;  // segment, a, b
  Entry last_{};
  bool last_forced_ = false;
  std::vector<Subsegment> scratch_;
  bool skip_box_ = false;
  std::uint64_t forced_splits_ = 0, unresolved_ = 0, in_collar_ = 0, stale_ = 0;
};

class QualityFaceLevel : public RefinementLevel {
 public:
  // skip_box: leave the box's face triangles alone (as UnprotectedSubsegmentLevel's).
  explicit QualityFaceLevel(std::shared_ptr<detail::Stage3Shared> shared = nullptr,
                            bool skip_box = false);
  std::string_view name() const override { return "face triangles"; }
  void initialize(const MeshStore& store) override;
  std::size_t queue_size() const override { return queue_.size(); }
  std::optional<Refinement> next(const MeshStore& store) override;
  void defer() override;
  // Volume proposals strictly inside the circumball of a face triangle outside the collar:
  // the triangle is queued, retry. Being the last level before the tetrahedra, it also
  // drops a tetrahedron circumcenter that is not strictly inside the enclosing box, or
  // that only encroaches face triangles whose own split was dropped as unresolved.
  Conflict veto(const MeshStore& store, const Refinement& r) override;
  // Inserts through the conflict region the lower levels' vetoes computed.
  Insertion apply(MeshStore& store, const PointRequest& p) override {
    return shared_->insert(store, p);
  }
  // A lower level dropped the split of the last next()'s triangle: it joins dropped_.
  void dropped() override;
  void inserted(const MeshStore& store, const Insertion& insertion) override;
  // Counters: "face splits forced by proposals", "tet circumcenters outside the box",
  // "tet circumcenters at unresolved face triangles", "face triangle stale pops".
  void report(StageReport& report) const override;

  // A live triangle inside its face, not a collar simplex, that is not a face of the 3D
  // mesh, or whose circumball strictly holds a vertex (the apexes of its two tetrahedra
  // suffice: docs/collar.md, nested caps), or that is a face of a tetrahedron lying flat in
  // the face (an apex on the face).
  static bool encroached(const MeshStore& store, const FaceTriangleRef& t);

  // The tets around vertex v (infinite ones included), for is_mesh_face on triangles at v.
  struct Star {
    Index vertex = kNoIndex;
    std::vector<std::uint32_t> tets;
  };
  // encroached(), with the 3D face test of a triangle at star.vertex done by scanning the
  // star instead of walking it.
  static bool encroached(const MeshStore& store, const FaceTriangleRef& t, const Star& star);
  // Whether corners (a, b, c) form a face of the 3D mesh; if so its (up to two) finite
  // apexes are written to apex (kNoIndex for the infinite side).
  static bool is_mesh_face(const MeshStore& store, const std::array<Index, 3>& t,
                           std::array<Index, 2>* apex = nullptr, const Star* star = nullptr);

 private:
  struct Entry {
    double radius;
    Index face;
    std::array<Index, 3> corners;  // sorted store ids
    FaceTriangleRef ref;
  };
  struct Before {
    bool operator()(const Entry& x, const Entry& y) const {
      if (x.radius != y.radius) return x.radius < y.radius;
      if (x.face != y.face) return x.face > y.face;
      return x.corners > y.corners;
    }
  };
  using Key = std::tuple<Index, std::uint32_t, std::uint32_t>;  // face, slot, generation
  static Key key(const FaceTriangleRef& t) { return {t.face, t.handle.id, t.handle.generation}; }
  // Queues t (if not queued); checks encroachment first unless `forced`. `destroyed`: t is
  // known not to be a face of the 3D mesh (it was inside the last insertion's cavity), so
  // only its being a live, inside, non-collar triangle is checked.
  void push(const MeshStore& store, const FaceTriangleRef& t, bool forced, bool destroyed = false,
            const Star* star = nullptr);

  std::shared_ptr<detail::Stage3Shared> shared_;
  std::priority_queue<Entry, std::vector<Entry>, Before> queue_;
  std::set<Key> queued_, forced_;
  Entry last_{};
  bool last_forced_ = false;
  // Triangles whose split a lower level dropped (they may not be faces of the 3D mesh, so
  // the cavity's facets may miss them): the volume veto tests them one by one.
  std::vector<FaceTriangleRef> dropped_;
  std::set<Key> dropped_keys_;
  std::vector<FaceTriangleRef> scratch_;
  Star star_;  // of the last inserted vertex, for its new triangles
  bool skip_box_ = false;
  std::uint64_t forced_splits_ = 0, outside_box_ = 0, at_unresolved_ = 0, stale_ = 0;
};

// With QualityOptions::sliver_angle > 0 (the sliver stage), tetrahedra of ratio <= kappa
// whose smallest dihedral angle is below it are queued too, below every tet above kappa
// (the lowest bucket, oldest first), and split the same way, rejection rule included,
// until the stage has inserted QualityOptions::sliver_budget vertices (by any level: a
// sliver at a face is mostly removed by the face split its circumcenter forces).
class TetLevel : public RefinementLevel {
 public:
  TetLevel(const QualityOptions& options, std::shared_ptr<detail::Stage3Shared> shared = nullptr);
  std::string_view name() const override { return "tetrahedra"; }
  void initialize(const MeshStore& store) override;
  // Rejected tets wait apart and come back (once the queue is empty) after a collar
  // split changed the collar simplices they were rejected for (Theorem 4 is about the
  // final collar): they count as queued while they would.
  std::size_t queue_size() const override {
    return queue_.size() + (collar_changed_ ? rejected_.size() : 0);
  }
  std::optional<Refinement> next(const MeshStore& store) override;
  // The paper's rejection rule: drops a circumcenter strictly inside the circumball of a
  // collar simplex (collar triangle or collared subsegment).
  Conflict screen(const MeshStore& store, const Refinement& r) override;
  void defer() override;
  // Inserts through the conflict region screen() computed (Stage3Shared::insert).
  Insertion apply(MeshStore& store, const PointRequest& p) override {
    if (!(last_.ratio > options_.kappa)) ++sliver_splits_;
    return shared_->insert(store, p);
  }
  void inserted(const MeshStore& store, const Insertion& insertion) override;
  // Counters: "rejected: in a collar simplex circumball", "tets without a usable split
  // point", "tet stale pops"; with QualityOptions::sliver_angle, "sliver splits" (its own),
  // "insertions counted against the sliver budget" (all levels') and "slivers left over
  // the budget".
  void report(StageReport& report) const override;

  // Whether p lies strictly inside the circumball of a collar simplex whose vertices
  // include one of `near` other than those in `skip` (collar triangles: rounded test;
  // collared subsegments: exact).
  static bool in_collar_circumball(const MeshStore& store, std::span<const Index> near,
                                   const Vec3& p, std::span<const Index> skip = {});

 private:
  struct Entry {
    double ratio;
    std::array<Index, 4> v;  // sorted
    std::uint32_t tet;
  };
  void consider(const MeshStore& store, std::uint32_t tet);
  bool alive(const MeshStore& store, const Entry& e) const;
  // QualityOptions::skip_exterior: whether e's centroid lies in the exterior or a hole,
  // by a RegionLocator snapshot taken the first time it is asked (the lower levels are
  // drained then, so the mesh conforms and the snapshot's regions are exact); a
  // snapshot that did not conform (it then never calls a boundary tet exterior) is
  // retaken once the mesh has grown by half.
  bool exterior(const MeshStore& store, const Entry& e);

  QualityOptions options_;
  std::unique_ptr<RegionLocator> locator_;
  std::size_t locator_vertices_ = 0;
  std::uint64_t exterior_skipped_ = 0;
  // Tets whose circumcenter was rejected (in a collar simplex's circumball), and whether
  // a collar point was inserted since they were set aside.
  std::vector<Entry> rejected_;
  bool collar_changed_ = false;
  std::uint64_t recheck_rounds_ = 0;
  std::shared_ptr<detail::Stage3Shared> shared_;
  // Worst ratio first by buckets of 1/8 octave above kappa, oldest first within a bucket
  // (modules/bucket_queue.hpp): O(1) per push and per stale pop.
  BucketQueue<Entry> queue_;
  Entry last_{};
  std::vector<std::uint32_t> tets_;
  std::uint64_t collar_rejected_ = 0, stale_ = 0, degenerate_ = 0, peak_queue_ = 0;
  double sliver_radians_ = 0;
  std::size_t sliver_splits_ = 0, budget_used_ = 0;
  std::uint64_t sliver_over_budget_ = 0;
};

// The levels of Step 3, in chain order: [CollarLevel, UnprotectedSubsegmentLevel,
// QualityFaceLevel, TetLevel(options)], sharing one detail::Stage3Shared. A user may drop,
// replace or add levels before handing the list to a RefinementStage (lower dimensions
// must come first: a level's vetoes come from the levels before it); examples/
// custom_step3.cpp drops the tetrahedra level for a conforming mesh without quality
// refinement. Throws InputError for a kappa below 2 or not finite.
std::vector<std::unique_ptr<RefinementLevel>> make_stage3_levels(const QualityOptions& options = {});

// RefinementStage "3" with the levels of make_stage3_levels(options).
std::unique_ptr<Stage> make_stage3(const QualityOptions& options = {});

}  // namespace sharpmesh
