"""What curves and surfaces share: pole and weight checks, the periodic convention, the quotient
rule of rational derivatives and the common base class.

Periodic convention (Lakså §0/(6.12), "closed" curves): a periodic spline of degree ``p`` with
``n`` poles has a full knot vector ``t_0..t_{n+p}`` whose last ``p`` poles repeat the first ``p``
(``poles[n-p+i] == poles[i]``) and whose knots repeat with the period ``T = t_n - t_p``
(``t_{j+n-p} = t_j + T``). The domain is ``[t_p, t_n)`` and parameters are wrapped into it.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from ..errors import KnotVectorError, PoleError, WeightError
from ..tolerance import model_size

__all__: list[str] = []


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


@functools.lru_cache(maxsize=64)
def _quotient_levels(nu: int, nv: int, top: int) -> tuple[tuple[np.ndarray, ...], ...]:
    """The surface quotient rule's terms, by total order ``t = k + l`` (``1 <= t <= top``): the
    flat indices ``k (nv + 1) + l`` of the level's partials, and for each of their terms
    ``C(k, i) C(l, j) W[i, j] S[k - i, l - j]`` (``(i, j) != (0, 0)``) the flat indices of
    ``W`` and ``S``, the binomial factors ``(terms, 1, 1)`` and where each partial's terms
    start (they are listed partial by partial)."""
    levels = []
    for t in range(1, top + 1):
        rows, wi, si, coef = [], [], [], []
        for k in range(max(0, t - nv), min(nu, t) + 1):
            l = t - k
            rows.append(k * (nv + 1) + l)
            for i in range(k + 1):
                for j in range(l + 1):
                    if i or j:
                        wi.append(i * (nv + 1) + j)
                        si.append((k - i) * (nv + 1) + l - j)
                        coef.append((len(rows) - 1, math.comb(k, i) * math.comb(l, j)))
        owner = np.array([r for r, _ in coef])
        starts = np.searchsorted(owner, np.arange(len(rows)))
        factors = np.array([c for _, c in coef], dtype=float)[:, None, None]
        levels.append((np.array(rows), starts, np.array(wi), np.array(si), factors))
    return tuple(levels)


def tensor_derivatives(Nu: np.ndarray, local: np.ndarray, Nv: np.ndarray) -> np.ndarray:
    """The tensor-product sums ``A[k, l, m] = sum_ij Nu[k, m, i] local[m, i, j] Nv[l, m, j]``
    (Piegl & Tiller A3.6: the partial derivatives at ``m`` points from the basis tables
    ``Nu (ku, m, pu + 1)``, ``Nv (kv, m, pv + 1)`` and the local poles ``local (m, pu + 1,
    pv + 1, d)``): ``(ku, kv, m, d)``, as two batched matrix products (about four times faster
    than the same sums by ``einsum`` at every size measured, 65 to 2000 points)."""
    m, pu1, pv1, d = local.shape
    ku, kv = Nu.shape[0], Nv.shape[0]
    t = np.matmul(Nu.transpose(1, 0, 2), local.reshape(m, pu1, pv1 * d))  # (m, ku, pv1 d)
    t = t.reshape(m, ku, pv1, d).transpose(0, 2, 1, 3).reshape(m, pv1, ku * d)
    A = np.matmul(Nv.transpose(1, 0, 2), t)  # (m, kv, ku d)
    return A.reshape(m, kv, ku, d).transpose(2, 1, 0, 3)


def _rational_derivs_2d(A: np.ndarray, total: int | None = None) -> np.ndarray:
    """Surface quotient rule (Piegl–Tiller A4.4): ``A[k, l]`` homogeneous ∂u^k ∂v^l → Euclidean.

    With ``total`` only the partials with ``k + l <= total`` are formed (they need no others of
    ``A``), by :func:`_quotients_by_order`; the rest of the result is NaN. The full table is
    formed one partial at a time. Which form runs depends on the request, not on the number of
    points, so a point gives the same bits alone and among many. Measured (2 x 2 to 4 x 4
    partials): the form by order is 2-5x faster at 1-10 points (the few-point Newton steps and
    frames that ask for a ``total``), even at about 400, 1.6-2x slower above 1000."""
    if total is not None:
        return _quotients_by_order(A, total)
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


def _quotients_by_order(A: np.ndarray, total: int) -> np.ndarray:
    """The partials ``k + l <= total`` of :func:`_rational_derivs_2d` one total order at a time:
    ``S[k, l] = (Aw[k, l] - Σ C(k, i) C(l, j) W[i, j] S[k - i, l - j]) / W[0, 0]`` over ``(i, j)
    != (0, 0)`` needs only partials of lower total order, so each order is one product and one
    sum. Many points are taken :data:`_QUOTIENT_CHUNK` at a time, with the same elementwise
    operations whatever their number."""
    nu, nv = A.shape[0] - 1, A.shape[1] - 1
    top = min(total, nu + nv)
    Af = A.reshape((nu + 1) * (nv + 1), -1, A.shape[-1])  # (pairs, points, D + 1)
    m = Af.shape[1]
    S = np.full((Af.shape[0], m, Af.shape[2] - 1), np.nan)
    levels = _quotient_levels(nu, nv, top)
    for lo in range(0, m, _QUOTIENT_CHUNK):
        hi = min(lo + _QUOTIENT_CHUNK, m)
        blk = Af[:, lo:hi]
        W = blk[:, :, -1:]
        w0 = W[0]
        Sb = S[:, lo:hi]
        Sb[0] = blk[0, :, :-1] / w0
        for rows, starts, wi, si, coef in levels:
            terms = (coef * W[wi]) * Sb[si]  # (terms, points, D), each row's terms together
            Sb[rows] = (blk[rows, :, :-1] - np.add.reduceat(terms, starts, axis=0)) / w0
    return S.reshape(A.shape[:-1] + (A.shape[-1] - 1,))


#: :func:`_quotients_by_order` works on at most this many points at a time (its gathered
#: ``(terms, m, D)`` products leave the cache above it)
_QUOTIENT_CHUNK = 512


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
