"""Tensor-product B-spline and NURBS surfaces: :class:`BSplineSurface`,
:func:`make_compatible_surfaces` and the :class:`PatchSet` of several surfaces.

A surface is a plain container (full knot vectors, control net ``(nu, nv, dim)``, optional
weights; Lakså (9.36), §6.6) with scattered and tensor-grid evaluation of points and partial
derivatives and the exact per-direction algebra of :mod:`cadblend.nurbs.algebra`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from .. import tolerance
from ..errors import CompatibilityError, InputError, ParameterError, PoleError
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
    _as_params,
    _check_degree,
    _check_knots,
    _check_order,
    _domain_params,
    _to_domain,
    basis_derivatives,
    basis_functions,
    basis_sparse,
    find_span,
    param_pairs,
)
from .curve import BSplineCurve
from .evaluator import POWER_MAX_DEGREE, SurfaceEvaluator
from .fidelity import Fidelity
from .spline import (
    _check_periodic,
    _check_poles,
    _check_weights,
    _rational_derivs_2d,
    _Spline,
    tensor_derivatives,
)

__all__ = ["BSplineSurface", "PatchSet", "make_compatible_surfaces"]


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
        uu = _domain_params(u, self.knots_u, self.degree_u, self.nu, self.periodic_u, "u parameter")
        vv = _domain_params(v, self.knots_v, self.degree_v, self.nv, self.periodic_v, "v parameter")
        if uu.shape != vv.shape:
            uu, vv = param_pairs(uu, vv)
        return uu, vv

    def _evaluator(self) -> SurfaceEvaluator:
        """The cached power-form tables (built on the first evaluation)."""
        ev = self._fast
        if ev is None:
            src = self.poles if self.weights is None else self.homogeneous
            ev = self._fast = SurfaceEvaluator(
                self.knots_u, self.degree_u, self.knots_v, self.degree_v, src, self.is_rational
            )
        return ev

    def _by_basis(self) -> bool:
        return max(self.degree_u, self.degree_v) > POWER_MAX_DEGREE

    def derivatives(self, u: Any, v: Any, n: int = 1) -> np.ndarray:
        """All partial derivatives ``∂u^k ∂v^l`` with ``k, l <= n``: ``(n+1, n+1, m, dim)``."""
        n = _check_order(n, "derivative order")
        uu, vv = self._params(u, v)
        if self._by_basis():
            return self.reference_derivatives(uu, vv, n, n)
        return self._evaluator().derivatives(uu, vv, n, n)

    def reference_derivatives(
        self, uu: np.ndarray, vv: np.ndarray, ndu: int, ndv: int, total: int | None = None
    ) -> np.ndarray:
        """``∂u^k ∂v^l`` for ``k <= ndu``, ``l <= ndv`` through the basis functions (Piegl &
        Tiller A3.6, A4.4): the reference for the tables, and the path above degree 9. The
        parameters must lie in the domain. With ``total`` only the partials with ``k + l <=
        total`` are formed (e.g. ``2, 2, total=2``: the point, the gradient and the three second
        partials a Newton step or a second fundamental form needs); the others are NaN."""
        pu, pv = self.degree_u, self.degree_v
        uu = np.asarray(uu, dtype=float).reshape(-1)
        vv = np.asarray(vv, dtype=float).reshape(-1)
        su = find_span(self.knots_u, pu, self.nu, uu)
        sv = find_span(self.knots_v, pv, self.nv, vv)
        Nu = basis_derivatives(self.knots_u, pu, su, uu, ndu)  # (ndu+1, m, pu+1)
        Nv = basis_derivatives(self.knots_v, pv, sv, vv, ndv)
        iu = su[:, None] - pu + np.arange(pu + 1)
        iv = sv[:, None] - pv + np.arange(pv + 1)
        src = self.poles if self.weights is None else self.homogeneous
        local = src[iu[:, :, None], iv[:, None, :]]  # (m, pu+1, pv+1, D)
        A = tensor_derivatives(Nu, local, Nv)
        if self.weights is not None:
            return _rational_derivs_2d(A, total)  # forms only the partials asked for
        if total is not None and total < ndu + ndv:  # the polynomial ones cost one product
            A[np.add.outer(np.arange(ndu + 1), np.arange(ndv + 1)) > total] = np.nan
        return A

    def evaluate(self, u: Any, v: Any, du: int = 0, dv: int = 0) -> np.ndarray:
        """Points or the partial derivative ``∂u^du ∂v^dv`` at ``(u[i], v[i])``: ``(m, dim)``.

        Quick for one point and for millions (cached tables, chunked, on two threads); the
        numbers do not depend on how many points are passed."""
        if du or dv:
            du = _check_order(du, "du")
            dv = _check_order(dv, "dv")
        uu, vv = self._params(u, v)
        if self._by_basis():
            return self.reference_derivatives(uu, vv, du, dv)[du, dv]
        if du == dv == 0:
            return self._evaluator().points(uu, vv)
        return self._evaluator().partial(uu, vv, du, dv)

    __call__ = evaluate

    def evaluate_grid(self, u: Any, v: Any, du: int = 0, dv: int = 0) -> np.ndarray:
        """Points or a partial derivative on the tensor grid ``u x v``: ``(len(u), len(v), dim)``.

        Separable (two dense basis matrices and two matrix products), so a grid costs far less
        per point than scattered evaluation: this is the tessellation and preview path.
        """
        return self._grid(u, v, du, dv, False)

    def grid_derivatives(
        self, u: Any, v: Any, du: int = 1, dv: int = 1, total: int | None = None
    ) -> np.ndarray:
        """All partials ``∂u^k ∂v^l`` (``k <= du``, ``l <= dv``) on the tensor grid ``u x v``:
        ``(du+1, dv+1, len(u), len(v), dim)``, from one pair of basis matrices (see
        :meth:`evaluate_grid`). With ``total`` only the partials with ``k + l <= total`` are
        evaluated (e.g. ``total=1``: the point and the two first partials, what an area element
        needs); the others are NaN."""
        return self._grid(u, v, du, dv, True, total)

    def _grid(
        self, u: Any, v: Any, du: int, dv: int, every: bool, total: int | None = None
    ) -> np.ndarray:
        du = _check_order(du, "du")
        dv = _check_order(dv, "dv")
        top = du + dv if total is None else _check_order(total, "total")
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
        # sparse rows of p + 1 values: a dense (m, n) matrix would cost m n per product (and
        # its memory) on a long surface
        Bu = basis_sparse(self.knots_u, self.degree_u, self.nu, uu, du)  # du+1 of (mu, nu)
        same = (  # a square patch's grid: the v basis is the u basis
            du == dv
            and self.degree_u == self.degree_v
            and np.array_equal(uu, vv)
            and np.array_equal(self.knots_u, self.knots_v)
        )
        Bv = Bu if same else basis_sparse(self.knots_v, self.degree_v, self.nv, vv, dv)
        src = self.homogeneous if rational else self.poles
        D = src.shape[2]
        # (Bu @ (Bv @ P)^T): two sparse-dense products per partial, the point grid is never
        # gathered; the v product is shared by every u order
        Pt = np.ascontiguousarray(src.transpose(1, 0, 2)).reshape(self.nv, -1)  # (nv, nu*D)

        def along_v(l: int) -> np.ndarray:
            tmp = (Bv[l] @ Pt).reshape(vv.size, self.nu, D)  # (mv, nu, D)
            return np.ascontiguousarray(tmp.transpose(1, 0, 2)).reshape(self.nu, -1)

        if not rational and not every:
            return (Bu[du] @ along_v(dv)).reshape(uu.size, vv.size, D)
        A = np.full((du + 1, dv + 1, uu.size, vv.size, D), np.nan)
        for l in range(dv + 1):
            if l > top:
                break
            tmp = along_v(l)
            for k in range(min(du, top - l) + 1):
                A[k, l] = (Bu[k] @ tmp).reshape(uu.size, vv.size, D)
        if not rational:
            return A
        S = _rational_derivs_2d(A, top)
        return S if every else S[du, dv]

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
        limit = tolerance.current().removal * self.size() if tol is None else float(tol)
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
        atol = tolerance.current().knot * max(1.0, np.abs(d0).max())
        if not np.allclose(s.domain, d0, rtol=0, atol=atol):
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
        tolk = tolerance.current().knot * max(1.0, np.abs(d0).max())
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
