"""Hypothesis strategies and seeded generators for random B-splines (shared by the tests)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

import cadblend as cb


def random_knots(
    rng: np.random.Generator,
    degree: int,
    n: int,
    *,
    max_mult: int | None = None,
    clamped: bool = True,
    domain=(0.0, 1.0),
) -> np.ndarray:
    """A clamped (or unclamped) knot vector for ``n`` poles with random interior knots that may
    repeat up to ``max_mult`` (default: degree)."""
    max_mult = degree if max_mult is None else max_mult
    n_inner = n - degree - 1
    inner: list[float] = []
    while len(inner) < n_inner:
        v = float(rng.uniform(0.05, 0.95))
        inner += [v] * min(int(rng.integers(1, max_mult + 1)), n_inner - len(inner))
    inner_a = np.sort(np.array(inner))
    a, b = domain
    inner_a = a + (b - a) * inner_a
    if clamped:
        return np.concatenate(([a] * (degree + 1), inner_a, [b] * (degree + 1)))
    h = (b - a) / (n_inner + 1)
    return np.concatenate(
        (a - h * np.arange(degree + 1, 0, -1) + h, inner_a, b + h * np.arange(degree + 1))
    )


def random_curve(
    rng: np.random.Generator,
    degree: int,
    n: int,
    *,
    rational=False,
    dim=3,
    periodic=False,
    max_mult=None,
    domain=(0.0, 1.0),
) -> cb.BSplineCurve:
    if periodic:
        # uniform-ish periodic knots: n poles of which degree wrapped; period = domain length
        m = n - degree
        a, b = domain
        inner = np.sort(rng.uniform(a, b, m - 1))
        base = np.concatenate(([a], inner))  # m knots in [a, b)
        T = b - a
        idx = np.arange(-degree, m + degree + 1)
        knots = base[idx % m] + T * np.floor_divide(idx, m)
        P = rng.normal(size=(m, dim))
        P = np.concatenate((P, P[:degree]))
        w = None
        if rational:
            w = rng.uniform(0.3, 3.0, m)
            w = np.concatenate((w, w[:degree]))
        return cb.BSplineCurve(degree, knots, P, w, periodic=True)
    knots = random_knots(rng, degree, n, max_mult=max_mult, domain=domain)
    P = rng.normal(size=(n, dim))
    w = rng.uniform(0.3, 3.0, n) if rational else None
    return cb.BSplineCurve(degree, knots, P, w)


def random_surface(
    rng, du, dv, nu, nv, *, rational=False, periodic_u=False, periodic_v=False, dim=3
) -> cb.BSplineSurface:
    def kn(p, n, per):
        if not per:
            return random_knots(rng, p, n), n
        m = n - p
        base = np.concatenate(([0.0], np.sort(rng.uniform(0, 1, m - 1))))
        idx = np.arange(-p, m + p + 1)
        return base[idx % m] + np.floor_divide(idx, m), m

    ku, mu = kn(du, nu, periodic_u)
    kv, mv = kn(dv, nv, periodic_v)
    P = rng.normal(size=(mu, mv, dim))
    W = rng.uniform(0.3, 3.0, (mu, mv)) if rational else None
    if periodic_u:
        P = np.concatenate((P, P[:du]), axis=0)
        W = None if W is None else np.concatenate((W, W[:du]), axis=0)
    if periodic_v:
        P = np.concatenate((P, P[:, :dv]), axis=1)
        W = None if W is None else np.concatenate((W, W[:, :dv]), axis=1)
    return cb.BSplineSurface(du, dv, ku, kv, P, W, periodic_u, periodic_v)


@st.composite
def curves(draw, rational=None, periodic=None, max_degree=6):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    degree = draw(st.integers(1, max_degree))
    per = draw(st.booleans()) if periodic is None else periodic
    n = draw(st.integers(max(degree + 1, 2 * degree + 1 if per else 0), degree + 12))
    rat = draw(st.booleans()) if rational is None else rational
    return random_curve(rng, degree, n, rational=rat, periodic=per)


@st.composite
def surfaces(draw, rational=None, periodic=None, max_degree=5):
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    du = draw(st.integers(1, max_degree))
    dv = draw(st.integers(1, max_degree))
    pu = draw(st.booleans()) if periodic is None else periodic
    pv = draw(st.booleans()) if periodic is None else False
    nu = draw(st.integers(2 * du + 1 if pu else du + 1, du + 8))
    nv = draw(st.integers(2 * dv + 1 if pv else dv + 1, dv + 8))
    rat = draw(st.booleans()) if rational is None else rational
    return random_surface(rng, du, dv, nu, nv, rational=rat, periodic_u=pu, periodic_v=pv)
