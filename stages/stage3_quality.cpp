// Step 3: the shared helpers, the collar level and the stage (the other levels are in
// stage3_levels.cpp).
#include "sharpmesh/stages/stage3_quality.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/modules/collar.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/mesh_store.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace sharpmesh {

namespace {

// The collar veto's candidates for face point c of face f: the pieces of f at the point's
// prospective neighbours in the face mesh and in the 3D mesh and at the constraints
// bounding its face-mesh conflict region (sorted), and their collar segments at those
// vertices (docs/collar.md: a protecting disk holding c is empty, so an endpoint of its
// collar segment would become a neighbour of c; a piece holding c has a corner of the face
// triangle holding c, which is in c's conflict region).
void collar_candidates(const MeshStore& store, detail::Stage3Shared& shared, Index f,
                       const Vec3& c, Index hint_vertex, std::vector<Index>& pieces,
                       std::vector<CollarSegmentRef>& cand) {
  const CollarRecords& collar = store.collar();
  const FaceTriangulation& ft = store.face_meshes().mesh(f);
  thread_local FaceTriangulation::ConflictRegion region;
  cand.clear();
  pieces.clear();
  auto at_vertex = [&](Index g) {
    for (Index piece : collar.pieces_of_vertex(g))
      if (collar.piece(piece).face == f) {
        collar.segments_at(piece, g, cand);
        pieces.push_back(piece);
      }
  };
  FaceTriangulation::VertexId hint = FaceTriangulation::kNoVertex;
  if (hint_vertex != kNoIndex)
    hint = ft.find_vertex(static_cast<FaceTriangulation::GlobalId>(hint_vertex));
  ft.conflict_region(c, hint, region);
  for (FaceTriangulation::VertexId lv : region.vertices) at_vertex(ft.global_id(lv));
  for (const auto& e : region.constraints) at_vertex(ft.global_id(e[0]));
  if (region.status == FaceTriangulation::Status::on_constraint) {
    at_vertex(ft.global_id(region.a));
    at_vertex(ft.global_id(region.b));
  }
  for (Index g : shared.prospective(store, c, hint_vertex)) at_vertex(g);
  std::sort(cand.begin(), cand.end(), [](const CollarSegmentRef& x, const CollarSegmentRef& y) {
    return x.piece != y.piece ? x.piece < y.piece : x.edge < y.edge;
  });
  cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
  std::sort(pieces.begin(), pieces.end());
  pieces.erase(std::unique(pieces.begin(), pieces.end()), pieces.end());
}

}  // namespace

// --- Shared --------------------------------------------------------------------------

namespace detail {

void Stage3Shared::compute(const MeshStore& store, const Vec3& p, Index hint) {
  if (vertices_ == store.num_vertices() && p == point_) return;
  Delaunay3::ConflictRegion& region = region_;
  store.delaunay().conflict_region(
      p, hint == kNoIndex ? Delaunay3::kNoVertex : static_cast<Delaunay3::VertexId>(hint), region);
  duplicate_ = region.duplicate_of != Delaunay3::kNoVertex;
  facets_valid_ = false;
  point_ = p;
  vertices_ = store.num_vertices();
}

void Stage3Shared::compute_facets(const MeshStore& store) {
  // Reads the cavity's tets from the mesh: only while it is unchanged since compute().
  facets_.clear();
  auto on_faces = [&](Index x) {
    return x != kNoIndex && store.vertex(x).owner.dim != FeatureDim::volume;
  };
  const Delaunay3& d = store.delaunay();
  for (Delaunay3::TetId t : region_.tets) {
    std::array<Index, 4> q;
    for (int i = 0; i < 4; ++i) {
      const Delaunay3::VertexId x = d.tet_vertex(t, i);
      q[i] = x == Delaunay3::kInfinite ? kNoIndex : static_cast<Index>(x);
    }
    bool on[4];
    int n = 0;
    for (int i = 0; i < 4; ++i) n += (on[i] = on_faces(q[i])) ? 1 : 0;
    if (n < 3) continue;
    for (int skip = 0; skip < 4; ++skip) {
      std::array<Index, 3> f;
      int k = 0;
      bool ok = true;
      for (int i = 0; i < 4 && ok; ++i) {
        if (i == skip) continue;
        ok = on[i];
        f[k++] = q[i];
      }
      if (!ok) continue;
      std::sort(f.begin(), f.end());
      facets_.push_back({f, 1});
    }
  }
  std::sort(facets_.begin(), facets_.end(),
            [](const CavityFacet& x, const CavityFacet& y) { return x.v < y.v; });
  std::size_t w = 0;
  for (std::size_t i = 0; i < facets_.size(); ++i) {
    if (w > 0 && facets_[w - 1].v == facets_[i].v) {
      ++facets_[w - 1].count;
      continue;
    }
    facets_[w++] = facets_[i];
  }
  facets_.resize(w);
  facets_valid_ = true;
}

const std::vector<Stage3Shared::CavityFacet>& Stage3Shared::cavity_face_facets(
    const MeshStore& store, const Vec3& p, Index hint) {
  compute(store, p, hint);
  if (!facets_valid_) compute_facets(store);
  return facets_;
}

const Delaunay3::ConflictRegion* Stage3Shared::current_region(const MeshStore& store,
                                                              const Vec3& p) const {
  if (vertices_ != store.num_vertices() || !(p == point_)) return nullptr;
  return &region_;
}

Insertion Stage3Shared::insert(MeshStore& store, const PointRequest& p) {
  if (p.owner.dim == FeatureDim::face || p.owner.dim == FeatureDim::volume)
    if (const Delaunay3::ConflictRegion* r = current_region(store, p.point)) {
      // The cavity's facets for the levels' updates, read before the insertion destroys
      // its tets (only for proposals that are inserted: most are rejected or vetoed).
      if (!facets_valid_) compute_facets(store);
      return store.insert(p, *r);
    }
  return store.insert(p);
}

const std::vector<Stage3Shared::CavityFacet>* Stage3Shared::facets_of_insertion(
    const MeshStore& store, Index v) {
  if (vertices_ + 1 != store.num_vertices() || v + 1 != store.num_vertices() ||
      !(store.point(v) == point_) || duplicate_ || !facets_valid_)
    return nullptr;
  // The vertex count is v's, so only v was inserted since the region was computed, and
  // insert() computed the facets just before (v went in through the cached region).
  return &facets_;
}

const std::vector<Index>& Stage3Shared::prospective(const MeshStore& store, const Vec3& p,
                                                    Index hint) {
  static_assert(std::is_same_v<Index, Delaunay3::VertexId>);
  compute(store, p, hint);
  return region_.vertices;
}

bool Stage3Shared::duplicate(const MeshStore& store, const Vec3& p, Index hint) {
  compute(store, p, hint);
  return duplicate_;
}

bool Stage3Shared::set_collar_region(const MeshStore& store, Index f, const Vec3& p,
                                     std::span<const Index> pieces) {
  in_region_ = false;
  for (Index piece : pieces)
    if (in_piece_region(store, store.collar().piece(piece), p)) {
      in_region_ = true;
      break;
    }
  region_point_ = p;
  region_face_ = f;
  region_vertices_ = store.num_vertices();
  return in_region_;
}

bool Stage3Shared::in_collar_region(const MeshStore& store, Index f, const Vec3& p, Index hint) {
  if (store.collar().empty()) return false;
  if (region_face_ == f && region_vertices_ == store.num_vertices() && p == region_point_)
    return in_region_;
  thread_local std::vector<Index> pieces;
  thread_local std::vector<CollarSegmentRef> cand;
  collar_candidates(store, *this, f, p, hint, pieces, cand);
  return set_collar_region(store, f, p, pieces);
}

}  // namespace detail

Vec3 request_position(const MeshStore& store, const PointRequest& r) {
  return store.request_point(r);
}

bool is_protected_subsegment(const MeshStore& store, const Subsegment& s) {
  return store.collar().is_collar_subsegment(store, s);
}

namespace {

std::shared_ptr<detail::Stage3Shared> or_new(std::shared_ptr<detail::Stage3Shared> s) {
  return s ? std::move(s) : std::make_shared<detail::Stage3Shared>();
}

// Relative slack of the collar level's circumball test: collar triangles are rounded
// constructions and many are exactly cocircular with a neighbouring vertex in exact
// arithmetic (a uniform strip's four corners lie on one circle), so a vertex counts as
// inside only when it is inside by more than this fraction of the radius (as in
// modules/collar_check.hpp). Far above the rounding (~1e-15), far below a real violation.
constexpr double kCollarSlack = 1e-9;

bool in_circumball(const MeshStore& store, const std::array<Index, 3>& t, const Vec3& p) {
  const Vec3 a = store.point(t[0]), b = store.point(t[1]), c = store.point(t[2]);
  const Vec3 o = circumcenter(a, b, c);
  if (!o.allFinite()) return false;
  const double r2 = std::min({(a - o).squaredNorm(), (b - o).squaredNorm(), (c - o).squaredNorm()});
  const double r = std::sqrt(r2) * (1 - kCollarSlack);
  return (p - o).squaredNorm() < r * r;
}

// Whether collar triangle t (of face `face`) needs its collar segment split: a vertex lies
// strictly inside its circumball (beyond the slack), or it is a face of a tetrahedron lying
// flat in the face (its apex is a point of the face). For a face of the 3D mesh the apexes of its two
// tetrahedra decide (nested caps); otherwise the Delaunay neighbours of its corners (a ball
// holding vertices holds one adjacent to a corner: docs/collar.md). A collar triangle that
// is not a mesh face but holds no vertex is a cospherical tie (docs/collar.md, "Cospherical
// collars"): splitting its collar segment would not break the tie, so it is left alone.
bool collar_triangle_bad(const MeshStore& store, Index face, const std::array<Index, 3>& t) {
  std::array<Index, 2> apex{kNoIndex, kNoIndex};
  if (QualityFaceLevel::is_mesh_face(store, t, &apex)) {
    for (Index q : apex) {
      if (q == kNoIndex) continue;
      if (in_circumball(store, t, store.point(q))) return true;
      // A tetrahedron lying flat in the face (four face points, e.g. a uniform strip's
      // cocircular corners, kept by rounding off the plane): the split point (the collar
      // segment's midpoint, strictly inside the strip's circle) removes it.
      if (store.face_meshes().on_face(store, q, face)) return true;
    }
    return false;
  }
  thread_local std::vector<Index> nb;
  for (Index c : t) {
    store.neighbors(c, nb);
    for (Index q : nb)
      if (q != t[0] && q != t[1] && q != t[2] && in_circumball(store, t, store.point(q))) return true;
  }
  return false;
}

}  // namespace

// --- CollarLevel ---------------------------------------------------------------------

CollarLevel::CollarLevel(std::shared_ptr<detail::Stage3Shared> shared)
    : shared_(or_new(std::move(shared))) {}

CollarSegmentRef CollarLevel::find(const MeshStore& store, Index piece, Index a, Index b) {
  thread_local std::vector<CollarSegmentRef> refs;
  refs.clear();
  store.collar().segments_at(piece, a, refs);
  for (const CollarSegmentRef& r : refs) {
    const auto e = store.collar().endpoints(r);
    if (e[0] == a && e[1] == b) return r;
  }
  return {piece, kNoIndex};
}

bool CollarLevel::push(const MeshStore& store, const CollarSegmentRef& s) {
  const auto e = store.collar().endpoints(s);
  if (!queued_.insert({s.piece, e[0], e[1]}).second) return false;
  queue_.push({(store.point(e[1]) - store.point(e[0])).norm(), s.piece, e[0], e[1]});
  had_work_ = true;
  return true;
}

CollarSegmentRef CollarLevel::segment_for_triangle(const MeshStore& store, Index piece,
                                                   const std::array<Index, 3>& t) {
  const CollarRecords& collar = store.collar();
  thread_local std::vector<CollarSegmentRef> refs;
  refs.clear();
  for (Index v : t) collar.segments_at(piece, v, refs);
  auto length = [&](const CollarSegmentRef& r) {
    const auto e = collar.endpoints(r);
    return (store.point(e[1]) - store.point(e[0])).norm();
  };
  auto better = [&](const CollarSegmentRef& x, const CollarSegmentRef& y) {  // x before y
    const double lx = length(x), ly = length(y);
    return lx != ly ? lx > ly : x.edge < y.edge;
  };
  CollarSegmentRef own{piece, kNoIndex}, any{piece, kNoIndex};
  for (const CollarSegmentRef& r : refs) {
    const auto e = collar.endpoints(r);
    const bool in_t = std::find(t.begin(), t.end(), e[0]) != t.end() &&
                      std::find(t.begin(), t.end(), e[1]) != t.end();
    if (in_t && (own.edge == kNoIndex || better(r, own))) own = r;
    if (any.edge == kNoIndex || better(r, any)) any = r;
  }
  if (own.edge != kNoIndex) return own;
  if (any.edge != kNoIndex) return any;
  return {kNoIndex, kNoIndex};
}

void CollarLevel::initialize(const MeshStore& store) {
  queue_ = {};
  queued_.clear();
  had_work_ = false;
  vetoed_ = triangle_splits_ = collared_encroached_ = stale_ = 0;
  const CollarRecords& collar = store.collar();
  if (collar.empty()) return;
  // Lemma 7 says every collar simplex's circumball is empty after Step 2c; a collar
  // triangle whose circumball holds a vertex all the same has its collar segment split.
  const FaceMeshes& fm = store.face_meshes();
  for (Index f = 0; f < fm.size(); ++f) {
    const FaceTriangulation& ft = fm.mesh(f);
    ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId id) {
      const std::array<Index, 3> t = fm.corners({f, ft.handle(id)});
      const Index piece = collar.collar_triangle_piece(store, t[0], t[1], t[2]);
      if (piece == kNoIndex) return;
      if (!collar_triangle_bad(store, f, t)) return;
      const CollarSegmentRef s = segment_for_triangle(store, piece, t);
      if (s.edge != kNoIndex && push(store, s)) ++triangle_splits_;
    });
  }
}

void CollarLevel::note_if_emptied(const MeshStore& store) {
  if (!queue_.empty() || !had_work_) return;
  had_work_ = false;
  if (observer_) observer_(store);
}

std::optional<Refinement> CollarLevel::next(const MeshStore& store) {
  while (!queue_.empty()) {
    const Entry e = queue_.top();
    queue_.pop();
    queued_.erase({e.piece, e.a, e.b});
    const CollarSegmentRef ref = find(store, e.piece, e.a, e.b);
    if (ref.edge == kNoIndex) {
      ++stale_;
      continue;
    }
    last_ = e;
    last_ref_ = ref;
    Refinement r;
    r.points.push_back(PointRequest::on_face(store.collar().piece(e.piece).face,
                                             store.collar_split_point(ref), VertexKind::collar,
                                             e.a));
    return r;
  }
  note_if_emptied(store);
  return std::nullopt;
}

void CollarLevel::defer() {
  if (queued_.insert({last_.piece, last_.a, last_.b}).second) queue_.push(last_);
}

Insertion CollarLevel::apply(MeshStore& store, const PointRequest& /*p*/) {
  // next() just returned the split of last_ref_, and nothing changed the chain since.
  return store.split_collar_segment(last_ref_);
}

Conflict CollarLevel::veto(const MeshStore& store, const Refinement& r) {
  const CollarRecords& collar = store.collar();
  const PointRequest& p = r.points.front();
  if (collar.empty() || p.owner.dim != FeatureDim::face) return Conflict::none;
  const Index f = p.owner.id;
  const Vec3& c = p.point;
  const Vec3& normal = store.plc().face(f).normal;
  thread_local std::vector<CollarSegmentRef> cand;
  thread_local std::vector<Index> pieces;
  collar_candidates(store, *shared_, f, c, p.hint, pieces, cand);
  bool hit = false;
  for (const CollarSegmentRef& s : cand) {
    if (!in_disk(collar.disk(s), normal, c)) continue;
    push(store, s);
    hit = true;
  }
  if (!hit) {
    // For the subsegment level's final check: a face point strictly inside a piece.
    shared_->set_collar_region(store, f, c, pieces);
    return Conflict::none;
  }
  ++vetoed_;
  return Conflict::retry;
}

void CollarLevel::inserted(const MeshStore& store, const Insertion& insertion) {
  const CollarRecords& collar = store.collar();
  if (collar.empty()) return;
  const FaceMeshes& fm = store.face_meshes();
  const Index v = insertion.vertex;
  const Vec3 pv = store.point(v);
  thread_local std::vector<FaceTriangleRef> tris;
  thread_local std::vector<Subsegment> subs;
  thread_local std::vector<std::array<Index, 2>> encroached;
  encroached.clear();

  auto queue_triangle = [&](Index piece, const std::array<Index, 3>& t) {
    const CollarSegmentRef s = segment_for_triangle(store, piece, t);
    if (s.edge != kNoIndex && push(store, s)) ++triangle_splits_;
  };

  // Existing collar triangles whose circumball now holds v: their circumball was empty,
  // so one of their corners is a new neighbour of v (docs/collar.md).
  for (Index u : insertion.new_neighbors) {
    if (collar.pieces_of_vertex(u).empty()) continue;
    tris.clear();
    fm.triangles_at(store, u, tris);
    for (const FaceTriangleRef& tr : tris) {
      const std::array<Index, 3> t = fm.corners(tr);
      if (std::find(t.begin(), t.end(), v) != t.end()) continue;
      const Index piece = collar.collar_triangle_piece(store, t[0], t[1], t[2]);
      if (piece == kNoIndex) continue;
      // v inside its circumball; or v's cavity removed it from the 3D mesh (then its three
      // corners were vertices of the cavity) although no vertex is inside: a cospherical
      // tie that this insertion resolved against the face mesh, which a split of its collar
      // segment repairs (the new triangles are checked again).
      const auto& nbs = insertion.new_neighbors;
      const bool all_nb = std::binary_search(nbs.begin(), nbs.end(), t[0]) &&
                          std::binary_search(nbs.begin(), nbs.end(), t[1]) &&
                          std::binary_search(nbs.begin(), nbs.end(), t[2]);
      if (in_circumball(store, t, pv) || (all_nb && !QualityFaceLevel::is_mesh_face(store, t)) ||
          (fm.on_face(store, v, tr.face) && collar_triangle_bad(store, tr.face, t)))
        queue_triangle(piece, t);
    }
    subs.clear();
    store.subsegments_at(u, subs);
    for (const Subsegment& s : subs) {
      if (s.a == v || s.b == v || !is_protected_subsegment(store, s)) continue;
      // Counted beyond the slack: collar split points of uniform strips lie on these
      // spheres in exact arithmetic.
      const Vec3 m = 0.5 * (store.point(s.a) + store.point(s.b));
      const double r = 0.5 * store.length(s) * (1 - kCollarSlack);
      if ((pv - m).squaredNorm() < r * r)
        encroached.push_back({std::min(s.a, s.b), std::max(s.a, s.b)});
    }
  }
  std::sort(encroached.begin(), encroached.end());
  collared_encroached_ += static_cast<std::uint64_t>(
      std::unique(encroached.begin(), encroached.end()) - encroached.begin());

  // Collar triangles the insertion created (a collar split re-triangulates its piece, and
  // flips can reach the neighbouring pieces across their non-constraint end sides): their
  // circumballs should be empty (Proposition 3); one that holds a vertex is split again.
  for (const FaceTriangleRef& tr : fm.last_created()) {
    if (!fm.is_alive(tr)) continue;
    const std::array<Index, 3> t = fm.corners(tr);
    const Index piece = collar.collar_triangle_piece(store, t[0], t[1], t[2]);
    if (piece != kNoIndex && collar_triangle_bad(store, tr.face, t)) queue_triangle(piece, t);
  }
  note_if_emptied(store);
}

void CollarLevel::report(StageReport& report) const {
  report.add_counter("collar splits vetoed by face points", vetoed_);
  report.add_counter("collar splits for encroached collar triangles", triangle_splits_);
  report.add_counter("collared subsegment encroached", collared_encroached_);
  report.add_counter("collar stale pops", stale_);
}

// --- The stage -----------------------------------------------------------------------

std::vector<std::unique_ptr<RefinementLevel>> make_stage3_levels(const QualityOptions& options) {
  if (!std::isfinite(options.kappa) || !(options.kappa >= 2))
    throw InputError("option kappa (radius-edge bound) must be a number >= 2, got " +
                     std::to_string(options.kappa));
  auto shared = std::make_shared<detail::Stage3Shared>();
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::make_unique<CollarLevel>(shared));
  // A mesh of the enclosed domain (skip_exterior) leaves the box's faces and segments alone.
  levels.push_back(std::make_unique<UnprotectedSubsegmentLevel>(shared, options.skip_exterior));
  levels.push_back(std::make_unique<QualityFaceLevel>(shared, options.skip_exterior));
  levels.push_back(std::make_unique<TetLevel>(options, shared));
  return levels;
}

std::unique_ptr<Stage> make_stage3(const QualityOptions& options) {
  return std::make_unique<RefinementStage>("3", make_stage3_levels(options));
}

}  // namespace sharpmesh
