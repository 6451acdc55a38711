#include "sharpmesh/stages/stage2b_lfs.hpp"

#include "sharpmesh/modules/mesh_store.hpp"

#include <algorithm>
#include <limits>
#include <span>

namespace sharpmesh {


bool FaceTriangleLevel::is_witness(const MeshStore& store, Index p, Index f, FaceWitnesses rule) {
  const FaceMeshes& fm = store.face_meshes();
  if (rule == FaceWitnesses::off_face) return !fm.on_face(store, p, f);
  // The closure of p's feature is disjoint from face f's: they share no Plc vertex (in a
  // PLC two features meet only in a union of shared cells, so in a shared vertex).
  const Plc& plc = store.plc();
  const FeatureRef o = store.vertex(p).owner;
  switch (o.dim) {
    case FeatureDim::vertex: return !plc.face_has_vertex(f, o.id);
    case FeatureDim::segment:
      return !plc.face_has_segment(f, o.id) && !plc.face_has_vertex(f, plc.segment(o.id).a) &&
             !plc.face_has_vertex(f, plc.segment(o.id).b);
    case FeatureDim::face:
      if (o.id == f) return false;
      for (Index u : plc.face(o.id).vertices)
        if (plc.face_has_vertex(f, u)) return false;
      return true;
    case FeatureDim::volume: return true;
  }
  return true;
}

bool FaceTriangleLevel::encroached(const MeshStore& store, const FaceTriangleRef& t,
                                   FaceWitnesses rule) {
  const FaceMeshes& fm = store.face_meshes();
  if (!fm.is_alive(t)) return false;
  const FaceTriangulation& ft = fm.mesh(t.face);
  if (!ft.is_inside(t.handle.id)) return false;
  const double r = ft.circumradius(t.handle.id);
  const double limit2 = 4 * r * r;
  const Delaunay3& dt = store.delaunay();
  thread_local std::vector<Delaunay3::TetId> tets;
  for (Index q : fm.corners(t)) {
    // The star of q (finite tets hold every finite neighbour); a neighbour is looked at
    // once per tet, which is cheaper than sorting them out.
    dt.incident_tets(static_cast<Delaunay3::VertexId>(q), tets);
    const Vec3 pq = store.point(q);
    for (const Delaunay3::TetId s : tets)
      for (int i = 0; i < 4; ++i) {
        const Index p = dt.tet_vertex(s, i);
        if (p != q && (store.point(p) - pq).squaredNorm() < limit2 &&
            is_witness(store, p, t.face, rule))
          return true;
      }
  }
  return false;
}

double FaceTriangleLevel::NearestOffFace::get(const MeshStore& store, Index q, Index face,
                                              Index* nearest) {
  for (const Item& i : items_)
    if (i.q == q && i.face == face) {
      if (nearest != nullptr) *nearest = i.p;
      return i.d2;
    }
  const Vec3 pq = store.point(q);
  double d2 = std::numeric_limits<double>::infinity();
  Index arg = kNoIndex;
  auto consider = [&](Index p) {
    const double e = (store.point(p) - pq).squaredNorm();
    if (e < d2 && is_witness(store, p, face, rule_)) {
      d2 = e;
      arg = p;
    }
  };
  if (q == seed_vertex_) {
    for (Index p : *seed_neighbors_) consider(p);
  } else {
    // The star of q, each neighbour seen once per tet (no sorting needed for a minimum).
    const Delaunay3& dt = store.delaunay();
    thread_local std::vector<Delaunay3::TetId> tets;
    dt.incident_tets(static_cast<Delaunay3::VertexId>(q), tets);
    for (const Delaunay3::TetId t : tets)
      for (int i = 0; i < 4; ++i) {
        const Index p = dt.tet_vertex(t, i);
        if (p != q) consider(p);
      }
  }
  items_.push_back({q, face, arg, d2});
  if (nearest != nullptr) *nearest = arg;
  return d2;
}

bool FaceTriangleLevel::encroached(const MeshStore& store, const FaceTriangleRef& t,
                                   NearestOffFace& nearest, Witness& witness) {
  const FaceMeshes& fm = store.face_meshes();
  if (!fm.is_alive(t)) return false;
  const FaceTriangulation& ft = fm.mesh(t.face);
  if (!ft.is_inside(t.handle.id)) return false;
  const double r = radius(fm, t.face, t.handle.id);
  const double limit2 = 4 * r * r;
  // The new vertex first: its neighbours are known without a star walk.
  std::array<Index, 3> corners = fm.corners(t);
  for (int i = 1; i < 3; ++i)
    if (corners[i] == nearest.seed_vertex()) std::swap(corners[0], corners[i]);
  for (Index q : corners) {
    Index p = kNoIndex;
    if (nearest.get(store, q, t.face, &p) < limit2) {
      witness = {q, p};
      return true;
    }
  }
  return false;
}

int FaceTriangleLevel::rejection(const MeshStore& store, Index face, const Vec3& c) {
  Rejected why;
  return rejection(store, face, c, kNoIndex, why);
}

int FaceTriangleLevel::rejection(const MeshStore& store, Index face, const Vec3& c, Index hint,
                                 Rejected& why) {
  return rejection(store, face, c, hint, why, nullptr);
}

bool FaceTriangleLevel::SegmentBounds::far_from_segments(const MeshStore& store, Index face,
                                                         const Vec3& c) {
  const Plc& plc = store.plc();
  const PlcFace& f = plc.face(face);
  if (f.boundary_segments.size() + f.interior_segments.size() > kMaxSegments) return false;
  if (longest_.empty()) {
    longest_.assign(plc.num_segments(), 0.0);
    dirty_.assign(plc.num_segments(), 1);
    const Vec3 diagonal = plc.box_hi() - plc.box_lo();
    tolerance_ = 1e-9 * diagonal.norm();
  }
  thread_local std::vector<Subsegment> subs;
  auto far = [&](Index s) {
    if (dirty_[s]) {
      store.subsegments(s, subs);
      double l = 0;
      for (const Subsegment& x : subs) l = std::max(l, store.length(x));
      longest_[s] = l;
      dirty_[s] = 0;
    }
    // Distance from c to the segment (its subsegment endpoints lie on it up to rounding,
    // which the tolerance covers).
    const Vec3& a = plc.point(plc.segment(s).a);
    const Vec3 ab = plc.point(plc.segment(s).b) - a, ac = c - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp(ac.dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (ac - t * ab).norm() - tolerance_ >= longest_[s];
  };
  for (Index s : f.boundary_segments)
    if (!far(s)) return false;
  for (Index s : f.interior_segments)
    if (!far(s)) return false;
  return true;
}

int FaceTriangleLevel::rejection(const MeshStore& store, Index face, const Vec3& c, Index hint,
                                 Rejected& why, SegmentBounds* bounds) {
  const FaceMeshes& fm = store.face_meshes();
  why = Rejected{};
  // The walk starts at the hint (a corner of the triangle whose circumcenter c is): c is
  // within a few triangles of it, while the face's last inserted vertex can be anywhere.
  const FaceTriangulation& ft = fm.mesh(face);
  const FaceTriangulation::VertexId local_hint =
      hint == kNoIndex ? FaceTriangulation::kNoVertex
                       : ft.find_vertex(static_cast<FaceTriangulation::GlobalId>(hint));
  if (ft.face_position(c, local_hint) != FaceMeshes::FacePosition::inside) return why.reason = 1;
  // A subsegment endpoint p of the face with |c - p| < |s| lies within |s| of s's segment:
  // nothing to find if c is farther than that from every segment of the face.
  if (bounds != nullptr && bounds->far_from_segments(store, face, c)) return 0;
  thread_local std::vector<Subsegment> subs;
  thread_local Delaunay3::ConflictRegion region;
  const Delaunay3& dt = store.delaunay();
  dt.conflict_region(c, hint == kNoIndex ? Delaunay3::kNoVertex : static_cast<Delaunay3::VertexId>(hint),
                     region);
  const Plc& plc = store.plc();
  for (Index p : region.vertices) {  // = store.prospective_neighbors(c)
    subs.clear();
    store.subsegments_at(p, subs);
    const double d2 = (store.point(p) - c).squaredNorm();
    for (const Subsegment& s : subs) {
      if (!plc.face_has_segment(face, s.segment)) continue;
      const double l = store.length(s);
      if (d2 < l * l) {
        why.witness = p;
        why.subsegment = s;
        for (const Delaunay3::TetId t : region.tets) {
          std::array<std::uint32_t, 4> v{};
          for (int i = 0; i < 4; ++i) v[i] = dt.tet_vertex(t, i);
          if (std::find(v.begin(), v.end(), p) == v.end()) continue;
          std::sort(v.begin(), v.end());
          why.tets[why.num_tets++] = {t, v};
          if (why.num_tets == Rejected::kKeptTets) break;
        }
        return why.reason = 2;
      }
    }
  }
  return 0;
}

void FaceTriangleLevel::purge_dead(const MeshStore& store) {
  // Rejected triangles destroyed by later insertions are not always popped again; drop
  // their entries once the map has doubled since the last purge (amortised O(1)).
  const FaceMeshes& fm = store.face_meshes();
  for (auto it = rejected_.begin(); it != rejected_.end();) {
    const auto& [face, slot, generation] = it->first;
    FaceTriangleRef t{face, {}};
    t.handle.id = slot;
    t.handle.generation = generation;
    it = fm.is_alive(t) ? std::next(it) : rejected_.erase(it);
  }
  purge_at_ = std::max<std::size_t>(4096, 2 * rejected_.size());
}

bool FaceTriangleLevel::still_rejected(const MeshStore& store, const Rejected& r) {
  if (r.reason == 1) return true;
  if (!store.is_subsegment(r.subsegment)) return false;
  const Delaunay3& dt = store.delaunay();
  for (int k = 0; k < r.num_tets; ++k) {
    const auto& [t, quad] = r.tets[k];
    if (!dt.is_alive(t)) continue;
    std::array<std::uint32_t, 4> v{};
    for (int i = 0; i < 4; ++i) v[i] = dt.tet_vertex(t, i);
    std::sort(v.begin(), v.end());
    if (v == quad) return true;
  }
  return false;
}

double FaceTriangleLevel::radius(const FaceMeshes& fm, Index face, FaceTriangulation::TriangleId t) {
  const FaceTriangulation& ft = fm.mesh(face);
  if (!shortcuts_) return ft.circumradius(t);
  auto& cache = radii_[face];
  if (t >= cache.size()) cache.resize(std::max<std::size_t>(t + 1, 2 * cache.size()));
  const std::uint64_t key = std::uint64_t(ft.handle(t).generation) + 1;
  if (cache[t].first != key) cache[t] = {key, ft.circumradius(t)};
  return cache[t].second;
}

bool FaceTriangleLevel::still_encroached(const MeshStore& store, const Entry& e) {
  // The corner q and its neighbour p (not on the face, |p - q| < 2 r) that made the
  // triangle encroached when it was queued: if p is still a neighbour of q, it still is.
  const FaceMeshes& fm = store.face_meshes();
  if (e.witness.q == kNoIndex || !fm.is_alive(e.ref) || !fm.mesh(e.face).is_inside(e.ref.handle.id))
    return false;
  const auto [a, b] = std::minmax(e.witness.q, e.witness.p);
  // The newer vertex usually has the smaller star.
  return store.delaunay().find_edge(static_cast<Delaunay3::VertexId>(b),
                                    static_cast<Delaunay3::VertexId>(a)) != Delaunay3::kNoTet;
}

bool FaceTriangleLevel::is_queued(const FaceTriangleRef& t) const {
  const auto& marks = queued_[t.face];
  return t.handle.id < marks.size() && marks[t.handle.id] == std::uint64_t(t.handle.generation) + 1;
}

void FaceTriangleLevel::set_queued(const FaceTriangleRef& t, bool queued) {
  auto& marks = queued_[t.face];
  if (queued) {
    if (t.handle.id >= marks.size()) marks.resize(std::max<std::size_t>(t.handle.id + 1, 2 * marks.size()), 0);
    marks[t.handle.id] = std::uint64_t(t.handle.generation) + 1;
  } else if (is_queued(t)) {
    marks[t.handle.id] = 0;
  }
}

void FaceTriangleLevel::push(const MeshStore& store, const FaceTriangleRef& t, bool known_bad,
                             NearestOffFace* nearest, Witness witness) {
  if (is_queued(t)) return;
  if (!known_bad &&
      !(nearest != nullptr ? encroached(store, t, *nearest, witness) : encroached(store, t)))
    return;
  set_queued(t, true);
  const FaceMeshes& fm = store.face_meshes();
  Entry e;
  e.witness = witness;
  e.radius = radius(fm, t.face, t.handle.id);
  e.face = t.face;
  e.corners = fm.corners(t);
  std::sort(e.corners.begin(), e.corners.end());
  e.ref = t;
  queue_.push(e);
}

void FaceTriangleLevel::initialize(const MeshStore& store) {
  queue_ = {};
  queued_.assign(store.face_meshes().size(), {});
  radii_.assign(store.face_meshes().size(), {});
  rejected_.clear();
  bounds_.clear();
  purge_at_ = 4096;
  outside_ = near_endpoint_ = stale_ = distinct_rejected_ = memo_rejections_ = 0;
  const FaceMeshes& fm = store.face_meshes();
  for (Index f = 0; f < fm.size(); ++f) {
    const FaceTriangulation& ft = fm.mesh(f);
    ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId t) {
      push(store, {f, ft.handle(t)}, false, nullptr, Witness{});
    });
  }
}

std::optional<Refinement> FaceTriangleLevel::next(const MeshStore& store) {
  while (!queue_.empty()) {
    last_ = queue_.top();
    queue_.pop();
    const Key key{last_.face, last_.ref.handle.id, last_.ref.handle.generation};
    set_queued(last_.ref, false);
    if (!(shortcuts_ && still_encroached(store, last_)) && !encroached(store, last_.ref, rule_)) {
      ++stale_;
      if (!store.face_meshes().is_alive(last_.ref)) rejected_.erase(key);
      continue;
    }
    const FaceTriangulation& ft = store.face_meshes().mesh(last_.face);
    Refinement r;
    r.points.push_back(PointRequest::on_face(last_.face, ft.circumcenter(last_.ref.handle.id),
                                             VertexKind::steiner, last_.corners[0]));
    return r;
  }
  return std::nullopt;
}

Conflict FaceTriangleLevel::screen(const MeshStore& store, const Refinement& r) {
  const PointRequest& p = r.points.front();
  const Key key{last_.face, last_.ref.handle.id, last_.ref.handle.generation};
  auto it = rejected_.find(key);
  int reason = 0;
  if (remember_rejections_ && it != rejected_.end() && still_rejected(store, it->second)) {
    reason = it->second.reason;
    ++memo_rejections_;
  } else {
    Rejected why;
    reason = rejection(store, p.owner.id, p.point, last_.corners[0], why,
                       shortcuts_ ? &bounds_ : nullptr);
    if (reason != 0) {
      if (it == rejected_.end()) {
        ++distinct_rejected_;
        if (rejected_.size() >= purge_at_) purge_dead(store);
        rejected_.emplace(key, std::move(why));
      } else {
        it->second = std::move(why);
      }
    } else if (it != rejected_.end()) {
      rejected_.erase(it);
    }
  }
  switch (reason) {
    case 1: ++outside_; return Conflict::drop;
    case 2: ++near_endpoint_; return Conflict::drop;
    default: return Conflict::none;
  }
}

void FaceTriangleLevel::defer() {
  if (is_queued(last_.ref)) return;
  set_queued(last_.ref, true);
  queue_.push(last_);
}

void FaceTriangleLevel::inserted(const MeshStore& store, const Insertion& insertion) {
  const FaceMeshes& fm = store.face_meshes();
  // The new vertex's own triangles (all created by this insertion). They share corners:
  // each corner's nearest off-face neighbour is found once.
  nearest_.clear(insertion.vertex, insertion.new_neighbors, rule_);
  for (const FaceTriangleRef& t : fm.last_created())
    if (fm.is_alive(t)) push(store, t, false, shortcuts_ ? &nearest_ : nullptr, Witness{});
  // A triangle at a new neighbour q of v, whose face meshes did not change, can only have
  // become encroached by v itself (an insertion removes no other Delaunay edge at q that
  // matters: lost neighbours only make triangles less encroached).
  const Index v = insertion.vertex;
  const Vec3 pv = store.point(v);
  if (shortcuts_ && store.vertex(v).owner.dim == FeatureDim::segment)
    bounds_.split(store.vertex(v).owner.id);
  if (!shortcuts_) {
    for (Index q : insertion.new_neighbors) {
      const double d = (store.point(q) - pv).norm();
      scratch_.clear();
      fm.triangles_at(store, q, scratch_);
      for (const FaceTriangleRef& t : scratch_)
        if (d < 2 * fm.mesh(t.face).circumradius(t.handle.id) && is_witness(store, v, t.face, rule_))
          push(store, t, true, nullptr, Witness{});
    }
    return;
  }
  // The same triangles, face by face: only the faces of q that v is not on (for a face
  // point v and q on the same face, none) are looked at.
  const Plc& plc = store.plc();
  thread_local std::vector<FaceTriangulation::TriangleId> tris;
  for (Index q : insertion.new_neighbors) {
    const FeatureRef o = store.vertex(q).owner;
    std::span<const Index> faces;
    Index own = kNoIndex;
    switch (o.dim) {
      case FeatureDim::vertex: faces = plc.faces_at(o.id); break;
      case FeatureDim::segment: faces = plc.faces_of_segment(o.id); break;
      case FeatureDim::face: own = o.id; faces = std::span<const Index>(&own, 1); break;
      case FeatureDim::volume: break;
    }
    double d = -1;
    for (Index f : faces) {
      if (!is_witness(store, v, f, rule_)) continue;
      const FaceTriangulation& ft = fm.mesh(f);
      const FaceTriangulation::VertexId lq = ft.find_vertex(static_cast<FaceTriangulation::GlobalId>(q));
      if (lq == FaceTriangulation::kNoVertex) continue;
      if (d < 0) d = (store.point(q) - pv).norm();
      ft.incident_triangles(lq, tris);
      for (FaceTriangulation::TriangleId t : tris)
        if (ft.is_inside(t) && d < 2 * radius(fm, f, t))
          push(store, {f, ft.handle(t)}, true, nullptr, {q, v});
    }
  }
}

void FaceTriangleLevel::report(StageReport& report) const {
  report.add_counter("circumcenters outside the face", outside_);
  report.add_counter("circumcenters near a segment endpoint", near_endpoint_);
  report.add_counter("distinct triangles rejected", distinct_rejected_);
  report.add_counter("rejections known without a conflict region", memo_rejections_);
  report.add_counter("face triangle stale pops", stale_);
}

SubsegmentLevelOptions stage2b_level_options() {
  SubsegmentLevelOptions o;
  o.witnesses = WitnessRule::fs1_or_lfs;
  o.end_segment_balance = true;
  o.common_end_length = true;
  return o;
}

std::unique_ptr<Stage> make_stage2b(SubsegmentLevelOptions options, FaceWitnesses face_witnesses) {
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::make_unique<FaceTriangleLevel>(true, true, face_witnesses));
  levels.push_back(std::make_unique<SubsegmentLevel>(options));
  return std::make_unique<RefinementStage>("2b", std::move(levels));
}

}  // namespace sharpmesh
