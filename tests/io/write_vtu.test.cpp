// VTK XML .vtu writer: the XML header declares exactly the arrays of the appended raw
// block, whose UInt64 byte counts and offsets tile it exactly, and the values read back
// bit-exactly.
#include "sharpmesh/io/write_vtu.hpp"

#include "tests/io/writer_fixture.hpp"

#include <doctest/doctest.h>

#include <cstring>
#include <bit>
#include <map>
#include <regex>
#include <sstream>

using namespace writer_test;
using sharpmesh::TetMesh;

namespace {

struct DataArray {
  std::string section;  // PointData, CellData, Points, Cells
  std::map<std::string, std::string> attr;
  std::uint64_t offset = 0;
  std::string bytes;  // the block's content, after its byte count
};

struct Vtu {
  std::map<std::string, std::string> file_attr, piece_attr;
  std::map<std::string, std::string> section_attr[4];
  std::vector<DataArray> arrays;
};

std::map<std::string, std::string> attributes(const std::string& s) {
  std::map<std::string, std::string> out;
  static const std::regex re("([A-Za-z_]+)=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it)
    out[(*it)[1]] = (*it)[2];
  return out;
}

template <class T>
T little_endian(const std::string& bytes, std::size_t at) {
  REQUIRE(at + sizeof(T) <= bytes.size());
  unsigned char b[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = static_cast<unsigned char>(bytes[at + i]);
  if constexpr (std::endian::native == std::endian::big)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

template <class T>
std::vector<T> values(const DataArray& a) {
  REQUIRE(a.bytes.size() % sizeof(T) == 0);
  std::vector<T> out;
  for (std::size_t at = 0; at < a.bytes.size(); at += sizeof(T)) out.push_back(little_endian<T>(a.bytes, at));
  return out;
}

Vtu parse_vtu(const std::string& file) {
  const std::string open = "<AppendedData encoding=\"raw\">";
  const auto a = file.find(open);
  REQUIRE(a != std::string::npos);
  const std::string xml = file.substr(0, a);
  // The raw block: after '_' (only whitespace before it) up to the closing lines.
  const std::string tail = "\n  </AppendedData>\n</VTKFile>\n";
  REQUIRE(file.size() >= tail.size());
  REQUIRE(file.compare(file.size() - tail.size(), tail.size(), tail) == 0);
  const auto underscore = file.find('_', a + open.size());
  REQUIRE(underscore != std::string::npos);
  for (auto i = a + open.size(); i < underscore; ++i) CHECK(std::isspace(static_cast<unsigned char>(file[i])));
  const std::string data = file.substr(underscore + 1, file.size() - tail.size() - underscore - 1);

  Vtu v;
  REQUIRE(xml.rfind("<?xml version=\"1.0\"?>\n<VTKFile ", 0) == 0);
  std::smatch m;
  REQUIRE(std::regex_search(xml, m, std::regex("<VTKFile ([^>]*)>")));
  v.file_attr = attributes(m[1]);
  REQUIRE(std::regex_search(xml, m, std::regex("<Piece ([^>]*)>")));
  v.piece_attr = attributes(m[1]);
  CHECK(std::regex_search(xml, std::regex("<UnstructuredGrid>\\s*<Piece ")));
  CHECK(std::regex_search(xml, std::regex("</Piece>\\s*</UnstructuredGrid>\\s*$")));

  const char* sections[4] = {"PointData", "CellData", "Points", "Cells"};
  for (int s = 0; s < 4; ++s) {
    const std::regex re(std::string("<") + sections[s] + "([^>]*)>([\\s\\S]*?)</" + sections[s] + ">");
    std::smatch sm;
    REQUIRE_MESSAGE(std::regex_search(xml, sm, re), "no section " << sections[s]);
    v.section_attr[s] = attributes(sm[1]);
    const std::string body = sm[2];
    static const std::regex da("<DataArray ([^>]*)/>");
    for (auto it = std::sregex_iterator(body.begin(), body.end(), da); it != std::sregex_iterator(); ++it) {
      DataArray d;
      d.section = sections[s];
      d.attr = attributes((*it)[1]);
      CHECK(d.attr["format"] == "appended");
      d.offset = static_cast<std::uint64_t>(parse_int(d.attr["offset"]));
      v.arrays.push_back(d);
    }
  }
  CHECK(std::count(xml.begin(), xml.end(), '<') ==
        // <?xml, <VTKFile, <UnstructuredGrid, <Piece, 4 sections x 2 tags, the arrays,
        // </Piece>, </UnstructuredGrid>
        std::ptrdiff_t(4 + 8 + v.arrays.size() + 2));

  // The blocks tile the raw data exactly, in increasing offset order.
  std::vector<DataArray*> by_offset;
  for (auto& d : v.arrays) by_offset.push_back(&d);
  std::sort(by_offset.begin(), by_offset.end(),
            [](auto* x, auto* y) { return x->offset < y->offset; });
  std::uint64_t at = 0;
  for (DataArray* d : by_offset) {
    CHECK(d->offset == at);
    const auto size = little_endian<std::uint64_t>(data, at);
    REQUIRE(at + 8 + size <= data.size());
    d->bytes = data.substr(at + 8, size);
    at += 8 + size;
  }
  CHECK(at == data.size());
  return v;
}

const DataArray& find(const Vtu& v, const std::string& section, const std::string& name) {
  for (const auto& d : v.arrays)
    if (d.section == section && (name.empty() ? !d.attr.count("Name") : d.attr.at("Name") == name)) return d;
  FAIL("no array " << section << "/" << name);
  throw 0;
}

std::string vtu_of(const TetMesh& m) {
  std::ostringstream os;
  sharpmesh::write_vtu(os, m);
  return os.str();
}

}  // namespace

TEST_CASE(".vtu: header, array declarations and the appended raw block agree; values bit-exact") {
  const TetMesh m = cube_mesh();
  const Vtu v = parse_vtu(vtu_of(m));
  CHECK(v.file_attr.at("type") == "UnstructuredGrid");
  CHECK(v.file_attr.at("version") == "1.0");
  CHECK(v.file_attr.at("byte_order") == "LittleEndian");
  CHECK(v.file_attr.at("header_type") == "UInt64");
  CHECK(v.piece_attr.at("NumberOfPoints") == "9");
  CHECK(v.piece_attr.at("NumberOfCells") == "6");
  CHECK(v.arrays.size() == 4 + 2 + 1 + 3);

  const auto& pts = find(v, "Points", "");
  CHECK(pts.attr.at("type") == "Float64");
  CHECK(pts.attr.at("NumberOfComponents") == "3");
  const auto xyz = values<double>(pts);
  REQUIRE(xyz.size() == 27);
  for (std::size_t i = 0; i < 9; ++i)
    for (int k = 0; k < 3; ++k) CHECK(same_bits(xyz[3 * i + k], m.points[i][k]));

  const auto& conn = find(v, "Cells", "connectivity");
  CHECK(conn.attr.at("type") == "Int64");
  const auto c = values<std::int64_t>(conn);
  REQUIRE(c.size() == 24);
  for (std::size_t i = 0; i < 6; ++i)
    for (int k = 0; k < 4; ++k) CHECK(c[4 * i + k] == m.tets[i][k]);
  const auto& offs = find(v, "Cells", "offsets");
  CHECK(offs.attr.at("type") == "Int64");
  CHECK(values<std::int64_t>(offs) == std::vector<std::int64_t>{4, 8, 12, 16, 20, 24});
  const auto& types = find(v, "Cells", "types");
  CHECK(types.attr.at("type") == "UInt8");
  CHECK(values<std::uint8_t>(types) == std::vector<std::uint8_t>(6, 10));

  const auto& region = find(v, "CellData", "region");
  CHECK(region.attr.at("type") == "Int32");
  CHECK(values<std::int32_t>(region) == std::vector<std::int32_t>(m.tet_region.begin(), m.tet_region.end()));
  const auto& quality = find(v, "CellData", "quality");
  CHECK(quality.attr.at("type") == "Float64");
  const auto q = values<double>(quality);
  REQUIRE(q.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) CHECK(same_bits(q[i], m.tet_quality[i]));
  CHECK(v.section_attr[1].at("Scalars") == "region");

  const auto& od = find(v, "PointData", "owner_dim");
  CHECK(od.attr.at("type") == "Int8");
  CHECK(values<std::int8_t>(od) == m.point_owner_dim);
  const auto& oi = find(v, "PointData", "owner_id");
  CHECK(oi.attr.at("type") == "Int32");
  CHECK(values<std::int32_t>(oi) == m.point_owner_id);
  const auto& kind = find(v, "PointData", "kind");
  CHECK(kind.attr.at("type") == "Int8");
  const auto k = values<std::int8_t>(kind);
  REQUIRE(k.size() == 9);
  for (std::size_t i = 0; i < 9; ++i) CHECK(k[i] == static_cast<std::int8_t>(m.point_kind[i]));
  const auto& marker = find(v, "PointData", "marker");
  CHECK(marker.attr.at("type") == "Int32");
  CHECK(values<std::int32_t>(marker) == std::vector<std::int32_t>(m.point_marker.begin(), m.point_marker.end()));
  CHECK(v.section_attr[0].at("Scalars") == "owner_dim");
}

TEST_CASE(".vtu without optional arrays has only points and cells; an empty mesh is well formed") {
  const Vtu v = parse_vtu(vtu_of(bare_cube_mesh()));
  CHECK(v.arrays.size() == 4);
  CHECK(v.section_attr[0].empty());
  CHECK(v.section_attr[1].empty());
  CHECK(values<std::int64_t>(find(v, "Cells", "connectivity")).size() == 24);

  const Vtu e = parse_vtu(vtu_of(TetMesh{}));
  CHECK(e.piece_attr.at("NumberOfPoints") == "0");
  CHECK(e.piece_attr.at("NumberOfCells") == "0");
  CHECK(e.arrays.size() == 4);
  for (const auto& d : e.arrays) CHECK(d.bytes.empty());
}

TEST_CASE("write_vtu to a file writes exactly the stream content") {
  const TetMesh m = cube_mesh();
  TempDir dir("vtu");
  sharpmesh::write_vtu(m, dir / "a.vtu");
  CHECK(entries(dir.path()) == std::vector<std::string>{"a.vtu"});
  CHECK(read_file(dir / "a.vtu") == vtu_of(m));
  TetMesh bad = m;
  bad.tets[0][0] = 99;
  CHECK_THROWS_AS(sharpmesh::write_vtu(bad, dir / "b.vtu"), std::invalid_argument);
  CHECK(entries(dir.path()) == std::vector<std::string>{"a.vtu"});
}
