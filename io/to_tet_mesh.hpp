// The store's mesh as the writers' TetMesh (io/tet_mesh.hpp): what a program that embeds
// the library writes after running a pipeline, and what the `sharpmesh mesh` tool writes.
//
//   Pipeline p = make_default_pipeline(Plc::build(input), options);
//   p.run();
//   write_mesh(domain_mesh(p.store()), "out", {"node", "vtu"});
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"
#include "sharpmesh/modules/mesh_export.hpp"
#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/regions.hpp"

#include <span>

namespace sharpmesh {

// Every finite tet of the store's 3D mesh (the enclosing box filled), right-handed, with
// its region attribute (modules/regions.hpp); the vertices, in the input's coordinates
// (Plc::to_input undoes Plc::build's scaling), with their owners and kinds;
// the subsegments that are mesh edges (marker: segment id) and the mesh triangles on input
// faces (marker: face id; `face_triangles` as mesh_face_triangles(store) returns them, and
// `regions` computed from them).
TetMesh to_tet_mesh(const MeshStore& store, const Regions& regions,
                    std::span<const MeshTriangleOnFace> face_triangles);
// The same, computing the face triangles and the regions.
TetMesh to_tet_mesh(const MeshStore& store);

// `full` (to_tet_mesh of the store whose 3D mesh is `dt`) without the tets of dropped
// regions (exterior and holes: RegionInfo::dropped), without the vertices no kept tet uses
// (the others renumbered densely in their order), and without the boundary triangles and
// subsegments that are no face or edge of a kept tet.
TetMesh drop_regions(const TetMesh& full, const Regions& regions, const Delaunay3& dt);

// The mesh of the domain: to_tet_mesh without the exterior and the holes where the input
// encloses volume (Regions::encloses_volume), else the whole box mesh (an input that
// encloses nothing, such as the paper's wheels, has no domain but the box).
TetMesh domain_mesh(const MeshStore& store);

}  // namespace sharpmesh
