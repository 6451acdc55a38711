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

double min_dihedral_degrees(const MeshStore& store, const std::array<Index, 4>& v) {
  const auto a = dihedral_angles(store.point(v[0]), store.point(v[1]), store.point(v[2]),
                                 store.point(v[3]));
  return *std::min_element(a.begin(), a.end()) * (180.0 / std::numbers::pi);
}

bool is_candidate(const MeshStore& store, Index v) {
  if (store.is_removed(v)) return false;
  const VertexRecord& r = store.vertex(v);
  return r.owner.dim == FeatureDim::volume && r.kind == VertexKind::steiner;
}

class CoarsenStage : public Stage {
 public:
  CoarsenStage(const QualityOptions& quality, const CoarsenOptions& coarsen)
      : kappa_(quality.kappa), floor_(coarsen.min_dihedral) {}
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
      double fill_min = 180;
      for (const auto& t : fill) {
        const std::array<Index, 4> q{t[0], t[1], t[2], t[3]};
        if (!(radius_edge_ratio(store.point(q[0]), store.point(q[1]), store.point(q[2]),
                                store.point(q[3])) <= kappa_)) {
          ok = false;
          ++counts_.kept_quality;
          break;
        }
        fill_min = std::min(fill_min, min_dihedral_degrees(store, q));
      }
      if (!ok) continue;
      if (fill_min < floor_) {
        dt.incident_tets(v, star);
        double star_min = 180;
        for (const Delaunay3::TetId t : star)
          star_min = std::min(star_min, min_dihedral_degrees(store, {dt.tet_vertex(t, 0),
                                                                    dt.tet_vertex(t, 1),
                                                                    dt.tet_vertex(t, 2),
                                                                    dt.tet_vertex(t, 3)}));
        if (fill_min < star_min) {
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
  double floor_;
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
