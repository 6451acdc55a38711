// Hand-written SVG pictures of a run (issue #7 section 2, docs/figures.md): a face's
// triangulation (one panel, or one panel per stage side by side like the paper's
// Figure 9), histograms of the final mesh's quality, and a chart of vertices per stage.
//
// The files are plain SVG 1.1 with no dependency. Every element a test or a person may
// want to count carries a class and data attributes (documented in docs/figures.md):
//  <g class="panel" data-triangles=".." data-collar-triangles=".." data-outside-triangles=".."
//     data-bold-edges=".." data-points="..">, triangles as one <path> per style whose
//  subpaths ("M x y L x y L x y Z") are one triangle each; histogram bars as
//  <rect class="bar" data-count="..">; chart bars as <rect class="bar" data-series=".."
//  data-value="..">. Text is XML-escaped.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace sharpmesh {

// How a point of a face drawing came to be; drawn as a small dot of its kind's colour.
enum class FigurePointKind : std::uint8_t {
  none,     // not drawn as a dot
  input,    // an input vertex of the PLC (black)
  steiner,  // a Steiner point of Steps 1-2 on a segment or in the face (blue)
  collar,   // a collar point of Step 1 (orange)
};

// One face's triangulation in the face's own 2D frame.
struct FaceDrawing {
  struct Triangle {
    std::array<std::uint32_t, 3> v{};  // indices into points
    bool collar = false;               // a collar simplex: shaded
    bool outside = false;              // outside the face (hole or hull fill): faint
  };
  std::string title;                          // panel caption, e.g. the stage name "1b"
  std::vector<std::array<double, 2>> points;  // the face's frame; y points up
  std::vector<Triangle> triangles;
  std::vector<std::array<std::uint32_t, 2>> bold_edges;  // input segments (subsegments)
  std::vector<FigurePointKind> point_kinds;  // empty, or one per point
};

struct FaceSvgOptions {
  double panel_width = 420;  // drawing area of one panel, in SVG px (height follows the
                             // aspect ratio of the points' bounding box, at most 2x width)
  bool draw_outside = true;  // draw triangles outside the face faintly (else omit them)
  bool draw_points = true;   // draw the dots of point_kinds
  bool legend = true;        // a one-line legend under the panels
  int decimals = 2;          // digits after the point of px coordinates (0..6)
};

// Draws one panel. The caption is the title followed by the vertex and triangle counts
// (vertices: points.size(); triangles: those not outside). Throws std::invalid_argument
// on an index out of range, a point_kinds of the wrong size, or a non-finite coordinate;
// std::runtime_error when the stream fails.
void write_face_svg(const FaceDrawing& drawing, std::ostream& os,
                    const FaceSvgOptions& options = {});

// Draws the panels in rows of `columns` (>= 1), all at the same scale and origin (the
// bounding box of all panels' points), each captioned as in write_face_svg. The drawings
// are typically one face after each stage 0, 1a, 1b, 2a, 2b, 2c, 3.
void write_face_series_svg(const std::vector<FaceDrawing>& drawings, std::ostream& os,
                           int columns = 4, const FaceSvgOptions& options = {});

// Counts per bin: counts[i] is the number of values in [edges[i], edges[i+1]).
struct HistogramBins {
  std::vector<double> edges;           // strictly increasing, finite, counts.size() + 1
  std::vector<std::uint64_t> counts;
};

struct HistogramOptions {
  bool log_counts = false;            // bar height ~ log10(1 + count)
  std::optional<double> marker;       // a vertical dashed line at this x, e.g. at kappa
  std::string marker_label;           // its label, e.g. "κ = 2" (default: the value)
  double width = 560, height = 320;   // whole picture, px
};

// A histogram (radius-edge ratio, dihedral angles of the final mesh). Throws
// std::invalid_argument on malformed bins (sizes, order, non-finite edges, no bins).
void write_histogram_svg(const std::string& title, const HistogramBins& bins,
                         const std::string& x_label, std::ostream& os,
                         const HistogramOptions& options = {});

struct ChartSeries {
  std::string label;                 // legend text, e.g. "Table 1 (paper)"
  std::vector<std::uint64_t> values;  // one per stage
};

struct StageChartOptions {
  std::string title = "Vertices after each stage";
  std::string label = "sharpmesh";       // legend text of the first series
  std::optional<ChartSeries> second;     // drawn beside the first, e.g. the paper's figures
  bool log_scale = false;                // bar height ~ log10(1 + value)
  double width = 640, height = 360;
};

// A bar chart of the vertex count after each stage, each bar labelled with its number.
// Throws std::invalid_argument when the sizes of names, counts and the second series
// differ, or there is no stage.
void write_stage_chart_svg(const std::vector<std::string>& stage_names,
                           const std::vector<std::uint64_t>& vertex_counts,
                           std::ostream& os, const StageChartOptions& options = {});

// The same, written to PATH atomically (io/atomic_file.hpp).
void write_face_svg(const FaceDrawing& drawing, const std::string& path,
                    const FaceSvgOptions& options = {});
void write_face_series_svg(const std::vector<FaceDrawing>& drawings, const std::string& path,
                           int columns = 4, const FaceSvgOptions& options = {});
void write_histogram_svg(const std::string& title, const HistogramBins& bins,
                         const std::string& x_label, const std::string& path,
                         const HistogramOptions& options = {});
void write_stage_chart_svg(const std::vector<std::string>& stage_names,
                           const std::vector<std::uint64_t>& vertex_counts,
                           const std::string& path, const StageChartOptions& options = {});

// XML-escapes text for element content and attribute values (& < > " ').
std::string svg_escape(const std::string& text);

}  // namespace sharpmesh
