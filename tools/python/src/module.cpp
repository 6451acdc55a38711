// sharpmesh._core: the library's calls for the Python package (tools/python/sharpmesh/,
// docs/python.md). The package's public API is sharpmesh/_api.py; this module takes and
// returns plain arrays and dicts, releases the GIL while the library works, and turns the
// library's exceptions into the package's: InputError (a ValueError), PrecisionError (an
// InputError: features closer than double precision can separate, bad input as for the
// tool), MeshingError (a RuntimeError) and VertexLimitError (a MeshingError, raised by
// _api.py with the partial result).
#include "convert.hpp"
#include "log_bridge.hpp"
#include "run.hpp"

#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/modules/errors.hpp"

#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

namespace py = pybind11;
using namespace sharpmesh;
using namespace sharpmesh::python;

namespace {

py::dict read_file(const std::string& path, bool merge_coplanar) {
  sync_log_level();
  ReadOptions options;
  options.merge_coplanar = merge_coplanar;
  PlcInput input;
  {
    py::gil_scoped_release release;
    input = read_input(path, options);
  }
  drain_logs();
  return input_to_dict(input);
}

// Builds and validates the PLC as the mesher would (Plc::build without the box), for
// PLC.validate(): InputError where it is not a valid PLC.
py::dict validate_plc(const py::dict& plc_dict) {
  sync_log_level();
  const PlcInput input = input_from_dict(plc_dict);
  py::dict d;
  {
    py::gil_scoped_release release;
    const Plc plc = Plc::build(input);
    std::size_t segments = 0, faces = 0;
    for (const PlcSegment& s : plc.segments()) segments += s.box ? 0 : 1;
    for (const PlcFace& f : plc.faces()) faces += f.box ? 0 : 1;
    const PlcAngles& a = plc.angles();
    py::gil_scoped_acquire gil;
    d["vertices"] = plc.num_input_points();
    d["segments"] = segments;
    d["faces"] = faces;
    d["smallest_angle"] = a.min_overall();
  }
  drain_logs();
  return d;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "sharpmesh's compiled core (use the sharpmesh package)";
  install_log_bridge();
  py::module_::import("atexit").attr("register")(py::cpp_function([] { stop_log_bridge(); }));

  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<PrecisionError> precision_error(m, "PrecisionError", input_error.ptr());
  static py::exception<MeshingError> meshing_error(m, "MeshingError", PyExc_RuntimeError);
  static py::exception<VertexLimitError> vertex_limit_error(m, "VertexLimitError", meshing_error.ptr());
  // Most derived first: a PrecisionError is a MeshingError in C++ but bad input for the
  // tool and here.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const PrecisionError& e) {
      precision_error(e.what());
    } catch (const VertexLimitError& e) {
      vertex_limit_error(e.what());
    } catch (const MeshingError& e) {
      meshing_error(e.what());
    } catch (const InputError& e) {
      input_error(e.what());
    }
  });

  m.def("read", &read_file, py::arg("path"), py::arg("merge_coplanar") = true);
  m.def("validate", &validate_plc, py::arg("plc"));
  m.def("mesh", &run_mesh, py::arg("plc"), py::arg("settings"), py::arg("progress") = py::none());
  m.def("defaults", &default_settings);
  m.def("drain_logs", &drain_logs);
  m.attr("version") = SHARPMESH_VERSION;

  py::class_<PipelineRun>(m, "PipelineRun")
      .def(py::init<const py::dict&, const py::dict&, const std::vector<std::string>&, py::object>(),
           py::arg("plc"), py::arg("settings"), py::arg("stages"), py::arg("progress") = py::none())
      .def("stage_names", &PipelineRun::stage_names)
      .def("done", &PipelineRun::done)
      .def("step", &PipelineRun::step)
      .def("result", &PipelineRun::result)
      .def("snapshot", &PipelineRun::snapshot)
      .def("reports", &PipelineRun::reports);
}
