"""B-spline and NURBS curves: :class:`BSplineCurve` and :func:`make_compatible`.

A curve is a plain container of numpy arrays (full knot vector with repeats, poles ``(n, dim)``,
optional weights) with vectorised evaluation of points and derivatives and the exact operations
the constructions need (knot insertion and removal, degree elevation, Bézier extraction and
reassembly, reparametrisation, reversal, splitting). Rational curves are handled in homogeneous
coordinates (Lakså §6.6, (6.24)); the periodic convention is the one of
:mod:`cadblend.nurbs.spline`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import tolerance
from ..errors import CompatibilityError, InputError, KnotVectorError, ParameterError, PoleError
from .algebra import (
    _affine,
    _bezier_decompose,
    _clamp,
    _elevate,
    _insert,
    _insert_many,
    _merged_knots,
    _missing,
    _remove_once,
    _reparam_knots,
    _snap,
)
from .basis import (
    _check_degree,
    _check_knots,
    _check_order,
    _domain_params,
    basis_derivatives,
    find_span,
)
from .evaluator import CurveEvaluator
from .fidelity import Fidelity
from .spline import _check_periodic, _check_poles, _check_weights, _rational_derivs, _Spline

__all__ = ["BSplineCurve", "make_compatible"]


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
        self._set(p, k, P, w, periodic, fidelity)
        if self.periodic:
            _check_periodic(k, p, self.homogeneous, name)

    # -- construction helpers ------------------------------------------------------------------
    @classmethod
    def _trusted(
        cls,
        degree: int,
        knots: np.ndarray,
        poles: np.ndarray,
        weights: np.ndarray | None = None,
        periodic: bool = False,
        fidelity: Fidelity | None = None,
    ) -> BSplineCurve:
        """A curve from arrays the caller already knows to be valid (float knots of the right
        length, non-decreasing; finite float poles ``(n, dim)``; positive weights), without the
        checks of the public constructor. The arrays are kept as they are (not copied)."""
        c = cls.__new__(cls)
        c._set(int(degree), knots, poles, weights, periodic, fidelity)
        return c

    def _set(self, degree: int, knots: np.ndarray, poles: np.ndarray, weights: np.ndarray | None,
             periodic: bool, fidelity: Fidelity | None) -> None:
        self.degree = degree
        self.knots = knots
        self.poles = poles
        self.weights = weights
        self.periodic = bool(periodic)
        self.fidelity = fidelity if fidelity is not None else Fidelity()
        self._Pw = None
        self._fast = None

    @classmethod
    def _from_homogeneous(
        cls,
        degree: int,
        knots: np.ndarray,
        Pw: np.ndarray,
        rational: bool,
        periodic: bool = False,
        fidelity: Fidelity | None = None,
        trusted: bool = False,
    ) -> BSplineCurve:
        if trusted:
            # the homogeneous poles of an exact operation on a valid curve are valid again
            # (positive weights, finite poles, the operation's knots): no second check
            w = Pw[:, -1].copy() if rational else None
            P = Pw[:, :-1] / w[:, None] if rational else Pw[:, :-1].copy()
            return cls._trusted(degree, np.asarray(knots, dtype=float), P, w, periodic, fidelity)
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
        gap = tolerance.current().gap if tol is None else tol
        return bool(np.linalg.norm(ends[1] - ends[0]) <= gap)

    def __repr__(self) -> str:
        kind = "NURBS" if self.is_rational else "B-spline"
        per = ", periodic" if self.periodic else ""
        a, b = self.domain
        return (
            f"BSplineCurve({kind}, degree={self.degree}, poles={self.n}, dim={self.dim}, "
            f"domain=[{a:g}, {b:g}]{per})"
        )

    # -- evaluation ----------------------------------------------------------------------------
    def _evaluator(self) -> CurveEvaluator:
        """The cached evaluator (built on the first evaluation).

        It works on the knot vector as it is, periodic or unclamped: clamping first would
        shorten the supports near the ends and cost digits in high derivatives. Only a curve
        whose last span is empty (``t_{n-1} = t_n``) is clamped, as scipy would evaluate that
        empty span at the right end."""
        ev = self._fast
        if ev is None:
            c = self.clamped() if self.knots[self.n - 1] == self.knots[self.n] else self
            src = c.poles if c.weights is None else c.homogeneous
            ev = self._fast = CurveEvaluator(c.knots, c.degree, src, c.weights is not None)
        return ev

    def derivatives(self, t: Any, n: int = 1) -> np.ndarray:
        """Points and derivatives up to order ``n``: array ``(n + 1, len(t), dim)``.

        Raises:
            ParameterError: ``t`` outside the domain (periodic curves wrap instead).
        """
        n = _check_order(n, "derivative order")
        tt = _domain_params(t, self.knots, self.degree, self.n, self.periodic, "parameter")
        return self._evaluator().derivatives(tt, n)

    def evaluate(self, t: Any, derivative: int = 0) -> np.ndarray:
        """Points (``derivative=0``) or the given derivative at ``t``: array ``(len(t), dim)``.

        Quick for one parameter (a cached compiled evaluator, no re-validation of the curve) and
        for millions; the numbers do not depend on how many parameters are passed.

        Raises:
            ParameterError: ``t`` outside the domain (periodic curves wrap instead).
        """
        if derivative:
            derivative = _check_order(derivative, "derivative order")
        tt = _domain_params(t, self.knots, self.degree, self.n, self.periodic, "parameter")
        ev = self._fast if self._fast is not None else self._evaluator()
        if not derivative:
            return ev.points(tt)
        return ev.derivatives(tt, derivative, only_last=True)[-1]

    def reference_derivatives(self, t: np.ndarray, n: int) -> np.ndarray:
        """Points and derivatives up to ``n`` through the basis functions (Piegl & Tiller A2.3),
        the reference the fast evaluator is tested against. ``t`` must lie in the domain."""
        p = self.degree
        tt = np.asarray(t, dtype=float).reshape(-1)
        span = find_span(self.knots, p, self.n, tt)
        D = basis_derivatives(self.knots, p, span, tt, n)  # (n+1, m, p+1)
        idx = span[:, None] - p + np.arange(p + 1)
        if self.weights is None:
            return np.einsum("kmi,mid->kmd", D, self.poles[idx])
        A = np.einsum("kmi,mid->kmd", D, self.homogeneous[idx])
        return _rational_derivs(A)

    __call__ = evaluate

    # -- exact algebra -------------------------------------------------------------------------
    def _with(
        self, knots: np.ndarray, Pw: np.ndarray, degree: int | None = None, periodic: bool = False,
        trusted: bool = False,
    ) -> BSplineCurve:
        """A curve on this one's rationality and fidelity; ``trusted`` for the results of
        operations that cannot make a valid curve invalid (splitting, clamping, Bézier
        extraction): no second check of the arrays."""
        return BSplineCurve._from_homogeneous(
            self.degree if degree is None else degree,
            knots,
            Pw,
            self.is_rational,
            periodic,
            self.fidelity,
            trusted=trusted,
        )

    def clamped(self) -> BSplineCurve:
        """The same curve with clamped ends (exact). A periodic curve becomes a closed open one."""
        if not self.periodic and self._is_clamped():
            return self
        k, Pw = _clamp(self.knots, self.degree, self.homogeneous)
        return self._with(k, Pw, trusted=True)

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
        limit = tolerance.current().removal * size if tol is None else float(tol)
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
            out.append(self._with(kk, s, trusted=True))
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
                if abs(s.domain[0] - a) > tolerance.current().knot * max(1.0, abs(a)):
                    raise CompatibilityError(
                        f"segment {i} starts at parameter {s.domain[0]!r} but segment {i - 1} ends "
                        f"at {a!r}; reparametrise them to consecutive domains"
                    )
                gap = float(np.linalg.norm(segs[i - 1].poles[-1] - s.poles[0]))
                if gap > tolerance.current().gap:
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
            limit = tolerance.current().removal * size if tol is None else tol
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
        k = _reparam_knots(self.knots, self.degree, self.n, float(a), float(b))  # checks a < b
        w = None if self.weights is None else self.weights.copy()
        return BSplineCurve._trusted(self.degree, k, self.poles.copy(), w, self.periodic,
                                     self.fidelity)

    def reversed(self) -> BSplineCurve:
        """The same point set traversed the other way, on the same domain."""
        a, b = self.domain
        k = (a + b) - self.knots[::-1]
        w = None if self.weights is None else self.weights[::-1].copy()
        return BSplineCurve._trusted(self.degree, k, self.poles[::-1].copy(), w, self.periodic,
                                     self.fidelity)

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
        return (self._with(left_k, Pw[:nl], trusted=True),
                self._with(right_k, Pw[nl - 1 :], trusted=True))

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
            atol = tolerance.current().knot * max(1.0, abs(d0[1]))
            if not np.allclose(c.domain, d0, rtol=0, atol=atol):
                raise CompatibilityError(
                    f"curve {i} has domain {c.domain}, curve 0 has {d0}; pass domain=(a, b)"
                )
    dim = max(c.dim for c in cs)
    p = max(c.degree for c in cs)
    cs = [c.elevate_degree(p - c.degree).with_dim(dim) for c in cs]
    # union of knots with the largest multiplicity, merging values closer than the knot tolerance
    tolk = tolerance.current().knot * max(1.0, abs(cs[0].domain[1]))
    vals, mult = _merged_knots([c.knots for c in cs], tolk)
    out = []
    for c in cs:
        snapped = BSplineCurve(
            c.degree, _snap(c.knots, vals, tolk), c.poles, c.weights, fidelity=c.fidelity
        )
        missing = _missing(snapped.knots, vals, mult)
        out.append(snapped.insert_knots(missing) if missing else snapped)
    return out
