// Conformity self-check of the store's 3D mesh: at the end every subsegment is an edge
// and every face a union of triangles of the 3D mesh (docs/check.md). Unlike io/mesh_check.hpp (which judges a result from its files alone),
// this reads the store: its segment chains, vertex owners and face meshes.
//
//  - Every subsegment of every segment (box edges included) is an edge of the 3D mesh.
//  - Every input face (box faces included) is the union of the 3D mesh triangles lying on
//    it (mesh_face_triangles: vertices on the face by their owners, centroid in the face).
//    Exact combinatorial test: the triangles, each oriented counterclockwise about the
//    face normal (exact orient3d against a point far off the plane), use every directed
//    edge at most once; an edge used in one direction only is a subsegment of a boundary
//    segment of the face, every boundary subsegment is used in exactly one direction and
//    every interior-segment subsegment in both (so the triangles form a 2-manifold whose
//    boundary is the face's boundary); plus a sanity check that their total area,
//    projected on the face's plane, is the face's within a relative tolerance (which
//    catches a covering that wraps twice). The triangles are compared with the face mesh
//    too, for information only: a face mesh and the 3D mesh may legitimately choose
//    different diagonals of cocircular points (each breaks ties by its own perturbation).
//    A tet whose four vertices all lie on one face (a sliver of rounding height lying
//    flat in it, two or more of its triangles on the face) is counted apart: the face
//    then is covered twice, so it is reported uncovered too.
//  - The 3D mesh passes Delaunay3::is_valid() (exact; the cost of a stage's invariants,
//    dominated by exact insphere tests on cospherical points, so it is optional).
#pragma once

#include "sharpmesh/modules/mesh_export.hpp"
#include "sharpmesh/modules/mesh_store.hpp"

#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace sharpmesh {

struct ConformityOptions {
  // Run Delaunay3::is_valid() (exact, O(mesh)).
  bool check_mesh_validity = true;
  // Check the box's faces and segments too. A mesh of the enclosed domain only
  // (QualityOptions::skip_exterior) leaves them unrefined: they are not part of it.
  bool box = true;
  // Relative deviation allowed between a face's area and the summed area of its mesh
  // triangles (both projected on the face's plane). The areas are computed in double
  // precision from coordinates of which the Steiner ones are rounded (relative error
  // ~1e-16 each), so 1e-9 leaves a wide margin while a missing or doubled triangle of
  // any visible size is caught.
  double area_tolerance = 1e-9;
  // How many offenders of each kind the report lists.
  std::size_t max_examples = 5;
};

struct ConformityReport {
  // Subsegments.
  std::size_t num_subsegments = 0;
  std::size_t missing_subsegments = 0;       // not edges of the 3D mesh
  std::vector<Subsegment> missing_examples;  // the first few

  // Faces.
  struct FaceDefect {
    Index face = kNoIndex;
    std::size_t triangles = 0;           // mesh triangles on the face
    std::size_t open_edges = 0;          // edges used once that are no boundary subsegment
    std::size_t uncovered_boundary = 0;  // boundary subsegments used by no triangle (or both ways)
    std::size_t uncovered_interior = 0;  // interior-segment subsegments not used both ways
    std::size_t repeated_edges = 0;      // directed edges used twice (overlap)
    std::size_t flat_triangles = 0;      // triangles perpendicular to the face (orientation zero)
    double area_deviation = 0;           // |sum of areas - face area| / face area
  };
  std::size_t num_faces = 0;
  std::size_t uncovered_faces = 0;
  std::vector<FaceDefect> uncovered_examples;  // the first few
  std::size_t num_face_triangles = 0;          // mesh triangles on input faces
  // Tets with two or more of their triangles on the same input face (flat in it).
  std::size_t flat_tets_on_faces = 0;
  double max_area_deviation = 0;
  // Information: inside face-mesh triangles that are not triangles of the 3D mesh (0
  // when both break cocircular ties alike; never a failure by itself).
  std::size_t face_mesh_triangles_not_in_mesh = 0;

  // The 3D mesh.
  bool mesh_checked = false;
  bool mesh_valid = true;
  std::string mesh_invalid_reason;

  bool conforms() const {
    return missing_subsegments == 0 && uncovered_faces == 0 && flat_tets_on_faces == 0 &&
           mesh_valid;
  }
  // One line when it conforms ("conformity: ok, ..."), else several, each ending '\n'
  // except the last.
  std::string summary() const;
};

// The check; `face_triangles` are mesh_face_triangles(store) when the caller has them.
ConformityReport check_conformity(const MeshStore& store,
                                  std::span<const MeshTriangleOnFace> face_triangles,
                                  const ConformityOptions& options = {});
ConformityReport check_conformity(const MeshStore& store, const ConformityOptions& options = {});

}  // namespace sharpmesh
