#include "stages/stage2b_lfs.hpp"

#include "modules/mesh_store.hpp"

#include <algorithm>

namespace sharpmesh {


bool FaceTriangleLevel::encroached(const MeshStore& store, const FaceTriangleRef& t) {
  const FaceMeshes& fm = store.face_meshes();
  if (!fm.is_alive(t)) return false;
  const FaceTriangulation& ft = fm.mesh(t.face);
  if (!ft.is_inside(t.handle.id)) return false;
  const double r = ft.circumradius(t.handle.id);
  const double limit2 = 4 * r * r;
  thread_local std::vector<Index> nb;
  for (Index q : fm.corners(t)) {
    store.neighbors(q, nb);
    const Vec3 pq = store.point(q);
    for (Index p : nb)
      if ((store.point(p) - pq).squaredNorm() < limit2 && !fm.on_face(store, p, t.face))
        return true;
  }
  return false;
}

int FaceTriangleLevel::rejection(const MeshStore& store, Index face, const Vec3& c) {
  Rejected why;
  return rejection(store, face, c, kNoIndex, why);
}

int FaceTriangleLevel::rejection(const MeshStore& store, Index face, const Vec3& c, Index hint,
                                 Rejected& why) {
  const FaceMeshes& fm = store.face_meshes();
  why = Rejected{};
  if (fm.position(face, c) != FaceMeshes::FacePosition::inside) return why.reason = 1;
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

void FaceTriangleLevel::push(const MeshStore& store, const FaceTriangleRef& t, bool known_bad) {
  if (!known_bad && !encroached(store, t)) return;
  if (!queued_.insert(Key{t.face, t.handle.id, t.handle.generation}).second) return;
  const FaceMeshes& fm = store.face_meshes();
  Entry e;
  e.radius = fm.mesh(t.face).circumradius(t.handle.id);
  e.face = t.face;
  e.corners = fm.corners(t);
  std::sort(e.corners.begin(), e.corners.end());
  e.ref = t;
  queue_.push(e);
}

void FaceTriangleLevel::initialize(const MeshStore& store) {
  queue_ = {};
  queued_.clear();
  rejected_.clear();
  purge_at_ = 4096;
  outside_ = near_endpoint_ = stale_ = distinct_rejected_ = memo_rejections_ = 0;
  const FaceMeshes& fm = store.face_meshes();
  for (Index f = 0; f < fm.size(); ++f) {
    const FaceTriangulation& ft = fm.mesh(f);
    ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId t) {
      push(store, {f, ft.handle(t)}, false);
    });
  }
}

std::optional<Refinement> FaceTriangleLevel::next(const MeshStore& store) {
  while (!queue_.empty()) {
    last_ = queue_.top();
    queue_.pop();
    const Key key{last_.face, last_.ref.handle.id, last_.ref.handle.generation};
    queued_.erase(key);
    if (!encroached(store, last_.ref)) {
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
    reason = rejection(store, p.owner.id, p.point, last_.corners[0], why);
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
  if (queued_.insert(Key{last_.face, last_.ref.handle.id, last_.ref.handle.generation}).second) queue_.push(last_);
}

void FaceTriangleLevel::inserted(const MeshStore& store, const Insertion& insertion) {
  const FaceMeshes& fm = store.face_meshes();
  // The new vertex's own triangles (all created by this insertion).
  for (const FaceTriangleRef& t : fm.last_created())
    if (fm.is_alive(t)) push(store, t, false);
  // A triangle at a new neighbour q of v, whose face meshes did not change, can only have
  // become encroached by v itself (an insertion removes no other Delaunay edge at q that
  // matters: lost neighbours only make triangles less encroached).
  const Index v = insertion.vertex;
  const Vec3 pv = store.point(v);
  for (Index q : insertion.new_neighbors) {
    const double d = (store.point(q) - pv).norm();
    scratch_.clear();
    fm.triangles_at(store, q, scratch_);
    for (const FaceTriangleRef& t : scratch_)
      if (d < 2 * fm.mesh(t.face).circumradius(t.handle.id) && !fm.on_face(store, v, t.face))
        push(store, t, true);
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

std::unique_ptr<Stage> make_stage2b(SubsegmentLevelOptions options) {
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::make_unique<FaceTriangleLevel>());
  levels.push_back(std::make_unique<SubsegmentLevel>(options));
  return std::make_unique<RefinementStage>("2b", std::move(levels));
}

}  // namespace sharpmesh
