"""The Python face of sharpmesh (docs/python.md): PLCs as numpy arrays in, tetrahedral
meshes as numpy arrays out, meshio and pyvista conversions, and the library's errors as
Python exceptions. The compiled part is sharpmesh._core (tools/python/src/)."""

import json
import logging
import operator
import os

import numpy as np

from . import _core
from ._core import InputError, MeshingError, PrecisionError, VertexLimitError

__all__ = [
    "tetrahedralize", "read", "PLC", "Mesh", "Pipeline", "InputError", "PrecisionError",
    "MeshingError", "VertexLimitError", "STAGES", "SLIVER_STAGE", "POINT_KINDS",
]

# The library logs through logging.getLogger("sharpmesh"); like every library, it adds
# no handler of its own but the null one, so nothing is printed unless the program
# configures logging (logging.basicConfig(level=logging.INFO) shows what the tool shows).
logging.getLogger("sharpmesh").addHandler(logging.NullHandler())

_DEFAULTS = _core.defaults()

#: The paper's stages, in order (Rand & Walkington, Section 4; docs/pipeline.md).
STAGES = tuple(_DEFAULTS["stages"])
#: The stages that follow them by default: coarsening (stages/stage_coarsen.hpp), then
#: the sliver stage (stages/stage_slivers.hpp).
COARSEN_STAGE = "coarsen"
SLIVER_STAGE = "slivers"
_PIPELINE_STAGES = tuple(_DEFAULTS["pipeline_stages"])
#: Meaning of Mesh.point_kinds values 0..3.
POINT_KINDS = ("input", "box", "steiner", "collar")

_COLLARS = ("where-needed", "everywhere", "none")
_DOMAINS = ("auto", "box", "enclosed")
_STRATEGIES = ("lean", "paper")
_FACE_WITNESSES = ("off-face", "disjoint")


# ---- input arrays ------------------------------------------------------------------------

def _coordinates(value, name):
    """An (n, 3) float64 array (None or empty: (0, 3))."""
    if value is None:
        return np.zeros((0, 3))
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as e:
        raise InputError(f"{name}: expected an array of shape (n, 3) of numbers ({e})") from None
    if a.size == 0:
        return np.zeros((0, 3))
    if a.ndim != 2 or a.shape[1] != 3:
        raise InputError(f"{name}: expected an array of shape (n, 3), found shape {a.shape}")
    return np.ascontiguousarray(a)


def _integers(value, name):
    """An int64 array of whole numbers (bool and floating types refused)."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError, OverflowError) as e:
        raise InputError(f"{name}: expected integers ({e})") from None
    if a.size == 0:
        return np.zeros(a.shape, dtype=np.int64)
    if a.dtype.kind not in "iu":
        raise InputError(f"{name}: expected integers, found {a.dtype} values")
    if a.dtype.kind == "u" and a.max() > np.iinfo(np.int64).max:
        raise InputError(f"{name}: id {a.max()} is out of range")
    return np.ascontiguousarray(a, dtype=np.int64)


def _check_ids(ids, npoints, name):
    """Every id of `ids` a vertex: 0 <= id < npoints."""
    if ids.size == 0:
        return
    bad = (ids < 0) | (ids >= npoints)
    if bad.any():
        where = np.argwhere(bad)[0]
        at = "".join(f"[{i}]" for i in where) if ids.ndim > 1 else f"[{where[0]}]"
        raise InputError(f"{name}{at}: vertex id {ids[tuple(where)]} is out of range "
                         f"(there are {npoints} points)")


def _is_id(x):
    if isinstance(x, (bool, np.bool_)):
        return False
    try:
        operator.index(x)
        return True
    except TypeError:
        return False


def _polygon(value, npoints, name):
    ids = _integers(value, name)
    if ids.ndim != 1:
        raise InputError(f"{name}: expected a polygon, a sequence of vertex ids")
    if ids.size == 0:
        raise InputError(f"{name}: an empty polygon")
    _check_ids(ids, npoints, name)
    return ids


def _facets(faces, npoints):
    """faces as _core takes them: an (m, k) int64 array, or a list of facets, each a list
    of polygons (1-D int64 arrays)."""
    if faces is None:
        return []
    if isinstance(faces, np.ndarray):
        ids = _integers(faces, "faces")
        if ids.size == 0:
            return []
        if ids.ndim == 2:
            _check_ids(ids, npoints, "faces")
            return ids
        if ids.ndim != 1:
            raise InputError(f"faces: expected an (m, k) array of vertex ids, found shape {ids.shape}")
        faces = [ids]
    if isinstance(faces, (str, bytes)) or not hasattr(faces, "__iter__"):
        raise InputError("faces: expected an (m, k) array of vertex ids or a list of polygons")
    facets = []
    for i, face in enumerate(faces):
        name = f"faces[{i}]"
        if isinstance(face, np.ndarray) and face.ndim == 2:
            facets.append([_polygon(p, npoints, f"{name}[{j}]") for j, p in enumerate(face)])
            continue
        if isinstance(face, np.ndarray) or _is_id(face):
            facets.append([_polygon(face, npoints, name)])
            continue
        try:
            items = list(face)
        except TypeError:
            raise InputError(f"{name}: expected a polygon (vertex ids) or a list of polygons") from None
        if not items or all(_is_id(x) for x in items):
            facets.append([_polygon(items, npoints, name)])
        else:
            facets.append([_polygon(p, npoints, f"{name}[{j}]") for j, p in enumerate(items)])
    return facets


def _markers(value, count, name, default):
    if value is None:
        return default
    m = _integers(value, name).reshape(-1) if np.ndim(value) <= 1 else None
    if m is None or m.shape[0] != count:
        raise InputError(f"{name}: expected one marker per entry ({count}), found "
                         f"{np.shape(value)}")
    return m


def _regions(value):
    if value is None:
        return np.zeros((0, 5))
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError) as e:
        raise InputError(f"regions: expected rows (x, y, z, attribute[, max_volume]) ({e})") from None
    if a.size == 0:
        return np.zeros((0, 5))
    if a.ndim != 2 or a.shape[1] not in (4, 5):
        raise InputError("regions: expected an array of shape (r, 4) or (r, 5): x, y, z, "
                         f"attribute[, max_volume]; found shape {a.shape}")
    if a.shape[1] == 4:
        a = np.hstack([a, -np.ones((a.shape[0], 1))])
    return np.ascontiguousarray(a)


class PLC:
    """A piecewise linear complex as arrays: what read() returns and tetrahedralize() takes.

    points: (n, 3) float64. faces: a list of facets, each a list of polygons (int64 arrays
    of vertex ids; one vertex is a point in the facet, two a segment in it), or an (m, k)
    int array of one polygon per face. face_markers: (m,) int64. face_holes: None or per
    face an (h, 3) array of hole points in its plane. segments: (k, 2) int64 standalone
    segments, segment_markers (k,). holes: (h, 3) volume hole points. regions: (r, 5)
    rows x, y, z, attribute, max_volume (negative: none). Ids are 0-based.
    """

    def __init__(self, points, faces=None, *, segments=None, face_markers=None,
                 face_holes=None, segment_markers=None, holes=None, regions=None, source="<arrays>"):
        self.points = _coordinates(points, "points")
        n = self.points.shape[0]
        self.faces = _facets(faces, n)
        m = len(self.faces)
        self.face_markers = _markers(face_markers, m, "face_markers", np.arange(m, dtype=np.int64))
        if face_holes is None:
            self.face_holes = None
        else:
            face_holes = list(face_holes)
            if len(face_holes) != m:
                raise InputError(f"face_holes: expected one list of hole points per face ({m}), "
                                 f"found {len(face_holes)}")
            self.face_holes = [_coordinates(h, f"face_holes[{i}]") for i, h in enumerate(face_holes)]
        seg = _integers(segments if segments is not None else np.zeros((0, 2), np.int64), "segments")
        if seg.size == 0:
            seg = np.zeros((0, 2), dtype=np.int64)
        if seg.ndim != 2 or seg.shape[1] != 2:
            raise InputError(f"segments: expected an array of shape (k, 2), found shape {seg.shape}")
        _check_ids(seg, n, "segments")
        self.segments = seg
        self.segment_markers = _markers(segment_markers, seg.shape[0], "segment_markers",
                                        np.zeros(seg.shape[0], dtype=np.int64))
        self.holes = _coordinates(holes, "holes")
        self.regions = _regions(regions)
        self.source = str(source)
        self.files = []
        self._lines = None  # read()'s file ids and lines, for messages

    @classmethod
    def _from_core(cls, d):
        plc = cls.__new__(cls)
        plc.points = d["points"]
        plc.faces = [list(f) for f in d["facets"]]
        plc.face_markers = d["facet_markers"]
        plc.face_holes = d["facet_holes"]
        plc.segments = d["segments"]
        plc.segment_markers = d["segment_markers"]
        plc.holes = d["holes"]
        plc.regions = d["regions"]
        plc.source = d["source"]
        plc.files = list(d["files"])
        plc._lines = d["lines"]
        return plc

    def _core_dict(self):
        return {
            "points": self.points, "facets": self.faces, "facet_markers": self.face_markers,
            "facet_holes": self.face_holes, "segments": self.segments,
            "segment_markers": self.segment_markers, "holes": self.holes,
            "regions": self.regions, "source": self.source, "lines": self._lines,
        }

    def validate(self):
        """Validates the PLC as the mesher does (InputError if it is not one); returns its
        counts and smallest angle between adjacent features (degrees)."""
        return _core.validate(self._core_dict())

    def tetrahedralize(self, **options):
        """tetrahedralize() of this PLC; the keyword options are tetrahedralize()'s."""
        return _mesh(self, options)

    def pipeline(self, stages=None, **options):
        """A Pipeline of these stages on this PLC (see Pipeline)."""
        return Pipeline(self, stages=stages, **options)

    def __repr__(self):
        return (f"<sharpmesh.PLC {self.source or 'arrays'}: {len(self.points)} points, "
                f"{len(self.faces)} faces, {len(self.segments)} segments>")


def read(path, *, merge_coplanar=True):
    """Reads any input the tool reads (.poly .smesh .node .off .stl .obj .mesh) as a PLC.
    Surface meshes are welded and, with merge_coplanar, their coplanar neighbours merged
    into one face. InputError (a ValueError) for a missing, unreadable or malformed file."""
    return PLC._from_core(_core.read(os.fspath(path), bool(merge_coplanar)))


# ---- options -----------------------------------------------------------------------------

def _choice(value, name, choices):
    if value not in choices:
        raise InputError(f"{name}: expected one of {', '.join(repr(c) for c in choices)}, "
                         f"found {value!r}")
    return value


def _whole(value, name, low, high, what):
    try:
        v = operator.index(value)
    except TypeError:
        raise InputError(f"{name}: expected {what}, found {value!r}") from None
    if not low <= v <= high:
        raise InputError(f"{name}: expected {what}, found {v}")
    return v


def _number(value, name):
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name}: expected a number, found {value!r}") from None


def _settings(kappa=_DEFAULTS["kappa"], split_parts=_DEFAULTS["split_parts"],
              collar="where-needed", max_vertices=_DEFAULTS["max_vertices"],
              threads=_DEFAULTS["threads"], domain="auto", strategy="lean",
              direct_angle=_DEFAULTS["direct_angle"],
              collar_after_1b=_DEFAULTS["collar_after_1b"], box_margin=None,
              face_witnesses="off-face", keep_2b_mesh=False, coarsen=True, slivers=True,
              sliver_moves=True, sliver_angle=_DEFAULTS["sliver_angle"], until=None, check=False,
              snapshots=False):
    limit = _DEFAULTS["max_vertex_limit"]
    return {
        "kappa": _number(kappa, "kappa"),
        "split_parts": _choice(_whole(split_parts, "split_parts", 2, 4, "2 or 4"),
                               "split_parts", (2, 4)),
        "collar": _choice(collar, "collar", _COLLARS),
        "max_vertices": _whole(max_vertices, "max_vertices", 0, limit,
                               f"a vertex count from 0 (no limit) to {limit}"),
        "threads": _whole(threads, "threads", 0, _DEFAULTS["max_threads"],
                          f"0 (all cores) or a number of threads up to {_DEFAULTS['max_threads']}"),
        "domain": _choice(domain, "domain", _DOMAINS),
        "strategy": _choice(strategy, "strategy", _STRATEGIES),
        "direct_angle": _number(direct_angle, "direct_angle"),
        "collar_after_1b": bool(collar_after_1b),
        "box_margin": None if box_margin is None else _number(box_margin, "box_margin"),
        "face_witnesses": _choice(face_witnesses, "face_witnesses", _FACE_WITNESSES),
        "keep_2b_mesh": bool(keep_2b_mesh),
        "coarsen": bool(coarsen),
        "slivers": bool(slivers),
        "sliver_moves": bool(sliver_moves),
        "sliver_angle": _number(sliver_angle, "sliver_angle"),
        "until": None if until is None else _choice(until, "until", STAGES),
        "check": bool(check),
        "snapshots": bool(snapshots),
    }


def _progress(progress):
    if progress is not None and not callable(progress):
        raise TypeError("progress: expected a callable progress(stage, counts), or None")
    return progress


# ---- results -----------------------------------------------------------------------------

class Mesh:
    """A tetrahedral mesh and how it was made.

    points (n, 3) float64; tets (t, 4) int64, right-handed (positive volume), ids into
    points; tet_regions (t,) int32, the region attribute of each tet (docs/tool.md,
    "Regions"); boundary_faces (f, 3) int64, the mesh triangles on input faces, with
    boundary_markers (f,) int32 (the face_markers entry of the input face: by default
    its index; -1 on the enclosing box) and boundary_face_ids (f,) int64 (the input face's
    index, -1 on the box); edges (e, 2) int64, the mesh edges on input segments, with
    edge_markers (e,) int32 (the segment's marker, -1 on the box); point_kinds (n,) int8
    (POINT_KINDS: input, box, steiner, collar), point_owner_dim/point_owner_id (the
    lowest-dimensional input feature containing each point: 0 vertex, 1 segment, 2 face,
    3 volume with id -1), point_markers (n,) int32 (its owner's marker).
    stats: the report the tool's --stats writes (None for a snapshot). status: "complete",
    or "vertex_limit" for the partial mesh a VertexLimitError carries. snapshots: the mesh
    after each stage, {stage: Mesh}, when asked for.
    """

    _ARRAYS = ("points", "tets", "tet_regions", "boundary_faces", "boundary_markers",
               "boundary_face_ids", "edges", "edge_markers", "point_kinds",
               "point_owner_dim", "point_owner_id", "point_markers")

    def __init__(self, arrays, stats=None, status="complete", message="", snapshots=None):
        for name in self._ARRAYS:
            setattr(self, name, arrays[name])
        self.stats = stats
        self.status = status
        self.message = message
        self.snapshots = snapshots or {}

    @classmethod
    def _from_core(cls, d):
        snapshots = {stage: cls(arrays) for stage, arrays in d["snapshots"]}
        return cls(d, json.loads(d["stats"]), d["status"], d["message"], snapshots)

    @property
    def completed(self):
        """False for the partial mesh of a run stopped at the vertex limit."""
        return self.status != "vertex_limit"

    def to_meshio(self, boundary=False):
        """The mesh as a meshio.Mesh: the tets ("tetra"), cell data "region", point data
        "owner_dim", "owner_id", "kind" and "marker" (what the tool's .vtu holds). With
        boundary=True also the boundary triangles ("triangle") and cell data "marker"
        (their boundary_markers; 0 for tets; "region" -1 for triangles)."""
        try:
            import meshio
        except ImportError as e:
            raise ImportError("Mesh.to_meshio() needs meshio (Debian: python3-meshio; "
                              "pip: meshio)") from e
        cells = [("tetra", self.tets)]
        cell_data = {"region": [self.tet_regions]}
        if boundary:
            cells.append(("triangle", self.boundary_faces))
            cell_data["region"].append(np.full(len(self.boundary_faces), -1, dtype=np.int32))
            cell_data["marker"] = [np.zeros(len(self.tets), dtype=np.int32), self.boundary_markers]
        point_data = {"owner_dim": self.point_owner_dim, "owner_id": self.point_owner_id,
                      "kind": self.point_kinds, "marker": self.point_markers}
        return meshio.Mesh(self.points, cells, point_data=point_data, cell_data=cell_data)

    def to_pyvista(self):
        """The mesh as a pyvista.UnstructuredGrid (pyvista is imported here, only)."""
        try:
            import pyvista
        except ImportError as e:
            raise ImportError("Mesh.to_pyvista() needs pyvista (pip install pyvista)") from e
        n = len(self.tets)
        cells = np.hstack([np.full((n, 1), 4, dtype=np.int64), self.tets]).ravel()
        types = np.full(n, 10, dtype=np.uint8)  # VTK_TETRA
        grid = pyvista.UnstructuredGrid(cells, types, self.points)
        grid.cell_data["region"] = self.tet_regions
        grid.point_data["kind"] = self.point_kinds
        grid.point_data["marker"] = self.point_markers
        return grid

    def __repr__(self):
        state = "" if self.status == "complete" else f" ({self.status})"
        return (f"<sharpmesh.Mesh{state}: {len(self.points)} points, {len(self.tets)} tets, "
                f"{len(self.boundary_faces)} boundary faces>")


def _finish(d):
    """The Mesh of a run, or its exception (carrying the mesh as .result)."""
    mesh = Mesh._from_core(d)
    status = d["status"]
    if status == "complete":
        return mesh
    error = VertexLimitError(d["message"]) if status == "vertex_limit" else MeshingError(d["message"])
    error.result = mesh
    raise error


def _mesh(plc, options):
    progress = _progress(options.pop("progress", None))
    settings = _settings(**options)
    try:
        return _finish(_core.mesh(plc._core_dict(), settings, progress))
    finally:
        _core.drain_logs()


def tetrahedralize(points, faces=None, *, segments=None, face_markers=None, face_holes=None,
                   segment_markers=None, holes=None, regions=None,
                   kappa=_DEFAULTS["kappa"], split_parts=_DEFAULTS["split_parts"],
                   collar="where-needed", max_vertices=_DEFAULTS["max_vertices"],
                   threads=_DEFAULTS["threads"], domain="auto", strategy="lean",
                   direct_angle=_DEFAULTS["direct_angle"],
                   collar_after_1b=_DEFAULTS["collar_after_1b"], box_margin=None,
                   face_witnesses="off-face", keep_2b_mesh=False, coarsen=True, slivers=True,
                   sliver_moves=True, sliver_angle=_DEFAULTS["sliver_angle"], until=None,
                   snapshots=False, check=False, progress=None):
    """A quality conforming Delaunay tetrahedralization of a PLC (Rand & Walkington), as
    the tool's `sharpmesh mesh` makes it; returns a Mesh.

    points (n, 3) and faces (a list of polygons, a list of facets each a list of
    polygons, or an (m, k) int array), or a PLC (from read()) as the only positional
    argument. The options are the tool's (docs/tool.md): kappa (radius-edge bound, >= 2),
    split_parts (2 or 4), collar ("where-needed", "everywhere", "none"), max_vertices
    (0: none), threads (0: all cores), domain ("auto": the enclosed volume where there is
    one, else the box; "box"; "enclosed"), strategy ("lean", "paper"), direct_angle,
    collar_after_1b (lean: Steps 0, 1a, 1b, 2c, 3 first where the paper's steps run),
    box_margin, face_witnesses ("off-face", "disjoint"), keep_2b_mesh, coarsen (the
    coarsening stage after Step 3, without until), slivers (the sliver stage after it,
    without until), sliver_moves (its moves before splits) and sliver_angle, until (a
    stage of STAGES: the paper's steps up to it). snapshots=True keeps the mesh after
    every stage; check=True validates the result as `sharpmesh check` does (stats["check"]).
    progress(stage, counts) is called while stages run (counts: vertices, inserted,
    queue, seconds, rate, completed) and after each stage (completed=True).

    Raises InputError (a ValueError) for bad input, with the tool's message;
    VertexLimitError (a MeshingError) at max_vertices, its .result the partial Mesh;
    KeyboardInterrupt on Ctrl-C; the exception progress raised.
    """
    if isinstance(points, PLC):
        given = [faces, segments, face_markers, face_holes, segment_markers, holes, regions]
        if any(x is not None for x in given):
            raise TypeError("tetrahedralize(plc): the PLC's arrays are its own; pass no others")
        plc = points
    else:
        plc = PLC(points, faces, segments=segments, face_markers=face_markers,
                  face_holes=face_holes, segment_markers=segment_markers, holes=holes,
                  regions=regions)
    return _mesh(plc, dict(
        kappa=kappa, split_parts=split_parts, collar=collar, max_vertices=max_vertices,
        threads=threads, domain=domain, strategy=strategy, direct_angle=direct_angle,
        collar_after_1b=collar_after_1b, box_margin=box_margin, face_witnesses=face_witnesses,
        keep_2b_mesh=keep_2b_mesh, coarsen=coarsen,
        slivers=slivers, sliver_moves=sliver_moves, sliver_angle=sliver_angle, until=until,
        snapshots=snapshots,
        check=check, progress=progress))


class Pipeline:
    """The paper's stages run one by one (or a pipeline of some of them), for looking at
    the mesh between stages (docs/pipeline.md, "Composing pipelines").

        p = sharpmesh.Pipeline(points, faces, stages=["0", "1a", "2a", "2b", "2c", "3"])
        p.run_until("2b"); mid = p.snapshot(); p.run(); final = p.result()

    stages: names from STAGES, COARSEN_STAGE and SLIVER_STAGE, in that order, some left
    out, "0" first (default: the seven, "coarsen" unless coarsen=False and "slivers" unless
    slivers=False: what tetrahedralize() runs with strategy="paper"). The domain is decided as by tetrahedralize(). Keyword options:
    tetrahedralize()'s, but strategy, direct_angle, collar_after_1b and until.
    """

    def __init__(self, points, faces=None, *, stages=None, segments=None, face_markers=None,
                 face_holes=None, segment_markers=None, holes=None, regions=None,
                 progress=None, **options):
        for name in ("strategy", "direct_angle", "collar_after_1b", "until"):
            if name in options:
                raise TypeError(f"Pipeline: no option {name!r} (the stages are given)")
        if isinstance(points, PLC):
            plc = points
        else:
            plc = PLC(points, faces, segments=segments, face_markers=face_markers,
                      face_holes=face_holes, segment_markers=segment_markers, holes=holes,
                      regions=regions)
        if stages is None:
            stages = (list(STAGES) + ([COARSEN_STAGE] if options.get("coarsen", True) else []) +
                      ([SLIVER_STAGE] if options.get("slivers", True) else []))
        stages = list(stages)
        for s in stages:
            _choice(s, "stages", _PIPELINE_STAGES)
        try:
            self._run = _core.PipelineRun(plc._core_dict(), _settings(**options), stages,
                                          _progress(progress))
        finally:
            _core.drain_logs()

    @property
    def stage_names(self):
        return list(self._run.stage_names())

    @property
    def done(self):
        """True once every stage ran, or one failed."""
        return self._run.done()

    @property
    def reports(self):
        """One dict per stage run so far (stage, completed, vertices, tets, inserted,
        rejected, seconds, peak_rss_bytes, error, counters)."""
        return list(self._run.reports())

    def step(self):
        """Runs the next stage and returns its report. VertexLimitError (with .result, the
        partial mesh) at max_vertices; the pipeline is then done."""
        try:
            d = self._run.step()
        finally:
            _core.drain_logs()
        if d["status"] == "vertex_limit":
            error = VertexLimitError(d["message"])
            error.result = self.result()
            raise error
        return d["report"]

    def run_until(self, stage):
        """Runs the stages up to and including `stage`; returns their reports."""
        names = self.stage_names
        if stage not in names:
            raise InputError(f"run_until: no stage {stage!r} in this pipeline ({', '.join(names)})")
        target = names.index(stage)
        if len(self.reports) > target:
            raise InputError(f"run_until: stage {stage!r} has already run")
        out = []
        while len(self.reports) <= target:
            out.append(self.step())
        return out

    def run(self):
        """Runs every remaining stage; returns result()."""
        while not self.done:
            self.step()
        return self.result()

    def snapshot(self):
        """The whole mesh as it is now (every tet of the enclosing box), without stats."""
        return Mesh(self._run.snapshot())

    def result(self):
        """The mesh as tetrahedralize() returns it (the domain, stats), as it is now."""
        d = self._run.result()
        mesh = Mesh._from_core(d)
        if d["status"] in ("not_conforming", "invalid"):
            error = MeshingError(d["message"])
            error.result = mesh
            raise error
        return mesh
