"""sharpmesh: quality conforming Delaunay tetrahedralizations of 3D piecewise linear
complexes with arbitrarily small input angles (Rand & Walkington, IMR 2008).

    import sharpmesh
    mesh = sharpmesh.tetrahedralize(points, faces)        # numpy arrays in
    mesh.points, mesh.tets, mesh.tet_regions, mesh.stats  # numpy arrays out
    mesh.to_meshio().write("part.vtu")

docs/python.md in the sharpmesh repository is the reference.
"""

from ._api import (COARSEN_STAGE, PLC, POINT_KINDS, SLIVER_STAGE, STAGES, InputError, Mesh,
                   MeshingError, Pipeline, PrecisionError, VertexLimitError, read,
                   tetrahedralize)
from ._core import version as __version__

__all__ = [
    "tetrahedralize", "read", "PLC", "Mesh", "Pipeline", "InputError", "PrecisionError",
    "MeshingError", "VertexLimitError", "STAGES", "COARSEN_STAGE", "SLIVER_STAGE", "POINT_KINDS",
    "__version__",
]
