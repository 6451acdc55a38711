#include "run.hpp"

#include "convert.hpp"
#include "log_bridge.hpp"

#include "sharpmesh/io/mesh_check.hpp"
#include "sharpmesh/io/to_tet_mesh.hpp"
#include "sharpmesh/modules/conformity.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/mesh_export.hpp"
#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/quality_report.hpp"
#include "sharpmesh/modules/regions.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"
#include "sharpmesh/stages/stage0_delaunay.hpp"
#include "sharpmesh/stages/stage1a_groom.hpp"
#include "sharpmesh/stages/stage1b_fs1.hpp"
#include "sharpmesh/stages/stage2a_split.hpp"
#include "sharpmesh/stages/stage2b_lfs.hpp"
#include "sharpmesh/stages/stage2c_collar.hpp"
#include "sharpmesh/stages/stage3_quality.hpp"
#include "sharpmesh/stages/stage_coarsen.hpp"
#include "sharpmesh/stages/stage_slivers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <string_view>

namespace py = pybind11;

namespace sharpmesh::python {
namespace {

// Progress observers are called at most this often (PipelineOptions::progress_interval):
// also how soon Ctrl-C is noticed in the refinement loops.
constexpr double kProgressInterval = 0.25;

// ---- JSON text (the report is parsed by json.loads on the Python side) -----------------

std::string jstr(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string jnum(double x) {
  if (!std::isfinite(x)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}
std::string jnum(std::uint64_t x) { return std::to_string(x); }
std::string jnum(int x) { return std::to_string(x); }
std::string jbool(bool b) { return b ? "true" : "false"; }

// {"k": v, ...} from raw JSON values, in the order added.
class JsonObject {
 public:
  JsonObject& add(std::string_view key, std::string value) {
    text_ += (text_.empty() ? "" : ", ") + jstr(key) + ": " + std::move(value);
    return *this;
  }
  std::string str() const { return "{" + text_ + "}"; }

 private:
  std::string text_;
};

std::string jarray(const std::vector<std::string>& items) {
  std::string s = "[";
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s + "]";
}

std::string report_json(const StageReport& r) {
  JsonObject o;
  o.add("stage", jstr(r.stage)).add("completed", jbool(r.completed))
      .add("vertices", jnum(std::uint64_t{r.vertices})).add("tets", jnum(std::uint64_t{r.tets}))
      .add("inserted", jnum(std::uint64_t{r.inserted})).add("rejected", jnum(std::uint64_t{r.rejected}))
      .add("seconds", jnum(r.seconds)).add("peak_rss_bytes", jnum(std::uint64_t{r.peak_rss_bytes}));
  if (!r.completed) o.add("error", jstr(r.error));
  JsonObject counters;
  for (const auto& [name, value] : r.counters) counters.add(name, jnum(value));
  o.add("counters", counters.str());
  return o.str();
}

// ---- the report, as the tool's --stats ---------------------------------------------------

struct Summary {
  const Regions* regions = nullptr;
  bool dropped = false;
  std::size_t written_vertices = 0, written_tets = 0;
  std::optional<ConformityReport> conformity;
  std::string conformity_after;
  std::optional<QualityReport> quality;
  std::string check_json;
};

std::string stats_json(const Pipeline& p, const MeshPlan& plan, const PlcInput& input,
                       const Settings& s, const RunInfo& info, const Summary& sum,
                       const std::string& error) {
  const Plc& plc = p.store().plc();
  std::uint64_t segments = 0, faces = 0;
  for (const PlcSegment& seg : plc.segments()) segments += seg.box ? 0 : 1;
  for (const PlcFace& f : plc.faces()) faces += f.box ? 0 : 1;
  const MeshOptions& o = s.options;

  JsonObject root;
  root.add("input", jstr(input.source.empty() ? "<arrays>" : input.source));
  root.add("plc", JsonObject()
                      .add("vertices", jnum(std::uint64_t{plc.num_input_points()}))
                      .add("segments", jnum(segments))
                      .add("faces", jnum(faces))
                      .str());
  root.add("options",
           JsonObject()
               .add("until", jstr(s.until))
               .add("split_parts", jnum(o.split_parts))
               .add("threads", jnum(o.pipeline.threads))
               .add("max_vertices", jnum(std::uint64_t{o.pipeline.max_vertices}))
               .add("box_margin", jnum(plan.box_margin))
               .add("kappa", jnum(o.quality.kappa))
               .add("collar", jstr(s.collar))
               .add("keep_2b_mesh", jbool(s.keep_2b_mesh))
               .add("face_witnesses", jstr(s.face_witnesses))
               .add("drop_exterior", jbool(o.domain == Domain::enclosed))
               .add("keep_box", jbool(o.domain == Domain::box))
               .add("strategy", jstr(s.strategy))
               .add("coarsen", jbool(o.coarsen.enabled))
               .add("slivers", jbool(o.slivers.enabled))
               .add("sliver_moves", jbool(o.slivers.move))
               .add("sliver_angle", jnum(o.slivers.min_dihedral))
               .add("collar_after_1b", jbool(o.lean.collar_after_1b))
               .str());
  std::vector<std::string> abandoned;
  for (const StageReport& r : info.abandoned)
    abandoned.push_back(JsonObject()
                            .add("stage", jstr(r.stage))
                            .add("completed", jbool(r.completed))
                            .add("vertices", jnum(std::uint64_t{r.vertices}))
                            .add("seconds", jnum(r.seconds))
                            .str());
  root.add("plan", JsonObject()
                       .add("domain", jstr(plan.domain_only ? "enclosed" : "box"))
                       .add("strategy", jstr(info.strategy))
                       .add("feature_gap", jnum(plan.feature_gap))
                       .add("fallback", info.fallback_reason.empty() ? "null" : jstr(info.fallback_reason))
                       .add("abandoned_stages", jarray(abandoned))
                       .str());
  std::vector<std::string> stages;
  for (const StageReport& r : p.reports()) stages.push_back(report_json(r));
  root.add("stages", jarray(stages));
  root.add("vertices", jnum(std::uint64_t{p.store().num_alive_vertices()}));
  root.add("tets", jnum(std::uint64_t{p.store().delaunay().num_finite_tets()}));
  root.add("written", JsonObject()
                          .add("vertices", jnum(std::uint64_t{sum.written_vertices}))
                          .add("tets", jnum(std::uint64_t{sum.written_tets}))
                          .add("exterior_dropped", jbool(sum.dropped))
                          .str());
  if (sum.regions) {
    const Regions& r = *sum.regions;
    std::uint64_t exterior = 0, holes = 0;
    std::vector<std::string> list;
    for (const RegionInfo& ri : r.regions()) {
      exterior += ri.exterior;
      holes += ri.hole;
      list.push_back(JsonObject()
                         .add("attribute", jnum(ri.attribute))
                         .add("tets", jnum(std::uint64_t{ri.num_tets}))
                         .add("exterior", jbool(ri.exterior))
                         .add("hole", jbool(ri.hole))
                         .str());
    }
    root.add("regions", JsonObject()
                            .add("count", jnum(std::uint64_t{r.num_regions()}))
                            .add("exterior", jnum(exterior))
                            .add("holes", jnum(holes))
                            .add("encloses_volume", jbool(r.encloses_volume()))
                            .add("dropped_tets", jnum(std::uint64_t{r.num_dropped_tets()}))
                            .add("list", jarray(list))
                            .str());
  }
  if (sum.conformity) {
    const ConformityReport& c = *sum.conformity;
    root.add("conformity",
             JsonObject()
                 .add("after", jstr(sum.conformity_after))
                 .add("conforms", jbool(c.conforms()))
                 .add("subsegments", jnum(std::uint64_t{c.num_subsegments}))
                 .add("missing_subsegments", jnum(std::uint64_t{c.missing_subsegments}))
                 .add("faces", jnum(std::uint64_t{c.num_faces}))
                 .add("uncovered_faces", jnum(std::uint64_t{c.uncovered_faces}))
                 .add("face_triangles", jnum(std::uint64_t{c.num_face_triangles}))
                 .add("flat_tets_on_faces", jnum(std::uint64_t{c.flat_tets_on_faces}))
                 .add("max_area_deviation", jnum(c.max_area_deviation))
                 .add("mesh_valid", c.mesh_checked ? jbool(c.mesh_valid) : "null")
                 .str());
  }
  if (sum.quality) root.add("theorem4", sum.quality->to_json());
  if (!sum.check_json.empty()) root.add("check", sum.check_json);
  root.add("completed", jbool(error.empty()));
  if (!error.empty()) root.add("error", jstr(error));
  return root.str();
}

CollarPolicy collar_policy(const std::string& name) {
  if (name == "everywhere") return CollarPolicy::everywhere;
  if (name == "where-needed") return CollarPolicy::where_needed;
  if (name == "none") return CollarPolicy::none;
  throw InputError("collar: expected 'where-needed', 'everywhere' or 'none', found '" + name + "'");
}

template <class T>
T get(const py::dict& d, const char* key) {
  if (!d.contains(key)) throw InputError(std::string("missing option '") + key + "'");
  try {
    return d[key].cast<T>();
  } catch (const py::cast_error&) {
    throw InputError(std::string(key) + ": a value of the wrong type (" +
                     std::string(py::str(py::type::of(d[key]).attr("__name__"))) + ")");
  }
}

// The stages after Step 3 that make_planned_pipeline adds (stages/stage_coarsen.hpp,
// stages/stage_slivers.hpp).
constexpr const char* kCoarsenStage = "coarsen";
constexpr const char* kSliverStage = "slivers";

// The stages a Pipeline may run, in their order: the paper's, coarsening, slivers.
std::vector<std::string> pipeline_stage_names() {
  std::vector<std::string> names = default_stage_names();
  names.emplace_back(kCoarsenStage);
  names.emplace_back(kSliverStage);
  return names;
}

// The stages of a Pipeline made by their factories, as add_default_stages and
// make_planned_pipeline make them.
std::unique_ptr<Stage> make_stage(const std::string& name, const MeshOptions& o) {
  if (name == "0") return make_stage0();
  if (name == "1a") return make_stage1a();
  if (name == "1b") return make_stage1b();
  if (name == "2a") return make_stage2a(o.split_parts);
  if (name == "2b")
    return make_stage2b(stage2b_level_options(),
                        o.face_witnesses_disjoint ? FaceWitnesses::disjoint : FaceWitnesses::off_face);
  if (name == "2c") return make_stage2c(o.collar);
  if (name == "3") return make_stage3(o.quality);
  if (name == kCoarsenStage) return make_coarsen_stage(o.quality, o.coarsen);
  if (name == kSliverStage) return make_sliver_stage(o.quality, o.slivers);
  std::string known;
  for (const std::string& n : pipeline_stage_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("unknown stage \"" + name + "\" (stages: " + known + ")");
}

// The library's message for features closer than doubles separate, as the tool words it.
[[noreturn]] void rethrow_precision(const PrecisionError& e, const PlcInput& input) {
  throw PrecisionError(InputError(input.source, 0,
                                  std::string("features closer than double precision can separate: ") +
                                      e.what())
                           .what());
}

// Drains the log queue when it goes out of scope (GIL held then).
struct DrainOnExit {
  ~DrainOnExit() { drain_logs(); }
};

}  // namespace

Settings settings_from_dict(const py::dict& d) {
  static const std::set<std::string> known = {
      "kappa", "split_parts", "collar", "max_vertices", "threads", "domain", "strategy",
      "direct_angle", "box_margin", "face_witnesses", "keep_2b_mesh", "until", "check",
      "snapshots", "coarsen", "slivers", "sliver_moves", "sliver_angle", "collar_after_1b"};
  for (const auto& [k, v] : d) {
    const std::string key = py::str(k);
    if (!known.count(key)) throw InputError("unknown option '" + key + "'");
  }
  Settings s;
  MeshOptions& o = s.options;
  o.quality.kappa = get<double>(d, "kappa");
  o.split_parts = get<int>(d, "split_parts");
  s.collar = get<std::string>(d, "collar");
  o.collar.policy = collar_policy(s.collar);
  const long long max_vertices = get<long long>(d, "max_vertices");
  if (max_vertices < 0 || static_cast<unsigned long long>(max_vertices) > PipelineOptions::kMaxVertexLimit)
    throw InputError("max_vertices: expected a vertex count from 0 (no limit) to " +
                     std::to_string(PipelineOptions::kMaxVertexLimit) + ", found " +
                     std::to_string(max_vertices));
  o.pipeline.max_vertices = static_cast<std::size_t>(max_vertices);
  o.pipeline.threads = get<int>(d, "threads");
  o.pipeline.progress_interval = kProgressInterval;
  s.domain = get<std::string>(d, "domain");
  if (s.domain == "auto") o.domain = Domain::automatic;
  else if (s.domain == "box") o.domain = Domain::box;
  else if (s.domain == "enclosed") o.domain = Domain::enclosed;
  else throw InputError("domain: expected 'auto', 'box' or 'enclosed', found '" + s.domain + "'");
  s.strategy = get<std::string>(d, "strategy");
  if (s.strategy == "lean") o.strategy = Strategy::lean;
  else if (s.strategy == "paper") o.strategy = Strategy::paper;
  else throw InputError("strategy: expected 'lean' or 'paper', found '" + s.strategy + "'");
  o.lean.direct_angle = get<double>(d, "direct_angle");
  o.lean.collar_after_1b = get<bool>(d, "collar_after_1b");
  if (!d["box_margin"].is_none()) o.box_margin = o.domain_box_margin = get<double>(d, "box_margin");
  s.face_witnesses = get<std::string>(d, "face_witnesses");
  if (s.face_witnesses != "off-face" && s.face_witnesses != "disjoint")
    throw InputError("face_witnesses: expected 'off-face' or 'disjoint', found '" + s.face_witnesses + "'");
  o.face_witnesses_disjoint = s.face_witnesses == "disjoint";
  s.keep_2b_mesh = get<bool>(d, "keep_2b_mesh");
  o.collar.rebuild = !s.keep_2b_mesh;
  if (!d["until"].is_none()) {
    s.until = get<std::string>(d, "until");
    const std::vector<std::string> names = default_stage_names();
    if (std::find(names.begin(), names.end(), s.until) == names.end()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      throw InputError("until: unknown stage \"" + s.until + "\" (stages: " + list + ")");
    }
  }
  o.coarsen.enabled = get<bool>(d, "coarsen");
  o.slivers.enabled = get<bool>(d, "slivers");
  o.slivers.move = get<bool>(d, "sliver_moves");
  o.slivers.min_dihedral = get<double>(d, "sliver_angle");
  s.check = get<bool>(d, "check");
  s.snapshots = get<bool>(d, "snapshots");
  return s;
}

py::dict default_settings() {
  const MeshOptions o;
  py::dict d;
  d["kappa"] = o.quality.kappa;
  d["split_parts"] = o.split_parts;
  d["max_vertices"] = o.pipeline.max_vertices;
  d["threads"] = o.pipeline.threads;
  d["direct_angle"] = o.lean.direct_angle;
  d["collar_after_1b"] = o.lean.collar_after_1b;
  d["box_margin"] = o.box_margin;
  d["domain_box_margin"] = o.domain_box_margin;
  d["max_threads"] = PipelineOptions::kMaxThreads;
  d["max_vertex_limit"] = PipelineOptions::kMaxVertexLimit;
  d["sliver_angle"] = o.slivers.min_dihedral;
  d["stages"] = default_stage_names();
  d["pipeline_stages"] = pipeline_stage_names();
  return d;
}

Bridge::Bridge(py::object progress, bool snapshots)
    : progress_(std::move(progress)), keep_snapshots_(snapshots) {}

void Bridge::attach(Pipeline& pipeline) {
  snapshots_.clear();
  pipeline.add_progress_observer([this](const ProgressInfo& info) {
    py::gil_scoped_acquire gil;
    py::dict d;
    d["vertices"] = info.vertices;
    d["inserted"] = info.inserted;
    d["queue"] = info.queue;
    d["seconds"] = info.seconds;
    d["rate"] = info.rate;
    d["completed"] = false;
    call(std::string(info.stage), std::move(d));
  });
  pipeline.add_snapshot_observer([this](const MeshStore& store, const StageReport& r) {
    if (keep_snapshots_) snapshots_.emplace_back(r.stage, to_tet_mesh(store));
    py::gil_scoped_acquire gil;
    py::dict d;
    d["vertices"] = r.vertices;
    d["inserted"] = r.inserted;
    d["queue"] = 0;
    d["seconds"] = r.seconds;
    d["rate"] = r.seconds > 0 ? static_cast<double>(r.inserted) / r.seconds : 0.0;
    d["completed"] = true;
    d["tets"] = r.tets;
    d["rejected"] = r.rejected;
    call(r.stage, std::move(d));
  });
}

void Bridge::call(const std::string& stage, py::dict info) {
  // GIL held (the observers took it).
  drain_logs();
  try {
    if (!progress_.is_none()) progress_(stage, info);
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  } catch (py::error_already_set& e) {
    error_.emplace(std::move(e));
    throw PythonErrorPending();
  }
}

void Bridge::rethrow() {
  if (error_) {
    py::error_already_set e = std::move(*error_);
    error_.reset();
    throw std::move(e);
  }
}

Outputs make_outputs(const Pipeline& pipeline, const MeshPlan& plan, const PlcInput& input,
                     const Settings& s, const RunInfo& info, const std::string& error) {
  // As the tool's mesh command writes its outputs (tools/sharpmesh/cmd_mesh.cpp).
  const MeshStore& store = pipeline.store();
  const std::vector<MeshTriangleOnFace> face_triangles = mesh_face_triangles(store);
  const Regions regions = compute_regions(store, face_triangles);
  const bool drop = plan.domain_only && error.empty() && regions.encloses_volume();
  const std::span<const StageReport> reports = pipeline.reports();
  // After Step 3: it completed, and so did every stage after it (a stage that refines
  // further keeps the guarantees Step 3 established, which are then checked).
  const bool after_step3 =
      error.empty() && !reports.empty() && reports.back().completed &&
      std::any_of(reports.begin(), reports.end(),
                  [](const StageReport& r) { return r.stage == "3" && r.completed; });
  Summary sum;
  sum.regions = &regions;
  sum.dropped = drop;
  ConformityOptions co;
  co.check_mesh_validity = after_step3;  // costs about a stage: after Step 3 only
  co.box = !plan.domain_only;
  sum.conformity = check_conformity(store, face_triangles, co);
  sum.conformity_after = reports.empty() ? std::string() : reports.back().stage;
  if (after_step3) {
    std::vector<char> excluded;
    if (drop) excluded = regions.dropped_tet_flags(store.delaunay());
    sum.quality = quality_report(store, s.options.quality.kappa, excluded);
  }
  TetMesh full = to_tet_mesh(store, regions, face_triangles);
  Outputs out;
  if (drop) out.mesh = drop_regions(full, regions, store.delaunay());
  const TetMesh& written = drop ? out.mesh : full;
  sum.written_vertices = written.points.size();
  sum.written_tets = written.tets.size();

  if (!error.empty()) {
    out.status = "vertex_limit";
    out.message = error;
  } else if (after_step3 && !sum.conformity->conforms()) {
    out.status = "not_conforming";
    out.message = "the mesh after Step 3 does not conform to the input:\n" + sum.conformity->summary();
  }
  if (s.check && error.empty()) {
    Plc::Options plc_options;
    plc_options.add_box = false;  // as `sharpmesh check`: the hull is checked in (a)
    const Plc checked = Plc::build(input, plc_options);
    CheckOptions check;
    check.kappa = s.options.quality.kappa;
    // The mesh handed out, as the tool checks the files it wrote. A domain's tets do not
    // fill the hull of their vertices: (a) is then proved for a domain bounded by the
    // input faces (docs/check.md).
    if (drop) check.covers = CoverMode::domain;
    const CheckReport report = check_mesh(checked, drop ? out.mesh : full, check);
    sum.check_json = to_json(report);
    if (!report.valid() && out.status == "complete") {
      out.status = "invalid";
      out.message = "the mesh is not valid (sharpmesh check):\n" + summary(report);
    }
  }
  out.stats_json = stats_json(pipeline, plan, input, s, info, sum, error);
  if (!drop) out.mesh = std::move(full);
  return out;
}

py::dict outputs_to_dict(const Outputs& out, const Plc& plc, const Bridge* bridge) {
  py::dict d = mesh_to_dict(out.mesh, plc);
  d["stats"] = out.stats_json;
  d["status"] = out.status;
  d["message"] = out.message;
  py::list snapshots;
  if (bridge)
    for (const auto& [stage, mesh] : bridge->snapshots())
      snapshots.append(py::make_tuple(stage, mesh_to_dict(mesh, plc)));
  d["snapshots"] = snapshots;
  return d;
}

py::dict run_mesh(const py::dict& plc_dict, const py::dict& settings_dict, py::object progress) {
  DrainOnExit drain;
  sync_log_level();
  const PlcInput input = input_from_dict(plc_dict);
  const Settings s = settings_from_dict(settings_dict);
  Bridge bridge(std::move(progress), s.snapshots);
  std::optional<Mesher> mesher;
  Outputs out;
  bool stopped = false;
  {
    py::gil_scoped_release release;
    try {
      validate(s.options);
      // As Mesher's mesh(): the plan decides the box margin, the Plc is built with it.
      Plc plc = Plc::build(input, s.options.plc_options());
      const MeshPlan plan = plan_mesh(plc, s.options, s.until);
      if (plan.box_margin != s.options.plc_options().box_margin)
        plc = Plc::build(input, s.options.plc_options(plan.domain_only));
      mesher.emplace(std::move(plc), plan, s.options, s.until);
      mesher->set_preparer([&bridge](Pipeline& p) { bridge.attach(p); });
      std::string error;
      try {
        mesher->run();
      } catch (const VertexLimitError& e) {
        error = e.what();  // the partial mesh is the result
      }
      RunInfo info{mesher->strategy(), mesher->abandoned(), mesher->fallback_reason()};
      out = make_outputs(mesher->pipeline(), mesher->plan(), input, s, info, error);
    } catch (const PythonErrorPending&) {
      stopped = true;
    } catch (const PrecisionError& e) {
      rethrow_precision(e, input);
    }
  }
  if (stopped) bridge.rethrow();
  return outputs_to_dict(out, mesher->pipeline().store().plc(), &bridge);
}

py::dict report_to_dict(const StageReport& r) {
  py::dict d;
  d["stage"] = r.stage;
  d["completed"] = r.completed;
  d["vertices"] = r.vertices;
  d["tets"] = r.tets;
  d["inserted"] = r.inserted;
  d["rejected"] = r.rejected;
  d["seconds"] = r.seconds;
  d["peak_rss_bytes"] = r.peak_rss_bytes;
  d["error"] = r.error;
  py::dict counters;
  for (const auto& [name, value] : r.counters) counters[py::str(name)] = value;
  d["counters"] = counters;
  return d;
}

PipelineRun::PipelineRun(const py::dict& plc_dict, const py::dict& settings_dict,
                         const std::vector<std::string>& stages, py::object progress) {
  DrainOnExit drain;
  sync_log_level();
  input_ = input_from_dict(plc_dict);
  settings_ = settings_from_dict(settings_dict);
  if (!settings_.until.empty())
    throw InputError("until: a Pipeline runs its stages one by one (run_until), not up to 'until'");
  // The stages' contracts hold in the paper's order, from Step 0 on (a stage run on an
  // empty store, before Step 0, is outside them): a Pipeline takes the paper's stages and
  // the sliver stage in that order, some left out, "0" first.
  const std::vector<std::string> known = pipeline_stage_names();
  std::size_t next = 0;
  for (const std::string& name : stages) {
    const auto it = std::find(known.begin() + static_cast<std::ptrdiff_t>(next), known.end(), name);
    if (it == known.end()) {
      make_stage(name, settings_.options);  // InputError for an unknown name
      std::string order;
      for (const std::string& n : known) order += (order.empty() ? "" : ", ") + n;
      throw InputError("stages: \"" + name + "\" out of order (the stages run in the paper's order, "
                       "each once: " + order + ", some left out)");
    }
    next = static_cast<std::size_t>(it - known.begin()) + 1;
  }
  if (stages.empty() || stages.front() != "0")
    throw InputError("stages: the first stage must be \"0\" (the Delaunay mesh of the input points)");
  bridge_ = std::make_unique<Bridge>(std::move(progress), settings_.snapshots);
  py::gil_scoped_release release;
  validate(settings_.options);
  Plc plc = Plc::build(input_, settings_.options.plc_options());
  // A pipeline of stages is never the lean strategy's direct attempt; the domain is
  // decided as for tetrahedralize().
  plan_ = plan_mesh(plc, settings_.options, stages.empty() ? std::string_view("3") : stages.back());
  plan_.direct = false;
  if (plan_.box_margin != settings_.options.plc_options().box_margin)
    plc = Plc::build(input_, settings_.options.plc_options(plan_.domain_only));
  MeshOptions o = settings_.options;
  o.quality.skip_exterior = o.quality.skip_exterior || plan_.domain_only;
  std::vector<std::unique_ptr<Stage>> made;
  for (const std::string& name : stages) made.push_back(make_stage(name, o));
  try {
    pipeline_.emplace(std::move(plc), o.pipeline);
    for (auto& stage : made) pipeline_->add(std::move(stage));
  } catch (const PrecisionError& e) {
    rethrow_precision(e, input_);
  }
  bridge_->attach(*pipeline_);
}

std::unique_lock<std::mutex> PipelineRun::lock(const char* what) const {
  std::unique_lock<std::mutex> l(busy_, std::try_to_lock);
  if (!l.owns_lock())
    throw std::runtime_error(std::string("Pipeline.") + what +
                             ": the pipeline is running a stage (called from its progress "
                             "callable or another thread)");
  return l;
}

std::vector<std::string> PipelineRun::stage_names() const {
  const auto l = lock("stage_names");
  std::vector<std::string> names;
  for (std::size_t i = 0; i < pipeline_->num_stages(); ++i) names.emplace_back(pipeline_->stage_name(i));
  return names;
}

bool PipelineRun::done() const {
  const auto l = lock("done");
  return pipeline_->done();
}

py::dict PipelineRun::step() {
  const auto l = lock("step");
  DrainOnExit drain;
  sync_log_level();
  if (pipeline_->done())
    throw std::runtime_error(pipeline_->reports().empty() || pipeline_->reports().back().completed
                                 ? "Pipeline.step: every stage has run"
                                 : "Pipeline.step: the pipeline stopped at a failed stage");
  bool stopped = false;
  std::string message;
  {
    py::gil_scoped_release release;
    try {
      pipeline_->step();
    } catch (const VertexLimitError& e) {
      error_ = message = e.what();
    } catch (const PythonErrorPending&) {
      stopped = true;
    } catch (const PrecisionError& e) {
      rethrow_precision(e, input_);
    }
  }
  if (stopped) bridge_->rethrow();
  py::dict d;
  d["report"] = report_to_dict(pipeline_->reports().back());
  d["status"] = message.empty() ? "complete" : "vertex_limit";
  d["message"] = message;
  return d;
}

py::dict PipelineRun::result() {
  const auto l = lock("result");
  DrainOnExit drain;
  Outputs out;
  {
    py::gil_scoped_release release;
    const RunInfo info{"pipeline", {}, {}};
    out = make_outputs(*pipeline_, plan_, input_, settings_, info, error_);
  }
  return outputs_to_dict(out, pipeline_->store().plc(), bridge_.get());
}

py::dict PipelineRun::snapshot() {
  const auto l = lock("snapshot");
  TetMesh mesh;
  {
    py::gil_scoped_release release;
    mesh = to_tet_mesh(pipeline_->store());
  }
  return mesh_to_dict(mesh, pipeline_->store().plc());
}

py::list PipelineRun::reports() const {
  const auto l = lock("reports");
  py::list out;
  for (const StageReport& r : pipeline_->reports()) out.append(report_to_dict(r));
  return out;
}

}  // namespace sharpmesh::python
