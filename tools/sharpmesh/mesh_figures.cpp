#include "tools/sharpmesh/mesh_figures.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/modules/log.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>

namespace sharpmesh::cli {

Index default_figure_face(const Plc& plc) {
  Index best = kNoIndex;
  double best_angle = 0;
  const auto& per_face = plc.angles().per_face;
  for (Index f = 0; f < plc.num_faces(); ++f) {
    if (plc.face(f).box) continue;
    const double a = f < per_face.size() ? per_face[f] : 180.0;
    if (best == kNoIndex || a < best_angle) {
      best = f;
      best_angle = a;
    }
  }
  return best;
}

FaceDrawing face_drawing(const MeshStore& store, Index face, const std::string& title) {
  FaceDrawing d;
  d.title = title;
  if (!store.face_meshes().built() || face >= store.face_meshes().size()) return d;
  const FaceTriangulation& fm = store.face_meshes().mesh(face);
  const std::size_t n = fm.num_vertices();
  d.points.reserve(n);
  d.point_kinds.reserve(n);
  for (FaceTriangulation::VertexId v = 0; v < n; ++v) {
    const Vec2 q = fm.point(v);
    d.points.push_back({q.x(), q.y()});
    const Index g = static_cast<Index>(fm.global_id(v));
    FigurePointKind kind = FigurePointKind::none;
    if (g < store.num_vertices()) {
      const VertexRecord& r = store.vertex(g);
      if (r.owner.dim == FeatureDim::vertex)
        kind = FigurePointKind::input;
      else if (r.kind == VertexKind::collar)
        kind = FigurePointKind::collar;
      else
        kind = FigurePointKind::steiner;
    }
    d.point_kinds.push_back(kind);
  }
  const CollarRecords& collar = store.collar();
  fm.for_each_triangle([&](FaceTriangulation::TriangleId t) {
    FaceDrawing::Triangle tri;
    std::array<Index, 3> g{};
    for (int i = 0; i < 3; ++i) {
      tri.v[i] = fm.vertex(t, i);
      g[i] = static_cast<Index>(fm.global_id(tri.v[i]));
    }
    tri.outside = !fm.is_inside(t);
    tri.collar = !tri.outside && !collar.empty() &&
                 collar.collar_triangle_piece(store, g[0], g[1], g[2]) != kNoIndex;
    d.triangles.push_back(tri);
  });
  // Bold: the constraints that are subsegments (collar segments are constraints too).
  fm.for_each_constraint([&](FaceTriangulation::VertexId a, FaceTriangulation::VertexId b,
                             const FaceTriangulation::ConstraintInfo& info) {
    if (info.tag >= store.plc().num_segments()) return;
    const Index ga = static_cast<Index>(fm.global_id(a)), gb = static_cast<Index>(fm.global_id(b));
    if (store.is_subsegment({info.tag, ga, gb}) || store.is_subsegment({info.tag, gb, ga}))
      d.bold_edges.push_back({a, b});
  });
  std::sort(d.bold_edges.begin(), d.bold_edges.end());
  return d;
}

void MeshFigures::record(const MeshStore& store, const StageReport& report) {
  for (Index f : faces_) series_[f].push_back(face_drawing(store, f, report.stage));
}

namespace {

std::string path_in(const std::string& dir, const std::string& name) {
  return (std::filesystem::path(dir) / name).string();
}

}  // namespace

std::vector<std::string> MeshFigures::write(const TetMesh& mesh,
                                            std::span<const StageReport> reports,
                                            double kappa) const {
  std::vector<std::string> files;
  for (Index f : faces_) {
    const auto it = series_.find(f);
    if (it == series_.end() || it->second.empty()) continue;
    std::vector<FaceDrawing> drawings;
    for (const FaceDrawing& d : it->second)
      if (!d.points.empty()) drawings.push_back(d);
    if (drawings.empty()) continue;
    const std::string path = path_in(dir_, "face" + std::to_string(f) + ".svg");
    write_face_series_svg(drawings, path, 4);
    files.push_back(path);
  }

  // Radius-edge ratio: bins of 0.25 up to max(4, 2 kappa); larger ratios (flat tets
  // included) go into the last bin, whose label says so.
  const double top = std::max(4.0, std::ceil(2 * kappa));
  HistogramBins ratio;
  for (double e = 0; e <= top + 1e-9; e += 0.25) ratio.edges.push_back(e);
  ratio.counts.assign(ratio.edges.size() - 1, 0);
  HistogramBins dihedral;
  for (int i = 0; i <= 36; ++i) dihedral.edges.push_back(5.0 * i);
  dihedral.counts.assign(36, 0);
  std::size_t above_top = 0;
  for (const auto& t : mesh.tets) {
    const Vec3& a = mesh.points[t[0]];
    const Vec3& b = mesh.points[t[1]];
    const Vec3& c = mesh.points[t[2]];
    const Vec3& d = mesh.points[t[3]];
    const double r = radius_edge_ratio(a, b, c, d);
    std::size_t bin = ratio.counts.size() - 1;
    if (std::isfinite(r) && r < top)
      bin = std::min(bin, static_cast<std::size_t>(r / 0.25));
    else
      ++above_top;
    ++ratio.counts[bin];
    for (double angle : dihedral_angles(a, b, c, d)) {
      const double deg = angle * 180.0 / std::numbers::pi;
      const int k = std::isfinite(deg) ? std::clamp(static_cast<int>(deg / 5.0), 0, 35) : 0;
      ++dihedral.counts[static_cast<std::size_t>(k)];
    }
  }
  HistogramOptions ho;
  ho.log_counts = true;
  ho.marker = kappa;
  std::ostringstream label;
  label << "κ = " << kappa;
  ho.marker_label = label.str();
  std::ostringstream title;
  title << "Radius-edge ratio of " << mesh.tets.size() << " tets";
  if (above_top) title << " (" << above_top << " at " << top << " or more, in the last bin)";
  const std::string ratio_path = path_in(dir_, "radius_edge.svg");
  write_histogram_svg(title.str(), ratio, "radius-edge ratio", ratio_path, ho);
  files.push_back(ratio_path);
  HistogramOptions dho;
  dho.log_counts = true;
  const std::string dihedral_path = path_in(dir_, "dihedral.svg");
  write_histogram_svg("Dihedral angles of " + std::to_string(mesh.tets.size()) + " tets", dihedral,
                      "dihedral angle (degrees)", dihedral_path, dho);
  files.push_back(dihedral_path);

  std::vector<std::string> names;
  std::vector<std::uint64_t> counts;
  for (const StageReport& r : reports) {
    if (!r.completed) continue;
    names.push_back(r.stage);
    counts.push_back(r.vertices);
  }
  if (!names.empty()) {
    StageChartOptions co;
    co.log_scale = counts.back() > 100 * std::max<std::uint64_t>(1, counts.front());
    const std::string stages_path = path_in(dir_, "stages.svg");
    write_stage_chart_svg(names, counts, stages_path, co);
    files.push_back(stages_path);
  }
  return files;
}

}  // namespace sharpmesh::cli
