"""Vectorised truncated-Taylor ("jet") arithmetic used by the B-function evaluators.

A jet of order ``n`` at the points ``t0`` (shape ``(N,)``) is an array ``c`` of shape ``(n+1, N)``
holding the *Taylor coefficients* ``c[k] = f^{(k)}(t0) / k!``. Products are truncated
convolutions, ``exp`` and the logistic function use the usual first-order recurrences, and
:func:`to_derivatives` turns coefficients into derivatives. Everything loops over the jet order
(small), never over points.

Non-finite intermediate values appear where a kernel underflows (``exp(-inf)``) next to a
derivative factor that overflows (``t**-k`` at ``t = 0``). The true derivatives are zero there,
so :func:`exp` and :func:`logistic` clamp them to exactly 0 wherever the value itself is 0.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import expit

__all__ = [
    "to_derivatives",
    "from_derivatives",
    "constant",
    "mul",
    "exp",
    "logistic",
    "power",
    "log",
    "reflect",
    "compose",
]

_FACT = [float(math.factorial(k)) for k in range(171)]


def to_derivatives(c: np.ndarray) -> np.ndarray:
    """Taylor coefficients -> derivatives (multiply row ``k`` by ``k!``)."""
    out = np.array(c, dtype=float, copy=True)
    for k in range(2, out.shape[0]):
        out[k] *= _FACT[k]
    return out


def from_derivatives(d: np.ndarray) -> np.ndarray:
    """Derivatives -> Taylor coefficients (divide row ``k`` by ``k!``)."""
    out = np.array(d, dtype=float, copy=True)
    for k in range(2, out.shape[0]):
        out[k] /= _FACT[k]
    return out


def constant(value: np.ndarray | float, n: int, size: int) -> np.ndarray:
    out = np.zeros((n + 1, size))
    out[0] = value
    return out


def mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Product of two jets (truncated Cauchy product = Leibniz rule)."""
    n = a.shape[0] - 1
    out = np.empty_like(a)
    for k in range(n + 1):
        acc = a[0] * b[k]
        for j in range(1, k + 1):
            acc = acc + a[j] * b[k - j]
        out[k] = acc
    return out


def exp(z: np.ndarray) -> np.ndarray:
    """``exp`` of a jet: ``E' = z' E`` gives ``E_k = (1/k) sum_{j=1..k} j z_j E_{k-j}``.

    Where ``exp(z_0)`` underflows to 0 every coefficient is set to 0 (the true values are
    smaller than the smallest double, and the recurrence would produce ``0 * inf``).
    """
    n = z.shape[0] - 1
    out = np.empty_like(z)
    with np.errstate(all="ignore"):
        out[0] = np.exp(z[0])
        for k in range(1, n + 1):
            acc = z[1] * out[k - 1]
            for j in range(2, k + 1):
                acc = acc + j * z[j] * out[k - j]
            out[k] = acc / k
        dead = out[0] == 0.0
        if dead.any():
            out[:, dead] = 0.0
    return out


def logistic(L: np.ndarray) -> np.ndarray:
    """The logistic function ``y = 1/(1+exp(-L))`` of a jet.

    Uses ``y' = L' y (1-y)`` with ``u = 1-y`` carried separately (``u_0 = expit(-L_0)``), so that
    both tails keep full relative accuracy. Where ``y_0`` is exactly 0 or 1 the derivatives are
    set to exactly 0.
    """
    n = L.shape[0] - 1
    y = np.empty_like(L)
    u = np.empty_like(L)
    w = np.empty_like(L)  # w = y * u
    with np.errstate(all="ignore"):
        y[0] = expit(L[0])
        u[0] = expit(-L[0])
        for k in range(n):
            # w_k from y_0..y_k and u_0..u_k
            acc = y[0] * u[k]
            for j in range(1, k + 1):
                acc = acc + y[j] * u[k - j]
            w[k] = acc
            # y_{k+1} = (1/(k+1)) sum_{j=1..k+1} j L_j w_{k+1-j}
            acc = L[1] * w[k]
            for j in range(2, k + 2):
                acc = acc + j * L[j] * w[k + 1 - j]
            y[k + 1] = acc / (k + 1)
            u[k + 1] = -y[k + 1]
        dead = (y[0] == 0.0) | (u[0] == 0.0)
        if dead.any():
            y[1:, dead] = 0.0
    return y


def _gen_binom(p: float, n: int) -> list[float]:
    """Generalised binomial coefficients ``binom(p, k)``, k = 0..n."""
    out = [1.0]
    for k in range(1, n + 1):
        out.append(out[-1] * (p - (k - 1)) / k)
    return out


def power(x0: np.ndarray, p: float, n: int, sign: float = 1.0) -> np.ndarray:
    """Jet of ``x**p`` where ``x = x0 + sign*(t - t0)`` (``sign = -1`` for ``(1-t)**p``).

    Coefficients ``binom(p, k) x0**(p-k) sign**k``. ``x0`` must be >= 0; at ``x0 = 0`` with
    ``p - k < 0`` the coefficient is ``inf`` (genuinely unbounded); where ``binom(p, k) == 0``
    (integer ``p < k``) it is exactly 0.
    """
    bc = _gen_binom(p, n)
    out = np.empty((n + 1, x0.size))
    with np.errstate(all="ignore"):
        for k in range(n + 1):
            if bc[k] == 0.0:
                out[k] = 0.0
            else:
                out[k] = (bc[k] * sign**k) * x0 ** (p - k)
    return out


def log(x0: np.ndarray, n: int, sign: float = 1.0) -> np.ndarray:
    """Jet of ``ln x``, ``x = x0 + sign*(t - t0)``: coefficients ``(-1)^(k-1) sign^k/(k x0^k)``."""
    out = np.empty((n + 1, x0.size))
    with np.errstate(all="ignore"):
        out[0] = np.log(x0)
        inv = 1.0 / x0
        pw = inv * sign
        for k in range(1, n + 1):
            out[k] = ((-1.0) ** (k - 1) / k) * pw
            pw = pw * (inv * sign)
    return out


def reflect(c: np.ndarray) -> np.ndarray:
    """Jet of ``f(1 - t)`` from the jet of ``f`` at ``1 - t``: coefficient k times ``(-1)^k``."""
    out = np.array(c, copy=True)
    out[1::2] *= -1.0
    return out


def compose(outer_derivs: np.ndarray, inner: np.ndarray) -> np.ndarray:
    """Jet of ``f(g(t))`` from the derivatives ``f^{(j)}(g(t0))`` and the Taylor jet of ``g``.

    ``f(g0 + d) = sum_j f^{(j)}(g0) d^j / j!`` with ``d = g - g0`` (no constant term), truncated.
    """
    n = inner.shape[0] - 1
    d = np.array(inner, copy=True)
    d[0] = 0.0
    out = np.zeros_like(inner)
    out[0] = outer_derivs[0]
    pw = d.copy()  # d^1
    for j in range(1, n + 1):
        coef = outer_derivs[j] / _FACT[j]
        out += coef * pw
        if j < n:
            pw = mul(pw, d)
    return out
