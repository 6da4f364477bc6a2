"""Knot vectors and B-spline basis functions: checks, runs, spans, values and derivatives.

Vectorised Cox–de Boor recursion (Lakså Def. 6.3–6.6; Piegl & Tiller, "The NURBS Book",
A2.1–A2.3) over any number of parameters, the dense collocation matrices built from it, and the
checks every spline constructor runs on degrees, knot vectors and parameters.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp

from .. import tolerance
from ..errors import DegreeError, KnotVectorError, ParameterError

__all__ = [
    "knot_runs",
    "param_pairs",
    "find_span",
    "basis_functions",
    "basis_derivatives",
    "basis_matrix",
    "basis_sparse",
]


def _check_degree(degree: Any, what: str) -> int:
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)):
        if isinstance(degree, float) and degree.is_integer():
            degree = int(degree)
        else:
            raise DegreeError(f"{what}: degree must be an integer, got {degree!r}")
    degree = int(degree)
    max_degree = tolerance.current().max_degree
    if degree < 1:
        raise DegreeError(f"{what}: degree must be at least 1, got {degree}")
    if degree > max_degree:
        raise DegreeError(
            f"{what}: degree {degree} exceeds OpenCascade's maximum B-spline degree {max_degree}; "
            "split the construction or approximate with a lower degree"
        )
    return degree


def _check_knots(knots: Any, degree: int, n_poles: int, what: str) -> np.ndarray:
    try:
        k = np.array(knots, dtype=float)
    except (TypeError, ValueError) as exc:
        raise KnotVectorError(f"{what}: knots are not numbers ({exc})") from None
    if k.ndim != 1:
        raise KnotVectorError(f"{what}: knot vector must be 1-D, got shape {k.shape}")
    key = (degree, n_poles, k.tobytes()) if k.size <= 256 else None
    if key is not None and key in _VALID_KNOTS:
        return k
    _check_knot_values(k, degree, n_poles, what)
    if key is not None:
        if len(_VALID_KNOTS) > 4096:
            _VALID_KNOTS.clear()
        _VALID_KNOTS.add(key)
    return k


#: knot vectors (with their degree and pole count) already found valid: the many small splines
#: of one construction share a few knot vectors, each is checked once
_VALID_KNOTS: set[tuple[int, int, bytes]] = set()


def _check_knot_values(k: np.ndarray, degree: int, n_poles: int, what: str) -> None:
    expected = n_poles + degree + 1
    if k.size != expected:
        raise KnotVectorError(
            f"{what}: wrong knot count: {k.size} knots for {n_poles} poles of degree {degree}; "
            f"a full knot vector needs poles + degree + 1 = {expected}"
        )
    bad = np.flatnonzero(~np.isfinite(k))
    if bad.size:
        raise KnotVectorError(f"{what}: knot {bad[0]} is {k[bad[0]]}; knots must be finite")
    dec = np.flatnonzero(np.diff(k) < 0)
    if dec.size:
        i = int(dec[0])
        raise KnotVectorError(
            f"{what}: knots decrease at index {i}: {k[i]!r} > {k[i + 1]!r} "
            f"(by {k[i] - k[i + 1]:.3g}); knot vectors must be non-decreasing"
        )
    if not k[n_poles] > k[degree]:
        raise KnotVectorError(
            f"{what}: empty domain [{k[degree]}, {k[n_poles]}]: knots {degree} and {n_poles} "
            "must differ"
        )
    # interior multiplicity at most degree (C^-1 is not a single curve); ends at most degree + 1
    vals, starts, counts = knot_runs(k)
    inner = (vals > k[degree]) & (vals < k[n_poles])
    too_many = np.flatnonzero(inner & (counts > degree))
    if too_many.size:
        j = int(too_many[0])
        raise KnotVectorError(
            f"{what}: interior knot {vals[j]!r} has multiplicity {counts[j]} > degree {degree}; "
            "the curve would be discontinuous there: split it into two splines"
        )
    if np.any(counts > degree + 1):
        j = int(np.argmax(counts))
        raise KnotVectorError(
            f"{what}: knot {vals[j]!r} has multiplicity {counts[j]} > degree + 1 = {degree + 1}"
        )


def knot_runs(k: np.ndarray, tol: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distinct values of a sorted array, the index where each run starts and its length."""
    brk = np.flatnonzero(np.diff(k) > tol) + 1
    starts = np.concatenate(([0], brk))
    counts = np.diff(np.concatenate((starts, [k.size])))
    return k[starts], starts, counts


def _as_params(t: Any, what: str = "parameter") -> np.ndarray:
    try:
        a = np.asarray(t, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{what}s are not numbers ({exc})") from None
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"{what}s must be finite")
    return a.reshape(-1)


def param_pairs(u: Any, v: Any) -> tuple[np.ndarray, np.ndarray]:
    """Finite 1-D parameter arrays of equal length (a scalar or length-1 side is broadcast)."""
    uu, vv = _as_params(u, "u parameter"), _as_params(v, "v parameter")
    if uu.shape != vv.shape:
        if uu.size == 1:
            uu = np.full(vv.shape, uu[0])
        elif vv.size == 1:
            vv = np.full(uu.shape, vv[0])
        else:
            raise ParameterError(f"u and v must have the same length, got {uu.size} and {vv.size}")
    return uu, vv


def _to_domain(
    t: np.ndarray, knots: np.ndarray, p: int, n: int, periodic: bool, what: str
) -> np.ndarray:
    a, b = knots[p], knots[n]
    if periodic:
        # wrap only what lies outside: t = b stays on the last span (as OCCT does), so
        # one-sided derivatives at the seam agree with it
        inside = (t >= a) & (t <= b)
        return t if inside.all() else np.where(inside, t, a + np.mod(t - a, b - a))
    slack = 1e-10 * max(b - a, abs(a), abs(b), 1e-300)
    lo, hi = np.min(t, initial=a), np.max(t, initial=b)
    if lo < a - slack or hi > b + slack:
        bad = lo if lo < a - slack else hi
        raise ParameterError(
            f"{what} {bad!r} lies outside the domain [{a!r}, {b!r}] (by {max(a - lo, hi - b):.3g})"
        )
    return np.clip(t, a, b)


def _domain_params(
    t: Any, knots: np.ndarray, p: int, n: int, periodic: bool, what: str = "parameter"
) -> np.ndarray:
    """``t`` as a finite 1-D float array inside the domain ``[t_p, t_n]``: the evaluation entry
    check, two reductions when every parameter already lies inside (the common case), else
    :func:`_as_params` and :func:`_to_domain` (wrap, clip within slack, or the error)."""
    try:
        x = np.asarray(t, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        x = None
    if x is not None and x.size:
        # NaN fails the comparisons (and propagates through min and max)
        a, b = float(knots[p]), float(knots[n])
        if x.size <= 32:  # a few parameters: one pass in Python beats two numpy reductions
            if all(a <= v <= b for v in x.tolist()):
                return x
        elif a <= x.min() and x.max() <= b:
            return x
    return _to_domain(_as_params(t, what), knots, p, n, periodic, what)


def _check_order(k: Any, what: str) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
        raise ParameterError(f"{what} must be a non-negative integer, got {k!r}")
    return int(k)


def find_span(knots: np.ndarray, p: int, n: int, t: np.ndarray) -> np.ndarray:
    """Index ``i`` with ``t_i <= t < t_{i+1}`` for each ``t`` (the last non-empty span at the
    right end).

    Args:
        knots: full knot vector, n + p + 1 values.
        p: degree.
        n: number of poles.
        t: parameters inside the domain ``[t_p, t_n]``.
    """
    span = np.searchsorted(knots, t, side="right") - 1
    # at t == t_n searchsorted lands past the end knots: use the last non-empty span (t_n may
    # be a repeated knot in an unclamped or periodic layout, then span n - 1 is empty)
    last = int(np.searchsorted(knots, knots[n], side="left")) - 1
    np.clip(span, p, max(last, p), out=span)
    return span


def basis_functions(knots: np.ndarray, p: int, span: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Values of the ``p + 1`` non-zero B-splines at ``t``: array ``(m, p + 1)`` (Lakså Alg. 3;
    the first table of :func:`basis_derivatives`, the same recurrence)."""
    return basis_derivatives(knots, p, span, t, 0)[0]


def basis_derivatives(
    knots: np.ndarray, p: int, span: np.ndarray, t: np.ndarray, nd: int
) -> np.ndarray:
    """Values and derivatives up to order ``nd`` of the non-zero B-splines.

    Returns an array ``(nd + 1, m, p + 1)``; orders above ``p`` are zero (Lakså Def. 6.6;
    Piegl & Tiller A2.2 for the values, (2.9) applied ``k`` times for the derivatives, as A2.3
    does, each step vectorised over the parameters and the ``p + 1`` functions at once). Many
    parameters are taken :data:`_BASIS_CHUNK` at a time; each result is formed by the same
    elementwise operations whatever ``m``, so a few parameters and many give the same bits.
    """
    m = t.shape[0]
    if m <= _BASIS_CHUNK:
        return _basis_block(knots, p, span, t, nd)
    out = np.empty((nd + 1, m, p + 1))
    for lo in range(0, m, _BASIS_CHUNK):
        hi = min(lo + _BASIS_CHUNK, m)
        out[:, lo:hi] = _basis_block(knots, p, span[lo:hi], t[lo:hi], nd)
    return out


#: :func:`basis_derivatives` works on at most this many parameters at a time. Measured against
#: the per-index loop of A2.3 (degrees 2, 3, 5, 7; orders 0, 2, p): 1.5-4x faster at 1-200
#: parameters, 1.1-1.5x at 2000, but 1.2-2.5x slower at 20000 in one block (its ``(p + 1, m)``
#: temporaries leave the cache): blocks of 2048 keep it the faster at every size
_BASIS_CHUNK = 2048


def _basis_block(
    knots: np.ndarray, p: int, span: np.ndarray, t: np.ndarray, nd: int
) -> np.ndarray:
    """:func:`basis_derivatives` on one block of parameters."""
    m = t.shape[0]
    J = np.arange(1, p + 1)[:, None]
    left = t - knots[span + 1 - J]  # left[j - 1] = t - t_{span+1-j}
    right = knots[span + J] - t  # right[j - 1] = t_{span+j} - t
    # Cox-de Boor, one degree at a time over all r at once (the sums in A2.2's order, so the
    # values are the same to the bit): N[q] holds the q + 1 non-zero degree-q functions,
    # den[q] the q knot differences t_{span+1+s} - t_{span+1-q+s} (never 0: the span is not)
    N = [np.ones((1, m))]
    den = [None]
    for j in range(1, p + 1):
        d = right[:j] + left[j - 1 :: -1]
        temp = N[-1] / d
        a = right[:j] * temp
        b = left[j - 1 :: -1] * temp
        nxt = np.empty((j + 1, m))
        nxt[0] = a[0]
        nxt[1:j] = a[1:] + b[:-1]
        nxt[j] = b[-1]
        N.append(nxt)
        den.append(d)
    ders = np.zeros((nd + 1, p + 1, m))
    ders[0] = N[p]
    fac = 1.0
    for k in range(1, min(nd, p) + 1):
        # D^k N_{i,p} from the degree p - k functions, k times N'_{i,q} = q (N_{i,q-1} /
        # (t_{i+q} - t_i) - N_{i+1,q-1} / (t_{i+q+1} - t_{i+1})) (Piegl & Tiller (2.9))
        fac *= p - k + 1
        G = N[p - k]
        for q in range(p - k + 1, p + 1):
            E = G / den[q]
            G = np.empty((q + 1, m))
            G[0] = -E[0]
            G[1:q] = E[:-1] - E[1:]
            G[q] = E[-1]
        ders[k] = fac * G
    return ders.transpose(0, 2, 1)


def basis_matrix(knots: np.ndarray, p: int, n: int, t: np.ndarray, nd: int = 0) -> np.ndarray:
    """Dense collocation matrices ``B[k, i, j] = b_j^(k)(t_i)`` for ``k <= nd``.

    Returns an array ``(nd + 1, m, n)``."""
    span = find_span(knots, p, n, t)
    return _dense(basis_derivatives(knots, p, span, t, nd), span, p, n)


def _dense(D: np.ndarray, span: np.ndarray, p: int, n: int) -> np.ndarray:
    """The local values ``D`` ``(nd + 1, m, p + 1)`` on spans ``span`` placed in ``(nd + 1, m,
    n)`` matrices."""
    B = np.zeros((D.shape[0], D.shape[1], n))
    rows = np.arange(D.shape[1])[:, None]
    cols = span[:, None] - p + np.arange(p + 1)
    for k in range(D.shape[0]):
        B[k, rows, cols] = D[k]
    return B


#: :func:`basis_sparse` goes sparse above this many poles per non-zero basis function
SPARSE_FROM = 4


def basis_sparse(
    knots: np.ndarray, p: int, n: int, t: np.ndarray, nd: int = 0
) -> list[sp.csr_array] | np.ndarray:
    """The collocation matrices of :func:`basis_matrix` for products with dense arrays, one per
    derivative order ``k <= nd``: in CSR form, each row holding its ``p + 1`` non-zero values
    (Piegl & Tiller A2.1), so a product with ``m`` rows costs ``m (p + 1)`` per column instead
    of ``m n``; dense (the array of :func:`basis_matrix`) when there are at most
    :data:`SPARSE_FROM` ``(p + 1)`` poles, where the sparse bookkeeping costs more."""
    span = find_span(knots, p, n, t)
    D = basis_derivatives(knots, p, span, t, nd)  # (nd+1, m, p+1)
    if n <= SPARSE_FROM * (p + 1):  # a few poles: dense rows, no sparse bookkeeping
        return _dense(D, span, p, n)
    cols = (span[:, None] - p + np.arange(p + 1)).ravel()
    ptr = np.arange(0, t.size * (p + 1) + 1, p + 1)
    return [sp.csr_array((D[k].ravel(), cols, ptr), shape=(t.size, n)) for k in range(nd + 1)]
