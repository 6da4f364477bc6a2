"""The constructions a spec file can name: curves, surfaces and solids registered with
:func:`cadblend.tools.spec_registry.register`.

Curves: ``line``, ``bezier``, ``bspline``, ``arc`` (exact rational quadratic through three
points, Piegl & Tiller, *The NURBS Book* (1997) §7.5, Algorithm A7.1), ``points`` (cubic
interpolation at chord-length parameters), ``blend_join`` (two Bézier curves joined by a
B-function, Lakså (7.16)) and ``file`` (a curve of a BREP/STEP file). Surfaces: ``coons``
(Lakså (9.38)), ``gordon`` (Lakså (9.41); networks inline or from BREP/STEP files),
``extrusion`` (a curve swept along a vector, exact), ``bspline`` (poles and knots),
``torus`` (the exact NURBS torus) and ``blending`` (the sub-surface construction, Lakså §12.4,
with local patches moved, rotated and scaled). Solids: ``thicken``, ``capped`` (planar caps on
the open ends), ``closed`` (surfaces and sets of patches that close up, sewn) and ``blend``
(one face made a solid as :func:`cadblend.occ.blend_solid` does, or several, one solid each).

Irregular grids (their own section below): ``cylinder`` (the exact NURBS cylinder, optionally
transposed) and ``complex`` (a :class:`cadblend.PatchComplex` on a named surface, Lakså §12.6:
``double_knot``, ``remove``, ``add_hole``, ``translate``/``rotate``/``scale`` of a vertex's local
surface, in order). A complex is a *surface* whose value is a ``PatchSet``; ``thicken`` and
``capped`` sew it with :func:`cadblend.occ.to_shell` first.

N-sided fills: the surface ``fill`` (:func:`cadblend.patches.fill.fill`, Lakså (2022) ch. 14)
is a PatchSet of N quads kept under one name; ``"name[k]"`` names quad ``k`` (as a neighbour of
another fill), the bare name all of them (in a solid's surface list). The solid ``sewn`` sews
surfaces, fills and planar faces bounded by named curves into one closed solid.

Low-rank fills: the surface ``lowrank`` (four boundary curves filled by CR2I, AR5I — Jüttler &
Mokriš (2017) — or the Coons, Laplacian and biharmonic comparison nets). More solids:
``extrude`` (the planar face of a closed curve, swept along a vector), ``pipe`` (a tube along a
curve) and ``faces`` (open surfaces side by side in one compound: panels, not solids). Curves
``bezier`` and ``bspline`` take ``insert_knots`` (the same curve, refined).

The blending book's curve copies, triangles, Hermite surfaces and star junctions register from
:mod:`cadblend.tools.spec_blending`; new constructions register the same way from their own
modules, and the schema and the command line pick them up.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import CadblendError, InputError
from ..nurbs import BSplineCurve, BSplineSurface, PatchSet
from .spec_registry import register

if TYPE_CHECKING:
    from .spec import BuildContext

NUM = {"type": "number"}
POINT = {"type": "array", "items": NUM, "minItems": 2, "maxItems": 3}
POINTS = {"type": "array", "items": POINT, "minItems": 2}
NAMES = {"type": "array", "items": {"type": "string"}, "minItems": 2}
FILE_REF = {"type": "object", "additionalProperties": False, "required": ["file"],
            "properties": {"file": {"type": "string"}}}
BFUNCTION = {
    "description": "a B-function: beta/rb (a, b), trig (order), erb (gamma, mu, alpha, beta), "
                   "fabius",
    "type": "object", "additionalProperties": False, "required": ["type"],
    "properties": {"type": {"enum": ["beta", "rb", "trig", "erb", "fabius"]},
                   "a": {"type": "integer", "minimum": 1}, "b": {"type": "integer", "minimum": 1},
                   "order": {"type": "integer", "minimum": 1}, "gamma": NUM, "mu": NUM,
                   "alpha": NUM, "beta": NUM},
}
TRANSFORM = {"scale": {"type": "number", "exclusiveMinimum": 0,
                       "description": "uniform scale about the origin"},
             "offset": POINT}
INSERT_KNOTS = {"insert_knots": {"type": "array", "items": NUM, "minItems": 1,
                                 "description": "knots inserted (the same curve, refined: "
                                                "Boehm's algorithm)"}}


def _pts(p: Any) -> np.ndarray:
    a = np.asarray(p, dtype=float)
    if a.shape[-1] == 2:  # planar data lives in z = 0
        a = np.concatenate([a, np.zeros(a.shape[:-1] + (1,))], axis=-1)
    return a


def _placed(c: Any, table: dict[str, Any]) -> Any:
    """A curve or surface refined by ``insert_knots`` and moved by ``scale`` and ``offset``."""
    if "insert_knots" in table:
        c = c.insert_knots([float(x) for x in table["insert_knots"]])
    if "scale" in table or "offset" in table:
        c = c.transformed(float(table.get("scale", 1.0)) * np.eye(c.dim),
                          _pts(table.get("offset", [0.0, 0.0, 0.0]))[: c.dim])
    return c


def radians_of(op: dict[str, Any]) -> float:
    """The angle of a table that gives exactly one of ``degrees`` and ``radians``, in radians."""
    if ("degrees" in op) == ("radians" in op):
        raise InputError("give exactly one of degrees and radians")
    return float(op["radians"]) if "radians" in op else math.radians(float(op["degrees"]))


def exactly_one(t: dict[str, Any], ctx: BuildContext, a: str, b: str) -> str:
    """Which of the keys ``a`` and ``b`` the table gives; a spec error (at ``a``) unless it gives
    exactly one."""
    if (a in t) == (b in t):
        raise ctx.error(f"give exactly one of {a} and {b}", a)
    return a if a in t else b


def bfunction(table: dict[str, Any] | None) -> Any:
    """The B-function a spec table names (default Beta ``B_1``)."""
    from .. import bfunctions as bf

    if table is None:
        return bf.beta(1, 1)
    t = table["type"]
    if t in ("beta", "rb"):
        return getattr(bf, t)(table.get("a", 1), table.get("b", table.get("a", 1)))
    if t == "trig":
        return bf.trig(table.get("order", 1))
    if t == "erb":
        return bf.erb(*(float(table.get(k, d)) for k, d in
                        (("gamma", 1.0), ("mu", 0.5), ("alpha", 1.0), ("beta", 1.0))))
    return bf.fabius()


# -- curves -------------------------------------------------------------------------------------
@register("curve", "line", {"from": POINT, "to": POINT, **TRANSFORM}, ("from", "to"),
          "the straight line between two points")
def _line(t: dict[str, Any], ctx: BuildContext) -> BSplineCurve:
    return _placed(BSplineCurve.line(_pts(t["from"]), _pts(t["to"])), t)


@register("curve", "bezier", {"poles": POINTS, "weights": {"type": "array", "items": NUM},
                              **INSERT_KNOTS, **TRANSFORM}, ("poles",),
          "a (rational) Bézier curve")
def _bezier(t: dict[str, Any], ctx: BuildContext) -> BSplineCurve:
    return _placed(BSplineCurve.bezier(_pts(t["poles"]), t.get("weights")), t)


@register("curve", "bspline", {
    "degree": {"type": "integer", "minimum": 1, "maximum": 25},
    "knots": {"type": "array", "items": NUM, "description": "the full knot vector"},
    "poles": POINTS, "weights": {"type": "array", "items": NUM},
    "periodic": {"type": "boolean"}, **INSERT_KNOTS, **TRANSFORM}, ("degree", "knots", "poles"),
    "a B-spline/NURBS curve from its degree, full knot vector and poles")
def _bspline(t: dict[str, Any], ctx: BuildContext) -> BSplineCurve:
    return _placed(BSplineCurve(t["degree"], t["knots"], _pts(t["poles"]), t.get("weights"),
                                periodic=t.get("periodic", False)), t)


def circular_arc(a: Any, m: Any, b: Any) -> BSplineCurve:
    """The exact circular arc from ``a`` through ``m`` to ``b`` as a rational quadratic
    B-spline: one segment per quarter turn or less, middle weights ``cos(Δθ / 2)`` (Piegl &
    Tiller, *The NURBS Book* (1997) §7.5, Algorithm A7.1).

    Raises:
        InputError: the three points are (nearly) collinear.
    """
    a, m, b = (np.asarray(p, dtype=float) for p in (a, m, b))
    u, v = m - a, b - a
    w = np.cross(u, v)
    ww = float(w @ w)
    size = max(float(np.linalg.norm(u)), float(np.linalg.norm(v)), 1e-300)
    if ww <= (1e-9 * size * size) ** 2:
        raise InputError("arc: the three points lie on a line; no circle passes through them")
    centre = a + ((u @ u) * np.cross(v, w) + (v @ v) * np.cross(w, u)) / (2.0 * ww)
    r = float(np.linalg.norm(a - centre))
    x = (a - centre) / r
    y = np.cross(w / math.sqrt(ww), x)  # a -> m -> b runs counter-clockwise about w
    d_b = b - centre
    theta = math.atan2(float(d_b @ y), float(d_b @ x)) % (2 * math.pi)
    nseg = max(1, math.ceil(theta / (math.pi / 2) - 1e-12))
    d = theta / nseg
    w1 = math.cos(d / 2)
    poles, weights = [a], [1.0]
    for i in range(nseg):
        t0, t1 = i * d, (i + 1) * d
        mid = (t0 + t1) / 2
        poles.append(centre + (r / w1) * (math.cos(mid) * x + math.sin(mid) * y))
        weights.append(w1)
        poles.append(centre + r * (math.cos(t1) * x + math.sin(t1) * y))
        weights.append(1.0)
    poles[-1] = b
    knots = [0.0] * 3 + [k / nseg for k in range(1, nseg) for _ in range(2)] + [1.0] * 3
    return BSplineCurve(2, knots, np.array(poles), np.array(weights))


@register("curve", "arc", {"start": POINT, "through": POINT, "end": POINT, **TRANSFORM},
          ("start", "through", "end"), "the exact circular arc through three points")
def _arc(t: dict[str, Any], ctx: BuildContext) -> BSplineCurve:
    return _placed(circular_arc(_pts(t["start"]), _pts(t["through"]), _pts(t["end"])), t)


@register("curve", "points", {"points": POINTS, "degree": {"type": "integer", "minimum": 1,
                                                            "maximum": 5}, **TRANSFORM},
          ("points",), "a B-spline interpolating points at chord-length parameters")
def _points(t: dict[str, Any], ctx: BuildContext) -> BSplineCurve:
    from scipy.interpolate import make_interp_spline

    P = _pts(t["points"])
    step = np.linalg.norm(np.diff(P, axis=0), axis=1)
    if np.any(step <= 0):
        raise InputError(f"points: point {int(np.argmin(step)) + 1} repeats the one before it")
    s = np.concatenate([[0.0], np.cumsum(step)]) / step.sum()
    k = min(int(t.get("degree", 3)), len(P) - 1)
    sp = make_interp_spline(s, P, k=k)
    return _placed(BSplineCurve(k, sp.t, sp.c), t)


@register("curve", "blend_join", {
    "first": POINTS, "second": POINTS, "shift": NUM, "bfunction": BFUNCTION, **TRANSFORM},
    ("first", "second", "shift"),
    "two Bézier curves joined by blending on their overlap (Lakså (7.16)), exact")
def _blend_join(t: dict[str, Any], ctx: BuildContext) -> BSplineCurve:
    from ..blending.curves import BlendingCurve

    first, second = np.asarray(t["first"], float), np.asarray(t["second"], float)
    c = BlendingCurve.join(first, second, float(t["shift"]), bfunction(t.get("bfunction")))
    return _placed(c.to_bspline().with_dim(3), t)


@register("curve", "file", {"file": {"type": "string"}, "index": {"type": "integer",
                                                                   "minimum": 0}},
          ("file",), "one curve of a BREP or STEP file (the first, or the one at index)")
def _file_curve(t: dict[str, Any], ctx: BuildContext) -> BSplineCurve:
    curves = _read_curves(ctx, t["file"], "file")
    i = t.get("index", 0)
    if i >= len(curves):
        raise ctx.error(f"{t['file']} holds {len(curves)} curves, no index {i}", "index")
    return curves[i]


def _read_curves(ctx: BuildContext, name: str, *key: Any) -> list[BSplineCurve]:
    from .. import occ

    path = ctx.file(name, *key)
    if path.suffix.lower() in (".step", ".stp"):
        from exporters import import_step

        return occ.curves_from(import_step(path))
    return occ.read_brep(path)


def _curve_list(ctx: BuildContext, ref: Any, key: str) -> list[BSplineCurve]:
    if isinstance(ref, dict):
        return _read_curves(ctx, ref["file"], key, "file")
    return [ctx.curve(n, key, i) for i, n in enumerate(ref)]


# -- surfaces -----------------------------------------------------------------------------------
@register("surface", "coons", {"curves": {**NAMES, "minItems": 4, "maxItems": 4}}, ("curves",),
          "the bilinear Coons patch of four curves forming a closed loop (Lakså (9.38))")
def _coons(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    from ..patches.coons import coons

    return coons(*(ctx.curve(n, "curves", i) for i, n in enumerate(t["curves"])))


@register("surface", "coons_g1", {
    "curves": {**NAMES, "minItems": 4, "maxItems": 4,
               "description": "the four boundary curves of the hole (any order and orientation)"},
    "neighbours": {**NAMES, "minItems": 4, "maxItems": 4,
                   "description": "per boundary curve, the surface the patch meets tangentially"},
    "twist_policy": {"enum": ["local", "strict", "average", "c", "g"]}},
    ("curves", "neighbours"),
    "a bicubic Coons patch bounded by four curves and tangent (G1) to the surfaces beside "
    "them (Lakså (2022) (9.39), cross-boundary derivatives from the neighbours)")
def _coons_g1(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    from ..patches.coons_g1 import coons_g1

    curves = [ctx.curve(n, "curves", i) for i, n in enumerate(t["curves"])]
    neighbours = [ctx.surface(n, "neighbours", i) for i, n in enumerate(t["neighbours"])]
    try:
        return coons_g1(curves, neighbours, twist_policy=t.get("twist_policy", "local"))
    except CadblendError as exc:
        raise ctx.error(f"coons_g1 failed: {exc}") from exc


@register("surface", "gordon", {"profiles": {"oneOf": [NAMES, FILE_REF]},
                                "guides": {"oneOf": [NAMES, FILE_REF]}},
          ("profiles", "guides"),
          "the Gordon surface of a curve network, inline or from BREP/STEP files "
          "(Lakså (9.41))")
def _gordon(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    from ..patches.gordon import gordon

    return gordon(_curve_list(ctx, t["profiles"], "profiles"),
                  _curve_list(ctx, t["guides"], "guides"))


@register("surface", "extrusion", {"curve": {"type": "string"}, "vector": POINT},
          ("curve", "vector"), "the exact surface a curve sweeps along a vector")
def _extrusion(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    c = ctx.curve(t["curve"], "curve")
    P = c.with_dim(3).poles
    d = _pts(t["vector"])
    w = None if c.weights is None else np.stack((c.weights, c.weights), axis=1)
    return BSplineSurface(c.degree, 1, c.knots, [0, 0, 1, 1], np.stack((P, P + d), axis=1), w,
                          periodic_u=c.periodic)


@register("surface", "bspline", {
    "degree_u": {"type": "integer", "minimum": 1, "maximum": 25},
    "degree_v": {"type": "integer", "minimum": 1, "maximum": 25},
    "knots_u": {"type": "array", "items": NUM}, "knots_v": {"type": "array", "items": NUM},
    "poles": {"type": "array", "items": POINTS},
    "weights": {"type": "array", "items": {"type": "array", "items": NUM}}},
    ("degree_u", "degree_v", "knots_u", "knots_v", "poles"),
    "a B-spline/NURBS surface from degrees, full knot vectors and a grid of poles")
def _bspline_surface(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    return BSplineSurface(t["degree_u"], t["degree_v"], t["knots_u"], t["knots_v"],
                          _pts(t["poles"]), t.get("weights"))


@register("surface", "torus", {"major_radius": {"type": "number", "exclusiveMinimum": 0},
                               "minor_radius": {"type": "number", "exclusiveMinimum": 0}},
          ("major_radius", "minor_radius"), "the exact NURBS torus about the z axis")
def _torus(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    from ..blending.surface_examples import nurbs_torus

    R, r = float(t["major_radius"]), float(t["minor_radius"])
    if r >= R:
        raise ctx.error(f"minor_radius {r:g} must be below major_radius {R:g}", "minor_radius")
    return nurbs_torus(R, r)


EDIT = {
    "type": "object", "additionalProperties": False, "required": ["vertex"],
    "properties": {"vertex": {"type": "array", "items": {"type": "integer"}, "minItems": 2,
                              "maxItems": 2},
                   "translate": POINT, "scale": NUM,
                   "rotate": {"type": "object", "additionalProperties": False,
                              "required": ["axis", "degrees"],
                              "properties": {"axis": POINT, "degrees": NUM}}},
}


@register("surface", "blending", {
    "surface": {"type": "string"},
    "vertices": {"type": "array", "items": {"type": "integer", "minimum": 2}, "minItems": 2,
                 "maxItems": 2},
    "bfunction": BFUNCTION, "edits": {"type": "array", "items": EDIT}},
    ("surface", "vertices"),
    "a blending surface whose local patches are the surface itself, then moved, rotated and "
    "scaled (Lakså §12.4), converted exactly where the B-function allows")
def _blending(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    from ..blending.surfaces import BlendingSurface

    phi = ctx.surface(t["surface"], "surface")
    nu, nv = t["vertices"]
    s = BlendingSurface.from_surface(phi, nu, nv, bfunction=bfunction(t.get("bfunction")))
    for i, e in enumerate(t.get("edits", [])):
        k, l = e["vertex"]
        if not (0 <= k < nu and 0 <= l < nv):
            raise ctx.error(f"vertex {[k, l]} is outside the {nu} x {nv} vertices",
                            "edits", i, "vertex")
        if "translate" in e:
            s = s.translate_local(k, l, _pts(e["translate"]))
        if "rotate" in e:
            s = s.rotate_local(k, l, _pts(e["rotate"]["axis"]),
                               math.radians(float(e["rotate"]["degrees"])))
        if "scale" in e:
            s = s.scale_local(k, l, float(e["scale"]))
    return s.to_bspline()


# -- irregular complexes (cadblend.PatchComplex) -------------------------------------------------
# A complex is a "surface" whose value is a PatchSet (several exact faces and the edges they
# share): the solids that take a surface name sew it with cadblend.occ.to_shell first.
@register("surface", "cylinder", {"radius": {"type": "number", "exclusiveMinimum": 0},
                                  "height": {"type": "number", "exclusiveMinimum": 0},
                                  "transposed": {"type": "boolean",
                                                 "description": "swap u and v (u along the "
                                                                "axis, v round it)"}},
          ("radius", "height"),
          "the exact NURBS cylinder about the z axis, z in [-height/2, height/2] "
          "(u round it, closed)")
def _cylinder(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    from ..blending.surface_examples import nurbs_cylinder

    c = nurbs_cylinder(float(t["radius"]), float(t["height"]))
    return c.transposed() if t.get("transposed", False) else c


VERTEX = {"type": "array", "items": {"type": "integer", "minimum": 0}, "minItems": 2,
          "maxItems": 2}
DIRECTION = {"enum": ["u", "v"]}
COMPLEX_OPS: dict[str, tuple[dict[str, Any], tuple[str, ...], str]] = {
    "double_knot": ({"direction": DIRECTION, "index": {"type": "integer", "minimum": 0}},
                    ("direction", "index"), "double a knot line (Lakså (12.34))"),
    "remove": ({"vertices": {"type": "array", "items": VERTEX, "minItems": 1},
                "direction": DIRECTION}, ("vertices",),
               "remove vertices (Lakså §12.6.2); a copy on a doubled line shares its partner"),
    "add_hole": ({"direction": DIRECTION, "line": {"type": "integer", "minimum": 0},
                  "span": {**VERTEX, "items": {"type": "integer"}}},
                 ("direction", "line", "span"),
                 "an untrimmed hole on a knot line between two vertices (Lakså Fig. 12.18)"),
    "translate": ({"vertex": VERTEX, "offset": POINT}, ("vertex", "offset"),
                  "move a vertex's local surface (and all that share it)"),
    "rotate": ({"vertex": VERTEX, "axis": POINT, "degrees": NUM, "radians": NUM,
                "about": {"oneOf": [{"enum": ["point", "origin"]}, POINT]}},
               ("vertex", "axis"),
               "rotate a vertex's local surface by degrees or radians about its point"),
    "scale": ({"vertex": VERTEX, "factor": {"type": "number", "exclusiveMinimum": 0},
               "about": {"oneOf": [{"enum": ["point", "origin"]}, POINT]}},
              ("vertex", "factor"), "scale a vertex's local surface about its point"),
}


def operation_schema(ops: Mapping[str, tuple[Mapping[str, Any], tuple[str, ...], str]]
                     ) -> dict[str, Any]:
    """The schema of one entry of an ``operations`` list: ``op`` names one of ``ops``
    (``name -> (properties, required, description)``), whose keys it then allows."""
    return {
        "type": "object", "required": ["op"],
        "properties": {"op": {"enum": list(ops), "description": "the operation"}},
        "allOf": [{"if": {"properties": {"op": {"const": name}}, "required": ["op"]},
                   "then": {"description": doc, "properties": {"op": {"const": name}, **props},
                            "required": ["op", *req], "additionalProperties": False}}
                  for name, (props, req, doc) in ops.items()],
    }


COMPLEX_OP = operation_schema(COMPLEX_OPS)
KNOTS = {"type": "array", "items": NUM, "minItems": 3,
         "description": "the blending knot vector (vertex k sits at knots[k + 1])"}


@register("surface", "complex", {
    "surface": {"type": "string", "description": "the base surface φ (a B-spline/NURBS)"},
    "vertices": {"type": "array", "items": {"type": "integer", "minimum": 2}, "minItems": 2,
                 "maxItems": 2},
    "knots_u": KNOTS, "knots_v": KNOTS,
    "closed": {"type": "array", "items": {"type": "boolean"}, "minItems": 2, "maxItems": 2},
    "bfunction": BFUNCTION, "operations": {"type": "array", "items": COMPLEX_OP},
    "local": {"enum": ["surface", "hermite"],
              "description": "local surfaces: the surface itself (default, Lakså §12.4) or "
                             "Bézier patches interpolating its derivatives at the vertices "
                             "(Hermite, Lakså §12.3.1)"},
    "degree": {"type": "integer", "minimum": 1, "maximum": 5,
               "description": "degree of the Hermite local patches (default 2)"}},
    ("surface",),
    "an irregular grid of blending patches on a surface (Lakså §12.6): knot lines doubled, "
    "vertices removed, holes opened, local surfaces moved; exact NURBS faces sewn as a shell")
def _complex(t: dict[str, Any], ctx: BuildContext) -> Any:
    from ..blending.patch_complex import PatchComplex
    from ..blending.surfaces import BlendingSurface

    phi = ctx.surface(t["surface"], "surface")
    if not isinstance(phi, BSplineSurface):
        raise ctx.error(f"surface {t['surface']!r} is not one B-spline/NURBS surface", "surface")
    nu, nv = t.get("vertices", (None, None))
    if nu is None and not ("knots_u" in t and "knots_v" in t):
        raise ctx.error("give vertices = [n_u, n_v] or both knots_u and knots_v", "vertices")
    closed = tuple(t["closed"]) if "closed" in t else None
    if "degree" in t and t.get("local") != "hermite":
        raise ctx.error("degree is the degree of Hermite local patches: give local = "
                        "\"hermite\" with it", "degree")
    kw = {"knots_u": t.get("knots_u"), "knots_v": t.get("knots_v"), "closed": closed}
    if t.get("local") == "hermite":
        s = BlendingSurface.hermite(phi, nu, nv, degree=int(t.get("degree", 2)),
                                    bfunction=(bfunction(t["bfunction"]) if "bfunction" in t
                                               else None), **kw)
    else:
        s = BlendingSurface.from_surface(phi, nu, nv, bfunction=bfunction(t.get("bfunction")),
                                         **kw)
    cx = PatchComplex(s)
    for i, op in enumerate(t.get("operations", [])):
        name = op["op"]
        shape = cx.shape
        for key, vs in (("vertex", [op["vertex"]] if "vertex" in op else []),
                        ("vertices", op.get("vertices", []))):
            bad = [list(w) for w in vs if not (w[0] < shape[0] and w[1] < shape[1])]
            if bad:
                raise ctx.error(f"{name}: vertex {bad[0]} is outside the {shape[0]} x "
                                f"{shape[1]} vertices of the complex here (indices from 0)",
                                "operations", i, key)
        try:
            _complex_op(cx, name, op)
        except CadblendError as exc:
            raise ctx.error(f"{name} failed: {exc}", "operations", i) from exc
    return cx.to_patchset()


def _complex_op(cx: Any, name: str, op: dict[str, Any]) -> None:
    v = tuple(op["vertex"]) if "vertex" in op else None
    about = op.get("about", "point")
    about = about if isinstance(about, str) else _pts(about)
    if name == "double_knot":
        cx.double_knot(op["direction"], op["index"])
    elif name == "remove":
        cx.remove([tuple(w) for w in op["vertices"]], op.get("direction"))
    elif name == "add_hole":
        cx.add_hole(op["direction"], op["line"], tuple(op["span"]))
    elif name == "translate":
        cx.translate_local(v, _pts(op["offset"]))
    elif name == "rotate":
        cx.rotate_local(v, _pts(op["axis"]), radians_of(op), about=about)
    else:
        cx.scale_local(v, float(op["factor"]), about=about)


def _sheet(obj: Any, face: bool = True) -> Any:
    """The sewn shell of a patch set (a complex, :func:`cadblend.occ.to_shell`: its free edges
    are exactly the unshared ones), else the face of one surface (or the surface itself)."""
    from .. import occ

    if isinstance(obj, PatchSet):
        return occ.to_shell(obj)
    return occ.to_face(obj) if face else obj


def _one_surface(ctx: BuildContext, name: str, *key: Any) -> Any:
    """The surface ``name``; a complex (a patch set) is refused with the solids that take it."""
    s = ctx.surface(name, *key)
    if isinstance(s, PatchSet):
        raise ctx.error(f"surface {name!r} is a complex of {len(s)} faces; make its solid with "
                        "type = \"thicken\", \"capped\", \"closed\" or \"sewn\"", *key)
    return s


# -- scattered data -----------------------------------------------------------------------------
POINTS_2D = {"type": "array", "items": {"type": "array", "items": NUM, "minItems": 2,
                                        "maxItems": 2}, "minItems": 3}


def _scattered_of(t: dict[str, Any]) -> Any:
    """The ``cb.scattered`` interpolant a ``scattered`` table describes."""
    from ..patches.goodman_said import scattered

    grads = t.get("gradients")
    return scattered(np.asarray(t["points"], dtype=float), np.asarray(t["values"], dtype=float),
                     None if grads is None else np.asarray(grads, dtype=float))


@register("surface", "scattered", {
    "points": {**POINTS_2D, "description": "the sites (x, y)"},
    "values": {"type": "array", "items": NUM, "minItems": 3, "description": "z at each site"},
    "gradients": {"type": "array", "items": {"type": "array", "items": NUM, "minItems": 2,
                                             "maxItems": 2},
                  "description": "(dz/dx, dz/dy) at each site (default: estimated)"}},
    ("points", "values"),
    "the Goodman-Said C1 interpolant of scattered data on their Delaunay triangulation "
    "(Goodman & Said (1991)), as its exact rational faces (a set of patches)")
def _scattered(t: dict[str, Any], ctx: BuildContext) -> PatchSet:
    n = len(t["points"])
    for key in ("values", "gradients"):
        if key in t and len(t[key]) != n:
            raise ctx.error(f"{n} points need {n} {key}, got {len(t[key])}", key)
    return _scattered_of(t).to_patchset()


# -- low-rank fills of four boundary curves -----------------------------------------------------
LOWRANK_METHODS = ("coons", "laplacian", "biharmonic", "ar5i", "cr2i")


@register("surface", "lowrank", {
    "curves": {**NAMES, "minItems": 4, "maxItems": 4,
               "description": "four polynomial B-spline curves forming a closed loop"},
    "method": {"enum": list(LOWRANK_METHODS)},
    "rotate_degrees": {"type": "number", "description": "CR2I: rotate the data by this angle "
                                                        "first (Jüttler & Mokriš (2017) §4)"},
    "rotate": {"enum": ["auto"], "description": "CR2I: the angle of best corner conditioning"},
    "ar5i": {"enum": ["auto", "planar", "simplex", "lift4"], "description": "AR5I's frame"},
    **TRANSFORM},
    ("curves", "method"),
    "the surface of four boundary curves on their tensor basis by a low-rank method "
    "(Jüttler & Mokriš (2017): CR2I, AR5I) or a comparison net (Coons, Laplacian, biharmonic); "
    "a boundary in the plane z = 0 is filled as planar data")
def _lowrank(t: dict[str, Any], ctx: BuildContext) -> BSplineSurface:
    from ..patches import lowrank
    from ..patches.coons import coons

    curves = [ctx.curve(n, "curves", i) for i, n in enumerate(t["curves"])]
    planar = all(c.dim == 3 and np.all(c.poles[:, 2] == 0.0) for c in curves)
    if planar:
        curves = [c.with_dim(2) for c in curves]
    method = t["method"]
    if method != "cr2i" and ("rotate" in t or "rotate_degrees" in t):
        raise ctx.error("rotate/rotate_degrees are CR2I's options", "method")
    if method != "ar5i" and "ar5i" in t:
        raise ctx.error("ar5i is AR5I's option", "method")
    if method == "cr2i":
        if "rotate" in t and "rotate_degrees" in t:
            raise ctx.error("give one of rotate and rotate_degrees", "rotate")
        phi: Any = t.get("rotate", math.radians(float(t.get("rotate_degrees", 0.0))))
        s = lowrank.cr2i(*curves, rotate=phi)
    elif method == "ar5i":
        s = lowrank.ar5i(*curves, method=t.get("ar5i", "auto"))
    elif method == "coons":
        s = coons(*curves)
    else:
        s = getattr(lowrank, method)(*curves)
    if planar:
        P = np.concatenate([s.poles[..., :2], np.zeros(s.poles.shape[:2] + (1,))], axis=2)
        s = BSplineSurface(s.degree_u, s.degree_v, s.knots_u, s.knots_v, P, s.weights,
                           fidelity=s.fidelity)
    return _placed(s, t)


# -- solids -------------------------------------------------------------------------------------
@register("solid", "extrude", {"curve": {"type": "string"}, "vector": POINT},
          ("curve", "vector"),
          "the planar face bounded by a closed plane curve, extruded along a vector (a prism)")
def _extrude(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ

    curve = ctx.curve(t["curve"], "curve")
    ctx.fidelity = curve.fidelity
    return occ.extrude(occ.planar_face(curve), _pts(t["vector"]))


@register("solid", "pipe", {"curve": {"type": "string"},
                            "radius": {"type": "number", "exclusiveMinimum": 0},
                            "binormal": {**POINT, "description": "a fixed binormal direction "
                                                                 "(for a planar spine: its "
                                                                 "plane's normal)"}},
          ("curve", "radius"),
          "a tube of circular cross-section swept along a curve (OpenCascade's sweep, an "
          "approximation: its distance from the exact tube is measured)")
def _pipe(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ
    from ..nurbs import Fidelity

    b, r = t.get("binormal"), float(t["radius"])
    spine = ctx.curve(t["curve"], "curve")
    solid, dev = occ.pipe(spine, r, binormal=None if b is None else tuple(_pts(b)), report=True)
    ctx.fidelity = Fidelity(False, dev, dict(spine.fidelity.continuity),
                            f"OpenCascade sweep of radius {r:g}: {dev:.3g} from the exact tube "
                            "(measured on a 17 x 2001 grid of its face)")
    return solid


@register("solid", "faces", {"surfaces": {**NAMES, "minItems": 1}}, ("surfaces",),
          "open surfaces side by side as faces of one compound (a sheet, not a solid: for "
          "panels and comparisons; STEP keeps every face exact)")
def _faces_output(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ

    return occ.compat.make_compound([occ.to_face(s) for s in _faces(ctx, t["surfaces"])])


@register("solid", "thicken", {"surface": {"type": "string"},
                               "thickness": {"type": "number"}}, ("surface", "thickness"),
          "an open surface thickened along its normal")
def _thicken(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ

    return occ.thicken(_sheet(ctx.surface(t["surface"], "surface")), float(t["thickness"]))


@register("solid", "terrain", {"surface": {"type": "string"},
                               "base": {"type": "number",
                                        "description": "height of the base plane (default: "
                                                       "below the lowest point)"}},
          ("surface",),
          "the block between a scattered-data surface and a horizontal base plane")
def _terrain(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ

    name = t["surface"]
    table = ctx.spec.data.get("surfaces", {}).get(name, {})
    if table.get("type") != "scattered":
        raise ctx.error(f"{name!r} is not a scattered surface (a terrain needs one)", "surface")
    return occ.terrain_solid(_scattered_of(table), t.get("base"),
                             patchset=ctx.surface(name, "surface"))


@register("solid", "capped", {"surface": {"type": "string"}}, ("surface",),
          "a tube-like surface with planar caps on its open ends")
def _capped(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ

    return occ.capped_solid(_sheet(ctx.surface(t["surface"], "surface"), face=False))


@register("solid", "closed", {"surfaces": {**NAMES, "minItems": 1,
                                           "description": "surfaces by name (a set of "
                                                          "patches gives all its faces)"}},
          ("surfaces",), "surfaces that close up, sewn into one solid")
def _closed(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ

    return occ.make_solid(occ.sew(_faces(ctx, t["surfaces"]), closed=True))


@register("solid", "blend", {"surface": {"type": "string"},
                             "surfaces": {**NAMES, "minItems": 1,
                                          "description": "or several: one solid each, in one "
                                                         "compound"},
                             "thickness": {"type": "number", "exclusiveMinimum": 0}},
          (), "one face made a solid: closed as it is, capped, or thickened (or several faces, "
              "one solid each)")
def _blend(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ

    one = exactly_one(t, ctx, "surface", "surfaces") == "surface"
    names = [(t["surface"], ("surface",))] if one else [
        (n, ("surfaces", i)) for i, n in enumerate(t["surfaces"])]
    solids = [occ.blend_solid(_one_surface(ctx, n, *key), thickness=t.get("thickness"))
              for n, key in names]
    return solids[0] if one else occ.compat.make_compound(solids)


# -- N-sided fills and sewn solids --------------------------------------------------------------
# A ``fill`` surface is a PatchSet of N quads stored under one name. Where a list of surfaces is
# expected (``sewn``), the name stands for all its quads; ``"name[k]"`` names quad ``k`` alone,
# which is how a fill (or any PatchSet) serves as one neighbour of another fill.
_QUAD = re.compile(r"^(.*)\[(\d+)\]$")


def _surface_ref(ctx: BuildContext, ref: str, *key: Any) -> Any:
    """The surface ``ref`` names: a surface, a whole PatchSet, or quad ``k`` of ``"name[k]"``."""
    m = _QUAD.match(ref)
    if m is None:
        return ctx.surface(ref, *key)
    s, k = ctx.surface(m.group(1), *key), int(m.group(2))
    if not isinstance(s, PatchSet):
        raise ctx.error(f"{m.group(1)!r} is one surface, not a set of patches; drop the [{k}]",
                        *key)
    if k >= len(s):
        raise ctx.error(f"{m.group(1)!r} has {len(s)} patches, no patch [{k}]", *key)
    return s[k]


def _faces(ctx: BuildContext, names: list[str]) -> list[Any]:
    """The surfaces a list of names gives: a set of patches stands for all its faces."""
    faces: list[Any] = []
    for i, n in enumerate(names):
        s = _surface_ref(ctx, n, "surfaces", i)
        faces.extend(s if isinstance(s, PatchSet) else [s])
    return faces


@register("surface", "fill", {
    "boundary": {**NAMES, "minItems": 3, "maxItems": 6,
                 "description": "the curves of the hole's boundary loop (any order and "
                                "orientation)"},
    "neighbours": {**NAMES, "minItems": 3, "maxItems": 6,
                   "description": "per boundary curve, the surface the fill meets tangentially "
                                  "there (a name, or name[k] for patch k of a fill)"},
    "continuity": {"enum": ["G1", "G2"]},
    "twist_policy": {"enum": ["average", "strict"]}},
    ("boundary", "neighbours"),
    "an N-sided hole (N = 3..6) closed by N exact B-spline quads meeting at a centre, G1 to "
    "the neighbours (Lakså (2022) ch. 14, extended to N sides); the name stands for all quads, "
    "name[k] for quad k")
def _fill(t: dict[str, Any], ctx: BuildContext) -> PatchSet:
    from ..patches.fill import fill

    boundary = [ctx.curve(n, "boundary", i) for i, n in enumerate(t["boundary"])]
    neighbours = []
    for i, n in enumerate(t["neighbours"]):
        s = _surface_ref(ctx, n, "neighbours", i)
        if isinstance(s, PatchSet):
            raise ctx.error(f"{n!r} is a set of {len(s)} patches; a neighbour is one surface, "
                            f"name it as {n}[k]", "neighbours", i)
        neighbours.append(s)
    if len(neighbours) != len(boundary):
        raise ctx.error(f"{len(boundary)} boundary curves need {len(boundary)} neighbours, got "
                        f"{len(neighbours)}", "neighbours")
    return fill(boundary, neighbours, t.get("continuity", "G1"),
                twist_policy=t.get("twist_policy", "average"))


@register("solid", "sewn", {
    "surfaces": {**NAMES, "minItems": 1,
                 "description": "surfaces by name (a fill's name gives all its quads, name[k] "
                                "one of them)"},
    "planar": {"type": "array", "items": {"type": "array", "items": {"type": "string"},
                                          "minItems": 1},
               "description": "planar faces, each bounded by a closed loop of named curves"}},
    ("surfaces",),
    "surfaces, fills and planar faces bounded by named curves, sewn into one closed solid")
def _sewn(t: dict[str, Any], ctx: BuildContext) -> Any:
    from .. import occ

    faces = _faces(ctx, t["surfaces"])
    for i, loop in enumerate(t.get("planar", [])):
        curves = [ctx.curve(n, "planar", i, j) for j, n in enumerate(loop)]
        try:
            faces.append(occ.planar_face(curves))
        except CadblendError as exc:
            raise ctx.error(f"planar face {i} failed: {exc}", "planar", i) from exc
    return occ.make_solid(occ.sew(faces, closed=True))
