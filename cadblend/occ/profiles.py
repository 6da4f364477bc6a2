"""Solids from profile curves: planar faces, extrusions and circular pipes.

* :func:`planar_face` — the planar face bounded by a closed planar wire (cadblend curves, edges
  or a wire), ``BRepBuilderAPI_MakeFace(wire, OnlyPlane=True)``.
* :func:`extrude` — a prism (``BRepPrimAPI_MakePrism``): a face gives a solid, an edge a face.
* :func:`pipe` — a solid tube of circular cross-section swept along a spine
  (``BRepOffsetAPI_MakePipeShell`` in corrected-Frenet mode, then ``MakeSolid``); a closed spine
  gives a closed (torus-like) tube.

Every result is checked with ``BRepCheck_Analyzer``; failures raise
:class:`~cadblend.errors.OCCError`. Bad input is refused in numpy first.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from OCP.BRepBuilderAPI import (
    BRepBuilderAPI_MakeEdge,
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakeWire,
)
from OCP.BRepCheck import BRepCheck_Analyzer
from OCP.BRepOffsetAPI import BRepOffsetAPI_MakePipeShell
from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
from OCP.gp import gp_Ax2, gp_Circ, gp_Dir, gp_Pnt, gp_Vec
from OCP.TopAbs import TopAbs_SOLID
from OCP.TopoDS import TopoDS_Edge, TopoDS_Face, TopoDS_Solid, TopoDS_Wire

from ..errors import GeometryError, InputError, OCCError
from . import compat
from .shapes import _check_solid, _first, to_edge, to_wire
from .validation import volume

__all__ = ["planar_face", "extrude", "pipe", "pipe_deviation"]


def _wire(obj: Any, what: str) -> TopoDS_Wire:
    s = compat.unwrap(obj) if not isinstance(obj, (list, tuple)) else obj
    if isinstance(s, TopoDS_Wire):
        return s
    if isinstance(s, TopoDS_Edge):
        mk = BRepBuilderAPI_MakeWire(s)
        if not mk.IsDone():
            raise OCCError(f"{what}: could not make a wire from the edge")
        return mk.Wire()
    if isinstance(s, (list, tuple)):
        items = list(s)
    else:
        items = [s]
    if not items:
        raise InputError(f"{what}: no curves given")
    if all(hasattr(c, "degree") and hasattr(c, "knots") for c in items):
        return to_wire(items)
    mk = BRepBuilderAPI_MakeWire()
    for i, it in enumerate(items):
        e = compat.unwrap(it)
        if hasattr(it, "degree") and hasattr(it, "knots"):
            e = to_edge(it)
        if not isinstance(e, TopoDS_Edge):
            raise InputError(f"{what}: item {i} is a {type(it).__name__}, not a curve or edge")
        mk.Add(e)
        if not mk.IsDone():
            raise OCCError(f"{what}: item {i} does not connect to the previous one")
    return mk.Wire()


def planar_face(curves: Any) -> TopoDS_Face:
    """The planar face bounded by a closed planar wire.

    Args:
        curves: a ``BSplineCurve``, a list of them (consecutive), edges, or a wire; the loop
            must be closed, planar and free of self-intersections.

    Raises:
        GeometryError: the wire is open or not planar.
        OCCError: OpenCascade cannot build a valid face.
    """
    w = _wire(curves, "planar_face")
    if not w.Closed():
        raise GeometryError("planar_face: the wire is not closed; its ends must meet")
    mk = BRepBuilderAPI_MakeFace(w, True)
    if not mk.IsDone():
        raise GeometryError(
            f"planar_face: no planar face (BRepBuilderAPI_MakeFace error {mk.Error()}); the wire "
            "must be planar"
        )
    face = mk.Face()
    if not BRepCheck_Analyzer(face).IsValid():
        raise OCCError("planar_face: the face is invalid (a self-intersecting wire?)")
    return face


def extrude(shape: Any, vector: Sequence[float]) -> Any:
    """The prism swept by ``shape`` along ``vector`` (a face gives a solid, an edge/wire a face or
    shell). Planar faces from :func:`planar_face` and cadblend curves are accepted."""
    v = np.asarray(vector, dtype=float).reshape(-1)
    if v.size != 3 or not np.all(np.isfinite(v)) or np.linalg.norm(v) == 0:
        raise InputError(f"extrude: vector must be three finite numbers, not all 0, got {vector!r}")
    s = compat.unwrap(shape)
    if hasattr(shape, "degree") and hasattr(shape, "knots"):
        s = to_edge(shape)
    mk = BRepPrimAPI_MakePrism(s, gp_Vec(*map(float, v)))
    mk.Build()
    if not mk.IsDone():
        raise OCCError("extrude: BRepPrimAPI_MakePrism failed")
    res = compat.downcast(mk.Shape())
    if isinstance(s, TopoDS_Face):
        solid = res if isinstance(res, TopoDS_Solid) else _first(res, TopAbs_SOLID, "extrude")
        solid = _check_solid(solid, "extrude")
        if volume(solid) < 0:
            solid = compat.as_solid(solid.Reversed())
        return solid
    if not BRepCheck_Analyzer(res).IsValid():
        raise OCCError("extrude: the prism is invalid")
    return res


def pipe(
    spine: Any,
    radius: float,
    binormal: Sequence[float] | None = None,
    max_segments: int = 1000,
    tol: float | None = None,
    report: bool = False,
) -> TopoDS_Solid | tuple[TopoDS_Solid, float | None]:
    """A solid tube of circular cross-section ``radius`` along ``spine``, its distance from the
    exact tube measured (:func:`pipe_deviation`) and bounded.

    The section is swept with OCCT's corrected-Frenet frame (sections normal to the spine); where
    that fails (closed 3-D spines whose frame comes back turned), with the Frenet frame, which
    also keeps the sections normal and closes on a closed spine.

    Args:
        spine: a ``BSplineCurve`` (or list of consecutive curves), an edge or a wire; it should
            be at least C1 and its curvature radius everywhere larger than ``radius``.
        radius: tube radius (> 0).
        binormal: instead keep the section's binormal fixed along this direction (the spine's
            tangent must never be parallel to it). The section then stays normal to the spine
            only where the tangent is perpendicular to ``binormal`` (a planar spine with
            ``binormal`` its plane's normal); elsewhere it tilts and the tube is thinner than
            ``radius`` — which the deviation check refuses.
        max_segments: the sweep surface's largest number of spans (long, wavy spines such as
            the 14-petal rose need a few hundred; OCCT's default of 30 fails there).
        tol: largest accepted distance of the tube from the exact tube of ``radius`` about a
            ``BSplineCurve`` spine (default ``1e-3 * radius``); other spines are not measured.
        report: also return the measured distance (``None`` for a spine that is not measured).

    Returns:
        A valid solid with positive volume; a closed spine gives a closed tube (with ``report``,
        ``(solid, distance)``).

    Raises:
        InputError: bad radius or binormal. OCCError: the sweep failed or is invalid.
        GeometryError: the tube is farther than ``tol`` from the exact tube (e.g. sections tilted
            by a fixed binormal), with the measured distance.
    """
    r = float(radius)
    if not (np.isfinite(r) and r > 0):
        raise InputError(f"pipe: radius must be a positive number, got {radius!r}")
    if binormal is not None:
        b = np.asarray(binormal, dtype=float).reshape(-1)
        if b.size != 3 or not np.all(np.isfinite(b)) or np.linalg.norm(b) == 0:
            raise InputError(f"pipe: binormal must be a non-zero 3-vector, got {binormal!r}")
        modes = ["binormal"]
    else:
        modes = ["corrected_frenet", "frenet"]
    w = _wire(spine, "pipe")
    failures = []
    for mode in modes:
        try:
            solid = _sweep(w, r, mode, None if binormal is None else b, int(max_segments))
            break
        except OCCError as exc:
            failures.append(f"{mode}: {exc}")
    else:
        raise OCCError("pipe: " + "; ".join(failures))
    from ..nurbs import BSplineCurve

    dev = None
    if isinstance(spine, BSplineCurve):
        limit = 1e-3 * r if tol is None else float(tol)
        dev = pipe_deviation(solid, spine, r)
        if not dev <= limit:
            raise GeometryError(
                f"pipe: the swept tube ({mode} frame) is {dev:.3g} from the exact tube of "
                f"radius {r:g} about the spine (accepted {limit:.3g})"
                + ("; a fixed binormal tilts the sections where the spine leaves the plane "
                   "normal to it: leave binormal=None" if mode == "binormal" else ""))
    return (solid, dev) if report else solid


def _sweep(w: TopoDS_Wire, r: float, mode: str, binormal: np.ndarray | None,
           max_segments: int) -> TopoDS_Solid:
    """One ``BRepOffsetAPI_MakePipeShell`` sweep of a circle of radius ``r`` along ``w``."""
    from OCP.BRepAdaptor import BRepAdaptor_CompCurve

    ad = BRepAdaptor_CompCurve(w)
    p0, d0 = gp_Pnt(), gp_Vec()
    ad.D1(ad.FirstParameter(), p0, d0)
    if d0.Magnitude() == 0:
        raise GeometryError("pipe: the spine has zero speed at its start")
    circ = gp_Circ(gp_Ax2(p0, gp_Dir(d0)), r)
    prof = BRepBuilderAPI_MakeWire(BRepBuilderAPI_MakeEdge(circ).Edge()).Wire()
    mk = BRepOffsetAPI_MakePipeShell(w)
    if binormal is not None:
        mk.SetMode(gp_Dir(*map(float, binormal)))
    else:
        mk.SetMode(mode == "frenet")  # True: Frenet, False: corrected Frenet
    mk.SetMaxSegments(max_segments)
    mk.Add(prof, False, False)
    try:
        mk.Build()
    except Exception as exc:
        raise OCCError(f"BRepOffsetAPI_MakePipeShell raised: {exc}") from exc
    if not mk.IsDone():
        raise OCCError("BRepOffsetAPI_MakePipeShell failed")
    if not mk.MakeSolid():
        raise OCCError("the swept shell could not be closed into a solid")
    res = compat.downcast(mk.Shape())
    solid = res if isinstance(res, TopoDS_Solid) else _first(res, TopAbs_SOLID, "pipe")
    solid = _check_solid(solid, "pipe")
    if volume(solid) < 0:
        solid = compat.as_solid(solid.Reversed())
    if not volume(solid) > 0:
        raise OCCError("the tube has no volume")
    return solid


def pipe_deviation(solid: Any, spine: Any, radius: float, samples: tuple[int, int] = (17, 2001)
                   ) -> float:
    """How far a tube from :func:`pipe` is from the exact tube (the canal surface of constant
    ``radius`` about ``spine``), measured: the largest ``| dist(S(u, v), spine) - radius |`` on a
    ``samples`` grid of its swept face, read back exactly from OpenCascade.

    The distance of each sample to the spine is found by Newton's method on
    ``(S - c(t)) · c'(t) = 0`` started at the face's ``v`` (OCCT's sweep of one B-spline spine
    keeps the spine's parameter as ``v``); a sample whose iteration does not settle counts with
    its distance to ``c(v)``, which can only be larger (never a falsely small result).

    Args:
        solid: the tube.
        spine: the ``BSplineCurve`` it was swept along.
        radius: the tube radius.
        samples: grid points across and along the tube.
    """
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_Plane

    from .convert import surface_from
    from .shapes import faces_of

    swept = [f for f in faces_of(solid) if BRepAdaptor_Surface(f).GetType() != GeomAbs_Plane]
    if len(swept) != 1:
        raise GeometryError(f"pipe_deviation: expected one swept face, found {len(swept)}")
    S = surface_from(swept[0])
    (u0, u1), (v0, v1) = S.domain
    U, V = np.meshgrid(np.linspace(u0, u1, samples[0]), np.linspace(v0, v1, samples[1]),
                       indexing="ij")
    P = S.evaluate(U.ravel(), V.ravel())
    a, b = spine.domain
    t = np.clip(V.ravel(), a, b)
    start = np.linalg.norm(P - spine.evaluate(t), axis=1)
    for _ in range(8):
        R = P - spine.evaluate(t)
        d1, d2 = spine.evaluate(t, 1), spine.evaluate(t, 2)
        f = np.einsum("ij,ij->i", R, d1)
        df = np.einsum("ij,ij->i", R, d2) - np.einsum("ij,ij->i", d1, d1)
        step = np.where(df < 0, f / np.where(df < 0, df, -1.0), 0.0)
        t = t - step
        t = (t - a) % (b - a) + a if getattr(spine, "periodic", False) else np.clip(t, a, b)
    dist = np.linalg.norm(P - spine.evaluate(t), axis=1)
    dist = np.where(np.isfinite(dist) & (dist <= start), dist, start)
    return float(np.max(np.abs(dist - float(radius))))
