// Toggling callgrind's event collection around a measured region, so that
// `valgrind --tool=callgrind --collect-atstart=no <benchmark> --callgrind` counts the
// region only. Header-only (shared with sharpmesh-bench-cgal). The client request is a
// few no-op instructions when not running under valgrind; without valgrind's headers
// (package valgrind) the benchmarks are built without it and refuse --callgrind.
#pragma once

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define SHARPMESH_BENCH_HAVE_CALLGRIND 1
#else
#define SHARPMESH_BENCH_HAVE_CALLGRIND 0
#endif

namespace sharpmesh::bench {

inline constexpr bool kHaveCallgrind = SHARPMESH_BENCH_HAVE_CALLGRIND != 0;

inline void callgrind_toggle_collect() {
#if SHARPMESH_BENCH_HAVE_CALLGRIND
  CALLGRIND_TOGGLE_COLLECT;
#endif
}

}  // namespace sharpmesh::bench
