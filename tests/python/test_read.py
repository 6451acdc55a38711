"""read(): every input format the tool reads, as arrays; and a fuzz corpus (truncated and
mutated files of every format) through read() and on to tetrahedralize() in a child
interpreter, where only success or an InputError may come out."""

import os
import random
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import sharpmesh
from conftest import cube, pyramid, triangles, write_poly, write_surface


def write_smesh(path, points, faces):
    lines = [f"{len(points)} 3 0 0"]
    lines += [f"{i} " + " ".join(repr(float(c)) for c in p) for i, p in enumerate(points)]
    lines.append(f"{len(faces)} 1")
    lines += [" ".join([str(len(f))] + [str(v) for v in f] + [str(i + 1)]) for i, f in enumerate(faces)]
    lines += ["0", "0"]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return str(path)


def write_node(path, points):
    lines = [f"{len(points)} 3 0 0"]
    lines += [f"{i + 1} " + " ".join(repr(float(c)) for c in p) for i, p in enumerate(points)]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
    return str(path)


def pyramid_files(directory):
    points, faces = pyramid()
    tris = triangles(faces)
    files = {
        "poly": write_poly(os.path.join(directory, "p.poly"), points, faces,
                           holes=[[5, 5, 5]], regions=[[0.5, 0.5, 0.2, 3, 0.01]]),
        "smesh": write_smesh(os.path.join(directory, "p.smesh"), points, faces),
        "node": write_node(os.path.join(directory, "p.node"), points),
    }
    for fmt in ("off", "obj", "mesh", "stl", "binary.stl"):
        files[fmt] = write_surface(os.path.join(directory, f"p.{fmt}"), points, tris, fmt)
    return files


def test_every_format_reads_as_arrays(tmp_path):
    points, faces = pyramid()
    files = pyramid_files(str(tmp_path))
    for fmt, path in files.items():
        plc = sharpmesh.read(path)
        assert plc.points.dtype == np.float64 and plc.points.shape[1] == 3, fmt
        assert plc.source == path and path in plc.files
        counts = plc.validate()
        assert counts["vertices"] == 5, fmt
        if fmt == "node":
            assert plc.faces == [] and counts["faces"] == 0
            continue
        # The surface readers merge the base's two triangles back into one face.
        assert counts["faces"] == 5 and counts["segments"] == 8, fmt
        assert sorted(map(tuple, plc.points)) == sorted(map(tuple, points)), fmt
        assert all(p.dtype == np.int64 for f in plc.faces for p in f)
        # The angle between two apex edges over a base side: acos(2/3).
        assert np.isclose(counts["smallest_angle"], np.degrees(np.arccos(2 / 3))), fmt
        mesh = plc.tetrahedralize()
        assert len(mesh.points) == 5 and len(mesh.tets) == 2, fmt
    poly = sharpmesh.read(files["poly"])
    assert np.array_equal(poly.face_markers, [1, 2, 3, 4, 5])
    assert np.array_equal(poly.holes, [[5, 5, 5]])
    assert np.array_equal(poly.regions, [[0.5, 0.5, 0.2, 3, 0.01]])
    assert sharpmesh.read(files["stl"], merge_coplanar=False).validate()["faces"] == 6


def test_read_takes_path_objects_and_refuses_bad_files(tmp_path):
    points, faces = cube()
    path = tmp_path / "c.poly"
    write_poly(path, points, faces)
    assert len(sharpmesh.read(path).points) == 8
    with pytest.raises(sharpmesh.InputError, match="cannot open file"):
        sharpmesh.read(tmp_path / "missing.poly")
    with pytest.raises(sharpmesh.InputError, match="unknown input format '.xyz'"):
        sharpmesh.read(tmp_path / "c.xyz")
    (tmp_path / "d.poly").mkdir()
    with pytest.raises(sharpmesh.InputError, match="cannot read file: it is a directory"):
        sharpmesh.read(tmp_path / "d.poly")
    with pytest.raises(TypeError):
        sharpmesh.read(42)
    (tmp_path / "bad.poly").write_text("8 3 0 0\n0 0 0 zero\n")
    with pytest.raises(sharpmesh.InputError, match=r"bad.poly:2: "):
        sharpmesh.read(tmp_path / "bad.poly")


def mutate(data, rng):
    alphabet = b"0123456789-+.eE \n#/naif\xff"
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        if not data:
            break
        at = rng.randrange(len(data))
        op = rng.randrange(5)
        if op == 0:
            data[at] = rng.randrange(256)
        elif op == 1:
            data[at] = alphabet[rng.randrange(len(alphabet))]
        elif op == 2:
            del data[at:at + rng.randint(1, 8)]
        elif op == 3:
            data.insert(at, alphabet[rng.randrange(len(alphabet))])
        else:
            start = rng.randrange(len(data))
            data[at:at] = data[start:start + rng.randint(1, 16)]
    return bytes(data)


READ_CORPUS = textwrap.dedent("""
    import os, sys, sharpmesh
    ok = refused = 0
    for name in sorted(os.listdir(sys.argv[1])):
        path = os.path.join(sys.argv[1], name)
        print(name, flush=True)
        try:
            plc = sharpmesh.read(path)
        except sharpmesh.InputError:
            refused += 1
            continue
        try:
            plc.tetrahedralize(max_vertices=5000)
            ok += 1
        except (sharpmesh.InputError, sharpmesh.MeshingError):
            refused += 1
    print("done", ok, refused)
""")


def test_fuzz_corpus_never_crashes(tmp_path):
    seeds = tmp_path / "seeds"
    corpus = tmp_path / "corpus"
    seeds.mkdir()
    corpus.mkdir()
    files = pyramid_files(str(seeds))
    points, faces = cube()
    files["cube.poly"] = write_poly(seeds / "c.poly", points, faces)
    rng = random.Random(2008)
    count = 0
    for fmt, path in files.items():
        with open(path, "rb") as f:
            data = f.read()
        ext = os.path.basename(path).split(".", 1)[1].replace("binary.", "")
        variants = [data[:cut] for cut in range(0, len(data), max(1, len(data) // 12))]
        variants += [mutate(data, rng) for _ in range(40)]
        variants.append(bytes(rng.randrange(256) for _ in range(300)))
        for v in variants:
            # A .poly or .smesh that lists no nodes reads the .node beside it: keep one.
            (corpus / f"f{count:04d}.{ext}").write_bytes(v)
            count += 1
    write_poly(corpus / "f9999.poly", points, faces)
    r = subprocess.run([sys.executable, "-c", READ_CORPUS, str(corpus)], capture_output=True,
                       text=True, timeout=240)
    last = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else ""
    assert r.returncode == 0, f"crashed on {last}: {r.stderr[-2000:]}"
    assert last.startswith("done")
    ok, refused = map(int, last.split()[1:])
    assert ok + refused == count + 1 and ok > 0 and refused > 0
