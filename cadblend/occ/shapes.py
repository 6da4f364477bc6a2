"""Faces, sewn shells, solids and thickened solids from cadblend surfaces.

* :func:`to_face` — one B-spline surface → ``TopoDS_Face`` bounded by its natural edges.
* :func:`sew` — faces or surfaces → one ``TopoDS_Shell`` (``BRepBuilderAPI_Sewing``), with a
  report of free, multiple and contiguous edges.
* :func:`make_solid` — a closed shell → ``TopoDS_Solid`` oriented so its volume is positive.
* :func:`thicken` — a face or an open shell → a solid of the given thickness
  (``BRepOffset_MakeOffset`` in thickening mode).

Every result is checked with ``BRepCheck_Analyzer``; failures raise
:class:`~cadblend.errors.OCCError` (OCC gave up on valid input) or
:class:`~cadblend.errors.CompatibilityError` (the pieces do not fit within the tolerance).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from typing import Any

import numpy as np
from OCP.BRep import BRep_Builder
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_MakeEdge,
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeSolid,
    BRepBuilderAPI_MakeWire,
    BRepBuilderAPI_Sewing,
)
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepLib import BRepLib
from OCP.BRepOffset import BRepOffset_MakeOffset, BRepOffset_Skin
from OCP.Geom import Geom_Surface
from OCP.GeomAbs import GeomAbs_Arc, GeomAbs_Intersection
from OCP.ShapeFix import ShapeFix_Shape, ShapeFix_Solid
from OCP.TopAbs import TopAbs_FACE, TopAbs_SHELL, TopAbs_SOLID
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import (
    TopoDS_Face,
    TopoDS_Shape,
    TopoDS_Shell,
    TopoDS_Solid,
)

from .. import tolerance
from ..errors import CompatibilityError, GeometryError, InputError, OCCError
from ..nurbs import PatchSet
from ..nurbs.curvature import curvature_bound
from . import compat
from .convert import looks_like_surface, surface_from, to_geom
from .self_intersection import check_self_intersection
from .tessellation import diagonal
from .validation import count, free_edges, validate, volume

__all__ = ["to_edge", "to_wire", "to_face", "one_surface", "sew", "SewReport", "make_solid",
           "thicken", "shapes_of", "shape_of", "faces_of"]


# --------------------------------------------------------------------------------------------
# edges and wires
# --------------------------------------------------------------------------------------------


def to_edge(curve: Any) -> Any:
    """A ``TopoDS_Edge`` on the exact ``Geom_BSplineCurve`` of a cadblend curve."""
    maker = BRepBuilderAPI_MakeEdge(to_geom(curve))
    if not maker.IsDone():
        raise OCCError(f"to_edge: BRepBuilderAPI_MakeEdge failed on {curve!r}")
    return maker.Edge()


def to_wire(curves: Iterable[Any]) -> Any:
    """A ``TopoDS_Wire`` through consecutive curves (each end must meet the next start within
    the sewing tolerance)."""
    curves = list(curves)
    if not curves:
        raise InputError("to_wire: no curves")
    maker = BRepBuilderAPI_MakeWire()
    for i, c in enumerate(curves):
        maker.Add(to_edge(c))
        if not maker.IsDone():
            raise CompatibilityError(
                f"to_wire: curve {i} does not connect to curve {i - 1} (BRepBuilderAPI_MakeWire "
                f"error {maker.Error()}); their ends must meet")
    return maker.Wire()


# --------------------------------------------------------------------------------------------
# faces
# --------------------------------------------------------------------------------------------


def to_face(surface: Any, tol: float | None = None) -> TopoDS_Face:
    """A face bounded by the natural edges of a B-spline surface.

    Args:
        surface: a ``cadblend.BSplineSurface`` (or anything :func:`~cadblend.occ.to_geom`
            accepts), a ``Geom_Surface`` with finite bounds, or a face (returned as is).
        tol: tolerance under which a boundary edge counts as degenerate (a collapsed side, as at
            the apex of a triangular patch). Default ``tolerance.current().gap``.

    Returns:
        A valid ``TopoDS_Face``.

    Raises:
        InputError: ``tol`` is not finite and positive, or above a tenth of the surface size.
        OCCError: OpenCascade cannot build a valid face.
    """
    s = compat.unwrap(surface)
    if isinstance(s, TopoDS_Face):
        return s
    g = s if isinstance(s, Geom_Surface) else to_geom(s)
    size = s.size() if hasattr(s, "size") else None
    tol = tolerance.checked(tol, "tol", size, default=tolerance.current().gap)
    mk = BRepBuilderAPI_MakeFace(g, tol)
    if not mk.IsDone():
        raise OCCError(f"to_face: BRepBuilderAPI_MakeFace failed (error {mk.Error()}) for a "
                       f"{type(g).__name__}")
    face = mk.Face()
    if not BRepCheck_Analyzer(face).IsValid():
        fix = ShapeFix_Shape(face)
        fix.Perform()
        fixed = compat.downcast(fix.Shape())
        if isinstance(fixed, TopoDS_Face) and BRepCheck_Analyzer(fixed).IsValid():
            return fixed
        raise OCCError("to_face: OpenCascade built an invalid face from the surface (BRepCheck "
                       "failed, ShapeFix could not repair it); check for self-intersections or "
                       "collapsed rows of poles")
    return face


def shapes_of(obj: Any, what: str = "shape", *, sew_patchsets: bool = True
              ) -> list[TopoDS_Shape]:
    """The OCP shapes behind what a user passes: the one unwrapper of host objects.

    ``obj`` may be a ``TopoDS_Shape``, a CadQuery/build123d object (anything with ``.wrapped``,
    a ``Workplane``, an ``Assembly``, a builder; see :func:`compat.unwrap`), a cadblend
    ``BSplineSurface`` or ``Geom_Surface`` (made a face with :func:`to_face`), a ``PatchSet``
    (one sewn shell, or with ``sew_patchsets=False`` one face per surface), or a list, tuple or
    other iterable of these (flattened in order).

    Args:
        obj: what to unwrap.
        what: how error messages name the caller (``"export_step"``, ``"sew"``).
        sew_patchsets: sew a ``PatchSet`` into one shell (default) or give its faces.

    Raises:
        InputError: an item is neither a shape nor a surface, or is a null shape.
    """
    if isinstance(obj, PatchSet):
        if sew_patchsets:
            return [sew(obj)]
        obj = list(obj.surfaces)
    if isinstance(obj, (list, tuple)) or _is_iterable_collection(obj):
        out: list[TopoDS_Shape] = []
        for i, item in enumerate(obj):
            out += shapes_of(item, f"{what}: item {i}", sew_patchsets=sew_patchsets)
        return out
    if looks_like_surface(obj):  # a BSplineSurface, or anything with its attributes
        return [to_face(obj)]
    s = compat.unwrap(obj)
    if isinstance(s, Geom_Surface):
        return [to_face(s)]
    if not isinstance(s, TopoDS_Shape):
        raise InputError(f"{what}: cannot use a {type(obj).__name__} as a shape; pass TopoDS "
                         "shapes, CadQuery/build123d objects, BSplineSurfaces or PatchSets")
    if s.IsNull():
        raise InputError(f"{what}: the shape is null (empty)")
    return [s]


def one_surface(obj: Any, what: str) -> Any:
    """The one surface behind a host object a user passes as a surface: a ``TopoDS_Face`` (a
    CadQuery/build123d face unwrapped), a ``Geom_Surface``, or anything that looks like a
    :class:`BSplineSurface`, returned as it is.

    Raises:
        InputError: a shape with several faces (or none), or an object that is no surface; the
            message names ``what``, the kind of object and what to pass instead.
    """
    s = compat.unwrap(obj)
    if isinstance(s, TopoDS_Face) or looks_like_surface(obj):
        return s
    if isinstance(s, TopoDS_Shape):
        s = compat.downcast(s)
        kind = type(s).__name__.replace("TopoDS_", "")
        n = count(s, TopAbs_FACE)
        raise InputError(
            f"{what}: got a {kind} with {n} faces, not one surface; pass a BSplineSurface, a "
            "BlendingSurface or a single face (e.g. one of its .Faces()); to make a solid "
            "of surfaces use solid(...)")
    if isinstance(s, Geom_Surface):
        return s
    raise InputError(f"{what}: cannot make a face of a {type(obj).__name__}; pass a "
                     "BSplineSurface, a BlendingSurface (or anything with .to_bspline()) or a "
                     "face")


def shape_of(obj: Any, what: str = "shape") -> TopoDS_Shape:
    """One OCP shape of what a user passes (see :func:`shapes_of`): several become a
    ``TopoDS_Compound``."""
    shapes = shapes_of(obj, what)
    return shapes[0] if len(shapes) == 1 else compat.make_compound(shapes)


def faces_of(items: Any) -> list[TopoDS_Face]:
    """Faces from surfaces, faces, shells, PatchSets or CadQuery/build123d objects (or a mix):
    every face of every shape :func:`shapes_of` finds, a PatchSet giving one face per surface."""
    out: list[TopoDS_Face] = []
    for s in shapes_of(items, "faces", sew_patchsets=False):
        if isinstance(s, TopoDS_Face):
            out.append(s)
            continue
        ex = TopExp_Explorer(s, TopAbs_FACE)
        while ex.More():
            out.append(compat.as_face(ex.Current()))
            ex.Next()
    return out


def _is_iterable_collection(x: Any) -> bool:
    if isinstance(x, (str, bytes, TopoDS_Shape, PatchSet)) or hasattr(x, "wrapped") or (
            looks_like_surface(x)):
        return False
    if type(x).__name__ in ("Workplane", "Assembly") or type(x).__name__.startswith("Build"):
        return False  # host containers: compat.unwrap opens them
    return isinstance(x, Iterable)


# --------------------------------------------------------------------------------------------
# sewing
# --------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class SewReport:
    """What ``BRepBuilderAPI_Sewing`` did.

    Attributes:
        n_faces: faces sewn.
        n_free_edges: edges left on one face only (boundary or gaps).
        n_multiple_edges: edges shared by more than two faces (non-manifold).
        n_contiguous_edges: edges that were sewn.
        n_degenerated: degenerate edges found.
        tolerance: the sewing tolerance used.
        free_edge_midpoints: ``(k, 3)`` midpoints of the free edges (to say where gaps are).
    """

    n_faces: int
    n_free_edges: int
    n_multiple_edges: int
    n_contiguous_edges: int
    n_degenerated: int
    tolerance: float
    free_edge_midpoints: np.ndarray

    def __str__(self) -> str:
        return (f"sewed {self.n_faces} faces at tol {self.tolerance:g}: "
                f"{self.n_contiguous_edges} sewn edges, {self.n_free_edges} free, "
                f"{self.n_multiple_edges} multiple")


def _midpoint(edge: Any) -> tuple[float, float, float]:
    ad = BRepAdaptor_Curve(edge)
    p = ad.Value(0.5 * (ad.FirstParameter() + ad.LastParameter()))
    return (p.X(), p.Y(), p.Z())


def sew(items: Any, tol: float | None = None, *, closed: bool = False,
        report: bool = False) -> TopoDS_Shell | tuple[TopoDS_Shell, SewReport]:
    """Sew faces or surfaces into one shell.

    Args:
        items: BSplineSurfaces, a PatchSet, Geom surfaces, faces, shells or CadQuery/build123d
            objects, or an iterable of these.
        tol: sewing tolerance (default ``tolerance.current().sewing``).
        closed: if True, raise unless the shell has no free edges.
        report: if True, also return a :class:`SewReport`.

    Returns:
        The ``TopoDS_Shell``, or ``(shell, report)`` when ``report`` is True.

    Raises:
        InputError: nothing to sew, or ``tol`` is not finite and positive, or above a tenth of
            the size of the faces.
        CompatibilityError: the pieces fall apart into several shells, or (``closed=True``) free
            edges remain; the message says how many and where.
        OCCError: sewing failed.
    """
    faces = faces_of(items)
    if not faces:
        raise InputError("sew: nothing to sew (no faces)")
    size = None if tol is None else diagonal(compat.make_compound(faces))
    tol = tolerance.checked(tol, "tol", size, default=tolerance.current().sewing)
    sewing = BRepBuilderAPI_Sewing(tol, True, True, True, False)
    for f in faces:
        sewing.Add(f)
    try:
        sewing.Perform()
    except Exception as exc:
        raise OCCError(f"sew: BRepBuilderAPI_Sewing failed on {len(faces)} faces: {exc}") from exc
    res = compat.downcast(sewing.SewedShape())
    if res.IsNull():
        raise OCCError(f"sew: sewing {len(faces)} faces gave an empty shape")
    if isinstance(res, TopoDS_Face):
        shell = TopoDS_Shell()
        b = BRep_Builder()
        b.MakeShell(shell)
        b.Add(shell, res)
        shells = [shell]
    elif isinstance(res, TopoDS_Shell):
        shells = [res]
    else:
        shells = []
        ex = TopExp_Explorer(res, TopAbs_SHELL)
        while ex.More():
            shells.append(compat.as_shell(ex.Current()))
            ex.Next()
        loose = TopExp_Explorer(res, TopAbs_FACE, TopAbs_SHELL)
        n_loose = 0
        while loose.More():
            n_loose += 1
            loose.Next()
        if n_loose or len(shells) != 1:
            raise CompatibilityError(
                f"sew: the {len(faces)} faces fall apart into {len(shells)} shells and {n_loose} "
                f"loose faces at tolerance {tol:g}; neighbouring patches do not share edges "
                "within the tolerance (check corner positions, or raise tol)"
            )
    shell = shells[0]
    fe = free_edges(shell)
    mids = np.array([_midpoint(e) for e in fe]).reshape(-1, 3)
    rep = SewReport(
        n_faces=len(faces),
        n_free_edges=len(fe),
        n_multiple_edges=sewing.NbMultipleEdges(),
        n_contiguous_edges=sewing.NbContigousEdges(),
        n_degenerated=sewing.NbDegeneratedShapes(),
        tolerance=tol,
        free_edge_midpoints=mids,
    )
    if closed and rep.n_free_edges:
        where = ", ".join(f"({x:.4g}, {y:.4g}, {z:.4g})" for x, y, z in mids[:4])
        raise CompatibilityError(
            f"sew: the shell of {len(faces)} faces is open: {rep.n_free_edges} free edges at "
            f"tolerance {tol:g}, e.g. around {where}; close the gaps or raise tol"
        )
    return (shell, rep) if report else shell


# --------------------------------------------------------------------------------------------
# solids
# --------------------------------------------------------------------------------------------


def _check_solid(solid: TopoDS_Shape, what: str) -> TopoDS_Shape:
    if not BRepCheck_Analyzer(solid).IsValid():
        fix = ShapeFix_Shape(solid)
        fix.Perform()
        fixed = compat.downcast(fix.Shape())
        if not BRepCheck_Analyzer(fixed).IsValid():
            raise OCCError(f"{what}: OpenCascade built an invalid solid ({validate(solid)}); "
                           "ShapeFix could not repair it")
        solid = fixed
    return solid


def _checked(solid: TopoDS_Solid, vol: float, what: str) -> tuple[TopoDS_Solid, float]:
    """``solid`` checked (repaired by ShapeFix if BRepCheck fails) with its volume ``vol``,
    measured again only when the repair changed the solid (a volume costs seconds on large
    models)."""
    checked = _check_solid(solid, what)
    if checked is solid:
        return solid, vol
    checked = compat.downcast(checked)
    solid = checked if isinstance(checked, TopoDS_Solid) else _first(checked, TopAbs_SOLID, what)
    return solid, volume(solid)


def make_solid(shell: Any, tol: float | None = None) -> TopoDS_Solid:
    """A solid bounded by a closed shell, oriented so that its volume is positive.

    Args:
        shell: a closed ``TopoDS_Shell`` (or CadQuery/build123d shell), a solid (re-checked and
            oriented), or anything :func:`sew` accepts (sewn first with ``closed=True``).
        tol: sewing tolerance when sewing is needed.

    Returns:
        A valid ``TopoDS_Solid`` with positive volume.

    Raises:
        CompatibilityError: the shell is open (free edges).
        OCCError: OpenCascade cannot build or orient a valid solid.
    """
    s = shell if looks_like_surface(shell) else compat.unwrap(shell)
    if isinstance(s, TopoDS_Solid):
        solid = s
    else:
        if not isinstance(s, TopoDS_Shell):
            s = sew(s, tol, closed=True)
        fe = free_edges(s)
        if fe:
            mids = ", ".join(f"({x:.4g}, {y:.4g}, {z:.4g})" for x, y, z in
                             (_midpoint(e) for e in fe[:4]))
            raise CompatibilityError(f"make_solid: the shell is open ({len(fe)} free edges, e.g. "
                                     f"around {mids}); sew it closed first")
        mk = BRepBuilderAPI_MakeSolid(s)
        if not mk.IsDone():
            raise OCCError("make_solid: BRepBuilderAPI_MakeSolid failed")
        solid = mk.Solid()
    if not BRepLib.OrientClosedSolid_s(solid):
        fix = ShapeFix_Solid(solid)
        fix.Perform()
        fixed = compat.downcast(fix.Solid())
        if not isinstance(fixed, TopoDS_Solid):
            raise OCCError("make_solid: the shell cannot be oriented (incoherent face "
                           "orientations); ShapeFix_Solid failed too")
        solid = fixed
    vol = volume(solid)
    if vol < 0:
        solid = compat.as_solid(solid.Reversed())
        vol = -vol
    solid, vol = _checked(solid, vol, "make_solid")
    if not vol > 0:
        raise GeometryError(f"make_solid: the solid has volume {vol:.3g}; the shell encloses "
                            "nothing (flat or self-intersecting)")
    return solid


def _first(shape: TopoDS_Shape, kind: Any, what: str) -> Any:
    ex = TopExp_Explorer(shape, kind)
    if not ex.More():
        raise OCCError(f"{what}: the result holds no {kind}")
    return compat.downcast(ex.Current())


def thicken(obj: Any, thickness: float, *, tol: float | None = None,
            join: str = "intersection") -> TopoDS_Solid:
    """A solid made by thickening a face or an open shell.

    The offset is along the face normal (``S_u x S_v`` for a forward face); a negative thickness
    goes the other way. OpenCascade needs at least G1 (in practice C1) surfaces: a B-spline with
    a knot of multiplicity ``degree`` (a crease) may fail here.

    Args:
        obj: a face, shell, BSplineSurface, PatchSet, or CadQuery/build123d face/shell.
        thickness: signed thickness (model units), not zero.
        tol: offset tolerance (default ``tolerance.current().gap``).
        join: ``"intersection"`` (default) or ``"arc"``: how offset faces meet at sharp edges.

    Returns:
        A valid ``TopoDS_Solid`` with positive volume.

    Raises:
        InputError: zero or non-finite thickness, unknown join, ``tol`` not finite and positive
            or above a tenth of the model size.
        GeometryError: the thickness reaches the smallest radius of curvature on its side
            (the message names it, where, and the largest thickness that works), or the
            offset solid intersects itself.
        OCCError: the offset failed or gave an invalid solid.
    """
    t = float(thickness)
    if not np.isfinite(t) or t == 0.0:
        raise InputError(f"thicken: thickness must be finite and non-zero, got {thickness!r}")
    joins = {"intersection": GeomAbs_Intersection, "arc": GeomAbs_Arc}
    if join not in joins:
        raise InputError(f"thicken: join must be one of {sorted(joins)}, got {join!r}")
    s = obj if looks_like_surface(obj) else compat.unwrap(obj)
    if not isinstance(s, (TopoDS_Face, TopoDS_Shell)):
        fs = faces_of(s)
        s = fs[0] if len(fs) == 1 else sew(fs)
    _check_curvature(s, t)
    size = None if tol is None else diagonal(s)
    tol = tolerance.checked(tol, "tol", size, default=tolerance.current().gap)
    mo = BRepOffset_MakeOffset()
    try:
        mo.Initialize(s, t, tol, BRepOffset_Skin, False, False, joins[join], True)
        mo.MakeOffsetShape()
    except Exception as exc:
        raise OCCError(f"thicken: BRepOffset_MakeOffset raised: {exc}") from exc
    if not mo.IsDone():
        raise OCCError(
            f"thicken: BRepOffset_MakeOffset failed (error {mo.Error()}); offsetting needs C1 "
            "surfaces without self-intersection at this thickness"
        )
    res = compat.downcast(mo.Shape())
    solid = res if isinstance(res, TopoDS_Solid) else _first(res, TopAbs_SOLID, "thicken")
    vol = volume(solid)
    if vol < 0:
        if not BRepLib.OrientClosedSolid_s(solid) or volume(solid) < 0:
            solid = compat.as_solid(solid.Reversed())
        vol = volume(solid)
    solid, vol = _checked(solid, vol, "thicken")
    if not vol > 0:
        raise OCCError(f"thicken: the result has volume {vol:.3g}")
    check_self_intersection(solid, t)
    return solid


#: fraction of the smallest radius of curvature suggested as the largest safe thickness: the
#: bound is found by sampling and a local search, and OCCT approximates offsets of B-splines,
#: so the suggestion keeps 10 % clear of the singular offset rather than sitting on it
SAFE_FRACTION = 0.9


def _check_curvature(shape: Any, t: float) -> None:
    """Refuse a thickness ``t`` at or beyond the smallest radius of curvature on the side it
    offsets to (the offset ``S + t n`` is singular where ``t κ = 1``, do Carmo (1976) §3.3)."""
    faces = [shape] if isinstance(shape, TopoDS_Face) else faces_of(shape)
    worst = None
    for i, f in enumerate(faces):
        try:
            surf = surface_from(f)
        except Exception:  # a face OCC cannot give as a B-spline: the post-check guards it
            continue
        b = curvature_bound(surf, 1.0 if t > 0 else -1.0)
        if worst is None or b.curvature > worst[1].curvature:
            worst = (i, b)
    if worst is None:
        return
    i, b = worst
    if abs(t) >= b.radius:
        side = "along" if t > 0 else "against"
        x, y, z = b.point
        where = f"face {i} " if len(faces) > 1 else ""
        raise GeometryError(
            f"thicken: thickness {t:g} reaches the smallest radius of curvature {b.radius:.4g} "
            f"on the side {side} the normal, at {where}(u, v) = ({b.u:.4g}, {b.v:.4g}), point "
            f"({x:.4g}, {y:.4g}, {z:.4g}); the offset walls would cross there. The largest "
            f"thickness that works is about {math.copysign(SAFE_FRACTION * b.radius, t):.4g} "
            f"({SAFE_FRACTION:g} x the radius), or thicken to the other side")
