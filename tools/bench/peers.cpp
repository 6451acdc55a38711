#include "tools/bench/peers.hpp"

#include <chrono>
#include <cstdio>
#include <sstream>

#include "tools/bench/child_process.hpp"
#include "tools/bench/point_sets.hpp"
#include "tools/bench/points_file.hpp"
#include "tools/bench/stats.hpp"

namespace sharpmesh::bench {

namespace {

// The number after `label` on the first stdout line containing it ("Delaunay seconds:").
bool find_number_after(const std::string& text, const std::string& label, double& value) {
  const auto pos = text.find(label);
  if (pos == std::string::npos) return false;
  std::istringstream rest(text.substr(pos + label.size()));
  return static_cast<bool>(rest >> value);
}

PeerResult unavailable(std::string reason) {
  PeerResult r;
  r.reason = std::move(reason);
  r.json.add("available", false).add("reason", r.reason);
  return r;
}

}  // namespace

PeerResult run_tetgen(std::span<const Vec3> points, const std::string& work_dir, int repeat) {
  if (!find_on_path("tetgen")) return unavailable("tetgen not found on PATH");
  const std::string node = work_dir + "/points.node";
  write_node_file(node, points);
  PeerResult r;
  std::uint64_t max_rss = 0;
  std::vector<double> cpu, wall;
  for (int i = 0; i < repeat; ++i) {
    // -N -E -F: write no .node/.ele/.face (no -p: Delaunay of the points only).
    const auto t0 = std::chrono::steady_clock::now();
    const auto child = run_child({"tetgen", "-NEF", node}, /*quiet_stderr=*/true, /*measure_peak=*/true);
    const auto t1 = std::chrono::steady_clock::now();
    if (!child) return unavailable("tetgen could not be started");
    double seconds = 0, tets = 0;
    if (child->exit_code != 0)
      return unavailable("tetgen failed with status " + std::to_string(child->exit_code) + " (128 + N: killed by signal N)");
    if (!find_number_after(child->out, "Delaunay seconds:", seconds) ||
        !find_number_after(child->out, "Mesh tetrahedra:", tets))
      return unavailable("tetgen's output has no 'Delaunay seconds:' / 'Mesh tetrahedra:' line");
    cpu.push_back(seconds);
    wall.push_back(std::chrono::duration<double>(t1 - t0).count());
    r.tets = static_cast<std::uint64_t>(tets);
    max_rss = std::max(max_rss, child->peak_rss_bytes);
  }
  r.available = true;
  r.cpu_seconds = median(cpu);
  r.seconds = kUnknown;
  r.peak_bytes_per_tet = max_rss ? ratio(static_cast<double>(max_rss), static_cast<double>(r.tets)) : kUnknown;
  r.json.add("available", true)
      .add("command", "tetgen -NEF points.node")
      .add("tets", r.tets)
      .add("seconds", r.seconds)
      .add("cpu_seconds", r.cpu_seconds)
      .add("cpu_seconds_all", cpu)
      .add("cpu_seconds_source", "tetgen's own 'Delaunay seconds' (clock(): process CPU time)")
      .add("cpu_tets_per_s", ratio(static_cast<double>(r.tets), r.cpu_seconds))
      .add("process_wall_seconds", median(wall))
      .add("peak_bytes", max_rss)
      .add("peak_bytes_per_tet", r.peak_bytes_per_tet);
  return r;
}

PeerResult run_cgal(std::span<const Vec3> points, const std::string& work_dir,
                    const std::string& exe_dir, int repeat, bool callgrind, bool validate) {
  const std::string exe = exe_dir + "/sharpmesh-bench-cgal";
  const std::string bin = work_dir + "/points.bin";
  write_points_file(bin, flat_coordinates(points));
  std::vector<std::string> argv = {exe, "--input", bin, "--repeat", std::to_string(repeat)};
  if (callgrind) argv.push_back("--callgrind");
  if (validate) argv.push_back("--validate");
  const auto child = run_child(argv, /*quiet_stderr=*/false);
  if (!child) return unavailable(exe + " not found (built only when CGAL is found)");
  const bool invalid = child->out.find("\"valid\":false") != std::string::npos;
  if (child->exit_code != 0 && !invalid)
    return unavailable("sharpmesh-bench-cgal exited with status " + std::to_string(child->exit_code));
  std::string line = child->out;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  const auto sec = json_number(line, "seconds");
  const auto tets = json_number(line, "tets");
  if (line.empty() || line.front() != '{' || line.back() != '}' || !sec || !tets)
    return unavailable("sharpmesh-bench-cgal printed no report line");
  PeerResult r;
  r.available = true;
  r.valid = !invalid;
  r.tets = static_cast<std::uint64_t>(*tets);
  r.seconds = *sec;
  r.cpu_seconds = json_number(line, "cpu_seconds").value_or(kUnknown);
  r.bytes_per_tet = json_number(line, "bytes_per_tet").value_or(-1);
  r.peak_bytes_per_tet = json_number(line, "peak_bytes_per_tet").value_or(-1);
  // The child's own object, with "available" in front.
  r.json.add("available", true).append_members(line.substr(1, line.size() - 2));
  return r;
}

}  // namespace sharpmesh::bench
