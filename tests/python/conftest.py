"""Inputs and helpers of the Python package's tests (tests/python/CMakeLists.txt runs them
with the package of the build tree on PYTHONPATH and SHARPMESH_TOOL naming the tool).

Every input is made here as numpy arrays: the paper's pyramid, the unit cube, nested
cubes, and a sharp case (a tetrahedron with a small dihedral angle). Files the tool reads
are written from the same arrays, so the package and the tool mesh the same input."""

import json
import os
import struct
import subprocess

import numpy as np
import pytest

import sharpmesh

TOOL = os.environ.get("SHARPMESH_TOOL", "")


def cube(lo=0.0, hi=1.0, first=0):
    """An axis-parallel cube [lo, hi]^3: 8 points, 6 quadrilaterals (vertex ids from first)."""
    p = np.array([[x, y, z] for z in (lo, hi) for y in (lo, hi) for x in (lo, hi)], dtype=np.float64)
    # Vertex index = x + 2y + 4z (0/1 for lo/hi).
    quads = np.array([[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4],
                      [1, 3, 7, 5]], dtype=np.int64) + first
    return p, quads


def pyramid():
    """Rand & Walkington's pyramid: base [0,1]^2 at z = 0, apex (0.5, 0.5, 1)."""
    points = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 1]], dtype=np.float64)
    faces = [[0, 1, 2, 3], [0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    return points, faces


def needle(degrees):
    """A tetrahedron whose faces 0-1-2 and 0-1-3 meet at `degrees` along the edge 0-1: the
    sharp case (below 45 degrees the mesher takes the paper's steps and lays a collar)."""
    a = np.radians(degrees)
    points = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, np.cos(a), np.sin(a)]])
    faces = np.array([[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]], dtype=np.int64)
    return points, faces


def nested_cubes():
    """The cube [0,2]^3 around the disjoint cube [0.5,1.5]^3."""
    outer, fo = cube(0.0, 2.0)
    inner, fi = cube(0.5, 1.5, first=8)
    return np.vstack([outer, inner]), np.vstack([fo, fi])


def num(x):
    return repr(float(x))


def write_poly(path, points, faces, markers=None, holes=(), regions=()):
    """A TetGen .poly file (0-based ids) of the arrays, every float exactly."""
    lines = [f"{len(points)} 3 0 0"]
    lines += [f"{i} {num(x)} {num(y)} {num(z)}" for i, (x, y, z) in enumerate(points)]
    lines.append(f"{len(faces)} 1")
    for i, f in enumerate(faces):
        lines.append(f"1 0 {int(markers[i]) if markers is not None else i + 1}")
        lines.append(" ".join([str(len(f))] + [str(int(v)) for v in f]))
    lines.append(str(len(holes)))
    lines += [f"{i} " + " ".join(num(c) for c in h) for i, h in enumerate(holes)]
    lines.append(str(len(regions)))
    lines += [f"{i} " + " ".join(num(c) for c in r) for i, r in enumerate(regions)]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return str(path)


def triangles(faces):
    """Fan triangles of convex polygons."""
    out = []
    for f in faces:
        out += [[f[0], f[i], f[i + 1]] for i in range(1, len(f) - 1)]
    return np.array(out, dtype=np.int64)


def write_surface(path, points, tris, fmt):
    """The triangles in one of the surface formats the readers take."""
    path = str(path)
    if fmt == "off":
        text = "OFF\n%d %d 0\n" % (len(points), len(tris))
        text += "".join(" ".join(num(c) for c in p) + "\n" for p in points)
        text += "".join("3 %d %d %d\n" % tuple(t) for t in tris)
    elif fmt == "obj":
        text = "".join("v " + " ".join(num(c) for c in p) + "\n" for p in points)
        text += "".join("f %d %d %d\n" % tuple(np.asarray(t) + 1) for t in tris)
    elif fmt == "mesh":
        text = "MeshVersionFormatted 2\nDimension 3\nVertices\n%d\n" % len(points)
        text += "".join(" ".join(num(c) for c in p) + " 0\n" for p in points)
        text += "Triangles\n%d\n" % len(tris)
        text += "".join("%d %d %d 0\n" % tuple(np.asarray(t) + 1) for t in tris)
        text += "End\n"
    elif fmt == "stl":
        text = "solid s\n"
        for t in tris:
            text += " facet normal 0 0 0\n  outer loop\n"
            text += "".join("   vertex " + " ".join(num(c) for c in points[v]) + "\n" for v in t)
            text += "  endloop\n endfacet\n"
        text += "endsolid s\n"
    elif fmt == "binary.stl":
        data = b"binary stl written by the sharpmesh tests".ljust(80, b" ")
        data += struct.pack("<I", len(tris))
        for t in tris:
            data += struct.pack("<3f", 0, 0, 0)
            for v in t:
                data += struct.pack("<3f", *points[v])
            data += struct.pack("<H", 0)
        with open(path, "wb") as f:
            f.write(data)
        return path
    else:
        raise ValueError(fmt)
    with open(path, "w") as f:
        f.write(text)
    return path


def have_tool():
    return bool(TOOL) and os.access(TOOL, os.X_OK)


needs_tool = pytest.mark.skipif(not have_tool(), reason="the sharpmesh tool is not built (SHARPMESH_TOOL)")


def run_tool(*args, check=True):
    r = subprocess.run([TOOL, "-q", *map(str, args)], capture_output=True, text=True, timeout=300)
    if check and r.returncode != 0:
        raise AssertionError(f"sharpmesh {' '.join(map(str, args))}: exit {r.returncode}\n{r.stderr}")
    return r


def read_node(prefix):
    with open(f"{prefix}.node") as f:
        rows = [l.split() for l in f if l.strip() and not l.startswith("#")]
    n = int(rows[0][0])
    return np.array([[float(x) for x in r[1:4]] for r in rows[1:1 + n]])


def read_ele(prefix):
    with open(f"{prefix}.ele") as f:
        rows = [l.split() for l in f if l.strip() and not l.startswith("#")]
    n = int(rows[0][0])
    tets = np.array([[int(x) for x in r[1:5]] for r in rows[1:1 + n]], dtype=np.int64)
    regions = np.array([int(r[5]) for r in rows[1:1 + n]]) if len(rows[1]) > 5 else None
    return tets - 1, regions


def tool_mesh(tmp_path, input_path, *options):
    """Runs `sharpmesh mesh` on a file; returns (points, tets, regions, stats)."""
    prefix = tmp_path / "tool"
    stats = tmp_path / "tool.json"
    run_tool("mesh", input_path, "-o", prefix, "--stats", stats, *options)
    with open(stats) as f:
        s = json.load(f)
    tets, regions = read_ele(prefix)
    return read_node(prefix), tets, regions, s


def signed_volumes(mesh):
    p = mesh.points[mesh.tets]
    return np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0]) / 6

