"""The OpenCascade adapter: the only part of cadblend (besides ``exporters/``) that imports OCP.

* vocabulary <-> OCC geometry (:mod:`~cadblend.occ.convert`): :func:`to_geom`,
  :func:`from_geom`, :func:`curve_from`, :func:`curves_from`, :func:`surface_from`;
* faces, shells and solids (:mod:`~cadblend.occ.shapes`): :func:`to_face`, :func:`to_edge`,
  :func:`to_wire`, :func:`sew`, :func:`make_solid`, :func:`thicken`, and :func:`shapes_of` /
  :func:`shape_of` / :func:`faces_of`, the one unwrapper of host shapes (CadQuery/build123d
  objects, workplanes, lists, PatchSets) that the exporters use too;
* end caps (:mod:`~cadblend.occ.caps`): :func:`end_loops`, :func:`planar_cap`,
  :func:`fitted_cap`, :func:`capped_solid`, :func:`blend_solid`;
* solids from profiles (:mod:`~cadblend.occ.profiles`): :func:`planar_face`, :func:`extrude`,
  :func:`pipe` (and :func:`pipe_deviation`, its measured error);
* sewn shells of patch sets with their free boundary checked (:mod:`~cadblend.occ.shell`):
  :func:`to_shell`;
* the solid under a scattered-data surface (:mod:`~cadblend.occ.terrain`): :func:`terrain_solid`;
* triangle meshes of shapes (:mod:`~cadblend.occ.tessellation`) and the self-crossing check
  of thickened solids (:mod:`~cadblend.occ.self_intersection`);
* :func:`validate` (:mod:`~cadblend.occ.validation`) and :func:`read_brep`
  (:mod:`~cadblend.occ.brep`).

OCP 7.9/8.0 differences live in :mod:`cadblend.occ.compat`. Importing this package without OCP
raises :class:`~cadblend.errors.MissingDependencyError` with an install hint
(``pip install cadblend[ocp]``, or install CadQuery or build123d).
"""

from __future__ import annotations

from . import compat
from .brep import read_brep
from .caps import blend_solid, capped_solid, end_loops, fitted_cap, planar_cap
from .convert import curve_from, curves_from, from_geom, surface_from, to_geom
from .profiles import extrude, pipe, pipe_deviation, planar_face
from .shapes import (
    SewReport,
    faces_of,
    make_solid,
    sew,
    shape_of,
    shapes_of,
    thicken,
    to_edge,
    to_face,
    to_wire,
)
from .shell import ShellReport, to_shell
from .terrain import terrain_solid
from .validation import ValidationReport, validate

__all__ = [
    "compat",
    "to_geom",
    "from_geom",
    "curve_from",
    "curves_from",
    "surface_from",
    "to_face",
    "to_edge",
    "to_wire",
    "faces_of",
    "shapes_of",
    "shape_of",
    "to_shell",
    "ShellReport",
    "terrain_solid",
    "sew",
    "SewReport",
    "make_solid",
    "thicken",
    "validate",
    "ValidationReport",
    "planar_face",
    "extrude",
    "pipe",
    "pipe_deviation",
    "read_brep",
    "capped_solid",
    "blend_solid",
    "planar_cap",
    "fitted_cap",
    "end_loops",
]
