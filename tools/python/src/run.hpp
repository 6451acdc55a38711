// Meshing from Python: the options as the Python side passes them, the bridge between a
// running pipeline (GIL released) and Python (progress, Ctrl-C, snapshots), and what a run
// hands back -- the mesh the tool would write and the report its --stats writes
// (tools/sharpmesh/cmd_mesh.cpp; docs/tool.md "--stats"), computed here the same way.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"
#include "sharpmesh/modules/options.hpp"
#include "sharpmesh/modules/pipeline.hpp"
#include "sharpmesh/modules/plc_input.hpp"
#include "sharpmesh/stages/mesher.hpp"

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <exception>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace sharpmesh::python {

// The options of tetrahedralize() and Pipeline (sharpmesh/_api.py), named as there.
struct Settings {
  MeshOptions options;
  std::string until;  // empty: every stage
  // As given, for the report's "options" block.
  std::string collar = "where-needed";
  std::string face_witnesses = "off-face";
  std::string strategy = "lean";
  std::string domain = "auto";
  bool keep_2b_mesh = false;
  bool check = false;      // validate the result as `sharpmesh check` does
  bool snapshots = false;  // keep the mesh after every stage
};

// Every key must be present (the Python side fills the defaults); an unknown key or value
// is an InputError.
Settings settings_from_dict(const pybind11::dict& settings);

// MeshOptions' defaults, for the Python signatures.
pybind11::dict default_settings();

// Thrown out of an observer when Python has an exception to raise (Ctrl-C, or the progress
// callable raised): it ends the run; Bridge::rethrow raises the Python exception.
class PythonErrorPending : public std::exception {
 public:
  const char* what() const noexcept override { return "interrupted from Python"; }
};

// Observers of the pipelines of one run. The observers take the GIL for the time of a call.
class Bridge {
 public:
  Bridge(pybind11::object progress, bool snapshots);
  // Adds the observers to `pipeline` (and forgets the snapshots of an earlier one: the
  // Mesher's direct attempt that was given up).
  void attach(Pipeline& pipeline);
  // GIL held: raises the Python exception that stopped the run, if any.
  void rethrow();
  const std::vector<std::pair<std::string, TetMesh>>& snapshots() const { return snapshots_; }

 private:
  void call(const std::string& stage, pybind11::dict info);  // GIL held
  pybind11::object progress_;
  bool keep_snapshots_;
  std::vector<std::pair<std::string, TetMesh>> snapshots_;
  std::optional<pybind11::error_already_set> error_;
};

// How the mesh was made, for the report's "plan" block.
struct RunInfo {
  std::string strategy;                         // "direct", "paper" or "pipeline"
  std::span<const StageReport> abandoned;       // a direct attempt given up
  std::string fallback_reason;
};

// What a run hands back.
struct Outputs {
  TetMesh mesh;            // the domain where the input encloses one, else the box
  std::string stats_json;  // the fields of the tool's --stats
  // "complete", "vertex_limit" (partial mesh), "not_conforming" (after Step 3; the tool
  // exits 1), "invalid" (check found the mesh invalid)
  std::string status = "complete";
  std::string message;     // why, when not complete
};

// The mesh and the report of `pipeline` as it is; `error` is the vertex limit's message
// (empty after a complete run), `plan` the plan the pipeline was built by.
Outputs make_outputs(const Pipeline& pipeline, const MeshPlan& plan, const PlcInput& input,
                     const Settings& settings, const RunInfo& info, const std::string& error);

// The result of a run as the Python side takes it: the mesh arrays (convert.hpp), "stats"
// (JSON text), "status", "message", "snapshots" [(stage, arrays)], "strategy".
pybind11::dict outputs_to_dict(const Outputs& out, const Plc& plc, const Bridge* bridge);

// tetrahedralize(): plan, mesh, outputs. GIL released while the library works.
pybind11::dict run_mesh(const pybind11::dict& plc, const pybind11::dict& settings,
                        pybind11::object progress);

// One stage report as a dict.
pybind11::dict report_to_dict(const StageReport& report);

// Pipeline: the stages named, each made by its factory with the settings' options, on a
// Plc built with the domain plan_mesh decides (stages/mesher.hpp).
class PipelineRun {
 public:
  PipelineRun(const pybind11::dict& plc, const pybind11::dict& settings,
              const std::vector<std::string>& stages, pybind11::object progress);
  std::vector<std::string> stage_names() const;
  bool done() const;
  // Runs the next stage: {"report": ..., "status": "complete" | "vertex_limit", "message"}.
  pybind11::dict step();
  pybind11::dict result();
  pybind11::dict snapshot();
  pybind11::list reports() const;

 private:
  // The pipeline is not thread-safe: a call while a stage runs (from its progress
  // callable, or another thread) raises RuntimeError instead of racing it.
  std::unique_lock<std::mutex> lock(const char* what) const;
  PlcInput input_;
  Settings settings_;
  MeshPlan plan_;
  std::unique_ptr<Bridge> bridge_;
  std::optional<Pipeline> pipeline_;
  std::string error_;  // the vertex limit's message, once reached
  mutable std::mutex busy_;
};

}  // namespace sharpmesh::python
