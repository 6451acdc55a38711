// Independent validation of a tetrahedral mesh against its input PLC: the library side of
// `sharpmesh check INPUT PREFIX` (docs/check.md), also meant for `sharpmesh mesh --check`.
//
// It judges a result from the mesh alone (a TetMesh, as read back from the files) and the
// input model (Plc). It shares no code with the meshing pipeline (store, stages,
// Delaunay3, face triangulation): only the exact predicates (kernels/predicates.hpp),
// the rounded constructions (kernels/constructions.hpp) and the Plc.
//
//  (a) the tets triangulate the convex hull of the vertices ("hull"), or a region whose
//      boundary lies on the input faces ("domain", the mesh of a non-convex domain or one
//      with holes). Both: every tet right-handed (exact orient3d), each triangle in at
//      most two tets and the two on opposite sides of it, no vertex unused or repeated.
//      Hull: the boundary triangles a closed, oriented, connected 2-manifold that is
//      convex at every edge and vertex, the tets face-connected, a generic point covered
//      by exactly one tet. Domain: the boundary triangles a closed oriented surface, each
//      on an input face, and no other tet meeting a boundary triangle in area (so every
//      point is covered at most once), a generic point of every tet component covered
//      once, no hole point of the input in a tet and every cavity of the region holding
//      one. All exact (docs/check.md has the arguments why these local tests prove the
//      global statements).
//  (b) every interior triangle is locally Delaunay: exact insphere of one tet against the
//      neighbour's opposite vertex; cospherical cases are counted apart (not a failure).
//      For a domain (where that does not imply the mesh is Delaunay) also every tet's
//      circumsphere against every vertex near it (a spatial grid, exact insphere).
//  (c) conformity: every PLC vertex is a mesh vertex (exact coordinates), every PLC
//      segment a chain of mesh edges, every PLC face a union of mesh triangles (exact
//      2D-manifold test of the covering triangles against the face's boundary chains,
//      plus an area sanity check) crossed by no mesh edge (exact segment-triangle test
//      against the face's triangles). Mesh vertices with input coordinates are judged
//      exactly (by the PLC's incidence); other vertices (Steiner points rounded onto a
//      segment or face) lie on the feature when within the tolerance below. For a
//      domain, only the features in the meshed region are required (a face part by
//      part: the pieces its segments cut it into). The listed
//      boundary triangles and subsegments (TetMesh::faces / edges) must be mesh
//      triangles and edges.
//  (d) quality, never a failure: radius-edge ratio and dihedral angle histograms, the
//      number of tets with ratio above kappa, the worst ratio, min/max dihedral angle.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"
#include "sharpmesh/modules/plc.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sharpmesh {

// Which statement (a) proves (docs/check.md, "(a)").
enum class CoverMode : std::uint8_t {
  // Hull when the boundary is one convex surface and the tets one face-connected
  // component (and when there are no tets), else domain.
  automatic,
  hull,    // the tets triangulate the convex hull of their vertices
  domain,  // the tets triangulate a region whose boundary lies on the input faces
};

struct CheckOptions {
  // The statement of (a); the report says which was tested (Triangulation::covers).
  CoverMode covers = CoverMode::automatic;
  // (b) in hull mode too: every tet's circumsphere against every vertex near it. Domain
  // mode always does it; for the hull it follows from local Delaunay (Delaunay's lemma).
  bool empty_spheres_in_hull = false;
  // Radius-edge ratio threshold of the quality count (d); any positive number.
  double kappa = 2;
  // A vertex whose coordinates are not an input point's (a Steiner point) lies on an input
  // segment or face when its distance to it is at most relative_tolerance * scale, scale
  // = max(diagonal of the input's bounding box, largest |coordinate| of that box). A point
  // constructed on a feature in double precision is off it by a few units in the last
  // place of its coordinates (about 1e-16 * scale per operation), so 1e-12 leaves a
  // margin of 10^3-10^4 for chains of constructions while still catching any point that
  // was actually moved.
  double relative_tolerance = 1e-12;
  // The covering triangles of a face must have its area within this relative deviation
  // (a sanity check on top of the exact combinatorial covering test).
  double area_tolerance = 1e-6;
  // How many offenders of each kind are listed in the report.
  std::size_t max_examples = 5;
  // Added to every mesh vertex and tet id in the report: 0 for TetMesh's ids, 1 (the
  // files' index base) to name entries as numbered in TetGen files. PLC feature ids
  // (vertex, segment, face) are always the Plc's 0-based ids.
  std::int64_t id_base = 0;
  // Boundary vertices of higher degree in the boundary surface get the edge convexity
  // test only (the vertex test costs degree^2 orient3d calls); counted in
  // CheckReport::Triangulation::partially_tested_vertices.
  std::size_t max_convexity_degree = 512;
};

// One kind of defect: how many were found, and the first few offenders, each a short
// tuple of ids whose meaning the field's comment gives.
struct CheckCount {
  std::uint64_t count = 0;
  std::vector<std::vector<std::int64_t>> first;
};

// Fixed histogram bins. Radius-edge ratio: bin i holds [kRatioBinEdges[i],
// kRatioBinEdges[i+1]) and the last bin everything from the last edge up (infinite
// ratios of flat tets included). Dihedral angles: 36 bins of 5 degrees over [0, 180].
inline constexpr std::array<double, 16> kRatioBinEdges = {
    0, 0.7, 0.8, 0.9, 1, 1.1, 1.25, 1.5, 1.75, 2, 2.5, 3, 5, 10, 100, 1000};
inline constexpr int kDihedralBins = 36;
inline constexpr double kDihedralBinDegrees = 5;

struct CheckReport {
  // Sizes of the mesh and of the PLC.
  std::uint64_t num_vertices = 0, num_tets = 0;
  std::uint64_t num_triangles = 0;  // distinct triangles of the tets
  std::uint64_t num_boundary_triangles = 0, num_interior_triangles = 0;
  std::uint64_t num_edges = 0;  // distinct edges of the tets
  std::uint64_t num_plc_vertices = 0, num_plc_segments = 0, num_plc_faces = 0;
  double tolerance = 0;  // the absolute tolerance used (relative_tolerance * scale)

  // (a) Tuples hold mesh ids (vertices or tets, with id_base added).
  struct Triangulation {
    bool passed = false;
    CoverMode covers = CoverMode::hull;  // the statement tested: hull or domain, never automatic
    CheckCount inverted_tets;          // [tet]: det[b-a, c-a, d-a] < 0
    CheckCount flat_tets;              // [tet]: the four vertices are coplanar
    CheckCount overshared_triangles;   // [a, b, c]: a triangle of three or more tets
    CheckCount same_side_triangles;    // [a, b, c]: its two tets overlap (opposite vertices not strictly on opposite sides)
    CheckCount open_boundary_edges;    // [u, w]: a boundary edge not in exactly one boundary triangle each way round (domain: pinched ones allowed)
    CheckCount nonmanifold_boundary_vertices;  // [v]: the boundary triangles around v are not one disk (domain: not a failure)
    CheckCount reflex_boundary_edges;  // [u, w]: the boundary bends inward at the edge (domain: not a failure)
    CheckCount nonconvex_boundary_vertices;    // [v, w]: boundary neighbour w of v beyond a boundary triangle at v (domain: not a failure)
    // Not a failure: [u, w] (at an edge) or [v, w] (at a vertex) where the boundary bends
    // inward by at most the tolerance and a Steiner point is involved (rounding).
    CheckCount rounded_dents;
    CheckCount unused_vertices;        // [v]: in no tet
    CheckCount duplicate_vertices;     // [v, w]: the same coordinates twice
    std::uint64_t partially_tested_vertices = 0;  // degree above max_convexity_degree
    std::uint64_t tet_components = 0;       // face-connected components of the tets (must be 1 for the hull)
    std::uint64_t boundary_components = 0;  // connected components of the boundary (must be 1 for the hull)
    // Tets containing a generic point inside the first usable tet (exact); 1 for a
    // triangulation, -1 if no generic point was found (a failure). Domain mode: one such
    // point in every tet component, and the first count that is not 1 (else 1).
    std::int64_t cover_count = -1;
    double volume = 0;       // sum of the tets' volumes (rounded)
    double hull_volume = 0;  // enclosed by the boundary triangles, by the divergence theorem (rounded)
    // A boundary edge in two or more boundary triangles each way round (where two parts
    // of the region touch along an edge); also counted in open_boundary_edges. Not a
    // failure in domain mode.
    CheckCount pinched_boundary_edges;  // [u, w]
    // Domain mode only (zero for the hull):
    // Face-connected components of the tets across triangles that lie on no input face
    // (the input's regions the mesh covers, as a mesher's flood fill finds them).
    std::uint64_t regions = 0;
    CheckCount boundary_off_faces;  // [a, b, c]: a boundary triangle (outward) on no input face
    CheckCount boundary_overlaps;   // [a, b, c, tet]: another tet meets the boundary triangle in area
    std::uint64_t cavities = 0;     // boundary components enclosing a cavity (negative enclosed volume)
    CheckCount filled_holes;        // [hole]: a volume hole point of the input (0-based) strictly inside a tet
    CheckCount cavities_without_holes;  // [v]: a cavity holding no hole point, named by a vertex of its boundary
  } triangulation;

  // (b) Tuples [tet, tet, vertex]: the two tets of the triangle, the vertex of the second
  // inside (or on) the first's circumsphere.
  struct Delaunay {
    bool passed = false;
    CheckCount violations;   // strictly inside: a failure
    CheckCount cospherical;  // on the sphere: not a failure
    // How deep the worst violating vertex lies inside the circumsphere, relative to the
    // radius: (R - |e - c|) / R (rounded; tiny values mean nearly cospherical).
    double max_violation_depth = 0;
    // Every tet's circumsphere against every vertex (domain mode, or
    // CheckOptions::empty_spheres_in_hull). Tuples [tet, vertex].
    bool spheres_tested = false;
    CheckCount sphere_violations;   // the vertex strictly inside the tet's circumsphere: a failure
    CheckCount sphere_cospherical;  // on it (not a vertex of the tet): not a failure
    double max_sphere_violation_depth = 0;  // as max_violation_depth
  } delaunay;

  // (c) PLC vertex, segment and face ids are the Plc's; mesh ids get id_base.
  struct Conformity {
    bool passed = false;
    CheckCount missing_vertices;  // [plc vertex]: no mesh vertex has its coordinates
    CheckCount broken_segments;   // [segment, mesh vertex]: the chain from the segment's first endpoint stops at that vertex (-1: an endpoint is missing)
    CheckCount uncovered_faces;   // [face] or [face, u, w]: the covering is wrong at mesh edge u-w (or in area)
    CheckCount crossing_edges;    // [u, w, face]: mesh edge u-w crosses the face
    CheckCount flat_tets_on_faces;  // [tet, face]: all four vertices on the face (a sliver flat up to rounding)
    CheckCount unlisted_faces;    // [a, b, c]: a listed boundary triangle (TetMesh::faces) is no mesh triangle
    CheckCount unlisted_edges;    // [u, w]: a listed subsegment (TetMesh::edges) is no mesh edge
    std::uint64_t segment_edges = 0;   // mesh edges in all segment chains
    std::uint64_t face_triangles = 0;  // mesh triangles covering faces
    double max_face_area_deviation = 0;  // largest relative area deviation of a face's covering
    // Domain mode: input features outside the meshed region, so not required (not a
    // failure). A face is judged by cells, the parts its segments cut it into (numbered
    // in the order of their first triangle in Plc::face_triangles).
    CheckCount outside_vertices;    // [plc vertex]
    CheckCount outside_segments;    // [segment]
    CheckCount outside_face_cells;  // [face, cell]
  } conformity;

  // (d) Quality (never a failure).
  struct Quality {
    double kappa = 2;
    CheckCount above_kappa;  // [tet]: radius-edge ratio > kappa
    double worst_ratio = 0;  // largest radius-edge ratio (infinite for a flat tet)
    std::int64_t worst_ratio_tet = -1;
    double min_dihedral = 180, max_dihedral = 0;  // degrees
    std::array<std::uint64_t, kRatioBinEdges.size()> ratio_histogram{};
    std::array<std::uint64_t, kDihedralBins> dihedral_histogram{};
  } quality;

  // (a), (b) and (c) hold.
  bool valid() const { return triangulation.passed && delaunay.passed && conformity.passed; }
};

// Checks `mesh` against `plc` (every feature of the Plc, box features included when it
// has them). Throws std::invalid_argument when the mesh violates TetMesh's own
// invariants (validate() in io/tet_mesh.hpp), and std::invalid_argument for options out
// of range (kappa or a tolerance not positive). Never writes anything.
CheckReport check_mesh(const Plc& plc, const TetMesh& mesh, const CheckOptions& options = {});

// The report as one line of JSON (no trailing newline); non-finite numbers as null.
std::string to_json(const CheckReport& report);

// A human-readable summary, several lines, each ending in '\n'.
std::string summary(const CheckReport& report);

}  // namespace sharpmesh
