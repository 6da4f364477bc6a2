"""The batched boolean-sum assembly (several quads at once) against the one-at-a-time path."""

from __future__ import annotations

import numpy as np

from cadblend.nurbs import BSplineCurve
from cadblend.nurbs.stacked import evaluate_grids
from cadblend.patches.boolean_sum import (
    bernstein_blend,
    boolean_sum,
    boolean_sums,
    direction,
    directions,
    sum_grid,
    sum_values,
)
from cadblend.patches.spline_space import clamped_knots

_QUINTIC = ((1, 1, 1, 0, 0, 0), (0, 0, 0, 1, 1, 1), (0, 0.2, 0.4, 0, 0, 0),
            (0, 0, 0, -0.4, -0.2, 0), (0, 0, 0.05, 0, 0, 0), (0, 0, 0, 0.05, 0, 0))
Q = [bernstein_blend(f"Q{i}", b) for i, b in enumerate(_QUINTIC)]


def _arc(angle: float, z: float) -> BSplineCurve:
    """A rational quadratic circular arc of ``angle`` (weights differ with the angle)."""
    h = angle / 2
    P = np.array([[1.0, 0, z], [1.0, np.tan(h), z], [np.cos(angle), np.sin(angle), z]])
    return BSplineCurve(2, clamped_knots((), 2), P, np.array([1.0, np.cos(h), 1.0]))


def _set(rng: np.random.Generator, angle: float, interior=(1 / 3, 2 / 3)) -> list[BSplineCurve]:
    k5 = clamped_knots(interior, 5)
    k3 = clamped_knots((0.5,), 3)
    return [_arc(angle, 0.0), BSplineCurve(3, k3, rng.normal(size=(5, 3)))] + [
        BSplineCurve(5, k5, rng.normal(size=(k5.size - 6, 3))) for _ in range(4)]


def _sets() -> list[list[BSplineCurve]]:
    rng = np.random.default_rng(7)
    # three of one structure (different weights), one of other knots, one with two rational
    # curves of one knot vector (their denominators may be shared: alone)
    two = _set(rng, 1.0)
    two[1] = _arc(0.5, 1.0)
    return [_set(rng, 1.2), _set(rng, 0.8), _set(rng, 1.5), _set(rng, 1.0, (0.25, 0.5)), two]


def test_directions_equal_direction_one_by_one():
    sets = _sets()
    for got, curves in zip(directions(sets, Q, "u"), sets, strict=True):
        want = direction(curves, Q, "u")
        assert got.space.key() == want.space.key()
        np.testing.assert_allclose(got.curves, want.curves, rtol=0, atol=1e-13)
        np.testing.assert_allclose(got.blends, want.blends, rtol=0, atol=1e-13)
        np.testing.assert_allclose(got.den, want.den, rtol=0, atol=1e-13)


def test_boolean_sums_and_grids_equal_the_single_surfaces_and_the_formula():
    sets = _sets()
    U, V = directions(sets, Q, "u"), directions(sets, Q, "v")
    rng = np.random.default_rng(3)
    Ms = rng.normal(size=(len(sets), 6, 6, 3))
    surfs = boolean_sums(U, V, Ms)
    s = np.linspace(0.0, 1.0, 9)
    grids = evaluate_grids(surfs, s, s)
    for q, S in enumerate(surfs):
        one = boolean_sum(U[q], V[q], Ms[q])
        np.testing.assert_allclose(S.poles, one.poles, rtol=0, atol=1e-13)
        np.testing.assert_allclose(S.weights, one.weights, rtol=0, atol=1e-13)
        np.testing.assert_allclose(grids[q], S.evaluate_grid(s, s), rtol=0, atol=1e-13)
    # the formula on the grid, separable form against the point form
    bs = np.stack([b(s) for b in Q])
    gu = np.stack([np.stack([c.evaluate(s) for c in sets[q]]) for q in range(len(sets))])
    cv = gu  # the same data in both directions
    ref = sum_grid(bs, cv, bs, gu, Ms)
    iu, iv = np.repeat(np.arange(s.size), s.size), np.tile(np.arange(s.size), s.size)
    for q in range(len(sets)):
        pts = sum_values(bs[:, iu], cv[q][:, iv], bs[:, iv], gu[q][:, iu], Ms[q])
        np.testing.assert_allclose(ref[q].reshape(-1, 3), pts, rtol=0, atol=1e-12)
        # the exact assembly reproduces its formula
        np.testing.assert_allclose(grids[q].reshape(-1, 3), pts, rtol=0, atol=1e-11)
