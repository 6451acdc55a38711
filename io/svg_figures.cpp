// Hand-written SVG figures (io/svg_figures.hpp, docs/figures.md). Coordinates are mapped
// to px here (uniform scale, y flipped), so stroke widths are plain px and can be chosen
// from the triangle density: readable for 10 triangles and for 100,000.
#include "sharpmesh/io/svg_figures.hpp"

#include "sharpmesh/io/atomic_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>
#include <string_view>

namespace sharpmesh {

namespace {

// ---------------------------------------------------------------- text output helpers

// Appends numbers locale-independently (std::to_chars).
void put_fixed(std::string& out, double v, int decimals) {
  char buf[64];
  if (v == 0.0 || std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;  // no "-0.00"
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  std::string_view s(buf, static_cast<std::size_t>(r.ptr - buf));
  if (decimals > 0) {  // trim trailing zeros: "12.50" -> "12.5", "3.00" -> "3"
    while (!s.empty() && s.back() == '0') s.remove_suffix(1);
    if (!s.empty() && s.back() == '.') s.remove_suffix(1);
  }
  out.append(s);
}

std::string fixed(double v, int decimals = 2) {
  std::string s;
  put_fixed(s, v, decimals);
  return s;
}

// A tick or marker value for people: at most `digits` significant digits.
std::string general(double v, int digits = 4) {
  if (std::abs(v) < 1e-12) return "0";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  return std::string(buf, r.ptr);
}

void flush(std::ostream& os, const std::string& text) {
  os.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!os) throw std::runtime_error("SVG figure: writing the stream failed");
}

void open_svg(std::string& out, double width, double height) {
  out += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"";
  out += fixed(width, 0) + "\" height=\"" + fixed(height, 0) + "\" viewBox=\"0 0 ";
  out += fixed(width, 0) + " " + fixed(height, 0) + "\" font-family=\"Helvetica, Arial, sans-serif\">\n";
  out += "<rect x=\"0\" y=\"0\" width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
}

void text(std::string& out, double x, double y, const std::string& content, double size,
          const char* anchor = "start", const char* extra = "") {
  out += "<text x=\"" + fixed(x, 1) + "\" y=\"" + fixed(y, 1) + "\" font-size=\"" +
         fixed(size, 1) + "\" text-anchor=\"" + anchor + "\"" + extra + ">" +
         svg_escape(content) + "</text>\n";
}

// Round numbers for axis ticks: about `target` steps over [lo, hi].
double nice_step(double lo, double hi, int target) {
  double raw = (hi - lo) / std::max(target, 1);
  if (!(raw > 0)) return 1.0;
  double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double norm = raw / mag;
  return (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
}

// ---------------------------------------------------------------- face drawings

struct Box {
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
  double x1 = -x0, y1 = -x0;
  void add(const std::array<double, 2>& p) {
    x0 = std::min(x0, p[0]); x1 = std::max(x1, p[0]);
    y0 = std::min(y0, p[1]); y1 = std::max(y1, p[1]);
  }
};

void validate(const FaceDrawing& d, std::size_t panel) {
  auto fail = [&](const std::string& what) {
    throw std::invalid_argument("SVG face drawing " + std::to_string(panel) + " (\"" +
                                d.title + "\"): " + what);
  };
  const std::size_t n = d.points.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(d.points[i][0]) || !std::isfinite(d.points[i][1]))
      fail("point " + std::to_string(i) + " has a non-finite coordinate");
  for (std::size_t t = 0; t < d.triangles.size(); ++t)
    for (auto v : d.triangles[t].v)
      if (v >= n)
        fail("triangle " + std::to_string(t) + " uses point " + std::to_string(v) + " of " +
             std::to_string(n));
  for (std::size_t e = 0; e < d.bold_edges.size(); ++e)
    for (auto v : d.bold_edges[e])
      if (v >= n)
        fail("bold edge " + std::to_string(e) + " uses point " + std::to_string(v) + " of " +
             std::to_string(n));
  if (!d.point_kinds.empty() && d.point_kinds.size() != n)
    fail("point_kinds has " + std::to_string(d.point_kinds.size()) + " entries for " +
         std::to_string(n) + " points");
}

constexpr double kMargin = 14;     // around each panel's drawing
constexpr double kCaption = 20;    // caption line under each drawing
constexpr double kLegend = 26;     // legend line under all panels

struct Frame {  // face frame -> px
  double x0, y1, scale;
  double draw_w, draw_h;
};

Frame make_frame(std::span<const FaceDrawing> drawings, const FaceSvgOptions& o) {
  Box b;
  for (const auto& d : drawings)
    for (const auto& p : d.points) b.add(p);
  if (!(b.x0 <= b.x1)) b = Box{0, 0, 1, 1};
  double w = b.x1 - b.x0, h = b.y1 - b.y0;
  // A degenerate box (all points on a line or one point) gets the other side's extent.
  double ext = std::max({w, h, std::abs(b.x0), std::abs(b.y0), 1e-300});
  if (w <= 0) { b.x0 -= 0.5 * (h > 0 ? h : ext); b.x1 += 0.5 * (h > 0 ? h : ext); }
  w = b.x1 - b.x0;
  if (h <= 0) { b.y0 -= 0.5 * w; b.y1 += 0.5 * w; }
  h = b.y1 - b.y0;
  const double pw = std::max(o.panel_width, 40.0);
  double scale = pw / w;
  if (h * scale > 2 * pw) scale = 2 * pw / h;
  return Frame{b.x0, b.y1, scale, w * scale, h * scale};
}

struct PanelCounts {
  std::size_t inside = 0, collar = 0, outside = 0;
};

PanelCounts count(const FaceDrawing& d) {
  PanelCounts c;
  for (const auto& t : d.triangles) {
    if (t.outside) ++c.outside;
    else { ++c.inside; if (t.collar) ++c.collar; }
  }
  return c;
}

const char* kind_colour(FigurePointKind k) {
  switch (k) {
    case FigurePointKind::input: return "#000000";
    case FigurePointKind::steiner: return "#1f5fbf";
    case FigurePointKind::collar: return "#d9480f";
    case FigurePointKind::none: break;
  }
  return "none";
}

const char* kind_name(FigurePointKind k) {
  switch (k) {
    case FigurePointKind::input: return "input";
    case FigurePointKind::steiner: return "steiner";
    case FigurePointKind::collar: return "collar";
    case FigurePointKind::none: break;
  }
  return "none";
}

void draw_panel(std::string& out, const FaceDrawing& d, const Frame& f, double ox, double oy,
                const FaceSvgOptions& o) {
  const int dec = std::clamp(o.decimals, 0, 6);
  const PanelCounts c = count(d);
  auto px = [&](std::uint32_t i, std::string& s) {
    put_fixed(s, ox + kMargin + (d.points[i][0] - f.x0) * f.scale, dec);
    s += ' ';
    put_fixed(s, oy + kMargin + (f.y1 - d.points[i][1]) * f.scale, dec);
  };
  // Stroke widths from the mean triangle size: a triangle of area A/n has edges of
  // about 1.5 sqrt(A/n).
  const std::size_t drawn = c.inside + (o.draw_outside ? c.outside : 0);
  const double typical =
      1.5 * std::sqrt(f.draw_w * f.draw_h / static_cast<double>(std::max<std::size_t>(drawn, 1)));
  const double thin = std::clamp(0.06 * typical, 0.04, 1.0);
  const double bold = std::clamp(3.0 * thin, 1.2, 2.5);
  const double dot = std::clamp(0.3 * typical, 1.2, 5.0);

  std::size_t drawn_outside = o.draw_outside ? c.outside : 0;
  std::size_t drawn_points = 0;
  if (o.draw_points)
    for (auto k : d.point_kinds) drawn_points += k != FigurePointKind::none;

  out += "<!-- panel: " + std::to_string(c.inside) + " triangles (" + std::to_string(c.collar) +
         " collar), " + std::to_string(drawn_outside) + " outside triangles drawn, " +
         std::to_string(d.bold_edges.size()) + " bold edges, " + std::to_string(d.points.size()) +
         " vertices -->\n";
  out += "<g class=\"panel\" data-title=\"" + svg_escape(d.title) + "\" data-vertices=\"" +
         std::to_string(d.points.size()) + "\" data-triangles=\"" + std::to_string(c.inside) +
         "\" data-collar-triangles=\"" + std::to_string(c.collar) +
         "\" data-outside-triangles=\"" + std::to_string(drawn_outside) +
         "\" data-bold-edges=\"" + std::to_string(d.bold_edges.size()) + "\" data-points=\"" +
         std::to_string(drawn_points) + "\">\n";
  // Frame of the drawing area, so that empty or sparse panels still read as panels.
  out += "<rect x=\"" + fixed(ox + kMargin - 4, 1) + "\" y=\"" + fixed(oy + kMargin - 4, 1) +
         "\" width=\"" + fixed(f.draw_w + 8, 1) + "\" height=\"" + fixed(f.draw_h + 8, 1) +
         "\" fill=\"none\" stroke=\"#e4e4e4\" stroke-width=\"0.6\"/>\n";

  auto triangle_path = [&](const char* cls, const char* fill, const char* stroke,
                           auto&& select, std::size_t expected) {
    if (expected == 0) return;
    out += "<path class=\"";
    out += cls;
    out += "\" data-count=\"" + std::to_string(expected) + "\" fill=\"" + fill +
           "\" stroke=\"" + stroke + "\" stroke-width=\"" + fixed(thin, 3) +
           "\" stroke-linejoin=\"round\" d=\"";
    for (const auto& t : d.triangles) {
      if (!select(t)) continue;
      out += 'M';
      px(t.v[0], out);
      out += 'L';
      px(t.v[1], out);
      out += 'L';
      px(t.v[2], out);
      out += 'Z';
    }
    out += "\"/>\n";
  };
  if (o.draw_outside)
    triangle_path("triangles-outside", "#f3f3f3", "#d2d2d2",
                  [](const FaceDrawing::Triangle& t) { return t.outside; }, c.outside);
  triangle_path("triangles", "#ffffff", "#8c8c8c",
                [](const FaceDrawing::Triangle& t) { return !t.outside && !t.collar; },
                c.inside - c.collar);
  triangle_path("triangles-collar", "#f6c98e", "#8c8c8c",
                [](const FaceDrawing::Triangle& t) { return !t.outside && t.collar; }, c.collar);

  if (!d.bold_edges.empty()) {
    out += "<path class=\"bold-edges\" data-count=\"" + std::to_string(d.bold_edges.size()) +
           "\" fill=\"none\" stroke=\"#000000\" stroke-width=\"" + fixed(bold, 2) +
           "\" stroke-linecap=\"round\" d=\"";
    for (const auto& e : d.bold_edges) {
      out += 'M';
      px(e[0], out);
      out += 'L';
      px(e[1], out);
    }
    out += "\"/>\n";
  }
  if (o.draw_points && drawn_points > 0) {
    // One path of zero-length round-capped segments per kind: a dot per point.
    for (auto kind : {FigurePointKind::input, FigurePointKind::steiner, FigurePointKind::collar}) {
      std::size_t n = std::count(d.point_kinds.begin(), d.point_kinds.end(), kind);
      if (n == 0) continue;
      out += "<path class=\"points-";
      out += kind_name(kind);
      out += "\" data-count=\"" + std::to_string(n) + "\" fill=\"none\" stroke=\"" +
             kind_colour(kind) + "\" stroke-width=\"" + fixed(dot, 2) +
             "\" stroke-linecap=\"round\" d=\"";
      for (std::uint32_t i = 0; i < d.point_kinds.size(); ++i) {
        if (d.point_kinds[i] != kind) continue;
        out += 'M';
        px(i, out);
        out += "h0";
      }
      out += "\"/>\n";
    }
  }
  std::string caption = d.title.empty() ? "" : d.title + ": ";
  caption += std::to_string(d.points.size()) + " vertices, " + std::to_string(c.inside) +
             " triangles";
  if (c.collar > 0) caption += " (" + std::to_string(c.collar) + " collar)";
  text(out, ox + kMargin, oy + kMargin + f.draw_h + 17, caption, 12, "start",
       " class=\"caption\"");
  out += "</g>\n";
}

void draw_legend(std::string& out, double x, double y) {
  out += "<g class=\"legend\" font-size=\"11\">\n";
  auto swatch = [&](const char* fill, const char* stroke, const char* label) {
    out += "<rect x=\"" + fixed(x, 1) + "\" y=\"" + fixed(y - 9, 1) +
           "\" width=\"14\" height=\"10\" fill=\"" + fill + "\" stroke=\"" + stroke +
           "\" stroke-width=\"0.8\"/>\n";
    text(out, x + 18, y, label, 11);
    x += 28 + 6.2 * static_cast<double>(std::string(label).size());
  };
  auto line = [&](const char* label) {
    out += "<path d=\"M" + fixed(x, 1) + " " + fixed(y - 4, 1) + "h14\" stroke=\"#000000\" " +
           "stroke-width=\"2.2\" stroke-linecap=\"round\"/>\n";
    text(out, x + 18, y, label, 11);
    x += 28 + 6.2 * static_cast<double>(std::string(label).size());
  };
  auto dot = [&](FigurePointKind k, const char* label) {
    out += "<path d=\"M" + fixed(x + 7, 1) + " " + fixed(y - 4, 1) + "h0\" stroke=\"" +
           kind_colour(k) + "\" stroke-width=\"5\" stroke-linecap=\"round\"/>\n";
    text(out, x + 18, y, label, 11);
    x += 28 + 6.2 * static_cast<double>(std::string(label).size());
  };
  swatch("#ffffff", "#8c8c8c", "triangle");
  swatch("#f6c98e", "#8c8c8c", "collar simplex");
  swatch("#f3f3f3", "#d2d2d2", "outside the face");
  line("input segment");
  dot(FigurePointKind::input, "input vertex");
  dot(FigurePointKind::steiner, "Steiner point");
  dot(FigurePointKind::collar, "collar point");
  out += "</g>\n";
}

void write_panels(const FaceDrawing* first, std::size_t count_of, std::ostream& os,
                  int columns, const FaceSvgOptions& o) {
  const std::span<const FaceDrawing> drawings(first, count_of);
  if (columns < 1) throw std::invalid_argument("SVG face series: columns must be >= 1");
  for (std::size_t i = 0; i < drawings.size(); ++i) validate(drawings[i], i);
  const Frame f = make_frame(drawings, o);
  const std::size_t n = std::max<std::size_t>(drawings.size(), 1);
  const std::size_t cols = std::min<std::size_t>(static_cast<std::size_t>(columns), n);
  const std::size_t rows = (n + cols - 1) / cols;
  // Captions need room even when the drawing is narrow.
  const double cell_w = std::max(f.draw_w, 200.0) + 2 * kMargin;
  const double cell_h = f.draw_h + 2 * kMargin + kCaption;
  const double width = std::max(cell_w * static_cast<double>(cols), o.legend ? 760.0 : 0.0);
  const double height = cell_h * static_cast<double>(rows) + (o.legend ? kLegend : 0.0);
  std::string out;
  std::size_t total = 0;
  for (const auto& d : drawings) total += count(d).inside;
  out.reserve(64 * total + 4096);
  open_svg(out, width, height);
  out += "<!-- " + std::to_string(drawings.size()) + " panels, " + std::to_string(total) +
         " triangles in all, scale " + general(f.scale, 6) + " px per unit -->\n";
  for (std::size_t i = 0; i < drawings.size(); ++i)
    draw_panel(out, drawings[i], f, cell_w * static_cast<double>(i % cols),
               cell_h * static_cast<double>(i / cols), o);
  if (o.legend) draw_legend(out, kMargin, cell_h * static_cast<double>(rows) + 16);
  out += "</svg>\n";
  flush(os, out);
}

// ---------------------------------------------------------------- axes

struct Plot {
  double left, top, width, height;  // plot area, px
};

// Horizontal grid lines and labels on the y axis; `to_y` maps a value to [0, 1].
template <class ToY>
void y_axis(std::string& out, const Plot& p, const std::vector<double>& ticks, ToY to_y) {
  for (double t : ticks) {
    double y = p.top + p.height * (1 - to_y(t));
    out += "<path d=\"M" + fixed(p.left, 1) + " " + fixed(y, 1) + "h" + fixed(p.width, 1) +
           "\" stroke=\"#e6e6e6\" stroke-width=\"0.8\"/>\n";
    text(out, p.left - 6, y + 4, general(t, 6), 11, "end", " class=\"tick\"");
  }
  out += "<path d=\"M" + fixed(p.left, 1) + " " + fixed(p.top, 1) + "V" +
         fixed(p.top + p.height, 1) + "H" + fixed(p.left + p.width, 1) +
         "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>\n";
}

std::vector<double> linear_ticks(double max_value) {
  std::vector<double> ticks;
  double step = nice_step(0, std::max(max_value, 1.0), 5);
  for (int k = 0; k * step <= max_value * (1 + 1e-9) + 1e-12 || k == 0; ++k) ticks.push_back(k * step);
  return ticks;
}

std::vector<double> log_ticks(double max_value) {
  std::vector<double> ticks;  // no 0: the axis is the baseline
  for (double t = 1; t <= std::max(max_value, 1.0) * (1 + 1e-9); t *= 10) ticks.push_back(t);
  return ticks;
}

double log_height(double v) { return std::log10(1 + v); }

// 742103 -> "742.1k", 1290000 -> "1.29M": for bar labels that do not fit in full.
std::string compact(std::uint64_t v) {
  const double d = static_cast<double>(v);
  if (v < 1000) return std::to_string(v);
  if (v < 1000000) return general(d / 1e3, 4) + "k";
  if (v < 1000000000) return general(d / 1e6, 4) + "M";
  return general(d / 1e9, 4) + "G";
}

}  // namespace

// ---------------------------------------------------------------- public

std::string svg_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        // Control characters other than tab/newline are not allowed in XML 1.0.
        if (static_cast<unsigned char>(ch) < 0x20 && ch != '\t' && ch != '\n' && ch != '\r')
          out += ' ';
        else
          out += ch;
    }
  }
  return out;
}

void write_face_svg(const FaceDrawing& drawing, std::ostream& os, const FaceSvgOptions& options) {
  write_panels(&drawing, 1, os, 1, options);
}

void write_face_series_svg(const std::vector<FaceDrawing>& drawings, std::ostream& os,
                           int columns, const FaceSvgOptions& options) {
  write_panels(drawings.data(), drawings.size(), os, columns, options);
}

void write_histogram_svg(const std::string& title, const HistogramBins& bins,
                         const std::string& x_label, std::ostream& os,
                         const HistogramOptions& o) {
  const std::size_t nb = bins.counts.size();
  if (nb == 0) throw std::invalid_argument("SVG histogram \"" + title + "\": no bins");
  if (bins.edges.size() != nb + 1)
    throw std::invalid_argument("SVG histogram \"" + title + "\": " +
                                std::to_string(bins.edges.size()) + " edges for " +
                                std::to_string(nb) + " counts (need counts + 1)");
  for (std::size_t i = 0; i <= nb; ++i) {
    if (!std::isfinite(bins.edges[i]))
      throw std::invalid_argument("SVG histogram \"" + title + "\": edge " + std::to_string(i) +
                                  " is not finite");
    if (i > 0 && !(bins.edges[i] > bins.edges[i - 1]))
      throw std::invalid_argument("SVG histogram \"" + title + "\": edge " + std::to_string(i) +
                                  " (" + general(bins.edges[i], 17) + ") is not above edge " +
                                  std::to_string(i - 1));
  }
  if (o.marker && !std::isfinite(*o.marker))
    throw std::invalid_argument("SVG histogram \"" + title + "\": the marker is not finite");

  const double W = std::max(o.width, 240.0), H = std::max(o.height, 160.0);
  const Plot p{64, 40, W - 64 - 24, H - 40 - 52};
  double x_lo = bins.edges.front(), x_hi = bins.edges.back();
  if (o.marker) { x_lo = std::min(x_lo, *o.marker); x_hi = std::max(x_hi, *o.marker); }
  auto X = [&](double x) { return p.left + p.width * (x - x_lo) / (x_hi - x_lo); };

  std::uint64_t max_count = 0, total = 0;
  for (auto c : bins.counts) { max_count = std::max(max_count, c); total += c; }
  const auto ticks = o.log_counts ? log_ticks(static_cast<double>(max_count))
                                  : linear_ticks(static_cast<double>(max_count));
  const double top_value = o.log_counts ? log_height(std::max(ticks.back(), static_cast<double>(max_count)))
                                        : std::max(ticks.back(), static_cast<double>(max_count));
  auto to_y = [&](double v) {
    double h = o.log_counts ? log_height(v) : v;
    return top_value > 0 ? h / top_value : 0.0;
  };

  std::string out;
  open_svg(out, W, H);
  out += "<!-- histogram: " + std::to_string(nb) + " bars, " + std::to_string(total) +
         " values -->\n";
  out += "<g class=\"histogram\" data-bars=\"" + std::to_string(nb) + "\" data-total=\"" +
         std::to_string(total) + "\">\n";
  text(out, p.left, 22, title, 15, "start", " class=\"title\" font-weight=\"bold\"");
  text(out, p.left + p.width, 22,
       "n = " + std::to_string(total) + (o.log_counts ? ", log scale" : ""), 11, "end");
  y_axis(out, p, ticks, to_y);
  const double bar_px = p.width / static_cast<double>(nb);
  for (std::size_t i = 0; i < nb; ++i) {
    double x0 = X(bins.edges[i]), x1 = X(bins.edges[i + 1]);
    double h = p.height * to_y(static_cast<double>(bins.counts[i]));
    out += "<rect class=\"bar\" data-count=\"" + std::to_string(bins.counts[i]) +
           "\" data-from=\"" + general(bins.edges[i], 17) + "\" data-to=\"" +
           general(bins.edges[i + 1], 17) + "\" x=\"" + fixed(x0, 2) + "\" y=\"" +
           fixed(p.top + p.height - h, 2) + "\" width=\"" + fixed(x1 - x0, 2) +
           "\" height=\"" + fixed(h, 2) + "\" fill=\"#4a7fb5\"" +
           (bar_px > 4 ? " stroke=\"#ffffff\" stroke-width=\"0.6\"" : "") + "/>\n";
  }
  // x ticks at round values
  const double step = nice_step(x_lo, x_hi, 6);
  for (double t = std::ceil(x_lo / step - 1e-9) * step; t <= x_hi + 1e-9 * step; t += step) {
    double x = X(t);
    out += "<path d=\"M" + fixed(x, 1) + " " + fixed(p.top + p.height, 1) + "v4\" stroke=\"#333333\"/>\n";
    text(out, x, p.top + p.height + 16, general(t, 6), 11, "middle", " class=\"tick\"");
  }
  text(out, p.left + p.width / 2, H - 10, x_label, 12, "middle", " class=\"x-label\"");
  if (o.marker) {
    double x = X(*o.marker);
    out += "<path class=\"marker\" d=\"M" + fixed(x, 2) + " " + fixed(p.top - 4, 1) + "V" +
           fixed(p.top + p.height, 1) +
           "\" stroke=\"#c92a2a\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/>\n";
    const std::string label = o.marker_label.empty() ? general(*o.marker, 6) : o.marker_label;
    const bool right_half = x > p.left + 0.75 * p.width;
    text(out, right_half ? x - 4 : x + 4, p.top + 8, label, 11, right_half ? "end" : "start",
         " fill=\"#c92a2a\" class=\"marker-label\"");
  }
  out += "</g>\n</svg>\n";
  flush(os, out);
}

void write_stage_chart_svg(const std::vector<std::string>& names,
                           const std::vector<std::uint64_t>& counts, std::ostream& os,
                           const StageChartOptions& o) {
  if (names.empty()) throw std::invalid_argument("SVG stage chart: no stage");
  if (counts.size() != names.size())
    throw std::invalid_argument("SVG stage chart: " + std::to_string(counts.size()) +
                                " vertex counts for " + std::to_string(names.size()) + " stages");
  if (o.second && o.second->values.size() != names.size())
    throw std::invalid_argument("SVG stage chart: the series \"" + o.second->label + "\" has " +
                                std::to_string(o.second->values.size()) + " values for " +
                                std::to_string(names.size()) + " stages");
  const std::size_t n = names.size();
  const int series = o.second ? 2 : 1;
  const double W = std::max(o.width, 240.0), H = std::max(o.height, 160.0);
  const Plot p{72, 48, W - 72 - 20, H - 48 - 44};

  std::uint64_t max_value = 0;
  for (auto v : counts) max_value = std::max(max_value, v);
  if (o.second) for (auto v : o.second->values) max_value = std::max(max_value, v);
  const auto ticks = o.log_scale ? log_ticks(static_cast<double>(max_value))
                                 : linear_ticks(static_cast<double>(max_value));
  // Headroom for the value labels above the tallest bar.
  const double top_value =
      1.08 * (o.log_scale ? log_height(std::max(ticks.back(), static_cast<double>(max_value)))
                          : std::max(ticks.back(), static_cast<double>(max_value)));
  auto to_y = [&](double v) {
    double h = o.log_scale ? log_height(v) : v;
    return top_value > 0 ? h / top_value : 0.0;
  };

  std::string out;
  open_svg(out, W, H);
  out += "<!-- stage chart: " + std::to_string(n) + " stages, " + std::to_string(series) +
         " series -->\n";
  out += "<g class=\"stage-chart\" data-stages=\"" + std::to_string(n) + "\" data-series=\"" +
         std::to_string(series) + "\">\n";
  text(out, p.left, 22, o.title, 15, "start", " class=\"title\" font-weight=\"bold\"");
  if (o.log_scale) text(out, p.left + p.width, 22, "log scale", 11, "end");
  // legend
  const char* colours[2] = {"#4a7fb5", "#e8a33d"};
  {
    double x = p.left;
    for (int s = 0; s < series; ++s) {
      const std::string& label = s == 0 ? o.label : o.second->label;
      out += "<rect x=\"" + fixed(x, 1) + "\" y=\"30\" width=\"12\" height=\"10\" fill=\"" +
             colours[s] + "\"/>\n";
      text(out, x + 16, 39, label, 11, "start", " class=\"legend\"");
      x += 36 + 6.2 * static_cast<double>(label.size());
    }
  }
  y_axis(out, p, ticks, to_y);
  const double group = p.width / static_cast<double>(n);
  const double bar = group * 0.78 / series;
  for (std::size_t i = 0; i < n; ++i) {
    const double gx = p.left + group * static_cast<double>(i) + group * 0.11;
    for (int s = 0; s < series; ++s) {
      const std::uint64_t v = s == 0 ? counts[i] : o.second->values[i];
      const double h = p.height * to_y(static_cast<double>(v));
      const double x = gx + bar * s;
      const double y = p.top + p.height - h;
      out += "<rect class=\"bar\" data-series=\"" + std::to_string(s) + "\" data-stage=\"" +
             svg_escape(names[i]) + "\" data-value=\"" + std::to_string(v) + "\" x=\"" +
             fixed(x, 2) + "\" y=\"" + fixed(y, 2) + "\" width=\"" + fixed(bar, 2) +
             "\" height=\"" + fixed(h, 2) + "\" fill=\"" + colours[s] + "\"/>\n";
      // The full number when it fits above the bar at >= 8 px, else a compact "742.1k".
      std::string label = std::to_string(v);
      if (0.62 * 8 * static_cast<double>(label.size()) > bar * 0.95) label = compact(v);
      const double size = std::clamp(bar * 0.95 / (0.62 * static_cast<double>(label.size())), 7.0, 11.0);
      text(out, x + bar / 2, y - 3, label, size, "middle",
           (" class=\"value\" data-series=\"" + std::to_string(s) + "\" data-value=\"" +
            std::to_string(v) + "\"").c_str());
    }
    text(out, p.left + group * (static_cast<double>(i) + 0.5), p.top + p.height + 16, names[i], 12,
         "middle", " class=\"stage\"");
  }
  text(out, p.left + p.width / 2, H - 8, "stage", 12, "middle", " class=\"x-label\"");
  out += "</g>\n</svg>\n";
  flush(os, out);
}

void write_face_svg(const FaceDrawing& drawing, const std::string& path,
                    const FaceSvgOptions& options) {
  write_file_atomically(path, [&](std::ostream& os) { write_face_svg(drawing, os, options); });
}

void write_face_series_svg(const std::vector<FaceDrawing>& drawings, const std::string& path,
                           int columns, const FaceSvgOptions& options) {
  write_file_atomically(path, [&](std::ostream& os) {
    write_face_series_svg(drawings, os, columns, options);
  });
}

void write_histogram_svg(const std::string& title, const HistogramBins& bins,
                         const std::string& x_label, const std::string& path,
                         const HistogramOptions& options) {
  write_file_atomically(path, [&](std::ostream& os) {
    write_histogram_svg(title, bins, x_label, os, options);
  });
}

void write_stage_chart_svg(const std::vector<std::string>& stage_names,
                           const std::vector<std::uint64_t>& vertex_counts,
                           const std::string& path, const StageChartOptions& options) {
  write_file_atomically(path, [&](std::ostream& os) {
    write_stage_chart_svg(stage_names, vertex_counts, os, options);
  });
}

}  // namespace sharpmesh
