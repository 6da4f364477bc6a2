"""Measured deviations of the patch constructions: what their fidelity reports, never assumed.

One module for what the Coons and Gordon constructions measure on their finished surfaces:

* the surface against the construction's own formula on a parameter grid
  (:func:`formula_deviation`);
* the surface along its edges against boundary data — values, or cross-boundary derivatives
  (:func:`edge_deviation`, :func:`patch_deviation`);
* the surface along iso-lines against a family of curves, on dense span-wise samples with the
  largest maxima refined (:func:`family_deviation`, the Gordon network curves);
* the angle between the normals of a patch and of a neighbouring surface along a seam
  (:func:`edge_normal_angles`, :func:`seam_angle`), through closest points
  (:func:`project_to_surface`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .._inputs import as_surface
from ..errors import CompatibilityError, GeometryError, InputError
from ..nurbs import BSplineCurve, BSplineSurface
from ..nurbs.stacked import stacked_derivatives
from .spline_space import SplineSpace

__all__ = [
    "EDGES",
    "max_distance",
    "edge_params",
    "formula_deviation",
    "edge_deviation",
    "patch_deviation",
    "family_deviation",
    "project_to_surface",
    "project_to_surfaces",
    "lies_on",
    "lie_on",
    "unit_normals",
    "angles_deg",
    "edge_normal_angles",
    "seam_angle",
    "check_regular",
]

#: The four edges of a patch: ``"u0"`` is ``u = u_min`` (v varies), ``"v1"`` is ``v = v_max``.
EDGES = ("u0", "u1", "v0", "v1")

Curve = Callable[[np.ndarray], np.ndarray]

#: up to this many points a projection evaluates through the basis functions, not power tables
_FEW_POINTS = 200


def max_distance(a: np.ndarray, b: np.ndarray) -> float:
    """The largest distance between corresponding rows of two point arrays."""
    return float(np.max(np.linalg.norm(a - b, axis=1)))


def edge_params(
    edge: str, t: np.ndarray, domain: tuple[tuple[float, float], tuple[float, float]] = (
        (0.0, 1.0), (0.0, 1.0))
) -> tuple[np.ndarray, np.ndarray]:
    """``(u, v)`` along a patch edge at the unit parameters ``t`` in [0, 1]."""
    if edge not in EDGES:
        raise InputError(f"edge must be 'u0', 'u1', 'v0' or 'v1', got {edge!r}")
    (a, b), (c, d) = domain
    t = np.asarray(t, dtype=float)
    if edge[0] == "u":
        return np.full_like(t, a if edge == "u0" else b), c + (d - c) * t
    return a + (b - a) * t, np.full_like(t, c if edge == "v0" else d)


def formula_deviation(
    surface: BSplineSurface,
    reference: Callable[[np.ndarray, np.ndarray], np.ndarray],
    su: np.ndarray,
    sv: np.ndarray,
) -> float:
    """The largest distance between the surface and ``reference(u, v)`` on the grid
    ``su x sv``."""
    uu, vv = (x.ravel() for x in np.meshgrid(su, sv, indexing="ij"))
    return max_distance(surface.evaluate(uu, vv), reference(uu, vv))


def edge_deviation(
    surface: BSplineSurface, data: Mapping[str, Curve], t: np.ndarray, derivative: int = 0
) -> dict[str, float]:
    """Per edge of ``data`` (``{"u0": f, ...}``, ``f`` a function of the unit edge parameter):
    the largest distance between ``f(t)`` and the surface along that edge (``derivative=0``), or
    its cross-boundary derivative (``derivative=1``: ``S_u`` on ``u`` edges, ``S_v`` on ``v``
    edges)."""
    out = {}
    for edge, f in data.items():
        uu, vv = edge_params(edge, t)
        du, dv = (derivative, 0) if edge[0] == "u" else (0, derivative)
        out[edge] = max_distance(surface.evaluate(uu, vv, du=du, dv=dv), f(t))
    return out


def patch_deviation(
    surface: BSplineSurface,
    reference: Callable[[np.ndarray, np.ndarray], np.ndarray],
    boundaries: Mapping[str, Curve],
    su: np.ndarray,
    sv: np.ndarray | None = None,
    samples: int = 201,
) -> tuple[float, float]:
    """``(from the formula on the grid su x sv, from the boundaries at `samples` points each)``
    for a patch bounded by curves (Coons)."""
    formula = formula_deviation(surface, reference, su, su if sv is None else sv)
    t = np.linspace(0.0, 1.0, samples)
    return formula, max(edge_deviation(surface, boundaries, t).values())


# ------------------------------------------------------------------------------------------------
# a family of curves along iso-lines (Gordon networks)
# ------------------------------------------------------------------------------------------------


def family_deviation(
    surface: BSplineSurface,
    along: str,
    other: np.ndarray,
    curves: Sequence[Curve],
    maps: Sequence[Callable[[np.ndarray], np.ndarray] | None],
    knots: Sequence[np.ndarray],
) -> np.ndarray:
    """Largest distance between each curve and the surface along its iso-line.

    Curve ``k`` is compared with the iso-line at ``other[k]`` in the other parameter:
    ``max_x |S(x, other[k]) - c_k(φ_k(x))|`` (``along="u"``; ``φ_k = maps[k]``, None for the
    identity) on dense samples (every span of the surface and of the input — ``knots[k]``, its
    knots in the surface's parameter — with ``2p + 3`` points each), the three largest maxima
    refined by parabolic interpolation. The iso-curves are taken from the surface's poles
    (exact), so this measures the finished surface and bounds the distance from each curve to
    it from above. All iso-curves are evaluated in one vectorised pass."""
    if along == "u":
        t, p, to, po, P = surface.knots_u, surface.degree_u, surface.knots_v, surface.degree_v, \
            surface.poles
    else:
        t, p, to, po, P = surface.knots_v, surface.degree_v, surface.knots_u, surface.degree_u, \
            surface.poles.transpose(1, 0, 2)
    Bo = SplineSpace(to, po).design(np.clip(other, 0.0, 1.0))  # (m, n_other)
    iso = np.einsum("ib,abd->iad", Bo, P)  # poles of the iso-curves (m, n, dim)
    space = SplineSpace(t, p)
    br = np.unique(t)
    q = 2 * p + 3
    s = np.arange(q) / q
    base = np.concatenate(((br[:-1, None] + np.diff(br)[:, None] * s[None, :]).ravel(), [1.0]))
    m = len(curves)
    xs = []
    for k in range(m):
        kx = np.concatenate(([0.0], knots[k], [1.0]))  # the input's own spans
        xs.append(np.unique(np.concatenate((base, kx, 0.5 * (kx[:-1] + kx[1:])))))
    sizes = np.array([x.size for x in xs])
    owner = np.repeat(np.arange(m), sizes)
    x = np.concatenate(xs)

    def inputs(xx: np.ndarray, own: np.ndarray) -> np.ndarray:
        out = np.empty((xx.size, P.shape[2]))
        cuts = np.searchsorted(own, np.arange(m + 1))
        for k in range(m):
            a, b = cuts[k], cuts[k + 1]
            phi = maps[k]
            z = xx[a:b]
            out[a:b] = curves[k](z if phi is None else phi(z))
        return out

    e = np.linalg.norm(space.evaluate_many(x, owner, iso) - inputs(x, owner), axis=1)
    starts = np.concatenate(([0], np.cumsum(sizes)))
    devs = np.zeros(m)
    zs = []
    for k in range(m):
        ek, xk = e[starts[k] : starts[k + 1]], xs[k]
        devs[k] = ek.max()
        # refine the three largest sampled maxima: the parabola through each and its
        # neighbours, and the two half-way points
        top = np.argsort(ek)[-3:]
        a, b = np.maximum(top - 1, 0), np.minimum(top + 1, xk.size - 1)
        xa, xb, xc = xk[a], xk[top], xk[b]
        ea, eb, ec = ek[a], ek[top], ek[b]
        num = (xb - xa) ** 2 * (eb - ec) - (xb - xc) ** 2 * (eb - ea)
        den = (xb - xa) * (eb - ec) - (xb - xc) * (eb - ea)
        with np.errstate(divide="ignore", invalid="ignore"):
            vert = xb - 0.5 * num / den
        vert = np.where(np.isfinite(vert), np.clip(vert, xa, xc), xb)
        zs.append(np.concatenate((vert, 0.5 * (xa + xb), 0.5 * (xb + xc))))
    z = np.concatenate(zs)
    zo = np.repeat(np.arange(m), [v.size for v in zs])
    ez = np.linalg.norm(space.evaluate_many(z, zo, iso) - inputs(z, zo), axis=1)
    np.maximum.at(devs, zo, ez)
    return devs


# ------------------------------------------------------------------------------------------------
# closest points and normal angles along seams
# ------------------------------------------------------------------------------------------------


def _grid_start(surface: BSplineSurface, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start parameters for :func:`project_to_surface`: the nearest point of a sample grid,
    moved to the minimum of the quadratic through the squared distances at it and its eight
    grid neighbours (a finite-difference Newton step, kept within one grid cell, taken only
    where that quadratic is convex). Coordinates are taken relative to the grid's centre so
    that the squared distances keep their digits far from the origin."""
    (u0, u1), (v0, v1) = surface.domain
    nu = int(np.clip(4 * (surface.nu - surface.degree_u) + 1, 33, 129))
    nv = int(np.clip(4 * (surface.nv - surface.degree_v) + 1, 33, 129))
    su, sv = np.linspace(u0, u1, nu), np.linspace(v0, v1, nv)
    G = surface.evaluate_grid(su, sv).reshape(-1, surface.dim)
    centre = G.mean(axis=0)
    G = G - centre
    q = p - centre
    # |q - G|^2 up to the per-point constant |q|^2, which neither the argmin nor the
    # differences below need
    d2 = q @ G.T
    d2 *= -2.0
    d2 += np.einsum("ij,ij->i", G, G)[None, :]
    k = np.argmin(d2, axis=1)
    i, j = k // nv, k % nv
    ic, jc = np.clip(i, 1, nu - 2), np.clip(j, 1, nv - 2)
    rows = np.arange(p.shape[0])[:, None, None]
    f = d2.reshape(-1, nu, nv)[rows, ic[:, None, None] + _NB[:, None],
                                jc[:, None, None] + _NB[None, :]]  # (m, 3, 3)
    fu = 0.5 * (f[:, 2, 1] - f[:, 0, 1])
    fv = 0.5 * (f[:, 1, 2] - f[:, 1, 0])
    fuu = f[:, 2, 1] - 2.0 * f[:, 1, 1] + f[:, 0, 1]
    fvv = f[:, 1, 2] - 2.0 * f[:, 1, 1] + f[:, 1, 0]
    fuv = 0.25 * (f[:, 2, 2] - f[:, 2, 0] - f[:, 0, 2] + f[:, 0, 0])
    det = fuu * fvv - fuv * fuv
    ok = (fuu > 0) & (det > 1e-12 * fuu * fvv)
    det = np.where(ok, det, 1.0)
    x = np.where(ok, -(fvv * fu - fuv * fv) / det, i - ic)
    y = np.where(ok, -(fuu * fv - fuv * fu) / det, j - jc)
    far = (np.abs(x) > 1.0) | (np.abs(y) > 1.0)  # outside the fitted cell: the grid point
    x, y = np.where(far, i - ic, x), np.where(far, j - jc, y)
    hu, hv = (u1 - u0) / (nu - 1), (v1 - v0) / (nv - 1)
    u = np.clip(u0 + (ic + x) * hu, u0, u1)
    v = np.clip(v0 + (jc + y) * hv, v0, v1)
    return u, v


_NB = np.arange(-1, 2)


def _newton(derivs: Callable[[np.ndarray, np.ndarray], np.ndarray], p: np.ndarray,
            u: np.ndarray, v: np.ndarray, bounds: tuple[Any, Any, Any, Any], done: Any
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Vectorised Newton on ``|S(u, v) - p|^2`` (Gauss-Newton where the Hessian is not positive
    definite), clamped to the domain ``bounds = (u0, u1, v0, v1)`` (scalars or per point);
    ``derivs(u, v)`` gives the derivative table ``D[k, l]`` (``k + l <= 2``) at the points;
    stops when every step is below ``done`` (scalar or per point) or is foreseen to be.

    Returns ``(u, v, D, settled)``: ``D`` the last table evaluated; ``settled`` when the last
    step was below ``done`` everywhere, so that ``D`` is the table at ``(u, v)`` to round-off."""
    u0, u1, v0, v1 = bounds
    last = None
    for _ in range(40):
        D = derivs(u, v)
        r = D[0, 0] - p
        Su, Sv = D[1, 0], D[0, 1]
        g1, g2 = np.sum(r * Su, 1), np.sum(r * Sv, 1)
        a = np.sum(Su * Su, 1)
        b = np.sum(Su * Sv, 1)
        c = np.sum(Sv * Sv, 1)
        a2 = a + np.sum(r * D[2, 0], 1)
        b2 = b + np.sum(r * D[1, 1], 1)
        c2 = c + np.sum(r * D[0, 2], 1)
        det2 = a2 * c2 - b2 * b2
        newton = (det2 > 1e-14 * (a * c + 1e-300)) & (a2 > 0)
        A, B, C = np.where(newton, a2, a), np.where(newton, b2, b), np.where(newton, c2, c)
        det = A * C - B * B
        det = np.where(np.abs(det) < 1e-300, 1e-300, det)
        du = -(C * g1 - B * g2) / det
        dv = -(A * g2 - B * g1) / det
        un = np.clip(u + du, u0, u1)
        vn = np.clip(v + dv, v0, v1)
        step = np.maximum(np.abs(un - u), np.abs(vn - v))
        u, v = un, vn
        if np.all(step <= done):
            return u, v, D, True
        # the next step, foreseen from the contraction of this one against the last (an upper
        # bound for Newton's quadratic convergence, exact for a linear one): below the
        # threshold everywhere, the iterate is already converged to round-off
        if last is not None:
            ratio = step / np.maximum(np.maximum(last, step), 1e-300)
            if float(np.max(ratio)) <= 0.1 and np.all(step * ratio <= 0.5 * done):
                break
        last = step
    return u, v, D, False


def project_to_surface(
    surface: BSplineSurface, points: np.ndarray, guess: tuple[np.ndarray, np.ndarray] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closest points on a surface (vectorised Newton on ``|S(u, v) - p|^2``, clamped to the
    domain, started from the nearest point of a sample grid or from ``guess``).

    Returns:
        ``(u, v, distance)``, arrays of the number of points.
    """
    p = np.asarray(points, dtype=float).reshape(-1, surface.dim)
    (u0, u1), (v0, v1) = surface.domain
    if guess is None:
        u, v = _grid_start(surface, p)
    else:
        u, v = (np.asarray(g, dtype=float).copy() for g in guess)
    # a few points (one edge's samples): the basis functions are cheaper than building the
    # power tables of the nine partial derivatives
    few = p.shape[0] <= _FEW_POINTS

    def derivs(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        if few:
            return surface.reference_derivatives(np.clip(u, u0, u1), np.clip(v, v0, v1), 2, 2,
                                                 total=2)
        return surface.derivatives(u, v, 2)

    u, v, _, _ = _newton(derivs, p, u, v, (u0, u1, v0, v1), 1e-15 * max(u1 - u0, v1 - v0))
    dist = np.linalg.norm(surface.evaluate(u, v) - p, axis=1)
    return u, v, dist


def project_to_surfaces(
    surfaces: Sequence[BSplineSurface], points: np.ndarray,
    guess: tuple[np.ndarray, np.ndarray] | None = None, jets: bool = False,
) -> tuple[np.ndarray, ...]:
    """:func:`project_to_surface` of the points ``points[q]`` on ``surfaces[q]`` for several
    surfaces at once (``points``: ``(len(surfaces), m, dim)``; ``guess``: two ``(len(surfaces),
    m)`` arrays): one Newton iteration for all of them, each step one stacked evaluation of the
    surfaces that share their spaces (:func:`~cadblend.nurbs.stacked.stacked_derivatives`).

    Returns:
        ``(u, v, distance)``, arrays ``(len(surfaces), m)``; with ``jets`` also the derivative
        table ``D[k, l]`` (``k + l <= 2``, ``(3, 3, len(surfaces) * m, dim)``) at the closest
        points (the last Newton step's when it settled there, else evaluated again).
    """
    Q = len(surfaces)
    p = np.asarray(points, dtype=float)
    m = p.shape[1]
    if guess is None:
        starts = [_grid_start(S, P) for S, P in zip(surfaces, p, strict=True)]
        u, v = np.stack([x[0] for x in starts]), np.stack([x[1] for x in starts])
    else:
        u, v = (np.asarray(g, dtype=float).reshape(Q, m) for g in guess)
    dom = np.array([[*S.domain[0], *S.domain[1]] for S in surfaces])  # (Q, 4)
    bounds = tuple(np.repeat(dom[:, i], m) for i in range(4))
    done = np.repeat(1e-15 * np.maximum(dom[:, 1] - dom[:, 0], dom[:, 3] - dom[:, 2]), m)

    def derivs(u: np.ndarray, v: np.ndarray) -> np.ndarray:
        return stacked_derivatives(surfaces, u.reshape(Q, m), v.reshape(Q, m), 2)

    pf = p.reshape(Q * m, -1)
    u, v, D, settled = _newton(derivs, pf, u.ravel(), v.ravel(), bounds, done)
    if not settled:
        D = derivs(u, v) if jets else stacked_derivatives(surfaces, u.reshape(Q, m),
                                                          v.reshape(Q, m), 0)
    dist = np.linalg.norm(D[0, 0] - pf, axis=1).reshape(Q, m)
    u, v = u.reshape(Q, m), v.reshape(Q, m)
    return (u, v, dist, D) if jets else (u, v, dist)


def lies_on(
    curve: BSplineCurve, surface: BSplineSurface, t: np.ndarray, tol: float, what: str, hint: str
) -> tuple[np.ndarray, np.ndarray]:
    """The parameters ``(u, v)`` on ``surface`` of the curve's points at ``t``, checked to lie on
    it: a boundary curve against the neighbour face it must be an edge of.

    Raises:
        CompatibilityError: a point is farther than ``tol`` from the surface; the message starts
            with ``what`` (``"boundary curve 2 does not lie on its neighbour face 2"``), says by
            how much and where, and ends with ``hint``.
    """
    pts = curve.evaluate(t)
    u, v, dist = project_to_surface(surface, pts)
    _check_on(pts, dist, tol, what, hint)
    return u, v


def lie_on(
    curves: Sequence[BSplineCurve], surfaces: Sequence[BSplineSurface], t: np.ndarray,
    tol: float, whats: Sequence[str], hint: str,
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`lies_on` for several curves, each on its own surface, in one projection
    (:func:`project_to_surfaces`): ``(u, v)`` arrays ``(len(curves), len(t))``; ``whats[q]``
    starts the message of curve ``q``."""
    pts = np.stack([c.evaluate(t) for c in curves])
    u, v, dist = project_to_surfaces(surfaces, pts)
    for P, d, what in zip(pts, dist, whats, strict=True):
        _check_on(P, d, tol, what, hint)
    return u, v


def _check_on(pts: np.ndarray, dist: np.ndarray, tol: float, what: str, hint: str) -> None:
    k = int(np.argmax(dist))
    if dist[k] > tol:
        raise CompatibilityError(
            f"{what}: it is {dist[k]:.3g} away near {np.round(pts[k], 6).tolist()} "
            f"(tolerance {tol:.3g}); {hint}"
        )


def unit_normals(surface: BSplineSurface, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Unit normals ``S_u x S_v / |S_u x S_v|`` at ``(u[i], v[i])``."""
    D = surface.derivatives(u, v, 1)
    n = np.cross(D[1, 0], D[0, 1])
    ln = np.linalg.norm(n, axis=1)
    if np.any(ln <= 1e-300):
        raise GeometryError("a neighbour surface is degenerate (zero normal) along the edge")
    return n / ln[:, None]


def angles_deg(n1: np.ndarray, n2: np.ndarray) -> np.ndarray:
    """Angles between the lines of unit normals, in degrees (accurate for small angles)."""
    cr = np.linalg.norm(np.cross(n1, n2), axis=1)
    dt = np.abs(np.sum(n1 * n2, axis=1))
    return np.degrees(np.arctan2(cr, dt))


def edge_normal_angles(
    patch: BSplineSurface,
    edge: str,
    neighbour: BSplineSurface,
    t: np.ndarray,
    guess: tuple[np.ndarray, np.ndarray] | None = None,
) -> np.ndarray:
    """Angles (degrees) between the normals of ``patch`` along one of its edges, at the unit
    edge parameters ``t``, and of ``neighbour`` at the closest points (started from ``guess``,
    neighbour parameters at ``t``, if given)."""
    uu, vv = edge_params(edge, t, patch.domain)
    su, sv, _ = project_to_surface(neighbour, patch.evaluate(uu, vv), guess)
    return angles_deg(unit_normals(patch, uu, vv), unit_normals(neighbour, su, sv))


def seam_angle(
    patch: BSplineSurface, edge: str, neighbour: Any, samples: int = 201
) -> float:
    """The largest angle (degrees) between the normals of ``patch`` along one of its edges
    (``"u0", "u1", "v0", "v1"``) and of ``neighbour`` (a surface or face) at the closest points:
    the measured G1 defect of a seam."""
    if edge not in EDGES:
        raise InputError(f"edge must be 'u0', 'u1', 'v0' or 'v1', got {edge!r}")
    F = as_surface(neighbour, "neighbour")
    t = np.linspace(0.0, 1.0, samples)
    return float(np.max(edge_normal_angles(patch, edge, F, t)))


# ------------------------------------------------------------------------------------------------
# degenerate patches: zero area, folds (bow-ties)
# ------------------------------------------------------------------------------------------------


def check_regular(surface: BSplineSurface, boundary_length: float, what: str,
                  samples: int = 48) -> float:
    """Refuse a patch with zero area or a fold; return its area.

    The area ``∫∫ |S_u × S_v| du dv`` is integrated by Gauss–Legendre on a ``samples²`` grid of
    the exact surface; a patch whose area is below ``tolerance.exact``-level round-off relative
    to the squared boundary length (Lakså (2022) §9.2: a Coons patch of a loop enclosing no
    area) is refused. A fold — the Jacobian ``S_u × S_v`` reversing its orientation between
    neighbouring grid points, as over the two halves of a bow-tie loop (Lakså (2022) §9.5) — is
    refused too, naming the parameters and the point where it happens. An isolated vanishing
    normal (a collapsed side, a triangle's apex) is allowed: the grid lies inside the domain.

    Raises:
        GeometryError: zero area or a fold, with where and by how much.
    """
    from .. import tolerance

    (u0, u1), (v0, v1) = surface.domain
    x, w = np.polynomial.legendre.leggauss(samples)
    su, sv = u0 + (u1 - u0) * (x + 1) / 2, v0 + (v1 - v0) * (x + 1) / 2
    uu, vv = (a.ravel() for a in np.meshgrid(su, sv, indexing="ij"))
    D = surface.derivatives(uu, vv, 1)
    n = np.cross(D[1, 0], D[0, 1])
    ln = np.linalg.norm(n, axis=1)
    area = float(np.sum(np.outer(w, w).ravel() * ln)) * (u1 - u0) * (v1 - v0) / 4
    L2 = max(boundary_length, 1e-300) ** 2
    if not np.isfinite(area) or area <= 1e3 * tolerance.current().exact * L2:
        raise GeometryError(
            f"{what}: the patch has zero area ({area:.3g} against a boundary length of "
            f"{boundary_length:.3g}): its boundary loop encloses nothing")
    # a planar patch cannot fold legitimately: there, normals of both signs over an open
    # region mean the loop crosses itself (a bow-tie)
    W = np.outer(w, w).ravel() * (u1 - u0) * (v1 - v0) / 4
    ref = n[int(np.argmax(ln))] / max(float(np.max(ln)), 1e-300)
    planar = bool(np.all(np.linalg.norm(np.cross(n, ref), axis=1) <= 1e-9 * np.max(ln)))
    side = n @ ref
    neg = float(np.sum(W[side < 0] * ln[side < 0]))
    if planar and neg > 1e-9 * area:
        k = int(np.argmin(side))
        raise GeometryError(
            f"{what}: the patch folds over itself (a bow-tie loop): its normal S_u x S_v "
            f"reverses over {neg / area * 100:.3g} % of its area, e.g. near (u, v) = "
            f"({uu[k]:.3g}, {vv[k]:.3g}), point {np.round(D[0, 0][k], 6).tolist()}. Reorder "
            "or reshape the boundary curves so that the loop does not cross itself")
    return area
