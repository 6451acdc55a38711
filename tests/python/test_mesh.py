"""tetrahedralize(): arrays in and out, markers and regions carried, and the same mesh as
the tool's `sharpmesh mesh` on the same input."""

import numpy as np
import pytest

import sharpmesh
from conftest import (cube, needle, needs_tool, nested_cubes, pyramid, signed_volumes,
                      tool_mesh, triangles, write_poly, write_surface)


def check_mesh_arrays(m):
    n, t = len(m.points), len(m.tets)
    assert m.points.dtype == np.float64 and m.points.shape == (n, 3)
    assert m.tets.dtype == np.int64 and m.tets.shape == (t, 4)
    assert m.tet_regions.shape == (t,)
    assert m.boundary_faces.shape == (len(m.boundary_markers), 3)
    assert m.boundary_face_ids.shape == m.boundary_markers.shape
    assert m.edges.shape == (len(m.edge_markers), 2)
    for a in (m.point_kinds, m.point_owner_dim, m.point_owner_id, m.point_markers):
        assert a.shape == (n,)
    assert t > 0 and m.tets.min() >= 0 and m.tets.max() < n
    # Right-handed: positive volume, up to the rounding of the volume of a flat collar tet.
    v = signed_volumes(m)
    assert (v > -1e-15).all() and (v > 0).mean() > 0.99, "tets are right-handed"
    assert set(np.unique(m.point_kinds)) <= {0, 1, 2, 3}


def test_cube_is_six_tets_of_its_corners():
    points, faces = cube()
    m = sharpmesh.tetrahedralize(points, faces)
    check_mesh_arrays(m)
    assert m.status == "complete" and m.completed
    assert len(m.points) == 8 and len(m.tets) == 6
    assert sorted(map(tuple, m.points)) == sorted(map(tuple, points))
    assert np.isclose(signed_volumes(m).sum(), 1.0)
    assert len(m.boundary_faces) == 12  # two triangles per square
    assert m.stats["written"] == {"vertices": 8, "tets": 6, "exterior_dropped": True}
    assert m.stats["plan"]["strategy"] == "direct" and m.stats["completed"] is True
    assert m.stats["conformity"]["conforms"] is True
    assert m.stats["theorem4"]["theorem4"] is True


def test_float32_and_integer_coordinates_come_back_as_float64_exactly():
    points, faces = pyramid()
    for given in (points.astype(np.float32), (points * 2).astype(np.int32)):
        m = sharpmesh.tetrahedralize(given, faces)
        assert m.points.dtype == np.float64
        # Every input point is a mesh vertex, with exactly its coordinates.
        kept = {tuple(p) for p in m.points}
        assert all(tuple(np.float64(c) for c in p) in kept for p in given)


def test_face_markers_are_carried_to_the_boundary_triangles():
    points, faces = cube()
    markers = np.array([11, 12, 13, 14, 15, 16])
    m = sharpmesh.tetrahedralize(points, faces, face_markers=markers)
    assert sorted(np.unique(m.boundary_markers)) == list(markers)
    for f, quad in enumerate(faces):
        # Every triangle marked as face f lies in face f's plane.
        tris = m.boundary_faces[m.boundary_markers == markers[f]]
        assert len(tris) == 2
        assert (m.boundary_face_ids[m.boundary_markers == markers[f]] == f).all()
        axis = np.flatnonzero(np.ptp(points[quad], axis=0) == 0)[0]
        assert (m.points[tris][:, :, axis] == points[quad[0], axis]).all()
    # Without markers, a triangle's marker is its face's index.
    m = sharpmesh.tetrahedralize(points, faces)
    assert (m.boundary_markers == m.boundary_face_ids).all()


def test_region_attributes_and_holes():
    points, faces = nested_cubes()
    regions = [[0.25, 0.25, 0.25, 3], [1, 1, 1, 7]]
    m = sharpmesh.tetrahedralize(points, faces, regions=regions)
    centroids = m.points[m.tets].mean(axis=1)
    inside = np.all((centroids > 0.5) & (centroids < 1.5), axis=1)
    assert set(m.tet_regions[inside]) == {7} and set(m.tet_regions[~inside]) == {3}
    assert m.stats["regions"]["holes"] == 0
    # A hole point in the inner cube leaves it out of the domain.
    m = sharpmesh.tetrahedralize(points, faces, holes=[[1, 1, 1]])
    centroids = m.points[m.tets].mean(axis=1)
    assert not np.all((centroids > 0.5) & (centroids < 1.5), axis=1).any()
    assert np.isclose(signed_volumes(m).sum(), 8 - 1)
    assert m.stats["regions"]["holes"] == 1


def test_polygon_forms_are_equivalent():
    points, faces = pyramid()
    as_list = sharpmesh.tetrahedralize(points, faces)
    as_facets = sharpmesh.tetrahedralize(points, [[np.array(f)] for f in faces])
    assert len(as_list.points) == len(as_facets.points) == 5
    assert np.array_equal(as_list.tets, as_facets.tets)
    tris = [f for f in faces if len(f) == 3] + [[0, 1, 2], [0, 2, 3]]
    as_array = sharpmesh.tetrahedralize(points, np.array(tris, dtype=np.uint16))
    as_tuples = sharpmesh.tetrahedralize(points, [tuple(t) for t in tris])
    assert np.array_equal(as_array.tets, as_tuples.tets)
    # The base split in two is a face more, with the diagonal a segment of the mesh.
    assert as_array.stats["plc"] == {"vertices": 5, "segments": 9, "faces": 6}


def test_segments_and_their_markers():
    points, faces = cube()
    points = np.vstack([points, [[0.3, 0.3, 0.3], [0.7, 0.6, 0.5]]])
    m = sharpmesh.tetrahedralize(points, faces, segments=[[8, 9]], segment_markers=[42])
    on_segment = m.edges[m.edge_markers == 42]
    assert len(on_segment) >= 1
    # The chain of mesh edges along the segment runs from one end to the other.
    ends = np.unique(on_segment.ravel(), return_counts=True)
    end_points = m.points[ends[0][ends[1] == 1]]
    assert sorted(map(tuple, end_points)) == sorted([tuple(points[8]), tuple(points[9])])


def test_threads_do_not_change_the_mesh():
    points, faces = needle(10)
    one = sharpmesh.tetrahedralize(points, faces, threads=1)
    two = sharpmesh.tetrahedralize(points, faces, threads=2)
    assert np.array_equal(one.points, two.points) and np.array_equal(one.tets, two.tets)


def test_sharp_case_gets_a_collar_and_theorem_4():
    points, faces = needle(10)
    m = sharpmesh.tetrahedralize(points, faces, check=True)
    check_mesh_arrays(m)
    # Steps 0, 1a, 1b, 2c, 3 where Lemma 7 holds after 2c (the default), else the paper's.
    assert m.stats["plan"]["strategy"] == "collar after 1b"
    assert m.stats["options"]["collar_after_1b"] is True
    assert [s["stage"] for s in m.stats["stages"]] == ["0", "1a", "1b", "2c", "lemma 7", "3",
                                                      "coarsen", "slivers"]
    paper = sharpmesh.tetrahedralize(points, faces, collar_after_1b=False)
    assert paper.stats["plan"]["strategy"] == "paper"
    assert [s["stage"] for s in paper.stats["stages"]] == list(sharpmesh.STAGES) + ["coarsen", "slivers"]
    assert len(m.points) < len(paper.points)
    assert (m.point_kinds == sharpmesh.POINT_KINDS.index("collar")).any()
    assert m.stats["theorem4"]["theorem4"] is True
    assert m.stats["check"]["valid"] is True
    assert np.isclose(signed_volumes(m).sum(), abs(np.linalg.det(points[1:] - points[0])) / 6)


def test_the_paper_variants_as_arguments():
    points, faces = needle(10)
    kw = dict(strategy="paper")
    default = sharpmesh.tetrahedralize(points, faces, **kw)
    halves = sharpmesh.tetrahedralize(points, faces, split_parts=2, **kw)
    quarters = sharpmesh.tetrahedralize(points, faces, split_parts=4, **kw)
    assert halves.stats["options"]["split_parts"] == 2 and quarters.stats["options"]["split_parts"] == 4
    assert len(halves.points) != len(quarters.points)
    assert (default.point_kinds == 3).any()
    # Without a collar the refinement near the 10 degree angle need not end (the paper's
    # point): on the pyramid it does, without collar points.
    p, f = pyramid()
    assert (sharpmesh.tetrahedralize(p, f, **kw).point_kinds == 3).any()
    assert not (sharpmesh.tetrahedralize(p, f, collar="none", **kw).point_kinds == 3).any()
    up_to_2b = sharpmesh.tetrahedralize(points, faces, until="2b")
    assert [s["stage"] for s in up_to_2b.stats["stages"]] == ["0", "1a", "1b", "2a", "2b"]
    box = sharpmesh.tetrahedralize(points, faces, domain="box")
    assert box.stats["plan"]["domain"] == "box" and (box.point_kinds == 1).any()


def test_snapshots_after_every_stage():
    points, faces = pyramid()
    m = sharpmesh.tetrahedralize(points, faces, strategy="paper", snapshots=True)
    stages = [s["stage"] for s in m.stats["stages"]]
    assert list(m.snapshots) == stages
    for s in m.stats["stages"]:
        snap = m.snapshots[s["stage"]]
        assert snap.stats is None
        assert len(snap.points) == s["vertices"] and len(snap.tets) == s["tets"]
    # A snapshot is the whole box; the result the domain inside the pyramid.
    assert len(m.snapshots["3"].points) > len(m.points)


def test_progress_sees_every_stage():
    points, faces = needle(10)
    calls = []
    sharpmesh.tetrahedralize(points, faces, collar_after_1b=False,
                             progress=lambda stage, c: calls.append((stage, c)))
    done = [stage for stage, c in calls if c["completed"]]
    assert done[:7] == list(sharpmesh.STAGES)
    assert all({"vertices", "inserted", "queue", "seconds", "rate"} <= set(c) for _, c in calls)


# ---- the same as the tool -----------------------------------------------------------------

def same_as_tool(tmp_path, mesh, input_path, *options):
    points, tets, regions, stats = tool_mesh(tmp_path, input_path, *options)
    assert stats["written"] == mesh.stats["written"]
    assert np.array_equal(points, mesh.points)
    assert np.array_equal(tets, mesh.tets)
    assert np.array_equal(regions, mesh.tet_regions)
    # The report has the tool's fields, with the same values but times and names.
    for key in ("plc", "vertices", "tets", "written", "regions", "conformity", "theorem4", "completed"):
        assert stats.get(key) == mesh.stats.get(key), key
    assert [s["stage"] for s in stats["stages"]] == [s["stage"] for s in mesh.stats["stages"]]
    assert [s["vertices"] for s in stats["stages"]] == [s["vertices"] for s in mesh.stats["stages"]]
    assert set(mesh.stats) == set(stats) and set(mesh.stats["options"]) <= set(stats["options"])
    def plan(s):
        p = dict(s["plan"])
        p["abandoned_stages"] = [{k: v for k, v in a.items() if k != "seconds"}
                                 for a in p["abandoned_stages"]]
        return p
    assert plan(mesh.stats) == plan(stats)


@needs_tool
@pytest.mark.parametrize("name", ["cube", "pyramid", "needle10", "nested_cubes"])
def test_same_mesh_as_the_tool(tmp_path, name):
    points, faces = {"cube": cube, "pyramid": pyramid, "needle10": lambda: needle(10),
                     "nested_cubes": nested_cubes}[name]()
    poly = write_poly(tmp_path / f"{name}.poly", points, faces)
    mesh = sharpmesh.tetrahedralize(points, faces, face_markers=np.arange(1, len(faces) + 1))
    same_as_tool(tmp_path, mesh, poly)
    # And through read(): the file's PLC is the arrays' PLC.
    plc = sharpmesh.read(poly)
    assert np.array_equal(plc.points, points)
    assert np.array_equal(plc.tetrahedralize().tets, mesh.tets)


@needs_tool
def test_same_mesh_as_the_tool_with_options(tmp_path):
    points, faces = needle(20)
    poly = write_poly(tmp_path / "n.poly", points, faces)
    mesh = sharpmesh.tetrahedralize(points, faces, split_parts=4, collar="everywhere", kappa=2.5,
                                    face_witnesses="disjoint", domain="box")
    same_as_tool(tmp_path, mesh, poly, "--split-parts", 4, "--collar", "everywhere",
                 "--kappa", 2.5, "--face-witnesses", "disjoint", "--keep-box")
    points, faces = needle(10)
    poly = write_poly(tmp_path / "n10.poly", points, faces)
    for options, flags in ((dict(slivers=False), ["--no-slivers"]),
                           (dict(coarsen=False), ["--no-coarsen"]),
                           (dict(sliver_moves=False), ["--no-sliver-moves"]),
                           (dict(sliver_angle=5), ["--sliver-angle", 5]),
                           (dict(strategy="paper", until="2c"), ["--strategy", "paper", "--until", "2c"])):
        same_as_tool(tmp_path, sharpmesh.tetrahedralize(points, faces, **options), poly, *flags)


@needs_tool
def test_meshio_vtu_from_an_stl_has_the_tools_counts(tmp_path):
    meshio = pytest.importorskip("meshio")
    points, faces = pyramid()
    stl = write_surface(tmp_path / "pyramid.stl", points, triangles(faces), "stl")
    mesh = sharpmesh.read(stl).tetrahedralize()
    mesh.to_meshio().write(str(tmp_path / "pyramid.vtu"))
    back = meshio.read(str(tmp_path / "pyramid.vtu"))
    tool_points, tool_tets, _, _ = tool_mesh(tmp_path, stl)
    assert len(back.points) == len(tool_points) and len(back.cells_dict["tetra"]) == len(tool_tets)
    assert np.array_equal(back.points, tool_points)
    assert np.array_equal(back.cells_dict["tetra"], tool_tets)
    assert np.array_equal(back.cell_data["region"][0], mesh.tet_regions)
    # With the boundary triangles and their markers.
    mesh.to_meshio(boundary=True).write(str(tmp_path / "b.vtu"))
    back = meshio.read(str(tmp_path / "b.vtu"))
    assert len(back.cells_dict["triangle"]) == len(mesh.boundary_faces)


def test_pyvista_is_optional():
    points, faces = cube()
    m = sharpmesh.tetrahedralize(points, faces)
    try:
        import pyvista  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pyvista"):
            m.to_pyvista()
        return
    grid = m.to_pyvista()
    assert grid.n_points == 8 and grid.n_cells == 6
