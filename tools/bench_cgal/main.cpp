// sharpmesh-bench-cgal: the CGAL side of `sharpmesh-bench delaunay`.
//
// Reads a binary points file written by sharpmesh-bench (tools/bench/points_file.hpp),
// builds CGAL::Delaunay_triangulation_3 with the Exact_predicates_inexact_constructions
// kernel by range insertion (T.insert(begin, end), which spatially sorts the points),
// `--repeat` times, each a fresh triangulation, and prints one JSON line: the median
// construction seconds (steady_clock around the insert call; and the process CPU time),
// the finite cell count and
// the construction's peak resident memory, measured exactly as sharpmesh-bench measures
// its own (tools/bench/process_memory.hpp).
//
//   sharpmesh-bench-cgal --input FILE.bin [--repeat R] [--validate] [--callgrind]
//
// --callgrind toggles callgrind's collection around each construction (run under
// `valgrind --tool=callgrind --collect-atstart=no`), so the counts cover construction only.
#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/version.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "../bench/callgrind_toggle.hpp"
#include "../bench/cpu_clock.hpp"
#include "../bench/json.hpp"
#include "../bench/points_file.hpp"
#include "../bench/process_memory.hpp"
#include "../bench/stats.hpp"

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangulation = CGAL::Delaunay_triangulation_3<Kernel>;
using Point = Kernel::Point_3;

struct Args {
  std::string input;
  int repeat = 1;
  bool validate = false;
  bool callgrind = false;
};

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "sharpmesh-bench-cgal: %s\n"
               "usage: sharpmesh-bench-cgal --input FILE.bin [--repeat R] [--validate] [--callgrind]\n",
               msg);
  std::exit(2);
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--input" && i + 1 < argc) {
      a.input = argv[++i];
    } else if (arg == "--repeat" && i + 1 < argc) {
      char* end = nullptr;
      const long r = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || r < 1 || r > 1000) usage("--repeat wants an integer in [1, 1000]");
      a.repeat = static_cast<int>(r);
    } else if (arg == "--validate") {
      a.validate = true;
    } else if (arg == "--callgrind") {
      a.callgrind = true;
    } else if (arg == "-h" || arg == "--help") {
      usage("help");
    } else {
      usage(("unknown argument '" + arg + "'").c_str());
    }
  }
  if (a.input.empty()) usage("--input is required");
  if (a.callgrind && !sharpmesh::bench::kHaveCallgrind)
    usage("--callgrind: built without valgrind/callgrind.h (install package valgrind)");
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sharpmesh::bench;
  const Args args = parse(argc, argv);
  try {
    std::vector<Point> points;
    {
      const std::vector<double> coords = read_points_file(args.input);
      points.reserve(coords.size() / 3);
      for (std::size_t i = 0; i + 2 < coords.size(); i += 3)
        points.emplace_back(coords[i], coords[i + 1], coords[i + 2]);
    }

    std::vector<double> seconds, cpu_seconds;
    std::uint64_t tets = 0, max_delta = 0, max_hwm = 0, rss_before = 0;
    bool peak_reset = true, valid = true;
    for (int rep = 0; rep < args.repeat; ++rep) {
      auto probe = MemoryProbe::start();
      Triangulation t;
      if (args.callgrind) callgrind_toggle_collect();
      const double c0 = process_cpu_seconds();
      const auto t0 = std::chrono::steady_clock::now();
      t.insert(points.begin(), points.end());
      const auto t1 = std::chrono::steady_clock::now();
      const double c1 = process_cpu_seconds();
      if (args.callgrind) callgrind_toggle_collect();
      probe.stop();
      seconds.push_back(std::chrono::duration<double>(t1 - t0).count());
      cpu_seconds.push_back(c1 - c0);
      tets = t.number_of_finite_cells();
      if (probe.delta() >= max_delta) rss_before = probe.rss_before;
      max_delta = std::max(max_delta, probe.delta());
      max_hwm = std::max(max_hwm, probe.hwm_after);
      peak_reset = peak_reset && probe.peak_was_reset;
      if (args.validate && rep == 0) valid = t.is_valid();
    }
    const double sec = median(seconds);
    const double ntets = static_cast<double>(tets);
    JsonObject out;
    out.add("engine", "CGAL::Delaunay_triangulation_3<Epick>, range insertion")
        .add("cgal_version", CGAL_VERSION_STR)
        .add("points", static_cast<std::uint64_t>(points.size()))
        .add("threads", 1)
        .add("repeat", args.repeat)
        .add("tets", tets)
        .add("seconds", sec)
        .add("seconds_all", seconds)
        .add("cpu_seconds", median(cpu_seconds))
        .add("cpu_seconds_all", cpu_seconds)
        .add("tets_per_s", ratio(ntets, sec))
        .add("bytes_per_tet", ratio(static_cast<double>(max_delta), ntets))
        .add("peak_bytes_per_tet", ratio(static_cast<double>(max_hwm), ntets))
        .add("rss_before_bytes", rss_before)
        .add("peak_delta_bytes", max_delta)
        .add("peak_bytes", max_hwm)
        .add("peak_reset", peak_reset);
    if (args.validate) out.add("valid", valid);
    std::printf("%s\n", out.str().c_str());
    return args.validate && !valid ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sharpmesh-bench-cgal: %s\n", e.what());
    return 1;
  }
}
