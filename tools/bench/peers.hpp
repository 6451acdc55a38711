// The peer Delaunay implementations the benchmark compares against, each run as a child
// process on the same points: Debian's `tetgen` binary and our `sharpmesh-bench-cgal`
// (CGAL::Delaunay_triangulation_3 with the Epick kernel).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sharpmesh/kernels/delaunay3.hpp"

#include "tools/bench/json.hpp"

namespace sharpmesh::bench {

struct PeerResult {
  bool available = false;
  std::string reason;            // why not available / what failed
  std::uint64_t tets = 0;        // finite tetrahedra
  double seconds = 0;            // median wall seconds of construction (NaN if unknown)
  double cpu_seconds = 0;        // median CPU seconds of construction (NaN if unknown)
  double bytes_per_tet = -1;       // construction peak delta / tets (cgal only); NaN if unknown
  double peak_bytes_per_tet = -1;  // the process' absolute peak / tets; NaN if unknown
  bool valid = true;             // false if the peer's own validity check failed
  JsonObject json;               // the peer's report object
};

// Runs `tetgen -NEF <points>.node` `repeat` times (each a fresh process). TetGen reports
// CPU time only: cpu_seconds is the median of the "Delaunay seconds" it prints (clock(),
// its sorting and insertion, not the file reading); seconds (construction wall time) is
// unknown (NaN), the JSON's process_wall_seconds is the whole run. peak_bytes_per_tet is
// the process' peak RSS (its VmHWM as it exits) over tets, which includes its copy of
// the input read from the .node file.
PeerResult run_tetgen(std::span<const Vec3> points, const std::string& work_dir, int repeat);

// Runs `<exe_dir>/sharpmesh-bench-cgal --input <points>.bin --repeat R [--callgrind]
// [--validate]` once; it constructs `repeat` times and reports the median.
PeerResult run_cgal(std::span<const Vec3> points, const std::string& work_dir,
                    const std::string& exe_dir, int repeat, bool callgrind, bool validate);

}  // namespace sharpmesh::bench
