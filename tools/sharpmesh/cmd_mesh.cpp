// `sharpmesh mesh INPUT [-o PREFIX] [--until STAGE] [--split-parts 2|4] [--threads N]
//  [--max-vertices N] [--box-margin M] [--format node,vtu,mesh,msh] [--stats FILE.json]
//  [--snapshots DIR]`
//
// Reads and validates the input, runs the default pipeline (stages/default_pipeline.hpp)
// up to --until, and writes PREFIX.node/.ele/.face/.edge always plus the other formats
// asked for. --stats writes a JSON report (per stage: vertices, tets, inserted, rejected,
// seconds, the stage's counters). --snapshots DIR writes DIR/stage_<name>.vtu after each
// stage. A meshing failure (e.g. the vertex limit) writes the partial mesh and the stats,
// then propagates to main(), which exits 1; bad input or usage exits 2.
#include "commands.hpp"

#include "io/atomic_file.hpp"
#include "io/read_input.hpp"
#include "io/tet_mesh.hpp"
#include "io/write_mesh.hpp"
#include "io/write_vtu.hpp"
#include "modules/errors.hpp"
#include "modules/log.hpp"
#include "modules/mesh_export.hpp"
#include "stages/default_pipeline.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace sharpmesh::cli {

namespace {

struct MeshCommandOptions {
  std::string input;
  std::string prefix;  // default: the input's file name without extension, in the cwd
  std::string until;
  int split_parts = 4;
  int threads = 0;
  std::size_t max_vertices = PipelineOptions{}.max_vertices;
  double box_margin = MeshOptions{}.box_margin;
  std::vector<std::string> formats;
  std::string stats;
  std::string snapshots;
};

// The store's mesh as the writers' TetMesh: right-handed tets, owners and kinds of the
// vertices, the subsegments that are mesh edges (marker: segment id) and the mesh
// triangles on input faces (marker: face id).
TetMesh to_tet_mesh(const MeshStore& store) {
  TetMesh m;
  const Delaunay3& dt = store.delaunay();
  const std::size_t n = store.num_vertices();
  m.points.reserve(n);
  m.point_owner_dim.reserve(n);
  m.point_owner_id.reserve(n);
  m.point_kind.reserve(n);
  for (Index v = 0; v < n; ++v) {
    m.points.push_back(store.point(v));
    const VertexRecord& r = store.vertex(v);
    m.point_owner_dim.push_back(static_cast<std::int8_t>(r.owner.dim));
    m.point_owner_id.push_back(r.owner.dim == FeatureDim::volume ? -1
                                                                 : static_cast<std::int32_t>(r.owner.id));
    m.point_kind.push_back(static_cast<TetMesh::PointKind>(r.kind));
  }
  m.tets.reserve(dt.num_finite_tets());
  dt.for_each_finite_tet([&](Delaunay3::TetId t) {
    // Delaunay3's finite tets have orient3d(a,b,c,d) > 0; TetMesh wants the opposite
    // (right-handed), so two vertices swap.
    m.tets.push_back({dt.tet_vertex(t, 0), dt.tet_vertex(t, 1), dt.tet_vertex(t, 3),
                      dt.tet_vertex(t, 2)});
  });
  for (const MeshEdgeOnSegment& e : mesh_subsegment_edges(store))
    m.edges.push_back({{e.v[0], e.v[1]}, static_cast<int>(e.segment)});
  for (const MeshTriangleOnFace& f : mesh_face_triangles(store))
    m.faces.push_back({{f.v[0], f.v[1], f.v[2]}, static_cast<int>(f.face)});
  return m;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// The input's own features (box excluded).
struct InputCounts {
  std::size_t vertices = 0, segments = 0, faces = 0;
};

InputCounts input_counts(const Plc& plc) {
  InputCounts c;
  c.vertices = plc.num_input_points();
  for (const PlcSegment& s : plc.segments()) c.segments += s.box ? 0 : 1;
  for (const PlcFace& f : plc.faces()) c.faces += f.box ? 0 : 1;
  return c;
}

std::string stats_json(const MeshCommandOptions& o, const InputCounts& in, const Pipeline& p,
                       const std::string& error) {
  std::ostringstream os;
  os.precision(9);
  os << "{\n  \"input\": " << json_string(o.input) << ",\n";
  os << "  \"plc\": {\"vertices\": " << in.vertices << ", \"segments\": " << in.segments
     << ", \"faces\": " << in.faces << "},\n";
  os << "  \"options\": {\"until\": " << json_string(o.until) << ", \"split_parts\": "
     << o.split_parts << ", \"threads\": " << o.threads << ", \"max_vertices\": "
     << o.max_vertices << ", \"box_margin\": " << o.box_margin << "},\n";
  os << "  \"stages\": [";
  bool first = true;
  for (const StageReport& r : p.reports()) {
    os << (first ? "\n" : ",\n") << "    {\"stage\": " << json_string(r.stage)
       << ", \"completed\": " << (r.completed ? "true" : "false")
       << ", \"vertices\": " << r.vertices << ", \"tets\": " << r.tets
       << ", \"inserted\": " << r.inserted << ", \"rejected\": " << r.rejected
       << ", \"seconds\": " << r.seconds;
    if (!r.completed) os << ", \"error\": " << json_string(r.error);
    os << ", \"counters\": {";
    for (std::size_t i = 0; i < r.counters.size(); ++i)
      os << (i ? ", " : "") << json_string(r.counters[i].first) << ": " << r.counters[i].second;
    os << "}}";
    first = false;
  }
  os << "\n  ],\n";
  os << "  \"vertices\": " << p.store().num_vertices() << ",\n";
  os << "  \"tets\": " << p.store().delaunay().num_finite_tets() << ",\n";
  os << "  \"completed\": " << (error.empty() ? "true" : "false");
  if (!error.empty()) os << ",\n  \"error\": " << json_string(error);
  os << "\n}\n";
  return os.str();
}

int run_mesh(const MeshCommandOptions& o, const Context& context) {
  MeshOptions options;
  options.split_parts = o.split_parts;
  options.box_margin = o.box_margin;
  options.pipeline.threads = o.threads;
  options.pipeline.max_vertices = o.max_vertices;
  validate(options);

  const PlcInput input = read_input(o.input);
  Plc plc = Plc::build(input, options.plc_options());
  print_result(context, describe(plc));
  const InputCounts counts = input_counts(plc);

  Pipeline pipeline = make_default_pipeline(std::move(plc), options, o.until);

  if (!o.snapshots.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.snapshots, ec);
    if (ec) throw OutputError(o.snapshots + ": cannot create the snapshot directory: " + ec.message());
    pipeline.add_snapshot_observer([&o, &context](const MeshStore& store, const StageReport& r) {
      const std::string path =
          (std::filesystem::path(o.snapshots) / ("stage_" + r.stage + ".vtu")).string();
      write_output(path, [&] { write_vtu(to_tet_mesh(store), path); });
      print_result(context, "wrote " + path);
    });
  }

  std::string prefix = o.prefix;
  if (prefix.empty()) prefix = std::filesystem::path(o.input).stem().string();
  std::vector<std::string> formats{"node"};
  for (const std::string& f : o.formats)
    if (f != "node") formats.push_back(f);

  auto write_outputs = [&](const std::string& error) {
    const TetMesh mesh = to_tet_mesh(pipeline.store());
    std::vector<std::string> files;
    write_output(prefix, [&] { files = write_mesh(mesh, prefix, formats); });
    for (const std::string& f : files) print_result(context, "wrote " + f);
    if (!o.stats.empty()) {
      const std::string json = stats_json(o, counts, pipeline, error);
      write_output(o.stats, [&] {
        write_file_atomically(o.stats, [&](std::ostream& os) { os << json; });
      });
      print_result(context, "wrote " + o.stats);
    }
  };

  try {
    pipeline.run();
  } catch (const MeshingError& e) {
    logger()->error("meshing failed: {}; writing the partial mesh", e.what());
    write_outputs(e.what());
    throw;
  }
  for (const StageReport& r : pipeline.reports()) {
    std::ostringstream line;
    line.precision(3);
    line << std::fixed << "stage " << r.stage << ": " << r.vertices << " vertices (+"
         << r.inserted << "), " << r.tets << " tets, " << r.seconds << " s";
    print_result(context, line.str());
  }
  write_outputs("");
  return kExitSuccess;
}

}  // namespace

void add_mesh_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<MeshCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "mesh", "Mesh a PLC with Rand & Walkington's algorithm (the steps built so far; see --until)");
  cmd->add_option("INPUT", o->input, "Input PLC (.poly .smesh .node .off .stl .obj .mesh)")
      ->required();
  cmd->add_option("-o,--output", o->prefix,
                  "Output prefix (default: the input's name without extension, in the "
                  "current directory)");
  std::vector<std::string> stages = default_stage_names();
  cmd->add_option("--until", o->until, "Last stage to run (default: the last one)")
      ->check(CLI::IsMember(stages));
  cmd->add_option("--split-parts", o->split_parts,
                  "Step 2a splits every subsegment into this many parts (4: the paper's "
                  "algorithm; 2: its Section 5 variant)")
      ->check(CLI::IsMember({2, 4}))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Worker threads (0: all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--max-vertices", o->max_vertices,
                  "Stop with exit code 1 (partial mesh written) when a stage would exceed "
                  "this many vertices (0: no limit)")
      ->capture_default_str();
  cmd->add_option("--box-margin", o->box_margin,
                  "Enclosing box margin, relative to the input's longest side")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  std::vector<std::string> formats;
  for (std::string_view f : mesh_formats()) formats.emplace_back(f);
  cmd->add_option("--format", o->formats,
                  "Output formats besides node (always written): node, vtu, mesh, msh")
      ->delimiter(',')
      ->check(CLI::IsMember(formats));
  cmd->add_option("--stats", o->stats, "Write per-stage counts and times as JSON to FILE");
  cmd->add_option("--snapshots", o->snapshots, "Write DIR/stage_<name>.vtu after each stage");
  cmd->callback([o, &context] {
    context.run = [o, &context] { return run_mesh(*o, context); };
  });
}

}  // namespace sharpmesh::cli
