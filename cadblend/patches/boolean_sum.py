"""Boolean-sum surfaces (Lakså (2022) (9.37)) assembled exactly as one B-spline/NURBS surface.

Every Coons and Gordon surface of this package has the form

    S(u, v) = sum_l b_l(u) c_l(v) + sum_k bb_k(v) g_k(u) - sum_{k,l} bb_k(v) M_kl b_l(u),

with univariate *blends* ``b_l(u)``, ``bb_k(v)`` (linear (9.38), cubic Hermite (9.39), a
B-function and its complement, cardinal splines (9.41)) and univariate *data* ``c_l(v)``,
``g_k(u)`` (boundary or network curves and cross-boundary derivative curves, all B-splines on
[0, 1]); ``M_kl`` is the data at the intersections (corner points, corner derivatives, twists,
network intersection points). Each product is a tensor product of two univariate functions, so
with ``D_u(u)`` the product of the distinct denominators met in u (rational curves, rational
B-function) and likewise ``D_v``, the homogeneous numerator ``S D_u D_v`` is a sum of tensor
products of univariate *splines*: it lies exactly in the tensor space of the two directions'
common spaces (:func:`cadblend.patches.spline_space.product` and ``union``).

A direction is brought into its common space once (:class:`Direction`: the coefficients of its
blends, data and denominator there, by Greville collocation, :func:`direction`, or given
directly, as the Gordon construction does for its fitted families); :func:`boolean_sum` then
forms the surface poles as sums of outer products. Nothing here is an approximation: a
transcendental blend must be turned into a spline before it gets here.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence

import numpy as np
from scipy.interpolate import BSpline

from .. import tolerance
from ..errors import ExactnessError, GeometryError, InputError
from ..nurbs import BSplineCurve, BSplineSurface
from ..nurbs.stacked import evaluate_curves, homogeneous_tables
from .spline_space import SplineSpace, product, union

__all__ = [
    "Blend",
    "Direction",
    "hermite_blends",
    "linear_blends",
    "bernstein_blend",
    "unit_curve",
    "direction",
    "directions",
    "boolean_sum",
    "boolean_sums",
    "assemble",
    "evaluate_sum",
    "sum_grid",
    "sum_values",
]


# ------------------------------------------------------------------------------------------------
# blends
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Blend:
    """A univariate blending function on [0, 1], exactly a (rational) spline.

    Attributes:
        name: for messages.
        numerator: ``b(t) * den(t)`` (the whole function when ``den`` is None).
        space: the space of ``numerator`` (and of ``den``).
        den: the denominator, shared by the blends of one family, or None.
        value: the construction's own evaluator of ``b`` (for measuring); defaults to
            ``numerator / den``.
        hot: for a fitted blend, the parameters where it is furthest from ``value``.
    """

    name: str
    numerator: Callable[[np.ndarray], np.ndarray]
    space: SplineSpace
    den: Callable[[np.ndarray], np.ndarray] | None = None
    value: Callable[[np.ndarray], np.ndarray] | None = None
    hot: np.ndarray | None = None  # parameters where a fitted blend errs most (for measuring)

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if self.value is not None:
            return np.asarray(self.value(t), dtype=float)
        n = self.numerator(t)
        return n if self.den is None else n / self.den(t)


def hermite_blends() -> list[Blend]:
    """The cubic Hermite basis (Lakså (2022) (4.19)): ``H1, H2`` carry values, ``H3, H4``
    derivatives."""
    fs = (
        lambda t: 1 - 3 * t**2 + 2 * t**3,
        lambda t: 3 * t**2 - 2 * t**3,
        lambda t: t - 2 * t**2 + t**3,
        lambda t: -(t**2) + t**3,
    )
    return [Blend(f"H{i + 1}", f, SplineSpace.polynomial(3)) for i, f in enumerate(fs)]


def linear_blends() -> list[Blend]:
    """``1 - t`` and ``t`` (the bilinear Coons blends (9.38))."""
    return [
        Blend("1-t", lambda t: 1.0 - t, SplineSpace.polynomial(1)),
        Blend("t", lambda t: t, SplineSpace.polynomial(1)),
    ]


def bernstein_blend(name: str, coeffs: Sequence[float]) -> Blend:
    """The polynomial blend with Bernstein coefficients ``coeffs`` on [0, 1] (degree
    ``len(coeffs) - 1``; e.g. the quintic Hermite basis of a second-order Coons patch)."""
    space = SplineSpace.polynomial(len(coeffs) - 1)
    f = BSpline.construct_fast(space.knots, np.asarray(coeffs, dtype=float), space.degree)
    return Blend(name, lambda t: f(np.asarray(t, dtype=float).ravel()), space)


# ------------------------------------------------------------------------------------------------
# data curves
# ------------------------------------------------------------------------------------------------


def unit_curve(c: BSplineCurve) -> BSplineCurve:
    """The curve clamped and reparametrised (affinely) to [0, 1]."""
    c = c.clamped() if c.periodic else c
    return c.reparametrize(0.0, 1.0)


def _weight_function(c: BSplineCurve) -> BSplineCurve:
    return BSplineCurve._trusted(c.degree, c.knots, c.weights[:, None])  # a curve's: valid


def _same_denominator(a: BSplineCurve, b: BSplineCurve) -> bool:
    """Whether two weight functions are proportional (then one denominator serves both)."""
    wa, wb = _weight_function(a), _weight_function(b)
    t = np.unique(np.concatenate((SplineSpace.of_curve(a).greville(),
                                  SplineSpace.of_curve(b).greville())))
    t = np.unique(np.concatenate((t, 0.5 * (t[1:] + t[:-1]))))
    x, y = wa.evaluate(t)[:, 0], wb.evaluate(t)[:, 0]
    r = x / y
    return bool(np.all(np.abs(r - r[0]) <= 1e-13 * abs(r[0])))


# ------------------------------------------------------------------------------------------------
# one direction in its common space, and the sum
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass
class Direction:
    """The factors of one parameter direction, as coefficients in its common space.

    Attributes:
        space: the common spline space.
        curves: ``(K, n, dim)``: the data curves of this parameter (times the denominator).
        blends: ``(L, n)``: the blends of this parameter (times the denominator).
        den: ``(n,)`` coefficients of the denominator, None if non-rational.
    """

    space: SplineSpace
    curves: np.ndarray
    blends: np.ndarray
    den: np.ndarray | None = None


@dataclasses.dataclass
class _Plan:
    """How one direction's functions meet their denominators: ``dens`` the distinct
    denominators (evaluator and space), ``den_of[i]`` the one curve ``i`` carries (None: not
    rational), ``blend_den`` the index of the blends' shared one, ``spaces`` the space of each
    function times its denominator complement (curves, blends, then the common denominator)."""

    dens: list[tuple[Callable[[np.ndarray], np.ndarray], SplineSpace]]
    den_of: list[int | None]
    own_w: list[BSplineCurve | None]
    blend_den: int | None
    spaces: list[SplineSpace]

    @property
    def rational(self) -> bool:
        return bool(self.dens)


def _plan(curves: Sequence[BSplineCurve], blends: Sequence[Blend], what: str) -> _Plan:
    dens: list[tuple[Callable[[np.ndarray], np.ndarray], SplineSpace]] = []
    den_of: list[int | None] = []
    owners: list[BSplineCurve] = []
    for c in curves:
        if not c.is_rational:
            den_of.append(None)
            continue
        for j, o in enumerate(owners):
            if o.degree == c.degree and np.array_equal(o.knots, c.knots) and _same_denominator(
                o, c
            ):
                den_of.append(j)
                break
        else:
            w = _weight_function(c)
            dens.append((lambda x, w=w: w.evaluate(x)[:, 0], SplineSpace.of_curve(c)))
            owners.append(c)
            den_of.append(len(owners) - 1)
    blend_dens = {id(b.den) for b in blends if b.den is not None}
    if len(blend_dens) > 1:
        raise InputError(f"the blends of the {what} direction must share one denominator")
    blend_den_index = None
    if blend_dens:
        b0 = next(b for b in blends if b.den is not None)
        blend_den_index = len(dens)
        dens.append((b0.den, b0.space))
    own_w = [None if j is None or curves[i] is owners[j] else _weight_function(curves[i])
             for i, j in enumerate(den_of)]

    spaces = []
    for c, j in zip(curves, den_of, strict=True):
        spaces.append(product(SplineSpace.of_curve(c), *[s for i, (_, s) in enumerate(dens)
                                                           if i != j]))
    for b in blends:
        j = blend_den_index if b.den is not None else None
        spaces.append(product(b.space, *[s for i, (_, s) in enumerate(dens) if i != j]))
    if dens:
        spaces.append(product(*[s for _, s in dens]))
    return _Plan(dens, den_of, own_w, blend_den_index, spaces)


def _columns(plan: _Plan, blends: Sequence[Blend], P: np.ndarray, fx: np.ndarray,
             w: np.ndarray, bx: np.ndarray) -> np.ndarray:
    """Every function times its denominator complement, as the columns of right-hand sides:
    the curves' coordinates, then the blends, then the denominator; for ``G`` sets of data at
    once: ``P (G, K, m, dim)`` the curves, ``fx (G, len(plan.dens), m)`` the denominators,
    ``w (G, K, m)`` each rational curve's own weight function, ``bx (L, m)`` the blends'
    numerators. Returns ``(G, m, columns)``."""

    products: dict[int | None, np.ndarray] = {}

    def D(skip: int | None = None) -> np.ndarray:
        """The product of the denominators but ``skip`` (each formed once)."""
        if skip not in products:
            out = np.ones(fx.shape[::2])
            for j in range(fx.shape[1]):
                if j != skip:
                    out = out * fx[:, j]
            products[skip] = out
        return products[skip]

    cols = []
    for i, j in enumerate(plan.den_of):
        if j is None:
            cols.append(P[:, i] * D()[..., None])
        else:
            cols.append(P[:, i] * (w[:, i] * D(j))[..., None])
    for b, v in zip(blends, bx, strict=True):
        j = plan.blend_den if b.den is not None else None
        cols.append((v * D(j))[..., None])
    if plan.rational:
        cols.append(D()[..., None])
    return np.concatenate(cols, axis=2)


def _rows(rows: list[np.ndarray], m: int) -> np.ndarray:
    return np.stack(rows) if rows else np.zeros((0, m))


def _check_degree(space: SplineSpace, what: str) -> None:
    limit = tolerance.current().max_degree
    if space.degree > limit:
        raise ExactnessError(
            f"the exact {what}-direction space needs degree {space.degree} > {limit} "
            "(OpenCascade's limit): the product of the denominators of the rational curves "
            "and blends is too high; use non-rational curves, curves sharing their weights, "
            "or fewer distinct rational pieces"
        )


def _split(space: SplineSpace, sol: np.ndarray, nc: int, dim: int, nb: int,
           rational: bool) -> Direction:
    C = np.ascontiguousarray(sol[:, : nc * dim].reshape(space.n, nc, dim).transpose(1, 0, 2))
    B = np.ascontiguousarray(sol[:, nc * dim : nc * dim + nb].T)
    return Direction(space, C, B, np.ascontiguousarray(sol[:, -1]) if rational else None)


def direction(
    curves: Sequence[BSplineCurve], blends: Sequence[Blend], what: str = "u"
) -> Direction:
    """Bring the data curves and blends of one direction into their common (product) space by
    Greville collocation.

    ``curves`` must be clamped B-splines on [0, 1].
    """
    plan = _plan(curves, blends, what)
    rational = plan.rational

    def values(x: np.ndarray) -> np.ndarray:
        """The right-hand side at ``x`` (:func:`_columns` of this one set)."""
        fx = _rows([f(x) for f, _ in plan.dens], x.size)
        P = evaluate_curves(curves, x)[:, 0] if curves else np.zeros((0, x.size, 1))
        w = _rows([np.zeros_like(x) if j is None else fx[j] if o is None else o.evaluate(x)[:, 0]
                   for j, o in zip(plan.den_of, plan.own_w, strict=True)], x.size)
        bx = _rows([np.asarray(b.numerator(x), dtype=float) for b in blends], x.size)
        return _columns(plan, blends, P[None], fx[None], w[None], bx)[0]

    limit = tolerance.current().max_degree
    extra = 0
    while True:
        space = union(plan.spaces, extra)
        _check_degree(space, what)
        sol = space.represent(values(space.greville()))
        if not rational or np.all(sol[:, -1] > 0):
            break
        extra += 1  # degree elevation makes the coefficients of a positive function positive
        if space.degree + 1 > limit:
            raise GeometryError(
                f"the common denominator of the {what} direction has non-positive B-spline "
                f"coefficients up to degree {limit}; extreme weights: reparametrise the arcs"
            )
    return _split(space, sol, len(curves), curves[0].dim if curves else 0, len(blends),
                  rational)


def directions(
    curve_sets: Sequence[Sequence[BSplineCurve]], blends: Sequence[Blend], what: str = "u"
) -> list[Direction]:
    """:func:`direction` of several sets of data curves with the same blends (e.g. the quads
    of one fill).

    Sets whose curves have the same degrees, knot vectors and rationality, each rational curve
    its own denominator (no two of one degree and knot vector), have the same common space:
    they are collocated together, their right-hand sides stacked into one solve (and their
    curves evaluated together: the non-rational ones, and each rational curve with its twins
    of the other sets in homogeneous coordinates, its weight function the last column). A set
    whose common denominator needs degree elevation, and every other set, goes through
    :func:`direction` alone."""
    out: list[Direction | None] = [None] * len(curve_sets)
    groups: dict[tuple, list[int]] = {}
    for q, curves in enumerate(curve_sets):
        key = tuple((c.degree, c.knots.tobytes(), c.is_rational, c.dim) for c in curves)
        rat = [k[:2] for k in key if k[2]]
        if curves and len(set(rat)) == len(rat):
            groups.setdefault(key, []).append(q)
        else:
            out[q] = direction(curves, blends, what)
    for g in groups.values():
        if len(g) == 1:
            out[g[0]] = direction(curve_sets[g[0]], blends, what)
            continue
        first = curve_sets[g[0]]
        plan = _plan(first, blends, what)
        space = union(plan.spaces)
        _check_degree(space, what)
        x = space.greville()
        nc, dim, G, m = len(first), first[0].dim, len(g), x.size
        rat = [i for i, j in enumerate(plan.den_of) if j is not None]
        flat = [i for i, j in enumerate(plan.den_of) if j is None]
        P = np.empty((G, nc, m, dim))
        if flat:
            P[:, flat] = evaluate_curves([curve_sets[q][i] for q in g for i in flat],
                                         x)[:, 0].reshape(G, len(flat), m, dim)
        w = np.zeros((G, nc, m))
        for i in rat:  # curve i of every set: one space, its homogeneous curves together
            H = homogeneous_tables([curve_sets[q][i] for q in g], x)[0]  # (m, G, dim + 1)
            w[:, i] = H[..., -1].T
            P[:, i] = (H[..., :-1] / H[..., -1:]).transpose(1, 0, 2)
        fx = np.empty((G, len(plan.dens), m))
        fx[:, : len(rat)] = w[:, rat]  # the curves' own denominators come first, in order
        if plan.blend_den is not None:
            fx[:, plan.blend_den] = plan.dens[plan.blend_den][0](x)
        bx = _rows([np.asarray(b.numerator(x), dtype=float) for b in blends], m)
        Y = _columns(plan, blends, P, fx, w, bx)  # (G, m, cols)
        sol = space.represent(Y.transpose(1, 0, 2).reshape(m, -1)).reshape(m, G, -1)
        for a, q in enumerate(g):
            if plan.rational and not np.all(sol[:, a, -1] > 0):
                out[q] = direction(curve_sets[q], blends, what)
            else:
                out[q] = _split(space, sol[:, a], nc, dim, len(blends), plan.rational)
    return out  # type: ignore[return-value]


def boolean_sum(
    U: Direction, V: Direction, M: np.ndarray, name: str = "surface"
) -> BSplineSurface:
    """The boolean sum (9.37) of two directions as one exact surface.

    ``U.blends`` are the ``b_l(u)`` (one per v-curve ``V.curves[l]``), ``V.blends`` the
    ``bb_k(v)`` (one per u-curve ``U.curves[k]``), ``M`` is ``(K, L, dim)``. The poles are
    ``N[a, b] = Σ_l Bu[l, a] Cv[l, b] + Σ_k Gu[k, a] Bv[k, b] - Σ_kl Bu[l, a] M[k, l] Bv[k, b]``
    (divided by the tensor product of the denominators, which are the weights)."""
    Bu, Cv = U.blends, V.curves  # (L, nu), (L, nv, dim)
    Bv, Gu = V.blends, U.curves  # (K, nv), (K, nu, dim)
    M = np.asarray(M, dtype=float)
    S1 = np.tensordot(Bu, Cv, axes=(0, 0))  # (nu, nv, dim)
    S2 = np.tensordot(Gu, Bv, axes=(0, 0)).transpose(0, 2, 1)  # (nu, nv, dim)
    BM = np.tensordot(Bu, M, axes=(0, 1))  # (nu, K, dim)
    S3 = np.tensordot(BM, Bv, axes=(1, 0)).transpose(0, 2, 1)  # (nu, nv, dim)
    return _sum_surface(U, V, S1 + S2 - S3, name)


def _sum_surface(U: Direction, V: Direction, N: np.ndarray, name: str) -> BSplineSurface:
    """The surface of the homogeneous boolean-sum poles ``N`` (the denominators' tensor product
    are its weights)."""
    su, sv = U.space, V.space
    W = None
    if U.den is not None or V.den is not None:
        Du = np.ones(N.shape[0]) if U.den is None else U.den
        Dv = np.ones(N.shape[1]) if V.den is None else V.den
        W = np.outer(Du, Dv)
        N = N / W[..., None]
    return BSplineSurface(su.degree, sv.degree, su.knots, sv.knots, N, W, name=name)


def boolean_sums(
    Us: Sequence[Direction], Vs: Sequence[Direction], Ms: Sequence[np.ndarray] | np.ndarray,
    name: str = "surface",
) -> list[BSplineSurface]:
    """:func:`boolean_sum` of several pairs of directions (e.g. the quads of one fill): the
    pairs whose directions have the same spaces and shapes form their poles together, as
    stacked matrix products."""
    out: list[BSplineSurface | None] = [None] * len(Us)
    groups: dict[tuple, list[int]] = {}
    for q, (U, V, M) in enumerate(zip(Us, Vs, Ms, strict=True)):
        key = (U.space.key(), V.space.key(), U.curves.shape, V.curves.shape, U.blends.shape,
               V.blends.shape, np.shape(M))
        groups.setdefault(key, []).append(q)
    for g in groups.values():
        if len(g) == 1:
            out[g[0]] = boolean_sum(Us[g[0]], Vs[g[0]], Ms[g[0]], name)
            continue
        Bu = np.stack([Us[q].blends for q in g]).transpose(0, 2, 1)  # (G, nu, L)
        Cv = np.stack([Vs[q].curves for q in g])  # (G, L, nv, dim)
        Bv = np.stack([Vs[q].blends for q in g])  # (G, K, nv)
        Gu = np.stack([Us[q].curves for q in g])  # (G, K, nu, dim)
        M = np.stack([np.asarray(Ms[q], dtype=float) for q in g])  # (G, K, L, dim)
        G, K, nu, d = Gu.shape
        nv, L = Bv.shape[2], Bu.shape[2]
        S1 = np.matmul(Bu, Cv.reshape(G, L, nv * d)).reshape(G, nu, nv, d)
        S2 = np.matmul(Gu.reshape(G, K, nu * d).transpose(0, 2, 1), Bv)
        BM = np.matmul(Bu, M.transpose(0, 2, 1, 3).reshape(G, L, K * d)).reshape(G, nu, K, d)
        S3 = np.matmul(BM.transpose(0, 1, 3, 2).reshape(G, nu * d, K), Bv)
        S2, S3 = (S.reshape(G, nu, d, nv).transpose(0, 1, 3, 2) for S in (S2, S3))
        N = S1 + S2 - S3
        for a, q in enumerate(g):
            out[q] = _sum_surface(Us[q], Vs[q], N[a], name)
    return out  # type: ignore[return-value]


def assemble(
    u_blends: Sequence[Blend],
    v_curves: Sequence[BSplineCurve],
    v_blends: Sequence[Blend],
    u_curves: Sequence[BSplineCurve],
    M: np.ndarray,
) -> BSplineSurface:
    """The boolean sum ``sum_l b_l(u) c_l(v) + sum_k bb_k(v) g_k(u) - sum bb_k(v) M_kl b_l(u)``
    (Lakså (2022) (9.37)) of blends and curves as one exact surface.

    Args:
        u_blends: ``b_l(u)``, one per v-curve.
        v_curves: ``c_l(v)``: clamped B-splines on [0, 1].
        v_blends: ``bb_k(v)``, one per u-curve.
        u_curves: ``g_k(u)``.
        M: ``(len(v_blends), len(u_blends), dim)``: the data at the "intersections" (corner
            points, corner derivatives and twists).
    """
    return boolean_sum(direction(u_curves, u_blends, "u"), direction(v_curves, v_blends, "v"), M)


def sum_values(
    bu: np.ndarray, cv: np.ndarray, bv: np.ndarray, gu: np.ndarray, M: np.ndarray
) -> np.ndarray:
    """The boolean-sum formula (9.37) from values at points ``(u[m], v[m])``: ``bu (L, m)`` the
    u-blends at ``u``, ``cv (L, m, dim)`` the v-data at ``v``, ``bv (K, m)`` and ``gu (K, m,
    dim)`` likewise, ``M (K, L, dim)``. Returns ``(m, dim)``."""
    return (
        np.einsum("lm,lmd->md", bu, cv)
        + np.einsum("km,kmd->md", bv, gu)
        - np.einsum("km,kld,lm->md", bv, np.asarray(M, dtype=float), bu)
    )


def sum_grid(
    bu: np.ndarray, cv: np.ndarray, bv: np.ndarray, gu: np.ndarray, M: np.ndarray
) -> np.ndarray:
    """The boolean-sum formula (9.37) of several sums on one tensor grid ``u x v``: ``bu (L,
    mu)`` the u-blends at ``u``, ``cv (Q, L, mv, dim)`` each sum's v-data at ``v``, ``bv (K,
    mv)`` and ``gu (Q, K, mu, dim)`` likewise, ``M (Q, K, L, dim)``. Returns ``(Q, mu, mv,
    dim)`` (the grid form of :func:`sum_values`: each product is separable)."""
    return (
        np.einsum("li,qljd->qijd", bu, cv)
        + np.einsum("kj,qkid->qijd", bv, gu)
        - np.einsum("li,qljd->qijd", bu, np.einsum("qkld,kj->qljd", np.asarray(M, dtype=float),
                                                     bv))
    )


def evaluate_sum(
    u_blends: Sequence[Callable[[np.ndarray], np.ndarray]],
    v_data: Sequence[Callable[[np.ndarray], np.ndarray]],
    v_blends: Sequence[Callable[[np.ndarray], np.ndarray]],
    u_data: Sequence[Callable[[np.ndarray], np.ndarray]],
    M: np.ndarray,
    u: np.ndarray,
    v: np.ndarray,
) -> np.ndarray:
    """The boolean-sum formula itself at points ``(u[i], v[i])`` (the reference evaluator)."""
    u = np.asarray(u, dtype=float).ravel()
    v = np.asarray(v, dtype=float).ravel()
    return sum_values(
        np.stack([np.asarray(b(u), dtype=float) for b in u_blends]),
        np.stack([np.asarray(c(v), dtype=float) for c in v_data]),
        np.stack([np.asarray(b(v), dtype=float) for b in v_blends]),
        np.stack([np.asarray(g(u), dtype=float) for g in u_data]),
        M,
    )


