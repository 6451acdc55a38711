// The binary point file passed from sharpmesh-bench to sharpmesh-bench-cgal.
//
// Layout: the 8 bytes "SMPTS001", a little-endian uint64 n, then 3n little-endian IEEE
// doubles x0 y0 z0 x1 ... (the native layout on every platform the benchmark runs on;
// the writer refuses big-endian hosts). Header-only: shared by both executables.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sharpmesh::bench {

inline constexpr char kPointsFileMagic[8] = {'S', 'M', 'P', 'T', 'S', '0', '0', '1'};

// coords holds 3 doubles per point.
inline void write_points_file(const std::string& path, const std::vector<double>& coords) {
  static_assert(std::endian::native == std::endian::little, "points file is little-endian");
  if (coords.size() % 3 != 0) throw std::invalid_argument("coordinate count not a multiple of 3");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  const std::uint64_t n = coords.size() / 3;
  out.write(kPointsFileMagic, sizeof kPointsFileMagic);
  out.write(reinterpret_cast<const char*>(&n), sizeof n);
  out.write(reinterpret_cast<const char*>(coords.data()),
            static_cast<std::streamsize>(coords.size() * sizeof(double)));
  if (!out) throw std::runtime_error(path + ": write failed");
}

inline std::vector<double> read_points_file(const std::string& path) {
  static_assert(std::endian::native == std::endian::little, "points file is little-endian");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  char magic[sizeof kPointsFileMagic];
  std::uint64_t n = 0;
  in.read(magic, sizeof magic);
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || std::memcmp(magic, kPointsFileMagic, sizeof magic) != 0)
    throw std::runtime_error(path + ": not a sharpmesh-bench points file (bad header)");
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  const std::uint64_t header = sizeof magic + sizeof n;
  if (n > (file_size - header) / (3 * sizeof(double)) || file_size - header != n * 3 * sizeof(double))
    throw std::runtime_error(path + ": header says " + std::to_string(n) + " points but the file has " +
                             std::to_string(file_size) + " bytes");
  in.seekg(static_cast<std::streamoff>(header));
  std::vector<double> coords(n * 3);
  in.read(reinterpret_cast<char*>(coords.data()),
          static_cast<std::streamsize>(coords.size() * sizeof(double)));
  if (!in) throw std::runtime_error(path + ": read failed");
  return coords;
}

}  // namespace sharpmesh::bench
