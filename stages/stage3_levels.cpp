// Step 3: the unprotected-subsegment, face-triangle and tetrahedron levels
// (stages/stage3_quality.hpp; docs/collar.md, "Step 3").
#include "sharpmesh/stages/stage3_quality.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/kernels/face_triangulation.hpp"
#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/modules/collar.hpp"
#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/quality_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace sharpmesh {

namespace {

std::shared_ptr<detail::Stage3Shared> or_new(std::shared_ptr<detail::Stage3Shared> s) {
  return s ? std::move(s) : std::make_shared<detail::Stage3Shared>();
}

const double* pt(const MeshStore& store, Index v) { return store.delaunay().point_data(v); }

bool in_circumball(const MeshStore& store, const std::array<Index, 3>& t, const Vec3& p) {
  return in_triangle_circumball(store.point(t[0]), store.point(t[1]), store.point(t[2]), p);
}

bool strictly_in_box(const Plc& plc, const Vec3& c) {
  const Vec3& lo = plc.box_lo();
  const Vec3& hi = plc.box_hi();
  for (int i = 0; i < 3; ++i)
    if (!(lo[i] < c[i] && c[i] < hi[i])) return false;
  return true;
}

}  // namespace

// --- UnprotectedSubsegmentLevel ------------------------------------------------------

UnprotectedSubsegmentLevel::UnprotectedSubsegmentLevel(std::shared_ptr<detail::Stage3Shared> shared,
                                                       bool skip_box)
    : shared_(or_new(std::move(shared))), skip_box_(skip_box) {}

bool UnprotectedSubsegmentLevel::encroached(const MeshStore& store, const Subsegment& s) {
  if (is_protected_subsegment(store, s)) return false;
  thread_local std::vector<Index> nb;
  store.neighbors(s.a, nb);
  if (!std::binary_search(nb.begin(), nb.end(), s.b)) return true;
  const double* a = pt(store, s.a);
  const double* b = pt(store, s.b);
  for (int k = 0; k < 2; ++k) {
    if (k == 1) store.neighbors(s.b, nb);
    for (Index p : nb)
      if (p != s.a && p != s.b && in_diametral_sphere(a, b, pt(store, p)) == Sign::positive)
        return true;
  }
  return false;
}

void UnprotectedSubsegmentLevel::push(const MeshStore& store, const Subsegment& s) {
  if (skip_box_ && store.plc().segment(s.segment).box) return;
  queue_.push({store.length(s), s.segment, store.parameter(s.segment, s.a), s.a, s.b});
}

void UnprotectedSubsegmentLevel::initialize(const MeshStore& store) {
  queue_ = {};
  forced_.clear();
  forced_splits_ = unresolved_ = in_collar_ = stale_ = 0;
  for (Index s = 0; s < store.plc().num_segments(); ++s) {
    if (store.segment_start(s) == kNoIndex) continue;
    store.subsegments(s, scratch_);
    for (const Subsegment& sub : scratch_)
      if (encroached(store, sub)) push(store, sub);
  }
}

std::optional<Refinement> UnprotectedSubsegmentLevel::next(const MeshStore& store) {
  while (!queue_.empty()) {
    const Entry e = queue_.top();
    queue_.pop();
    const Subsegment s{e.segment, e.a, e.b};
    const bool forced = forced_.erase({e.segment, e.a, e.b}) > 0;
    if (!store.is_subsegment(s) || !(forced || encroached(store, s))) {
      ++stale_;
      continue;
    }
    last_ = e;
    last_forced_ = forced;
    if (forced) ++forced_splits_;
    const double ta = store.parameter(s.segment, s.a), tb = store.parameter(s.segment, s.b);
    Refinement r;
    r.points.push_back(PointRequest::on_segment(s.segment, 0.5 * (ta + tb), VertexKind::steiner, s.a));
    return r;
  }
  return std::nullopt;
}

void UnprotectedSubsegmentLevel::defer() {
  queue_.push(last_);
  if (last_forced_) forced_.insert({last_.segment, last_.a, last_.b});
}

Conflict UnprotectedSubsegmentLevel::veto(const MeshStore& store, const Refinement& r) {
  const PointRequest& p = r.points.front();
  if (p.owner.dim != FeatureDim::face && p.owner.dim != FeatureDim::volume) return Conflict::none;
  const Vec3& c = p.point;
  const double* cp = c.data();
  // Candidates: the subsegments at the point's prospective neighbours (a diametral sphere
  // holding c and no vertex has an endpoint that would become c's neighbour).
  thread_local std::vector<Subsegment> hits;
  hits.clear();
  for (Index u : shared_->prospective(store, c, p.hint)) {
    scratch_.clear();
    store.subsegments_at(u, scratch_);
    for (const Subsegment& s : scratch_)
      if (in_diametral_sphere(pt(store, s.a), pt(store, s.b), cp) == Sign::positive &&
          !is_protected_subsegment(store, s) && !(skip_box_ && store.plc().segment(s.segment).box))
        hits.push_back(s);
  }
  if (!hits.empty()) {
    for (const Subsegment& s : hits)
      if (forced_.insert({s.segment, s.a, s.b}).second) push(store, s);
    return Conflict::retry;
  }
  if (p.owner.dim != FeatureDim::face) return Conflict::none;
  if (shared_->duplicate(store, c, p.hint) ||
      store.face_meshes().position(p.owner.id, c) != FaceMeshes::FacePosition::inside) {
    // Proposition 2 says a circumcenter outside its face lies in a protecting disk or
    // encroaches a boundary subsegment; neither level took it, so it is not inserted.
    ++unresolved_;
    shared_->unresolved_face_points.insert({p.owner.id, c.x(), c.y(), c.z()});
    return Conflict::drop;
  }
  if (shared_->in_collar_region(store, p.owner.id, c, p.hint)) {
    // The circumcenter of a triangle outside the collar simplices lies outside the collar
    // region or in a protecting disk (Proposition 2) when the face mesh respects the
    // pieces; a triangle across the (unconstrained) common side of two pieces does not
    // (docs/collar.md, "Triangles across two pieces"). A point inserted there could never
    // leave the circumballs of the collar triangles of a face at a small angle: not
    // inserted.
    ++in_collar_;
    shared_->unresolved_face_points.insert({p.owner.id, c.x(), c.y(), c.z()});
    return Conflict::drop;
  }
  return Conflict::none;
}

void UnprotectedSubsegmentLevel::inserted(const MeshStore& store, const Insertion& insertion) {
  const Index v = insertion.vertex;
  const auto& nbs = insertion.new_neighbors;
  scratch_.clear();
  store.subsegments_at(v, scratch_);
  for (const Subsegment& s : scratch_)
    if (encroached(store, s)) push(store, s);
  // A subsegment at a new neighbour u became encroached only if v lies in its diametral
  // sphere (which then was empty, so u's neighbourhood shows it) or if it stopped being
  // a mesh edge (then both its endpoints were vertices of v's cavity: new neighbours).
  // Every other subsegment was unencroached (or queued) before v, so these two tests
  // decide without looking at the stars of its endpoints.
  const double* pv = pt(store, v);
  const Delaunay3& d = store.delaunay();
  for (Index u : nbs) {
    scratch_.clear();
    store.subsegments_at(u, scratch_);
    for (const Subsegment& s : scratch_) {
      if (s.a == v || s.b == v || is_protected_subsegment(store, s)) continue;
      const Index other = s.a == u ? s.b : s.a;
      if (other < u && std::binary_search(nbs.begin(), nbs.end(), other))
        continue;  // seen from `other` (both endpoints are new neighbours)
      if (in_diametral_sphere(pt(store, s.a), pt(store, s.b), pv) == Sign::positive) {
        push(store, s);
        continue;
      }
      // Both endpoints are new neighbours: the edge may have been in v's cavity. Walk
      // the star of the newer endpoint (the smaller one, as a rule).
      if (std::binary_search(nbs.begin(), nbs.end(), other) &&
          d.find_edge(std::max(s.a, s.b), std::min(s.a, s.b)) == Delaunay3::kNoTet)
        push(store, s);
    }
  }
}

void UnprotectedSubsegmentLevel::report(StageReport& report) const {
  report.add_counter("subsegment splits forced by proposals", forced_splits_);
  report.add_counter("face circumcenters outside, unresolved", unresolved_);
  report.add_counter("face circumcenters in the collar region", in_collar_);
  report.add_counter("subsegment stale pops", stale_);
}

// --- QualityFaceLevel ----------------------------------------------------------------

QualityFaceLevel::QualityFaceLevel(std::shared_ptr<detail::Stage3Shared> shared, bool skip_box)
    : shared_(or_new(std::move(shared))), skip_box_(skip_box) {}

bool QualityFaceLevel::is_mesh_face(const MeshStore& store, const std::array<Index, 3>& t,
                                    std::array<Index, 2>* apex, const Star* star) {
  const Delaunay3& d = store.delaunay();
  Delaunay3::TetId k = Delaunay3::kNoTet;
  if (star != nullptr && std::find(t.begin(), t.end(), star->vertex) != t.end()) {
    // A tet around the corner star->vertex holding the other two corners has the face.
    for (std::uint32_t x : star->tets)
      if (d.tet_index(x, t[0]) >= 0 && d.tet_index(x, t[1]) >= 0 && d.tet_index(x, t[2]) >= 0) {
        k = x;
        break;
      }
  } else {
    // Start from the newest corner: input vertices (the oldest ids) can have thousands of
    // tetrahedra around a sharp vertex; newer vertices have few. find_facet walks that star
    // only up to the edge to the second newest corner, then the ring around that edge.
    std::array<Index, 3> by_age = t;
    std::sort(by_age.begin(), by_age.end());
    k = d.find_facet(by_age[2], by_age[1], by_age[0]);
  }
  if (k != Delaunay3::kNoTet) {
    if (apex) {
      int i = 0;
      while (i < 4 && (d.tet_vertex(k, i) == t[0] || d.tet_vertex(k, i) == t[1] ||
                       d.tet_vertex(k, i) == t[2]))
        ++i;
      const auto finite = [](Delaunay3::VertexId x) {
        return x == Delaunay3::kInfinite ? kNoIndex : static_cast<Index>(x);
      };
      (*apex)[0] = finite(d.tet_vertex(k, i));
      const Delaunay3::TetId n = d.tet_neighbor(k, i);
      (*apex)[1] = finite(d.tet_vertex(n, d.tet_neighbor_face(k, i)));
    }
    return true;
  }
  return false;
}

bool QualityFaceLevel::encroached(const MeshStore& store, const FaceTriangleRef& t) {
  static const Star none;
  return encroached(store, t, none);
}

bool QualityFaceLevel::encroached(const MeshStore& store, const FaceTriangleRef& t,
                                  const Star& star) {
  const FaceMeshes& fm = store.face_meshes();
  if (!fm.is_alive(t) || !fm.mesh(t.face).is_inside(t.handle.id)) return false;
  const std::array<Index, 3> c = fm.corners(t);
  if (store.collar().collar_triangle_piece(store, c[0], c[1], c[2]) != kNoIndex) return false;
  std::array<Index, 2> apex{kNoIndex, kNoIndex};
  if (!is_mesh_face(store, c, &apex, star.vertex == kNoIndex ? nullptr : &star)) return true;
  // Nested caps (docs/collar.md): the circumball of a mesh face lies in the union of the
  // circumballs of its two tetrahedra, so it holds a vertex iff it holds one of the apexes.
  for (Index q : apex) {
    if (q == kNoIndex) continue;
    if (in_circumball(store, c, store.point(q))) return true;
    // A tetrahedron lying flat in the face (its fourth vertex is a point of the face,
    // coplanar before rounding): the circumcenter lies inside every ball of the pencil
    // through t's corners, so inserting it removes that tetrahedron.
    if (fm.on_face(store, q, t.face)) return true;
  }
  return false;
}

void QualityFaceLevel::push(const MeshStore& store, const FaceTriangleRef& t, bool forced,
                            bool destroyed, const Star* star) {
  if (skip_box_ && store.plc().face(t.face).box) return;
  const Key k = key(t);
  if (queued_.count(k)) {
    if (forced) forced_.insert(k);
    return;
  }
  const FaceMeshes& fm = store.face_meshes();
  if (destroyed && !forced) {
    // Not a mesh face: encroached when it is a live triangle inside its face outside the
    // collar (encroached() would walk a star to find that out).
    if (!fm.is_alive(t) || !fm.mesh(t.face).is_inside(t.handle.id)) return;
    const std::array<Index, 3> c = fm.corners(t);
    if (store.collar().collar_triangle_piece(store, c[0], c[1], c[2]) != kNoIndex) return;
  } else if (!forced && !(star != nullptr ? encroached(store, t, *star) : encroached(store, t))) {
    return;
  }
  Entry e;
  e.radius = fm.mesh(t.face).circumradius(t.handle.id);
  e.face = t.face;
  e.corners = fm.corners(t);
  std::sort(e.corners.begin(), e.corners.end());
  e.ref = t;
  queue_.push(e);
  queued_.insert(k);
  if (forced) forced_.insert(k);
}

void QualityFaceLevel::initialize(const MeshStore& store) {
  queue_ = {};
  queued_.clear();
  forced_.clear();
  dropped_.clear();
  dropped_keys_.clear();
  forced_splits_ = outside_box_ = at_unresolved_ = stale_ = 0;
  const FaceMeshes& fm = store.face_meshes();
  for (Index f = 0; f < fm.size(); ++f) {
    const FaceTriangulation& ft = fm.mesh(f);
    ft.for_each_inside_triangle(
        [&](FaceTriangulation::TriangleId t) { push(store, {f, ft.handle(t)}, false); });
  }
}

void QualityFaceLevel::dropped() {
  if (dropped_keys_.insert(key(last_.ref)).second) dropped_.push_back(last_.ref);
}

std::optional<Refinement> QualityFaceLevel::next(const MeshStore& store) {
  const FaceMeshes& fm = store.face_meshes();
  while (!queue_.empty()) {
    last_ = queue_.top();
    queue_.pop();
    const Key k = key(last_.ref);
    queued_.erase(k);
    const bool forced = forced_.erase(k) > 0;
    if (!fm.is_alive(last_.ref) || !(forced || encroached(store, last_.ref))) {
      ++stale_;
      continue;
    }
    last_forced_ = forced;
    if (forced) ++forced_splits_;
    Refinement r;
    r.points.push_back(PointRequest::on_face(
        last_.face, fm.mesh(last_.face).circumcenter(last_.ref.handle.id), VertexKind::steiner,
        last_.corners[0]));
    return r;
  }
  return std::nullopt;
}

void QualityFaceLevel::defer() {
  const Key k = key(last_.ref);
  if (queued_.insert(k).second) queue_.push(last_);
  if (last_forced_) forced_.insert(k);
}

Conflict QualityFaceLevel::veto(const MeshStore& store, const Refinement& r) {
  const PointRequest& p = r.points.front();
  if (p.owner.dim != FeatureDim::volume) return Conflict::none;
  const Vec3& c = p.point;
  const FaceMeshes& fm = store.face_meshes();
  const CollarRecords& collar = store.collar();
  thread_local std::vector<FaceTriangleRef> hits;
  hits.clear();
  auto consider = [&](const FaceTriangleRef& t) {
    if (skip_box_ && store.plc().face(t.face).box) return;
    const std::array<Index, 3> k = fm.corners(t);
    if (!in_circumball(store, k, c)) return;
    if (collar.collar_triangle_piece(store, k[0], k[1], k[2]) != kNoIndex) return;
    hits.push_back(t);
  };
  // Candidates: the face triangles among the facets of c's cavity. The lower levels are
  // drained, so every face triangle outside the collar is a face of the 3D mesh, and a
  // circumball holding c then has one of its two tets in the cavity (nested caps) --
  // except the triangles whose split was dropped, which are tested one by one.
  for (const auto& f : shared_->cavity_face_facets(store, c, p.hint)) {
    if (!in_circumball(store, f.v, c)) continue;  // the geometry first: it is cheaper
    scratch_.clear();
    fm.find_triangles(store, f.v[2], f.v[1], f.v[0], scratch_);
    for (const FaceTriangleRef& t : scratch_) consider(t);
  }
  if (!dropped_.empty()) {
    std::size_t w = 0;
    for (const FaceTriangleRef& t : dropped_) {
      if (!fm.is_alive(t)) {
        dropped_keys_.erase(key(t));
        continue;
      }
      dropped_[w++] = t;
      if (fm.mesh(t.face).is_inside(t.handle.id)) consider(t);
    }
    dropped_.resize(w);
  }
  std::sort(hits.begin(), hits.end(), [](const FaceTriangleRef& x, const FaceTriangleRef& y) {
    return key(x) < key(y);
  });
  hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
  bool pushed = false, unresolved = false;
  for (const FaceTriangleRef& t : hits) {
    const Vec3 cc = fm.mesh(t.face).circumcenter(t.handle.id);
    if (shared_->unresolved_face_points.count({t.face, cc.x(), cc.y(), cc.z()})) {
      unresolved = true;
      continue;
    }
    push(store, t, true);
    pushed = true;
  }
  if (pushed) return Conflict::retry;
  if (unresolved) {
    ++at_unresolved_;
    return Conflict::drop;
  }
  // After the face level is drained no box-face triangle is encroached, so a tetrahedron
  // circumcenter lies in the closed box (Shewchuk's lemma); one that is not strictly inside
  // (rounding, or a triangle left unresolved) is not inserted.
  if (!strictly_in_box(store.plc(), c)) {
    ++outside_box_;
    return Conflict::drop;
  }
  return Conflict::none;
}

void QualityFaceLevel::inserted(const MeshStore& store, const Insertion& insertion) {
  const FaceMeshes& fm = store.face_meshes();
  if (!fm.last_created().empty()) {
    // The new triangles are at the new vertex: scan its star once rather than walking it
    // for each of them.
    star_.vertex = insertion.vertex;
    store.delaunay().incident_tets(insertion.vertex, star_.tets, /*include_infinite=*/true);
    for (const FaceTriangleRef& t : fm.last_created())
      if (fm.is_alive(t)) push(store, t, false, false, &star_);
  }
  // An older triangle became encroached only if v lies in its circumball (then one of its
  // corners is a new neighbour of v) or it stopped being a mesh face (then its three
  // corners were vertices of v's cavity, all new neighbours).
  const Index v = insertion.vertex;
  const Vec3 pv = store.point(v);
  if (const auto* facets = shared_->facets_of_insertion(store, v)) {
    // The same triangles from v's cavity (the facets of its tets): a triangle that was a
    // mesh face either was inside the cavity (destroyed: count 2) or on its boundary, where
    // only the new apex v can encroach it; a triangle that was not a mesh face is queued.
    const bool v_in_volume = store.vertex(v).owner.dim == FeatureDim::volume;
    for (const auto& f : *facets) {
      if (f.count != 2 && v_in_volume && !in_circumball(store, f.v, pv))
        continue;  // on the boundary, not encroached by v, v on no face: unchanged
      scratch_.clear();
      fm.find_triangles(store, f.v[2], f.v[1], f.v[0], scratch_);
      for (const FaceTriangleRef& t : scratch_) {
        if (queued_.count(key(t))) continue;
        if (f.count == 2)
          push(store, t, false, /*destroyed=*/true);
        else if (in_circumball(store, f.v, pv) || fm.on_face(store, v, t.face))
          push(store, t, false);
      }
    }
    return;
  }
  const auto& nbs = insertion.new_neighbors;
  for (Index u : nbs) {
    scratch_.clear();
    fm.triangles_at(store, u, scratch_);
    for (const FaceTriangleRef& t : scratch_) {
      if (queued_.count(key(t))) continue;
      const std::array<Index, 3> k = fm.corners(t);
      if (std::find(k.begin(), k.end(), v) != k.end()) continue;
      const bool all_nb = std::binary_search(nbs.begin(), nbs.end(), k[0]) &&
                          std::binary_search(nbs.begin(), nbs.end(), k[1]) &&
                          std::binary_search(nbs.begin(), nbs.end(), k[2]);
      if (all_nb || in_circumball(store, k, pv) || fm.on_face(store, v, t.face)) push(store, t, false);
    }
  }
}

void QualityFaceLevel::report(StageReport& report) const {
  report.add_counter("face splits forced by proposals", forced_splits_);
  report.add_counter("tet circumcenters outside the box", outside_box_);
  report.add_counter("tet circumcenters at unresolved face triangles", at_unresolved_);
  report.add_counter("face triangle stale pops", stale_);
}

// --- TetLevel ------------------------------------------------------------------------

TetLevel::TetLevel(const QualityOptions& options, std::shared_ptr<detail::Stage3Shared> shared)
    : options_(options), shared_(or_new(std::move(shared))),
      sliver_radians_(options.sliver_angle * std::numbers::pi / 180) {}

void TetLevel::consider(const MeshStore& store, std::uint32_t tet) {
  const Delaunay3& d = store.delaunay();
  if (!d.is_alive(tet) || d.is_infinite(tet)) return;
  Entry e;
  for (int i = 0; i < 4; ++i) e.v[i] = d.tet_vertex(tet, i);
  // Sorted vertex order for every rounded quantity, so the values do not depend on the
  // order in which a tetrahedron stores its vertices (which may depend on its history).
  std::sort(e.v.begin(), e.v.end());
  e.ratio = tet_radius_edge_ratio(store, tet);
  if (!(e.ratio > options_.kappa)) {
    // A sliver (QualityOptions::sliver_angle): queued below every tet above kappa.
    if (!(options_.sliver_angle > 0) || budget_used_ >= options_.sliver_budget) return;
    const auto angles = dihedral_angles(store.point(e.v[0]), store.point(e.v[1]),
                                        store.point(e.v[2]), store.point(e.v[3]));
    if (!(*std::min_element(angles.begin(), angles.end()) < sliver_radians_)) return;
  }
  e.tet = tet;
  queue_.push(e.ratio, e);
  peak_queue_ = std::max<std::uint64_t>(peak_queue_, queue_.size());
}

bool TetLevel::alive(const MeshStore& store, const Entry& e) const {
  const Delaunay3& d = store.delaunay();
  if (!d.is_alive(e.tet) || d.is_infinite(e.tet)) return false;
  std::array<Index, 4> v;
  for (int i = 0; i < 4; ++i) v[i] = d.tet_vertex(e.tet, i);
  std::sort(v.begin(), v.end());
  return v == e.v;  // a destroyed tetrahedron never comes back (its killer stays inside)
}

bool TetLevel::exterior(const MeshStore& store, const Entry& e) {
  if (!locator_ || (!locator_->conforming() &&
                    store.num_vertices() > locator_vertices_ + locator_vertices_ / 2)) {
    locator_ = std::make_unique<RegionLocator>(store);
    locator_vertices_ = store.num_vertices();
  }
  // A conforming mesh whose faces enclose nothing has no domain but the box: refine it all
  // (the input was expected to enclose volume, modules/enclosure.hpp, and does not).
  if (locator_->conforming() && !locator_->regions().encloses_volume()) return false;
  // A tet older than the snapshot is in it, under the same id: its region decides, as for
  // any point strictly inside it (most queued tets; a point location each was the whole
  // cost on real/Offset2, docs/collar.md). Younger tets: their centroid is located.
  if (const std::optional<bool> x = locator_->tet_is_exterior(e.tet, e.v)) return *x;
  const Vec3 g =
      0.25 * (store.point(e.v[0]) + store.point(e.v[1]) + store.point(e.v[2]) + store.point(e.v[3]));
  return locator_->is_exterior(g, e.v[0] < locator_vertices_ ? e.v[0] : kNoIndex);
}

void TetLevel::initialize(const MeshStore& store) {
  queue_.reset(options_.kappa);
  collar_rejected_ = stale_ = degenerate_ = exterior_skipped_ = recheck_rounds_ = peak_queue_ = 0;
  sliver_splits_ = sliver_over_budget_ = budget_used_ = 0;
  rejected_.clear();
  collar_changed_ = false;
  locator_.reset();
  locator_vertices_ = 0;
  store.delaunay().for_each_finite_tet([&](Delaunay3::TetId t) { consider(store, t); });
}

std::optional<Refinement> TetLevel::next(const MeshStore& store) {
  if (queue_.empty() && collar_changed_ && !rejected_.empty()) {
    // The collar simplices changed since these were rejected: look at them again.
    for (const Entry& e : rejected_) queue_.push(e.ratio, e);
    rejected_.clear();
    collar_changed_ = false;
    ++recheck_rounds_;
  }
  while (!queue_.empty()) {
    last_ = queue_.top();
    queue_.pop();
    if (!alive(store, last_)) {
      ++stale_;
      continue;
    }
    const bool sliver = !(last_.ratio > options_.kappa);
    if (sliver && budget_used_ >= options_.sliver_budget) {
      ++sliver_over_budget_;
      continue;
    }
    if (options_.skip_exterior && exterior(store, last_)) {
      ++exterior_skipped_;
      continue;
    }
    const Vec3 c = tet_circumcenter(store, last_.tet);
    if (!c.allFinite()) {
      ++degenerate_;
      continue;
    }
    Refinement r;
    r.points.push_back(PointRequest::in_volume(c, VertexKind::steiner, last_.v[0]));
    return r;
  }
  return std::nullopt;
}

bool TetLevel::in_collar_circumball(const MeshStore& store, std::span<const Index> near,
                                    const Vec3& p, std::span<const Index> skip) {
  const CollarRecords& collar = store.collar();
  const FaceMeshes& fm = store.face_meshes();
  thread_local std::vector<FaceTriangleRef> tris;
  thread_local std::vector<Subsegment> subs;
  for (Index u : near) {
    if (std::find(skip.begin(), skip.end(), u) != skip.end()) continue;
    if (!collar.empty() && !collar.pieces_of_vertex(u).empty()) {
      tris.clear();
      fm.triangles_at(store, u, tris);
      for (const FaceTriangleRef& t : tris) {
        const std::array<Index, 3> k = fm.corners(t);
        if (collar.collar_triangle_piece(store, k[0], k[1], k[2]) != kNoIndex && in_circumball(store, k, p))
          return true;
      }
    }
    subs.clear();
    store.subsegments_at(u, subs);
    for (const Subsegment& s : subs)
      if (is_protected_subsegment(store, s) &&
          in_diametral_sphere(pt(store, s.a), pt(store, s.b), p.data()) == Sign::positive)
        return true;
  }
  return false;
}

Conflict TetLevel::screen(const MeshStore& store, const Refinement& r) {
  const PointRequest& p = r.points.front();
  const auto collared = store.collar().collared_vertices();
  if (store.collar().empty() && std::find(collared.begin(), collared.end(), 1) == collared.end())
    return Conflict::none;
  // The split tet's own vertices first: its circumcenter lies strictly inside its
  // circumsphere (tet_circumcenter), so the tet is in the point's conflict region and its
  // vertices are among the prospective neighbours. A collar ball found at them is one the
  // full test finds too, and a rejected proposal (most near the collar) needs no conflict
  // region.
  if (in_collar_circumball(store, last_.v, p.point) ||
      in_collar_circumball(store, shared_->prospective(store, p.point, p.hint), p.point, last_.v)) {
    ++collar_rejected_;
    rejected_.push_back(last_);
    return Conflict::drop;
  }
  return Conflict::none;
}

void TetLevel::defer() { queue_.push(last_.ratio, last_); }

void TetLevel::inserted(const MeshStore& store, const Insertion& insertion) {
  if (options_.sliver_angle > 0) ++budget_used_;
  if (store.vertex(insertion.vertex).kind == VertexKind::collar) collar_changed_ = true;
  store.delaunay().incident_tets(insertion.vertex, tets_);
  for (std::uint32_t t : tets_) consider(store, t);
}

void TetLevel::report(StageReport& report) const {
  report.add_counter("rejected: in a collar simplex circumball", collar_rejected_);
  report.add_counter("tets without a usable split point", degenerate_);
  report.add_counter("tet stale pops", stale_);
  report.add_counter("tet queue peak", peak_queue_);
  report.add_counter("exterior tets skipped", exterior_skipped_);
  report.add_counter("recheck rounds of rejected tets", recheck_rounds_);
  if (options_.sliver_angle > 0) {
    report.add_counter("sliver splits", sliver_splits_);
    report.add_counter("insertions counted against the sliver budget", budget_used_);
    report.add_counter("slivers left over the budget", sliver_over_budget_);
  }
}

}  // namespace sharpmesh
