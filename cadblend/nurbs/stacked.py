"""Evaluation of several curves or surfaces at once: one basis evaluation and one contraction
of their stacked poles for all splines of the same degrees and knot vectors.

The constructions build families of splines that share their spaces (the quads of an N-sided
fill, their edges and cross fields, the faces around a hole); evaluating them one at a time costs
the fixed overhead of an evaluation per spline. These functions group the splines by their
spaces (:func:`same_spaces`) and evaluate each group in one pass (Piegl & Tiller, *The NURBS
Book* (1997), A3.5/A3.6 for the tensor-product values and derivatives, A4.4 for the quotient
rule of rational surfaces); the numbers are those of the splines' own evaluators to round-off.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.interpolate import BSpline

from .basis import basis_derivatives, find_span
from .curve import BSplineCurve
from .evaluator import derivative_poles
from .spline import _rational_derivs, _rational_derivs_2d, tensor_derivatives
from .surface import BSplineSurface

__all__ = ["evaluate_curves", "homogeneous_tables", "same_spaces", "evaluate_grids",
           "stacked_derivatives"]


def evaluate_curves(curves: Sequence[BSplineCurve], t: np.ndarray, n: int = 0) -> np.ndarray:
    """Points and derivatives up to order ``n`` of several curves of one dimension at the same
    parameters (inside their domains): ``(len(curves), n + 1, len(t), dim)``.

    The clamped non-rational curves of one degree and knot vector are evaluated together, as
    one vector-valued spline in scipy's compiled de Boor evaluation (the derivatives by its
    ``nu`` argument); the points are those of :meth:`BSplineCurve.evaluate`. The clamped
    rational curves of one degree and knot vector are evaluated together in homogeneous
    coordinates (:func:`homogeneous_tables`) and divided by the quotient rule (Piegl & Tiller
    (1997) A4.2): the numbers of their own :meth:`BSplineCurve.derivatives`. Periodic and other
    curves go through their own :meth:`BSplineCurve.derivatives`."""
    t = np.asarray(t, dtype=float)
    out = np.empty((len(curves), n + 1, t.size, curves[0].dim))
    groups: dict[tuple[int, bool, bytes], list[int]] = {}
    for i, c in enumerate(curves):
        if c.periodic or not c.knots[c.n - 1] < c.knots[c.n]:
            out[i] = c.evaluate(t)[None] if n == 0 else c.derivatives(t, n)
        else:
            groups.setdefault((c.degree, c.is_rational, c.knots.tobytes()), []).append(i)
    for (_, rational, _), idx in groups.items():
        if rational:
            A = homogeneous_tables([curves[i] for i in idx], t, n)  # (n + 1, m, G, dim + 1)
            out[idx] = _rational_derivs(A).transpose(2, 0, 1, 3)
            continue
        c = curves[idx[0]]
        P = np.concatenate([curves[i].poles for i in idx], axis=1)  # (poles, len(idx) * dim)
        b = BSpline.construct_fast(c.knots, P, c.degree)
        V = np.stack([b(t, k) for k in range(n + 1)])  # (n + 1, len(t), len(idx) * dim)
        out[idx] = V.reshape(n + 1, t.size, len(idx), -1).transpose(2, 0, 1, 3)
    return out


def homogeneous_tables(curves: Sequence[BSplineCurve], t: np.ndarray, n: int = 0
                       ) -> np.ndarray:
    """The homogeneous points ``(w x, w)`` and their derivatives up to order ``n`` of several
    clamped rational curves of one degree, knot vector and dimension at ``t`` (inside their
    domain): ``(n + 1, len(t), len(curves), dim + 1)``.

    One spline with the curves' stacked homogeneous poles and its derivative splines
    (:func:`~cadblend.nurbs.evaluator.derivative_poles`), as the curves' own evaluators build
    them column by column: the numbers are theirs. The last column is the weight function."""
    c = curves[0]
    P = np.concatenate([ci.homogeneous for ci in curves], axis=1)
    f = BSpline.construct_fast(c.knots, P, c.degree)
    A = np.zeros((n + 1, t.size, P.shape[1]))
    for k in range(min(n, c.degree) + 1):
        if k:
            kn, Q = derivative_poles(f.t, f.k, f.c)
            f = BSpline.construct_fast(kn, Q, f.k - 1)
        A[k] = f(t)
    return A.reshape(n + 1, t.size, len(curves), -1)


def same_spaces(surfaces: Sequence[BSplineSurface]) -> dict[tuple, list[int]]:
    """The indices of the surfaces with the same degrees, rationality and knot vectors, keyed
    by ``(degree_u, degree_v, is_rational, knots_u bytes, knots_v bytes)`` (the surfaces one
    basis evaluation serves)."""
    groups: dict[tuple, list[int]] = {}
    for q, S in enumerate(surfaces):
        key = (S.degree_u, S.degree_v, S.is_rational, S.knots_u.tobytes(), S.knots_v.tobytes())
        groups.setdefault(key, []).append(q)
    return groups


def evaluate_grids(surfaces: Sequence[BSplineSurface], u: np.ndarray, v: np.ndarray
                   ) -> np.ndarray:
    """The points of several clamped surfaces on the same tensor grid ``u x v`` (inside their
    domains): ``(len(surfaces), len(u), len(v), dim)``.

    Surfaces of the same degrees and knot vectors share the two basis matrices and one
    contraction of their stacked (homogeneous) poles (Piegl & Tiller (1997) A3.5, A4.3), so the
    quads of one construction are measured in one pass instead of one evaluation each."""
    u, v = np.asarray(u, dtype=float), np.asarray(v, dtype=float)
    out = np.empty((len(surfaces), u.size, v.size, surfaces[0].dim))
    for (pu, pv, rational, _, _), g in same_spaces(surfaces).items():
        S0 = surfaces[g[0]]
        # dense basis tables: the basis as one vector-valued spline (no sparse matrix built)
        Bu = BSpline.construct_fast(S0.knots_u, np.eye(S0.nu), pu)(u)
        Bv = BSpline.construct_fast(S0.knots_v, np.eye(S0.nv), pv)(v)
        src = np.stack([surfaces[q].homogeneous if rational else surfaces[q].poles for q in g])
        G, nu, nv, d = src.shape
        A = np.matmul(Bu, src.reshape(G, nu, nv * d)).reshape(G, u.size, nv, d)
        H = np.matmul(Bv, A)  # (G, len(u), len(v), d)
        out[g] = H[..., :-1] / H[..., -1:] if rational else H
    return out


def stacked_derivatives(surfaces: Sequence[BSplineSurface], u: np.ndarray, v: np.ndarray,
                        n: int = 2) -> np.ndarray:
    """The derivative tables ``D[i, j] = d^(i+j) S / du^i dv^j`` (``i + j <= n``; the entries
    with ``i + j > n`` are left undefined) of several surfaces, surface ``q`` at its own
    parameters ``(u[q], v[q])`` (``(len(surfaces), m)`` arrays, clipped to each domain):
    ``(n + 1, n + 1, len(surfaces) * m, dim)``, surface after surface.

    Surfaces with the same degrees and knots share one basis evaluation and one contraction of
    their stacked local poles (Piegl & Tiller A3.6, A4.4): the quads of a fill, or the faces
    around a hole, in one pass instead of one evaluation each."""
    u, v = np.atleast_2d(u), np.atleast_2d(v)
    m = u.shape[1]
    D = np.empty((n + 1, n + 1, len(surfaces) * m, surfaces[0].dim))
    for (pu, pv, rational, _, _), g in same_spaces(surfaces).items():
        S0 = surfaces[g[0]]
        (u0, u1), (v0, v1) = S0.domain
        uu, vv = np.clip(u[g], u0, u1).ravel(), np.clip(v[g], v0, v1).ravel()
        su = find_span(S0.knots_u, pu, S0.nu, uu)
        sv = find_span(S0.knots_v, pv, S0.nv, vv)
        Nu = basis_derivatives(S0.knots_u, pu, su, uu, n)  # (n + 1, G m, pu + 1)
        Nv = basis_derivatives(S0.knots_v, pv, sv, vv, n)
        src = np.stack([surfaces[q].homogeneous if rational else surfaces[q].poles for q in g])
        qi = np.repeat(np.arange(len(g)), m)
        iu = su[:, None] - pu + np.arange(pu + 1)
        iv = sv[:, None] - pv + np.arange(pv + 1)
        local = src[qi[:, None, None], iu[:, :, None], iv[:, None, :]]  # (G m, pu+1, pv+1, d)
        A = tensor_derivatives(Nu, local, Nv)
        rows = (np.asarray(g)[:, None] * m + np.arange(m)).ravel()
        D[:, :, rows] = _rational_derivs_2d(A, n) if rational else A
    return D
