"""Subdivision surfaces as sparse operators: the seven schemes of Lakså, *Blending techniques*,
Ch. 10 (digest ``shared/spec/surfaces-subdivision.md`` §7-§8, errata §12).

Every scheme takes a control mesh ``(vertices (n, dim), faces)`` -- faces an int array ``(m, k)``
or a list of polygons, CCW seen from outside, or a ``trimesh.Trimesh`` -- and returns
``(vertices, faces)``. One refinement step is a ``scipy.sparse`` matrix ``S`` built once per
topology (cached under a hash of the face lists) and applied as ``S @ points`` to points of any
dimension; ``<scheme>_operator(faces)`` returns ``(S, new_faces)`` for reuse and benchmarking.

=================  =============  ==============  =====================================
scheme             faces          type            book
=================  =============  ==============  =====================================
catmull_clark      any -> quads   approximating   §10.1.1 (vertex rule: erratum 16)
doo_sabin          any            approx., dual   §10.1.2
mid_edge           any            approx., dual   §10.1.2 (not = Doo-Sabin, erratum 18)
loop               triangles      approximating   §10.1.3 (10.1), erratum 19
sqrt3              triangles      approximating   §10.1.3 (10.2), erratum 18
butterfly          triangles      interpolating   §10.1.4, modified: errata 20, 21
kobbelt            quads          interpolating   §10.1.5 (10.3)-(10.9), erratum 22
=================  =============  ==============  =====================================

Boundaries, creases and limit masks are not in the book (it treats closed meshes); they follow
OpenSubdiv for Catmull-Clark and Loop and are documented per scheme as [ext] elsewhere.

This package never imports OCP.
"""

from __future__ import annotations

from ._errors import (
    DegenerateFaceError,
    EmptyMeshError,
    FaceTypeError,
    MeshError,
    NonManifoldError,
    OrientationError,
)
from ._mesh import INFINITE_SHARPNESS, Topology
from ._ops import cache_info, clear_cache
from .butterfly import butterfly, butterfly_operator
from .catmull_clark import catmull_clark, catmull_clark_operator
from .doo_sabin import doo_sabin, doo_sabin_operator
from .kobbelt import kobbelt, kobbelt_operator
from .limit import limit_normals, limit_operator, limit_positions, snap_to_limit
from .loop import loop, loop_alpha, loop_operator
from .mid_edge import mid_edge, mid_edge_operator
from .preview import control_mesh, preview, quadrangulate, to_trimesh, triangulate
from .sqrt3 import sqrt3, sqrt3_alpha, sqrt3_operator

#: name -> subdivision function
SCHEMES = {
    "catmull_clark": catmull_clark,
    "doo_sabin": doo_sabin,
    "mid_edge": mid_edge,
    "loop": loop,
    "sqrt3": sqrt3,
    "butterfly": butterfly,
    "kobbelt": kobbelt,
}

#: name -> operator function ``(faces, n_vertices=None, levels=1, **options) -> (S, faces)``
OPERATORS = {
    "catmull_clark": catmull_clark_operator,
    "doo_sabin": doo_sabin_operator,
    "mid_edge": mid_edge_operator,
    "loop": loop_operator,
    "sqrt3": sqrt3_operator,
    "butterfly": butterfly_operator,
    "kobbelt": kobbelt_operator,
}


def subdivide(mesh, scheme: str = "catmull_clark", levels: int = 1, **options):
    """Apply the named scheme (see :data:`SCHEMES`)."""
    if scheme not in SCHEMES:
        raise MeshError(f"unknown scheme {scheme!r}; choose from {sorted(SCHEMES)}")
    return SCHEMES[scheme](mesh, levels, **options)


__all__ = [
    "SCHEMES",
    "OPERATORS",
    "subdivide",
    "catmull_clark",
    "catmull_clark_operator",
    "doo_sabin",
    "doo_sabin_operator",
    "mid_edge",
    "mid_edge_operator",
    "loop",
    "loop_operator",
    "loop_alpha",
    "sqrt3",
    "sqrt3_operator",
    "sqrt3_alpha",
    "butterfly",
    "butterfly_operator",
    "kobbelt",
    "kobbelt_operator",
    "limit_operator",
    "limit_positions",
    "limit_normals",
    "snap_to_limit",
    "control_mesh",
    "preview",
    "triangulate",
    "quadrangulate",
    "to_trimesh",
    "clear_cache",
    "cache_info",
    "Topology",
    "INFINITE_SHARPNESS",
    "MeshError",
    "EmptyMeshError",
    "NonManifoldError",
    "OrientationError",
    "FaceTypeError",
    "DegenerateFaceError",
]
