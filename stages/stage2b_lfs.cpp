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
  const FaceMeshes& fm = store.face_meshes();
  if (fm.position(face, c) != FaceMeshes::FacePosition::inside) return 1;
  thread_local std::vector<Index> nb;
  thread_local std::vector<Subsegment> subs;
  store.prospective_neighbors(c, nb);
  const Plc& plc = store.plc();
  for (Index p : nb) {
    subs.clear();
    store.subsegments_at(p, subs);
    const double d2 = (store.point(p) - c).squaredNorm();
    for (const Subsegment& s : subs) {
      if (!plc.face_has_segment(face, s.segment)) continue;
      const double l = store.length(s);
      if (d2 < l * l) return 2;
    }
  }
  return 0;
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
    queued_.erase(Key{last_.face, last_.ref.handle.id, last_.ref.handle.generation});
    if (!encroached(store, last_.ref)) {
      ++stale_;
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
  switch (rejection(store, p.owner.id, p.point)) {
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
