// The measured construction of sharpmesh's Delaunay3 (kernels/delaunay3.hpp), kept in
// one place so that the benchmark measures it exactly like its peers: the memory probe
// and the clock bracket only the build, never point generation or destruction.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "sharpmesh/kernels/delaunay3.hpp"
#include "sharpmesh/kernels/predicates.hpp"
#include "tools/bench/process_memory.hpp"

namespace sharpmesh::bench {

struct SharpmeshBuild {
  std::uint64_t tets = 0;      // finite tetrahedra
  double seconds = 0;          // steady_clock around the build call
  double cpu_seconds = 0;      // process CPU time (all threads) around the build call
  MemoryProbe memory;          // VmRSS before / VmHWM after the build
  PredicateCounters exact;     // exact-fallback counts during the build
  std::uint64_t duplicates = 0;  // input points equal to an earlier one
  bool valid = true;           // is_valid(), when asked for
  std::string why_invalid;     // is_valid()'s reason
};

// One fresh construction (the range constructor: BRIO/Hilbert batch insertion) of the
// Delaunay tetrahedralization of `points`, TBB limited to `threads` workers. validate: also run the exact is_valid() check (not timed).
// callgrind: toggle callgrind's collection around the build call.
SharpmeshBuild build_sharpmesh_delaunay(std::span<const Vec3> points, int threads,
                                        bool validate, bool callgrind);

}  // namespace sharpmesh::bench
