"""One small shim over the differences between OCP 7.9 and OCP 8.0.

Everything else in :mod:`cadblend.occ` and :mod:`exporters` imports OCP names through this
module whenever the name moved between versions. Detection is by feature (does the attribute or
module exist?), never by version string, so unreleased builds in between keep working.

Differences handled (measured on OCP 7.9.3.1 and OCP 8.0.1.1):

* ``TColgp_Array1OfPnt``, ``TColStd_Array1OfReal``, ``TColStd_Array1OfInteger``,
  ``TColgp_Array2OfPnt``, ``TColStd_Array2OfReal`` (OCP 7.9) became
  ``OCP.collections.Array1_gp_Pnt``, ``Array1_double``, ``Array1_int``, ``Array2_gp_Pnt``,
  ``Array2_double`` (OCP 8.0); the ``TColgp``/``TColStd`` modules of 8.0 no longer hold them.
* ``TopTools_IndexedDataMapOfShapeListOfShape``, ``TopTools_IndexedMapOfShape``,
  ``TopTools_ListOfShape`` (7.9) became
  ``OCP.collections.IndexedDataMap_TopoDS_Shape_List_TopoDS_Shape_TopTools_ShapeMapHasher``,
  ``IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher`` and ``List_TopoDS_Shape`` (8.0).
* Topological down-casts: ``TopoDS.Edge(shape)`` (a module function in both 7.9.3 and 8.0);
  older OCP builds spelled it ``TopoDS.Edge_s``. Both are probed.
* ``Geom_*.DownCast`` is gone (7.9.3 and 8.0 return the most-derived Python type); it is used
  when present, so older builds keep working.
* Class statics keep their ``_s`` suffix in both (``BRep_Tool.Curve_s``,
  ``BRepGProp.VolumeProperties_s``); :func:`static` finds either spelling anyway.

Importing this module without OCP raises :class:`~cadblend.errors.MissingDependencyError` with an
install hint.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from typing import Any

import numpy as np

from ..errors import MissingDependencyError

INSTALL_HINT = (
    "cadblend's OpenCascade adapter needs OCP. Install it with `pip install cadblend[ocp]`, "
    "or install CadQuery (`pip install cadquery`, brings OCP 7.9) or build123d "
    "(`pip install build123d`, brings OCP 8.0)."
)

try:
    import OCP as _OCP
    from OCP import TopoDS as _TopoDS_mod
    from OCP.TopAbs import (
        TopAbs_COMPOUND,
        TopAbs_COMPSOLID,
        TopAbs_EDGE,
        TopAbs_FACE,
        TopAbs_SHELL,
        TopAbs_SOLID,
        TopAbs_VERTEX,
        TopAbs_WIRE,
    )
    from OCP.TopoDS import TopoDS_Shape
except ImportError as exc:  # pragma: no cover - exercised only without OCP
    raise MissingDependencyError(f"{INSTALL_HINT} (import error: {exc})") from exc

__all__ = [
    "INSTALL_HINT",
    "OCP_VERSION",
    "HAS_COLLECTIONS",
    "static",
    "downcast",
    "as_vertex",
    "as_edge",
    "as_wire",
    "as_face",
    "as_shell",
    "as_solid",
    "as_compound",
    "geom_downcast",
    "Array1OfPnt",
    "Array1OfPnt2d",
    "Array2OfPnt",
    "Array1OfReal",
    "Array1OfInteger",
    "Array2OfReal",
    "IndexedDataMapOfShapeListOfShape",
    "IndexedMapOfShape",
    "ListOfShape",
    "array1_pnt",
    "array1_pnt2d",
    "array2_pnt",
    "array1_real",
    "array1_int",
    "array2_real",
    "unwrap",
    "make_compound",
]

#: The OCP version string (informative only; nothing branches on it).
OCP_VERSION: str = str(getattr(_OCP, "__version__", "unknown"))


# --------------------------------------------------------------------------------------------
# collections
# --------------------------------------------------------------------------------------------

try:  # OCP >= 8: one module of NCollection instantiations
    import OCP.collections as _coll

    HAS_COLLECTIONS = True
except ImportError:  # OCP 7.x
    _coll = None
    HAS_COLLECTIONS = False


def _pick(*candidates: tuple[str, str]) -> Any:
    """The first ``(module, name)`` that imports; AttributeError-safe."""
    import importlib

    errors = []
    for module, name in candidates:
        try:
            return getattr(importlib.import_module(module), name)
        except (ImportError, AttributeError) as exc:
            errors.append(f"{module}.{name}: {exc}")
    raise MissingDependencyError(  # pragma: no cover - only with an unknown OCP layout
        "this OCP build lacks a class cadblend needs; tried " + "; ".join(errors) + ". "
        + INSTALL_HINT
    )


Array1OfPnt = _pick(("OCP.collections", "Array1_gp_Pnt"), ("OCP.TColgp", "TColgp_Array1OfPnt"))
Array1OfPnt2d = _pick(("OCP.collections", "Array1_gp_Pnt2d"),
                      ("OCP.TColgp", "TColgp_Array1OfPnt2d"))
Array2OfPnt = _pick(("OCP.collections", "Array2_gp_Pnt"), ("OCP.TColgp", "TColgp_Array2OfPnt"))
Array1OfReal = _pick(("OCP.collections", "Array1_double"), ("OCP.TColStd", "TColStd_Array1OfReal"))
Array1OfInteger = _pick(("OCP.collections", "Array1_int"),
                        ("OCP.TColStd", "TColStd_Array1OfInteger"))
Array2OfReal = _pick(("OCP.collections", "Array2_double"), ("OCP.TColStd", "TColStd_Array2OfReal"))
IndexedDataMapOfShapeListOfShape = _pick(
    ("OCP.collections", "IndexedDataMap_TopoDS_Shape_List_TopoDS_Shape_TopTools_ShapeMapHasher"),
    ("OCP.TopTools", "TopTools_IndexedDataMapOfShapeListOfShape"),
)
IndexedMapOfShape = _pick(
    ("OCP.collections", "IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher"),
    ("OCP.TopTools", "TopTools_IndexedMapOfShape"),
)
ListOfShape = _pick(("OCP.collections", "List_TopoDS_Shape"),
                    ("OCP.TopTools", "TopTools_ListOfShape"))


def array1_pnt(points: np.ndarray) -> Any:
    """A 1-based OCC array of ``gp_Pnt`` from an ``(n, 3)`` array (2-D points get z = 0)."""
    from OCP.gp import gp_Pnt

    pts = np.asarray(points, dtype=float)
    arr = Array1OfPnt(1, len(pts))
    if pts.shape[1] == 2:
        for i, (x, y) in enumerate(pts.tolist(), start=1):
            arr.SetValue(i, gp_Pnt(x, y, 0.0))
    else:
        for i, (x, y, z) in enumerate(pts.tolist(), start=1):
            arr.SetValue(i, gp_Pnt(x, y, z))
    return arr


def array1_pnt2d(points: np.ndarray) -> Any:
    """A 1-based OCC array of ``gp_Pnt2d`` from an ``(n, 2)`` array."""
    from OCP.gp import gp_Pnt2d

    pts = np.asarray(points, dtype=float)
    arr = Array1OfPnt2d(1, len(pts))
    for i, (x, y) in enumerate(pts[:, :2].tolist(), start=1):
        arr.SetValue(i, gp_Pnt2d(x, y))
    return arr


def array2_pnt(points: np.ndarray) -> Any:
    """A 1-based OCC 2-D array of ``gp_Pnt`` from ``(nu, nv, 3)`` points (2-D ones get z = 0)."""
    from OCP.gp import gp_Pnt

    pts = np.asarray(points, dtype=float)
    nu, nv, dim = pts.shape
    if dim == 2:
        pts = np.concatenate([pts, np.zeros((nu, nv, 1))], axis=2)
    arr = Array2OfPnt(1, nu, 1, nv)
    rows = pts.tolist()
    for i in range(nu):
        for j in range(nv):
            x, y, z = rows[i][j]
            arr.SetValue(i + 1, j + 1, gp_Pnt(x, y, z))
    return arr


def array1_real(values: Iterable[float]) -> Any:
    """A 1-based OCC array of doubles."""
    vals = [float(v) for v in values]
    arr = Array1OfReal(1, len(vals))
    for i, v in enumerate(vals, start=1):
        arr.SetValue(i, v)
    return arr


def array1_int(values: Iterable[int]) -> Any:
    """A 1-based OCC array of integers."""
    vals = [int(v) for v in values]
    arr = Array1OfInteger(1, len(vals))
    for i, v in enumerate(vals, start=1):
        arr.SetValue(i, v)
    return arr


def array2_real(values: np.ndarray) -> Any:
    """A 1-based OCC 2-D array of doubles from an ``(nu, nv)`` array."""
    vals = np.asarray(values, dtype=float)
    nu, nv = vals.shape
    arr = Array2OfReal(1, nu, 1, nv)
    rows = vals.tolist()
    for i in range(nu):
        for j in range(nv):
            arr.SetValue(i + 1, j + 1, rows[i][j])
    return arr


# --------------------------------------------------------------------------------------------
# statics and casts
# --------------------------------------------------------------------------------------------


def static(cls: Any, name: str) -> Callable[..., Any]:
    """A static method of an OCP class, whichever spelling (``Name_s`` or ``Name``) exists.

    Args:
        cls: the OCP class (or module, for ``TopoDS``).
        name: the method name without suffix, e.g. ``"Curve"``.

    Returns:
        The callable.
    """
    fn = getattr(cls, name + "_s", None)
    if fn is None:
        fn = getattr(cls, name)
    return fn


# OCP.TopoDS.TopoDS is a module of cast functions (7.9.3, 8.0); older builds had a class with
# ``Edge_s``. ``static`` handles both.
_TopoDS = _TopoDS_mod.TopoDS
as_vertex = static(_TopoDS, "Vertex")
as_edge = static(_TopoDS, "Edge")
as_wire = static(_TopoDS, "Wire")
as_face = static(_TopoDS, "Face")
as_shell = static(_TopoDS, "Shell")
as_solid = static(_TopoDS, "Solid")
as_compsolid = static(_TopoDS, "CompSolid")
as_compound = static(_TopoDS, "Compound")

_CASTS = {
    TopAbs_VERTEX: as_vertex,
    TopAbs_EDGE: as_edge,
    TopAbs_WIRE: as_wire,
    TopAbs_FACE: as_face,
    TopAbs_SHELL: as_shell,
    TopAbs_SOLID: as_solid,
    TopAbs_COMPSOLID: as_compsolid,
    TopAbs_COMPOUND: as_compound,
}


def downcast(shape: TopoDS_Shape) -> TopoDS_Shape:
    """The most specific ``TopoDS_*`` type of a shape (``TopoDS_Shape`` → ``TopoDS_Face``, ...)."""
    if shape.IsNull():
        return shape
    return _CASTS[shape.ShapeType()](shape)


def geom_downcast(obj: Any) -> Any:
    """The most-derived Geom type of a handle.

    OCP 7.9.3 and 8.0 already return the most-derived Python type and have no ``DownCast``;
    older OCP builds returned the declared base type and offered ``Geom_X.DownCast``. We try the
    usual concrete types in the latter case.
    """
    if obj is None:
        return None
    name = type(obj).__name__
    if name not in ("Geom_Curve", "Geom_Surface", "Geom_BoundedCurve", "Geom_BoundedSurface",
                    "Geom2d_Curve", "Geom_Geometry"):
        return obj
    import OCP.Geom as G  # pragma: no cover - old OCP only

    for cls_name in ("Geom_BSplineCurve", "Geom_BezierCurve", "Geom_TrimmedCurve", "Geom_Line",
                     "Geom_Circle", "Geom_Ellipse", "Geom_Hyperbola", "Geom_Parabola",
                     "Geom_OffsetCurve", "Geom_BSplineSurface", "Geom_BezierSurface",
                     "Geom_RectangularTrimmedSurface", "Geom_Plane", "Geom_CylindricalSurface",
                     "Geom_ConicalSurface", "Geom_SphericalSurface", "Geom_ToroidalSurface",
                     "Geom_SurfaceOfRevolution", "Geom_SurfaceOfLinearExtrusion",
                     "Geom_OffsetSurface"):
        cls = getattr(G, cls_name, None)
        down = getattr(cls, "DownCast", None) if cls is not None else None
        if down is None:
            continue
        try:
            res = down(obj)
        except Exception:
            continue
        if res is not None:
            return res
    return obj


def unwrap(obj: Any) -> Any:
    """The OCP object behind a CadQuery/build123d wrapper (anything with ``.wrapped``), cast to
    its most specific ``TopoDS`` type; other objects are returned unchanged.

    Also unwrapped: a CadQuery ``Workplane`` (its one object, or a compound of several), a
    CadQuery ``Assembly`` (``toCompound()``), and a build123d builder (``BuildPart`` ...,
    through ``.part`` / ``.sketch`` / ``.line``).
    """
    if type(obj).__name__.startswith("Build"):  # build123d builders
        for attr in ("part", "sketch", "line"):
            if hasattr(obj, attr):
                obj = getattr(obj, attr)
                break
    if type(obj).__name__ == "Workplane" and hasattr(obj, "vals"):  # CadQuery Workplane
        vals = [v for v in obj.vals() if isinstance(getattr(v, "wrapped", None), TopoDS_Shape)]
        if len(vals) == 1:
            obj = vals[0]
        else:
            obj = make_compound([v.wrapped for v in vals])
    elif type(obj).__name__ == "Assembly" and hasattr(obj, "toCompound"):  # CadQuery Assembly
        obj = obj.toCompound()
    inner = getattr(obj, "wrapped", None)
    if inner is not None and not isinstance(obj, TopoDS_Shape):
        obj = inner
    if isinstance(obj, TopoDS_Shape):
        return downcast(obj)
    return obj


def make_compound(shapes: Iterable[TopoDS_Shape]) -> Any:
    """A ``TopoDS_Compound`` holding the given shapes."""
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    comp = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(comp)
    for s in shapes:
        builder.Add(comp, s)
    return comp
