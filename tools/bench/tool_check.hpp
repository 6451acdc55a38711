// Header-only. Validating a mesh written by sharpmesh or TetGen with `sharpmesh check
// INPUT PREFIX --kappa K --json` (docs/check.md) as a child process with a timeout, and
// reading its one-line report (mesh_command.cpp, size_command.cpp), and writing its
// verdicts into their JSON lines.
#pragma once

#include <optional>
#include <string>

#include "tools/bench/json.hpp"
#include "tools/bench/stats.hpp"
#include "tools/bench/table_format.hpp"
#include "tools/bench/timed_run.hpp"

namespace sharpmesh::bench {

struct CheckOutcome {
  // "yes" (check ran and reported: exit 0, 1 or 2), "timeout", "error", or "not run".
  std::string terminated = "not run";
  int exit_code = -1;
  double wall_seconds = kUnknown;
  std::optional<bool> valid, triangulation, delaunay, conformity;  // parts (a)-(c)
  double non_delaunay = kUnknown, cospherical = kUnknown;          // triangles
  double worst_ratio = kUnknown, min_dihedral = kUnknown, max_dihedral = kUnknown;  // quality (d)
};

// Runs `tool check input prefix --kappa kappa --json`, its output to log_path.
inline CheckOutcome run_tool_check(const std::string& tool, const std::string& input, const std::string& prefix,
                                   double kappa, const std::string& log_path, double timeout) {
  CheckOutcome c;
  const TimedRun r = run_timed({tool, "check", input, prefix, "--kappa", short_number(kappa), "--json"}, log_path, timeout);
  c.terminated = r.timed_out ? "timeout" : (r.started && r.exit_code <= 2 ? "yes" : "error");
  c.exit_code = r.exit_code;
  c.wall_seconds = r.wall_seconds;
  const std::string line = last_line(slurp(log_path));
  if (line.empty() || line[0] != '{') return c;
  c.valid = json_bool_in(line, "", "valid");
  c.triangulation = json_bool_in(line, "triangulation", "passed");
  c.delaunay = json_bool_in(line, "delaunay", "passed");
  c.conformity = json_bool_in(line, "conformity", "passed");
  c.non_delaunay = json_count_in(line, "delaunay", "violations");
  c.cospherical = json_count_in(line, "delaunay", "cospherical");
  c.worst_ratio = json_number_in(line, "quality", "worst_ratio");
  c.min_dihedral = json_number_in(line, "quality", "min_dihedral");
  c.max_dihedral = json_number_in(line, "quality", "max_dihedral");
  return c;
}

// A check's verdicts as the commands' JSON lines give them: "valid" and the parts (a)-(c)
// as booleans (null where the report said nothing), then the non-Delaunay and cospherical
// triangles.
inline void add_check_verdicts(JsonObject& j, const CheckOutcome& c) {
  const auto add_bool = [&j](const char* key, const std::optional<bool>& b) {
    if (b) j.add(key, *b);
    else j.add_null(key);
  };
  add_bool("valid", c.valid);
  add_bool("triangulation_passed", c.triangulation);
  add_bool("delaunay_passed", c.delaunay);
  add_bool("conformity_passed", c.conformity);
  j.add("non_delaunay_triangles", c.non_delaunay).add("cospherical_triangles", c.cospherical);
}

}  // namespace sharpmesh::bench
