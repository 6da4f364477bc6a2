"""Spec constructions of the blending-spline book's curves, triangles and star junctions.

Curves: ``blending_copy`` (the blending-spline copy of a curve, Lakså §8.2.3: a named spec curve
or one of the book's example curves of §8.2.4, with its local curves scaled about their points,
converted exactly or to a measured tolerance). Surfaces: ``sphere_triangles`` (a sphere or
hemisphere of exact rational Bézier triangles, shaped by one homogeneous matrix per defining
point, Lakså (2022) §13.6, (13.14)–(13.15)), ``cylinder_sectors`` and ``disc_sectors`` (the exact
NURBS tube pieces and flat rational disc sectors that sew to it edge to edge) and ``star`` (a star
junction of ``n`` grid lines on a Bézier surface, Lakså (2022) §12.6.4, Theorem 12.2). Each
surface here is a set of exact patches (a ``PatchSet``); the solids ``sewn``/``closed`` sew them,
``thicken`` and ``capped`` sew them into a shell first.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import CadblendError
from ..nurbs import BSplineCurve, PatchSet
from .spec_registry import register
from .spec_types import (
    BFUNCTION,
    NUM,
    POINT,
    TRANSFORM,
    _placed,
    _pts,
    bfunction,
    exactly_one,
    operation_schema,
    radians_of,
)

if TYPE_CHECKING:
    from .spec import BuildContext

#: the book's example curves (Lakså §8.2.4) a ``blending_copy`` can name
EXAMPLES = ("rose", "lifted_rose", "cardioid", "circle")
ANGLE = {"degrees": NUM, "radians": NUM}


# -- blending-spline copies of curves -----------------------------------------------------------
@register("curve", "blending_copy", {
    "example": {"enum": list(EXAMPLES),
                "description": "one of the book's example curves (Lakså §8.2.4), on its domain"},
    "curve": {"type": "string", "description": "or a named spec curve, on its own parameter"},
    "points": {"type": "integer", "minimum": 2, "description": "local curves (interpolation "
                                                              "points)"},
    "degree": {"type": "integer", "minimum": 0, "maximum": 9,
               "description": "degree of the local Bézier curves (default 1)"},
    "bfunction": BFUNCTION,
    "closed": {"type": "boolean", "description": "a closed copy (default: the examples are "
                                                  "closed, a spec curve if it is periodic)"},
    "local_scale": {"type": "number", "exclusiveMinimum": 0,
                    "description": "scale every local curve about its point (Lakså §8.2.4)"},
    "tolerance": {"type": "number", "exclusiveMinimum": 0,
                  "description": "accept a Hermite approximation within this distance where "
                                 "no exact form exists (transcendental B-functions)"},
    **TRANSFORM},
    ("points",),
    "the blending-spline copy of a curve (Lakså §8.2.3): local Bézier curves interpolating "
    "position and derivatives, blended by a B-function; exact B-spline where the B-function is "
    "polynomial or rational")
def _blending_copy(t: dict[str, Any], ctx: BuildContext) -> BSplineCurve:
    from ..blending import curve_examples
    from ..blending.curves import BlendingCurve

    if exactly_one(t, ctx, "example", "curve") == "example":
        name = t["example"]
        phi: Any = getattr(curve_examples, name)
        domain = getattr(curve_examples, f"{name.removeprefix('lifted_').upper()}_DOMAIN")
        closed = t.get("closed", True)
    else:
        phi, domain = ctx.curve(t["curve"], "curve"), None
        closed = t.get("closed")
    c = BlendingCurve.copy(phi, int(t["points"]), degree=int(t.get("degree", 1)),
                           bfunction=bfunction(t.get("bfunction")), closed=closed, domain=domain)
    if "local_scale" in t:
        c = c.transform_local(None, float(t["local_scale"]) * np.eye(c.dim))
    return _placed(c, t).to_bspline(t.get("tolerance")).with_dim(3)


# -- Hermite blending surfaces (Lakså §12.3) -----------------------------------------------------
#: the book's example surfaces (Lakså §12.3.2) a ``hermite`` surface can name, with their
#: parameters (the spec keys) and defaults
SURFACE_EXAMPLES: dict[str, dict[str, Any]] = {
    "torus": {"major_radius": 3.0, "minor_radius": 1.0},
    "sphere": {"radius": 1.0},
    "sea_shell": {"a": 1.0, "b": 1.0, "v_range_degrees": [45.0, 900.0]},
    "trefoil": {},
    "bent_horns": {},
}
_EXAMPLE_PARAMETERS = sorted({k for params in SURFACE_EXAMPLES.values() for k in params})


def _example_surface(t: dict[str, Any], ctx: BuildContext) -> Any:
    from ..blending import surface_examples as ex

    name = t["example"]
    known = SURFACE_EXAMPLES[name]
    for key in _EXAMPLE_PARAMETERS:
        if key in t and key not in known:
            raise ctx.error(f"the {name} example has no parameter {key} (it has "
                            f"{sorted(known) or 'none'})", key)
    arg = {k: t.get(k, d) for k, d in known.items()}
    if name == "torus":
        return ex.torus(float(arg["major_radius"]), float(arg["minor_radius"]))
    if name == "sphere":
        return ex.sphere(float(arg["radius"]))
    if name == "sea_shell":
        v0, v1 = (math.radians(float(x)) for x in arg["v_range_degrees"])
        return ex.sea_shell(float(arg["a"]), float(arg["b"]), (v0, v1))
    return ex.TREFOIL if name == "trefoil" else ex.BENT_HORNS


@register("surface", "hermite", {
    "example": {"enum": list(SURFACE_EXAMPLES),
                "description": "one of the book's example surfaces (Lakså §12.3.2)"},
    "surface": {"type": "string", "description": "or a named spec surface"},
    **{k: NUM for k in _EXAMPLE_PARAMETERS if k != "v_range_degrees"},
    "v_range_degrees": {"type": "array", "items": NUM, "minItems": 2, "maxItems": 2},
    "vertices": {"type": "array", "items": {"type": "integer", "minimum": 2}, "minItems": 2,
                 "maxItems": 2},
    "degree": {"type": "integer", "minimum": 1, "maximum": 5,
               "description": "degree of the local Bézier patches (default 2)"},
    "bfunction": BFUNCTION, **TRANSFORM},
    ("vertices",),
    "Hermite interpolation of a surface at a grid of vertices with local Bézier patches, "
    "blended (Lakså §12.3.1, (12.20)); one exact B-spline where the B-function allows")
def _hermite(t: dict[str, Any], ctx: BuildContext) -> Any:
    from ..blending.surfaces import BlendingSurface

    if exactly_one(t, ctx, "example", "surface") == "example":
        g = _example_surface(t, ctx)
        kw: dict[str, Any] = {"closed": g.closed, "domain": g.domain}
    else:
        g, kw = ctx.surface(t["surface"], "surface"), {}
    nu, nv = t["vertices"]
    s = BlendingSurface.hermite(g, nu, nv, degree=int(t.get("degree", 2)),
                                bfunction=bfunction(t["bfunction"]) if "bfunction" in t else None,
                                **kw)
    return _placed(s, t).to_bspline()


# -- triangulated surfaces (Lakså (2022) ch. 13) -------------------------------------------------
POINT_OPS: dict[str, tuple[dict[str, Any], tuple[str, ...], str]] = {
    "translate": ({"point": {"type": "integer", "minimum": 0}, "offset": POINT},
                  ("point", "offset"), "move a defining point's matrix by an offset"),
    "rotate": ({"point": {"type": "integer", "minimum": 0}, "axis": POINT, **ANGLE},
               ("point", "axis"), "turn a defining point's matrix about its point"),
    "scale": ({"point": {"type": "integer", "minimum": 0},
               "factor": {"type": "number", "exclusiveMinimum": 0}},
              ("point", "factor"), "scale a defining point's matrix about its point"),
}


def _phase(t: dict[str, Any]) -> float:
    return math.radians(float(t.get("phase_degrees", 0.0)))


def _sector_angles(t: dict[str, Any]) -> list[tuple[float, float]]:
    n, phase = int(t["sectors"]), _phase(t)
    return [(phase + 2 * math.pi * k / n, phase + 2 * math.pi * (k + 1) / n) for k in range(n)]


SECTORS = {"type": "integer", "minimum": 3, "maximum": 64,
           "description": "sectors around the axis (each below 180°)"}
PHASE = {"type": "number", "description": "angle of the first sector's start (degrees)"}
RADIUS = {"type": "number", "exclusiveMinimum": 0}


@register("surface", "sphere_triangles", {
    "sectors": SECTORS, "radius": RADIUS,
    "hemispheres": {"enum": ["both", "north", "south"]},
    "center": POINT, "phase_degrees": PHASE, "bfunction": BFUNCTION,
    "operations": {"type": "array", "items": operation_schema(POINT_OPS),
                   "description": "applied in order; points 0..n-1 lie on the equator, n is "
                                  "the north pole, n+1 the south pole"}},
    ("sectors", "radius"),
    "a sphere (or hemisphere) of exact rational Bézier triangles turned into blending "
    "triangles with one homogeneous matrix per defining point (Lakså (2022) §13.6, "
    "(13.14)-(13.15)); three exact NURBS quads per triangle")
def _sphere_triangles(t: dict[str, Any], ctx: BuildContext) -> PatchSet:
    from ..blending.triangulated_surfaces import sphere_sectors

    s = sphere_sectors(int(t["sectors"]), float(t["radius"]), t.get("hemispheres", "both"),
                       bfunction(t["bfunction"]) if "bfunction" in t else None,
                       center=_pts(t.get("center", [0.0, 0.0, 0.0])), phase=_phase(t))
    n_points = len(s.positions)
    for i, op in enumerate(t.get("operations", [])):
        p = int(op["point"])
        if p >= n_points:
            raise ctx.error(f"{op['op']}: there is no defining point {p} (the surface has "
                            f"{n_points}, numbered from 0)", "operations", i, "point")
        try:
            if op["op"] == "translate":
                s = s.translate(p, _pts(op["offset"]))
            elif op["op"] == "rotate":
                s = s.rotate(p, _pts(op["axis"]), radians_of(op))
            else:
                s = s.scale(p, float(op["factor"]))
        except CadblendError as exc:
            raise ctx.error(f"{op['op']} failed: {exc}", "operations", i) from exc
    return s.to_patchset()


@register("surface", "cylinder_sectors", {
    "sectors": SECTORS, "radius": RADIUS, "z0": NUM, "z1": NUM, "phase_degrees": PHASE},
    ("sectors", "radius", "z0", "z1"),
    "the cylinder about the z axis between z0 and z1 as exact NURBS pieces of degrees (2, 1), "
    "one per sector; their circles are the arcs of sphere_triangles and disc_sectors")
def _cylinder_sectors(t: dict[str, Any], ctx: BuildContext) -> PatchSet:
    from ..blending.triangulated_surfaces import cylinder_sector
    from ..nurbs import Fidelity

    z0, z1 = float(t["z0"]), float(t["z1"])
    if z0 == z1:
        raise ctx.error(f"z0 and z1 are both {z0:g}: the cylinder has no height", "z1")
    pieces = [cylinder_sector(a, b, float(t["radius"]), min(z0, z1), max(z0, z1))
              for a, b in _sector_angles(t)]
    n = len(pieces)
    shared = [(k, "u1", (k + 1) % n, "u0", "G1") for k in range(n)]
    return PatchSet(pieces, shared, Fidelity(True, 0.0, {}, f"exact NURBS cylinder, {n} pieces"))


@register("surface", "disc_sectors", {
    "sectors": SECTORS, "radius": RADIUS, "center": POINT, "phase_degrees": PHASE,
    "up": {"type": "boolean", "description": "normal +z (default) or -z"}},
    ("sectors", "radius"),
    "a flat disc in a plane z = const as exact rational quadratic Bézier triangles, one per "
    "sector (three exact quads each)")
def _disc_sectors(t: dict[str, Any], ctx: BuildContext) -> PatchSet:
    from ..blending.triangle_faces import triangles_to_patchset
    from ..blending.triangulated_surfaces import disc_sector

    c = _pts(t.get("center", [0.0, 0.0, 0.0]))
    return triangles_to_patchset([disc_sector(a, b, float(t["radius"]), c, t.get("up", True))
                                  for a, b in _sector_angles(t)])


# -- star junctions (Lakså (2022) §12.6.4) -------------------------------------------------------
STAR_VERTEX = {"type": "string", "pattern": "^(X|[TPOUVC][0-9]+)$",
               "description": "X (the star point) or T<a>, P<a>, O<a>, U<a>, V<a>, C<a>"}
STAR_VERTICES = {"oneOf": [STAR_VERTEX, {"type": "array", "items": STAR_VERTEX, "minItems": 1}],
                 "description": "a vertex name or a list of them (each moved alike)"}
STAR_OPS: dict[str, tuple[dict[str, Any], tuple[str, ...], str]] = {
    "translate": ({"vertex": STAR_VERTICES, "offset": POINT}, ("vertex", "offset"),
                  "move a vertex's local surface"),
    "rotate": ({"vertex": STAR_VERTICES, "axis": POINT, **ANGLE}, ("vertex", "axis"),
               "turn a vertex's local surface about its point"),
    "scale": ({"vertex": STAR_VERTICES, "factor": {"type": "number", "exclusiveMinimum": 0}},
              ("vertex", "factor"), "scale a vertex's local surface about its point"),
}


@register("surface", "star", {
    "surface": {"type": "string", "description": "the common surface: one non-rational Bézier "
                                                 "patch"},
    "lines": {"type": "integer", "minimum": 3, "maximum": 12,
              "description": "grid lines meeting at the star point"},
    "radius": {"type": "number", "exclusiveMinimum": 0,
               "description": "star point to termination points, in the surface's parameters "
                              "(default: the largest that fits)"},
    "reparametrisation": {"enum": ["c1", "book"]},
    "bfunction": BFUNCTION,
    "operations": {"type": "array", "items": operation_schema(STAR_OPS)}},
    ("surface", "lines"),
    "a star junction of n grid lines on a Bézier surface (Lakså (2022) §12.6.4, Theorem 12.2): "
    "exact Bézier faces, local surfaces moved, turned and scaled")
def _star(t: dict[str, Any], ctx: BuildContext) -> PatchSet:
    from ..blending.star import StarJunction

    phi = ctx.surface(t["surface"], "surface")
    try:
        sj = StarJunction(phi, int(t["lines"]), radius=t.get("radius"),
                          bfunction=bfunction(t.get("bfunction")),
                          reparametrisation=t.get("reparametrisation", "c1"))
    except CadblendError as exc:
        raise ctx.error(f"star failed: {exc}", "surface") from exc
    for i, op in enumerate(t.get("operations", [])):
        names = [op["vertex"]] if isinstance(op["vertex"], str) else op["vertex"]
        for name in names:
            a = name[1:]
            if name != "X" and int(a) >= sj.n:
                raise ctx.error(f"{op['op']}: no vertex {name!r} (a star of {sj.n} lines has "
                                f"indices 0..{sj.n - 1})", "operations", i, "vertex")
            try:
                if op["op"] == "translate":
                    sj.translate_local(name, _pts(op["offset"]))
                elif op["op"] == "rotate":
                    sj.rotate_local(name, _pts(op["axis"]), radians_of(op))
                else:
                    sj.scale_local(name, float(op["factor"]))
            except CadblendError as exc:
                raise ctx.error(f"{op['op']} failed: {exc}", "operations", i) from exc
    return sj.to_patchset()

