// gmsh MSH 4.1 writer: every section parsed back; physical groups, entities, node
// classification and elements reproduce exactly the mesh written.
#include "sharpmesh/io/write_gmsh.hpp"

#include "tests/io/writer_fixture.hpp"

#include <doctest/doctest.h>

#include <map>
#include <set>
#include <sstream>
#include <tuple>

using namespace writer_test;
using sharpmesh::TetMesh;

namespace {

struct Entity {
  std::vector<double> box;  // 3 (point) or 6 doubles
  std::vector<long long> physicals;
  std::vector<long long> bounding;
};

struct Msh {
  std::map<std::pair<long long, long long>, std::string> names;  // (dim, tag) -> name
  std::map<std::pair<long long, long long>, Entity> entities;     // (dim, tag)
  std::map<long long, std::array<double, 3>> nodes;               // tag -> xyz
  std::map<long long, std::pair<long long, long long>> node_entity;
  // (dim, entity tag, element type, element tag, node tags)
  std::vector<std::tuple<long long, long long, long long, long long, std::vector<long long>>> elements;
};

class Tokens {
 public:
  explicit Tokens(const std::string& text) : is_(text) {}
  std::string word() {
    std::string w;
    REQUIRE((is_ >> w));
    return w;
  }
  long long integer() { return parse_int(word()); }
  double real() { return parse_double(word()); }
  void expect(const std::string& w) { REQUIRE(word() == w); }
  bool at_end() {
    std::string w;
    return !(is_ >> w);
  }

 private:
  std::istringstream is_;
};

Msh parse_msh(const std::string& text) {
  Tokens t(text);
  Msh m;
  t.expect("$MeshFormat");
  t.expect("4.1");
  t.expect("0");
  t.expect("8");
  t.expect("$EndMeshFormat");

  t.expect("$PhysicalNames");
  for (long long n = t.integer(); n > 0; --n) {
    const long long dim = t.integer(), tag = t.integer();
    std::string name = t.word();
    REQUIRE(name.size() >= 2);
    REQUIRE(name.front() == '"');
    REQUIRE(name.back() == '"');
    CHECK(m.names.emplace(std::pair{dim, tag}, name.substr(1, name.size() - 2)).second);
  }
  t.expect("$EndPhysicalNames");

  t.expect("$Entities");
  long long count[4];
  for (auto& c : count) c = t.integer();
  for (long long dim = 0; dim < 4; ++dim)
    for (long long i = 0; i < count[dim]; ++i) {
      const long long tag = t.integer();
      Entity e;
      for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) e.box.push_back(t.real());
      for (long long n = t.integer(); n > 0; --n) e.physicals.push_back(t.integer());
      if (dim > 0)
        for (long long n = t.integer(); n > 0; --n) e.bounding.push_back(t.integer());
      CHECK(m.entities.emplace(std::pair{dim, tag}, e).second);
    }
  t.expect("$EndEntities");

  t.expect("$Nodes");
  const long long blocks = t.integer(), num_nodes = t.integer(), min_tag = t.integer(),
                  max_tag = t.integer();
  for (long long b = 0; b < blocks; ++b) {
    const long long dim = t.integer(), tag = t.integer();
    CHECK(t.integer() == 0);  // not parametric
    const long long n = t.integer();
    CHECK(n > 0);
    CHECK(m.entities.count({dim, tag}) == 1);
    std::vector<long long> tags;
    for (long long i = 0; i < n; ++i) tags.push_back(t.integer());
    for (long long tg : tags) {
      std::array<double, 3> p{t.real(), t.real(), t.real()};
      CHECK(m.nodes.emplace(tg, p).second);
      m.node_entity[tg] = {dim, tag};
    }
  }
  CHECK(static_cast<long long>(m.nodes.size()) == num_nodes);
  if (num_nodes > 0) {
    CHECK(min_tag == m.nodes.begin()->first);
    CHECK(max_tag == m.nodes.rbegin()->first);
  }
  t.expect("$EndNodes");

  t.expect("$Elements");
  const long long eblocks = t.integer(), num_elements = t.integer(), min_e = t.integer(),
                  max_e = t.integer();
  std::set<long long> element_tags;
  for (long long b = 0; b < eblocks; ++b) {
    const long long dim = t.integer(), tag = t.integer(), type = t.integer(), n = t.integer();
    CHECK(m.entities.count({dim, tag}) == 1);
    const int per = type == 1 ? 2 : type == 2 ? 3 : type == 4 ? 4 : 0;
    REQUIRE(per != 0);
    CHECK(dim == (type == 1 ? 1 : type == 2 ? 2 : 3));
    for (long long i = 0; i < n; ++i) {
      const long long etag = t.integer();
      CHECK(element_tags.insert(etag).second);
      std::vector<long long> v;
      for (int k = 0; k < per; ++k) {
        v.push_back(t.integer());
        CHECK(m.nodes.count(v.back()) == 1);
      }
      m.elements.emplace_back(dim, tag, type, etag, v);
    }
  }
  CHECK(static_cast<long long>(element_tags.size()) == num_elements);
  if (num_elements > 0) {
    CHECK(min_e == 1);
    CHECK(max_e == num_elements);
    CHECK(*element_tags.rbegin() == num_elements);
  }
  t.expect("$EndElements");
  CHECK(t.at_end());
  return m;
}

std::string msh_of(const TetMesh& m) {
  std::ostringstream os;
  sharpmesh::write_gmsh(os, m);
  return os.str();
}

// The value an element's physical group stands for ("region_-4" -> -4), checking the name.
long long group_value(const Msh& f, long long dim, long long entity, const std::string& prefix) {
  const auto& e = f.entities.at({dim, entity});
  REQUIRE(e.physicals.size() == 1);
  const std::string& name = f.names.at({dim, e.physicals[0]});
  REQUIRE(name.rfind(prefix, 0) == 0);
  return parse_int(name.substr(prefix.size()));
}

template <std::size_t N>
std::vector<long long> one_based(const std::array<std::uint32_t, N>& v) {
  std::vector<long long> out;
  for (auto x : v) out.push_back(x + 1);
  return out;
}

void check_round_trip(const TetMesh& m) {
  const Msh f = parse_msh(msh_of(m));

  // Nodes: every point once, tag = index + 1, coordinates bit-exact.
  REQUIRE(f.nodes.size() == m.points.size());
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const auto& p = f.nodes.at(static_cast<long long>(i) + 1);
    for (int k = 0; k < 3; ++k) CHECK(same_bits(p[k], m.points[i][k]));
  }

  // Elements: the same multisets of (vertices in order, value) per kind.
  using Key = std::pair<std::vector<long long>, long long>;
  std::multiset<Key> want[3], got[3];
  for (const auto& e : m.edges) want[0].insert({one_based(e.v), e.marker});
  for (const auto& fc : m.faces) want[1].insert({one_based(fc.v), fc.marker});
  for (std::size_t i = 0; i < m.tets.size(); ++i)
    want[2].insert({one_based(m.tets[i]), m.tet_region.empty() ? 0 : m.tet_region[i]});
  const char* prefix[3] = {"segment_", "face_", "region_"};
  for (const auto& [dim, entity, type, tag, v] : f.elements)
    got[dim - 1].insert({v, group_value(f, dim, entity, prefix[dim - 1])});
  for (int d = 0; d < 3; ++d) CHECK(got[d] == want[d]);

  // Physical groups: one per distinct value, tags 1.. in increasing order of the value,
  // each with exactly one entity of the same tag.
  std::set<long long> values[3];
  for (const auto& e : m.edges) values[0].insert(e.marker);
  for (const auto& fc : m.faces) values[1].insert(fc.marker);
  for (std::size_t i = 0; i < m.tets.size(); ++i)
    values[2].insert(m.tet_region.empty() ? 0 : m.tet_region[i]);
  std::size_t num_names = 0;
  for (int d = 0; d < 3; ++d) {
    long long tag = 1;
    for (long long value : values[d]) {
      CHECK(f.names.at({d + 1, tag}) == prefix[d] + std::to_string(value));
      const auto& e = f.entities.at({d + 1, tag});
      CHECK(e.physicals == std::vector<long long>{tag});
      ++tag;
    }
    num_names += values[d].size();
  }
  CHECK(f.names.size() == num_names);

  // Entity bounding boxes enclose exactly their elements' nodes.
  for (const auto& [key, e] : f.entities) {
    if (key.first == 0) continue;
    std::array<double, 6> box = {1e308, 1e308, 1e308, -1e308, -1e308, -1e308};
    for (const auto& [dim, entity, type, tag, v] : f.elements)
      if (dim == key.first && entity == key.second)
        for (long long n : v)
          for (int k = 0; k < 3; ++k) {
            box[k] = std::min(box[k], f.nodes.at(n)[k]);
            box[3 + k] = std::max(box[3 + k], f.nodes.at(n)[k]);
          }
    for (int k = 0; k < 6; ++k) CHECK(same_bits(e.box[k], box[k]));
  }

  // Node classification: on the entity of the first edge, else face, else tet holding
  // the node; a node in no element has a point entity of its own at its coordinates.
  std::map<long long, std::pair<long long, long long>> expect;
  for (int d = 0; d < 3; ++d) {
    // Element i of dimension d+1 belongs to the group of its value.
    auto value_of = [&](std::size_t i) -> long long {
      if (d == 0) return m.edges[i].marker;
      if (d == 1) return m.faces[i].marker;
      return m.tet_region.empty() ? 0 : m.tet_region[i];
    };
    auto vertices_of = [&](std::size_t i) {
      if (d == 0) return std::vector<long long>(one_based(m.edges[i].v));
      if (d == 1) return std::vector<long long>(one_based(m.faces[i].v));
      return std::vector<long long>(one_based(m.tets[i]));
    };
    const std::size_t n = d == 0 ? m.edges.size() : d == 1 ? m.faces.size() : m.tets.size();
    for (std::size_t i = 0; i < n; ++i) {
      const long long tag = 1 + std::distance(values[d].begin(), values[d].find(value_of(i)));
      for (long long node : vertices_of(i)) expect.emplace(node, std::pair{d + 1LL, tag});
    }
  }
  std::size_t isolated = 0;
  for (const auto& [node, where] : f.node_entity) {
    if (auto it = expect.find(node); it != expect.end()) {
      CHECK(where == it->second);
    } else {
      ++isolated;
      CHECK(where.first == 0);
      const auto& e = f.entities.at(where);
      CHECK(e.physicals.empty());
      for (int k = 0; k < 3; ++k) CHECK(same_bits(e.box[k], f.nodes.at(node)[k]));
    }
  }
  std::size_t point_entities = 0;
  for (const auto& [key, e] : f.entities) point_entities += key.first == 0 ? 1 : 0;
  CHECK(point_entities == isolated);
}

}  // namespace

TEST_CASE(".msh 4.1: the full test mesh round-trips (names, entities, nodes, elements)") {
  const TetMesh m = cube_mesh();
  check_round_trip(m);
  const Msh f = parse_msh(msh_of(m));
  CHECK(f.names.at({3, 1}) == "region_-4");
  CHECK(f.names.at({3, 2}) == "region_7");
  CHECK(f.names.at({2, 6}) == "face_5");
  CHECK(f.node_entity.at(9) == std::pair{0LL, 1LL});  // point 8 is in no element
  CHECK(f.node_entity.at(1).first == 1);               // the box corners lie on edges
}

TEST_CASE(".msh without regions: one volume 'region_0'; without faces and edges: tets only") {
  check_round_trip(bare_cube_mesh());
  TetMesh tets_only = cube_mesh();
  tets_only.faces.clear();
  tets_only.edges.clear();
  check_round_trip(tets_only);
  const Msh f = parse_msh(msh_of(tets_only));
  CHECK(f.node_entity.at(1).first == 3);
  CHECK(parse_msh(msh_of(bare_cube_mesh())).names.at({3, 1}) == "region_0");
  check_round_trip(TetMesh{});
}

TEST_CASE("write_gmsh to a file writes exactly the stream content") {
  const TetMesh m = cube_mesh();
  TempDir dir("gmsh");
  sharpmesh::write_gmsh(m, dir / "a.msh");
  CHECK(entries(dir.path()) == std::vector<std::string>{"a.msh"});
  CHECK(read_file(dir / "a.msh") == msh_of(m));
}
