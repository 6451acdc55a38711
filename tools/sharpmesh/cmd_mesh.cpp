// `sharpmesh mesh INPUT [-o PREFIX] [--kappa K] [--until STAGE] [--split-parts 2|4]
//  [--collar everywhere|where-needed|none] [--keep-2b-mesh] [--face-witnesses off-face|disjoint]
//  [--drop-exterior] [--threads N]
//  [--max-vertices N] [--box-margin M] [--format node,vtu,mesh,msh] [--stats FILE.json]
//  [--snapshots DIR] [--figures DIR [--figure-faces LIST]] [--check]`
//
// Reads and validates the input, runs the default pipeline (stages/default_pipeline.hpp)
// up to --until, and writes PREFIX.node/.ele/.face/.edge always plus the other formats
// asked for, every tet with its region id (modules/regions.hpp; --drop-exterior leaves out
// the exterior and the holes). --stats writes a JSON report (per stage: vertices, tets,
// inserted, rejected, seconds, the stage's counters; regions; conformity; the check).
// --snapshots DIR writes DIR/stage_<name>.vtu after each stage, --figures DIR the SVG
// pictures (mesh_figures.hpp). After Step 3 the mesh must conform (modules/conformity.hpp):
// if not, the mesh is written and the tool exits 1. --check validates the written result
// as `sharpmesh check` does and exits 1 when it is not valid. The outputs are checked
// before meshing (tools/sharpmesh/outputs.hpp): none may be an input file, each must be
// creatable. The vertex limit writes the partial mesh and the stats and exits 1; any
// other meshing failure writes nothing (exit 1, or 2 for a PrecisionError: features closer
// than double precision can separate); bad input or usage exits 2 (docs/tool.md, "Bad
// input and faults").
#include "commands.hpp"

#include "sharpmesh/io/atomic_file.hpp"
#include "sharpmesh/io/mesh_check.hpp"
#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/io/read_tetgen_mesh.hpp"
#include "sharpmesh/io/tet_mesh.hpp"
#include "sharpmesh/io/to_tet_mesh.hpp"
#include "sharpmesh/io/write_mesh.hpp"
#include "sharpmesh/io/write_vtu.hpp"
#include "sharpmesh/modules/conformity.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/mesh_export.hpp"
#include "sharpmesh/modules/quality_report.hpp"
#include "sharpmesh/modules/regions.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"
#include "sharpmesh/stages/mesher.hpp"
#include "tools/sharpmesh/mesh_figures.hpp"
#include "tools/sharpmesh/outputs.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <algorithm>
#include <vector>

namespace sharpmesh::cli {

namespace {

struct MeshCommandOptions {
  std::string input;
  std::string prefix;  // default: the input's file name without extension, in the cwd
  std::string until;
  int split_parts = MeshOptions{}.split_parts;
  int threads = 0;
  std::size_t max_vertices = PipelineOptions{}.max_vertices;
  std::optional<double> box_margin;  // default: MeshOptions' (box and domain)
  double kappa = QualityOptions{}.kappa;
  std::string collar = "where-needed";
  bool keep_2b_mesh = false;
  std::string face_witnesses = "off-face";
  bool drop_exterior = false;
  bool keep_box = false;
  std::string strategy = "lean";
  double direct_angle = LeanOptions{}.direct_angle;
  bool no_coarsen = false;
  bool no_slivers = false;
  bool no_sliver_moves = false;
  bool collar_after_1b = LeanOptions{}.collar_after_1b;
  double sliver_angle = SliverOptions{}.min_dihedral;
  bool check = false;
  std::vector<std::string> formats;
  std::string stats;
  std::string snapshots;
  std::string figures;
  std::vector<long long> figure_faces;
};

CollarPolicy collar_policy(const std::string& name) {
  if (name == "everywhere") return CollarPolicy::everywhere;
  if (name == "none") return CollarPolicy::none;
  return CollarPolicy::where_needed;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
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

// What the run found besides the stage reports, for --stats.
struct RunSummary {
  const Regions* regions = nullptr;
  bool dropped = false;  // --drop-exterior applied to the outputs
  std::size_t written_vertices = 0, written_tets = 0;
  std::optional<ConformityReport> conformity;  // after the last stage that ran
  std::string conformity_after;                // its name
  std::string check_json;                      // --check: io's report (empty: not run)
  std::optional<QualityReport> quality;        // after Step 3: Theorem 4
};

const char* json_bool(bool b) { return b ? "true" : "false"; }

std::string stats_json(const MeshCommandOptions& o, const InputCounts& in, const Mesher& m,
                       const RunSummary& sum, const std::string& error) {
  const Pipeline& p = m.pipeline();
  const MeshPlan& plan = m.plan();
  std::ostringstream os;
  os.precision(9);
  os << "{\n  \"input\": " << json_string(o.input) << ",\n";
  os << "  \"plc\": {\"vertices\": " << in.vertices << ", \"segments\": " << in.segments
     << ", \"faces\": " << in.faces << "},\n";
  os << "  \"options\": {\"until\": " << json_string(o.until)
     << ", \"split_parts\": " << o.split_parts << ", \"threads\": " << o.threads
     << ", \"max_vertices\": " << o.max_vertices << ", \"box_margin\": " << plan.box_margin
     << ", \"kappa\": " << o.kappa << ", \"collar\": " << json_string(o.collar)
     << ", \"keep_2b_mesh\": " << json_bool(o.keep_2b_mesh)
     << ", \"face_witnesses\": " << json_string(o.face_witnesses)
     << ", \"drop_exterior\": " << json_bool(o.drop_exterior)
     << ", \"keep_box\": " << json_bool(o.keep_box) << ", \"strategy\": " << json_string(o.strategy)
     << ", \"coarsen\": " << json_bool(!o.no_coarsen)
     << ", \"slivers\": " << json_bool(!o.no_slivers)
     << ", \"sliver_moves\": " << json_bool(!o.no_sliver_moves) << ", \"sliver_angle\": " << o.sliver_angle
     << ", \"collar_after_1b\": " << json_bool(o.collar_after_1b)
     << "},\n";
  os << "  \"plan\": {\"domain\": " << json_string(plan.domain_only ? "enclosed" : "box")
     << ", \"strategy\": " << json_string(m.strategy())
     << ", \"feature_gap\": " << plan.feature_gap
     << ", \"fallback\": " << (m.fallback_reason().empty() ? std::string("null") : json_string(m.fallback_reason()))
     << ", \"abandoned_stages\": [";
  for (std::size_t i = 0; i < m.abandoned().size(); ++i) {
    const StageReport& r = m.abandoned()[i];
    os << (i ? ", " : "") << "{\"stage\": " << json_string(r.stage) << ", \"completed\": "
       << json_bool(r.completed) << ", \"vertices\": " << r.vertices << ", \"seconds\": " << r.seconds
       << "}";
  }
  os << "]},\n";
  os << "  \"stages\": [";
  bool first = true;
  for (const StageReport& r : p.reports()) {
    os << (first ? "\n" : ",\n") << "    {\"stage\": " << json_string(r.stage)
       << ", \"completed\": " << (r.completed ? "true" : "false")
       << ", \"vertices\": " << r.vertices << ", \"tets\": " << r.tets
       << ", \"inserted\": " << r.inserted << ", \"rejected\": " << r.rejected
       << ", \"seconds\": " << r.seconds << ", \"peak_rss_bytes\": " << r.peak_rss_bytes;
    if (!r.completed) os << ", \"error\": " << json_string(r.error);
    os << ", \"counters\": {";
    for (std::size_t i = 0; i < r.counters.size(); ++i)
      os << (i ? ", " : "") << json_string(r.counters[i].first) << ": " << r.counters[i].second;
    os << "}}";
    first = false;
  }
  os << "\n  ],\n";
  os << "  \"vertices\": " << p.store().num_alive_vertices() << ",\n";
  os << "  \"tets\": " << p.store().delaunay().num_finite_tets() << ",\n";
  os << "  \"written\": {\"vertices\": " << sum.written_vertices
     << ", \"tets\": " << sum.written_tets << ", \"exterior_dropped\": " << json_bool(sum.dropped)
     << "},\n";
  if (sum.regions) {
    const Regions& r = *sum.regions;
    std::size_t exterior = 0, holes = 0;
    for (const RegionInfo& info : r.regions()) {
      exterior += info.exterior;
      holes += info.hole;
    }
    os << "  \"regions\": {\"count\": " << r.num_regions() << ", \"exterior\": " << exterior
       << ", \"holes\": " << holes << ", \"encloses_volume\": " << json_bool(r.encloses_volume())
       << ", \"dropped_tets\": " << r.num_dropped_tets() << ", \"list\": [";
    for (std::size_t i = 0; i < r.num_regions(); ++i) {
      const RegionInfo& info = r.regions()[i];
      os << (i ? ", " : "") << "{\"attribute\": " << info.attribute
         << ", \"tets\": " << info.num_tets << ", \"exterior\": " << json_bool(info.exterior)
         << ", \"hole\": " << json_bool(info.hole) << "}";
    }
    os << "]},\n";
  }
  if (sum.conformity) {
    const ConformityReport& c = *sum.conformity;
    os << "  \"conformity\": {\"after\": " << json_string(sum.conformity_after)
       << ", \"conforms\": " << json_bool(c.conforms())
       << ", \"subsegments\": " << c.num_subsegments
       << ", \"missing_subsegments\": " << c.missing_subsegments << ", \"faces\": " << c.num_faces
       << ", \"uncovered_faces\": " << c.uncovered_faces
       << ", \"face_triangles\": " << c.num_face_triangles
       << ", \"flat_tets_on_faces\": " << c.flat_tets_on_faces
       << ", \"max_area_deviation\": " << c.max_area_deviation
       << ", \"mesh_valid\": " << (c.mesh_checked ? json_bool(c.mesh_valid) : "null") << "},\n";
  }
  // Theorem 4 over every tet of the box, or with --drop-exterior over the tets written.
  if (sum.quality) os << "  \"theorem4\": " << sum.quality->to_json() << ",\n";
  if (!sum.check_json.empty()) os << "  \"check\": " << sum.check_json << ",\n";
  os << "  \"completed\": " << (error.empty() ? "true" : "false");
  if (!error.empty()) os << ",\n  \"error\": " << json_string(error);
  os << "\n}\n";
  return os.str();
}

int run_mesh(const MeshCommandOptions& o, const Context& context) {
  MeshOptions options;
  options.split_parts = o.split_parts;
  if (o.box_margin) options.box_margin = options.domain_box_margin = *o.box_margin;
  options.pipeline.threads = o.threads;
  options.pipeline.max_vertices = o.max_vertices;
  options.quality.kappa = o.kappa;
  options.collar.policy = collar_policy(o.collar);
  options.collar.rebuild = !o.keep_2b_mesh;
  options.face_witnesses_disjoint = o.face_witnesses == "disjoint";
  options.domain = o.drop_exterior ? Domain::enclosed : o.keep_box ? Domain::box : Domain::automatic;
  options.strategy = o.strategy == "paper" ? Strategy::paper : Strategy::lean;
  options.lean.direct_angle = o.direct_angle;
  options.coarsen.enabled = !o.no_coarsen;
  options.slivers.enabled = !o.no_slivers;
  options.slivers.move = !o.no_sliver_moves;
  options.lean.collar_after_1b = o.collar_after_1b;
  options.slivers.min_dihedral = o.sliver_angle;
  validate(options);

  const PlcInput input = read_input(o.input);
  // The domain and the strategy are decided from the input before any meshing
  // (stages/mesher.hpp); the box margin depends on the domain, so the Plc is built again
  // when the first one's margin is not the plan's.
  Plc plc = Plc::build(input, options.plc_options());
  const MeshPlan plan = plan_mesh(plc, options, o.until);
  if (plan.box_margin != options.plc_options().box_margin)
    plc = Plc::build(input, options.plc_options(plan.domain_only));
  print_result(context, describe(plc));
  print_result(context, plan.domain_reason);
  print_result(context, plan.strategy_reason);
  const InputCounts counts = input_counts(plc);

  // The outputs, checked before any work (tools/sharpmesh/outputs.hpp): none may be an
  // input file, and each must be creatable. The default prefix is the input's name; when
  // that would write over an input (p.node meshed to p.node, q.mesh with --format mesh),
  // it is TetGen's next name instead (p.1).
  std::vector<std::string> formats{"node"};
  for (const std::string& f : o.formats)
    if (f != "node") formats.push_back(f);
  const std::vector<std::string> inputs =
      input.files.empty() ? std::vector<std::string>{o.input} : input.files;
  std::string prefix = o.prefix;
  if (prefix.empty()) {
    prefix = std::filesystem::path(o.input).stem().string();
    while (!overwritten_input(mesh_files(prefix, formats), inputs).first.empty())
      prefix = next_tetgen_prefix(prefix);
  }
  std::vector<std::string> outputs = mesh_files(prefix, formats);
  if (!o.stats.empty()) outputs.push_back(o.stats);
  if (const auto [out, in] = overwritten_input(outputs, inputs); !out.empty())
    throw OutputError(out + " would write over the input file " + in + "; choose another " +
                      (out == o.stats ? "--stats FILE" : "-o PREFIX") + " (nothing written)");
  check_can_write(outputs);

  std::optional<MeshFigures> figures;
  std::vector<Index> figure_faces;
  if (!o.figures.empty()) {
    if (o.figure_faces.empty()) {
      const Index f = default_figure_face(plc);
      if (f != kNoIndex) figure_faces.push_back(f);
    }
    for (const long long f : o.figure_faces) {
      if (f < 0 || f >= static_cast<long long>(plc.num_faces()))
        throw InputError(o.input + ": --figure-faces: there is no face " + std::to_string(f) +
                         " (face ids 0-" + std::to_string(plc.num_faces() - 1) +
                         ", the box's last, as in the .face markers)");
      figure_faces.push_back(static_cast<Index>(f));
    }
    std::error_code ec;
    std::filesystem::create_directories(o.figures, ec);
    if (ec) throw OutputError(o.figures + ": cannot create the figure directory: " + ec.message());
    check_can_write({(std::filesystem::path(o.figures) / "stages.svg").string()});
  }
  if (!o.snapshots.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.snapshots, ec);
    if (ec)
      throw OutputError(o.snapshots + ": cannot create the snapshot directory: " + ec.message());
    check_can_write({(std::filesystem::path(o.snapshots) / "stage_0.vtu").string()});
  }

  Mesher mesher(std::move(plc), plan, options, o.until);
  // Observers on every pipeline the Mesher runs (a direct attempt given up, then the
  // paper's steps: the figures start again with the second).
  mesher.set_preparer([&](Pipeline& pipeline) {
    if (!o.snapshots.empty())
      pipeline.add_snapshot_observer([&o, &context](const MeshStore& store, const StageReport& r) {
        const std::string path =
            (std::filesystem::path(o.snapshots) / ("stage_" + r.stage + ".vtu")).string();
        write_output(path, [&] { write_vtu(to_tet_mesh(store), path); });
        print_result(context, "wrote " + path);
      });
    if (!o.figures.empty()) {
      figures.emplace(o.figures, figure_faces);
      pipeline.add_snapshot_observer(
          [&figures](const MeshStore& store, const StageReport& r) { figures->record(store, r); });
    }
  });

  // Writes the outputs of the mesh as it is (`error`: the meshing failure, empty after a
  // complete run) and returns the exit code; throws MeshingError when the mesh after
  // Step 3 does not conform (after writing it).
  auto write_outputs = [&](const std::string& error) -> int {
    const Pipeline& pipeline = mesher.pipeline();
    const MeshStore& store = pipeline.store();
    const std::vector<MeshTriangleOnFace> face_triangles = mesh_face_triangles(store);
    const Regions regions = compute_regions(store, face_triangles);
    // The domain where the input encloses volume (the plan); a partial mesh is written
    // whole: its regions may be merged (it need not conform).
    const bool drop = plan.domain_only && error.empty() && regions.encloses_volume();
    RunSummary sum;
    sum.regions = &regions;
    sum.dropped = drop;
    const std::span<const StageReport> reports = pipeline.reports();
    const std::string_view last = reports.empty() ? std::string_view() : reports.back().stage;
    const bool after_step3 =
        error.empty() && (last == "3" || last == "coarsen" || last == "slivers");
    if (after_step3 || !o.stats.empty()) {
      // Delaunay3::is_valid costs about as much as a stage: required after Step 3 only.
      ConformityOptions co;
      co.check_mesh_validity = after_step3;
      co.box = !plan.domain_only;  // a domain mesh leaves the box's faces unrefined
      sum.conformity = check_conformity(store, face_triangles, co);
      sum.conformity_after = reports.empty() ? std::string() : reports.back().stage;
      print_result(context, sum.conformity->summary());
    }
    if (after_step3) {
      // Rand & Walkington's Theorem 4: every tet with ratio > kappa has its circumcenter in
      // the circumball of a collar simplex.
      // With --drop-exterior, over the tets written (Step 3 refined only those).
      std::vector<char> excluded;
      if (drop) excluded = regions.dropped_tet_flags(store.delaunay());
      sum.quality = quality_report(store, o.kappa, excluded);
      const QualityReport& q = *sum.quality;
      std::ostringstream line;
      line.precision(4);
      line << "theorem 4: " << (q.theorem4_holds() ? "holds" : "FAILS") << " (" << q.bad
           << " tets above kappa " << o.kappa << ", " << q.near_collar
           << " of them near the collar; worst ratio " << q.worst_ratio << ", "
           << q.worst_ratio_not_near_collar << " away from the collar)";
      print_result(context, line.str());
      std::ostringstream angles;
      angles.precision(4);
      angles << "dihedral angles: min " << q.min_dihedral << " deg ("
             << q.min_dihedral_not_near_collar << " away from the collar); tets below 1/5/10 deg: "
             << q.small_dihedral_not_near_collar[0] << "/" << q.small_dihedral_not_near_collar[1]
             << "/" << q.small_dihedral_not_near_collar[2] << " away from the collar, "
             << q.small_dihedral_near_collar[0] << "/" << q.small_dihedral_near_collar[1] << "/"
             << q.small_dihedral_near_collar[2] << " near it";
      print_result(context, angles.str());
      if (!q.theorem4_holds())
        logger()->warn("Theorem 4 does not hold: {} tets above kappa are not near the collar",
                       q.bad - q.near_collar);
    }

    const TetMesh full = to_tet_mesh(store, regions, face_triangles);
    const TetMesh kept = drop ? drop_regions(full, regions, store.delaunay()) : TetMesh{};
    const TetMesh& mesh = drop ? kept : full;
    sum.written_vertices = mesh.points.size();
    sum.written_tets = mesh.tets.size();
    std::vector<std::string> files;
    write_output(prefix, [&] { files = write_mesh(mesh, prefix, formats); });
    for (const std::string& f : files) print_result(context, "wrote " + f);
    if (drop)
      print_result(context, "left out " + std::to_string(full.tets.size() - kept.tets.size()) +
                                " tets of the exterior and the holes");

    int code = kExitSuccess;
    if (o.check && error.empty()) {
      Plc::Options plc_options;
      plc_options.add_box = false;  // as `sharpmesh check`: the hull is checked in (a)
      const Plc checked_plc = Plc::build(input, plc_options);
      CheckOptions check;
      check.kappa = o.kappa;
      CheckReport report;
      std::string what;
      // The files just written, read back. A domain's tets do not fill the hull of their
      // vertices: (a) is then proved for a domain bounded by the input faces
      // (docs/check.md), which also tests every tet's circumsphere.
      if (drop) check.covers = CoverMode::domain;
      const TetgenMesh written = read_tetgen_mesh(prefix);
      check.id_base = written.index_base;
      report = check_mesh(checked_plc, written.mesh, check);
      what = prefix;
      std::string text = summary(report);
      if (!text.empty() && text.back() == '\n') text.pop_back();
      print_result(context, "checked " + what + " against " + o.input + "\n" + text);
      sum.check_json = to_json(report);
      if (!report.valid()) {
        logger()->error("the written mesh is not valid (sharpmesh check)");
        code = kExitFailure;
      }
    }
    if (!o.stats.empty()) {
      const std::string json = stats_json(o, counts, mesher, sum, error);
      write_output(o.stats,
                   [&] { write_file_atomically(o.stats, [&](std::ostream& os) { os << json; }); });
      print_result(context, "wrote " + o.stats);
    }
    if (figures) {
      std::vector<std::string> svgs;
      write_output(o.figures, [&] { svgs = figures->write(mesh, reports, o.kappa); });
      for (const std::string& f : svgs) print_result(context, "wrote " + f);
    }
    if (after_step3 && !sum.conformity->conforms())
      throw MeshingError(
          "the mesh after Step 3 does not conform to the input (written as it is):\n" +
          sum.conformity->summary());
    return code;
  };

  try {
    mesher.run();
  } catch (const VertexLimitError& e) {
    // The one failure that writes: the partial mesh shows where the refinement ran away.
    logger()->error("meshing stopped: {}; writing the partial mesh", e.what());
    write_outputs(e.what());
    throw MeshingError(std::string(e.what()) + " The partial mesh is written (" + prefix +
                       ".node, ...).");
  } catch (const PrecisionError& e) {
    // Features closer than double precision can separate: bad input, nothing written.
    throw InputError(o.input, 0,
                     std::string("features closer than double precision can separate: ") +
                         e.what() + " (nothing written)");
  } catch (const MeshingError& e) {
    // Any other failure leaves every existing file as it was.
    throw MeshingError(std::string(e.what()) + " (nothing written)");
  }
  if (!mesher.fallback_reason().empty())
    print_result(context, std::string("strategy: the paper's steps after all (") +
                              (mesher.plan().direct ? "Step 3 right after Step 0"
                                                    : "Steps 0, 1a, 1b, 2c, 3") +
                              " gave up: " + mesher.fallback_reason() + ")");
  for (const StageReport& r : mesher.pipeline().reports()) {
    std::ostringstream line;
    line.precision(3);
    line << std::fixed << "stage " << r.stage << ": " << r.vertices << " vertices (+" << r.inserted
         << "), " << r.tets << " tets, " << r.seconds << " s";
    print_result(context, line.str());
  }
  return write_outputs("");
}

}  // namespace

void add_mesh_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<MeshCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "mesh",
      "Mesh a PLC: a conforming Delaunay tetrahedralization of the volume it encloses (of its "
      "enclosing box where it encloses none), radius-edge ratio <= kappa away from the collar "
      "of Rand & Walkington's algorithm");
  cmd->add_option("INPUT", o->input, "Input PLC (.poly .smesh .node .off .stl .obj .mesh)")
      ->required();
  cmd->add_option("-o,--output", o->prefix,
                  "Output prefix (default: the input's name without extension, in the "
                  "current directory)");
  std::vector<std::string> stages = default_stage_names();
  cmd->add_option("--until", o->until, "Last stage to run (default: the last one)")
      ->check(CLI::IsMember(stages));
  cmd->add_option("--kappa", o->kappa,
                  "Step 3: radius-edge bound, at least 2 (the termination proof needs more "
                  "than 2; at 2 the vertex limit guards)")
      ->check(finite_number(2, HUGE_VAL, false, "a number >= 2"))
      ->capture_default_str();
  cmd->add_option("--split-parts", o->split_parts,
                  "Step 2a splits every subsegment into this many parts (2: the paper's "
                  "Section 5 variant, default; 4: its algorithm, Lemma 5)")
      ->check(CLI::IsMember({2, 4}))
      ->capture_default_str();
  cmd->add_option("--collar", o->collar,
                  "Step 2c: where to put a collar (everywhere: the paper's analysis; "
                  "where-needed: its Section 5; none)")
      ->check(CLI::IsMember({"everywhere", "where-needed", "none"}))
      ->capture_default_str();
  cmd->add_option("--face-witnesses", o->face_witnesses,
                  "Step 2b: vertices that encroach a face triangle (off-face: every vertex "
                  "off the face, the paper's rule; disjoint: only vertices on features "
                  "disjoint from the face, as the local feature size counts them)")
      ->check(CLI::IsMember({"off-face", "disjoint"}))
      ->capture_default_str();
  cmd->add_flag("--keep-2b-mesh", o->keep_2b_mesh,
                "Step 2c: keep the Step 2b mesh instead of rebuilding from the PLC and the "
                "segment vertices (the variant the paper's analysis covers)");
  CLI::Option* drop = cmd->add_flag(
      "--drop-exterior", o->drop_exterior,
      "Mesh the enclosed volume only (the default where the input encloses one), and refuse "
      "an input that encloses none before meshing");
  cmd->add_flag("--keep-box", o->keep_box,
                "Mesh and write the whole enclosing box, refined everywhere (the paper's output) "
                "instead of only the volume the input encloses")
      ->excludes(drop);
  cmd->add_option("--strategy", o->strategy,
                  "lean: Step 3 right after Step 0 where no input angle is below 45 degrees "
                  "(the paper's steps where one is, or where that refinement cascades); paper: "
                  "the paper's steps 0, 1a, 1b, 2a, 2b, 2c, 3 on every input")
      ->check(CLI::IsMember({"lean", "paper"}))
      ->capture_default_str();
  cmd->add_option("--direct-angle", o->direct_angle,
                  "lean: try Step 3 right after Step 0 when no input angle is below this many "
                  "degrees (0: on every input)")
      ->check(finite_number(0, 180, false, "an angle from 0 to 180 degrees"))
      ->capture_default_str();
  cmd->add_flag("--collar-after-1b,!--no-collar-after-1b", o->collar_after_1b,
                "lean, where the paper's steps run: first try Steps 0, 1a, 1b, 2c, 3 without 2a and "
                "2b, kept where Lemma 7 holds after 2c, the paper's steps otherwise (default on; "
                "--no-collar-after-1b: the paper's steps straight away)");
  cmd->add_flag("--no-coarsen", o->no_coarsen,
                "Leave out the coarsening stage after Step 3 (which removes Steiner vertices of "
                "the volume whose removal keeps every new tet within kappa and no flatter)");
  cmd->add_flag("--no-slivers", o->no_slivers,
                "Leave out the sliver stage after Step 3 (which splits tets with a dihedral "
                "angle below --sliver-angle away from the collar)");
  cmd->add_flag("--no-sliver-moves", o->no_sliver_moves,
                "The sliver stage splits slivers only, without first moving the Steiner "
                "vertices of the volume off them");
  cmd->add_option("--sliver-angle", o->sliver_angle,
                  "The sliver stage splits tets with a dihedral angle below this many degrees "
                  "whose circumcenter is not near the collar")
      ->check(finite_number(0, 60, true, "an angle above 0 and at most 60 degrees"))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads,
                  "Worker threads (0: all cores; at most " +
                      std::to_string(PipelineOptions::kMaxThreads) + ")")
      ->check(whole_number(PipelineOptions::kMaxThreads,
                           "0 (all cores) or a number of threads up to " +
                               std::to_string(PipelineOptions::kMaxThreads)))
      ->capture_default_str();
  cmd->add_option("--max-vertices", o->max_vertices,
                  "Stop with exit code 1 (partial mesh written) when a stage would exceed "
                  "this many vertices (0: no limit)")
      ->check(whole_number(PipelineOptions::kMaxVertexLimit,
                           "a vertex count from 0 (no limit) to " +
                               std::to_string(PipelineOptions::kMaxVertexLimit)))
      ->capture_default_str();
  cmd->add_option("--box-margin", o->box_margin,
                  "Enclosing box margin, relative to the input's longest side (default: 0.1 "
                  "when the whole box is meshed, 1 when only the enclosed volume is)")
      ->check(finite_number(0, Plc::Options::kMaxBoxMargin, true,
                            "a positive number at most 1e6"));
  std::vector<std::string> formats;
  for (std::string_view f : mesh_formats()) formats.emplace_back(f);
  cmd->add_option("--format", o->formats,
                  "Output formats besides node (always written): node, vtu, mesh, msh")
      ->delimiter(',')
      ->check(CLI::IsMember(formats));
  cmd->add_option("--stats", o->stats, "Write per-stage counts and times as JSON to FILE");
  cmd->add_option("--snapshots", o->snapshots, "Write DIR/stage_<name>.vtu after each stage");
  CLI::Option* fig = cmd->add_option(
      "--figures", o->figures,
      "Write SVG pictures to DIR: faces after every stage, radius-edge and dihedral "
      "histograms, vertices per stage");
  cmd->add_option("--figure-faces", o->figure_faces,
                  "Faces drawn by --figures, comma-separated ids as in the .face markers "
                  "(default: the input face with the smallest angle)")
      ->delimiter(',')
      ->needs(fig);
  cmd->add_flag("--check", o->check,
                "Validate the written mesh as `sharpmesh check` does; exit 1 if it is not valid");
  cmd->callback([o, &context] { context.run = [o, &context] { return run_mesh(*o, context); }; });
}

}  // namespace sharpmesh::cli
