// SVG figures: every writer's output is well-formed XML (a small checker here, and
// Python's xml.etree when /usr/bin/python3 exists), panels hold exactly the triangles,
// collar simplices, bold edges and dots they were given — counted both from the data
// attributes and, independently, from the path geometry — all panels of a series share
// one scale, histograms have one bar per bin with heights proportional to the counts, and
// the stage chart carries the stage names and the numbers.
#include "sharpmesh/io/svg_figures.hpp"

#include <doctest/doctest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace sharpmesh;

namespace {

// ------------------------------------------------------------ a small XML checker

struct Element {
  std::string name;
  std::map<std::string, std::string> attr;  // values unescaped
  std::string text;                         // direct character data, unescaped
  std::vector<std::unique_ptr<Element>> children;
  std::string at(const std::string& key) const {
    auto it = attr.find(key);
    if (it == attr.end()) throw std::runtime_error("no attribute " + key + " on <" + name + ">");
    return it->second;
  }
};

// Parses a whole document: optional XML declaration, comments, exactly one root element.
// Throws std::runtime_error naming the offset of the first violation: unbalanced or
// mismatched tags, unquoted or duplicated attributes, a raw '<' or a bad '&' reference in
// text or attribute values, "--" inside a comment, anything after the root.
class XmlChecker {
 public:
  explicit XmlChecker(const std::string& s) : s_(s) {}

  std::unique_ptr<Element> document() {
    if (s_.compare(0, 5, "<?xml") == 0) {
      auto e = s_.find("?>");
      if (e == std::string::npos) fail("unterminated XML declaration");
      i_ = e + 2;
    }
    misc();
    if (i_ >= s_.size() || s_[i_] != '<') fail("no root element");
    auto root = element();
    misc();
    if (i_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("XML: " + what + " at offset " + std::to_string(i_));
  }
  static bool name_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' ||
           c == '.';
  }
  void spaces() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void misc() {  // whitespace and comments
    for (;;) {
      spaces();
      if (s_.compare(i_, 4, "<!--") == 0) comment();
      else return;
    }
  }
  void comment() {
    auto e = s_.find("-->", i_ + 4);
    if (e == std::string::npos) fail("unterminated comment");
    if (s_.substr(i_ + 4, e - i_ - 4).find("--") != std::string::npos) fail("'--' in a comment");
    i_ = e + 3;
  }
  std::string name() {
    std::size_t b = i_;
    if (i_ >= s_.size() || !(std::isalpha(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
      fail("bad name");
    while (i_ < s_.size() && name_char(s_[i_])) ++i_;
    return s_.substr(b, i_ - b);
  }
  // Unescapes character data up to `stop`, checking every reference.
  std::string chars(char stop, bool attribute) {
    std::string out;
    while (i_ < s_.size() && s_[i_] != stop) {
      char c = s_[i_];
      if (c == '<') {
        if (attribute) fail("raw '<' in an attribute value");
        break;
      }
      if (c == '&') {
        auto e = s_.find(';', i_);
        if (e == std::string::npos || e - i_ > 10) fail("unterminated reference");
        std::string ref = s_.substr(i_ + 1, e - i_ - 1);
        static const std::map<std::string, char> named{
            {"amp", '&'}, {"lt", '<'}, {"gt", '>'}, {"quot", '"'}, {"apos", '\''}};
        if (auto it = named.find(ref); it != named.end()) out += it->second;
        else if (ref.size() > 1 && ref[0] == '#') out += '?';  // numeric: accepted
        else fail("unknown reference &" + ref + ";");
        i_ = e + 1;
        continue;
      }
      out += c;
      ++i_;
    }
    return out;
  }
  std::unique_ptr<Element> element() {
    ++i_;  // '<'
    auto el = std::make_unique<Element>();
    el->name = name();
    for (;;) {
      std::size_t before = i_;
      spaces();
      if (i_ >= s_.size()) fail("unterminated tag");
      if (s_.compare(i_, 2, "/>") == 0) { i_ += 2; return el; }
      if (s_[i_] == '>') { ++i_; break; }
      if (before == i_) fail("attributes must be separated by spaces");
      std::string key = name();
      spaces();
      if (i_ >= s_.size() || s_[i_] != '=') fail("attribute " + key + " without '='");
      ++i_;
      spaces();
      if (i_ >= s_.size() || (s_[i_] != '"' && s_[i_] != '\'')) fail("unquoted attribute " + key);
      char q = s_[i_++];
      std::string value = chars(q, true);
      if (i_ >= s_.size()) fail("unterminated attribute value");
      ++i_;
      if (!el->attr.emplace(key, value).second) fail("duplicate attribute " + key);
    }
    for (;;) {
      el->text += chars('<', false);
      if (i_ >= s_.size()) fail("unclosed element <" + el->name + ">");
      if (s_.compare(i_, 4, "<!--") == 0) { comment(); continue; }
      if (s_.compare(i_, 2, "</") == 0) {
        i_ += 2;
        std::string closing = name();
        spaces();
        if (closing != el->name) fail("</" + closing + "> closes <" + el->name + ">");
        if (i_ >= s_.size() || s_[i_] != '>') fail("bad closing tag");
        ++i_;
        return el;
      }
      el->children.push_back(element());
    }
  }

  const std::string& s_;
  std::size_t i_ = 0;
};

std::unique_ptr<Element> parse(const std::string& svg) {
  auto root = XmlChecker(svg).document();
  REQUIRE(root->name == "svg");
  CHECK(root->at("xmlns") == "http://www.w3.org/2000/svg");
  return root;
}

void collect(const Element& e, const std::function<bool(const Element&)>& pred,
             std::vector<const Element*>& out) {
  if (pred(e)) out.push_back(&e);
  for (const auto& c : e.children) collect(*c, pred, out);
}

std::vector<const Element*> find_all(const Element& root, const std::string& name,
                                     const std::string& cls = "") {
  std::vector<const Element*> out;
  collect(root, [&](const Element& e) {
    if (e.name != name) return false;
    if (cls.empty()) return true;
    auto it = e.attr.find("class");
    return it != e.attr.end() && it->second == cls;
  }, out);
  return out;
}

// Independent check with Python's XML parser, when there is one.
void python_check(const std::string& svg) {
  if (::access("/usr/bin/python3", X_OK) != 0) return;
  auto path = std::filesystem::temp_directory_path() /
              ("svg_figures_test_" + std::to_string(::getpid()) + ".svg");
  { std::ofstream(path, std::ios::binary) << svg; }
  std::string cmd =
      "/usr/bin/python3 -c \"import sys, xml.etree.ElementTree as E; "
      "r = E.parse(sys.argv[1]).getroot(); "
      "sys.exit(0 if r.tag == '{http://www.w3.org/2000/svg}svg' else 3)\" '" +
      path.string() + "' 2>/dev/null";
  int rc = std::system(cmd.c_str());
  std::filesystem::remove(path);
  CHECK_MESSAGE(rc == 0, "xml.etree rejected the SVG");
}

// A path's d attribute as subpaths, each a list of (x, y) with its closing flag.
struct Subpath {
  std::vector<std::array<double, 2>> pts;
  bool closed = false;
  std::string commands;
};

std::vector<Subpath> subpaths(const std::string& d) {
  std::vector<Subpath> out;
  std::size_t i = 0;
  auto number = [&]() {
    while (i < d.size() && d[i] == ' ') ++i;
    std::size_t used = 0;
    double v = std::stod(d.substr(i, 32), &used);
    i += used;
    return v;
  };
  while (i < d.size()) {
    char c = d[i++];
    if (c == ' ') continue;
    if (c == 'M') {
      out.emplace_back();
      out.back().commands += c;
      double x = number();
      out.back().pts.push_back({x, number()});
      continue;
    }
    REQUIRE_MESSAGE(!out.empty(), "path does not start with M");
    auto& sp = out.back();
    const auto last = sp.pts.back();
    if (c == 'Z') { sp.closed = true; continue; }
    sp.commands += c;
    if (c == 'L') { double x = number(); sp.pts.push_back({x, number()}); }
    else if (c == 'h') sp.pts.push_back({last[0] + number(), last[1]});
    else if (c == 'v') sp.pts.push_back({last[0], last[1] + number()});
    else if (c == 'H') sp.pts.push_back({number(), last[1]});
    else if (c == 'V') sp.pts.push_back({last[0], number()});
    else FAIL("unexpected path command " << c);
  }
  return out;
}

// Subpaths of the panel's path of class `cls` (none when there is no such path).
std::vector<Subpath> panel_subpaths(const Element& panel, const std::string& cls) {
  auto paths = find_all(panel, "path", cls);
  REQUIRE(paths.size() <= 1);
  if (paths.empty()) return {};
  auto sp = subpaths(paths[0]->at("d"));
  CHECK(std::stoul(paths[0]->at("data-count")) == sp.size());
  return sp;
}

std::size_t count_triangles(const std::vector<Subpath>& sp) {
  std::size_t n = 0;
  for (const auto& s : sp) {
    CHECK(s.commands == "MLL");
    CHECK(s.pts.size() == 3);
    CHECK(s.closed);
    n += s.pts.size() == 3 && s.closed;
  }
  return n;
}

// Where output goes in tests that expect a throw (before anything is written).
std::ostream& sink() {
  static std::ostringstream s;
  s.str("");
  return s;
}

std::string to_svg(const std::function<void(std::ostream&)>& write) {
  std::ostringstream os;
  write(os);
  return os.str();
}

// A small face: the unit square with a centre point and a point on the bottom edge,
// 5 triangles inside (2 of them collar simplices), 2 outside (a strip to x = 1.5).
FaceDrawing small_face(const std::string& title = "1b") {
  FaceDrawing d;
  d.title = title;
  d.points = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.5, 0}, {1.5, 0}, {1.5, 1}};
  d.triangles = {{{0, 5, 4}, true, false},  {{5, 1, 4}, true, false}, {{1, 2, 4}, false, false},
                 {{2, 3, 4}, false, false}, {{3, 0, 4}, false, false}, {{1, 6, 7}, false, true},
                 {{1, 7, 2}, false, true}};
  d.bold_edges = {{0, 5}, {5, 1}, {1, 2}};
  d.point_kinds = {FigurePointKind::input, FigurePointKind::input, FigurePointKind::input,
                   FigurePointKind::input, FigurePointKind::steiner, FigurePointKind::collar,
                   FigurePointKind::none, FigurePointKind::none};
  return d;
}

// An n x n grid of squares, each split in two: 2 n^2 triangles, the first row collar.
FaceDrawing grid_face(int n) {
  FaceDrawing d;
  d.title = "3";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) d.points.push_back({i * 0.37, j * 0.37});
  auto v = [&](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      d.triangles.push_back({{v(i, j), v(i + 1, j), v(i + 1, j + 1)}, j == 0, false});
      d.triangles.push_back({{v(i, j), v(i + 1, j + 1), v(i, j + 1)}, j == 0, false});
    }
  for (int i = 0; i < n; ++i) d.bold_edges.push_back({v(i, 0), v(i + 1, 0)});
  return d;
}

double thin_width(const Element& panel) {
  auto paths = find_all(panel, "path", "triangles");
  REQUIRE(paths.size() == 1);
  return std::stod(paths[0]->at("stroke-width"));
}

}  // namespace

TEST_CASE("the XML checker itself rejects what is not well-formed") {
  for (const char* bad : {"<svg><g></svg>", "<svg a=1/>", "<svg a=\"1\" a=\"2\"/>",
                          "<svg>a < b</svg>", "<svg>a &b c</svg>", "<svg a=\"<\"/>",
                          "<svg/><svg/>", "<svg><!-- a -- b --></svg>", "<svg>"}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(XmlChecker(bad).document(), std::runtime_error);
  }
  CHECK_NOTHROW(XmlChecker("<?xml version=\"1.0\"?>\n<svg a='1' b=\"&lt;&amp;\"><!-- c --><g/>t</svg>\n").document());
}

TEST_CASE("a face panel: triangles, collar simplices, outside triangles, bold edges, dots") {
  const FaceDrawing d = small_face();
  const std::string svg = to_svg([&](std::ostream& os) { write_face_svg(d, os); });
  python_check(svg);
  auto root = parse(svg);
  auto panels = find_all(*root, "g", "panel");
  REQUIRE(panels.size() == 1);
  const Element& p = *panels[0];
  CHECK(p.at("data-triangles") == "5");
  CHECK(p.at("data-collar-triangles") == "2");
  CHECK(p.at("data-outside-triangles") == "2");
  CHECK(p.at("data-bold-edges") == "3");
  CHECK(p.at("data-vertices") == "8");
  CHECK(p.at("data-points") == "6");
  // Independently, from the geometry.
  CHECK(count_triangles(panel_subpaths(p, "triangles")) == 3);
  CHECK(count_triangles(panel_subpaths(p, "triangles-collar")) == 2);
  CHECK(count_triangles(panel_subpaths(p, "triangles-outside")) == 2);
  auto bold = panel_subpaths(p, "bold-edges");
  REQUIRE(bold.size() == 3);
  for (const auto& s : bold) CHECK((s.commands == "ML" && !s.closed));
  CHECK(panel_subpaths(p, "points-input").size() == 4);
  CHECK(panel_subpaths(p, "points-steiner").size() == 1);
  CHECK(panel_subpaths(p, "points-collar").size() == 1);
  for (const auto& dot : panel_subpaths(p, "points-input")) {  // zero-length, round caps
    CHECK(dot.commands == "Mh");
    CHECK(dot.pts[1] == dot.pts[0]);
  }
  // Caption: title, vertex and triangle counts.
  auto captions = find_all(p, "text", "caption");
  REQUIRE(captions.size() == 1);
  CHECK(captions[0]->text == "1b: 8 vertices, 5 triangles (2 collar)");
  // The mapping is uniform and flips y: the bold edge (0,0)-(1,0) and the edge (1,0)-(1,1)
  // of triangle {1,2,4} have the same px length; y = 1 lies above y = 0.
  const auto p0 = bold[0].pts[0];        // face (0,0)
  const auto p1 = bold[1].pts[1];        // face (1,0)
  const auto p2 = bold[2].pts[1];        // face (1,1)
  CHECK(p1[1] == doctest::Approx(p0[1]));
  CHECK(p2[0] == doctest::Approx(p1[0]));
  CHECK(p2[1] < p1[1]);
  CHECK(p1[0] - p0[0] == doctest::Approx(p1[1] - p2[1]).epsilon(1e-3));
  // Inside the drawing: non-negative coordinates within the declared size.
  const double W = std::stod(root->at("width")), H = std::stod(root->at("height"));
  for (const auto* path : find_all(p, "path"))
    for (const auto& s : subpaths(path->at("d")))
      for (const auto& q : s.pts) {
        CHECK(q[0] >= 0); CHECK(q[0] <= W);
        CHECK(q[1] >= 0); CHECK(q[1] <= H);
      }
}

TEST_CASE("outside triangles can be left out; a face without kinds draws no dots") {
  FaceDrawing d = small_face();
  d.point_kinds.clear();
  FaceSvgOptions o;
  o.draw_outside = false;
  auto root = parse(to_svg([&](std::ostream& os) { write_face_svg(d, os, o); }));
  auto panels = find_all(*root, "g", "panel");
  REQUIRE(panels.size() == 1);
  CHECK(panels[0]->at("data-outside-triangles") == "0");
  CHECK(panels[0]->at("data-triangles") == "5");
  CHECK(panel_subpaths(*panels[0], "triangles-outside").empty());
  CHECK(panels[0]->at("data-points") == "0");
  CHECK(panel_subpaths(*panels[0], "points-input").empty());
}

TEST_CASE("titles are escaped") {
  FaceDrawing d = small_face("a<b & \"c\" 'd' -- e>");
  const std::string svg = to_svg([&](std::ostream& os) { write_face_svg(d, os); });
  python_check(svg);
  CHECK(svg.find("a<b") == std::string::npos);
  auto root = parse(svg);
  auto panels = find_all(*root, "g", "panel");
  REQUIRE(panels.size() == 1);
  CHECK(panels[0]->at("data-title") == d.title);
  auto captions = find_all(*panels[0], "text", "caption");
  REQUIRE(captions.size() == 1);
  CHECK(captions[0]->text.rfind(d.title + ": ", 0) == 0);
  CHECK(svg_escape("<&>\"'") == "&lt;&amp;&gt;&quot;&apos;");
}

TEST_CASE("a series of stages: one panel per stage, all at the same scale, in rows") {
  const std::vector<std::string> stages{"0", "1a", "1b", "2a", "2b", "2c", "3"};
  std::vector<FaceDrawing> series;
  for (std::size_t s = 0; s < stages.size(); ++s) {
    FaceDrawing d = small_face(stages[s]);
    // Later stages refine: keep the square, add s extra points near the centre (not in
    // any triangle) so vertex counts differ; the first stage has no collar.
    for (std::size_t k = 0; k < s; ++k) d.points.push_back({0.4 + 0.02 * k, 0.6});
    d.point_kinds.resize(d.points.size(), FigurePointKind::steiner);
    if (s == 0) for (auto& t : d.triangles) t.collar = false;
    series.push_back(d);
  }
  const std::string svg = to_svg([&](std::ostream& os) { write_face_series_svg(series, os, 4); });
  python_check(svg);
  auto root = parse(svg);
  auto panels = find_all(*root, "g", "panel");
  REQUIRE(panels.size() == stages.size());
  std::vector<std::array<double, 2>> origin, unit;
  for (std::size_t s = 0; s < stages.size(); ++s) {
    const Element& p = *panels[s];
    CHECK(p.at("data-title") == stages[s]);
    CHECK(p.at("data-triangles") == "5");
    CHECK(p.at("data-collar-triangles") == (s == 0 ? "0" : "2"));
    auto captions = find_all(p, "text", "caption");
    REQUIRE(captions.size() == 1);
    CHECK(captions[0]->text == stages[s] + ": " + std::to_string(8 + s) + " vertices, 5 triangles" +
                                   (s == 0 ? "" : " (2 collar)"));
    auto bold = panel_subpaths(p, "bold-edges");
    REQUIRE(bold.size() == 3);
    origin.push_back(bold[0].pts[0]);                                  // face (0,0)
    unit.push_back({bold[1].pts[1][0] - bold[0].pts[0][0],             // px per unit in x
                    bold[1].pts[1][1] - bold[2].pts[1][1]});           // and in y
  }
  for (std::size_t s = 1; s < stages.size(); ++s) {
    CHECK(unit[s][0] == doctest::Approx(unit[0][0]));
    CHECK(unit[s][1] == doctest::Approx(unit[0][1]));
  }
  // 4 columns: panels 0..3 in the first row, 4..6 in the second, same column offsets.
  for (std::size_t s = 1; s < 4; ++s) {
    CHECK(origin[s][1] == doctest::Approx(origin[0][1]));
    CHECK(origin[s][0] > origin[s - 1][0]);
  }
  for (std::size_t s = 4; s < stages.size(); ++s) {
    CHECK(origin[s][0] == doctest::Approx(origin[s - 4][0]));
    CHECK(origin[s][1] > origin[0][1]);
  }
  CHECK_THROWS_AS(write_face_series_svg(series, sink(), 0), std::invalid_argument);
}

TEST_CASE("100,000 triangles: one path per style, small file, thin but visible strokes") {
  const FaceDrawing big = grid_face(224);  // 100,352 triangles
  const FaceDrawing few = grid_face(2);    // 8 triangles
  const std::string svg = to_svg([&](std::ostream& os) { write_face_svg(big, os); });
  auto root = parse(svg);
  auto panels = find_all(*root, "g", "panel");
  REQUIRE(panels.size() == 1);
  const Element& p = *panels[0];
  CHECK(p.at("data-triangles") == "100352");
  CHECK(p.at("data-collar-triangles") == std::to_string(2 * 224));
  CHECK(count_triangles(panel_subpaths(p, "triangles")) == 100352 - 2 * 224);
  CHECK(count_triangles(panel_subpaths(p, "triangles-collar")) == 2 * 224);
  CHECK(panel_subpaths(p, "bold-edges").size() == 224);
  CHECK(find_all(p, "path").size() == 3);  // triangles, collar, bold edges
  CHECK(svg.find("<!-- panel: 100352 triangles (448 collar)") != std::string::npos);
  CHECK(svg.size() < 45u * 100352);  // a few bytes per coordinate
  const double w_big = thin_width(p);
  auto root_few = parse(to_svg([&](std::ostream& os) { write_face_svg(few, os); }));
  const double w_few = thin_width(*find_all(*root_few, "g", "panel")[0]);
  CHECK(w_big >= 0.04);
  CHECK(w_big <= 0.3);
  CHECK(w_few >= 0.8);
  CHECK(w_few <= 1.0);
}

TEST_CASE("malformed face drawings are refused") {
  FaceDrawing d = small_face();
  d.triangles[3].v[1] = 8;
  CHECK_THROWS_AS(write_face_svg(d, sink()), std::invalid_argument);
  d = small_face();
  d.bold_edges.push_back({0, 99});
  CHECK_THROWS_AS(write_face_svg(d, sink()), std::invalid_argument);
  d = small_face();
  d.point_kinds.pop_back();
  CHECK_THROWS_AS(write_face_svg(d, sink()), std::invalid_argument);
  d = small_face();
  d.points[2][1] = std::nan("");
  CHECK_THROWS_AS(write_face_svg(d, sink()), std::invalid_argument);
  // Degenerate but valid: no points at all, or all points on a line.
  CHECK_NOTHROW(parse(to_svg([&](std::ostream& os) { write_face_svg(FaceDrawing{}, os); })));
  FaceDrawing line;
  line.points = {{0, 0}, {1, 0}, {3, 0}};
  line.bold_edges = {{0, 2}};
  CHECK_NOTHROW(parse(to_svg([&](std::ostream& os) { write_face_svg(line, os); })));
}

TEST_CASE("histogram: one bar per bin, heights proportional to counts, marker at kappa") {
  HistogramBins bins;
  for (int i = 0; i <= 20; ++i) bins.edges.push_back(0.5 + 0.1 * i);
  for (int i = 0; i < 20; ++i) bins.counts.push_back(static_cast<std::uint64_t>((i * 37) % 11) * 100);
  HistogramOptions o;
  o.marker = 2.0;
  o.marker_label = "κ = 2 <max>";
  const std::string svg = to_svg([&](std::ostream& os) {
    write_histogram_svg("Radius-edge ratio & more", bins, "radius-edge ratio", os, o);
  });
  python_check(svg);
  auto root = parse(svg);
  auto bars = find_all(*root, "rect", "bar");
  REQUIRE(bars.size() == 20);
  auto hist = find_all(*root, "g", "histogram");
  REQUIRE(hist.size() == 1);
  CHECK(hist[0]->at("data-bars") == "20");
  std::uint64_t max_count = 0;
  for (auto c : bins.counts) max_count = std::max(max_count, c);
  double max_h = 0;
  for (const auto* b : bars) max_h = std::max(max_h, std::stod(b->at("height")));
  REQUIRE(max_h > 0);
  for (std::size_t i = 0; i < 20; ++i) {
    CHECK(std::stoull(bars[i]->at("data-count")) == bins.counts[i]);
    CHECK(std::stod(bars[i]->at("height")) ==
          doctest::Approx(max_h * static_cast<double>(bins.counts[i]) / static_cast<double>(max_count))
              .epsilon(1e-3));
    if (i > 0)  // bars side by side, left to right
      CHECK(std::stod(bars[i]->at("x")) ==
            doctest::Approx(std::stod(bars[i - 1]->at("x")) + std::stod(bars[i - 1]->at("width"))).epsilon(1e-3));
  }
  auto marker = find_all(*root, "path", "marker");
  REQUIRE(marker.size() == 1);
  // The marker sits where the bin edge 2.0 is (edge 15 = left side of bar 15).
  CHECK(subpaths(marker[0]->at("d"))[0].pts[0][0] ==
        doctest::Approx(std::stod(bars[15]->at("x"))).epsilon(1e-3));
  auto label = find_all(*root, "text", "marker-label");
  REQUIRE(label.size() == 1);
  CHECK(label[0]->text == o.marker_label);
  auto titles = find_all(*root, "text", "title");
  REQUIRE(titles.size() == 1);
  CHECK(titles[0]->text == "Radius-edge ratio & more");
  auto xl = find_all(*root, "text", "x-label");
  REQUIRE(xl.size() == 1);
  CHECK(xl[0]->text == "radius-edge ratio");
}

TEST_CASE("histogram with log counts: heights grow with log(1 + count)") {
  HistogramBins bins{{0, 30, 60, 90, 120, 150, 180}, {0, 1, 9, 99, 999, 99999}};
  HistogramOptions o;
  o.log_counts = true;
  const std::string svg =
      to_svg([&](std::ostream& os) { write_histogram_svg("Dihedral angles", bins, "degrees", os, o); });
  python_check(svg);
  auto root = parse(svg);
  auto bars = find_all(*root, "rect", "bar");
  REQUIRE(bars.size() == 6);
  std::vector<double> h;
  for (const auto* b : bars) h.push_back(std::stod(b->at("height")));
  CHECK(h[0] == 0.0);
  // log10(1 + c) = log10 2, 1, 2, 3, 5: equal steps for 9 -> 99 -> 999.
  CHECK(h[3] == doctest::Approx(2 * h[2]).epsilon(0.01));
  CHECK(h[4] == doctest::Approx(3 * h[2]).epsilon(0.01));
  CHECK(h[5] == doctest::Approx(5 * h[2]).epsilon(0.01));
  CHECK(h[1] / h[2] == doctest::Approx(std::log10(2.0)).epsilon(0.01));
  CHECK(find_all(*root, "path", "marker").empty());
}

TEST_CASE("malformed histograms are refused") {
  CHECK_THROWS_AS(write_histogram_svg("t", HistogramBins{{0}, {}}, "x", sink()), std::invalid_argument);
  CHECK_THROWS_AS(write_histogram_svg("t", HistogramBins{{0, 1}, {1, 2}}, "x", sink()), std::invalid_argument);
  CHECK_THROWS_AS(write_histogram_svg("t", HistogramBins{{0, 1, 1}, {1, 2}}, "x", sink()), std::invalid_argument);
  CHECK_THROWS_AS(write_histogram_svg("t", HistogramBins{{0, INFINITY}, {1}}, "x", sink()), std::invalid_argument);
}

TEST_CASE("stage chart: one bar per stage and series, labelled with names and numbers") {
  const std::vector<std::string> stages{"0", "1a", "1b", "2a", "2b", "2c", "3"};
  const std::vector<std::uint64_t> ours{8, 56, 120, 340, 1290, 1322, 742103};
  StageChartOptions o;
  o.log_scale = true;
  o.second = ChartSeries{"Table 1 <paper>", {8, 60, 130, 300, 1200, 1300, 700000}};
  const std::string svg = to_svg([&](std::ostream& os) { write_stage_chart_svg(stages, ours, os, o); });
  python_check(svg);
  auto root = parse(svg);
  auto bars = find_all(*root, "rect", "bar");
  REQUIRE(bars.size() == 14);
  auto names = find_all(*root, "text", "stage");
  REQUIRE(names.size() == stages.size());
  for (std::size_t i = 0; i < stages.size(); ++i) CHECK(names[i]->text == stages[i]);
  auto values = find_all(*root, "text", "value");
  REQUIRE(values.size() == 14);
  std::size_t first = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const bool s0 = values[i]->at("data-series") == "0";
    const std::size_t stage = i / 2;
    const std::string number = std::to_string(s0 ? ours[stage] : o.second->values[stage]);
    CHECK(values[i]->at("data-value") == number);
    CHECK(bars[i]->at("data-value") == number);
    // The full number, or when too wide for the bar its compact form ("742.1k").
    if (values[i]->text != number) {
      CHECK(std::stoull(number) >= 1000);
      const std::string& t = values[i]->text;
      REQUIRE(!t.empty());
      const double scale = t.back() == 'k' ? 1e3 : t.back() == 'M' ? 1e6 : 0;
      CHECK(std::stod(t.substr(0, t.size() - 1)) * scale ==
            doctest::Approx(std::stod(number)).epsilon(1e-3));
    }
    CHECK(bars[i]->at("data-stage") == stages[stage]);
    first += s0;
  }
  CHECK(first == 7);
  auto legend = find_all(*root, "text", "legend");
  REQUIRE(legend.size() == 2);
  CHECK(legend[1]->text == "Table 1 <paper>");
  // Taller bars for more vertices (log scale keeps the order).
  CHECK(std::stod(bars[12]->at("height")) > std::stod(bars[10]->at("height")));

  // Linear scale, one series: heights proportional to the counts.
  auto root1 = parse(to_svg([&](std::ostream& os) { write_stage_chart_svg(stages, ours, os); }));
  auto bars1 = find_all(*root1, "rect", "bar");
  REQUIRE(bars1.size() == 7);
  CHECK(std::stod(bars1[6]->at("height")) / std::stod(bars1[4]->at("height")) ==
        doctest::Approx(742103.0 / 1290.0).epsilon(0.01));

  CHECK_THROWS_AS(write_stage_chart_svg(stages, {1, 2}, sink()), std::invalid_argument);
  CHECK_THROWS_AS(write_stage_chart_svg({}, {}, sink()), std::invalid_argument);
  StageChartOptions bad;
  bad.second = ChartSeries{"x", {1}};
  CHECK_THROWS_AS(write_stage_chart_svg(stages, ours, sink(), bad), std::invalid_argument);
}

TEST_CASE("the path overloads write the same bytes atomically") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("svg_figures_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const FaceDrawing d = small_face();
  write_face_svg(d, (dir / "face.svg").string());
  CHECK(slurp(dir / "face.svg") == to_svg([&](std::ostream& os) { write_face_svg(d, os); }));
  write_face_series_svg({d, d}, (dir / "series.svg").string(), 2);
  CHECK(slurp(dir / "series.svg") ==
        to_svg([&](std::ostream& os) { write_face_series_svg({d, d}, os, 2); }));
  HistogramBins bins{{1, 2, 3}, {4, 5}};
  write_histogram_svg("h", bins, "x", (dir / "h.svg").string());
  CHECK(slurp(dir / "h.svg") == to_svg([&](std::ostream& os) { write_histogram_svg("h", bins, "x", os); }));
  write_stage_chart_svg({"0", "1a"}, {3, 4}, (dir / "c.svg").string());
  CHECK(slurp(dir / "c.svg") ==
        to_svg([&](std::ostream& os) { write_stage_chart_svg({"0", "1a"}, {3, 4}, os); }));
  // A failing writer leaves the previous file in place.
  FaceDrawing broken = d;
  broken.triangles[0].v[0] = 1000;
  CHECK_THROWS_AS(write_face_svg(broken, (dir / "face.svg").string()), std::invalid_argument);
  CHECK(slurp(dir / "face.svg") == to_svg([&](std::ostream& os) { write_face_svg(d, os); }));
  std::error_code ec;
  fs::remove_all(dir, ec);
}
