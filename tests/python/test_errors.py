"""Bad input raises InputError (a ValueError) with the tool's message, the vertex limit a
VertexLimitError carrying the partial mesh, and no input crashes the interpreter."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import sharpmesh
from conftest import cube, needle, needs_tool, pyramid, run_tool, write_poly


def raises_input_error(match, *args, **kwargs):
    with pytest.raises(sharpmesh.InputError, match=match) as e:
        sharpmesh.tetrahedralize(*args, **kwargs)
    assert isinstance(e.value, ValueError)
    return str(e.value)


def test_exception_classes():
    assert issubclass(sharpmesh.InputError, ValueError)
    assert issubclass(sharpmesh.PrecisionError, sharpmesh.InputError)
    assert issubclass(sharpmesh.MeshingError, RuntimeError)
    assert issubclass(sharpmesh.VertexLimitError, sharpmesh.MeshingError)


def test_bad_coordinates():
    points, faces = cube()
    nan = points.copy()
    nan[3, 1] = np.nan
    raises_input_error("vertex 3 has a non-finite coordinate", nan, faces)
    inf = points.copy()
    inf[5, 2] = -np.inf
    raises_input_error("vertex 5 has a non-finite coordinate", inf, faces)
    raises_input_error(r"points: expected an array of shape \(n, 3\)", np.zeros((4, 2)), [])
    raises_input_error("points: expected an array", "not points", faces)
    raises_input_error("points: expected an array", [[0, 0, 0], [1, 0]], [])
    raises_input_error("duplicate points: vertex 0 and vertex 8", np.vstack([points, points[:1]]), faces)


def test_bad_ids():
    points, faces = cube()
    faces = [list(f) for f in faces]
    raises_input_error(r"faces\[6\]\[2\]: vertex id 8 is out of range \(there are 8 points\)",
                       points, faces + [[0, 1, 8]])
    raises_input_error(r"faces\[6\]\[1\]: vertex id -1 is out of range", points, faces + [[0, -1, 2]])
    raises_input_error("out of range", points, np.array(faces + [[0, 1, 2, 2**40]]))
    raises_input_error("expected integers", points, np.array(faces, dtype=float))
    raises_input_error(r"faces\[0\]: an empty polygon", points, [[]])
    raises_input_error(r"segments\[0\]\[1\]: vertex id 9", points, faces, segments=[[0, 9]])
    raises_input_error(r"segments: expected an array of shape \(k, 2\)", points, faces, segments=[[0, 1, 2]])
    raises_input_error("face_markers: expected one marker per entry", points, faces, face_markers=[1, 2])
    raises_input_error("marker .* does not fit a 32-bit int", points, faces,
                       face_markers=[2**40, 0, 0, 0, 0, 0])
    raises_input_error("regions: expected an array of shape", points, faces, regions=[[0.5, 0.5]])


def test_bad_plcs():
    points, faces = cube()
    raises_input_error("the PLC is empty", np.zeros((0, 3)), [])
    raises_input_error("the PLC is empty", [], None)
    raises_input_error("off the facet's plane", points, [[0, 1, 3, 4]])
    # A triangle through the cube's inside, crossing its faces.
    raises_input_error("", points, np.vstack([faces, [[0, 3, 7, 4]]]))
    raises_input_error("encloses no volume", points, faces[:3], domain="enclosed")


def test_bad_options():
    points, faces = pyramid()
    raises_input_error("kappa .* must be a number >= 2", points, faces, kappa=1.5)
    raises_input_error("kappa", points, faces, kappa=float("nan"))
    raises_input_error("kappa: expected a number", points, faces, kappa="big")
    raises_input_error("split_parts", points, faces, split_parts=3)
    raises_input_error("collar: expected one of", points, faces, collar="sometimes")
    raises_input_error("max_vertices: expected a vertex count from 0", points, faces, max_vertices=-5)
    raises_input_error("max_vertices", points, faces, max_vertices=2**70)
    raises_input_error("threads: expected 0 .* up to 1024, found 65537", points, faces, threads=65537)
    raises_input_error("domain: expected one of", points, faces, domain="everything")
    raises_input_error("until: expected one of", points, faces, until="4")
    raises_input_error("box_margin", points, faces, box_margin=0)
    with pytest.raises(TypeError):
        sharpmesh.tetrahedralize(points, faces, progress=42)


def test_precision_error_is_bad_input():
    points, faces = cube()
    # A vertex 1e-17 above the bottom face: a point the refinement constructs rounds onto it.
    msg = raises_input_error("features closer than double precision can separate",
                             np.vstack([points, [[0.5, 0.5, 1e-17]]]), faces, max_vertices=100000)
    assert msg.startswith("<arrays>: ")


@needs_tool
def test_input_error_messages_are_the_tools(tmp_path):
    points, faces = cube()
    bad = points.copy()
    bad[7] = bad[0]
    poly = write_poly(tmp_path / "dup.poly", bad, faces)
    tool = run_tool("mesh", poly, "-o", tmp_path / "out", check=False)
    assert tool.returncode == 2
    with pytest.raises(sharpmesh.InputError) as e:
        sharpmesh.read(poly).tetrahedralize()
    assert tool.stderr.strip() == f"sharpmesh: error: {e.value}"


def test_vertex_limit_raises_with_the_partial_mesh():
    points, faces = needle(5)
    with pytest.raises(sharpmesh.VertexLimitError, match="vertex limit of 300 vertices") as e:
        sharpmesh.tetrahedralize(points, faces, max_vertices=300)
    partial = e.value.result
    assert isinstance(partial, sharpmesh.Mesh)
    assert partial.status == "vertex_limit" and not partial.completed
    assert 0 < len(partial.points) <= 300 and len(partial.tets) > 0
    assert partial.stats["completed"] is False and "vertex limit" in partial.stats["error"]
    assert partial.stats["stages"][-1]["completed"] is False
    assert partial.stats["written"]["exterior_dropped"] is False  # written whole, as the tool does
    if _has("meshio"):
        assert len(partial.to_meshio().points) == len(partial.points)


@needs_tool
def test_vertex_limit_partial_mesh_is_the_tools(tmp_path):
    points, faces = needle(5)
    poly = write_poly(tmp_path / "n.poly", points, faces)
    tool = run_tool("mesh", poly, "-o", tmp_path / "t", "--max-vertices", 300, check=False)
    assert tool.returncode == 1
    with pytest.raises(sharpmesh.VertexLimitError) as e:
        sharpmesh.tetrahedralize(points, faces, max_vertices=300)
    from conftest import read_ele, read_node
    assert np.array_equal(read_node(tmp_path / "t"), e.value.result.points)
    assert np.array_equal(read_ele(tmp_path / "t")[0], e.value.result.tets)


def _has(module):
    try:
        __import__(module)
        return True
    except ImportError:
        return False


GARBAGE = textwrap.dedent("""
    import numpy as np, sharpmesh
    rng = np.random.default_rng(7)
    cases = [
        (np.full((4, 3), np.nan), [[0, 1, 2]]),
        (np.array([[1e308, 1e308, 1e308], [-1e308, 0, 0], [0, -1e308, 0], [0, 0, 1e308]]), [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]),
        (np.array([[5e-324, 0, 0], [0, 5e-324, 0], [0, 0, 5e-324], [0, 0, 0]]), [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]),
        (np.zeros((3, 3)), [[0, 1, 2]]),
        (np.zeros((0, 3)), [[0, 1, 2]]),
        (np.eye(3), [[0, 1, 2, 0, 1, 2]]),
        (np.eye(3), [[0, 0, 0]]),
        (np.eye(3), [[0], [1, 2], [0, 1, 2]]),
        (np.eye(3), [[[0, 1, 2], [0, 1, 2]]]),
        (np.eye(3), [[0, 1, 2], [0, 1, 2]]),
        (np.eye(3), np.zeros((5, 0), dtype=int)),
        (np.eye(3), [[0, 1, 2]] * 3),
    ]
    for _ in range(40):
        n = int(rng.integers(1, 12))
        pts = rng.normal(size=(n, 3)) * 10.0 ** rng.integers(-8, 8)
        faces = [list(rng.integers(0, n, size=int(rng.integers(1, 6)))) for _ in range(int(rng.integers(0, 6)))]
        cases.append((pts, faces))
    ok = bad = 0
    for i, (pts, faces) in enumerate(cases):
        try:
            sharpmesh.tetrahedralize(pts, faces, max_vertices=20000, holes=[[0, 0, 0]])
            ok += 1
        except sharpmesh.InputError:
            bad += 1
        except sharpmesh.MeshingError as e:
            bad += 1
    print("ok", ok, "refused", bad)
""")


def test_garbage_never_crashes_the_interpreter():
    r = subprocess.run([sys.executable, "-c", GARBAGE], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.startswith("ok ")
    ok, refused = int(r.stdout.split()[1]), int(r.stdout.split()[3])
    assert refused > 0
