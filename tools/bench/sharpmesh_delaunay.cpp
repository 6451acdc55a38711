#include "tools/bench/sharpmesh_delaunay.hpp"

#include <tbb/global_control.h>

#include <chrono>

#include "tools/bench/callgrind_toggle.hpp"
#include "tools/bench/cpu_clock.hpp"

namespace sharpmesh::bench {

SharpmeshBuild build_sharpmesh_delaunay(std::span<const Vec3> points, int threads, bool validate,
                                        bool callgrind) {
  SharpmeshBuild b;
  // Delaunay3 has no thread option of its own: whatever it runs through TBB is limited to
  // `threads` workers (with 1, everything is sequential, as for the peers).
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  const Delaunay3::Options options;
  reset_predicate_counters();
  b.memory = MemoryProbe::start();
  if (callgrind) callgrind_toggle_collect();
  const double c0 = process_cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  const Delaunay3 dt(points, nullptr, options);
  const auto t1 = std::chrono::steady_clock::now();
  const double c1 = process_cpu_seconds();
  if (callgrind) callgrind_toggle_collect();
  b.memory.stop();
  b.exact = predicate_counters();
  b.seconds = std::chrono::duration<double>(t1 - t0).count();
  b.cpu_seconds = c1 - c0;
  b.tets = dt.num_finite_tets();
  b.duplicates = dt.num_duplicates();
  if (validate) b.valid = dt.is_valid(&b.why_invalid);
  return b;
}

}  // namespace sharpmesh::bench
