#include "sharpmesh/stages/stage_coarsen.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/modules/mesh_store.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace sharpmesh {

namespace {

// The cosine of the tet's smallest dihedral angle (larger: flatter).
double flatness(const MeshStore& store, const Index* v) {
  return smallest_dihedral_cosine(store.point(v[0]), store.point(v[1]), store.point(v[2]),
                                  store.point(v[3]));
}

bool is_candidate(const MeshStore& store, Index v) {
  if (store.is_removed(v)) return false;
  const VertexRecord& r = store.vertex(v);
  return r.owner.dim == FeatureDim::volume && r.kind == VertexKind::steiner;
}

class CoarsenStage : public Stage {
 public:
  CoarsenStage(const QualityOptions& quality, const CoarsenOptions& coarsen)
      : kappa_(quality.kappa),
        floor_cos_(std::cos(coarsen.min_dihedral * (std::numbers::pi / 180))) {}
  std::string_view name() const override { return "coarsen"; }

  StageReport run(MeshStore& store, const RunContext& context) override {
    counts_ = {};
    const Delaunay3& dt = store.delaunay();
    const std::size_t n = store.num_vertices();
    // queued[v]: v is in `stack` (a candidate waiting to be weighed).
    std::vector<char> queued(n, 0);
    std::vector<Index> stack;  // popped from the back: decreasing ids first
    for (Index v = 0; v < n; ++v)
      if (is_candidate(store, v)) {
        stack.push_back(v);
        queued[v] = 1;
      }
    counts_.candidates = stack.size();

    std::vector<std::array<Delaunay3::VertexId, 4>> fill;
    std::vector<Delaunay3::TetId> star;
    std::vector<Index> around;
    while (!stack.empty()) {
      context.progress(store, stack.size());
      const Index v = stack.back();
      stack.pop_back();
      queued[v] = 0;
      ++counts_.weighings;
      if (!dt.removal_fill(v, fill)) continue;  // would leave < 3 dimensions
      bool ok = true;
      for (const auto& t : fill)
        if (!(radius_edge_ratio(store.point(t[0]), store.point(t[1]), store.point(t[2]),
                                store.point(t[3])) <= kappa_)) {
          ok = false;
          break;
        }
      if (!ok) {
        ++counts_.kept_quality;
        continue;
      }
      // Angles compared through their cosines: the smallest fill angle must be at least
      // min(floor, the smallest star angle).
      double fill_flat = -1;
      for (const auto& t : fill) fill_flat = std::max(fill_flat, flatness(store, t.data()));
      if (fill_flat > floor_cos_) {
        dt.incident_tets(v, star);
        double star_flat = -1;
        for (const Delaunay3::TetId t : star) {
          const Index q[4] = {dt.tet_vertex(t, 0), dt.tet_vertex(t, 1), dt.tet_vertex(t, 2),
                              dt.tet_vertex(t, 3)};
          star_flat = std::max(star_flat, flatness(store, q));
        }
        if (fill_flat > star_flat) {
          ++counts_.kept_dihedral;
          continue;
        }
      }
      store.neighbors(v, around);
      store.remove_volume_vertex(v);
      ++counts_.removed;
      for (const Index w : around)
        if (!queued[w] && is_candidate(store, w)) {
          queued[w] = 1;
          stack.push_back(w);
        }
    }
    return report();
  }
  StageReport partial_report() const override { return report(); }

 private:
  struct Counts {
    std::uint64_t candidates = 0, removed = 0, kept_quality = 0, kept_dihedral = 0,
                  weighings = 0;
  };
  StageReport report() const {
    StageReport r;
    r.add_counter("candidates", counts_.candidates);
    r.add_counter("removed", counts_.removed);
    r.add_counter("kept (quality)", counts_.kept_quality);
    r.add_counter("kept (dihedral)", counts_.kept_dihedral);
    r.add_counter("weighings", counts_.weighings);
    return r;
  }

  double kappa_;
  double floor_cos_;  // cos(CoarsenOptions::min_dihedral)
  Counts counts_;
};

}  // namespace

std::unique_ptr<Stage> make_coarsen_stage(const QualityOptions& quality,
                                          const CoarsenOptions& coarsen) {
  MeshOptions check;
  check.quality = quality;
  check.coarsen = coarsen;
  validate(check);
  return std::make_unique<CoarsenStage>(quality, coarsen);
}

}  // namespace sharpmesh
