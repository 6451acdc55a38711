// Resident-set measurements of the current process, from /proc/self/status (Linux).
//
// Header-only: shared by sharpmesh-bench and sharpmesh-bench-cgal, which must measure
// peak memory the same way. A construction's peak is isolated by resetting the peak
// (VmHWM) to the current resident set just before it (writing "5" to
// /proc/self/clear_refs, Linux >= 4.0), reading VmRSS then, and VmHWM right after:
// peak_delta = VmHWM(after) - VmRSS(before). Where the reset is refused, VmHWM still
// holds the peak of everything earlier in the process; reset_peak() says so.
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

namespace sharpmesh::bench {

// One field of /proc/self/status in bytes ("VmRSS", "VmHWM"), or 0 if unavailable.
inline std::uint64_t proc_status_bytes(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, field.size(), field) == 0 && line.size() > field.size() &&
        line[field.size()] == ':') {
      std::istringstream fields(line.substr(field.size() + 1));
      std::uint64_t kib = 0;
      fields >> kib;
      return kib * 1024;
    }
  }
  return 0;
}

inline std::uint64_t resident_bytes() { return proc_status_bytes("VmRSS"); }
inline std::uint64_t peak_resident_bytes() { return proc_status_bytes("VmHWM"); }

// Resets VmHWM to the current VmRSS. Returns false where the kernel refuses.
inline bool reset_peak() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

// Peak resident memory of one measured region.
struct MemoryProbe {
  std::uint64_t rss_before = 0;  // VmRSS just before the region
  std::uint64_t hwm_after = 0;   // VmHWM just after the region
  bool peak_was_reset = false;   // VmHWM was reset to VmRSS before the region

  static MemoryProbe start() {
    MemoryProbe p;
    p.peak_was_reset = reset_peak();
    p.rss_before = resident_bytes();
    return p;
  }
  void stop() { hwm_after = peak_resident_bytes(); }
  std::uint64_t delta() const { return hwm_after > rss_before ? hwm_after - rss_before : 0; }
};

}  // namespace sharpmesh::bench
