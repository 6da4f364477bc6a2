"""Univariate spline spaces on [0, 1]: their algebra, and collocation at the Greville abscissae.

Every boolean-sum surface of this package (Coons, Gordon; Lakså (2022) (9.37)) is assembled
from univariate factors that live in one common spline space per parameter direction. This
module holds the one type for such a space, :class:`SplineSpace` (a degree and a clamped knot
vector on ``[0, 1]``), and what the constructions do with it:

* the algebra of spaces: the space of the products of functions of several spaces
  (:func:`product`: degrees add, the continuity at a knot is the lowest of the factors'), the
  smallest space holding several spaces (:func:`union`), derivatives and affine restrictions;
* collocation (:meth:`SplineSpace.represent`): the coefficients of a function that lies in the
  space, by interpolation at the Greville abscissae. The collocation matrix is non-singular
  there (Schoenberg–Whitney), so a member of the space is reproduced to round-off (Lakså (2022)
  §6.2; Piegl & Tiller, *The NURBS Book* (1997) §9.2);
* evaluation of many splines of one space at once (:meth:`SplineSpace.evaluate_many`).
"""

from __future__ import annotations

import dataclasses
import functools
import warnings
from collections.abc import Callable, Sequence

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline
from scipy.linalg import LinAlgWarning, lu_factor, lu_solve
from scipy.sparse import csr_matrix

from ..errors import GeometryError, InputError
from ..nurbs import BSplineCurve, basis_matrix

__all__ = [
    "SplineSpace",
    "product",
    "union",
    "spline_from",
    "clamped_knots",
    "merge_knots",
    "derivative_curve",
]

_KNOT_MERGE = 1e-12  # knot values of different factors closer than this (on [0, 1]) coincide
_DENSE_SOLVE = 160  # up to this many coefficients one dense LU is cheaper than a banded set-up
_CACHE = 1024  # spaces whose Greville points, factorised collocation matrix, ... are kept


def clamped_knots(interior: Sequence[float] | np.ndarray, p: int) -> np.ndarray:
    """The clamped knot vector on ``[0, 1]`` with the given (sorted, repeated) interior knots."""
    inner = np.sort(np.asarray(interior, dtype=float))
    return np.concatenate((np.zeros(p + 1), inner, np.ones(p + 1)))


def merge_knots(
    values: np.ndarray, mults: np.ndarray, cap: int, tol: float = _KNOT_MERGE
) -> tuple[np.ndarray, np.ndarray]:
    """Distinct interior knot values (values closer than ``tol`` merged, the first kept; values
    within ``tol`` of 0 or 1 dropped) with the largest multiplicity asked for each, capped at
    ``cap`` (values asked with multiplicity ``<= 0`` only are dropped)."""
    values = np.asarray(values, dtype=float)
    mults = np.asarray(mults, dtype=int)
    if values.size == 0:
        return np.zeros(0), np.zeros(0, dtype=int)
    order = np.argsort(values, kind="stable")
    v, m = values[order], mults[order]
    keep = (v > tol) & (v < 1.0 - tol)
    v, m = v[keep], m[keep]
    if v.size == 0:
        return np.zeros(0), np.zeros(0, dtype=int)
    new = np.concatenate(([True], np.diff(v) > tol))
    grp = np.cumsum(new) - 1
    out_v = v[new]
    out_m = np.full(out_v.size, np.iinfo(int).min)
    np.maximum.at(out_m, grp, m)
    out_m = np.minimum(out_m, cap)
    pos = out_m > 0
    return out_v[pos], out_m[pos]


@dataclasses.dataclass(frozen=True, eq=False)
class SplineSpace:
    """Splines of degree ``degree`` on the clamped knot vector ``knots`` over ``[0, 1]``.

    An interior knot of multiplicity ``r`` is a point where the functions of the space are
    ``C^(degree - r)``; between the knots they are polynomials.
    """

    knots: np.ndarray
    degree: int

    # -- construction -------------------------------------------------------------------------
    @classmethod
    def polynomial(cls, degree: int) -> SplineSpace:
        """The polynomials of ``degree`` on ``[0, 1]`` (no interior knot)."""
        return cls(clamped_knots((), int(degree)), int(degree))

    @classmethod
    def from_continuity(cls, degree: int, cont: Sequence[tuple[float, int]]) -> SplineSpace:
        """The space of ``degree`` that is ``C^k`` at each interior knot ``x`` of ``cont``
        (``(x, k)`` pairs, ``k >= -1``; ``k = -1``: discontinuous there)."""
        p = int(degree)
        vals = [float(x) for x, k in cont for _ in range(min(p - int(k), p + 1))]
        return cls(clamped_knots(vals, p), p)

    @classmethod
    def of_curve(cls, curve: BSplineCurve) -> SplineSpace:
        """The space of a curve on ``[0, 1]`` (and of its weight function)."""
        return cls.along(curve.degree, curve.knots, curve.domain, 0.0, 1.0)

    @classmethod
    def along(
        cls, p: int, knots: np.ndarray, domain: tuple[float, float], alpha: float, beta: float
    ) -> SplineSpace:
        """The space of ``t -> f(alpha + beta t)`` on ``[0, 1]`` for the splines ``f`` of degree
        ``p`` on ``knots`` over ``domain`` (their knots that fall inside ``(0, 1)``)."""
        a, b = domain
        sp = _along(int(p), np.ascontiguousarray(knots, dtype=float).tobytes(), float(a),
                    float(b), float(alpha), float(beta))
        return cls(sp.knots.copy(), sp.degree)

    # -- description --------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Dimension of the space (number of B-splines)."""
        return self.knots.size - self.degree - 1

    def key(self) -> tuple[int, bytes]:
        """A hashable identity of the space (degree and knot bytes): equal keys, equal spaces."""
        return self.degree, np.ascontiguousarray(self.knots, dtype=float).tobytes()

    def interior_knots(self) -> tuple[np.ndarray, np.ndarray]:
        """Distinct interior knot values and their multiplicities."""
        v, c = _interior_knots(*self.key())
        return v.copy(), c.copy()

    def derivative(self) -> SplineSpace:
        """The space of the derivatives (degree and every continuity one lower; Lakså (2022)
        Def. 6.6)."""
        return SplineSpace(self.knots[1:-1], self.degree - 1)

    # -- collocation and evaluation -----------------------------------------------------------
    def greville(self) -> np.ndarray:
        """Greville abscissae ``ξ_i = (t_{i+1} + ... + t_{i+p}) / p`` (Lakså (2022) §6.2)."""
        return _collocation(*self.key())[0].copy()

    def design(self, x: np.ndarray, nu: int = 0, sparse: bool = False):
        """Collocation matrix ``B[k, i] = b_i^(nu)(x_k)`` (dense, or CSR with ``sparse``)."""
        x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
        if nu == 0:
            D = BSpline.design_matrix(x, self.knots, self.degree, extrapolate=False)
            return D if sparse else D.toarray()
        B = basis_matrix(self.knots, self.degree, self.n, x, nu)[nu]
        return csr_matrix(B) if sparse else B

    def represent(self, values_at_greville: np.ndarray) -> np.ndarray:
        """Coefficients of the spline that takes these values at the Greville abscissae.

        For a function that lies in the space this is its exact representation, up to
        round-off (Schoenberg–Whitney holds at the Greville abscissae); the values may carry
        further axes (several functions, coordinates), solved for together."""
        return self._represent(_collocation(*self.key()), values_at_greville)

    def _represent(self, colloc: tuple, values_at_greville: np.ndarray) -> np.ndarray:
        x, lu = colloc
        Y = np.asarray(values_at_greville, dtype=float)
        if lu is False:
            raise np.linalg.LinAlgError("Singular matrix")
        if lu is not None:
            return lu_solve(lu, Y, check_finite=False)
        return np.asarray(make_interp_spline(x, Y, k=self.degree, t=self.knots).c)

    def collocate(self, funcs: Sequence[Callable[[np.ndarray], np.ndarray]]) -> list[np.ndarray]:
        """:meth:`represent` of each function (evaluated at the Greville abscissae): one
        factorisation for all of them. Each result has the shape ``(n,) + f(x).shape[1:]``."""
        if not funcs:
            return []
        colloc = _collocation(*self.key())
        xi = colloc[0]
        n = xi.size
        cols, shapes = [], []
        for f in funcs:
            y = np.asarray(f(xi.copy()), dtype=float)
            shapes.append(y.shape[1:])
            cols.append(y.reshape(n, -1))
        sol = self._represent(colloc, np.concatenate(cols, axis=1))
        out, j = [], 0
        for c, shp in zip(cols, shapes, strict=True):
            w = c.shape[1]
            out.append(sol[:, j : j + w].reshape((n,) + shp))
            j += w
        return out

    def evaluate_many(self, x: np.ndarray, owner: np.ndarray, poles: np.ndarray) -> np.ndarray:
        """``Σ_a b_a(x_k) poles[owner[k], a]`` for all ``k``: several splines of this space
        (``poles (m, n, dim)``), each at its own parameters, in one vectorised pass."""
        m, n, dim = poles.shape
        x = np.clip(x, 0.0, 1.0)
        if m * x.size <= 400_000:  # few: evaluate every spline everywhere in one compiled call
            f = BSpline.construct_fast(self.knots, np.ascontiguousarray(
                poles.transpose(1, 0, 2).reshape(n, m * dim)), self.degree)
            allv = f(x).reshape(x.size, m, dim)
            return allv[np.arange(x.size), owner]
        D = BSpline.design_matrix(x, self.knots, self.degree, extrapolate=False)
        k = self.degree + 1
        data = D.data.reshape(-1, k)
        cols = D.indices.reshape(-1, k)
        return np.einsum("rk,rkd->rd", data, poles[owner[:, None], cols])

    def curve(self, poles: np.ndarray) -> BSplineCurve:
        """The curve of this space with the given poles."""
        return BSplineCurve(self.degree, self.knots, poles)


# ------------------------------------------------------------------------------------------------
# per-space data, kept for the spaces that recur (every quad of a fill has the same few)
# ------------------------------------------------------------------------------------------------


def _frozen(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


@functools.lru_cache(maxsize=_CACHE)
def _along(p: int, knots: bytes, a: float, b: float, alpha: float, beta: float) -> SplineSpace:
    vals, counts = np.unique(np.frombuffer(knots, dtype=float), return_counts=True)
    cont = []
    for x, c in zip(vals, counts, strict=True):
        if not a < x < b:
            continue
        t = (x - alpha) / beta
        if 0.0 < t < 1.0 and min(t, 1.0 - t) > _KNOT_MERGE:
            cont.append((float(t), int(p - c)))
    sp = SplineSpace.from_continuity(p, sorted(cont))
    _frozen(sp.knots)
    return sp


@functools.lru_cache(maxsize=_CACHE)
def _interior_knots(degree: int, knots: bytes) -> tuple[np.ndarray, np.ndarray]:
    t = np.frombuffer(knots, dtype=float)
    inner = t[degree + 1 : t.size - degree - 1]
    if inner.size == 0:
        return _frozen(np.zeros(0)), _frozen(np.zeros(0, dtype=int))
    v, c = np.unique(inner, return_counts=True)
    return _frozen(np.asarray(v, float)), _frozen(np.asarray(c, int))


@functools.lru_cache(maxsize=_CACHE)
def _collocation(degree: int, knots: bytes) -> tuple[np.ndarray, tuple | bool | None]:
    """The Greville abscissae of the space and the LU factors of its collocation matrix there
    (None above ``_DENSE_SOLVE`` functions, where a banded solve is used; False if singular)."""
    p, t = degree, np.frombuffer(knots, dtype=float)
    n = t.size - p - 1
    w = np.lib.stride_tricks.sliding_window_view(t[1 : 1 + n + p - 1], p)
    x = np.clip(w.mean(axis=1), t[p], t[n])
    lu = None
    if n <= _DENSE_SOLVE:
        B = SplineSpace(t, p).design(x)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LinAlgWarning)
            lu = lu_factor(B, overwrite_a=True, check_finite=False)
        if not np.all(np.diag(lu[0])):  # as np.linalg.solve: a singular matrix raises
            lu = False
        else:
            _frozen(lu[0]), _frozen(lu[1])
    return _frozen(x), lu


# ------------------------------------------------------------------------------------------------
# the algebra of spaces
# ------------------------------------------------------------------------------------------------


def _pooled(spaces: Sequence[SplineSpace]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every interior knot of every space: values, multiplicities and the spaces' degrees."""
    v = [s.interior_knots() for s in spaces]
    deg = [np.full(x.size, s.degree) for (x, _), s in zip(v, spaces, strict=True)]
    return (np.concatenate([x for x, _ in v] + [np.zeros(0)]),
            np.concatenate([r for _, r in v] + [np.zeros(0, dtype=int)]),
            np.concatenate(deg + [np.zeros(0, dtype=int)]))


def product(*spaces: SplineSpace) -> SplineSpace:
    """The space holding products of one function from each of ``spaces`` (a product of factors
    of degrees ``p_i`` that are ``C^{k_i}`` at a knot is of degree ``Σ p_i`` and ``C^{min k_i}``
    there)."""
    sp = _product(tuple(s.key() for s in spaces))
    return SplineSpace(sp.knots.copy(), sp.degree)


@functools.lru_cache(maxsize=_CACHE)
def _product(keys: tuple[tuple[int, bytes], ...]) -> SplineSpace:
    spaces = [SplineSpace(np.frombuffer(t, dtype=float), p) for p, t in keys]
    deg = sum(s.degree for s in spaces)
    x, r, p = _pooled(spaces)
    v, m = merge_knots(x, deg - (p - r), deg + 1)  # multiplicity deg - k for C^k
    return SplineSpace(_frozen(clamped_knots(np.repeat(v, m), deg)), deg)


def union(spaces: Sequence[SplineSpace], extra: int = 0) -> SplineSpace:
    """The smallest space (in this family) holding every member of every space in ``spaces``;
    ``extra`` raises the degree further (with the multiplicities, which keeps the continuity).

    Raises:
        GeometryError: a member is discontinuous at a knot (no continuous space holds it).
    """
    sp = _union(tuple(s.key() for s in spaces), int(extra))
    return SplineSpace(sp.knots.copy(), sp.degree)


@functools.lru_cache(maxsize=_CACHE)
def _union(keys: tuple[tuple[int, bytes], ...], extra: int) -> SplineSpace:
    spaces = [SplineSpace(np.frombuffer(t, dtype=float), p) for p, t in keys]
    P = max(max(s.degree for s in spaces) + int(extra), 1)
    x, r, p = _pooled(spaces)
    if np.any(r > p):
        bad = float(x[np.argmax(r - p)])
        raise GeometryError(
            f"a function to blend is discontinuous at parameter {bad:.6g} (a derivative of a "
            "curve with a corner there); split the curve at its corners"
        )
    v, m = merge_knots(x, P - (p - r), P)  # C^k in every member: multiplicity P - k
    return SplineSpace(_frozen(clamped_knots(np.repeat(v, m), P)), P)


def spline_from(
    space: SplineSpace | Sequence[SplineSpace],
    f: Callable[[np.ndarray], np.ndarray],
    extra: int = 0,
) -> BSplineCurve:
    """The B-spline of ``f`` (which must lie in ``space``, or in the union of several spaces) by
    Greville collocation (exact)."""
    target = union([space] if isinstance(space, SplineSpace) else list(space), extra)
    (coef,) = target.collocate([f])
    return target.curve(coef)


def derivative_curve(c: BSplineCurve) -> BSplineCurve:
    """The exact derivative of a clamped non-rational B-spline (Lakså (2022) Def. 6.6: degree
    one lower; the constant derivative of a straight segment is returned as degree 1)."""
    if c.is_rational:
        raise InputError("derivative_curve: rational curves have rational derivatives")
    p, k, P = c.degree, c.knots, c.poles
    if p == 1:
        if c.n != 2:
            raise GeometryError(
                "the derivative of a polyline with interior knots is discontinuous (it has "
                "corners); split it at its corners"
            )
        d = (P[1] - P[0]) / (k[2] - k[1])
        return BSplineCurve(1, k, np.stack([d, d]))
    d = p * (P[1:] - P[:-1]) / (k[p + 1 : c.n + p] - k[1 : c.n])[:, None]
    return BSplineCurve(p - 1, k[1:-1], d)


