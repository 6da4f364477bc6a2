"""Our evaluation and derivatives equal OCCT's D0…DN on the converted geometry (1e-12 relative),
on random splines: rational and not, clamped and periodic (Hypothesis)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings

import cadblend as cb
from tests.strategies import curves, surfaces

pytestmark = pytest.mark.occ
FAST = settings(max_examples=40, deadline=None)


def _xyz(p):
    return np.array([p.X(), p.Y(), p.Z()])


@FAST
@given(curves(max_degree=7))
def test_curve_derivatives_equal_occt(c):
    g = cb.occ.to_geom(c)
    a, b = c.domain
    t = np.linspace(a, b, 41)
    n = min(c.degree, 4)
    ours = c.derivatives(t, n)
    for i, x in enumerate(t):
        for k in range(n + 1):
            ref = _xyz(g.Value(float(x))) if k == 0 else _xyz(g.DN(float(x), k))
            scale = max(1.0, np.abs(ref).max(), np.abs(ours[k]).max())
            assert np.abs(ours[k, i] - ref).max() <= 1e-12 * scale, (k, x)
    # evaluate() (the power-basis fast path for points) agrees too
    pts = np.array([_xyz(g.Value(float(x))) for x in t])
    assert np.abs(c.evaluate(t) - pts).max() <= 1e-12 * max(1.0, np.abs(pts).max())


@FAST
@given(surfaces(max_degree=5))
def test_surface_derivatives_equal_occt(s):
    g = cb.occ.to_geom(s)
    rng = np.random.default_rng(0)
    (a, b), (c, d) = s.domain
    u, v = rng.uniform(a, b, 25), rng.uniform(c, d, 25)
    n = 2
    D = s.derivatives(u, v, n)
    pts = s.evaluate(u, v)
    for i in range(u.size):
        ref0 = _xyz(g.Value(float(u[i]), float(v[i])))
        assert np.abs(pts[i] - ref0).max() <= 1e-12 * max(1.0, np.abs(ref0).max())
        for k in range(n + 1):
            for l in range(n + 1):
                if k + l == 0:
                    ref = ref0
                else:
                    ref = _xyz(g.DN(float(u[i]), float(v[i]), k, l))
                scale = max(1.0, np.abs(D[k, l]).max())
                assert np.abs(D[k, l, i] - ref).max() <= 1e-12 * scale, (k, l)
                assert (
                    np.abs(s.evaluate(u[i : i + 1], v[i : i + 1], k, l)[0] - ref).max()
                    <= 1e-12 * scale
                )


def test_unclamped_end_with_full_multiplicity_goes_to_occ_clamped():
    """[0^4, 0.5^4, 1]: a valid cubic on [0, 0.5] for us; OCC would call 0.5 an interior knot of
    multiplicity 4, so the adapter clamps first (exact) and the curve is unchanged."""
    P = np.random.default_rng(1).normal(size=(5, 3))
    c = cb.BSplineCurve(3, [0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5, 1], P)
    g = cb.occ.to_geom(c)
    assert (g.FirstParameter(), g.LastParameter()) == (0.0, 0.5)
    t = np.linspace(0, 0.5, 21)
    occ_pts = np.array([_xyz(g.Value(float(x))) for x in t])
    assert np.abs(occ_pts - c(t)).max() < 1e-14
