#include "sharpmesh/io/write_vtu.hpp"

#include "sharpmesh/io/detail/text_out.hpp"
#include "sharpmesh/io/detail/writers.hpp"

#include <bit>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <vector>

namespace sharpmesh {
namespace detail {
namespace {

// Buffered little-endian binary output.
class BinaryOut {
 public:
  explicit BinaryOut(std::ostream& os) : os_(os) { buf_.reserve(kChunk + 16); }

  template <class T>
  void put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    if constexpr (std::endian::native == std::endian::big)
      for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(bytes[i], bytes[sizeof(T) - 1 - i]);
    buf_.insert(buf_.end(), bytes, bytes + sizeof(T));
    if (buf_.size() >= kChunk) flush();
  }
  void flush() {
    if (!buf_.empty())
      os_.write(reinterpret_cast<const char*>(buf_.data()),
                static_cast<std::streamsize>(buf_.size()));
    buf_.clear();
    if (!os_) throw StreamFailed();
  }

 private:
  static constexpr std::size_t kChunk = std::size_t(1) << 16;
  std::ostream& os_;
  std::vector<unsigned char> buf_;
};

static_assert(std::endian::native == std::endian::little ||
                  std::endian::native == std::endian::big,
              "mixed-endian platforms are not supported");

enum class Section { point_data, cell_data, points, cells };

struct Array {
  Section section;
  const char* name;  // nullptr for Points
  const char* type;  // VTK type name
  int components;
  std::uint64_t bytes;
  std::function<void(BinaryOut&)> emit;
};

std::vector<Array> arrays_of(const TetMesh& m) {
  const std::uint64_t np = m.points.size(), nt = m.tets.size();
  std::vector<Array> a;
  if (!m.point_owner_dim.empty()) {
    a.push_back({Section::point_data, "owner_dim", "Int8", 1, np, [&m](BinaryOut& o) {
                   for (auto v : m.point_owner_dim) o.put<std::int8_t>(v);
                 }});
    a.push_back({Section::point_data, "owner_id", "Int32", 1, 4 * np, [&m](BinaryOut& o) {
                   for (auto v : m.point_owner_id) o.put<std::int32_t>(v);
                 }});
  }
  if (!m.point_kind.empty())
    a.push_back({Section::point_data, "kind", "Int8", 1, np, [&m](BinaryOut& o) {
                   for (auto v : m.point_kind) o.put<std::int8_t>(static_cast<std::int8_t>(v));
                 }});
  if (!m.point_marker.empty())
    a.push_back({Section::point_data, "marker", "Int32", 1, 4 * np, [&m](BinaryOut& o) {
                   for (auto v : m.point_marker) o.put<std::int32_t>(v);
                 }});
  if (!m.tet_region.empty())
    a.push_back({Section::cell_data, "region", "Int32", 1, 4 * nt, [&m](BinaryOut& o) {
                   for (auto v : m.tet_region) o.put<std::int32_t>(v);
                 }});
  if (!m.tet_quality.empty())
    a.push_back({Section::cell_data, "quality", "Float64", 1, 8 * nt, [&m](BinaryOut& o) {
                   for (auto v : m.tet_quality) o.put<double>(v);
                 }});
  a.push_back({Section::points, nullptr, "Float64", 3, 24 * np, [&m](BinaryOut& o) {
                 for (const auto& p : m.points) {
                   o.put<double>(p.x());
                   o.put<double>(p.y());
                   o.put<double>(p.z());
                 }
               }});
  a.push_back({Section::cells, "connectivity", "Int64", 1, 32 * nt, [&m](BinaryOut& o) {
                 for (const auto& t : m.tets)
                   for (auto v : t) o.put<std::int64_t>(v);
               }});
  a.push_back({Section::cells, "offsets", "Int64", 1, 8 * nt, [nt](BinaryOut& o) {
                 for (std::uint64_t i = 1; i <= nt; ++i) o.put<std::int64_t>(std::int64_t(4 * i));
               }});
  a.push_back({Section::cells, "types", "UInt8", 1, nt, [nt](BinaryOut& o) {
                 for (std::uint64_t i = 0; i < nt; ++i) o.put<std::uint8_t>(10);  // VTK_TETRA
               }});
  return a;
}

}  // namespace

static void vtu(std::ostream& os, const TetMesh& mesh) {
  const std::vector<Array> arrays = arrays_of(mesh);
  std::vector<std::uint64_t> offset(arrays.size());
  std::uint64_t at = 0;
  for (std::size_t i = 0; i < arrays.size(); ++i) {
    offset[i] = at;
    at += 8 + arrays[i].bytes;  // UInt64 byte count, then the bytes
  }

  TextOut xml(os);
  xml << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n"
         "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << mesh.points.size() << "\" NumberOfCells=\""
      << mesh.tets.size() << "\">\n";
  auto section = [&](Section s, const char* tag, const char* attributes) {
    xml << "      <" << tag << attributes << ">\n";
    for (std::size_t i = 0; i < arrays.size(); ++i) {
      const Array& a = arrays[i];
      if (a.section != s) continue;
      xml << "        <DataArray type=\"" << a.type << '"';
      if (a.name) xml << " Name=\"" << a.name << '"';
      if (a.components != 1) xml << " NumberOfComponents=\"" << a.components << '"';
      xml << " format=\"appended\" offset=\"" << offset[i] << "\"/>\n";
    }
    xml << "      </" << tag << ">\n";
  };
  // Name the arrays ParaView colours by default.
  section(Section::point_data, "PointData", mesh.point_owner_dim.empty() ? "" : " Scalars=\"owner_dim\"");
  section(Section::cell_data, "CellData", mesh.tet_region.empty() ? "" : " Scalars=\"region\"");
  section(Section::points, "Points", "");
  section(Section::cells, "Cells", "");
  xml << "    </Piece>\n"
         "  </UnstructuredGrid>\n"
         "  <AppendedData encoding=\"raw\">\n"
         "   _";
  xml.flush();

  BinaryOut bin(os);
  for (const Array& a : arrays) {
    bin.put<std::uint64_t>(a.bytes);
    a.emit(bin);
  }
  bin.flush();

  xml << "\n  </AppendedData>\n</VTKFile>\n";
  xml.flush();
}

void add_vtu(WriteSet& set, const TetMesh& mesh, const std::string& path) {
  set.add(path, [&mesh](std::ostream& os) { vtu(os, mesh); });
}

}  // namespace detail

void write_vtu(std::ostream& os, const TetMesh& mesh) {
  validate(mesh);
  detail::vtu(os, mesh);
}

void write_vtu(const TetMesh& mesh, const std::string& path) {
  validate(mesh);
  detail::WriteSet set;
  detail::add_vtu(set, mesh, path);
  set.commit();
}

}  // namespace sharpmesh
