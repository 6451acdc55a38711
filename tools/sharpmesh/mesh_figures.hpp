// `sharpmesh mesh --figures DIR`: the SVG pictures of a run (issue #7 section 2;
// docs/figures.md, docs/tool.md): per chosen face its triangulation after every stage side
// by side, histograms of the radius-edge ratio and of the dihedral angles of the mesh
// written, and the vertex count after each stage.
#pragma once

#include "sharpmesh/io/svg_figures.hpp"
#include "sharpmesh/io/tet_mesh.hpp"
#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/stage.hpp"

#include <map>
#include <span>
#include <string>
#include <vector>

namespace sharpmesh::cli {

// The input face (box faces excluded) with the smallest angle (Plc::angles().per_face),
// the lowest id on ties; kNoIndex when the input has no face.
Index default_figure_face(const Plc& plc);

// Face f's face mesh in the store as a drawing in the face's frame: its triangles
// (outside the face: `outside`; collar simplices: `collar`), its subsegments bold, the
// points by kind. Empty (no points) while the face meshes are not built.
FaceDrawing face_drawing(const MeshStore& store, Index face, const std::string& title);

class MeshFigures {
 public:
  MeshFigures(std::string dir, std::vector<Index> faces)
      : dir_(std::move(dir)), faces_(std::move(faces)) {}
  const std::vector<Index>& faces() const { return faces_; }
  // After each stage (the pipeline's snapshot observer): the drawings of the faces.
  void record(const MeshStore& store, const StageReport& report);
  // Writes DIR/face<F>.svg per face, DIR/radius_edge.svg and DIR/dihedral.svg of `mesh`
  // (the mesh written), DIR/stages.svg of the reports; returns the paths written.
  std::vector<std::string> write(const TetMesh& mesh, std::span<const StageReport> reports,
                                 double kappa) const;

 private:
  std::string dir_;
  std::vector<Index> faces_;
  std::map<Index, std::vector<FaceDrawing>> series_;
};

}  // namespace sharpmesh::cli
