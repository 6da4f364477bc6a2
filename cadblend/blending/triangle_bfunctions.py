"""B-functions in homogeneous barycentric coordinates (Lakså (2022) §13.2, Defs. 13.1–13.3).

A B-function on the triangle is a map ``B: Δ_2 → Δ_2``, ``B(u, v, w) = (B_0, B_1, B_2)``, with
(Def. 13.1, D4 restated because the printed formula is garbled): D1 a homeomorphism of the
simplex; D2 a coordinate 0 stays 0 (edges map to edges); D3 a coordinate 1 stays 1 (vertices are
fixed); D4 monotone — the derivative of ``B_i`` toward vertex ``i`` is ``>= 0`` from every point;
D5 symmetric — ``B(π x) = π B(x)`` for every permutation ``π``. Three kinds:

* :func:`ratio` — Def. 13.2 from a 1-D B-function ``B``: ``B_i = B(u_i) / Σ_j B(u_j)``.
  Partial derivatives in the homogeneous extension (all ``u_j`` independent) are (13.3)–(13.8)
  (:meth:`RatioTriangleBFunction.partials`, re-derived and checked); directional derivatives of
  any order come from the quotient rule on jets (:meth:`TriangleBFunction.derivatives`). The
  Hermite order is that of ``B``. Exact (rational triangles) when ``B`` is polynomial or
  rational; e.g. with ``B_1 = 3t² - 2t³`` at ``(1/2, 1/5, 3/10)``: ``(25/41, 26/205, 54/205)``.
* :func:`beta_triangle` — Def. 13.3, the *mass* B-function with density ``Φ = (uvw)^k``:
  ``B_i(p) = mass(simplex(p, facet u_i = 0)) / mass(Δ_2)``. With ``x = a p + b p_1 + c p_2``
  over the sub-triangle (area ratio ``u``) and the Dirichlet integrals
  ``∫_Δ a^α b^β c^γ ∝ α! β! γ! / (α+β+γ+2)!``, for every ``k >= 0``

      B_0 = u^(k+1) Σ_{i,j=0..k} C(k,i) C(k,j) (k+i+j)! (k-i)! (k-j)! / k!³ · v^i w^j,

  a polynomial of degree ``3k + 1``; ``k = 1`` gives ``(6vw - 2u + 3) u²`` and ``k = 2``
  ``(30vw(3vw - u + 1) + 6u² - 15u + 10) u³`` as printed (checked symbolically). The Hermite
  order is ``k``, the density's power (the text and the Fig. 13.5 caption say power − 1; the
  printed formulas, our symbolic check and the GMlib ``BasisTriangleERBS`` polynomial bases agree
  with ``k``). Golden values at ``(1/2, 1/5, 3/10)``: order 1 ``(0.59, 0.14, 0.27)``, order 2
  ``(0.653, 0.10292, 0.24408)``. On an edge ``u = 0`` it restricts to the 1-D Beta ``B_k`` and
  its derivative toward the opposite vertex, ``D_{p_0 - p} B_1``, vanishes (see
  :mod:`cadblend.blending.triangulated_surfaces` for why this matters).
* :func:`mass_triangle` — Def. 13.3 with any density (e.g. ``exp(-a / (uvw))``), by quadrature:
  values only (an evaluator; faces through it are approximations).

This module never imports OCP.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import numpy as np

from ..bfunctions import BFunction
from ..errors import ExactnessError, InputError
from .bezier_triangles import BezierTriangle
from .triangle_bernstein import (
    _indices,
    _position,
    barycentric,
    jet_quotient,
    tri_product,
    tri_univariate,
)

__all__ = [
    "TriangleBFunction",
    "RatioTriangleBFunction",
    "BetaTriangleBFunction",
    "MassTriangleBFunction",
    "ratio",
    "beta_triangle",
    "mass_triangle",
    "as_triangle_bfunction",
]

_CYCLE = ((0, 1, 2), (1, 2, 0), (2, 0, 1))


def _permute_coefficients(c: np.ndarray, perm: tuple[int, int, int]) -> np.ndarray:
    """Coefficients of ``f(x_perm[0], x_perm[1], x_perm[2])`` (see ``BezierTriangle.permuted``)."""
    d = int(round((math.sqrt(8 * c.shape[0] + 1) - 3) / 2))
    src = _indices(d)[:, list(perm)]
    return c[_position(src[:, 0], src[:, 1], d)]


class TriangleBFunction(abc.ABC):
    """A B-function on the triangle (Lakså Def. 13.1): ``B(u, v, w) = (B_0, B_1, B_2)``.

    Attributes:
        name: readable name.
        order: the Hermite order ``S`` (derivatives ``1..S`` vanish at the vertices and on the
            opposite edges).
        kind: ``"polynomial"``, ``"rational"`` or ``"none"`` (no exact representation).
    """

    name = "B"
    order: float = 0
    kind = "none"

    def evaluate(self, u: Any, v: Any = None, w: Any = None) -> np.ndarray:
        """``(B_0, B_1, B_2)`` at barycentric points: ``(m, 3)``."""
        P = barycentric(u, v, w, where=self.name)
        return self.values(P)

    __call__ = evaluate

    def values(self, P: np.ndarray) -> np.ndarray:
        return np.moveaxis(self.jets(P, 0)[:, 0, 0], 0, -1)

    def derivatives(self, u: Any, n: int = 1, v: Any = None, w: Any = None) -> np.ndarray:
        """``D_d1^i D_d2^j B_k`` for ``i, j <= n``: ``(3, n+1, n+1, m)`` (Lakså (13.9), (13.10))."""
        P = barycentric(u, v, w, where=self.name)
        return self.jets(P, int(n))

    @abc.abstractmethod
    def jets(self, P: np.ndarray, n: int) -> np.ndarray:
        """``D_d1^i D_d2^j B_k`` for ``i, j <= n`` at barycentric points ``P``: ``(3, n+1,
        n+1, m)`` (each B-function kind implements it)."""

    def bernstein(self) -> tuple[np.ndarray, np.ndarray | None]:
        """Exact triangle-Bernstein form: numerators ``(3, N_p)`` and a common denominator
        ``(N_p,)`` (``None`` for a polynomial B-function). Raises :class:`ExactnessError` for
        B-functions without one."""
        raise ExactnessError(f"{self.name} has no exact polynomial or rational form")

    def __repr__(self) -> str:
        return f"<TriangleBFunction {self.name}: order {self.order}, {self.kind}>"


class BetaTriangleBFunction(TriangleBFunction):
    """The mass B-function of Def. 13.3 with density ``(uvw)^k`` (module docstring): a polynomial
    of degree ``3k + 1`` with exact (``Fraction``) triangle-Bernstein coefficients."""

    kind = "polynomial"

    def __init__(self, k: int) -> None:
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
            raise InputError(f"beta_triangle: the order k must be an integer >= 0, got {k!r}")
        self.k = int(k)
        self.order = self.k
        self.name = f"beta_triangle({self.k})"
        self.degree = 3 * self.k + 1
        self.coefficients_exact = _beta_triangle_coefficients(self.k)
        c0 = np.array([float(x) for x in self.coefficients_exact])
        self._coeffs = np.stack([_permute_coefficients(c0, p) for p in _CYCLE])
        self._tris = [BezierTriangle(self.degree, c[:, None]) for c in self._coeffs]

    def jets(self, P: np.ndarray, n: int) -> np.ndarray:
        return np.stack([T.jets(P, n)[..., 0] for T in self._tris])

    def bernstein(self) -> tuple[np.ndarray, None]:
        return self._coeffs.copy(), None

    def power_form(self) -> dict[tuple[int, int], Fraction]:
        """``B_0 = u^(k+1) Σ q_ij v^i w^j``: the exact coefficients ``q_ij`` (module docstring)."""
        return _beta_power_form(self.k)


def _beta_power_form(k: int) -> dict[tuple[int, int], Fraction]:
    f = math.factorial
    return {(i, j): Fraction(math.comb(k, i) * math.comb(k, j) * f(k + i + j) * f(k - i)
                             * f(k - j), f(k) ** 3)
            for i in range(k + 1) for j in range(k + 1)}


def _beta_triangle_coefficients(k: int) -> tuple[Fraction, ...]:
    """Exact triangle-Bernstein coefficients of ``B_0`` of degree ``N = 3k + 1``.

    A monomial ``x^α`` (``|α| = m``) times ``(u+v+w)^(N-m)`` has the coefficient
    ``(N-m)! λ! / ((λ-α)! N!)`` on ``b_N,λ`` (``λ >= α``).
    """
    N = 3 * k + 1
    f = math.factorial
    terms = _beta_power_form(k)
    out = []
    for lam in _indices(N):
        acc = Fraction(0)
        for (i, j), q in terms.items():
            a = (k + 1, i, j)
            if all(lam[t] >= a[t] for t in range(3)):
                m = sum(a)
                num = f(N - m) * f(int(lam[0])) * f(int(lam[1])) * f(int(lam[2]))
                den = f(int(lam[0]) - a[0]) * f(int(lam[1]) - a[1]) * f(int(lam[2]) - a[2]) * f(N)
                acc += q * Fraction(num, den)
        out.append(acc)
    return tuple(out)


class RatioTriangleBFunction(TriangleBFunction):
    """Def. 13.2: ``B_i = B(u_i) / Σ_j B(u_j)`` from a 1-D B-function ``B``."""

    def __init__(self, bfunction: BFunction) -> None:
        if not isinstance(bfunction, BFunction):
            raise InputError(f"ratio: needs a cadblend BFunction, got {type(bfunction).__name__}")
        self.bfunction = bfunction
        self.name = f"ratio({bfunction.name})"
        self.order = bfunction.order
        rep = bfunction.representation
        self.kind = "rational" if rep.exact else "none"
        self.reason = rep.reason

    def _g_jets(self, P: np.ndarray, n: int) -> np.ndarray:
        """Jets of ``g_j = B(x_j)``: ``D_d1^a D_d2^b g_j = B^(a+b)(x_j) d1_j^a d2_j^b``;
        ``(3, n+1, n+1, m)``."""
        d1 = np.array([-1.0, 1.0, 0.0])
        d2 = np.array([-1.0, 0.0, 1.0])
        Bj = np.stack([self.bfunction.eval(P[:, j], 2 * n) for j in range(3)])  # (3, 2n+1, m)
        out = np.empty((3, n + 1, n + 1, P.shape[0]))
        for j in range(3):
            for a in range(n + 1):
                for b in range(n + 1):
                    out[j, a, b] = Bj[j, a + b] * d1[j] ** a * d2[j] ** b
        return out

    def jets(self, P: np.ndarray, n: int) -> np.ndarray:
        g = self._g_jets(P, n)
        den = g.sum(axis=0)
        return np.stack([jet_quotient(g[i][..., None], den)[..., 0] for i in range(3)])

    def partials(self, u: Any, v: Any = None, w: Any = None, order: int = 1) -> np.ndarray:
        """Partial derivatives in the homogeneous extension (Lakså (13.3)–(13.8)).

        ``order=1``: ``D[i, j] = D_{u_j} B_i`` (13.3), (13.4): ``(3, 3, m)``.
        ``order=2``: ``D[i, h, j] = D_{u_h} D_{u_j} B_i`` (13.5)–(13.8): ``(3, 3, 3, m)``.
        """
        P = barycentric(u, v, w, where=self.name)
        Bv = np.stack([self.bfunction.eval(P[:, j], 2) for j in range(3)])  # (3, 3, m)
        B0, B1, B2 = Bv[:, 0], Bv[:, 1], Bv[:, 2]
        S = B0.sum(axis=0)
        if order == 1:
            D = np.empty((3, 3, P.shape[0]))
            for i in range(3):
                for j in range(3):
                    D[i, j] = (B1[i] * (S - B0[i]) / S**2 if i == j   # (13.3)
                               else -B1[j] * B0[i] / S**2)             # (13.4)
            return D
        if order != 2:
            raise InputError(f"partials: order must be 1 or 2, got {order!r}")
        D = np.empty((3, 3, 3, P.shape[0]))
        for i in range(3):
            for h in range(3):
                for j in range(3):
                    if h == j == i:  # (13.5)
                        D[i, h, j] = (B2[i] - 2 * B1[i] ** 2 / S) * (S - B0[i]) / S**2
                    elif h == j:  # (13.6)
                        D[i, h, j] = -(B2[j] - 2 * B1[j] ** 2 / S) * B0[i] / S**2
                    elif i in (h, j):  # (13.7)
                        D[i, h, j] = B1[h] * B1[j] * (2 * B0[i] - S) / S**3
                    else:  # (13.8)
                        D[i, h, j] = 2 * B1[h] * B1[j] * B0[i] / S**3
        return D

    def bernstein(self) -> tuple[np.ndarray, np.ndarray]:
        rep = self.bfunction.representation
        if not rep.exact:
            raise ExactnessError(f"{self.name} has no exact form: {rep.reason}")
        N = np.array([float(x) for x in rep.numerator_exact])
        if rep.kind == "polynomial":
            g = [tri_univariate(N, j) for j in range(3)]
            return np.stack(g), g[0] + g[1] + g[2]
        D = np.array([float(x) for x in rep.denominator_exact])
        n = [tri_univariate(N, j) for j in range(3)]
        d = [tri_univariate(D, j) for j in range(3)]
        # B_i = N_i Π_{j≠i} D_j / Σ_l N_l Π_{j≠l} D_j
        nums = np.stack([tri_product(tri_product(n[i], d[(i + 1) % 3]), d[(i + 2) % 3])
                         for i in range(3)])
        return nums, nums.sum(axis=0)


class MassTriangleBFunction(TriangleBFunction):
    """Def. 13.3 with a density ``Φ(u, v, w)`` by Gauss quadrature (values only).

    ``B_0(p) = u ∫_Δ Φ(a u, a v + b, a w + c) dA / ∫_Δ Φ dA`` over the standard simplex
    ``(a, b, c)`` (the sub-triangle ``(p, p_1, p_2)`` has area ratio ``u``), and cyclically.
    """

    kind = "none"

    def __init__(self, density: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
                 order: float = 0, points: int = 24, name: str = "mass") -> None:
        if not callable(density):
            raise InputError("mass_triangle: density must be a callable Φ(u, v, w)")
        self.density = density
        self.order = order
        self.name = name
        x, wx = np.polynomial.legendre.leggauss(int(points))
        x, wx = 0.5 * (x + 1), 0.5 * wx
        # collapsed (Duffy) rule on the simplex: a = x, (b, c) = (1-x)(y, 1-y)
        A, Y = np.meshgrid(x, x, indexing="ij")
        WA = np.outer(wx, wx) * (1 - A)
        self._a, self._b = A.ravel(), ((1 - A) * Y).ravel()
        self._c = 1 - self._a - self._b
        self._w = WA.ravel()
        self._total = float(np.sum(self._w * density(self._a, self._b, self._c)))
        if not self._total > 0:
            raise InputError(f"mass_triangle: the density integrates to {self._total:.3g}, "
                             "need a positive total mass")

    def values(self, P: np.ndarray) -> np.ndarray:
        out = np.empty(P.shape)
        a, b, c, wq = self._a, self._b, self._c, self._w
        for i in range(3):
            x = P[:, [i, (i + 1) % 3, (i + 2) % 3]]
            X0 = a[None, :] * x[:, :1]
            X1 = a[None, :] * x[:, 1:2] + b[None, :]
            X2 = a[None, :] * x[:, 2:3] + c[None, :]
            # Φ is evaluated in the original coordinate order
            args = [None, None, None]
            args[i], args[(i + 1) % 3], args[(i + 2) % 3] = X0, X1, X2
            out[:, i] = x[:, 0] * (self.density(*args) @ wq) / self._total
        return out

    def jets(self, P: np.ndarray, n: int) -> np.ndarray:
        if n > 0:
            raise ExactnessError(f"{self.name}: the quadrature mass B-function gives values only "
                                 "(no derivatives)")
        return np.moveaxis(self.values(P), -1, 0)[:, None, None, :]


def ratio(bfunction: BFunction) -> RatioTriangleBFunction:
    """Lakså Def. 13.2: the triangle B-function ``B(u_i) / Σ_j B(u_j)`` of a 1-D B-function."""
    return RatioTriangleBFunction(bfunction)


def beta_triangle(k: int = 1) -> BetaTriangleBFunction:
    """Lakså Def. 13.3 with density ``(uvw)^k``: the polynomial Beta B-function of order ``k``."""
    return BetaTriangleBFunction(k)


def mass_triangle(density: Callable, order: float = 0, points: int = 24,
                  name: str = "mass") -> MassTriangleBFunction:
    """Lakså Def. 13.3 for any density ``Φ(u, v, w)`` (e.g. ``exp(-a / (u v w))``) by quadrature."""
    return MassTriangleBFunction(density, order, points, name)


def as_triangle_bfunction(bf: Any) -> TriangleBFunction:
    """A :class:`TriangleBFunction` from one, from a 1-D ``BFunction`` (Def. 13.2), or from an
    integer ``k`` (the Beta triangle of order ``k``); ``None`` gives ``beta_triangle(1)``."""
    if bf is None:
        return beta_triangle(1)
    if isinstance(bf, TriangleBFunction):
        return bf
    if isinstance(bf, BFunction):
        return ratio(bf)
    if isinstance(bf, (int, np.integer)) and not isinstance(bf, bool):
        return beta_triangle(int(bf))
    raise InputError(f"expected a triangle B-function, a 1-D BFunction or an order k, got "
                     f"{type(bf).__name__}")
