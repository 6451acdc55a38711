#include "sharpmesh/io/read_surface.hpp"

#include "sharpmesh/io/detail/text_scanner.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>

namespace sharpmesh {
namespace {

using detail::capped_reserve;
using detail::quote_token;
using detail::TextScanner;

constexpr std::int64_t kMaxCount = std::numeric_limits<std::int32_t>::max();

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

bool is_keyword(std::string_view token) {
  return !token.empty() && std::isalpha(static_cast<unsigned char>(token.front()));
}

std::int64_t read_count(TextScanner& in, std::string_view what, bool continued) {
  const std::int64_t n = continued ? in.integer_continued(what) : in.integer(what);
  if (n < 0 || n > kMaxCount) {
    in.fail(std::string(what) + " must be between 0 and " + std::to_string(kMaxCount) +
            ", found " + std::to_string(n));
  }
  return n;
}

void check_face_size(TextScanner& in, std::int64_t n) {
  if (n < 3) in.fail("a face needs at least 3 vertices, found " + std::to_string(n));
}

// Range check of 0-based vertex ids once all vertices are known.
void check_face_indices(const SurfaceMesh& mesh, const std::string& name,
                        const std::vector<std::int64_t>& raw, const std::vector<int>& raw_lines,
                        std::int64_t base) {
  const auto n = static_cast<std::int64_t>(mesh.vertices.size());
  for (std::size_t i = 0; i < raw.size(); ++i) {
    if (raw[i] < 0 || raw[i] >= n) {
      throw InputError(name, raw_lines[i],
                       "vertex index " + std::to_string(raw[i] + base) + " out of range [" +
                           std::to_string(base) + ", " + std::to_string(n - 1 + base) + "]");
    }
  }
}

// ---------------------------------------------------------------------------------
// OFF: ["[ST][C][N]OFF"] <#vertices> <#faces> [<#edges>], vertices "x y z [...]",
// faces "n v1 ... vn [colour...]", 0-based.

SurfaceMesh parse_off_text(TextScanner& in, const std::string& name) {
  SurfaceMesh mesh;
  mesh.source = name;
  in.expect_record("the OFF header");
  std::string_view head = in.peek();
  const bool named = head.size() >= 3 && iequals(head.substr(head.size() - 3), "OFF");
  if (is_keyword(head) || named) {
    in.token("the OFF header");
    std::string upper(head);
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (upper.size() < 3 || upper.compare(upper.size() - 3, 3, "OFF") != 0) {
      in.fail("expected an OFF header, found " + quote_token(head));
    }
    // [ST][C][N]OFF carry texture coordinates, colours, normals after x y z (ignored);
    // 4OFF and nOFF are 4- and n-dimensional.
    const std::string_view prefix = head.substr(0, head.size() - 3);
    if (prefix.find('4') != std::string_view::npos || prefix.find('n') != std::string_view::npos) {
      in.fail("only 3D OFF files are supported, found " + quote_token(head));
    }
    for (char c : upper.substr(0, upper.size() - 3)) {
      if (c != 'S' && c != 'T' && c != 'C' && c != 'N') {
        in.fail("unsupported OFF variant " + quote_token(head));
      }
    }
    if (in.has_token() && iequals(in.peek(), "BINARY")) {
      in.fail("binary OFF files are not supported");
    }
    if (!in.has_token()) in.expect_record("the OFF vertex and face counts");
  }
  const std::int64_t nv = read_count(in, "number of vertices", false);
  const std::int64_t nf = read_count(in, "number of faces", true);
  if (in.has_token()) read_count(in, "number of edges", false);

  mesh.vertices.reserve(capped_reserve(static_cast<std::uint64_t>(nv), in.size(), 6));
  mesh.vertex_lines.reserve(mesh.vertices.capacity());
  for (std::int64_t i = 0; i < nv; ++i) {
    in.expect_record("vertex " + std::to_string(i) + " of " + std::to_string(nv));
    PlcInput::Point p;
    for (int k = 0; k < 3; ++k) p[k] = in.real("a vertex coordinate");
    mesh.vertices.push_back(p);
    mesh.vertex_lines.push_back(in.line());
  }
  mesh.faces.reserve(capped_reserve(static_cast<std::uint64_t>(nf), in.size(), 8));
  for (std::int64_t f = 0; f < nf; ++f) {
    in.expect_record("face " + std::to_string(f) + " of " + std::to_string(nf));
    SurfaceMesh::Face face;
    face.line = in.line();
    const std::int64_t k = read_count(in, "number of face vertices", false);
    check_face_size(in, k);
    face.vertices.reserve(capped_reserve(static_cast<std::uint64_t>(k), in.size(), 2));
    for (std::int64_t j = 0; j < k; ++j) {
      const std::int64_t v = in.integer_continued("a face vertex index");
      if (v < 0 || v >= nv) {
        in.fail("vertex index " + std::to_string(v) + " out of range [0, " +
                std::to_string(nv - 1) + "]");
      }
      face.vertices.push_back(static_cast<std::uint32_t>(v));
    }
    // A list that wrapped onto the next line must end with it: tokens left there mean the
    // face was short of indices and took the next face's (the error belongs on its line,
    // not at the end of the file where the counts finally disagree).
    if (in.line() != face.line && in.has_token())
      throw InputError(name, face.line,
                       "face " + std::to_string(f) + " has fewer than its " + std::to_string(k) +
                           " vertex indices on its line; the list ran onto line " +
                           std::to_string(in.line()) + ", which holds more (" +
                           quote_token(in.peek()) + " is left over)");
    mesh.faces.push_back(std::move(face));
  }
  if (in.next_record()) {
    in.fail("unexpected content after the last face: " + quote_token(in.peek()));
  }
  return mesh;
}

// ---------------------------------------------------------------------------------
// STL.

bool starts_with_solid(std::string_view data) {
  std::size_t i = 0;
  while (i < data.size() && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  return data.size() - i >= 5 && iequals(data.substr(i, 5), "solid");
}

bool contains_text(std::string_view data, std::string_view word) {
  const std::string_view head = data.substr(0, std::min<std::size_t>(data.size(), 1 << 12));
  for (std::size_t i = 0; i + word.size() <= head.size(); ++i) {
    if (iequals(head.substr(i, word.size()), word)) return true;
  }
  return false;
}

void expect_keyword(TextScanner& in, std::string_view word) {
  std::string quoted = "'";  // (not "'" + std::string: GCC 12 -Wrestrict false positive)
  quoted += word;
  quoted += '\'';
  const std::string_view t = in.token_continued(quoted);
  if (!iequals(t, word)) {
    in.fail("expected '" + std::string(word) + "', found " + quote_token(t));
  }
}

SurfaceMesh parse_stl_ascii(TextScanner& in, const std::string& name) {
  SurfaceMesh mesh;
  mesh.source = name;
  mesh.index_base = -1;
  mesh.vertices.reserve(in.size() / 64);
  mesh.faces.reserve(in.size() / 200);
  in.expect_record("'solid'");
  bool in_solid = false;
  for (;;) {
    if (!in.has_token() && !in.next_record()) break;
    const std::string_view t = in.token("a keyword");
    if (!in_solid) {
      if (!iequals(t, "solid")) in.fail("expected 'solid', found " + quote_token(t));
      in_solid = true;
      while (in.has_token()) in.token("the solid name");  // the name is the rest of the line
      continue;
    }
    if (iequals(t, "endsolid")) {
      in_solid = false;
      while (in.has_token()) in.token("the solid name");
      continue;
    }
    if (!iequals(t, "facet")) {
      in.fail("expected 'facet' or 'endsolid', found " + quote_token(t));
    }
    SurfaceMesh::Face face;
    face.line = in.line();
    expect_keyword(in, "normal");
    for (int k = 0; k < 3; ++k) in.real_continued("a normal coordinate");
    expect_keyword(in, "outer");
    expect_keyword(in, "loop");
    for (;;) {
      const std::string_view w = in.token_continued("'vertex' or 'endloop'");
      if (iequals(w, "endloop")) break;
      if (!iequals(w, "vertex")) {
        in.fail("expected 'vertex' or 'endloop', found " + quote_token(w));
      }
      PlcInput::Point p;
      for (int k = 0; k < 3; ++k) p[k] = in.real_continued("a vertex coordinate");
      face.vertices.push_back(static_cast<std::uint32_t>(mesh.vertices.size()));
      mesh.vertices.push_back(p);
      mesh.vertex_lines.push_back(in.line());
      if (mesh.vertices.size() > static_cast<std::size_t>(kMaxCount)) in.fail("too many vertices");
    }
    check_face_size(in, static_cast<std::int64_t>(face.vertices.size()));
    expect_keyword(in, "endfacet");
    mesh.faces.push_back(std::move(face));
  }
  if (in_solid) in.fail("unexpected end of file, expected 'endsolid'");
  return mesh;
}

float read_float_le(const char* p) {
  std::uint32_t bits;
  std::memcpy(&bits, p, 4);
  if constexpr (std::endian::native == std::endian::big) {
    bits = (bits >> 24) | ((bits >> 8) & 0xff00u) | ((bits << 8) & 0xff0000u) | (bits << 24);
  }
  return std::bit_cast<float>(bits);
}

std::uint32_t read_u32_le(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return std::uint32_t(u[0]) | std::uint32_t(u[1]) << 8 | std::uint32_t(u[2]) << 16 |
         std::uint32_t(u[3]) << 24;
}

// Facet f of a binary STL: its 50-byte record.
void add_binary_facet(SurfaceMesh& mesh, const char* record, std::uint32_t f,
                      const std::string& name) {
  SurfaceMesh::Face face;
  for (int v = 0; v < 3; ++v) {
    PlcInput::Point p;
    for (int k = 0; k < 3; ++k) {
      const float x = read_float_le(record + 12 + 12 * v + 4 * k);
      if (!std::isfinite(x)) {
        throw InputError(name, 0,
                         "binary STL facet " + std::to_string(f) + " (byte offset " +
                             std::to_string(84 + 50 * std::size_t(f)) + "): vertex " +
                             std::to_string(v) + " has a " + (std::isnan(x) ? "NaN" : "infinite") +
                             " coordinate");
      }
      p[k] = x;
    }
    face.vertices.push_back(static_cast<std::uint32_t>(mesh.vertices.size()));
    mesh.vertices.push_back(p);
  }
  mesh.faces.push_back(std::move(face));
}

SurfaceMesh binary_stl_mesh(const std::string& name, std::uint32_t n) {
  SurfaceMesh mesh;
  mesh.source = name;
  mesh.index_base = -1;
  mesh.vertices.reserve(3 * std::size_t(n));
  mesh.vertex_lines.assign(3 * std::size_t(n), 0);
  mesh.faces.reserve(n);
  return mesh;
}

SurfaceMesh parse_stl_binary(std::string_view data, const std::string& name) {
  const std::uint32_t n = read_u32_le(data.data() + 80);
  SurfaceMesh mesh = binary_stl_mesh(name, n);
  for (std::uint32_t f = 0; f < n; ++f)
    add_binary_facet(mesh, data.data() + 84 + 50 * std::size_t(f), f, name);
  return mesh;
}

// The same, streamed from the file in chunks of whole records (its size is 84 + 50 n).
SurfaceMesh read_stl_binary(detail::InputFile& file, std::uint32_t n) {
  SurfaceMesh mesh = binary_stl_mesh(file.path(), n);
  std::vector<char> chunk(50 * 4096);
  std::size_t skipped = 0;
  while (skipped < 84) {
    const std::size_t got = file.read(chunk.data(), 84 - skipped);
    if (got == 0) throw InputError(file.path(), 0, "the file shrank while it was read");
    skipped += got;
  }
  for (std::uint32_t f = 0; f < n;) {
    const std::size_t want = 50 * std::min<std::size_t>(4096, n - f);
    std::size_t have = 0;
    while (have < want) {
      const std::size_t got = file.read(chunk.data() + have, want - have);
      if (got == 0) throw InputError(file.path(), 0, "the file shrank while it was read");
      have += got;
    }
    for (std::size_t r = 0; r < want / 50; ++r, ++f)
      add_binary_facet(mesh, chunk.data() + 50 * r, f, file.path());
  }
  return mesh;
}

// ---------------------------------------------------------------------------------
// OBJ: "v x y z [w]" and "f a b c ..." with a, a/t, a/t/n or a//n; 1-based, negative
// indices relative to the vertices read so far. Every other statement is ignored.

SurfaceMesh parse_obj_text(TextScanner& in, const std::string& name) {
  SurfaceMesh mesh;
  mesh.source = name;
  mesh.index_base = 1;
  std::vector<std::int64_t> raw;  // 0-based ids of positive references, checked at the end
  std::vector<int> raw_lines;
  while (in.next_record()) {
    const std::string_view t = in.token("a statement");
    if (t == "v") {
      PlcInput::Point p;
      for (int k = 0; k < 3; ++k) p[k] = in.real("a vertex coordinate");
      while (in.has_token()) in.real("a vertex weight or colour");
      mesh.vertices.push_back(p);
      mesh.vertex_lines.push_back(in.line());
      if (mesh.vertices.size() > static_cast<std::size_t>(kMaxCount)) in.fail("too many vertices");
    } else if (t == "f" || t == "fo") {
      SurfaceMesh::Face face;
      face.line = in.line();
      while (in.has_token()) {
        const std::string_view ref = in.token("a vertex reference");
        const std::string_view index = ref.substr(0, ref.find('/'));
        const std::int64_t v = in.parse_integer(index, "a vertex index");
        const auto count = static_cast<std::int64_t>(mesh.vertices.size());
        std::int64_t id = 0;
        if (v > 0) {
          id = v - 1;
          raw.push_back(id);
          raw_lines.push_back(in.line());
        } else if (v < 0) {
          id = count + v;
          if (id < 0) {
            in.fail("relative vertex index " + std::to_string(v) + " reaches before the first vertex (" +
                    std::to_string(count) + " vertices so far)");
          }
        } else {
          in.fail("vertex index 0 (OBJ indices start at 1)");
        }
        face.vertices.push_back(static_cast<std::uint32_t>(std::min<std::int64_t>(id, kMaxCount)));
      }
      check_face_size(in, static_cast<std::int64_t>(face.vertices.size()));
      mesh.faces.push_back(std::move(face));
    }
    // Anything else (vt, vn, g, o, s, usemtl, mtllib, l, p, ...) is ignored.
  }
  check_face_indices(mesh, name, raw, raw_lines, 1);
  return mesh;
}

// ---------------------------------------------------------------------------------
// Medit .mesh (ASCII): keyword sections; Vertices, Triangles and Quadrilaterals are read,
// the others (Edges, Corners, Ridges, Tetrahedra, ...) skipped.

// Numbers per entry of the Medit sections sharpmesh skips (0: unknown).
int medit_record_size(std::string_view keyword) {
  static constexpr std::pair<std::string_view, int> kSizes[] = {
      {"Edges", 3},          {"Corners", 1},          {"Ridges", 1},
      {"RequiredVertices", 1}, {"RequiredEdges", 1},  {"RequiredTriangles", 1},
      {"RequiredQuadrilaterals", 1}, {"Tetrahedra", 5}, {"Prisms", 7},
      {"Pyramids", 6},       {"Hexahedra", 9},        {"Normals", 3},
      {"NormalAtVertices", 2}, {"Tangents", 3},       {"TangentAtVertices", 2},
      {"TangentAtEdges", 3}, {"Identifier", 0}, {"Geometry", 0}};
  for (const auto& [name, size] : kSizes) {
    if (iequals(keyword, name)) return size;
  }
  return 0;
}

SurfaceMesh parse_medit_text(TextScanner& in, const std::string& name) {
  SurfaceMesh mesh;
  mesh.source = name;
  mesh.index_base = 1;
  std::vector<std::int64_t> raw;
  std::vector<int> raw_lines;
  bool have_vertices = false;
  bool ended = false;
  std::set<std::string> warned;  // unknown keywords reported
  auto next_token = [&]() -> std::string_view {  // across lines; empty at end of file
    while (!in.has_token()) {
      if (!in.next_record()) return {};
    }
    return in.peek();
  };
  while (!ended) {
    const std::string_view t = next_token();
    if (t.empty()) break;
    in.token("a keyword");
    if (!is_keyword(t)) in.fail("expected a keyword, found " + quote_token(t));
    if (iequals(t, "MeshVersionFormatted")) {
      const std::int64_t version = in.integer_continued("the mesh version");
      if (version < 1 || version > 4) in.fail("unsupported mesh version " + std::to_string(version));
    } else if (iequals(t, "Dimension")) {
      const std::int64_t d = in.integer_continued("the dimension");
      if (d != 3) in.fail("dimension must be 3, found " + std::to_string(d));
    } else if (iequals(t, "Vertices")) {
      if (have_vertices) in.fail("a second Vertices section");
      have_vertices = true;
      const std::int64_t n = read_count(in, "number of vertices", true);
      mesh.vertices.reserve(capped_reserve(static_cast<std::uint64_t>(n), in.size(), 8));
      mesh.vertex_lines.reserve(mesh.vertices.capacity());
      for (std::int64_t i = 0; i < n; ++i) {
        PlcInput::Point p;
        for (int k = 0; k < 3; ++k) p[k] = in.real_continued("a vertex coordinate");
        mesh.vertex_lines.push_back(in.line());
        in.integer_continued("a vertex reference");
        mesh.vertices.push_back(p);
      }
    } else if (iequals(t, "Triangles") || iequals(t, "Quadrilaterals")) {
      const int k = iequals(t, "Triangles") ? 3 : 4;
      const std::int64_t n = read_count(in, "number of faces", true);
      mesh.faces.reserve(mesh.faces.size() +
                         capped_reserve(static_cast<std::uint64_t>(n), in.size(), 2 * k + 2));
      for (std::int64_t i = 0; i < n; ++i) {
        SurfaceMesh::Face face;
        for (int j = 0; j < k; ++j) {
          const std::int64_t v = in.integer_continued("a face vertex index");
          if (j == 0) face.line = in.line();
          raw.push_back(v - 1);
          raw_lines.push_back(in.line());
          face.vertices.push_back(
              static_cast<std::uint32_t>(std::clamp<std::int64_t>(v - 1, 0, kMaxCount)));
        }
        const std::int64_t ref = in.integer_continued("a face reference");
        if (ref < std::numeric_limits<int>::min() || ref > std::numeric_limits<int>::max()) {
          in.fail("face reference " + std::to_string(ref) + " out of range");
        }
        face.marker = static_cast<int>(ref);
        mesh.faces.push_back(std::move(face));
      }
    } else if (iequals(t, "End")) {
      ended = true;
    } else if (const int size = medit_record_size(t); size > 0) {
      // A section we do not use, of known record size: numbers, checked and skipped.
      const std::int64_t n = read_count(in, "number of entries", true);
      for (std::int64_t i = 0; i < n * size; ++i) in.real_continued("a number");
    } else {
      // A section we do not know: skip its numbers up to the next keyword, saying so once
      // per keyword (Identifier and Geometry are known, and hold no mesh).
      const std::string keyword(t);
      if (!iequals(keyword, "Identifier") && !iequals(keyword, "Geometry") &&
          warned.insert(keyword).second)
        logger()->warn("{}:{}: unknown Medit section '{}' skipped (its numbers up to the next "
                       "keyword are ignored)",
                       name, in.line(), keyword);
      for (std::string_view u = next_token(); !u.empty() && !is_keyword(u); u = next_token()) {
        in.parse_real(u, "a number");
        in.token("a number");
      }
    }
  }
  if (!have_vertices) in.fail("no Vertices section");
  check_face_indices(mesh, name, raw, raw_lines, 1);
  return mesh;
}

}  // namespace

namespace {

// A file of `size` bytes beginning with `head` that is neither ASCII nor binary STL.
[[noreturn]] void refuse_stl(std::size_t size, std::string_view head, const std::string& name) {
  if (size >= 84 && head.size() >= 84) {
    const std::uint64_t n = read_u32_le(head.data() + 80);
    throw InputError(name, 0,
                     "binary STL of " + std::to_string(size) + " bytes does not match its " +
                         std::to_string(n) + " facets (expected 84 + 50 * " + std::to_string(n) +
                         " = " + std::to_string(84 + 50 * n) + " bytes)");
  }
  throw InputError(name, 0,
                   "not an STL file: " + std::to_string(size) +
                       " bytes, too short for a binary STL, and no ASCII 'solid ... facet'");
}

}  // namespace

SurfaceMesh parse_off(std::string_view data, const std::string& name) {
  TextScanner in(data, name);
  return parse_off_text(in, name);
}

SurfaceMesh parse_stl(std::string_view data, const std::string& name) {
  // Binary STL: an 80-byte header (which may itself begin with "solid"), a 32-bit facet
  // count and 50 bytes per facet; so a size of exactly 84 + 50 n decides it.
  if (data.size() >= 84) {
    const std::uint64_t n = read_u32_le(data.data() + 80);
    if (data.size() == 84 + 50 * n) return parse_stl_binary(data, name);
  }
  if (starts_with_solid(data) && (contains_text(data, "facet") || contains_text(data, "endsolid"))) {
    TextScanner in(data, name, '\n');  // no comments in STL
    return parse_stl_ascii(in, name);
  }
  refuse_stl(data.size(), data, name);
}

SurfaceMesh parse_obj(std::string_view data, const std::string& name) {
  TextScanner in(data, name);
  return parse_obj_text(in, name);
}

SurfaceMesh parse_medit(std::string_view data, const std::string& name) {
  TextScanner in(data, name);
  return parse_medit_text(in, name);
}

SurfaceMesh parse_surface(std::string_view data, const std::string& name, SurfaceFormat format) {
  switch (format) {
    case SurfaceFormat::off: return parse_off(data, name);
    case SurfaceFormat::stl: return parse_stl(data, name);
    case SurfaceFormat::obj: return parse_obj(data, name);
    case SurfaceFormat::medit: return parse_medit(data, name);
  }
  throw InputError(name, 0, "unknown surface format");
}

PlcInput parse_surface_input(std::string_view data, const std::string& name,
                             SurfaceFormat format, const ReadOptions& options,
                             SurfaceStats* stats) {
  return surface_to_plc(parse_surface(data, name, format), options, stats);
}

namespace {

// parse_surface on a file, streamed (TextScanner over the InputFile, binary STL by
// records), so that the file is never in memory whole.
SurfaceMesh read_surface_mesh(detail::InputFile& file, SurfaceFormat format) {
  const std::string& name = file.path();
  switch (format) {
    case SurfaceFormat::off: {
      TextScanner in(file);
      return parse_off_text(in, name);
    }
    case SurfaceFormat::obj: {
      TextScanner in(file);
      return parse_obj_text(in, name);
    }
    case SurfaceFormat::medit: {
      TextScanner in(file);
      return parse_medit_text(in, name);
    }
    case SurfaceFormat::stl: {
      // As parse_stl decides, from the size and the first 4 KiB.
      const std::string head = file.head(std::size_t{1} << 12);
      if (file.size() >= 84) {
        const std::uint64_t n = read_u32_le(head.data() + 80);
        if (file.size() == 84 + 50 * n) return read_stl_binary(file, static_cast<std::uint32_t>(n));
      }
      if (starts_with_solid(head) && (contains_text(head, "facet") || contains_text(head, "endsolid"))) {
        TextScanner in(file, '\n');
        return parse_stl_ascii(in, name);
      }
      refuse_stl(file.size(), head, name);
    }
  }
  throw InputError(name, 0, "unknown surface format");
}

}  // namespace

PlcInput read_surface(const std::string& path, SurfaceFormat format, const ReadOptions& options,
                      SurfaceStats* stats) {
  detail::InputFile file(path);
  return surface_to_plc(read_surface_mesh(file, format), options, stats);
}

}  // namespace sharpmesh
