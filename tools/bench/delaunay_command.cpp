#include "tools/bench/delaunay_command.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <thread>

#include "tools/bench/callgrind_toggle.hpp"
#include "tools/bench/child_process.hpp"
#include "tools/bench/json.hpp"
#include "tools/bench/peers.hpp"
#include "tools/bench/point_sets.hpp"
#include "tools/bench/points_file.hpp"
#include "tools/bench/sharpmesh_delaunay.hpp"
#include "tools/bench/stats.hpp"

namespace sharpmesh::bench {

namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        auto s = line.substr(colon + 1);
        s.erase(0, s.find_first_not_of(' '));
        return s;
      }
    }
  }
  return "unknown";
}

PointSet make_points(const DelaunayBenchOptions& o) {
  if (!o.input.empty()) return read_node_file(o.input);
  if (o.grid > 0) return grid_points(o.grid, o.seed);
  if (o.sphere) return sphere_points(o.points, o.seed);
  return uniform_cube_points(o.points, o.seed);
}

JsonObject exact_counts(const PredicateCounters& c) {
  JsonObject j;
  j.add("orient3d_exact", c.orient3d_exact)
      .add("insphere_exact", c.insphere_exact)
      .add("perturbed_ties", c.perturbed_ties)
      .add("orient2d_exact", c.orient2d_exact)
      .add("incircle_exact", c.incircle_exact);
  return j;
}

struct SharpmeshSummary {
  std::uint64_t tets = 0;
  double seconds = 0;
  double cpu_seconds = 0;
  double bytes_per_tet = 0;
  double peak_bytes_per_tet = 0;
  JsonObject json;
};

SharpmeshSummary run_sharpmesh(const PointSet& points, const DelaunayBenchOptions& o, bool& all_valid) {
  SharpmeshSummary s;
  std::vector<double> seconds, cpu_seconds;
  std::uint64_t max_delta = 0, max_hwm = 0, rss_before = 0;
  bool peak_reset = true;
  PredicateCounters first_exact;
  std::uint64_t duplicates = 0;
  bool valid = true;
  std::string why_invalid;
  for (int rep = 0; rep < o.repeat; ++rep) {
    const SharpmeshBuild b = build_sharpmesh_delaunay(points.points, o.threads, o.validate && rep == 0, o.callgrind);
    seconds.push_back(b.seconds);
    cpu_seconds.push_back(b.cpu_seconds);
    s.tets = b.tets;
    if (b.memory.delta() >= max_delta) rss_before = b.memory.rss_before;
    max_delta = std::max(max_delta, b.memory.delta());
    max_hwm = std::max(max_hwm, b.memory.hwm_after);
    peak_reset = peak_reset && b.memory.peak_was_reset;
    if (rep == 0) {
      first_exact = b.exact;
      duplicates = b.duplicates;
      valid = b.valid;
      why_invalid = b.why_invalid;
    }
  }
  const double ntets = static_cast<double>(s.tets);
  s.seconds = median(seconds);
  s.cpu_seconds = median(cpu_seconds);
  s.bytes_per_tet = ratio(static_cast<double>(max_delta), ntets);
  s.peak_bytes_per_tet = ratio(static_cast<double>(max_hwm), ntets);
  s.json.add("threads", o.threads)
      .add("tets", s.tets)
      .add("seconds", s.seconds)
      .add("seconds_all", seconds)
      .add("tets_per_s", ratio(ntets, s.seconds))
      .add("cpu_seconds", s.cpu_seconds)
      .add("cpu_seconds_all", cpu_seconds)
      .add("bytes_per_tet", s.bytes_per_tet)
      .add("peak_bytes_per_tet", s.peak_bytes_per_tet)
      .add("rss_before_bytes", rss_before)
      .add("peak_delta_bytes", max_delta)
      .add("peak_bytes", max_hwm)
      .add("peak_reset", peak_reset)
      .add("duplicates", duplicates)
      .add("exact", exact_counts(first_exact));
  if (o.validate) {
    s.json.add("valid", valid);
    if (!valid) s.json.add("why_invalid", why_invalid);
    all_valid = all_valid && valid;
  }
  return s;
}

}  // namespace

int run_delaunay_bench(const DelaunayBenchOptions& o, const char* argv0) {
  if (o.callgrind && !kHaveCallgrind)
    throw std::runtime_error("--callgrind: built without valgrind/callgrind.h (install package valgrind)");
  // Points first: their memory is in every engine's "before".
  const PointSet points = make_points(o);
  if (!o.save_points.empty()) write_points_file(o.save_points, flat_coordinates(points.points));
  if (!o.save_node.empty()) write_node_file(o.save_node, points.points);

  JsonObject report;
  report.add("bench", "delaunay").add("distribution", points.distribution).add("points", points.size());
  if (!o.input.empty()) {
    report.add("input", o.input);
  } else {
    report.add("seed", o.seed);
    if (o.grid > 0) report.add("grid", o.grid).add("shuffled", true);
  }
  report.add("threads", o.threads).add("repeat", o.repeat);
  JsonObject machine;
  machine.add("nproc", std::thread::hardware_concurrency()).add("cpu", cpu_model());
  report.add("machine", machine);

  bool all_valid = true;
  const SharpmeshSummary sm = run_sharpmesh(points, o, all_valid);
  report.add("sharpmesh", sm.json);

  std::optional<PeerResult> tetgen, cgal;
  if (!o.no_peers && (!o.no_tetgen || !o.no_cgal)) {
    const TempDir tmp;
    if (!o.no_tetgen) tetgen = run_tetgen(points.points, tmp.path(), o.repeat);
    if (!o.no_cgal) cgal = run_cgal(points.points, tmp.path(), executable_dir(argv0), o.repeat, o.callgrind, o.validate);
  }
  const auto peer_json = [](const std::optional<PeerResult>& p, const char* why_not) {
    if (p) return p->json;
    JsonObject j;
    j.add("available", false).add("reason", why_not);
    return j;
  };
  report.add("tetgen", peer_json(tetgen, "not run (--no-peers / --no-tetgen)"));
  report.add("cgal", peer_json(cgal, "not run (--no-peers / --no-cgal)"));

  JsonObject ratios;
  const bool have_tetgen = tetgen && tetgen->available;
  const bool have_cgal = cgal && cgal->available;
  // TetGen reports CPU time only: compare CPU with CPU. CGAL: wall and CPU.
  ratios.add("cpu_seconds_vs_tetgen", have_tetgen ? ratio(sm.cpu_seconds, tetgen->cpu_seconds) : kUnknown)
      .add("seconds_vs_cgal", have_cgal ? ratio(sm.seconds, cgal->seconds) : kUnknown)
      .add("cpu_seconds_vs_cgal", have_cgal ? ratio(sm.cpu_seconds, cgal->cpu_seconds) : kUnknown)
      .add("bytes_per_tet_vs_cgal", have_cgal ? ratio(sm.bytes_per_tet, cgal->bytes_per_tet) : kUnknown)
      .add("peak_bytes_per_tet_vs_cgal",
           have_cgal ? ratio(sm.peak_bytes_per_tet, cgal->peak_bytes_per_tet) : kUnknown);
  if (have_tetgen) ratios.add("same_tets_as_tetgen", sm.tets == tetgen->tets);
  if (have_cgal) ratios.add("same_tets_as_cgal", sm.tets == cgal->tets);
  report.add("ratios", ratios);

  std::printf("%s\n", report.str().c_str());
  std::fflush(stdout);
  if (have_cgal) all_valid = all_valid && cgal->valid;
  return all_valid ? 0 : 1;
}

void add_delaunay_command(CLI::App& app, const char* argv0, int& exit_code) {
  auto opts = std::make_shared<DelaunayBenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "delaunay",
      "Delaunay tetrahedralization of one point set: sharpmesh's Delaunay3 vs TetGen vs CGAL "
      "(one JSON line)");
  auto* points = cmd->add_option("--points", opts->points, "number of uniform (or --sphere) points")
                     ->capture_default_str()
                     ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 31));
  cmd->add_option("--seed", opts->seed, "seed of the std::mt19937_64 point generator")->capture_default_str();
  auto* grid = cmd->add_option("--grid", opts->grid, "use the K x K x K integer grid (shuffled by --seed)")
                   ->check(CLI::Range(std::uint64_t{2}, std::uint64_t{1200}));
  auto* sphere = cmd->add_flag("--sphere", opts->sphere, "points on the unit sphere");
  auto* input = cmd->add_option("--input", opts->input, "points of a TetGen .node file")->check(CLI::ExistingFile);
  grid->excludes(points, sphere, input);
  sphere->excludes(input);
  input->excludes(points);
  cmd->add_option("--threads", opts->threads, "sharpmesh's threads (TetGen and CGAL run single-threaded)")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_option("--repeat", opts->repeat, "fresh constructions per engine; the median time is reported")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--no-peers", opts->no_peers, "run sharpmesh only");
  cmd->add_flag("--no-tetgen", opts->no_tetgen, "do not run TetGen");
  cmd->add_flag("--no-cgal", opts->no_cgal, "do not run CGAL");
  cmd->add_flag("--validate", opts->validate, "check the first construction of sharpmesh and CGAL (exact, not timed)");
  cmd->add_flag("--callgrind", opts->callgrind,
                "toggle callgrind collection around each construction (run under valgrind "
                "--tool=callgrind --collect-atstart=no)");
  cmd->add_option("--save-points", opts->save_points, "also write the points to this binary file (for sharpmesh-bench-cgal)");
  cmd->add_option("--save-node", opts->save_node, "also write the points to this TetGen .node file (17 digits)");
  cmd->callback([opts, argv0, &exit_code] { exit_code = run_delaunay_bench(*opts, argv0); });
}

}  // namespace sharpmesh::bench
