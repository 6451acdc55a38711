// CPU time of the whole process (all threads), the clock TetGen's own timings use
// (glibc's clock() reads CLOCK_PROCESS_CPUTIME_ID). Header-only, shared with
// sharpmesh-bench-cgal. On a loaded machine, CPU time excludes the time spent waiting for
// a core, so it is the fairer single-thread comparison with TetGen's reported seconds.
#pragma once

#include <time.h>

namespace sharpmesh::bench {

inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace sharpmesh::bench
