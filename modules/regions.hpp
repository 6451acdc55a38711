// Regions of the 3D mesh: the tetrahedra grouped by flood fill across the triangles that
// do not lie on input faces (docs/tool.md, "Regions"), with the .poly region and hole points honoured
// (Plc::regions(), Plc::volume_holes()). docs/tool.md, "Regions", is the user's view.
//
// Conventions (TetGen-compatible where TetGen has one):
//  - A region is a face-connected set of finite tets, two tets being connected when they
//    share a triangle that is not a triangle of an input face (mesh_face_triangles). Box
//    faces are the hull and bound everything.
//  - The EXTERIOR is every region with a tet on the hull (touching the enclosing box);
//    region indices 0.. of regions() are the exterior ones (one in practice), then the
//    others in increasing order of their smallest tet (tets compared as sorted vertex-id
//    quadruples), so indices do not depend on tet ids or on the thread count.
//  - Attributes (the tet_region written in the outputs):
//      a region containing a region point: that point's attribute (rounded to the nearest
//        int; the first region point in file order when several lie in one region);
//      a HOLE (a non-exterior region containing a hole point): min(0, smallest region
//        attribute of the input) - 1, i.e. -1 for inputs without negative attributes;
//        a hole point in the exterior is ignored (the exterior is never a hole);
//      the exterior without a region point: 0;
//      every other region: max(0, largest region attribute) + 1, + 2, ... in index order.
//  - A region or hole point is located in the mesh (exact point location); when it lies on
//    a triangle, edge or vertex shared by tets of different regions (on an input face), it
//    belongs to the first of those regions in this order: interior non-hole regions by
//    index, then holes, then the exterior; a warning is logged. Points outside the box are
//    ignored with a warning.
//  - The regions are those of the mesh as it is: exact once the mesh conforms (after
//    Step 3; modules/conformity.hpp checks it). Before that, an input face not yet made of
//    mesh triangles lets the flood fill through, and regions merge.
#pragma once

#include "sharpmesh/kernels/delaunay3.hpp"
#include "sharpmesh/modules/mesh_export.hpp"
#include "sharpmesh/modules/mesh_store.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace sharpmesh {

struct RegionInfo {
  int attribute = 0;      // the region id written for its tets
  bool exterior = false;  // has a tet on the hull (the enclosing box)
  bool hole = false;      // contains a hole point (never the exterior)
  std::size_t num_tets = 0;
  Index region_point = kNoIndex;  // the Plc::regions() entry giving the attribute, or kNoIndex
  // Dropped by --drop-exterior (and skipped by Step 3 with QualityOptions::skip_exterior).
  bool dropped() const { return exterior || hole; }
};

class Regions {
 public:
  static constexpr Index kNoRegion = kNoIndex;

  std::span<const RegionInfo> regions() const { return regions_; }
  std::size_t num_regions() const { return regions_.size(); }
  // Region index of tet slot t of the Delaunay3 the regions were computed on (kNoRegion
  // for dead and infinite slots).
  Index region_of_tet(Delaunay3::TetId t) const {
    return t < tet_region_.size() ? tet_region_[t] : kNoRegion;
  }
  // One attribute per finite tet, in Delaunay3::for_each_finite_tet order (ascending tet
  // id), as the tool's TetMesh conversion enumerates them.
  std::vector<int> tet_attributes(const Delaunay3& dt) const;
  // True when some region is neither the exterior nor a hole: the input encloses a volume
  // that --drop-exterior keeps.
  bool encloses_volume() const;
  // Number of finite tets in dropped (exterior or hole) regions.
  std::size_t num_dropped_tets() const;
  // One flag per tet slot of `dt` (the Delaunay3 the regions were computed on): 1 for the
  // tets of dropped regions, as quality_report's `excluded` takes them (the tets a domain
  // mesh leaves out).
  std::vector<char> dropped_tet_flags(const Delaunay3& dt) const;

 private:
  friend Regions compute_regions(const MeshStore&, std::span<const MeshTriangleOnFace>);
  friend class RegionLocator;
  // The flood fill and attributes; tets with excluded[t] (when not empty) are left out.
  static Regions compute(const MeshStore& store, std::span<const MeshTriangleOnFace> face_triangles,
                         std::span<const char> excluded);
  std::vector<RegionInfo> regions_;
  std::vector<Index> tet_region_;  // per tet slot
};

// The regions of the store's 3D mesh. `face_triangles` are mesh_face_triangles(store)
// (passed in when the caller has them already).
Regions compute_regions(const MeshStore& store, std::span<const MeshTriangleOnFace> face_triangles);
Regions compute_regions(const MeshStore& store);

// Per tet slot of the store's 3D mesh: 1 when the tet's closure meets an input face (box
// faces excluded), exactly by orient3d (a coplanar edge-triangle pair counts as meeting).
std::vector<char> tets_touching_input_faces(const MeshStore& store);

// A snapshot of a store's 3D mesh with its regions, for point queries while the store
// keeps changing (Step 3 skips tets outside the domain with QualityOptions::skip_exterior).
// When the mesh conforms (modules/conformity.hpp, without the validity check) its regions
// are compute_regions'. When it does not (after Step 2c, before Step 3 made the faces
// unions of mesh triangles) it stays sound: its flood fill then does not enter BOUNDARY
// tets, those whose closure meets an input face (box faces excluded; exact orient3d tests,
// a coplanar edge-triangle pair counted as meeting), so no region reaches across a face;
// a point in a boundary tet is never exterior. Right after Step 2c nearly every tet touches
// the input, so such a snapshot skips little: rebuild it when the mesh conforms (in Step 3,
// whenever the collar, subsegment and face queues are empty). Building costs O(mesh) (the
// copy, the conformity test, the flood fill); const methods are thread-safe
// (Delaunay3::locate is) and cost one point location.
class RegionLocator {
 public:
  // region_of's answer for a point in a boundary tet only.
  static constexpr int kBoundary = -2;

  explicit RegionLocator(const MeshStore& store);

  // The snapshot's regions (boundary tets have Regions::kNoRegion), numbered and
  // attributed as compute_regions does.
  const Regions& regions() const { return regions_; }
  // Whether the mesh conformed when the snapshot was taken (no boundary tets then).
  bool conforming() const { return conforming_; }
  // Index into regions().regions() of the region containing p, by the boundary rule of
  // the header comment; kBoundary when every tet containing p is a boundary tet; -1 when
  // p is outside the enclosing box. `hint`: a vertex of the snapshot near p (a store
  // vertex id older than the snapshot), where the walk starts.
  int region_of(const Vec3& p, Index hint = kNoIndex) const;
  // p lies outside the domain --drop-exterior keeps: outside the box, or every tet of the
  // snapshot containing p is in the exterior or a hole. A point in or on a boundary tet,
  // or on an input face between the domain and the exterior, is not exterior, so
  // refinement near the input is never skipped.
  bool is_exterior(const Vec3& p, Index hint = kNoIndex) const;
  // is_exterior for the points strictly inside a tet of the snapshot, without a point
  // location: tet slot t of the snapshot holds the finite tet with vertex ids `sorted`
  // (ascending; the store's tet ids are the snapshot's for tets older than it), and its
  // region decides. std::nullopt when slot t holds another tet (or none).
  std::optional<bool> tet_is_exterior(Delaunay3::TetId t, const std::array<Index, 4>& sorted) const;

 private:
  Delaunay3 mesh_;
  Regions regions_;
  bool conforming_ = false;
};

namespace detail {
// The finite tets of `dt` whose closure contains p (one for a point inside a tet, more on
// a face, an edge or a vertex), by exact point location; empty outside the hull.
void tets_containing(const Delaunay3& dt, const Vec3& p, Delaunay3::VertexId hint,
                     std::vector<Delaunay3::TetId>& out);
// The region among those of `tets` that a point touching all of them belongs to (the
// boundary rule above); kNoRegion when `tets` is empty.
Index preferred_region(const Regions& regions, std::span<const Delaunay3::TetId> tets);
}  // namespace detail

}  // namespace sharpmesh
