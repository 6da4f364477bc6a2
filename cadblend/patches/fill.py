"""An N-sided hole (N = 3..6) closed by N exact B-spline quads meeting at a centre, G1 to the
faces around it and G1 between its own quads.

Lakså (2022) ch. 14 fills the region over one edge of a triangulated surface with a Coons quad
(§14.2, (14.8)–(14.9)) whose boundary curves are images of parameter lines of the surface beside
it, ``c_i = S_j o h_i`` (14.4), and whose cross-boundary derivative fields are its differentials,
``e_i = dS_j(g_i)`` (14.7): every field lies in the tangent plane of the surface it came from, so
the quad meets it G1, and because all data come from one surface the corner conditions (points,
tangents, the twist ``e_1'(0) = e_2'(0)``) hold. This module extends the construction to an
N-sided hole, split into N quads meeting at a centre ``C`` (the split of a polygon by its edge
midpoints and centre, the N-sided analogue of (14.1)). Quad ``k`` is bounded by the second half of
boundary curve ``k-1`` and the first half of curve ``k`` (exact pieces of the given curves: the
fill shares its edges with the neighbours to round-off) and by two *spokes* from the midpoints
``M_{k-1}``, ``M_k`` to ``C``; spoke ``k`` is shared by quads ``k`` and ``k+1``.

**Continuity is structural.** Along every quad edge the cross derivative is
``d = a N + b T`` with ``T`` a positive multiple of the edge tangent and ``N`` a *carrier*: for
any scalar functions ``a, b`` the quad's normal there is ``T x N``. On a boundary edge ``N`` lies
in the neighbour's tangent plane (its transversal derivative, exactly, when the edge is an
iso-line of the neighbour: for a NURBS neighbour ``W_e F_w``, of the edge's degree for tensor
weights, else ``W_e^2 F_w``; otherwise its unit normal crossed with the tangent, fitted to
1e-10); each spoke has one carrier used by both quads beside it. So the quads are G1 to the
neighbours and to each other whatever ``a, b`` are. ``a, b`` are cubic splines: their end values
make ``d`` the tangent of the adjacent edge at each corner (the tangent conditions of Lakså
§9.6.2), their end slopes make the in-plane part of the twist ``S_uv`` agree between the two edges
of each corner. The normal part, ``n . S_uv = II(S_u, S_v)``, is fixed by the carriers: the spokes
and their carriers keep ``II`` of the neighbour at ``M_k`` and one form ``II_C`` at the centre
exactly, so it agrees there; at a boundary vertex it agrees when the two neighbours share their
second fundamental form (always where the boundary is smooth, and for neighbours cut from one
surface), otherwise it is measured and reported (``twist_policy``).

**Decision: the interior reproduces the neighbours' second-order Hermite data.** An N-sided hole
has no surface inside it; the book's construction needs one. We build a *reference map* from the
neighbours' own geometry and give the quads its restrictions (the book's ``c_i = S o h_i``,
``e_i = dS(g_i)``), fitted by splines that keep every corner condition exactly:

* every boundary point ``B`` with the neighbour's normal ``n`` and form ``II`` has the
  osculating circle of the normal section aimed at the centre (direction ``r``, the projection
  of ``C - B`` on the tangent plane, curvature ``kappa = II(r, r)``): the neighbour's own
  continuation into the hole to second order. ``C`` is the least-squares meeting point of the
  arcs from the midpoints ``M_k``, its normal their mean normal there, ``II_C`` the form fitted to
  their curvatures in their arrival directions (a little regularised towards the mean curvature:
  N = 4 has only two directions). Normal sections of a sphere are great circles through the pole,
  so a hole in a sphere gets its true centre, normal and curvature; so does a hole bounded by
  lines of curvature of a torus;
* the reference joins each boundary point to ``C`` by the quintic Hermite curve with the arc's
  data at both ends (tangent of the arc's length ``L``, second derivative ``II(s', s') n``: a
  geodesic at uniform speed). In the plane it is the ray at the polar angle of the arrival
  direction, from radius ``L`` to 0: the hole developed about its centre (for a spherical cap the
  azimuthal equidistant map), so that near ``C`` the map is the jet ``C + x + II_C(x, x) n_C / 2``
  and smooth. Where an arc misses the centre (a neighbour that cannot reach it, e.g. a wall
  under a cap) arrival direction and length blend to the chord's; a side seen edge-on from the
  centre turns uniformly in the plane;
* the quads' data are the reference map composed with the bilinear Coons map of each domain
  quad (finite differences of one-sided stencils), fitted on three spans: spokes by C2 cubics
  (keeping end points, tangents and the normal part of the second derivative), spoke carriers by
  C1 quadratics (keeping end values and ``n . N' = II(s', N)``), ``a, b`` by cubics, and the
  second cross derivatives by quintics keeping every corner value the boolean sum needs;
* the quads are the boolean sum (Lakså (9.37)) of quintic Hermite interpolation in both
  directions (first *and* second cross derivatives, the quintic analogue of the bicubic (9.39)),
  so the reference's curvature is carried across every edge: a sphere comes back within 5e-4 of
  the cap height, and curvature jumps are about 1 % (G2 is reported only where they are
  round-off, e.g. a planar hole).

At a real corner between unlike neighbours the reference is kinked along the corner's ray; the
fits then trust it less near that corner and start from the linear ``a, b`` when its twist gives
implausible slopes. The thin-plate alternative (OCCT's ``BRepFill_Filling``) reproduces none of
this: over a hole in a sphere its apex lies half the cap height too high.

Degrees: spokes cubic, carriers quadratic, ``a, b`` cubic, second cross derivatives quintic: the
data are of degree at most 5 (a fitted neighbour carrier, cubic, makes 6), and a rational boundary
curve multiplies its quad by its weight: quads of a hole in a sphere are of degree 7 x 7.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline

from .. import tolerance
from .._inputs import as_curve, as_surface
from ..errors import CompatibilityError, GeometryError, InputError
from ..nurbs import (
    BSplineCurve,
    BSplineSurface,
    Fidelity,
    PatchSet,
)
from ..nurbs.spline import _rational_derivs_2d
from ..nurbs.stacked import evaluate_curves, evaluate_grids, same_spaces, stacked_derivatives
from ..tolerance import model_size
from .boolean_sum import bernstein_blend, boolean_sums, directions, sum_grid
from .function_fit import fit_function
from .measure import lie_on, project_to_surface, project_to_surfaces
from .spline_space import (
    SplineSpace,
    derivative_curve,
    product,
    union,
)

__all__ = ["fill", "FillReport"]

_CONTINUITIES = ("G1", "G2")
_FIELD_FIT = 1e-10  # accuracy (unit vectors, i.e. radians) of a fitted neighbour normal field
_SPANS = 3  # spans of every fitted datum: spokes, carriers, a and b, second derivatives
_FD = 1e-3  # step of the one-sided finite differences of the reference map
_CORNER_ROUNDOFF = 1e-10  # relative disagreement of the corner jets that counts as exact
_ARC_ITERATIONS = 60
_FLAT_VERTEX = np.radians(10.0)  # a vertex turning by less counts as smooth
_CORNER_REACH = 0.3  # part of an edge next to a real corner fitted with reduced trust
_WILD_SLOPE = 4.0  # slopes of a, b beyond this many times their values are not believed
_MIN_TURN = 0.1  # least angular speed of a side about the centre, relative to its mean
_ARC_MISS = 0.05  # relative distance by which an arc may miss the centre and still count
_MEASURE = 25  # samples per edge for the continuity measurements
_G2_JUMP = 1e-6  # curvature jump (times the model size) that still counts as G2


@dataclasses.dataclass(frozen=True)
class FillReport:
    """What :func:`fill` built and measured.

    Attributes:
        boundary_angles: per boundary curve (input index), the largest angle in radians between
            the fill's normal and the neighbour's normal along it.
        seam_angles: per spoke ``k`` (from the midpoint of loop curve ``k`` to the centre), the
            largest normal angle in radians between the two quads beside it.
        boundary_gap: largest distance between the fill's edges and the boundary curves.
        seam_gap: largest distance between the two copies of each spoke (quads beside it).
        boundary_curvature_jumps: per boundary curve, the largest difference of the normal
            curvatures of fill and neighbour across the edge (1 / model units).
        seam_curvature_jumps: per spoke, the same between the two quads beside it.
        continuity: the continuity reached (``"G1"``, or ``"G2"`` when every curvature jump is
            within round-off).
        centre: the centre point ``C``; ``centre_normal`` its unit normal.
        methods: per boundary curve, how the neighbour's tangent field was obtained
            (``"exact"`` iso-line derivative, ``"fitted"`` normal field).
        twist_mismatch: per boundary vertex (loop index), the normal part of the twist the two
            neighbours leave unmatched there (0 when they share their second fundamental form).
        order: the loop, ``[(input index, reversed)]`` in the order the quads are built.
    """

    boundary_angles: dict[int, float]
    seam_angles: dict[int, float]
    boundary_gap: float
    seam_gap: float
    boundary_curvature_jumps: dict[int, float]
    seam_curvature_jumps: dict[int, float]
    continuity: str
    centre: np.ndarray
    centre_normal: np.ndarray
    methods: dict[int, str]
    twist_mismatch: dict[int, float]
    order: list[tuple[int, bool]]

    @property
    def max_angle(self) -> float:
        """The largest normal angle (radians) anywhere: boundary and internal seams."""
        return max(list(self.boundary_angles.values()) + list(self.seam_angles.values()))


# ------------------------------------------------------------------------------------------------
# small vector helpers (vectorised over rows)
# ------------------------------------------------------------------------------------------------


def _unit(x: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    return x / np.where(n > 1e-300, n, 1.0)


@functools.lru_cache(maxsize=32)
def _basis(p: int, spans: int) -> tuple[np.ndarray, BSpline]:
    """Knots and the basis (as one vector-valued spline) of degree ``p`` on uniform spans."""
    inner = np.linspace(0.0, 1.0, spans + 1)[1:-1]
    knots = np.concatenate(([0.0] * (p + 1), inner, [1.0] * (p + 1)))
    n = knots.size - p - 1
    return knots, BSpline(knots, np.eye(n), p)


def _line_angles(n1: np.ndarray, n2: np.ndarray) -> np.ndarray:
    """Angles (radians) between the lines of two arrays of vectors (accurate for small ones)."""
    return np.arctan2(np.linalg.norm(np.cross(n1, n2), axis=-1), np.abs(np.sum(n1 * n2, -1)))


# ------------------------------------------------------------------------------------------------
# the boundary loop
# ------------------------------------------------------------------------------------------------


def _chain(curves: list[BSplineCurve], tol: float) -> list[tuple[int, bool]]:
    """Order and orient the curves into a closed loop (each end meets the next start).

    Raises:
        CompatibilityError: a curve end meets no other curve within ``tol``, or the loop does
            not close; the message names the curve, the point and the nearest gap.
    """
    ends = np.stack([c.evaluate(np.array(c.domain)) for c in curves])  # (n, 2, 3)
    order = [(0, False)]
    left = set(range(1, len(curves)))
    cur = ends[0, 1]
    while left:
        cand = sorted(left)
        d = np.linalg.norm(ends[cand] - cur, axis=2)  # (m, 2): to start / to end
        j, end = np.unravel_index(int(np.argmin(d)), d.shape)
        gap = float(d[j, end])
        i_prev, f_prev = order[-1]
        if gap > tol:
            raise CompatibilityError(
                f"the boundary is not closed: the {'start' if f_prev else 'end'} of curve "
                f"{i_prev} at {np.round(cur, 6).tolist()} meets no other curve; the nearest "
                f"curve end (curve {cand[j]}) is {gap:.3g} away (tolerance {tol:.3g}). Pass "
                "curves that form one closed loop, or raise cadblend.tolerances(gap=...)"
            )
        order.append((cand[j], bool(end == 1)))
        left.remove(cand[j])
        cur = ends[cand[j], 0 if end == 1 else 1]
    gap = float(np.linalg.norm(cur - ends[0, 0]))
    if gap > tol:
        i_last, f_last = order[-1]
        raise CompatibilityError(
            f"the boundary is not closed: the loop through curves {[i for i, _ in order]} leaves "
            f"a gap of {gap:.3g} between the {'start' if f_last else 'end'} of curve {i_last} at "
            f"{np.round(cur, 6).tolist()} and the start of curve 0 at "
            f"{np.round(ends[0, 0], 6).tolist()} (tolerance {tol:.3g})"
        )
    return order


# ------------------------------------------------------------------------------------------------
# neighbours: tangent fields, jets
# ------------------------------------------------------------------------------------------------


def _jet(F: BSplineSurface, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:
    """Points, unit normals and second fundamental forms of ``F`` at ``(u, v)``.

    The form is returned as symmetric 3 x 3 matrices ``H`` acting on tangent vectors:
    ``II(X, Y) = X . H Y`` (``H = P^T L P`` with ``P`` the pseudo-inverse of ``[F_u F_v]``).
    """
    # a few points per surface: the basis functions are cheaper than building power tables
    (u0, u1), (v0, v1) = F.domain
    D = F.reference_derivatives(np.clip(u, u0, u1), np.clip(v, v0, v1), 2, 2, total=2)
    n, H = _forms(D)
    return D[0, 0], n, H


def _forms(D: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals and second fundamental forms (as in :func:`_jet`) from a derivative table
    ``D[i, j] = d^(i+j) F / du^i dv^j`` (``i, j <= 2``) of ``m`` points."""
    Fu, Fv = D[1, 0], D[0, 1]
    n = np.cross(Fu, Fv)
    ln = np.linalg.norm(n, axis=1)
    if np.any(ln <= 1e-300):
        raise GeometryError("a neighbour surface is degenerate (zero normal) along the boundary")
    n = n / ln[:, None]
    # the rows P0, P1 of P = (J^T J)^-1 J^T, J = [F_u F_v], from the first fundamental form
    E, F, G = (np.einsum("md,md->m", a, b) for a, b in ((Fu, Fu), (Fu, Fv), (Fv, Fv)))
    det = (E * G - F * F)[:, None]
    P0 = (G[:, None] * Fu - F[:, None] * Fv) / det
    P1 = (E[:, None] * Fv - F[:, None] * Fu) / det
    L00, L01, L11 = (np.einsum("md,md->m", n, x)[:, None] for x in (D[2, 0], D[1, 1], D[0, 2]))
    Q0, Q1 = L00 * P0 + L01 * P1, L01 * P0 + L11 * P1  # L P
    return n, P0[:, :, None] * Q0[:, None] + P1[:, :, None] * Q1[:, None]


@dataclasses.dataclass
class _Side:
    """One boundary curve of the loop with its neighbour."""

    index: int  # input index
    curve: BSplineCurve  # on [0, 1], in loop direction
    F: BSplineSurface
    s: np.ndarray  # neighbour parameters of the samples _T
    w: np.ndarray
    N: BSplineCurve | None = None  # carrier along the whole curve (pointing into the hole)
    method: str = ""  # how N was obtained: "exact" (iso-line derivative) or "fitted"
    sign: float = 1.0  # +1 when the neighbour's normal is the fill's
    params: dict = dataclasses.field(default_factory=dict)  # _params_at's results, by t
    jets: dict = dataclasses.field(default_factory=dict)  # neighbour normals and forms, by t

    def frame(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fill-oriented neighbour normals and second fundamental forms at curve parameters
        (the neighbour's own ones are kept per side: :func:`_read_sides` evaluates them at
        every set of ``_PARAM_SETS`` at once; other parameters are evaluated when asked)."""
        t = np.asarray(t, dtype=float)
        key = t.tobytes()
        if key not in self.jets:
            self.jets[key] = _jet(self.F, *_params_at(self, t))[1:]
        n, H = self.jets[key]
        return self.sign * n, self.sign * H


_T = np.linspace(0.0, 1.0, 65)
_REFERENCE_T = np.linspace(0.0, 1.0, 49)  # the reference map's samples of every side


def _measure_t() -> np.ndarray:
    """Interior parameters of one quad edge at which :func:`_measure` samples."""
    return np.linspace(0.0, 1.0, _MEASURE)[1:-1]


def _side_measure_t() -> np.ndarray:
    """Curve parameters at which :func:`_measure` samples a side: its first half (quad k,
    ``v = 0``) and its second half (quad k + 1, ``u = 0``, reversed)."""
    t = _measure_t()
    return np.concatenate([0.5 * t, 1 - 0.5 * t])


#: the curve parameters every side's neighbour parameters and frames are asked at: the midpoint
#: (fill normals, the spoke, the centre), the reference map's samples and the measurement
#: samples (all projected and evaluated at once, in :func:`_read_sides`)
_PARAM_SETS = (np.array([0.5]), _REFERENCE_T, _side_measure_t())


def _mirror(x: np.ndarray) -> np.ndarray:
    """The permutation ``perm`` with ``x[perm] = 1 - x`` (to round-off) of a parameter set that
    is symmetric about 1/2."""
    return np.argmin(np.abs(x[None, :] - (1.0 - x)[:, None]), axis=1)


_MIRRORS = tuple(_mirror(x) for x in _PARAM_SETS)


def _store_sets(store: dict, sets: Sequence[np.ndarray], *values: np.ndarray) -> None:
    """Keep arrays of values at the stacked parameter sets in ``store``, split per set (keyed
    by the set's bytes)."""
    cuts = np.cumsum([x.size for x in sets])[:-1]
    for x, *parts in zip(sets, *(np.split(v, cuts) for v in values), strict=True):
        store[x.tobytes()] = tuple(parts)


def _params_at(side: _Side, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Neighbour parameters of the boundary points at ``t`` (kept per side: :func:`_read_sides`
    projects every set of ``_PARAM_SETS`` at once; other parameters, e.g. those of a fitted
    normal field, by Newton from the sampled ones when asked)."""
    t = np.asarray(t, dtype=float)
    key = t.tobytes()
    if key not in side.params:
        guess = np.interp(t, _T, side.s), np.interp(t, _T, side.w)
        side.params[key] = project_to_surface(side.F, side.curve.evaluate(t), guess)[:2]
    return side.params[key]


def _stacked_columns(Y: np.ndarray) -> np.ndarray:
    """Values ``(G, m, dim)`` of ``G`` functions at the same ``m`` points as the columns
    ``(m, G dim)`` one :meth:`SplineSpace.represent` solves for together."""
    G, m, d = Y.shape
    return Y.transpose(1, 0, 2).reshape(m, G * d)


def _stacked_curves(space: SplineSpace, coef: np.ndarray, G: int) -> list[BSplineCurve]:
    """The ``G`` curves of ``space`` whose poles are the stacked columns ``coef (n, G dim)``."""
    P = coef.reshape(coef.shape[0], G, -1)
    return [BSplineCurve._trusted(space.degree, space.knots, np.ascontiguousarray(P[:, g]))
            for g in range(G)]


def _stacked_values(space: SplineSpace, coef: np.ndarray, x: np.ndarray, G: int) -> np.ndarray:
    """The ``G`` splines of ``space`` with the stacked poles ``coef (n, G dim)`` at ``x``:
    ``(G, len(x), dim)``, in one compiled evaluation."""
    V = BSpline.construct_fast(space.knots, coef, space.degree)(x)
    return V.reshape(x.size, G, -1).transpose(1, 0, 2)


def _reduced_iso_fields(surfaces: list[BSplineSurface], isos: list[tuple[bool, float, float,
                                                                          float]]
                        ) -> list[BSplineCurve]:
    """The exact transversal derivative of each ``F`` of ``surfaces`` along its iso-line
    ``(alpha + beta t, const)`` (or with u and v swapped; ``isos`` holds ``(along_u, alpha,
    beta, const)``), as a polynomial spline of the lowest degree this finds.

    For a B-spline ``F`` it is the derivative itself. For a NURBS ``F = A / W`` the derivative is
    rational; ``W_e F_w`` (``W_e`` the weight along the edge) is a polynomial spline of the
    edge's degree whenever the weights are a tensor product (circles on spheres and tori from
    OCCT, all ``Geom_SurfaceOfRevolution`` conversions), else ``W_e^2 F_w`` is one of twice the
    degree; each candidate is checked against the derivative at probe points before it is used.
    The fields whose iso-lines share a spline space (the sides of a fill usually do) are
    collocated together: one stacked evaluation of their surfaces (of the homogeneous ones, for
    NURBS) at the Greville abscissae and the probes, one solve (Lakså (2022) §6.2).
    """
    out: list[BSplineCurve | None] = [None] * len(surfaces)
    groups: dict[tuple, list[int]] = {}
    spaces = []
    for k, (F, (along_u, alpha, beta, _)) in enumerate(zip(surfaces, isos, strict=True)):
        (u0, u1), (v0, v1) = F.domain
        p, knots = (F.degree_u, F.knots_u) if along_u else (F.degree_v, F.knots_v)
        sp = SplineSpace.along(p, knots, (u0, u1) if along_u else (v0, v1), alpha, beta)
        spaces.append(sp)
        groups.setdefault((sp.key(), F.is_rational), []).append(k)
    probe = np.linspace(0.0, 1.0, 23)[1:-1] + 0.0123

    def jets(idx, x):
        """(value, transversal derivative) of the (homogeneous) surfaces ``idx`` at ``x``."""
        Fs = [surfaces[k] for k in idx]
        if Fs[0].is_rational:
            Fs = [BSplineSurface(F.degree_u, F.degree_v, F.knots_u, F.knots_v, F.homogeneous)
                  for F in Fs]
        u, v = np.empty((len(idx), x.size)), np.empty((len(idx), x.size))
        along = np.array([isos[k][0] for k in idx])
        for r, k in enumerate(idx):
            along_u, alpha, beta, const = isos[k]
            (u0, u1), (v0, v1) = surfaces[k].domain
            lo, hi = (u0, u1) if along_u else (v0, v1)
            a = np.clip(alpha + beta * x, lo, hi)
            u[r], v[r] = (a, const) if along_u else (const, a)
        D = stacked_derivatives(Fs, u, v, 1)
        shape = (len(idx), x.size, -1)
        dw = np.where(along[:, None, None], D[0, 1].reshape(shape), D[1, 0].reshape(shape))
        return D[0, 0].reshape(shape), dw

    for (_, rational), idx in groups.items():
        target = union([spaces[idx[0]]])
        xi = target.greville()
        if not rational:
            coef = target.represent(_stacked_columns(jets(idx, xi)[1]))
            for k, c in zip(idx, _stacked_curves(target, coef, len(idx)), strict=True):
                out[k] = c
            continue
        # the homogeneous surface (w x, w) and its transversal derivative in one evaluation:
        # with A = w F, A_w = (w F)_w, W_e F_w = A_w - w_w F and W_e^2 F_w = w A_w - w_w A
        A, Aw = jets(idx, np.concatenate([xi, probe]))
        A0, Aw0, Ap, Awp = A[:, :xi.size], Aw[:, :xi.size], A[:, xi.size:], Aw[:, xi.size:]
        once = Aw0[..., :-1] - (Aw0[..., -1:] / A0[..., -1:]) * A0[..., :-1]
        ref = Ap[..., -1:] * Awp[..., :-1] - Awp[..., -1:] * Ap[..., :-1]  # twice at the probes
        coef = target.represent(_stacked_columns(once))
        low = _stacked_values(target, coef, probe, len(idx))
        err = np.max(np.linalg.norm(low * Ap[..., -1:] - ref, axis=2), axis=1)
        scale = np.maximum(np.max(np.linalg.norm(ref, axis=2), axis=1), 1e-300)
        ok = err <= 1e-11 * scale
        for k, c, good in zip(idx, _stacked_curves(target, coef, len(idx)), ok, strict=True):
            if good:
                out[k] = c
        bad = [k for k, good in zip(idx, ok, strict=True) if not good]
        if bad:
            full = union([product(spaces[bad[0]], spaces[bad[0]])])
            A, Aw = jets(bad, full.greville())
            twice = A[..., -1:] * Aw[..., :-1] - Aw[..., -1:] * A[..., :-1]
            coef = full.represent(_stacked_columns(twice))
            for k, c in zip(bad, _stacked_curves(full, coef, len(bad)), strict=True):
                out[k] = c
    return out


def _iso_line(F: BSplineSurface, s: np.ndarray, w: np.ndarray) -> tuple[bool, float, float,
                                                                          float] | None:
    """``(along_u, alpha, beta, const)`` when the samples ``(s, w)`` of ``t = _T`` lie on an
    iso-line of ``F`` parametrised affinely, else None."""
    (u0, u1), (v0, v1) = F.domain
    A = np.stack([np.ones_like(_T), _T], axis=1)
    for along_u in (True, False):
        a_par, c_par = (s, w) if along_u else (w, s)
        lo, hi = (u0, u1) if along_u else (v0, v1)
        clo, chi = (v0, v1) if along_u else (u0, u1)
        if np.ptp(c_par) > 1e-10 * (chi - clo):
            continue
        coef, *_ = np.linalg.lstsq(A, a_par, rcond=None)
        if abs(coef[1]) <= 1e-10 * (hi - lo):
            continue
        if np.max(np.abs(A @ coef - a_par)) > 1e-10 * (hi - lo):
            continue
        return along_u, float(coef[0]), float(coef[1]), float(np.mean(c_par))
    return None


def _side_fields(sides: list[_Side], inward: np.ndarray) -> None:
    """The carriers of the boundary curves: fields in the neighbours' tangent planes,
    transversal to the curves, pointing into the hole (``inward``: a point inside the hole).
    The exact iso-line fields of all sides are built together (:func:`_reduced_iso_fields`),
    the others fitted to the normal field one side at a time; the direction of every carrier is
    checked in one evaluation of all of them."""
    isos = [_iso_line(side.F, side.s, side.w) for side in sides]
    exact = [k for k, iso in enumerate(isos) if iso is not None]
    fields = _reduced_iso_fields([sides[k].F for k in exact], [isos[k] for k in exact])
    for k, N in zip(exact, fields, strict=True):
        sides[k].N, sides[k].method = N, "exact"
    for side, iso in zip(sides, isos, strict=True):
        if iso is not None:
            continue

        def normal_field(x, side=side):
            x = np.asarray(x, dtype=float)
            su, sw = _params_at(side, x)
            n = _jet(side.F, su, sw)[1]
            return np.cross(n, _unit(side.curve.evaluate(x, 1)))

        side.N, _, _, _ = fit_function(normal_field, _FIELD_FIT,
                                       f"tangent field along boundary curve {side.index}",
                                       degree=3, clamp=False)
        side.method = "fitted"
    t = np.linspace(0.0, 1.0, 33)
    N = evaluate_curves([side.N for side in sides], t)[:, 0]
    P = evaluate_curves([side.curve for side in sides], t)[:, 0]
    d = np.median(np.sum(N * (inward - P), axis=2), axis=1)
    for side, dk in zip(sides, d, strict=True):
        if dk < 0:
            side.N = BSplineCurve._trusted(side.N.degree, side.N.knots, -side.N.poles)


def _tangent_fields(curves: list[BSplineCurve]) -> list[BSplineCurve]:
    """Per curve a polynomial spline positive multiple of ``e'``: ``e'`` itself, ``w^2 e'`` for
    a NURBS. The rational curves of one spline space (the halves of a fill's sides usually are)
    are collocated together: one evaluation of their homogeneous curves at the Greville
    abscissae and the probes, one solve, one probe check of all of them (Lakså (2022) §6.2)."""
    out: list[BSplineCurve | None] = [None] * len(curves)
    groups: dict[tuple, list[int]] = {}
    for k, e in enumerate(curves):
        if e.is_rational:
            groups.setdefault(SplineSpace.of_curve(e).key(), []).append(k)
        else:
            out[k] = derivative_curve(e)
    probe = np.linspace(0.0, 1.0, 29)[1:-1] + 0.0077

    def f(idx, t):
        # w^2 e' = w A' - w' A with A = (w e, w) the homogeneous curve: one polynomial evaluation
        h = [BSplineCurve._trusted(curves[k].degree, curves[k].knots, curves[k].homogeneous)
             for k in idx]
        V = evaluate_curves(h, t, 1)
        A, dA = V[:, 0], V[:, 1]
        return A[..., -1:] * dA[..., :-1] - dA[..., -1:] * A[..., :-1]

    for idx in groups.values():
        sp = SplineSpace.of_curve(curves[idx[0]])
        full = product(sp.derivative(), sp)
        # A' w - A w' loses its leading term: degree 2p - 2 on every span (e.g. 2 for conics)
        v, r = full.interior_knots()
        low = union([SplineSpace.from_continuity(
            full.degree - 1, [(x, min(full.degree - m, full.degree - 2))
                              for x, m in zip(v, r, strict=True)])])
        xi = low.greville()
        Y = f(idx, np.concatenate([xi, probe]))
        ref = Y[:, xi.size:]
        coef = low.represent(_stacked_columns(Y[:, :xi.size]))
        err = np.max(np.linalg.norm(_stacked_values(low, coef, probe, len(idx)) - ref, axis=2),
                     axis=1)
        ok = err <= 1e-12 * np.maximum(np.max(np.linalg.norm(ref, axis=2), axis=1), 1e-300)
        for k, c, good in zip(idx, _stacked_curves(low, coef, len(idx)), ok, strict=True):
            if good:
                out[k] = c
        bad = [k for k, good in zip(idx, ok, strict=True) if not good]
        if bad:
            full = union([full])
            coef = full.represent(_stacked_columns(f(bad, full.greville())))
            for k, c in zip(bad, _stacked_curves(full, coef, len(bad)), strict=True):
                out[k] = c
    return out


# ------------------------------------------------------------------------------------------------
# the centre: meeting point of the neighbours' normal-section arcs
# ------------------------------------------------------------------------------------------------


def _arcs(M, n, H, C):
    """Closest points to ``C`` of the osculating normal-section arcs that leave the boundary
    points ``M`` (normals ``n``, forms ``H``) aimed at ``C``.

    Returns ``(points, unit tangents there, normals there, arc lengths, start directions r,
    curvatures)``; an arc of curvature ``kappa`` is
    ``M + r sin(kappa s) / kappa + n (1 - cos(kappa s)) / kappa``.
    """
    d = C[None, :] - M
    r = _unit(d - np.sum(d * n, 1)[:, None] * n)
    kappa = np.einsum("ki,kij,kj->k", r, H, r)
    x, y = np.sum(d * r, 1), np.sum(d * n, 1)
    theta = np.arctan2(kappa * x, 1.0 - kappa * y)
    small = np.abs(kappa * x) < 1e-12
    s = np.where(small, x, theta / np.where(small, 1.0, kappa))
    a = s * np.sinc(theta / np.pi)  # sin(theta) / kappa
    b = s * 0.5 * theta * np.sinc(theta / (2 * np.pi)) ** 2  # (1 - cos theta) / kappa
    P = M + a[:, None] * r + b[:, None] * n
    ct, st = np.cos(theta)[:, None], np.sin(theta)[:, None]
    return P, ct * r + st * n, ct * n - st * r, s, r, kappa


def _centre(M, n, H, C0, size):
    """The centre, its unit normal and its second fundamental form (3 x 3, tangent plane).

    ``C`` is the fixed point of "the mean of the arcs' points closest to ``C``"; the normal is
    the mean of the arcs' normals there; the form is fitted to the arcs' curvatures in their
    arrival directions (least squares, a little regularised towards the mean curvature)."""
    C = C0.copy()
    for _ in range(_ARC_ITERATIONS):
        P = _arcs(M, n, H, C)[0]
        Cn = P.mean(axis=0)
        step = float(np.linalg.norm(Cn - C))
        C = Cn
        if step <= 1e-15 * size:
            break
    P, tau, nu, s, r, kappa = _arcs(M, n, H, C)
    if np.any(s <= 1e-9 * size):
        k = int(np.argmin(s))
        raise GeometryError(
            f"a neighbour turns away from the hole: its normal section from the boundary point "
            f"{np.round(M[k], 6).tolist()} does not reach the centre; the neighbours do not "
            "bound a fillable hole"
        )
    nC = _unit(nu.sum(axis=0))
    t = _unit(tau - np.sum(tau * nC, 1)[:, None] * nC)
    e1 = _unit(t[0])
    e2 = np.cross(nC, e1)
    c, sn = t @ e1, t @ e2
    mean = float(np.mean(kappa))
    mu = 1e-3 * np.sqrt(len(kappa))
    A = np.concatenate([np.stack([c * c, 2 * c * sn, sn * sn], axis=1), mu * np.eye(3)])
    rhs = np.concatenate([kappa, mu * np.array([mean, 0.0, mean])])
    h11, h12, h22 = np.linalg.lstsq(A, rhs, rcond=None)[0]
    E = np.stack([e1, e2], axis=1)
    return C, nC, E @ np.array([[h11, h12], [h12, h22]]) @ E.T


# ------------------------------------------------------------------------------------------------
# the reference map: one surface over a planar domain (the book's underlying surface)
# ------------------------------------------------------------------------------------------------


#: the quintic Hermite basis h0..h5 (columns: p0, d0, dd0, dd1, d1, p1) in powers t^0..t^5
_HERMITE5 = np.array([[1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                      [0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, 0.5, 0.0, 0.0, 0.0],
                      [-10.0, -6.0, -1.5, 0.5, -4.0, 10.0],
                      [15.0, 8.0, 1.5, -1.0, 7.0, -15.0],
                      [-6.0, -3.0, -0.5, 0.5, -3.0, 6.0]])


def _quintic_hermite(p0, d0, dd0, p1, d1, dd1, t, s1=None, ss1=None):
    """The quintic Hermite interpolant of point, first and second derivative at 0 and 1
    (arrays of rows, one per parameter in ``t``; a row may be one vector for all). With
    ``s1``/``ss1`` (one number per parameter) the end derivatives are ``s1 d1`` and
    ``ss1 dd1``."""
    t = np.asarray(t, dtype=float)
    t2 = t * t
    t3 = t2 * t
    H = np.stack([np.ones_like(t), t, t2, t3, t3 * t, t3 * t2], axis=1) @ _HERMITE5
    if s1 is not None:
        H[:, 4] *= s1
    if ss1 is not None:
        H[:, 3] *= ss1
    return (H[:, 0:1] * p0 + H[:, 1:2] * d0 + H[:, 2:3] * dd0 + H[:, 3:4] * dd1
            + H[:, 4:5] * d1 + H[:, 5:6] * p1)


def _radial_data(B, n, H, C, nC):
    """Per boundary point: the start direction ``r`` (``C - B`` on the tangent plane), the
    neighbour's normal curvature ``kappa`` in it, the arrival direction ``T`` at the centre and
    the arc length ``L``.

    Where the osculating normal-section arc from ``B`` reaches the centre, ``T`` and ``L`` are
    its own (exact on a sphere, and for lines of curvature of a torus); where it passes the
    centre at a distance (a neighbour that cannot reach it, e.g. a wall under a cap), they blend
    smoothly towards the chord's: ``C - B`` on the centre's tangent plane, and the length of the
    circular arc from ``B`` in direction ``r`` to ``C`` in that direction (chord times
    ``theta / (2 sin(theta / 2))``)."""
    P, tau, _, s, r, kappa = _arcs(B, n, H, C)
    d = C[None, :] - B
    chord = np.linalg.norm(d, axis=1)
    Tc = _unit(d - (d @ nC)[:, None] * nC[None, :])
    theta = np.arccos(np.clip(np.sum(r * Tc, 1), -1.0, 1.0))
    Lc = chord / np.sinc(theta / (2 * np.pi))
    Ta = _unit(tau - (tau @ nC)[:, None] * nC[None, :])
    miss = np.linalg.norm(P - C[None, :], axis=1) / np.maximum(chord, 1e-300)
    w = np.exp(-((miss / _ARC_MISS) ** 2))[:, None]
    return r, kappa, w[:, 0] * s + (1 - w[:, 0]) * Lc, _unit(w * Ta + (1 - w) * Tc)


class _Reference:
    """The surface the quads reproduce: a map from a planar star-shaped domain to space, in the
    geodesic polar form of the centre.

    Each boundary point ``B`` (side ``j``, curve parameter ``t``) is joined to the centre by the
    quintic Hermite curve with tangent ``L r`` and second derivative ``L^2 kappa n`` at ``B``
    (the neighbour's normal-section arc aimed at the centre, at uniform speed ``L``, its arc
    length) and tangent ``L T``, second derivative ``L^2 II_C(T, T) n_C`` at ``C``. In the
    domain this curve is the ray at the polar angle ``psi`` of ``-T`` (in a basis of the centre's
    tangent plane) from radius ``L`` to 0: the domain is the hole developed about its centre
    (for a spherical cap, its azimuthal equidistant map), so that near the centre the map is the
    second-order jet ``C + x + II_C(x, x) n_C / 2`` and the quads' data are smooth there.

    The radial data ``[L r, L^2 kappa n, L, psi]`` of all sides are sampled at the same
    parameters and interpolated in one solve (``data[j]`` is side ``j``'s); the map and the
    domain quads are evaluated for many points of many quads in one call.
    """

    def __init__(self, sides: list[_Side], C: np.ndarray, nC: np.ndarray, HC: np.ndarray
                 ) -> None:
        self.sides, self.C, self.nC, self.HC = sides, C, nC, HC
        self.N = N = len(sides)
        tt = _REFERENCE_T
        m = tt.size
        B = np.concatenate([side.curve.evaluate(tt) for side in sides])
        frames = [side.frame(tt) for side in sides]
        r, kappa, L, T = _radial_data(B, np.concatenate([f[0] for f in frames]),
                                      np.concatenate([f[1] for f in frames]), C, nC)
        n = np.concatenate([f[0] for f in frames]).reshape(N, m, 3)
        r, kappa, L, T = r.reshape(N, m, 3), kappa.reshape(N, m), L.reshape(N, m), \
            T.reshape(N, m, 3)
        e1 = _unit(-T[0, 0] + (T[0, 0] @ nC) * nC)
        e2 = np.cross(nC, e1)
        self.e1, self.e2 = e1, e2
        self._form = np.array([e1 @ HC @ e1, e1 @ HC @ e2, e2 @ HC @ e2])
        psis = np.unwrap(np.arctan2(-(T @ e2), -(T @ e1)), axis=1)
        # make the angles increase around the loop from 0, each side continuing the last
        for j in range(1, N):
            psis[j] += 2 * np.pi * np.round((psis[j - 1, -1] - psis[j, 0]) / (2 * np.pi))
        # vertices: one angle and one radius for the two sides that meet there
        prev = np.roll(np.arange(N), 1)
        shift = np.zeros(N)
        shift[0] = 2 * np.pi  # side N - 1 ends one turn ahead of side 0's start
        Phi = 0.5 * (psis[prev, -1] - shift + psis[:, 0])
        Lv = 0.5 * (L[prev, -1] + L[:, 0])
        Phi = np.append(Phi, Phi[0] + 2 * np.pi)
        nxt = np.append(np.arange(1, N), 0)
        psi = psis + (Phi[:-1, None] - psis[:, :1]) * (1 - tt) + (Phi[1:, None] - psis[:, -1:]) * tt
        L = L + (Lv[:, None] - L[:, :1]) * (1 - tt) + (Lv[nxt, None] - L[:, -1:]) * tt
        mean = (psi[:, -1] - psi[:, 0]) / (tt[-1] - tt[0])
        if np.any(mean <= 0):
            j = int(np.flatnonzero(mean <= 0)[0])
            raise GeometryError(
                f"seen from the centre {np.round(C, 6).tolist()} boundary curve "
                f"{sides[j].index} runs backwards around the hole: the hole is too far "
                "from star-shaped for a split at one centre"
            )
        # a side seen edge-on from the centre (a wall under a cap) barely turns: keep its
        # angular speed at least _MIN_TURN of the mean, turning it uniformly
        low = np.min(np.diff(psi, axis=1) / np.diff(tt), axis=1) / mean < _MIN_TURN
        psi[low] = psi[low, :1] + (psi[low, -1:] - psi[low, :1]) * (tt - tt[0])
        q = np.concatenate([L[..., None] * r, (L * L * kappa)[..., None] * n, L[..., None],
                            psi[..., None]], axis=2)  # (N, m, 8)
        data = make_interp_spline(tt, q.transpose(1, 0, 2), k=5)
        self.data = [BSpline.construct_fast(data.t, np.ascontiguousarray(data.c[:, j]), 5)
                     for j in range(N)]
        # the columns of one banded solve are solved independently: L and psi alone
        self._polar = BSpline.construct_fast(data.t, np.ascontiguousarray(data.c[..., 6:]), 5)
        self.inverse = [make_interp_spline(psi[j], tt, k=5) for j in range(N)]
        self.angles = Phi

    def boundary(self, t: np.ndarray) -> np.ndarray:
        """Domain points of every side at curve parameters ``t``: ``(len(t), N, 2)``."""
        L, psi = np.moveaxis(self._polar(t), 2, 0)
        return L[..., None] * np.stack([np.cos(psi), np.sin(psi)], axis=2)

    def direction(self, j: int, t: float) -> np.ndarray:
        """The unit arrival direction at the centre of the ray through ``(j, t)``."""
        psi = float(self.data[j](np.array([t]))[0, 7])
        return -(np.cos(psi) * self.e1 + np.sin(psi) * self.e2)

    def __call__(self, X: np.ndarray) -> np.ndarray:
        """The map at domain points ``X`` (``(m, 2)``); the points are taken in the order of
        their sectors, so that each side's splines are evaluated on one contiguous run."""
        phi = np.mod(np.arctan2(X[:, 1], X[:, 0]) - self.angles[0], 2 * np.pi) + self.angles[0]
        j = np.clip(np.searchsorted(self.angles, phi, side="right") - 1, 0, self.N - 1)
        order = np.argsort(j, kind="stable")
        phi, X = phi[order], X[order]
        cuts = np.cumsum(np.bincount(j, minlength=self.N))[:-1]
        ts = [np.clip(f(x), 0.0, 1.0) for f, x in zip(self.inverse, np.split(phi, cuts),
                                                       strict=True)]
        q = np.concatenate([f(t) for f, t in zip(self.data, ts, strict=True)])
        B = np.concatenate([s.curve.evaluate(t) for s, t in zip(self.sides, ts, strict=True)])
        L = q[:, 6]
        c, s = np.cos(phi), np.sin(phi)
        T = -(c[:, None] * self.e1 + s[:, None] * self.e2)
        h = self._form  # II_C(T, T) = c^2 h11 + 2 c s h12 + s^2 h22
        kC = c * (c * h[0] + 2.0 * s * h[1]) + s * s * h[2]
        out = np.empty_like(B)
        out[order] = _quintic_hermite(B, q[:, 0:3], q[:, 3:6], self.C, T, self.nC,
                                      1.0 - np.linalg.norm(X, axis=1) / L, L, L * L * kC)
        return out

    def quad_domain(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The bilinear Coons maps of all domain quads at ``(u[i], v[i])``: ``(N, len(u), 2)``.
        Quad ``k`` has the corners vertex ``k`` (0, 0), midpoint ``k`` (1, 0), midpoint ``k - 1``
        (0, 1) and the centre (1, 1); its boundary edges are the domain images of the curve halves
        at the same parameters as the quad's (one evaluation of every side's at ``u / 2``,
        ``1 - v / 2`` and 0 serves all quads)."""
        n = u.size
        U, V = u[:, None], v[:, None]
        X = self.boundary(np.concatenate([0.5 * u, 1.0 - 0.5 * v, [0.0]]))
        g0 = X[:n].transpose(1, 0, 2)  # side k for quad k
        c0 = np.roll(X[n:2 * n], 1, axis=1).transpose(1, 0, 2)  # side k - 1
        vk = X[2 * n][:, None]
        return (1 - U) * c0 + (1 - V) * g0 - (1 - U) * (1 - V) * vk


#: one-sided finite-difference weights (first derivative: 5 points, second: 6 points)
_FD1 = np.array([-25.0, 48.0, -36.0, 16.0, -3.0]) / 12.0
_FD2 = np.array([45.0, -154.0, 214.0, -156.0, 61.0, -10.0]) / 12.0
#: the quad edges whose reference data the fits need, and the corners with a twist
_EDGES = ("c0", "c1", "g0", "g1")
_TWIST_CORNERS = ((0, 1), (1, 0), (1, 1))


def _ideals(ref: _Reference, t: np.ndarray) -> tuple[list[dict[str, tuple[np.ndarray, ...]]],
                                                     list[dict[tuple[int, int], np.ndarray]]]:
    """The reference quad maps ``ref(x_k(u, v))`` of all quads, in one evaluation.

    Per quad ``k``: along each edge (``c0``/``c1``: ``u = 0``/``1``, ``g0``/``g1``: ``v = 0``/``1``)
    at the parameters ``t``, the points and the first and second derivatives across the edge
    (into the quad for c0/g0, out of it for c1/g1) by one-sided finite differences from inside
    the quad; and the twists ``S_uv`` at the corners where the map is smooth: the two boundary
    midpoints and the centre (at the boundary vertex the map joins two sides along a ray and
    has no twist)."""
    N, m = ref.N, t.size
    s6, s5 = np.arange(6), np.arange(5)
    us, vs = [], []
    for edge in _EDGES:
        fixed = 0.0 if edge[1] == "0" else 1.0
        step = _FD if fixed == 0.0 else -_FD
        other = np.full(m, fixed)[None, :] + step * s6[:, None]  # (6, m)
        along = np.broadcast_to(t, other.shape)
        uu, vv = (other, along) if edge[0] == "c" else (along, other)
        us.append(uu.ravel())
        vs.append(vv.ravel())
    for cu, cv in _TWIST_CORNERS:
        hu, hv = (_FD if cu == 0 else -_FD), (_FD if cv == 0 else -_FD)
        us.append(np.repeat(cu + hu * s5, 5))
        vs.append(np.tile(cv + hv * s5, 5))
    u, v = np.concatenate(us), np.concatenate(vs)
    per = u.size
    P = ref(ref.quad_domain(u, v).reshape(-1, 2)).reshape(N, per, 3)
    ne = 6 * m * len(_EDGES)
    E = P[:, :ne].reshape(N, len(_EDGES), 6, m, 3)
    steps = np.array([_FD if e[1] == "0" else -_FD for e in _EDGES])[None, :, None, None]
    d1 = np.einsum("k,qekmd->qemd", _FD1, E[:, :, :5]) / steps
    d2 = np.einsum("k,qekmd->qemd", _FD2, E) / (steps * steps)
    W = P[:, ne:].reshape(N, len(_TWIST_CORNERS), 5, 5, 3)
    tw = np.einsum("i,j,qcijd->qcd", _FD1, _FD1, W)
    edges = [{e: (E[q, i, 0], d1[q, i], d2[q, i]) for i, e in enumerate(_EDGES)}
             for q in range(N)]
    twists = []
    for q in range(N):
        twists.append({(cu, cv): tw[q, i] / ((_FD if cu == 0 else -_FD) * (_FD if cv == 0
                                                                             else -_FD))
                       for i, (cu, cv) in enumerate(_TWIST_CORNERS)})
    return edges, twists


# ------------------------------------------------------------------------------------------------
# constrained spline fits
# ------------------------------------------------------------------------------------------------


_SOLVERS: dict[tuple, tuple[np.ndarray, ...]] = {}


def _constrained_solver(p: int, spans: int, t: np.ndarray, weight: np.ndarray | None, dim: int,
                        kinds: tuple[tuple, ...]) -> tuple[np.ndarray, ...]:
    """The factors of one constrained least-squares fit, kept for the next fit with the same
    constraint rows and design matrix (the fits of every quad share them): the pseudo-inverse
    of the constraints, a basis ``Z`` of their null space, the pseudo-inverse of ``Bk Z`` and
    the (weighted) design matrix ``Bk`` for ``dim`` components. ``kinds`` names the constraint
    rows, ``(t, order)`` for all components; the rows depend on nothing else (no geometry), so
    they are built only when the factors are new."""
    key = (p, spans, dim, kinds, t.tobytes(), None if weight is None else weight.tobytes())
    hit = _SOLVERS.get(key)
    if hit is None:
        B = _basis_values(p, spans, t)
        if weight is not None:
            B = B * weight[:, None]
        eye = np.eye(dim)
        rows = []
        for tc, k in kinds:
            rows.append(np.kron(_basis_row(p, spans, tc, k)[None, :], eye))
        Ceq = np.concatenate(rows)
        _, sv, Vt = np.linalg.svd(Ceq)
        Z = Vt[int(np.sum(sv > 1e-12 * sv[0])):].T
        Bk = np.kron(B, eye)
        hit = (np.linalg.pinv(Ceq), Z, np.linalg.pinv(Bk @ Z), Bk)
        if len(_SOLVERS) > 256:
            _SOLVERS.clear()
        _SOLVERS[key] = hit
    return hit


def _fit_constrained(p: int, spans: int, t: np.ndarray, Y: np.ndarray,
                     constraints: list[tuple[float, int, Any]],
                     weight: np.ndarray | None = None) -> BSplineCurve | list[BSplineCurve]:
    """The spline of degree ``p`` on ``spans`` uniform spans (maximal smoothness) closest in
    (``weight``-ed) least squares to the samples ``Y`` at ``t``, subject to exact linear end
    conditions.

    ``constraints``: ``(t, order, value)``: ``c^(order)(t) = value`` (a vector of the
    dimension of ``Y``; fits with constraint rows that differ per fit are :func:`_fit_projected`).
    ``Y`` of shape ``(r, m, dim)`` fits ``r`` splines with the same constraint rows at once
    (each value then has a leading axis of ``r``) and returns their list; ``weight`` may then
    be a list of one weight (or None) per fit.
    """
    batch = Y.ndim == 3
    if batch and isinstance(weight, list):
        groups: dict[bytes | None, list[int]] = {}
        for i, w in enumerate(weight):
            groups.setdefault(None if w is None else w.tobytes(), []).append(i)
        out: list[Any] = [None] * Y.shape[0]
        for idx in groups.values():
            sub = [(tc, k, np.asarray(val)[idx]) for tc, k, val in constraints]
            for i, c in zip(idx, _fit_constrained(p, spans, t, Y[idx], sub, weight[idx[0]]),
                            strict=True):
                out[i] = c
        return out
    r, dim = (Y.shape[0] if batch else 1), Y.shape[-1]
    knots = _basis(p, spans)[0]
    n = knots.size - p - 1
    kinds, vals = [], []
    for tc, k, val in constraints:
        kinds.append((float(tc), k))
        vals.append(np.asarray(val, dtype=float).reshape(r, -1))
    Cp, Z, BZp, Bk = _constrained_solver(p, spans, t, weight, dim, tuple(kinds))
    deq = np.concatenate(vals, axis=1)  # (r, rows)
    if weight is not None:
        Y = Y * weight[:, None]
    Yf = Y.reshape(r, -1).T if batch else Y.ravel()
    deq = deq.T if batch else deq[0]
    x_p = Cp @ deq
    if Z.shape[1]:
        x_p = x_p + Z @ (BZp @ (Yf - Bk @ x_p))
    if not batch:
        return BSplineCurve._trusted(p, knots.copy(), x_p.reshape(n, dim))
    return [BSplineCurve._trusted(p, knots.copy(), x) for x in x_p.T.reshape(r, n, dim)]


@functools.lru_cache(maxsize=32)
def _gram_inverse(p: int, spans: int, t: bytes) -> np.ndarray:
    """``(B^T B)^-1`` of the basis of :func:`_basis` at the samples ``t`` (bytes; read-only)."""
    B = _basis_values(p, spans, np.frombuffer(t))
    G = np.linalg.inv(B.T @ B)
    G.flags.writeable = False
    return G


def _fit_projected(p: int, spans: int, t: np.ndarray, Y: np.ndarray,
                   constraints: list[tuple[float, int, np.ndarray | None, Any]]
                   ) -> list[BSplineCurve]:
    """:func:`_fit_constrained` of ``r`` fits ``Y (r, m, dim)`` whose constraint rows differ:
    ``(t, order, vectors, values)`` with ``vectors`` None (``c^(order)(t) = values[i]``, of the
    dimension of ``Y``) or ``(r, dim)`` (``vectors[i] . c^(order)(t) = values[i]``). The
    constrained least-squares minimum from its normal equations (Lawson & Hanson, *Solving
    Least Squares Problems* (1974), ch. 20: the unconstrained fit, corrected by the Lagrange
    multipliers of the constraints ``C (B^T B)^-1 C^T lambda = C x_0 - d``) for all fits in
    one stacked solve of their small multiplier systems; ``B^T B`` is shared (kept)."""
    r, m, dim = Y.shape
    knots = _basis(p, spans)[0]
    n = knots.size - p - 1
    B = _basis_values(p, spans, t)
    Gi = _gram_inverse(p, spans, t.tobytes())
    rows, vals = [], []
    eye = np.eye(dim)
    for tc, k, vec, val in constraints:
        b = _basis_row(p, spans, float(tc), k)
        if vec is None:
            rows.append(np.broadcast_to(np.kron(b[None, :], eye), (r, dim, n * dim)))
        else:
            rows.append((b[None, :, None] * np.asarray(vec)[:, None, :]).reshape(r, 1, -1))
        vals.append(np.asarray(val, dtype=float).reshape(r, -1))
    C = np.concatenate(rows, axis=1)  # (r, rows, n dim)
    d = np.concatenate(vals, axis=1)
    X0 = (Gi @ (B.T @ Y)).reshape(r, n * dim)  # the unconstrained fits
    CH = np.einsum("ik,sckj->scij", Gi, C.reshape(r, -1, n, dim)).reshape(r, -1, n * dim)
    K = CH @ np.swapaxes(C, 1, 2)
    lam = np.linalg.solve(K, (np.einsum("sci,si->sc", C, X0) - d)[..., None])[..., 0]
    X = X0 - np.einsum("sci,sc->si", CH, lam)
    return [BSplineCurve._trusted(p, knots.copy(), x) for x in X.reshape(r, n, dim)]


_BASIS_VALUES: dict[tuple[int, int, bytes], np.ndarray] = {}


def _basis_values(p: int, spans: int, t: np.ndarray) -> np.ndarray:
    """The basis of :func:`_basis` at the sample parameters ``t`` (the fits of every quad use the
    same few sets of samples: kept, read-only)."""
    key = (p, spans, t.tobytes())
    B = _BASIS_VALUES.get(key)
    if B is None:
        B = _basis(p, spans)[1](t)
        B.flags.writeable = False
        if len(_BASIS_VALUES) > 64:
            _BASIS_VALUES.clear()
        _BASIS_VALUES[key] = B
    return B


@functools.lru_cache(maxsize=256)
def _basis_row(p: int, spans: int, t: float, k: int) -> np.ndarray:
    """The ``k``-th derivative of the basis of :func:`_basis` at one parameter (read-only)."""
    b = _basis(p, spans)[1](t, k)
    b.flags.writeable = False
    return b


def _samples(spans: int) -> np.ndarray:
    """Interior fit parameters, away from the corners (where the reference map has kinks)."""
    return np.linspace(0.03, 0.97, 8 * spans + 1)


# ------------------------------------------------------------------------------------------------
# spokes
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass
class _Spoke:
    curve: BSplineCurve  # from M_k (t=0) to C (t=1)
    N: BSplineCurve  # carrier: tangent-plane field transversal to the spoke
    T: BSplineCurve  # its derivative (the tangent field of both quads beside it)


def _spokes(ref: _Reference, ideals: list[tuple[np.ndarray, ...]]) -> list[_Spoke]:
    """The spokes (spoke ``k``: the reference ray through the midpoint of side ``k``) and their
    carriers; ``ideals[k]``: the reference's points and cross derivatives along spoke ``k``
    (:func:`_ideals`, the ``c1`` edge of quad ``k``). Each spoke's end conditions hold one row
    of its own (the normal part of its second derivative at the side's midpoint and at the
    centre), so the fits of all spokes are one stacked solve (:func:`_fit_projected`)."""
    half = np.array([0.5])
    N = ref.N
    d0 = ref.data[0]
    q = BSpline.construct_fast(d0.t, np.concatenate([d.c for d in ref.data], axis=1),
                               d0.k)(half)[0].reshape(N, -1)  # (N, 8)
    M = evaluate_curves([side.curve for side in ref.sides], half)[:, 0, 0]
    frames = [side.frame(half) for side in ref.sides]
    nM = np.stack([f[0][0] for f in frames])
    HM = np.stack([f[1][0] for f in frames])
    psi = q[:, 7]
    T = -(np.cos(psi)[:, None] * ref.e1 + np.sin(psi)[:, None] * ref.e2)
    L = q[:, 6]
    d0, dd0n = q[:, 0:3], np.sum(q[:, 3:6] * nM, axis=1)
    d1, dd1n = L[:, None] * T, L * L * np.einsum("ki,ij,kj->k", T, ref.HC, T)
    nC = np.broadcast_to(ref.nC, (N, 3))
    ts = _samples(_SPANS)
    P = np.stack([x[0] for x in ideals])
    D = np.stack([x[1] for x in ideals])
    cons = [(0.0, 0, None, M), (0.0, 1, None, d0), (1.0, 0, None, np.broadcast_to(ref.C, (N, 3))),
            (1.0, 1, None, d1), (0.0, 2, nM, dd0n), (1.0, 2, nC, dd1n)]
    curves = _fit_projected(3, _SPANS, ts, P, cons)
    s1 = evaluate_curves(curves, ts, 1)[:, 1]  # (N, m, 3)
    Nid = _unit(D - (np.sum(D * s1, 2) / np.sum(s1 * s1, 2))[..., None] * s1)
    N0 = _unit(np.cross(d0, nM))
    N1 = _unit(np.cross(d1, ref.nC))
    cons = [(0.0, 0, None, N0), (1.0, 0, None, N1),
            (0.0, 1, nM, np.einsum("ki,kij,kj->k", d0, HM, N0)),
            (1.0, 1, nC, np.einsum("ki,ij,kj->k", d1, ref.HC, N1))]
    carriers = _fit_projected(2, _SPANS, ts, Nid, cons)
    return [_Spoke(c, n, derivative_curve(c)) for c, n in zip(curves, carriers, strict=True)]


# ------------------------------------------------------------------------------------------------
# the quads
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass
class _Edge:
    """One quad edge: its curve, carrier and tangent field, the ideal cross data, and the
    fitted ``a, b`` of ``d = a N + b T``."""

    name: str  # c0, c1, g0, g1
    curve: BSplineCurve
    N: BSplineCurve
    T: BSplineCurve
    sign: float  # +1: a > 0 points where the Coons cross derivative points
    weight: np.ndarray | None = None  # trust in the reference along the edge (fit weights)
    ideal_d: np.ndarray | None = None
    ideal_dd: np.ndarray | None = None
    ab_curve: BSplineCurve | None = None  # the fitted a, b (set with the final slopes)
    a_min: float = 0.0  # the least sign * a along the edge (> 0: the quad does not fold there)


def _quad_edges(k: int, halves: list, spokes: list[_Spoke], ideal: dict[str, tuple],
                ts: np.ndarray, corner: bool) -> dict[str, _Edge]:
    """The four edges of quad ``k`` (module docstring): ``g0`` the first half of loop curve
    ``k``, ``c0`` the second half of curve ``k - 1`` (reversed), ``c1`` spoke ``k``, ``g1`` spoke
    ``k - 1``, with their carriers, tangent fields and the reference's cross data ``ideal``;
    ``corner``: the loop turns by more than ``_FLAT_VERTEX`` at the quad's boundary vertex."""
    (g0, Ng0, Tg0), _ = halves[k]
    _, (c0r, Nc0r, Tc0r) = halves[k - 1]
    c0, Nc0 = c0r.reversed(), Nc0r.reversed()
    Tc0 = Tc0r.reversed()
    Tc0 = BSplineCurve._trusted(Tc0.degree, Tc0.knots, -Tc0.poles)
    s_k, s_p = spokes[k], spokes[k - 1]
    edges = {
        "g0": _Edge("g0", g0, Ng0, Tg0, 1.0),
        "c0": _Edge("c0", c0, Nc0, Tc0, 1.0),
        "c1": _Edge("c1", s_k.curve, s_k.N, s_k.T, 1.0),
        "g1": _Edge("g1", s_p.curve, s_p.N, s_p.T, -1.0),
    }
    for nm, e in edges.items():
        _, e.ideal_d, e.ideal_dd = ideal[nm]
    if corner:
        # a real corner: two sides with different radial data meet along the vertex ray, the
        # reference is kinked there; fit the boundary halves away from it
        w = np.clip(ts / _CORNER_REACH, 0.0, 1.0) ** 2
        edges["g0"].weight = edges["c0"].weight = w
    return edges


#: (edge, end) -> (the other edge at that corner, its end): the cross derivative of an edge at a
#: corner is the derivative of the other edge there (Lakså §9.6.2, the tangent conditions)
_OTHER = {("g0", 0): ("c0", 0), ("g0", 1): ("c1", 0), ("g1", 0): ("c0", 1), ("g1", 1): ("c1", 1),
          ("c0", 0): ("g0", 0), ("c0", 1): ("g1", 0), ("c1", 0): ("g0", 1), ("c1", 1): ("g1", 1)}
#: the corners as (c-edge, end), (g-edge, end): their cross fields must share S_uv there
_CORNERS = ((("c0", 0), ("g0", 0)), (("c1", 0), ("g0", 1)), (("c0", 1), ("g1", 0)),
            (("c1", 1), ("g1", 1)))


def _ab_fit(ab_ideal: np.ndarray, ts: np.ndarray, weights: list, values: np.ndarray,
            slopes: np.ndarray | None = None) -> list[BSplineCurve]:
    """The cubics ``a, b`` of several edges closest to their ideal ones (``ab_ideal``, at
    ``ts``), with the edges' end values ``values`` (edge, end, ``[a, b]``) and, when given, end
    slopes ``slopes``; one stacked fit per fit weight."""
    cons = [(float(end), 0, values[:, end]) for end in (0, 1)]
    if slopes is not None:
        cons += [(float(end), 1, slopes[:, end]) for end in (0, 1)]
    return _fit_constrained(3, _SPANS, ts, ab_ideal, cons, weights)


def _solve_quads(quad_edges: list[dict[str, _Edge]],
                 twists: list[dict[tuple[int, int], np.ndarray]], tol: float
                 ) -> list[dict[tuple[int, int], float]]:
    """End values and slopes of ``a, b`` on the four edges of every quad: values from the
    tangent conditions, slopes from the reference twist ``S_uv`` at each corner, corrected
    (least change) so that the in-plane parts of the twist seen from the two edges of a corner
    agree exactly. Returns per quad the normal part of the twist left unmatched at each corner
    ``(u, v)``. The small least-squares problems of the edge ends, the samples and the corners
    of all quads are each solved as one stack (pseudo-inverses); sets each edge's fitted
    ``ab_curve`` and ``a_min``."""
    ts = _samples(_SPANS)
    x01 = np.array([0.0, 1.0])
    tt = np.concatenate([x01, ts])
    names = list(quad_edges[0])
    Q, ne = len(quad_edges), len(names)
    es = [q[nm] for q in quad_edges for nm in names]  # edge i of quad k at ne * k + i
    r = len(es)
    J = evaluate_curves([e.curve for e in es] + [e.N for e in es] + [e.T for e in es], tt, 1)
    der = J[:r, 1, :2].reshape(Q, ne, 2, -1)  # the edges' tangents at their ends
    Nj, Tj = J[r:2 * r], J[2 * r:]  # (r, 2, 2 + m, 3)
    G = np.stack([Nj[:, 0], Tj[:, 0]], axis=-1)  # (r, 2 + m, 3, 2): [N, T] at ends, samples
    Gt = np.swapaxes(G, -1, -2)
    # their pseudo-inverses (N, T independent: the normal equations, a 2x2 inverse in closed
    # form); a carrier along its tangent somewhere: least norm
    g = Gt @ G
    det = g[..., 0, 0] * g[..., 1, 1] - g[..., 0, 1] * g[..., 1, 0]
    if np.all(det > 0.0):
        adj = np.stack([g[..., 1, 1], -g[..., 0, 1], -g[..., 1, 0], g[..., 0, 0]], axis=-1)
        Gp = (adj / det[..., None]).reshape(g.shape) @ Gt
    else:
        Gp = np.linalg.pinv(G)
    A, Ap = G[:, :2], Gp[:, :2]
    oi = np.array([[names.index(_OTHER[nm, end][0]) for end in (0, 1)] for nm in names])
    oe = np.array([[_OTHER[nm, end][1] for end in (0, 1)] for nm in names])
    tgt = der[:, oi, oe].reshape(r, 2, -1)  # the other edge's tangent at each end
    ab = np.einsum("ekij,ekj->eki", Ap, tgt)  # (r, 2, 2)
    res = np.linalg.norm(tgt - np.einsum("ekij,ekj->eki", A, ab), axis=-1)
    lim = np.maximum(tol, 1e-7 * np.linalg.norm(tgt, axis=-1))
    if np.any(res > lim):
        j, end = np.argwhere(res > lim)[0]
        k, nm = int(j) // ne, names[int(j) % ne]
        other = _OTHER[nm, int(end)][0]
        raise CompatibilityError(
            f"quad {k}: at the corner of its edges {nm} and {other} the tangent of "
            f"{other} leaves the tangent plane along {nm} by {res[j, end]:.3g}; the "
            "boundary curves must meet inside the neighbours' tangent planes for a G1 "
            "fill"
        )
    ab_ideal = np.einsum("emij,emj->emi", Gp[:, 2:], np.stack([e.ideal_d for e in es]))
    weights = [e.weight for e in es]
    slope = evaluate_curves(_ab_fit(ab_ideal, ts, weights, ab), x01, 1)[:, 1]
    # the corners (c-edge, end), (g-edge, end) of every quad: (Q, corner, member, ...)
    ii = np.array([[names.index(e1), names.index(e2)] for (e1, _), (e2, _) in _CORNERS])
    jj = np.array([[t1, t2] for (_, t1), (_, t2) in _CORNERS])
    keys = [({"c0": 0, "c1": 1}[e1], {"g0": 0, "g1": 1}[e2]) for (e1, _), (e2, _) in _CORNERS]
    has = np.array([[key in tw for key in keys] for tw in twists])  # (Q, 4)
    zero = np.zeros(tgt.shape[-1])
    TW = np.array([[tw.get(key, zero) for key in keys] for tw in twists])  # (Q, 4, 3)

    def at(x):  # (r, 2, ...) per edge end -> (Q, 4, 2, ...) per corner member
        return x.reshape((Q, ne) + x.shape[1:])[:, ii, jj]

    Nc, dNc, Tc, dTc = at(Nj[:, 0, :2]), at(Nj[:, 1, :2]), at(Tj[:, 0, :2]), at(Tj[:, 1, :2])
    abc = at(ab)
    a, b = abc[..., :1], abc[..., 1:]
    s_tw = np.einsum("qcmij,qcmj->qcmi", at(Ap), TW[:, :, None] - a * dNc - b * dTc)
    S = np.where(has[:, :, None, None], s_tw, at(slope)).reshape(Q, 4, 4)
    ad = a * dNc + b * dTc
    rs = -ad[:, :, 0] + ad[:, :, 1]  # (Q, 4, 3)
    cols = np.stack([Nc[:, :, 0], Tc[:, :, 0], -Nc[:, :, 1], -Tc[:, :, 1]], axis=-1)
    scales = np.linalg.norm(cols, axis=-2)  # (Q, 4, 4)
    Ass = cols / scales[..., None, :]
    # the four columns span the common tangent plane (rank 2): the pseudo-inverse leaves the
    # normal part of r alone (the twist the carriers' curvatures disagree on)
    Asp = np.linalg.pinv(Ass, rcond=1e-7)

    def solve(S):
        y0 = S * scales
        y = y0 + np.einsum("qcij,qcj->qci", Asp, rs - np.einsum("qcij,qcj->qci", Ass, y0))
        return y / scales, np.linalg.norm(rs - np.einsum("qcij,qcj->qci", Ass, y), axis=-1)

    xx, mis = solve(S)
    abq = ab.reshape(Q, ne, 2, 2)[:, ii]  # (Q, 4, member, end, 2)
    size_ab = np.maximum(np.max(np.abs(abq), axis=(2, 3, 4)), 1e-300)
    # at a boundary vertex where the sides' radial data differ the reference has no usable
    # twist (a real corner between unlike neighbours): start from the linear a, b instead (as
    # coons_g1 does)
    wild = ~has & (np.max(np.abs(xx), axis=-1) > _WILD_SLOPE * size_ab)
    if np.any(wild):
        xl, ml = solve((abq[:, :, :, 1] - abq[:, :, :, 0]).reshape(Q, 4, 4))
        xx, mis = np.where(wild[..., None], xl, xx), np.where(wild, ml, mis)
    slopes = np.empty((Q, ne, 2, 2))
    slopes[:, ii, jj] = xx.reshape(Q, 4, 2, 2)
    fits = _ab_fit(ab_ideal, ts, weights, ab, slopes.reshape(r, 2, 2))
    signs = np.array([e.sign for e in es])
    a = evaluate_curves(fits, _FOLD_T)[:, 0, :, 0]  # a along each edge
    a_min = np.min(a * signs[:, None], axis=1)
    for e, f, m in zip(es, fits, a_min, strict=True):
        e.ab_curve, e.a_min = f, float(m)
    return [dict(zip(keys, map(float, m), strict=True)) for m in mis]


_FOLD_T = np.linspace(0.0, 1.0, 201)[1:-1]  # where a must keep its sign (the quad not fold)


def _cross_fields(quad_edges: list[dict[str, _Edge]]) -> list[dict[str, BSplineCurve]]:
    """``d = a N + b T`` with the fitted cubic splines ``a, b`` of every edge of every quad, as
    exact splines (Greville collocation in the product space): the edges whose carriers and
    tangent fields share their spaces are evaluated and collocated together."""
    es = [(k, e) for k, q in enumerate(quad_edges) for e in q.values()]
    for k, e in es:
        if e.a_min <= 0.0:
            raise GeometryError(
                f"quad {k}: along its edge {e.name} the transversal part of the cross-boundary "
                "tangent changes sign: the quad would fold; the hole is too far from convex "
                "for a split at one centre"
            )
    sa = SplineSpace.of_curve(es[0][1].ab_curve)  # a, b: the cubics of _ab_fit, one space
    groups: dict[tuple, list[int]] = {}
    spaces: dict[tuple, SplineSpace] = {}
    for i, (_, e) in enumerate(es):
        key = tuple((c.degree, c.knots.tobytes(), c.domain) for c in (e.N, e.T))
        if key not in spaces:
            sN, sT = SplineSpace.of_curve(e.N), SplineSpace.of_curve(e.T)
            spaces[key] = union([product(sa, sN), product(sa, sT)])
        groups.setdefault(key, []).append(i)
    out: list[Any] = [None] * len(es)
    for key, idx in groups.items():
        target, g = spaces[key], len(idx)
        x = target.greville()
        ab = evaluate_curves([es[i][1].ab_curve for i in idx], x)[:, 0].transpose(1, 0, 2)
        NT = evaluate_curves([es[i][1].N for i in idx] + [es[i][1].T for i in idx], x)
        NT = NT[:, 0].transpose(1, 0, 2)  # (n, 2 g, dim)
        V = ab[:, :, :1] * NT[:, :g] + ab[:, :, 1:] * NT[:, g:]  # (n, g, dim)
        coef = target.represent(V.reshape(x.size, -1)).reshape(V.shape).transpose(1, 0, 2)
        coef = np.ascontiguousarray(coef)  # finite poles of the target space: no checks
        for j, i in enumerate(idx):
            out[i] = BSplineCurve._trusted(target.degree, target.knots.copy(), coef[j])
    it = iter(out)
    return [{nm: next(it) for nm in q} for q in quad_edges]


def _second_fields(quad_edges: list[dict[str, _Edge]], d: list[dict[str, BSplineCurve]]
                   ) -> list[dict[str, BSplineCurve]]:
    """The second cross derivatives of the four edges of every quad: degree-5 splines closest
    to the reference's, with the corner values the quintic boolean sum needs (``S_uu``/``S_vv``
    = the other edge's second derivative, ``S_uuv``/``S_uvv`` = the other cross field's second
    derivative, one ``S_uuvv`` shared by both edges of a corner); the edges of all quads in two
    stacked fits (per fit weight)."""
    ts = _samples(_SPANS)
    x01 = np.array([0.0, 1.0])
    names = list(quad_edges[0])
    Q, ne = len(quad_edges), len(names)
    es = [q[nm] for q in quad_edges for nm in names]
    r = len(es)
    J = evaluate_curves([e.curve for e in es] + [dq[nm] for dq in d for nm in names], x01,
                        2)[:, 2].reshape(2, Q, ne, 2, -1)  # [curve, d][quad, edge, end]
    oi = np.array([[names.index(_OTHER[nm, end][0]) for nm in names] for end in (0, 1)])
    oe = np.array([[_OTHER[nm, end][1] for nm in names] for end in (0, 1)])
    Y = np.stack([e.ideal_dd for e in es])
    weights = [e.weight for e in es]
    # c(end) = the other edge's S_uu/S_vv (i = 0), c'(end) = its cross field's (i = 1)
    cons = [(float(end), i, J[i][:, oi[end], oe[end]].reshape(r, -1))
            for end in (0, 1) for i in (0, 1)]
    first = _fit_constrained(5, _SPANS, ts, Y, cons, weights)
    second = evaluate_curves(first, x01, 2)[:, 2].reshape(Q, ne, 2, -1)
    extra = [(float(end), 2,
              (0.5 * (second[:, :, end] + second[:, oi[end], oe[end]])).reshape(r, -1))
             for end in (0, 1)]
    it = iter(_fit_constrained(5, _SPANS, ts, Y, cons + extra, weights))
    return [{nm: next(it) for nm in names} for _ in quad_edges]


#: the quintic Hermite basis in Bernstein form, in the order [value at 0, value at 1, first
#: derivative at 0, at 1, second derivative at 0, at 1]
_QUINTIC = ((1, 1, 1, 0, 0, 0), (0, 0, 0, 1, 1, 1), (0, 0.2, 0.4, 0, 0, 0),
            (0, 0, 0, -0.4, -0.2, 0), (0, 0, 0.05, 0, 0, 0), (0, 0, 0, 0.05, 0, 0))


def _hermite_matrix(jets: np.ndarray) -> np.ndarray:
    """``M[q][k][l] = data_l^(k // 2)(k % 2)``: the corner jets of the six data of one direction
    of each quad (values, first and second cross derivatives at both ends), read from their
    derivative tables ``jets (Q, 6, 3, m, dim)`` at ``m`` parameters from 0 to 1."""
    E = jets[:, :, :, [0, -1]]  # (Q, 6, 3, 2, dim)
    return E.reshape(E.shape[0], 6, 6, E.shape[-1]).transpose(0, 2, 1, 3)


def _quintic_coons(data: Sequence[tuple[list[BSplineCurve], list[BSplineCurve]]]
                   ) -> tuple[list[BSplineSurface], float, float]:
    """The boolean sums of quintic Hermite interpolation in u (data ``c``: ``S, S_u, S_uu`` at
    ``u = 0, 1``) and in v (data ``g``) (Lakså (9.37) with the quintic Hermite basis in place of
    the cubic one of (9.39)) of every quad ``(c, g)`` of ``data``, each as one exact surface;
    returns them with the largest disagreement of the two readings of the corner jets and their
    largest measured deviation from the formula. The quads are brought into their common spaces
    together (:func:`directions`) and measured together on a 13 x 13 grid; one evaluation of
    all data gives both the corner jets and the formula's values."""
    N = len(data)
    s = np.linspace(0.0, 1.0, 13)
    J = evaluate_curves([x for c, g in data for x in c + g], s, 2)  # (12 N, 3, 13, dim)
    J = J.reshape(N, 12, 3, s.size, J.shape[-1])
    Mc, Mg = _hermite_matrix(J[:, :6]), _hermite_matrix(J[:, 6:]).transpose(0, 2, 1, 3)
    M = 0.5 * (Mc + Mg)
    mismatch = float(np.max(np.max(np.linalg.norm(Mc - Mg, axis=3), axis=(1, 2)) / np.maximum(
        1.0, np.max(np.linalg.norm(M, axis=3), axis=(1, 2)))))
    Q = _quintic_blends()
    surfs = boolean_sums(directions([g for _, g in data], Q, "u"),
                         directions([c for c, _ in data], Q, "v"), M)
    # the formula on the 13 x 13 grid against an independent evaluation of the surfaces
    bs = BSpline.construct_fast(Q[0].space.knots, np.array(_QUINTIC).T, 5)(s).T  # (6, 13)
    ref = sum_grid(bs, J[:, :6, 0], bs, J[:, 6:, 0], M)  # (N, 13 u, 13 v, dim)
    dev = float(np.max(np.linalg.norm(evaluate_grids(surfs, s, s) - ref, axis=3)))
    return surfs, mismatch, dev


@functools.cache
def _quintic_blends() -> tuple:
    """The six quintic Hermite blends (:data:`_QUINTIC`), built once."""
    return tuple(bernstein_blend(f"Q{i}", b) for i, b in enumerate(_QUINTIC))


# ------------------------------------------------------------------------------------------------
# reading and orienting the loop
# ------------------------------------------------------------------------------------------------


def _halves(c: BSplineCurve) -> tuple[BSplineCurve, BSplineCurve]:
    """The two halves of a curve on [0, 1], each reparametrised to [0, 1] (a knot within
    round-off of 1/2 is taken as 1/2)."""
    k = c.knots.copy()
    k[np.abs(k - 0.5) < 1e-10] = 0.5
    c = BSplineCurve._trusted(c.degree, k, c.poles, c.weights)
    return tuple(h.reparametrize(0.0, 1.0) for h in c.split(0.5))


def _read_sides(curves: list[BSplineCurve], surfaces: list[BSplineSurface],
                order: list[tuple[int, bool]], tol: float) -> list[_Side]:
    """The loop members on [0, 1] with their neighbours; checks that each neighbour touches its
    curve. All sides are projected on their neighbours at once: the samples ``_T`` from sample
    grids, then every parameter set of ``_PARAM_SETS`` by Newton from them; the neighbours'
    frames there come from that projection's derivative tables."""
    cs, Fs = [], []
    for i, flip in order:
        c = curves[i].reparametrize(0.0, 1.0)
        cs.append(c.reversed() if flip else c)
        Fs.append(surfaces[i])
    s, w = lie_on(cs, Fs, _T, tol, [f"neighbour {i} does not touch boundary curve {i}"
                                    for i, _ in order],
                  "pass the face whose edge this curve is, in the order of the curves")
    sides = [_Side(i, c, F, si, wi)
             for (i, _), c, F, si, wi in zip(order, cs, Fs, s, w, strict=True)]
    tt = np.concatenate(_PARAM_SETS)
    guess = (np.stack([np.interp(tt, _T, x.s) for x in sides]),
             np.stack([np.interp(tt, _T, x.w) for x in sides]))
    su, sw, _, D = project_to_surfaces(Fs, np.stack([c.curve.evaluate(tt) for c in sides]),
                                       guess, jets=True)
    # the frames at every parameter set, from the projection's derivative tables there
    n, H = _forms(D)
    n, H = n.reshape(len(sides), tt.size, 3), H.reshape(len(sides), tt.size, 3, 3)
    for side, a, b, ns, Hs in zip(sides, su, sw, n, H, strict=True):
        _store_sets(side.params, _PARAM_SETS, a, b)
        _store_sets(side.jets, _PARAM_SETS, ns, Hs)
    return sides


def _fill_normals(sides: list[_Side], inward: np.ndarray) -> np.ndarray:
    """Per side: +1 where the fill (normal = loop tangent x inward direction) agrees with the
    neighbour's normal at the curve's middle, -1 where it does not (all curves evaluated at
    once)."""
    t = np.array([0.5])
    # the neighbours' own normals: the sides' signs are still +1
    n = np.stack([side.frame(t)[0][0] for side in sides])
    D = evaluate_curves([side.curve for side in sides], t, 1)[:, :, 0]
    return np.sign(np.sum(np.cross(D[:, 1], inward - D[:, 0]) * n, axis=1))


def _orient(sides: list[_Side], order: list[tuple[int, bool]]
            ) -> tuple[list[_Side], list[tuple[int, bool]]]:
    """Run the loop so that the fill's normals continue the neighbours' (by majority)."""
    inward = evaluate_curves([s.curve for s in sides], _T)[:, 0].mean(axis=(0, 1))
    if np.sum(_fill_normals(sides, inward)) >= 0:
        return sides, order
    out = []
    for side in sides[::-1]:
        rev = _Side(side.index, side.curve.reversed(), side.F, side.s[::-1].copy(),
                    side.w[::-1].copy())
        # the reversed curve at x is the curve at 1 - x: every parameter set is symmetric
        # about 1/2, so what is known of the side is known of its reversal, permuted
        for x, perm in zip(_PARAM_SETS, _MIRRORS, strict=True):
            key = x.tobytes()
            for known, kept in ((side.params, rev.params), (side.jets, rev.jets)):
                if key in known:
                    kept[key] = tuple(a[perm] for a in known[key])
        out.append(rev)
    return out, [(i, not f) for i, f in order[::-1]]


def _orient_normals(sides: list[_Side]) -> None:
    """Set each side's sign so that :meth:`_Side.frame` gives the fill's orientation (normal
    ``c' x N``, ``N`` the carrier pointing into the hole; the curves and carriers of all sides
    evaluated at once)."""
    t = np.array([0.5])
    d = evaluate_curves([side.curve for side in sides], t, 1)[:, 1, 0]
    fill_n = np.cross(d, evaluate_curves([side.N for side in sides], t)[:, 0, 0])
    for side, f in zip(sides, fill_n, strict=True):
        side.sign = 1.0
        side.sign = -1.0 if f @ side.frame(t)[0][0] < 0 else 1.0


# ------------------------------------------------------------------------------------------------
# measuring
# ------------------------------------------------------------------------------------------------


def _normal_curvatures(X: np.ndarray, H: np.ndarray) -> np.ndarray:
    return np.einsum("mi,mij,mj->m", X, H, X)


@functools.lru_cache(maxsize=64)
def _edge_basis(knots: bytes, p: int) -> np.ndarray:
    """The dense basis of degree ``p`` on ``knots`` and its first two derivatives at the edge
    samples :func:`_measure_t` and then at the ends 0, 1: ``(3, m + 2, n)`` (the quads of every
    fill of one kind share their spaces: kept, read-only)."""
    kn = np.frombuffer(knots, dtype=float)
    x = np.concatenate([_measure_t(), [0.0, 1.0]])
    b = BSpline.construct_fast(kn, np.eye(kn.size - p - 1), p)
    B = np.stack([b(x, k) for k in range(3)])
    B.flags.writeable = False
    return B


def _measure(quads, sides, C, nC, order, mismatch, size) -> FillReport:
    """Normal angles, gaps and normal-curvature jumps across every boundary curve and spoke,
    sampled at interior points of each edge: all quads are evaluated in one pass, on all four
    of their edges, and all neighbours in one, along their whole curves."""
    N = len(quads)
    t = _measure_t()
    m = t.size
    # per quad, its edges v = 0, u = 0, u = 1, v = 1 (in that order, m points each): the quads
    # of one space share the dense basis tables at t and at the ends 0, 1 (Piegl & Tiller A3.6,
    # on iso-lines), one contraction per direction; rational ones by the quotient rule (A4.4)
    A = np.empty((3, 3, N, 4, m, quads[0].dim + 1))
    rational = [q.is_rational for q in quads]
    for (pu, pv, _, ku, kv), g in same_spaces(quads).items():
        Bu, Bv = _edge_basis(ku, pu), _edge_basis(kv, pv)
        src = np.stack([quads[q].homogeneous for q in g])  # (G, nu, nv, 4)
        G, nu, nv, d = src.shape
        # edges v = 0, 1: (G, nu, d, l, e) at the ends in v, then t in u
        Y = (src.transpose(0, 1, 3, 2) @ Bv[:, m:].reshape(6, nv).T)
        Au = (Bu[:, :m].reshape(3 * m, nu) @ Y.reshape(G, nu, d * 6)).reshape(G, 3, m, d, 3, 2)
        Au = Au.transpose(1, 4, 0, 5, 2, 3)  # (k, l, G, e, m, d)
        # edges u = 0, 1: the ends in u, then t in v
        Z = (Bu[:, m:].reshape(6, nu) @ src.reshape(G, nu, nv * d)).reshape(G, 6, nv, d)
        Av = (Bv[:, :m].reshape(3 * m, nv)[None, None] @ Z[:, :, None]).reshape(G, 3, 2, 3, m, d)
        Av = Av.transpose(1, 3, 0, 2, 4, 5)  # (k, l, G, e, m, d)
        A[:, :, g] = np.stack([Au[:, :, :, 0], Av[:, :, :, 0], Av[:, :, :, 1], Au[:, :, :, 1]], 3)
    A = A.reshape(3, 3, N * 4 * m, -1)
    D = _rational_derivs_2d(A, 2) if any(rational) else A[..., :-1]
    nQ, HQ = _forms(D)
    P, Sv = D[0, 0].reshape(N, 4, m, 3), D[0, 1].reshape(N, 4, m, 3)
    nQ, HQ = nQ.reshape(N, 4, m, 3), HQ.reshape(N, 4, m, 3, 3)
    nxt = (np.arange(N) + 1) % N

    # boundary: side k's first half is quad k's v = 0, its second half quad k+1's u = 0
    # (reversed), at the curve parameters _side_measure_t()
    ts = _side_measure_t()
    frames = [side.frame(ts) for side in sides]  # fill-oriented neighbour normals and forms
    nF, HF = np.concatenate([f[0] for f in frames]), np.concatenate([f[1] for f in frames])
    B = evaluate_curves([side.curve for side in sides], ts, 1)  # (N, 2, m, 3), side by side
    B = B.transpose(1, 0, 2, 3).reshape(2, -1, B.shape[-1])
    Pq = np.concatenate([P[:, 0], P[nxt, 1]], axis=1).reshape(-1, 3)
    nq = np.concatenate([nQ[:, 0], nQ[nxt, 1]], axis=1).reshape(-1, 3)
    Hq = np.concatenate([HQ[:, 0], HQ[nxt, 1]], axis=1).reshape(-1, 3, 3)
    b_gap = float(np.max(np.linalg.norm(Pq - B[0], axis=1)))
    X = _unit(np.cross(nq, B[1]))
    kF = np.sign(np.sum(nq * nF, 1)) * _normal_curvatures(X, HF)
    angles = _line_angles(nq, nF).reshape(N, -1).max(axis=1)
    jumps = np.abs(_normal_curvatures(X, Hq) - kF).reshape(N, -1).max(axis=1)
    b_ang = {side.index: float(a) for side, a in zip(sides, angles, strict=True)}
    b_jump = {side.index: float(j) for side, j in zip(sides, jumps, strict=True)}

    # spokes: quad k's u = 1 against quad k+1's v = 1
    Pa, Sa, na, Ha = (x[:, 2].reshape(-1, *x.shape[3:]) for x in (P, Sv, nQ, HQ))
    Pb, nb, Hb = (x[nxt, 3].reshape(-1, *x.shape[3:]) for x in (P, nQ, HQ))
    s_gap = float(np.max(np.linalg.norm(Pa - Pb, axis=1)))
    X = _unit(np.cross(na, Sa))
    kb = np.sign(np.sum(na * nb, 1)) * _normal_curvatures(X, Hb)
    angles = _line_angles(na, nb).reshape(N, -1).max(axis=1)
    jumps = np.abs(_normal_curvatures(X, Ha) - kb).reshape(N, -1).max(axis=1)
    s_ang = {k: float(a) for k, a in enumerate(angles)}
    s_jump = {k: float(j) for k, j in enumerate(jumps)}
    every = list(b_jump.values()) + list(s_jump.values())
    reached = "G2" if max(every) * size <= _G2_JUMP else "G1"
    return FillReport(
        boundary_angles=b_ang, seam_angles=s_ang, boundary_gap=b_gap, seam_gap=s_gap,
        boundary_curvature_jumps=b_jump, seam_curvature_jumps=s_jump, continuity=reached,
        centre=C, centre_normal=nC, methods={s.index: s.method for s in sides},
        twist_mismatch=mismatch, order=order,
    )


# ------------------------------------------------------------------------------------------------
# the construction
# ------------------------------------------------------------------------------------------------


def fill(
    boundary: Sequence[Any],
    neighbours: Sequence[Any],
    continuity: str = "G1",
    *,
    twist_policy: str = "average",
    tol: float | None = None,
    report: bool = False,
) -> PatchSet | tuple[PatchSet, FillReport]:
    """Close an N-sided hole (N = 3..6) with N exact B-spline quads meeting at a centre, G1 to
    the neighbouring faces and G1 between the quads (Lakså (2022) ch. 14, extended to N sides;
    the construction and its decisions are in the module docstring).

    Args:
        boundary: N boundary curves forming one closed loop, in any order and orientation
            (B-splines, OCC edges, CadQuery/build123d edges).
        neighbours: one per boundary curve, in the same order: the face the fill must meet
            tangentially along that curve (a :class:`BSplineSurface`, an OCC face or surface, a
            CadQuery/build123d face). The curve must lie on it (within ``tol``).
        continuity: ``"G1"`` or ``"G2"``. Both build the same fill (G1 exactly, curvature
            matched approximately, see the module docstring); the report says which was
            reached, with the measured curvature jumps.
        twist_policy: what to do at a boundary vertex where the two neighbours' second
            fundamental forms disagree on the mixed term (no regular G1 quad matches both
            cross-derivatives there): ``"average"`` (default; the normal angle it costs near
            that vertex is measured and reported) or ``"strict"`` (raise).
        tol: largest accepted gap between curve ends and between a curve and its neighbour
            (default ``tolerance.gap``).
        report: also return a :class:`FillReport`.

    Returns:
        A :class:`PatchSet` of N quads; quad ``k`` has its corner ``(0, 0)`` at the start of
        loop curve ``k``, ``(1, 0)`` at that curve's midpoint, ``(0, 1)`` at the midpoint of
        the previous curve and ``(1, 1)`` at the centre. ``shared`` lists the spokes (quad
        ``k``'s edge ``u1`` is quad ``k+1``'s edge ``v1``, G1). ``fidelity.continuity`` holds
        the measured normal angles in radians per boundary curve (``"curve i"``) and spoke;
        ``fidelity.exact`` says that every quad reproduces its boolean-sum formula to round-off
        and that its corner data agree.

    Raises:
        InputError: fewer than 3 or more than 6 curves, a neighbour count that differs, a bad
            option or object.
        CompatibilityError: the boundary is not closed; a neighbour does not touch its curve;
            a boundary curve leaves the tangent plane of the neighbour across a vertex (no G1
            fill exists there); with ``twist_policy="strict"``, incompatible neighbour
            curvatures at a vertex.
        GeometryError: degenerate curves or neighbours, a hole the split cannot cover.
    """
    raw, neigh = list(boundary), list(neighbours)
    if not 3 <= len(raw) <= 6:
        raise InputError(f"fill needs 3 to 6 boundary curves, got {len(raw)}")
    if len(neigh) != len(raw):
        raise InputError(
            f"fill needs one neighbour face per boundary curve: {len(raw)}, got {len(neigh)}"
        )
    if continuity not in _CONTINUITIES:
        raise InputError(f"continuity must be one of {_CONTINUITIES}, got {continuity!r}")
    if twist_policy not in ("average", "strict"):
        raise InputError(f"twist_policy must be 'average' or 'strict', got {twist_policy!r}")
    tol = tolerance.current().gap if tol is None else float(tol)
    curves = [as_curve(c, f"boundary curve {i}").with_dim(3) for i, c in enumerate(raw)]
    for i, c in enumerate(curves):
        if c.periodic:
            curves[i] = c.clamped()
        pts = curves[i].evaluate(np.linspace(*curves[i].domain, 33))
        length = float(np.sum(np.linalg.norm(np.diff(pts, axis=0), axis=1)))
        if length <= tol:
            raise GeometryError(f"boundary curve {i} is degenerate: its length is {length:.3g}")
    surfaces = [as_surface(f, f"neighbour {i}") for i, f in enumerate(neigh)]
    order = _chain(curves, tol)
    size = model_size(np.concatenate([c.poles for c in curves]))

    sides, order = _orient(_read_sides(curves, surfaces, order, tol), order)
    N = len(sides)
    centroid = np.mean([s.curve.evaluate(_T).mean(axis=0) for s in sides], axis=0)
    _side_fields(sides, centroid)
    _orient_normals(sides)

    t = np.array([0.5])
    B = np.concatenate([s.curve.evaluate(t) for s in sides])
    frames = [s.frame(t) for s in sides]
    C, nC, HC = _centre(B, np.concatenate([f[0] for f in frames]),
                        np.concatenate([f[1] for f in frames]), centroid, size)
    ref = _Reference(sides, C, nC, HC)
    ts = _samples(_SPANS)
    ideal, twists = _ideals(ref, ts)
    spokes = _spokes(ref, [ideal[k]["c1"] for k in range(N)])

    pieces = [(_halves(side.curve), _halves(side.N)) for side in sides]
    tangents = _tangent_fields([c[h] for c, _ in pieces for h in (0, 1)])
    halves = [tuple((c[h], n[h], tangents[2 * k + h]) for h in (0, 1))
              for k, (c, n) in enumerate(pieces)]
    # the turn of the loop at each boundary vertex: curve k leaves it, curve k - 1 arrives
    ends = evaluate_curves([h[0][0] for h in halves] + [h[1][0] for h in halves],
                           np.array([0.0, 1.0]), 1)[:, 1]
    ta, tb = ends[:N, 0], np.roll(ends[N:, 1], 1, axis=0)
    turn = np.arctan2(np.linalg.norm(np.cross(ta, tb), axis=1), np.sum(ta * tb, axis=1))
    quad_edges = [_quad_edges(k, halves, spokes, ideal[k], ts, bool(turn[k] > _FLAT_VERTEX))
                  for k in range(N)]
    mismatch = {}
    for k, (edges, mm) in enumerate(zip(quad_edges, _solve_quads(quad_edges, twists, tol),
                                        strict=True)):
        mismatch[k] = mm[0, 0]
        if twist_policy == "strict" and mm[0, 0] > max(tol, 1e-9 * size):
            raise CompatibilityError(
                f"at the vertex where boundary curves {sides[k - 1].index} and {sides[k].index} "
                f"meet ({np.round(edges['g0'].curve.evaluate(np.array([0.0]))[0], 6).tolist()}) "
                f"the two neighbours' curvatures disagree: the twist conditions differ by "
                f"{mm[0, 0]:.3g} along the normal, so no regular G1 quad matches both; use "
                "twist_policy='average' to accept (and measure) a normal angle near it"
            )
    data = []
    cross = _cross_fields(quad_edges)
    for e, d, dd in zip(quad_edges, cross, _second_fields(quad_edges, cross), strict=True):
        data.append(([e["c0"].curve, e["c1"].curve, d["c0"], d["c1"], dd["c0"], dd["c1"]],
                     [e["g0"].curve, e["g1"].curve, d["g0"], d["g1"], dd["g0"], dd["g1"]]))
    quads, corner_dev, formula_dev = _quintic_coons(data)
    shared = [(k, "u1", (k + 1) % N, "v1", "G1") for k in range(N)]
    rep = _measure(quads, sides, C, nC, order, mismatch, size)
    exact = formula_dev <= tolerance.current().exact * size and corner_dev <= _CORNER_ROUNDOFF
    cont = {f"curve {i}": ("G1", a) for i, a in sorted(rep.boundary_angles.items())}
    cont.update({f"spoke {k}": ("G1", a) for k, a in sorted(rep.seam_angles.items())})
    note = (
        f"N-sided fill (Lakså ch. 14, N = {N}): {N} quintic-Hermite Coons quads; continuity "
        f"reached {rep.continuity}; largest normal angle {rep.max_angle:.3g} rad (boundary "
        f"{max(rep.boundary_angles.values()):.3g}, seams {max(rep.seam_angles.values()):.3g}); "
        f"gaps boundary {rep.boundary_gap:.3g}, seams {rep.seam_gap:.3g}; largest curvature "
        f"jump boundary {max(rep.boundary_curvature_jumps.values()):.3g}, seams "
        f"{max(rep.seam_curvature_jumps.values()):.3g} (1/length); quads {formula_dev:.2g} from "
        f"their formula, corner data agree to {corner_dev:.2g}; neighbour fields "
        + ", ".join(f"curve {i} {m}" for i, m in sorted(rep.methods.items()))
    )
    ps = PatchSet(quads, shared, Fidelity(exact=exact, max_deviation=formula_dev,
                                          continuity=cont, note=note))
    return (ps, rep) if report else ps
