"""The one vocabulary: B-spline and NURBS curves and surfaces, and their exact algebra.

Plain containers of numpy arrays (full knot vectors with repeats, poles ``[..., dim]``, optional
weights) with vectorised evaluation of points and derivatives and the exact operations the
constructions need: knot insertion (Boehm, Lakså (6.14)), knot removal (exact when possible, the
error reported otherwise), degree elevation (Lakså §6.2.7), Bézier extraction and reassembly,
affine reparametrisation, reversal, splitting, and making several curves compatible.

Rational splines are handled in homogeneous coordinates (Lakså §6.6, (6.24)): every algebraic
operation acts on ``(w·x, w)``, which keeps it exact for NURBS too.

Periodic convention (Lakså §0/(6.12), "closed" curves): a periodic spline of degree ``p`` with
``n`` poles has a full knot vector ``t_0..t_{n+p}`` whose last ``p`` poles repeat the first ``p``
(``poles[n-p+i] == poles[i]``) and whose knots repeat with the period ``T = t_n - t_p``
(``t_{j+n-p} = t_j + T``). The domain is ``[t_p, t_n)`` and parameters are wrapped into it.

This module never imports OCP.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import (
    CompatibilityError,
    DegreeError,
    InputError,
    KnotVectorError,
    ParameterError,
    PoleError,
    WeightError,
)
from .tolerance import current as _tol
from .tolerance import model_size

__all__ = [
    "Fidelity",
    "BSplineCurve",
    "BSplineSurface",
    "PatchSet",
    "make_compatible",
    "make_compatible_surfaces",
    "find_span",
    "basis_functions",
    "basis_derivatives",
    "basis_matrix",
    "remove_knot_at",
    "param_pairs",
]


# ------------------------------------------------------------------------------------------------
# Fidelity
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass(frozen=True)
class Fidelity:
    """How faithfully a result reproduces the construction it came from.

    Attributes:
        exact: True when the B-spline reproduces the construction's own evaluator to round-off.
        max_deviation: the measured largest distance to the construction (model units); ``0.0``
            for inputs taken as they are; ``None`` only when nothing was measured (never claimed).
        continuity: per shared edge or knot, ``{name: (claimed, measured)}``.
        note: a short human-readable remark (what was measured and how).
    """

    exact: bool = True
    max_deviation: float | None = 0.0
    continuity: dict[str, Any] = dataclasses.field(default_factory=dict)
    note: str = ""

    def __str__(self) -> str:
        dev = "unmeasured" if self.max_deviation is None else f"{self.max_deviation:.3g}"
        return f"{'exact' if self.exact else 'approximate'} (max deviation {dev})"


# ------------------------------------------------------------------------------------------------
# validation
# ------------------------------------------------------------------------------------------------


def _check_degree(degree: Any, what: str) -> int:
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)):
        if isinstance(degree, float) and degree.is_integer():
            degree = int(degree)
        else:
            raise DegreeError(f"{what}: degree must be an integer, got {degree!r}")
    degree = int(degree)
    max_degree = _tol().max_degree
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
    vals, starts, counts = _runs(k)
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
    return k


def _runs(k: np.ndarray, tol: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Distinct values of a sorted array, the index where each run starts and its length."""
    brk = np.flatnonzero(np.diff(k) > tol) + 1
    starts = np.concatenate(([0], brk))
    counts = np.diff(np.concatenate((starts, [k.size])))
    return k[starts], starts, counts


def _check_poles(
    poles: Any, shape_prefix: tuple[int, ...] | None, what: str, ndim: int
) -> np.ndarray:
    try:
        P = np.array(poles, dtype=float)
    except (TypeError, ValueError) as exc:
        raise PoleError(f"{what}: poles are not numbers ({exc})") from None
    if P.ndim != ndim:
        raise PoleError(
            f"{what}: poles must have {ndim} axes ({'n, dim' if ndim == 2 else 'nu, nv, dim'}), "
            f"got shape {P.shape}"
        )
    if P.shape[-1] not in (1, 2, 3, 4) or P.size == 0:
        raise PoleError(f"{what}: poles must be points of dimension 1..4, got shape {P.shape}")
    bad = np.argwhere(~np.isfinite(P))
    if bad.size:
        idx = tuple(int(i) for i in bad[0][:-1])
        raise PoleError(
            f"{what}: pole {idx if len(idx) > 1 else idx[0]} is {P[tuple(bad[0][:-1])].tolist()}; "
            "poles must be finite (no NaN or inf)"
        )
    return P


def _check_weights(weights: Any, shape: tuple[int, ...], what: str) -> np.ndarray | None:
    if weights is None:
        return None
    try:
        w = np.array(weights, dtype=float)
    except (TypeError, ValueError) as exc:
        raise WeightError(f"{what}: weights are not numbers ({exc})") from None
    if w.shape != shape:
        raise WeightError(
            f"{what}: {w.size} weights of shape {w.shape} do not match the poles' shape {shape}"
        )
    bad = np.argwhere(~np.isfinite(w) | (w <= 0))
    if bad.size:
        idx = tuple(int(i) for i in bad[0])
        raise WeightError(
            f"{what}: weight {idx if len(idx) > 1 else idx[0]} is {float(w[tuple(bad[0])])!r}; "
            "weights must be finite and strictly positive"
        )
    if np.all(w == w.flat[0]):
        # uniform weights: a non-rational spline; keep the container simple
        return None if w.flat[0] == 1.0 else w
    return w


def _check_periodic(knots: np.ndarray, p: int, Pw: np.ndarray, what: str) -> None:
    """Check the periodic convention on axis 0 of ``Pw`` (homogeneous poles)."""
    n = Pw.shape[0]
    need = max(2, p)
    if n - p < need:
        # also what OCC needs: with fewer distinct poles than the degree its periodic evaluation
        # disagrees with the B-spline definition (measured on OCCT 7.9 and 8.0)
        raise KnotVectorError(
            f"{what}: a periodic spline of degree {p} needs at least {need} distinct poles "
            f"plus the {p} wrapped ones ({need + p} in all), got {n}"
        )
    T = knots[n] - knots[p]
    m = n - p
    seam = int(np.count_nonzero(knots[p:n] == knots[p]))
    if seam > p:
        raise KnotVectorError(
            f"{what}: periodic seam knot {knots[p]!r} has multiplicity {seam} > degree {p}; "
            "the closed curve would break there"
        )
    d = knots[m:] - knots[: knots.size - m] - T
    scale = max(abs(T), np.max(np.abs(knots)), 1.0)
    if np.max(np.abs(d)) > 1e-10 * scale:
        j = int(np.argmax(np.abs(d)))
        raise KnotVectorError(
            f"{what}: periodic knot vector does not repeat with period {T!r}: "
            f"knot {j + m} - knot {j} differs from the period by {d[j]:.3g}"
        )
    gap = np.max(np.abs(Pw[m:] - Pw[:p]))
    size = max(float(np.max(np.abs(Pw))), 1e-300)
    if gap > 1e-12 * size:
        raise PoleError(
            f"{what}: a periodic spline repeats its first {p} poles at the end; the last {p} "
            f"differ from them by {gap:.3g}"
        )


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


def _check_order(k: Any, what: str) -> int:
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
        raise ParameterError(f"{what} must be a non-negative integer, got {k!r}")
    return int(k)


# ------------------------------------------------------------------------------------------------
# basis functions (vectorised Cox–de Boor, Lakså Def. 6.3–6.6; Piegl–Tiller A2.1–A2.3)
# ------------------------------------------------------------------------------------------------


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
    """Values of the ``p + 1`` non-zero B-splines at ``t``: array ``(m, p + 1)`` (Lakså Alg. 3)."""
    m = t.shape[0]
    N = np.empty((p + 1, m))
    N[0] = 1.0
    left = np.empty((p + 1, m))
    right = np.empty((p + 1, m))
    for j in range(1, p + 1):
        left[j] = t - knots[span + 1 - j]
        right[j] = knots[span + j] - t
        saved = np.zeros(m)
        for r in range(j):
            temp = N[r] / (right[r + 1] + left[j - r])
            N[r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        N[j] = saved
    return N.T


def basis_derivatives(
    knots: np.ndarray, p: int, span: np.ndarray, t: np.ndarray, nd: int
) -> np.ndarray:
    """Values and derivatives up to order ``nd`` of the non-zero B-splines.

    Returns an array ``(nd + 1, m, p + 1)``; orders above ``p`` are zero (Lakså Def. 6.6,
    Piegl–Tiller A2.3 vectorised over the parameters).
    """
    m = t.shape[0]
    ndu = np.empty((p + 1, p + 1, m))
    ndu[0, 0] = 1.0
    left = np.empty((p + 1, m))
    right = np.empty((p + 1, m))
    for j in range(1, p + 1):
        left[j] = t - knots[span + 1 - j]
        right[j] = knots[span + j] - t
        saved = np.zeros(m)
        for r in range(j):
            ndu[j, r] = right[r + 1] + left[j - r]  # lower triangle: knot differences
            temp = ndu[r, j - 1] / ndu[j, r]
            ndu[r, j] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        ndu[j, j] = saved
    ders = np.zeros((nd + 1, p + 1, m))
    ders[0] = ndu[:, p]
    top = min(nd, p)
    if top > 0:
        a = np.zeros((2, p + 1, m))
        for r in range(p + 1):
            s1, s2 = 0, 1
            a[0, 0] = 1.0
            for k in range(1, top + 1):
                d = np.zeros(m)
                rk, pk = r - k, p - k
                if r >= k:
                    a[s2, 0] = a[s1, 0] / ndu[pk + 1, rk]
                    d += a[s2, 0] * ndu[rk, pk]
                j1 = 1 if rk >= -1 else -rk
                j2 = k - 1 if r - 1 <= pk else p - r
                for j in range(j1, j2 + 1):
                    a[s2, j] = (a[s1, j] - a[s1, j - 1]) / ndu[pk + 1, rk + j]
                    d += a[s2, j] * ndu[rk + j, pk]
                if r <= pk:
                    a[s2, k] = -a[s1, k - 1] / ndu[pk + 1, r]
                    d += a[s2, k] * ndu[r, pk]
                ders[k, r] = d
                s1, s2 = s2, s1
        fac = float(p)
        for k in range(1, top + 1):
            ders[k] *= fac
            fac *= p - k
    return ders.transpose(0, 2, 1)


def basis_matrix(knots: np.ndarray, p: int, n: int, t: np.ndarray, nd: int = 0) -> np.ndarray:
    """Dense collocation matrices ``B[k, i, j] = b_j^(k)(t_i)`` for ``k <= nd``.

    Returns an array ``(nd + 1, m, n)``."""
    span = find_span(knots, p, n, t)
    D = basis_derivatives(knots, p, span, t, nd)  # (nd+1, m, p+1)
    B = np.zeros((nd + 1, t.size, n))
    rows = np.arange(t.size)[:, None]
    cols = span[:, None] - p + np.arange(p + 1)
    for k in range(nd + 1):
        B[k, rows, cols] = D[k]
    return B


def _rational_derivs(A: np.ndarray) -> np.ndarray:
    """Quotient rule: homogeneous derivatives ``A[k] = ((w x)^(k), w^(k))`` → Euclidean ones."""
    nd = A.shape[0] - 1
    w = A[..., -1:]
    Aw = A[..., :-1]
    C = np.empty_like(Aw)
    for k in range(nd + 1):
        v = Aw[k].copy()
        for i in range(1, k + 1):
            v -= math.comb(k, i) * A[i, ..., -1:] * C[k - i]
        C[k] = v / w[0]
    return C


def _rational_derivs_2d(A: np.ndarray) -> np.ndarray:
    """Surface quotient rule (Piegl–Tiller A4.4): ``A[k, l]`` homogeneous ∂u^k ∂v^l → Euclidean."""
    nu, nv = A.shape[0] - 1, A.shape[1] - 1
    W = A[..., -1:]
    Aw = A[..., :-1]
    S = np.empty_like(Aw)
    for k in range(nu + 1):
        for l in range(nv + 1):
            v = Aw[k, l].copy()
            for j in range(1, l + 1):
                v -= math.comb(l, j) * W[0, j] * S[k, l - j]
            for i in range(1, k + 1):
                v -= math.comb(k, i) * W[i, 0] * S[k - i, l]
                v2 = np.zeros_like(v)
                for j in range(1, l + 1):
                    v2 += math.comb(l, j) * W[i, j] * S[k - i, l - j]
                v -= math.comb(k, i) * v2
            S[k, l] = v / W[0, 0]
    return S


# ------------------------------------------------------------------------------------------------
# one-direction algebra on homogeneous pole arrays (axis 0), shared by curves and surfaces
# ------------------------------------------------------------------------------------------------


def _insert(
    knots: np.ndarray, p: int, Pw: np.ndarray, u: float, r: int
) -> tuple[np.ndarray, np.ndarray]:
    """Insert ``u`` ``r`` times (Boehm; Lakså (6.14), Piegl–Tiller A5.1) on axis 0 of ``Pw``."""
    if r <= 0:
        return knots, Pw
    n = Pw.shape[0]
    s = int(np.count_nonzero(knots == u))
    if s + r > p + 1:
        raise KnotVectorError(
            f"cannot insert knot {u!r} {r} time(s): its multiplicity {s} would exceed degree + 1"
        )
    k = int(np.searchsorted(knots, u, side="right")) - 1
    if k > n - 1:
        # u at (or beyond the last pole's reach of) the right end: insert it at the right end of
        # span n - 1, in front of its existing copies (Boehm's formula holds on the closed span)
        k, s = int(np.searchsorted(knots, u, side="left")) - 1, 0
    Q = np.empty((n + r,) + Pw.shape[1:])
    Q[: k - p + 1] = Pw[: k - p + 1]
    Q[k - s + r :] = Pw[k - s :]
    R = Pw[k - p : k - s + 1].copy()
    L = 0
    for j in range(1, r + 1):
        L = k - p + j
        for i in range(p - j - s + 1):
            a = (u - knots[L + i]) / (knots[i + k + 1] - knots[L + i])
            R[i] = a * R[i + 1] + (1.0 - a) * R[i]
        Q[L] = R[0]
        Q[k + r - j - s] = R[p - j - s]
    for i in range(L + 1, k - s):
        Q[i] = R[i - L]
    new_knots = np.concatenate((knots[: k + 1], np.full(r, float(u)), knots[k + 1 :]))
    return new_knots, Q


def _insert_many(
    knots: np.ndarray, p: int, Pw: np.ndarray, values: Sequence[float]
) -> tuple[np.ndarray, np.ndarray]:
    for u in np.sort(np.asarray(values, dtype=float)):
        knots, Pw = _insert(knots, p, Pw, float(u), 1)
    return knots, Pw


def remove_knot_at(
    knots: np.ndarray, p: int, P: np.ndarray, r: int
) -> tuple[np.ndarray, np.ndarray, float, tuple[int, int]]:
    """Remove the knot ``knots[r]`` once, on axis 0 of ``P`` (any trailing shape, e.g.
    homogeneous poles or the rows of a surface net).

    The new poles are the least-squares solution of Boehm's insertion relation (Lakså (6.14))
    inverted over the ``p - 1`` poles that change; they are exact when the spline is smooth
    enough there. Returns ``(knots, poles, error, (first, last))``: ``error`` is the largest
    pole change of the round trip (Euclidean on the last axis; for a non-rational spline a bound
    on how far the curve moved, by the convex-hull property) and ``[first, last]`` the knot
    indices bounding the parameter range that moved.
    """
    u = knots[r]
    Tn = np.delete(knots, r)
    k = int(np.searchsorted(Tn, u, side="right") - 1)
    i = np.arange(k - p + 1, k + 1)
    alpha = (u - Tn[i]) / (Tn[i + p] - Tn[i])
    flat = P.reshape(P.shape[0], -1)
    M = np.zeros((p, p - 1))
    rhs = flat[i].copy()
    for row in range(p):  # row: P[i] = alpha Q_i + (1 - alpha) Q_{i-1}, unknowns Q_{k-p+1..k-1}
        if row < p - 1:
            M[row, row] = alpha[row]
        else:
            rhs[row] -= alpha[row] * flat[k + 1]
        if row >= 1:
            M[row, row - 1] = 1.0 - alpha[row]
        else:
            rhs[row] -= (1.0 - alpha[row]) * flat[k - p]
    x, *_ = np.linalg.lstsq(M, rhs, rcond=None)
    res = (M @ x - rhs).reshape((p,) + P.shape[1:])
    err = float(np.max(np.linalg.norm(res.reshape(p, -1, P.shape[-1]), axis=-1), initial=0.0))
    Q = np.concatenate((P[: k - p + 1], x.reshape((p - 1,) + P.shape[1:]), P[k + 1 :]))
    return Tn, Q, err, (k - p + 1, k + p)


def _remove_once(
    knots: np.ndarray, p: int, Pw: np.ndarray, u: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """Remove one copy of the knot value ``u`` (the last one): :func:`remove_knot_at`."""
    idx = np.flatnonzero(knots == u)
    if idx.size == 0:
        raise KnotVectorError(f"cannot remove knot {u!r}: it is not in the knot vector")
    Tn, Q, err, _ = remove_knot_at(knots, p, Pw, int(idx[-1]))
    return Tn, Q, err


def _bezier_decompose(knots: np.ndarray, p: int, Pw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Insert every interior knot up to multiplicity ``p``: poles of consecutive Bézier segments.

    Returns ``(breakpoints, segments)`` with segments of shape ``(nseg, p + 1, ...)``.
    """
    n = Pw.shape[0]
    a, b = knots[p], knots[n]
    vals, _, counts = _runs(knots)
    inner = (vals > a) & (vals < b)
    for v, c in zip(vals[inner], counts[inner], strict=True):
        if c < p:
            knots, Pw = _insert(knots, p, Pw, float(v), p - int(c))
    # clamp the ends too (unclamped/periodic input): insert a and b to multiplicity p
    sa = int(np.count_nonzero(knots == a))
    if sa < p:
        knots, Pw = _insert(knots, p, Pw, float(a), p - sa)
    sb = int(np.count_nonzero(knots == b))
    if sb < p:
        knots, Pw = _insert(knots, p, Pw, float(b), p - sb)
    # the first segment starts at the first pole active on the first span
    start = int(np.searchsorted(knots, a, side="left")) + int(np.count_nonzero(knots == a)) - p - 1
    breaks = np.concatenate(([a], vals[inner], [b]))
    nseg = breaks.size - 1
    idx = start + p * np.arange(nseg)[:, None] + np.arange(p + 1)[None, :]
    return breaks, Pw[idx]


def _elevate_matrix(p: int, t: int) -> np.ndarray:
    """Bézier degree elevation p → p + t as a ((p + t + 1) x (p + 1)) matrix (Lakså (4.40))."""
    q = p + t
    E = np.zeros((q + 1, p + 1))
    for i in range(q + 1):
        for j in range(max(0, i - t), min(p, i) + 1):
            E[i, j] = math.comb(p, j) * math.comb(t, i - j) / math.comb(q, i)
    return E


def _elevate(
    knots: np.ndarray, p: int, Pw: np.ndarray, t: int
) -> tuple[np.ndarray, np.ndarray, float]:
    """Raise the degree by ``t``: Bézier extraction, Bézier elevation, knot removal back to the
    original continuity (every removal is exact in exact arithmetic; the round-off is returned)."""
    if t <= 0:
        return knots, Pw, 0.0
    n = Pw.shape[0]
    a, b = knots[p], knots[n]
    vals, _, counts = _runs(knots)
    inner = (vals > a) & (vals < b)
    breaks, segs = _bezier_decompose(knots, p, Pw)
    E = _elevate_matrix(p, t)
    q = p + t
    eseg = np.einsum("ij,sj...->si...", E, segs)
    # assemble the C0 spline of degree q
    body = [eseg[0]] + [s[1:] for s in eseg[1:]]
    Q = np.concatenate(body, axis=0)
    new_knots = np.concatenate(
        ([a] * (q + 1),) + tuple([v] * q for v in breaks[1:-1]) + ([b] * (q + 1),)
    ).astype(float)
    err = 0.0
    for v, c in zip(vals[inner], counts[inner], strict=True):
        for _ in range(q - (int(c) + t)):
            new_knots, Q, e = _remove_once(new_knots, q, Q, float(v))
            err = max(err, e)
    # restore unclamped end structure is not needed: the result is clamped with the same domain
    return new_knots, Q, err


def _clamp(knots: np.ndarray, p: int, Pw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clamp an unclamped or periodic knot vector at its domain ends (exact, by insertion)."""
    n = Pw.shape[0]
    a, b = knots[p], knots[n]
    for v in (a, b):
        s = int(np.count_nonzero(knots == v))
        if s < p:
            knots, Pw = _insert(knots, p, Pw, float(v), p - s)
    # the clamped piece: p + 1 copies of a and b around the interior knots; its first pole is
    # the first one active on the first span (index: last copy of a minus p)
    i0 = int(np.searchsorted(knots, a, side="left")) + int(np.count_nonzero(knots == a)) - p - 1
    inner = knots[(knots > a) & (knots < b)]
    new_knots = np.concatenate(([a] * (p + 1), inner, [b] * (p + 1)))
    m = new_knots.size - p - 1
    return new_knots.astype(float), Pw[i0 : i0 + m]


def _reparam_knots(knots: np.ndarray, p: int, n: int, a: float, b: float) -> np.ndarray:
    lo, hi = knots[p], knots[n]
    if not b > a:
        raise ParameterError(f"new domain [{a!r}, {b!r}] is empty or reversed; need a < b")
    out = a + (knots - lo) * ((b - a) / (hi - lo))
    out[p] = a
    out[n] = b
    # keep repeated end knots exactly equal
    out[knots == lo] = a
    out[knots == hi] = b
    return out


def _affine(P: np.ndarray, matrix: Any, offset: Any) -> np.ndarray:
    """``P A^T + v`` on the last axis (affine maps act on B-splines through their poles)."""
    if matrix is not None:
        P = P @ np.asarray(matrix, dtype=float).T
    if offset is not None:
        P = P + np.asarray(offset, dtype=float)
    return P


class _Spline:
    """What curves and surfaces share: dimension, rationality, model size."""

    __slots__ = ()

    @property
    def dim(self) -> int:
        return self.poles.shape[-1]

    @property
    def is_rational(self) -> bool:
        return self.weights is not None

    def size(self) -> float:
        """Bounding-box diagonal of the control net (the model size for tolerances)."""
        return model_size(self.poles)


# ------------------------------------------------------------------------------------------------
# curves
# ------------------------------------------------------------------------------------------------


class BSplineCurve(_Spline):
    """A B-spline or NURBS curve ``c(t) = Σ b_{p,i}(t) w_i x_i / Σ b_{p,i}(t) w_i`` (Lakså (6.24)).

    Args:
        degree: polynomial degree ``p`` (1..25).
        knots: full knot vector with repeats, ``len(poles) + degree + 1`` non-decreasing values.
        poles: control points ``(n, dim)``.
        weights: ``(n,)`` positive weights, or None for a non-rational B-spline.
        periodic: the periodic (closed) convention of the module docstring.
        fidelity: how the curve relates to the construction that made it.

    Raises:
        DegreeError, KnotVectorError, PoleError, WeightError: malformed input, with the index and
        the offending value in the message.
    """

    __slots__ = ("degree", "knots", "poles", "weights", "periodic", "fidelity", "_Pw", "_fast")

    def __init__(
        self,
        degree: int,
        knots: Any,
        poles: Any,
        weights: Any = None,
        periodic: bool = False,
        *,
        fidelity: Fidelity | None = None,
        name: str = "curve",
    ) -> None:
        p = _check_degree(degree, name)
        P = _check_poles(poles, None, name, 2)
        n = P.shape[0]
        if n < p + 1:
            raise PoleError(f"{name}: {n} poles are too few for degree {p}; need at least {p + 1}")
        k = _check_knots(knots, p, n, name)
        w = _check_weights(weights, (n,), name)
        self.degree = p
        self.knots = k
        self.poles = P
        self.weights = w
        self.periodic = bool(periodic)
        self.fidelity = fidelity if fidelity is not None else Fidelity()
        self._Pw = None
        self._fast = None
        if self.periodic:
            _check_periodic(k, p, self.homogeneous, name)

    # -- construction helpers ------------------------------------------------------------------
    @classmethod
    def _from_homogeneous(
        cls,
        degree: int,
        knots: np.ndarray,
        Pw: np.ndarray,
        rational: bool,
        periodic: bool = False,
        fidelity: Fidelity | None = None,
    ) -> BSplineCurve:
        if rational:
            w = Pw[:, -1]
            return cls(degree, knots, Pw[:, :-1] / w[:, None], w, periodic, fidelity=fidelity)
        return cls(degree, knots, Pw[:, :-1], None, periodic, fidelity=fidelity)

    @classmethod
    def bezier(
        cls, poles: Any, weights: Any = None, domain: tuple[float, float] = (0.0, 1.0)
    ) -> BSplineCurve:
        """A Bézier curve as a clamped B-spline without interior knots (Lakså §6.2.2, item 7)."""
        P = _check_poles(poles, None, "Bézier curve", 2)
        p = P.shape[0] - 1
        a, b = domain
        return cls(p, [a] * (p + 1) + [b] * (p + 1), P, weights)

    @classmethod
    def line(cls, a: Any, b: Any) -> BSplineCurve:
        """The straight segment from ``a`` to ``b`` on [0, 1]."""
        return cls.bezier([a, b])

    # -- properties ----------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of poles (including the wrapped ones of a periodic curve)."""
        return self.poles.shape[0]

    @property
    def domain(self) -> tuple[float, float]:
        return float(self.knots[self.degree]), float(self.knots[self.n])

    @property
    def homogeneous(self) -> np.ndarray:
        """Homogeneous poles ``(n, dim + 1)``: ``(w x, w)``."""
        if self._Pw is None:
            w = np.ones(self.n) if self.weights is None else self.weights
            self._Pw = np.concatenate((self.poles * w[:, None], w[:, None]), axis=1)
        return self._Pw

    def is_closed(self, tol: float | None = None) -> bool:
        """True when the ends coincide (within ``tol``, default ``tolerance.gap``)."""
        if self.periodic:
            return True
        ends = self.evaluate(np.array(self.domain))
        return bool(np.linalg.norm(ends[1] - ends[0]) <= (_tol().gap if tol is None else tol))

    def __repr__(self) -> str:
        kind = "NURBS" if self.is_rational else "B-spline"
        per = ", periodic" if self.periodic else ""
        a, b = self.domain
        return (
            f"BSplineCurve({kind}, degree={self.degree}, poles={self.n}, dim={self.dim}, "
            f"domain=[{a:g}, {b:g}]{per})"
        )

    # -- evaluation ----------------------------------------------------------------------------
    def derivatives(self, t: Any, n: int = 1) -> np.ndarray:
        """Points and derivatives up to order ``n``: array ``(n + 1, len(t), dim)``."""
        n = _check_order(n, "derivative order")
        tt = _to_domain(_as_params(t), self.knots, self.degree, self.n, self.periodic, "parameter")
        p = self.degree
        span = find_span(self.knots, p, self.n, tt)
        D = basis_derivatives(self.knots, p, span, tt, n)  # (n+1, m, p+1)
        idx = span[:, None] - p + np.arange(p + 1)
        if self.weights is None:
            local = self.poles[idx]  # (m, p+1, dim)
            return np.einsum("kmi,mid->kmd", D, local)
        A = np.einsum("kmi,mid->kmd", D, self.homogeneous[idx])
        return _rational_derivs(A)

    def evaluate(self, t: Any, derivative: int = 0) -> np.ndarray:
        """Points (``derivative=0``) or the given derivative at ``t``: array ``(len(t), dim)``.

        Raises:
            ParameterError: ``t`` outside the domain (periodic curves wrap instead).
        """
        derivative = _check_order(derivative, "derivative order")
        if derivative or self.degree > _POWER_MAX_DEGREE:
            # derivatives through the basis functions: the power form loses digits there
            # (the k-th derivative divides its round-off by h^k on short spans)
            return self.derivatives(t, derivative)[derivative]
        tt = _to_domain(_as_params(t), self.knots, self.degree, self.n, self.periodic, "parameter")
        if self.weights is None and derivative > self.degree:
            return np.zeros((tt.size, self.dim))
        if self._fast is None:
            src = self.poles if self.weights is None else self.homogeneous
            br, C = _power_table(self.knots, self.degree, src)  # (nseg, p+1, D)
            self._fast = (
                _Locator(br),
                np.ascontiguousarray(C.transpose(1, 2, 0).reshape(-1, C.shape[0])),
                (self.degree + 1, src.shape[1]),
            )
        br, T, shape = self._fast
        rational = self.weights is not None

        def run(lo: int, hi: int, out: np.ndarray) -> None:
            for s in range(lo, hi, _CHUNK):
                e = min(s + _CHUNK, hi)
                r = _power_eval_1d(br, T, shape, tt[s:e])
                out[s:e] = r[:, :-1] / r[:, -1:] if rational else r

        out = np.empty((tt.size, self.dim))
        _parallel(run, tt.size, out)
        return out

    __call__ = evaluate

    # -- exact algebra -------------------------------------------------------------------------
    def _with(
        self, knots: np.ndarray, Pw: np.ndarray, degree: int | None = None, periodic: bool = False
    ) -> BSplineCurve:
        return BSplineCurve._from_homogeneous(
            self.degree if degree is None else degree,
            knots,
            Pw,
            self.is_rational,
            periodic,
            self.fidelity,
        )

    def clamped(self) -> BSplineCurve:
        """The same curve with clamped ends (exact). A periodic curve becomes a closed open one."""
        if not self.periodic and self._is_clamped():
            return self
        k, Pw = _clamp(self.knots, self.degree, self.homogeneous)
        return self._with(k, Pw)

    def _is_clamped(self) -> bool:
        p, k = self.degree, self.knots
        return bool(np.all(k[: p + 1] == k[p]) and np.all(k[self.n :] == k[self.n]))

    def _open(self) -> tuple[np.ndarray, np.ndarray]:
        c = self.clamped()
        return c.knots, c.homogeneous

    def insert_knot(self, t: float, times: int = 1) -> BSplineCurve:
        """Insert the knot ``t`` ``times`` times (Lakså (6.14)); the curve does not change.

        A periodic curve is clamped first (the result is an open, closed curve)."""
        times = _check_order(times, "times")
        a, b = self.domain
        if not a <= t <= b:
            raise ParameterError(f"knot {t!r} lies outside the domain [{a!r}, {b!r}]")
        k, Pw = self._open()
        k, Pw = _insert(k, self.degree, Pw, float(t), times)
        return self._with(k, Pw)

    def insert_knots(self, values: Sequence[float]) -> BSplineCurve:
        """Insert several knots (each value once per occurrence)."""
        k, Pw = self._open()
        vals = np.asarray(values, dtype=float)
        a, b = self.domain
        if vals.size and (vals.min() < a or vals.max() > b):
            raise ParameterError(f"knots to insert must lie in the domain [{a!r}, {b!r}]")
        k, Pw = _insert_many(k, self.degree, Pw, vals)
        return self._with(k, Pw)

    def remove_knot(
        self, t: float, times: int = 1, tol: float | None = None
    ) -> tuple[BSplineCurve, float]:
        """Remove the knot ``t`` up to ``times`` times.

        Returns ``(curve, error)``, where ``error`` is the largest distance the removal moved the
        curve, measured (for a B-spline: the largest pole change of re-inserting the knot, which
        bounds the curve's move by the convex-hull property; for a NURBS: sampled). Removal stops
        before the error would exceed ``tol`` (default: exact, ``tolerance.removal`` × size); at
        least the curve is returned unchanged with error 0.
        """
        times = _check_order(times, "times")
        k, Pw = self._open()
        if not np.any(k == t):
            raise KnotVectorError(f"knot {t!r} is not in the knot vector {np.unique(k).tolist()}")
        size = self.size()
        limit = _tol().removal * size if tol is None else float(tol)
        err = 0.0
        current = self.clamped()
        for _ in range(times):
            if np.count_nonzero(k == t) == 0 or t in (k[self.degree], k[-self.degree - 1]):
                break
            k2, Pw2, e = _remove_once(k, self.degree, Pw, float(t))
            if e > limit * max(1.0, float(np.max(np.abs(Pw[:, -1])))) or np.any(Pw2[:, -1] <= 0):
                break  # not removable within the limit (homogeneous pole change already too big)
            cand = self._with(k2, Pw2)
            if self.is_rational:
                e = _sampled_distance(current, cand)
                if e > limit:
                    break
            k, Pw, err, current = k2, Pw2, max(err, e), cand
        return current, err

    def elevate_degree(self, times: int = 1) -> BSplineCurve:
        """Raise the degree by ``times`` (Lakså §6.2.7): every distinct knot gains ``times`` in
        multiplicity and the curve does not change (exact; round-off only)."""
        times = _check_order(times, "times")
        if times == 0:
            return self
        _check_degree(self.degree + times, "elevated curve")
        k, Pw = self._open()
        k2, Q, _ = _elevate(k, self.degree, Pw, times)
        return self._with(k2, Q, self.degree + times)

    def bezier_segments(self) -> list[BSplineCurve]:
        """The Bézier segments of the curve, each on its own knot interval (exact)."""
        k, Pw = self._open()
        breaks, segs = _bezier_decompose(k, self.degree, Pw)
        out = []
        for i, s in enumerate(segs):
            kk = np.array([breaks[i]] * (self.degree + 1) + [breaks[i + 1]] * (self.degree + 1))
            out.append(self._with(kk, s))
        return out

    @classmethod
    def from_bezier_segments(
        cls, segments: Sequence[BSplineCurve], simplify: bool = True, tol: float | None = None
    ) -> BSplineCurve:
        """Join Bézier segments (consecutive domains, matching end points) into one B-spline.

        With ``simplify`` the join knots are removed as far as the removal is exact (or within
        ``tol``), so the result has the smoothness the segments actually have.
        """
        if not segments:
            raise InputError("from_bezier_segments needs at least one segment")
        p = max(s.degree for s in segments)
        rational = any(s.is_rational for s in segments)
        segs = [s.elevate_degree(p - s.degree) for s in segments]
        body = []
        breaks = [segs[0].domain[0]]
        size = max(s.size() for s in segs)
        for i, s in enumerate(segs):
            if s.n != p + 1 or not s._is_clamped():
                raise InputError(f"segment {i} is not a Bézier curve (it has interior knots)")
            Pw = s.homogeneous
            if i:
                a = segs[i - 1].domain[1]
                if abs(s.domain[0] - a) > _tol().knot * max(1.0, abs(a)):
                    raise CompatibilityError(
                        f"segment {i} starts at parameter {s.domain[0]!r} but segment {i - 1} ends "
                        f"at {a!r}; reparametrise them to consecutive domains"
                    )
                gap = float(np.linalg.norm(segs[i - 1].poles[-1] - s.poles[0]))
                if gap > _tol().gap:
                    raise CompatibilityError(
                        f"segment {i} starts {gap:.3g} away from the end of segment {i - 1}"
                    )
                w0 = body[-1][-1, -1]
                Pw = Pw * (w0 / Pw[0, -1])  # rescale weights so the shared pole agrees
                body.append(Pw[1:])
            else:
                body.append(Pw)
            breaks.append(s.domain[1])
        Q = np.concatenate(body, axis=0)
        knots = np.concatenate(
            ([breaks[0]] * (p + 1),)
            + tuple([b] * p for b in breaks[1:-1])
            + ([breaks[-1]] * (p + 1),)
        ).astype(float)
        curve = BSplineCurve._from_homogeneous(p, knots, Q, rational)
        if simplify:
            # one copy of each join knot per round, so that no knot of a tiny span absorbs the
            # round-off budget of its neighbour
            limit = _tol().removal * size if tol is None else tol
            pending = list(breaks[1:-1])
            while pending:
                kept = []
                for b in pending:
                    before = curve.n
                    curve, _ = curve.remove_knot(b, 1, tol=limit)
                    if curve.n < before and np.any(curve.knots == b):
                        kept.append(b)
                pending = kept
        return curve

    def reparametrize(self, a: float = 0.0, b: float = 1.0) -> BSplineCurve:
        """The same curve on the domain ``[a, b]`` (affine change of parameter)."""
        k = _reparam_knots(self.knots, self.degree, self.n, float(a), float(b))
        return BSplineCurve(
            self.degree, k, self.poles, self.weights, self.periodic, fidelity=self.fidelity
        )

    def reversed(self) -> BSplineCurve:
        """The same point set traversed the other way, on the same domain."""
        a, b = self.domain
        k = (a + b) - self.knots[::-1]
        w = None if self.weights is None else self.weights[::-1]
        return BSplineCurve(
            self.degree, k, self.poles[::-1], w, self.periodic, fidelity=self.fidelity
        )

    def split(self, t: float) -> tuple[BSplineCurve, BSplineCurve]:
        """Two curves, on ``[a, t]`` and ``[t, b]``, that together are this one (exact)."""
        a, b = self.domain
        if not a < t < b:
            raise ParameterError(f"split parameter {t!r} must lie strictly inside ({a!r}, {b!r})")
        k, Pw = self._open()
        p = self.degree
        s = int(np.count_nonzero(k == t))
        k, Pw = _insert(k, p, Pw, float(t), p - s)
        i = int(np.searchsorted(k, t, side="left"))  # first copy of t
        left_k = np.concatenate((k[: i + p], [t]))
        right_k = np.concatenate(([t], k[i:]))
        nl = left_k.size - p - 1
        return self._with(left_k, Pw[:nl]), self._with(right_k, Pw[nl - 1 :])

    def segment(self, a: float, b: float) -> BSplineCurve:
        """The piece of the curve on ``[a, b]`` (exact sub-curve)."""
        lo, hi = self.domain
        c = self
        if a > lo:
            c = c.split(a)[1]
        if b < hi:
            c = c.split(b)[0]
        return c

    def transformed(self, matrix: Any = None, offset: Any = None) -> BSplineCurve:
        """Affine image ``A x + v`` (Lakså §6.2.2 item 8: applied to the poles, exact)."""
        P = _affine(self.poles, matrix, offset)
        return BSplineCurve(
            self.degree, self.knots, P, self.weights, self.periodic, fidelity=self.fidelity
        )

    def with_dim(self, dim: int) -> BSplineCurve:
        """Pad poles with zeros (or drop trailing coordinates) to the given dimension."""
        P = self.poles
        if dim > self.dim:
            P = np.concatenate((P, np.zeros((self.n, dim - self.dim))), axis=1)
        else:
            P = P[:, :dim]
        return BSplineCurve(
            self.degree, self.knots, P, self.weights, self.periodic, fidelity=self.fidelity
        )


def _sampled_distance(c1: BSplineCurve, c2: BSplineCurve, per_span: int = 16) -> float:
    """Largest distance between two curves on the same domain, sampled densely per knot span."""
    breaks = np.unique(
        np.concatenate((c1.knots[c1.degree : c1.n + 1], c2.knots[c2.degree : c2.n + 1]))
    )
    s = np.linspace(0.0, 1.0, per_span + 1)
    t = (breaks[:-1, None] + (breaks[1:] - breaks[:-1])[:, None] * s[None, :]).ravel()
    return float(np.max(np.linalg.norm(c1.evaluate(t) - c2.evaluate(t), axis=1)))


def _merged_knots(knot_vectors: Sequence[np.ndarray], tolk: float) -> tuple[np.ndarray, np.ndarray]:
    """Distinct values of several knot vectors (values within ``tolk`` merged) and the largest
    multiplicity of each."""
    allv = np.sort(np.concatenate(knot_vectors))
    vals, _, _ = _runs(allv, tolk)
    mult = np.zeros(vals.size, dtype=int)
    for k in knot_vectors:
        j = np.clip(np.searchsorted(vals, k - tolk), 0, vals.size - 1)
        mult = np.maximum(mult, np.bincount(j, minlength=vals.size))
    return vals, mult


def _snap(k: np.ndarray, vals: np.ndarray, tolk: float) -> np.ndarray:
    """Move knots within ``tolk`` of a value in ``vals`` onto it."""
    j = np.clip(np.searchsorted(vals, k), 0, vals.size - 1)
    jm = np.clip(j - 1, 0, vals.size - 1)
    near = np.where(np.abs(vals[j] - k) <= np.abs(vals[jm] - k), j, jm)
    return np.where(np.abs(vals[near] - k) <= tolk, vals[near], k)


def _missing(k: np.ndarray, vals: np.ndarray, mult: np.ndarray) -> list[float]:
    """Knots to insert into ``k`` (snapped onto ``vals``) to reach multiplicities ``mult``."""
    have = np.bincount(np.searchsorted(vals, k), minlength=vals.size)[: vals.size]
    missing: list[float] = []
    for v, m, h in zip(vals, mult, have, strict=True):
        missing += [float(v)] * int(m - h)
    return missing


def make_compatible(
    curves: Sequence[BSplineCurve], domain: tuple[float, float] | None = (0.0, 1.0)
) -> list[BSplineCurve]:
    """Bring curves to a common degree, domain and knot vector (exact; GeomFill_Profiler style).

    Each curve is reparametrised affinely to ``domain`` (or all must share one when ``domain`` is
    None), elevated to the largest degree, and receives every knot of the others (the union of
    the knot vectors with the largest multiplicity of each value). The point sets are unchanged.

    Raises:
        CompatibilityError: mixing periodic and open curves, or differing domains with
            ``domain=None``.
    """
    if not curves:
        raise InputError("make_compatible needs at least one curve")
    periodic = {c.periodic for c in curves}
    if len(periodic) > 1:
        raise CompatibilityError(
            "cannot make periodic and open curves compatible; clamp the "
            "periodic ones first (curve.clamped())"
        )
    cs = [c.clamped() if c.periodic else c for c in curves]
    if domain is not None:
        cs = [c.reparametrize(*domain) for c in cs]
    else:
        d0 = cs[0].domain
        for i, c in enumerate(cs):
            if not np.allclose(c.domain, d0, rtol=0, atol=_tol().knot * max(1.0, abs(d0[1]))):
                raise CompatibilityError(
                    f"curve {i} has domain {c.domain}, curve 0 has {d0}; pass domain=(a, b)"
                )
    dim = max(c.dim for c in cs)
    p = max(c.degree for c in cs)
    cs = [c.elevate_degree(p - c.degree).with_dim(dim) for c in cs]
    # union of knots with the largest multiplicity, merging values closer than the knot tolerance
    tolk = _tol().knot * max(1.0, abs(cs[0].domain[1]))
    vals, mult = _merged_knots([c.knots for c in cs], tolk)
    out = []
    for c in cs:
        snapped = BSplineCurve(
            c.degree, _snap(c.knots, vals, tolk), c.poles, c.weights, fidelity=c.fidelity
        )
        missing = _missing(snapped.knots, vals, mult)
        out.append(snapped.insert_knots(missing) if missing else snapped)
    return out


# ------------------------------------------------------------------------------------------------
# surfaces
# ------------------------------------------------------------------------------------------------


class BSplineSurface(_Spline):
    """A tensor-product B-spline or NURBS surface (Lakså (9.36), §6.6).

    Args:
        degree_u, degree_v: degrees (1..25).
        knots_u, knots_v: full knot vectors (``nu + degree_u + 1`` and ``nv + degree_v + 1``).
        poles: control net ``(nu, nv, dim)``.
        weights: ``(nu, nv)`` positive weights or None.
        periodic_u, periodic_v: periodic convention per direction (module docstring).
        fidelity: how the surface relates to the construction that made it.
    """

    __slots__ = (
        "degree_u",
        "degree_v",
        "knots_u",
        "knots_v",
        "poles",
        "weights",
        "periodic_u",
        "periodic_v",
        "fidelity",
        "_Pw",
        "_fast",
    )

    def __init__(
        self,
        degree_u: int,
        degree_v: int,
        knots_u: Any,
        knots_v: Any,
        poles: Any,
        weights: Any = None,
        periodic_u: bool = False,
        periodic_v: bool = False,
        *,
        fidelity: Fidelity | None = None,
        name: str = "surface",
    ) -> None:
        pu = _check_degree(degree_u, f"{name} (u)")
        pv = _check_degree(degree_v, f"{name} (v)")
        P = _check_poles(poles, None, name, 3)
        nu, nv = P.shape[:2]
        if nu < pu + 1 or nv < pv + 1:
            raise PoleError(f"{name}: a {nu}x{nv} net is too small for degrees ({pu}, {pv})")
        self.degree_u, self.degree_v = pu, pv
        self.knots_u = _check_knots(knots_u, pu, nu, f"{name} (u knots)")
        self.knots_v = _check_knots(knots_v, pv, nv, f"{name} (v knots)")
        self.poles = P
        self.weights = _check_weights(weights, (nu, nv), name)
        self.periodic_u, self.periodic_v = bool(periodic_u), bool(periodic_v)
        self.fidelity = fidelity if fidelity is not None else Fidelity()
        self._Pw = None
        self._fast = None
        if self.periodic_u:
            _check_periodic(self.knots_u, pu, self.homogeneous, f"{name} (u)")
        if self.periodic_v:
            _check_periodic(self.knots_v, pv, self.homogeneous.swapaxes(0, 1), f"{name} (v)")

    @classmethod
    def _from_homogeneous(
        cls,
        pu: int,
        pv: int,
        ku: np.ndarray,
        kv: np.ndarray,
        Pw: np.ndarray,
        rational: bool,
        periodic_u: bool = False,
        periodic_v: bool = False,
        fidelity: Fidelity | None = None,
    ) -> BSplineSurface:
        if rational:
            w = Pw[..., -1]
            return cls(
                pu,
                pv,
                ku,
                kv,
                Pw[..., :-1] / w[..., None],
                w,
                periodic_u,
                periodic_v,
                fidelity=fidelity,
            )
        return cls(pu, pv, ku, kv, Pw[..., :-1], None, periodic_u, periodic_v, fidelity=fidelity)

    @classmethod
    def bezier(cls, poles: Any, weights: Any = None) -> BSplineSurface:
        """A tensor Bézier patch on [0, 1]² (Lakså (9.35))."""
        P = _check_poles(poles, None, "Bézier surface", 3)
        pu, pv = P.shape[0] - 1, P.shape[1] - 1
        return cls(
            pu,
            pv,
            [0.0] * (pu + 1) + [1.0] * (pu + 1),
            [0.0] * (pv + 1) + [1.0] * (pv + 1),
            P,
            weights,
        )

    # -- properties ----------------------------------------------------------------------------
    @property
    def nu(self) -> int:
        return self.poles.shape[0]

    @property
    def nv(self) -> int:
        return self.poles.shape[1]

    @property
    def domain(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return (
            (float(self.knots_u[self.degree_u]), float(self.knots_u[self.nu])),
            (float(self.knots_v[self.degree_v]), float(self.knots_v[self.nv])),
        )

    @property
    def homogeneous(self) -> np.ndarray:
        if self._Pw is None:
            w = np.ones(self.poles.shape[:2]) if self.weights is None else self.weights
            self._Pw = np.concatenate((self.poles * w[..., None], w[..., None]), axis=2)
        return self._Pw

    def __repr__(self) -> str:
        kind = "NURBS" if self.is_rational else "B-spline"
        (a, b), (c, d) = self.domain
        per = "".join(
            f", periodic_{x}" for x, f in (("u", self.periodic_u), ("v", self.periodic_v)) if f
        )
        return (
            f"BSplineSurface({kind}, degrees=({self.degree_u}, {self.degree_v}), "
            f"poles={self.nu}x{self.nv}, domain=[{a:g}, {b:g}]x[{c:g}, {d:g}]{per})"
        )

    # -- evaluation ----------------------------------------------------------------------------
    def _params(self, u: Any, v: Any) -> tuple[np.ndarray, np.ndarray]:
        uu, vv = param_pairs(u, v)
        uu = _to_domain(uu, self.knots_u, self.degree_u, self.nu, self.periodic_u, "u parameter")
        vv = _to_domain(vv, self.knots_v, self.degree_v, self.nv, self.periodic_v, "v parameter")
        return uu, vv

    def derivatives(self, u: Any, v: Any, n: int = 1) -> np.ndarray:
        """All partial derivatives ``∂u^k ∂v^l`` with ``k, l <= n``: ``(n+1, n+1, m, dim)``."""
        n = _check_order(n, "derivative order")
        uu, vv = self._params(u, v)
        return self._derivs(uu, vv, n, n)

    def _derivs(self, uu: np.ndarray, vv: np.ndarray, ndu: int, ndv: int) -> np.ndarray:
        pu, pv = self.degree_u, self.degree_v
        su = find_span(self.knots_u, pu, self.nu, uu)
        sv = find_span(self.knots_v, pv, self.nv, vv)
        Nu = basis_derivatives(self.knots_u, pu, su, uu, ndu)  # (ndu+1, m, pu+1)
        Nv = basis_derivatives(self.knots_v, pv, sv, vv, ndv)
        iu = su[:, None] - pu + np.arange(pu + 1)
        iv = sv[:, None] - pv + np.arange(pv + 1)
        src = self.poles if self.weights is None else self.homogeneous
        local = src[iu[:, :, None], iv[:, None, :]]  # (m, pu+1, pv+1, D)
        tmp = np.einsum("kmi,mijd->kmjd", Nu, local)
        A = np.einsum("kmjd,lmj->klmd", tmp, Nv)
        if self.weights is None:
            return A
        return _rational_derivs_2d(A)

    def evaluate(self, u: Any, v: Any, du: int = 0, dv: int = 0) -> np.ndarray:
        """Points or the partial derivative ``∂u^du ∂v^dv`` at ``(u[i], v[i])``: ``(m, dim)``."""
        du = _check_order(du, "du")
        dv = _check_order(dv, "dv")
        uu, vv = self._params(u, v)
        if (
            du > self.degree_u
            and self.weights is None
            or dv > self.degree_v
            and self.weights is None
        ):
            return np.zeros((uu.size, self.dim))
        if du == dv == 0 and max(self.degree_u, self.degree_v) <= _POWER_MAX_DEGREE:
            return self._fast_eval(uu, vv)
        return self._derivs(uu, vv, du, dv)[du, dv]

    __call__ = evaluate

    def evaluate_grid(self, u: Any, v: Any, du: int = 0, dv: int = 0) -> np.ndarray:
        """Points or a partial derivative on the tensor grid ``u x v``: ``(len(u), len(v), dim)``.

        Separable (two dense basis matrices and two matrix products), so a grid costs far less
        per point than scattered evaluation: this is the tessellation and preview path.
        """
        du = _check_order(du, "du")
        dv = _check_order(dv, "dv")
        uu = _to_domain(
            _as_params(u, "u parameter"),
            self.knots_u,
            self.degree_u,
            self.nu,
            self.periodic_u,
            "u parameter",
        )
        vv = _to_domain(
            _as_params(v, "v parameter"),
            self.knots_v,
            self.degree_v,
            self.nv,
            self.periodic_v,
            "v parameter",
        )
        rational = self.weights is not None
        Bu = basis_matrix(self.knots_u, self.degree_u, self.nu, uu, du)  # (du+1, mu, nu)
        Bv = basis_matrix(self.knots_v, self.degree_v, self.nv, vv, dv)
        src = self.homogeneous if rational else self.poles
        D = src.shape[2]
        # (Bv @ (Bu @ P)^T): two BLAS products, the point grid is never gathered
        Pt = np.ascontiguousarray(src.transpose(1, 0, 2)).reshape(self.nv, -1)  # (nv, nu*D)

        def grid(k: int, l: int) -> np.ndarray:
            tmp = (Bv[l] @ Pt).reshape(vv.size, self.nu, D)  # (mv, nu, D)
            tmp = np.ascontiguousarray(tmp.transpose(1, 0, 2)).reshape(self.nu, -1)
            return (Bu[k] @ tmp).reshape(uu.size, vv.size, D)

        if not rational:
            return grid(du, dv)
        A = np.empty((du + 1, dv + 1, uu.size, vv.size, D))
        for k in range(du + 1):
            for l in range(dv + 1):
                A[k, l] = grid(k, l)
        return _rational_derivs_2d(A)[du, dv]

    # fast path: per-patch power-basis coefficients in the local parameter of each span
    def _power(self) -> tuple:
        if self._fast is None:
            pu, pv = self.degree_u, self.degree_v
            src = self.poles if self.weights is None else self.homogeneous
            D = src.shape[2]
            bu, Cu = _power_table(self.knots_u, pu, src)  # (su, pu+1, nv, D)
            su = Cu.shape[0]
            X = np.moveaxis(Cu, 2, 0).reshape(self.nv, -1)
            bv, Cv = _power_table(self.knots_v, pv, X)  # (sv, pv+1, su*(pu+1)*D)
            sv = Cv.shape[0]
            T = Cv.reshape(sv, pv + 1, su, pu + 1, D).transpose(1, 3, 4, 2, 0)
            self._fast = (
                _Locator(bu),
                _Locator(bv),
                np.ascontiguousarray(T.reshape(-1, su * sv)),
                (pv + 1, pu + 1, D),
            )
        return self._fast

    def _fast_eval(self, uu: np.ndarray, vv: np.ndarray) -> np.ndarray:
        """Points through the cached power-form patches (degree <= 5), in chunks, on two
        threads for large inputs."""
        bu, bv, T, shape = self._power()
        rational = self.weights is not None

        def run(lo: int, hi: int, out: np.ndarray) -> None:
            for s in range(lo, hi, _CHUNK):
                e = min(s + _CHUNK, hi)
                r = _power_eval_2d(bu, bv, T, shape, uu[s:e], vv[s:e])
                out[s:e] = r[:, :-1] / r[:, -1:] if rational else r

        out = np.empty((uu.size, self.dim))
        _parallel(run, uu.size, out)
        return out

    # -- exact algebra -------------------------------------------------------------------------
    def _axis_op(self, direction: str):
        if direction not in ("u", "v"):
            raise InputError(f"direction must be 'u' or 'v', got {direction!r}")
        return direction == "u"

    def _open_dir(self, is_u: bool) -> tuple[np.ndarray, int, np.ndarray]:
        """Knots, degree and homogeneous poles with the chosen direction on axis 0, clamped."""
        Pw = self.homogeneous if is_u else self.homogeneous.swapaxes(0, 1)
        k, p = (self.knots_u, self.degree_u) if is_u else (self.knots_v, self.degree_v)
        periodic = self.periodic_u if is_u else self.periodic_v
        n = Pw.shape[0]
        clamped = np.all(k[: p + 1] == k[p]) and np.all(k[n:] == k[n])
        if periodic or not clamped:
            k, Pw = _clamp(k, p, Pw)
        return k, p, Pw

    def _rebuild(self, is_u: bool, k: np.ndarray, p: int, Pw: np.ndarray) -> BSplineSurface:
        if is_u:
            return BSplineSurface._from_homogeneous(
                p,
                self.degree_v,
                k,
                self.knots_v,
                Pw,
                self.is_rational,
                False,
                self.periodic_v,
                self.fidelity,
            )
        return BSplineSurface._from_homogeneous(
            self.degree_u,
            p,
            self.knots_u,
            k,
            Pw.swapaxes(0, 1),
            self.is_rational,
            self.periodic_u,
            False,
            self.fidelity,
        )

    def clamped(self, periodic_too: bool = True) -> BSplineSurface:
        """The same surface with clamped knot vectors (exact). With ``periodic_too=False`` only
        the open, unclamped directions are clamped and periodic ones stay periodic."""
        s = self
        for is_u in (True, False):
            k, p, n = (s.knots_u, s.degree_u, s.nu) if is_u else (s.knots_v, s.degree_v, s.nv)
            periodic = s.periodic_u if is_u else s.periodic_v
            done = np.all(k[: p + 1] == k[p]) and np.all(k[n:] == k[n])
            if (periodic and periodic_too) or (not periodic and not done):
                k2, p2, Pw = s._open_dir(is_u)
                s = s._rebuild(is_u, k2, p2, Pw)
        return s

    def insert_knot(self, value: float, direction: str = "u", times: int = 1) -> BSplineSurface:
        """Insert a knot in ``direction`` (exact; a periodic direction is clamped first)."""
        is_u = self._axis_op(direction)
        times = _check_order(times, "times")
        k, p, Pw = self._open_dir(is_u)
        a, b = k[p], k[Pw.shape[0]]
        if not a <= value <= b:
            raise ParameterError(f"{direction} knot {value!r} outside the domain [{a!r}, {b!r}]")
        k, Pw = _insert(k, p, Pw, float(value), times)
        return self._rebuild(is_u, k, p, Pw)

    def insert_knots(self, values: Sequence[float], direction: str = "u") -> BSplineSurface:
        is_u = self._axis_op(direction)
        k, p, Pw = self._open_dir(is_u)
        k, Pw = _insert_many(k, p, Pw, values)
        return self._rebuild(is_u, k, p, Pw)

    def remove_knot(
        self, value: float, direction: str = "u", times: int = 1, tol: float | None = None
    ) -> tuple[BSplineSurface, float]:
        """Remove a knot in ``direction`` as far as the pole change stays within ``tol``
        (default: exact). Returns ``(surface, error)`` with the largest pole change (a bound on
        the surface's move for a non-rational surface)."""
        is_u = self._axis_op(direction)
        k, p, Pw = self._open_dir(is_u)
        limit = _tol().removal * self.size() if tol is None else float(tol)
        err = 0.0
        for _ in range(_check_order(times, "times")):
            if not np.any(k == value) or value in (k[p], k[-p - 1]):
                break
            k2, Pw2, e = _remove_once(k, p, Pw, float(value))
            if e > limit or np.any(Pw2[..., -1] <= 0):
                break
            k, Pw, err = k2, Pw2, max(err, e)
        return self._rebuild(is_u, k, p, Pw), err

    def elevate_degree(self, times_u: int = 0, times_v: int = 0) -> BSplineSurface:
        """Raise the degrees by ``times_u`` and ``times_v`` (exact)."""
        s = self
        for is_u, t in ((True, times_u), (False, times_v)):
            t = _check_order(t, "times")
            if t:
                k, p, Pw = s._open_dir(is_u)
                _check_degree(p + t, "elevated surface")
                k, Pw, _ = _elevate(k, p, Pw, t)
                s = s._rebuild(is_u, k, p + t, Pw)
        return s

    def bezier_patches(self) -> list[list[BSplineSurface]]:
        """The Bézier patches, ``[i][j]`` for the i-th u span and j-th v span (exact)."""
        ku, pu, Pw = self._open_dir(True)
        bu, segs_u = _bezier_decompose(ku, pu, Pw)  # (su, pu+1, nv, D)
        out = []
        kv, pv = self.knots_v, self.degree_v
        for i, seg in enumerate(segs_u):
            tmp = BSplineSurface._from_homogeneous(
                pu,
                pv,
                [bu[i]] * (pu + 1) + [bu[i + 1]] * (pu + 1),
                kv,
                seg,
                self.is_rational,
                False,
                self.periodic_v,
            )
            kk, _, Pv = tmp._open_dir(False)
            bv, segs_v = _bezier_decompose(kk, pv, Pv)
            row = []
            for j, sv in enumerate(segs_v):
                row.append(
                    BSplineSurface._from_homogeneous(
                        pu,
                        pv,
                        [bu[i]] * (pu + 1) + [bu[i + 1]] * (pu + 1),
                        [bv[j]] * (pv + 1) + [bv[j + 1]] * (pv + 1),
                        sv.swapaxes(0, 1),
                        self.is_rational,
                    )
                )
            out.append(row)
        return out

    def reparametrize(
        self, u: tuple[float, float] = (0.0, 1.0), v: tuple[float, float] = (0.0, 1.0)
    ) -> BSplineSurface:
        """The same surface on ``[u0, u1] x [v0, v1]`` (affine in each parameter)."""
        ku = _reparam_knots(self.knots_u, self.degree_u, self.nu, *map(float, u))
        kv = _reparam_knots(self.knots_v, self.degree_v, self.nv, *map(float, v))
        return BSplineSurface(
            self.degree_u,
            self.degree_v,
            ku,
            kv,
            self.poles,
            self.weights,
            self.periodic_u,
            self.periodic_v,
            fidelity=self.fidelity,
        )

    def transposed(self) -> BSplineSurface:
        """Swap the roles of u and v (the normal flips)."""
        w = None if self.weights is None else self.weights.T
        return BSplineSurface(
            self.degree_v,
            self.degree_u,
            self.knots_v,
            self.knots_u,
            self.poles.swapaxes(0, 1),
            w,
            self.periodic_v,
            self.periodic_u,
            fidelity=self.fidelity,
        )

    def reversed(self, direction: str = "u") -> BSplineSurface:
        """Reverse the parameter in one direction (the normal flips)."""
        is_u = self._axis_op(direction)
        if is_u:
            (a, b), _ = self.domain
            k = (a + b) - self.knots_u[::-1]
            w = None if self.weights is None else self.weights[::-1]
            return BSplineSurface(
                self.degree_u,
                self.degree_v,
                k,
                self.knots_v,
                self.poles[::-1],
                w,
                self.periodic_u,
                self.periodic_v,
                fidelity=self.fidelity,
            )
        return self.transposed().reversed("u").transposed()

    def iso_curve(self, value: float, direction: str = "u") -> BSplineCurve:
        """The exact iso-parametric curve ``u = value`` (direction 'u', a curve in v) or
        ``v = value`` (direction 'v', a curve in u)."""
        is_u = self._axis_op(direction)
        Pw = self.homogeneous if is_u else self.homogeneous.swapaxes(0, 1)
        k, p = (self.knots_u, self.degree_u) if is_u else (self.knots_v, self.degree_v)
        per = self.periodic_u if is_u else self.periodic_v
        n = Pw.shape[0]
        t = _to_domain(np.array([float(value)]), k, p, n, per, f"{direction} parameter")
        span = find_span(k, p, n, t)
        N = basis_functions(k, p, span, t)[0]
        row = np.einsum("i,i...->...", N, Pw[span[0] - p : span[0] + 1])  # (n_other, D)
        ko, po, pero = (
            (self.knots_v, self.degree_v, self.periodic_v)
            if is_u
            else (self.knots_u, self.degree_u, self.periodic_u)
        )
        return BSplineCurve._from_homogeneous(po, ko, row, self.is_rational, pero, self.fidelity)

    def boundary_curves(self) -> tuple[BSplineCurve, BSplineCurve, BSplineCurve, BSplineCurve]:
        """The four boundary curves ``S(u, v0), S(u1, v), S(u, v1), S(u0, v)`` (as a loop, the
        last two traversed forwards in their own parameter)."""
        (a, b), (c, d) = self.domain
        return (
            self.iso_curve(c, "v"),
            self.iso_curve(b, "u"),
            self.iso_curve(d, "v"),
            self.iso_curve(a, "u"),
        )

    def transformed(self, matrix: Any = None, offset: Any = None) -> BSplineSurface:
        """Affine image ``A x + v`` of the surface (applied to the poles, exact)."""
        P = _affine(self.poles, matrix, offset)
        return BSplineSurface(
            self.degree_u,
            self.degree_v,
            self.knots_u,
            self.knots_v,
            P,
            self.weights,
            self.periodic_u,
            self.periodic_v,
            fidelity=self.fidelity,
        )


def make_compatible_surfaces(surfaces: Sequence[BSplineSurface]) -> list[BSplineSurface]:
    """Bring surfaces on one domain to common degrees and knot vectors in both directions
    (exact), so that their poles can be added: the step that sums the terms of boolean-sum
    surfaces (Lakså (9.37)). Periodic directions are clamped first.

    Raises:
        CompatibilityError: the domains differ.
    """
    if not surfaces:
        raise InputError("make_compatible_surfaces needs at least one surface")
    d0 = surfaces[0].domain
    for i, s in enumerate(surfaces):
        if not np.allclose(s.domain, d0, rtol=0, atol=_tol().knot * max(1.0, np.abs(d0).max())):
            raise CompatibilityError(
                f"surface {i} has domain {s.domain}, surface 0 has {d0}; reparametrise them first"
            )
    pu = max(s.degree_u for s in surfaces)
    pv = max(s.degree_v for s in surfaces)
    dim = max(s.dim for s in surfaces)
    out = []
    for s in surfaces:
        s = s.elevate_degree(pu - s.degree_u, pv - s.degree_v)
        if s.dim < dim:
            P = np.concatenate((s.poles, np.zeros(s.poles.shape[:2] + (dim - s.dim,))), axis=2)
            s = BSplineSurface(
                s.degree_u,
                s.degree_v,
                s.knots_u,
                s.knots_v,
                P,
                s.weights,
                s.periodic_u,
                s.periodic_v,
                fidelity=s.fidelity,
            )
        # clamp periodic or unclamped directions (no-op insertion of nothing)
        s = s.insert_knots([], "u").insert_knots([], "v")
        out.append(s)
    for direction in ("u", "v"):
        key = "knots_u" if direction == "u" else "knots_v"
        tolk = _tol().knot * max(1.0, np.abs(d0).max())
        vals, mult = _merged_knots([getattr(s, key) for s in out], tolk)
        new = []
        for s in out:
            k = _snap(getattr(s, key), vals, tolk)
            ku, kv = (k, s.knots_v) if direction == "u" else (s.knots_u, k)
            s = BSplineSurface(
                s.degree_u, s.degree_v, ku, kv, s.poles, s.weights, fidelity=s.fidelity
            )
            missing = _missing(k, vals, mult)
            new.append(s.insert_knots(missing, direction) if missing else s)
        out = new
    return out


def _bernstein_to_centered_power(p: int) -> np.ndarray:
    """Matrix ``M`` with ``Σ_i c_i B_{i,p}(s) = Σ_a (M c)_a y^a`` for ``y = 2s - 1 in [-1, 1]``.

    The centred monomials keep the coefficients near the size of the poles, so the power form
    loses about ten times less than the plain one on [0, 1] (measured: ~1e-14 relative at
    degree 3, ~1e-13 at degree 5)."""
    P = np.polynomial.polynomial
    M = np.zeros((p + 1, p + 1))
    for i in range(p + 1):
        poly = P.polymul(P.polypow([1.0, 1.0], i), P.polypow([1.0, -1.0], p - i))
        M[: poly.size, i] = math.comb(p, i) * poly / 2.0**p
    return M


_CHUNK = 4096
_POWER_MAX_DEGREE = 9  # above this the power form loses digits: use the basis-function path


def _parallel(run, m: int, out: np.ndarray) -> None:
    """Run ``run(lo, hi, out)`` over ``[0, m)``, split across two threads when ``m`` is large
    (the numpy kernels used release the GIL)."""
    if m < 8 * _CHUNK:
        run(0, m, out)
        return
    from concurrent.futures import ThreadPoolExecutor

    half = (m // 2 // _CHUNK + 1) * _CHUNK
    with ThreadPoolExecutor(2) as ex:
        futs = [ex.submit(run, 0, half, out), ex.submit(run, half, m, out)]
        for f in futs:
            f.result()


def _power_table(knots: np.ndarray, p: int, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bézier-extract along axis 0 and convert each segment to centred monomials of its local
    parameter: ``(breakpoints, C[segment, a, ...])``."""
    breaks, segs = _bezier_decompose(knots, p, P)
    return breaks, np.einsum("ai,si...->sa...", _bernstein_to_centered_power(p), segs)


def _horner(G: np.ndarray, y: np.ndarray) -> np.ndarray:
    """``Σ_a G[a] y^a`` with the point index on the last axis of ``G`` and ``y``."""
    R = G[-1] * y  # the first product allocates: cheaper than a copy then an in-place product
    R += G[-2]
    for a in range(G.shape[0] - 3, -1, -1):
        R *= y
        R += G[a]
    return R


class _Locator:
    """Span lookup for sorted breakpoints, returning the span and the centred local parameter
    ``y = 2 (x - x_i) / h_i - 1``: direct for uniform breakpoints, else a bucket table plus one
    correction step (``searchsorted`` when the breakpoints are too uneven for a small table)."""

    __slots__ = ("breaks", "a", "scale", "lut", "last", "uniform", "h")

    def __init__(self, breaks: np.ndarray) -> None:
        self.breaks = breaks
        self.a = float(breaks[0])
        self.last = breaks.size - 2
        width = float(breaks[-1] - breaks[0])
        steps = np.diff(breaks)
        gap = float(np.min(steps))
        self.h = width / (self.last + 1)
        self.uniform = bool(np.all(np.abs(steps - self.h) <= 1e-14 * max(width, 1.0)))
        n_buckets = int(np.ceil(2.0 * width / gap)) if gap > 0 else 0
        if 0 < n_buckets <= 1 << 16:
            self.scale = n_buckets / width
            left = self.a + np.arange(n_buckets + 1) / self.scale
            lut = np.searchsorted(breaks, left, side="right") - 1
            self.lut = np.clip(lut, 0, self.last).astype(np.intp)
        else:
            self.lut = None
            self.scale = 0.0

    def __call__(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        br = self.breaks
        if self.uniform:
            y = (x - self.a) * (1.0 / self.h)
            i = y.astype(np.intp)
            np.clip(i, 0, self.last, out=i)
            y -= i
            y *= 2.0
            y -= 1.0
            return i, y
        if self.lut is not None:
            j = ((x - self.a) * self.scale).astype(np.intp)
            np.clip(j, 0, self.lut.size - 1, out=j)
            i = self.lut[j]
            i += x >= br[np.minimum(i + 1, self.last + 1)]
            np.minimum(i, self.last, out=i)
        else:
            i = np.searchsorted(br, x, side="right") - 1
            np.clip(i, 0, self.last, out=i)
        lo = br[i]
        y = (x - lo) * (2.0 / (br[i + 1] - lo))
        y -= 1.0
        return i, y


def _power_eval_2d(loc_u, loc_v, T, shape, u, v) -> np.ndarray:
    """Points from the power-form table ``T`` (rows ordered (b, a, d); a column per patch)."""
    iu, s = loc_u(u)
    iv, t = loc_v(v)
    iu *= loc_v.last + 1
    iu += iv
    G = T[:, iu].reshape(shape + (u.size,))  # (pv+1, pu+1, D, m)
    return _horner(_horner(G, t), s).T


def _power_eval_1d(loc, T, shape, t) -> np.ndarray:
    i, s = loc(t)
    return _horner(T[:, i].reshape(shape + (t.size,)), s).T


# ------------------------------------------------------------------------------------------------
# patch sets
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass
class PatchSet:
    """Several surfaces plus which edges they share and with what continuity.

    Attributes:
        surfaces: the patches.
        shared: ``[(i, edge_i, j, edge_j, continuity)]`` with edges named ``"u0", "u1", "v0",
            "v1"`` and continuity ``"C0" | "G1" | "C1" | ...``.
        fidelity: of the whole set.
    """

    surfaces: list[BSplineSurface]
    shared: list[tuple[int, str, int, str, str]] = dataclasses.field(default_factory=list)
    fidelity: Fidelity = dataclasses.field(default_factory=Fidelity)

    def __len__(self) -> int:
        return len(self.surfaces)

    def __iter__(self):
        return iter(self.surfaces)

    def __getitem__(self, i: int) -> BSplineSurface:
        return self.surfaces[i]
