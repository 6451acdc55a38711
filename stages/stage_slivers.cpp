#include "sharpmesh/stages/stage_slivers.hpp"

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/refinement_stage.hpp"
#include "sharpmesh/stages/stage3_quality.hpp"

#include "sharpmesh/kernels/constructions.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>
#include <optional>
#include <string>
#include <vector>

namespace sharpmesh {

namespace {

// Before any split: volume Steiner vertices of slivers are moved off them where that is
// safe (SliverOptions::move; stages/stage_slivers.hpp says what is checked).
class SliverMover {
 public:
  SliverMover(MeshStore& store, double kappa, double angle_degrees)
      : store_(store), dt_(store.delaunay()), kappa_(kappa),
        floor_cos_(std::cos(angle_degrees * (std::numbers::pi / 180))) {}

  void run(const RunContext& context) {
    const std::size_t n = store_.num_vertices();
    for (Index v = 0; v < n; ++v) {
      if ((v & 255) == 0) context.progress(store_, n - v);
      if (store_.is_removed(v)) continue;
      const VertexRecord& r = store_.vertex(v);
      if (r.owner.dim != FeatureDim::volume || r.kind != VertexKind::steiner) continue;
      try_vertex(v);
    }
  }
  std::uint64_t tried = 0, moved = 0;

 private:
  double flatness(const Index* q) const {
    return smallest_dihedral_cosine(store_.point(q[0]), store_.point(q[1]), store_.point(q[2]),
                                    store_.point(q[3]));
  }
  bool within_kappa(const Index* q) const {
    return radius_edge_ratio(store_.point(q[0]), store_.point(q[1]), store_.point(q[2]),
                             store_.point(q[3])) <= kappa_;
  }
  // The flattest finite tet at v and its flatness.
  double star(Index v, std::array<Index, 4>* worst) {
    dt_.incident_tets(v, tets_);
    double w = -1;
    for (const Delaunay3::TetId t : tets_) {
      const std::array<Index, 4> q{dt_.tet_vertex(t, 0), dt_.tet_vertex(t, 1),
                                   dt_.tet_vertex(t, 2), dt_.tet_vertex(t, 3)};
      const double f = flatness(q.data());
      if (f > w) {
        w = f;
        if (worst) *worst = q;
      }
    }
    return w;
  }
  bool tet_exists(const std::array<Delaunay3::VertexId, 4>& q) const {
    const Delaunay3::TetId t = dt_.find_facet(q[0], q[1], q[2]);
    if (t == Delaunay3::kNoTet) return false;
    if (dt_.tet_index(t, q[3]) >= 0) return true;
    for (int i = 0; i < 4; ++i) {
      const Delaunay3::TetId u = dt_.tet_neighbor(t, i);
      if (dt_.tet_index(u, q[0]) >= 0 && dt_.tet_index(u, q[1]) >= 0 &&
          dt_.tet_index(u, q[2]) >= 0 && dt_.tet_index(u, q[3]) >= 0)
        return true;
    }
    return false;
  }
  // Every subsegment and face triangle at the vertices `near` is still in the 3D mesh.
  bool conforms_at(std::span<const Index> near) {
    const FaceMeshes& fm = store_.face_meshes();
    for (const Index u : near) {
      subs_.clear();
      store_.subsegments_at(u, subs_);
      for (const Subsegment& s : subs_)
        if (dt_.find_edge(s.a, s.b) == Delaunay3::kNoTet) return false;
      tris_.clear();
      fm.triangles_at(store_, u, tris_);
      for (const FaceTriangleRef& t : tris_) {
        const std::array<Index, 3> k = fm.corners(t);
        if (dt_.find_facet(k[0], k[1], k[2]) == Delaunay3::kNoTet) return false;
      }
    }
    return true;
  }
  // After moving v: the tets that changed (v's star and the surviving tets of the removal's
  // fill) are within kappa and less flat than `before`, the point is in no collar simplex's
  // circumball, and every subsegment and face triangle at v's new neighbours is a mesh
  // simplex.
  bool acceptable(Index v, double before) {
    dt_.neighbors(v, near_);
    if (!conforms_at(near_)) return false;
    if (TetLevel::in_collar_circumball(store_, near_, store_.point(v))) return false;
    dt_.incident_tets(v, tets_);
    for (const Delaunay3::TetId t : tets_) {
      const Index q[4] = {dt_.tet_vertex(t, 0), dt_.tet_vertex(t, 1), dt_.tet_vertex(t, 2),
                          dt_.tet_vertex(t, 3)};
      if (!within_kappa(q) || !(flatness(q) < before)) return false;
    }
    for (const auto& q : fill_) {
      if (!tet_exists(q)) continue;
      const Index w[4] = {q[0], q[1], q[2], q[3]};
      if (!within_kappa(w) || !(flatness(w) < before)) return false;
    }
    return true;
  }
  void try_vertex(Index v) {
    std::array<Index, 4> worst{};
    const double before = star(v, &worst);
    if (!(before > floor_cos_)) return;  // no sliver at v
    ++tried;
    const Vec3 old = store_.point(v);
    // The face of the flattest tet opposite v, its normal towards v, its shortest edge.
    std::array<Vec3, 3> f;
    int k = 0;
    for (const Index u : worst)
      if (u != v) f[k++] = store_.point(u);
    Vec3 nrm = (f[1] - f[0]).cross(f[2] - f[0]);
    if (!(nrm.norm() > 0)) return;
    nrm.normalize();
    if ((old - f[0]).dot(nrm) < 0) nrm = -nrm;
    double shortest = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        shortest = std::min(shortest, (store_.point(worst[a]) - store_.point(worst[b])).norm());
    if (!dt_.removal_fill(v, fill_)) return;
    for (const double step : {0.25, 0.1, 0.04}) {
      const Vec3 p = old + step * shortest * nrm;
      // Inside v's star: the move crosses no face triangle (none is inside the star).
      const Delaunay3::Location loc = dt_.locate(p, v);
      if (loc.type != Delaunay3::LocateType::in_tet || dt_.tet_index(loc.tet, v) < 0) continue;
      store_.move_volume_vertex(v, p);
      if (acceptable(v, before)) {
        ++moved;
        return;
      }
      store_.move_volume_vertex(v, old);
    }
  }

  MeshStore& store_;
  const Delaunay3& dt_;
  double kappa_, floor_cos_;
  std::vector<Delaunay3::TetId> tets_;
  std::vector<Index> near_;
  std::vector<Subsegment> subs_;
  std::vector<FaceTriangleRef> tris_;
  std::vector<std::array<Delaunay3::VertexId, 4>> fill_;
};

class SliverStage : public Stage {
 public:
  SliverStage(const QualityOptions& quality, const SliverOptions& slivers)
      : quality_(quality), slivers_(slivers) {}
  std::string_view name() const override { return "slivers"; }

  StageReport run(MeshStore& store, const RunContext& context) override {
    std::uint64_t tried = 0, moved = 0;
    if (slivers_.move) {
      SliverMover mover(store, quality_.kappa, slivers_.min_dihedral);
      mover.run(context);
      tried = mover.tried;
      moved = mover.moved;
    }
    QualityOptions q = quality_;
    q.sliver_angle = slivers_.min_dihedral;
    q.sliver_budget = static_cast<std::size_t>(
        std::floor(slivers_.budget * static_cast<double>(store.num_alive_vertices()))) + 64;
    stage_.emplace("slivers", make_stage3_levels(q));
    StageReport report = stage_->run(store, context);
    report.add_counter("sliver budget", q.sliver_budget);
    report.add_counter("sliver vertices weighed for a move", tried);
    report.add_counter("sliver vertices moved", moved);
    return report;
  }
  StageReport partial_report() const override {
    return stage_ ? stage_->partial_report() : StageReport{};
  }

 private:
  QualityOptions quality_;
  SliverOptions slivers_;
  std::optional<RefinementStage> stage_;
};

}  // namespace

std::unique_ptr<Stage> make_sliver_stage(const QualityOptions& quality, const SliverOptions& slivers) {
  MeshOptions check;
  check.quality = quality;
  check.slivers = slivers;
  validate(check);
  return std::make_unique<SliverStage>(quality, slivers);
}

}  // namespace sharpmesh
