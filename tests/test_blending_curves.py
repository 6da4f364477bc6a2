"""Tests of cadblend.blending: blending-spline curves (Lakså §7.2.2, §8.1–§8.3) and their exact or
approximate B-spline/NURBS form.

Golden values and identities follow Lakså §6.2, §7 and §8 (the book's misprints corrected).
"Exact" means: the converted curve reproduces the blending evaluator to <= 1e-12 x size on 10^4
samples, with the knot multiplicities ``degree - S`` and exactly the continuity the theory gives
(the derivative of order S + 1 jumps, measured).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import cadblend as cb
from cadblend.bfunctions import beta, erb, erb_z, fabius, rb, rmu, trig
from cadblend.blending import (
    BezierLocal,
    BFunctionSpline,
    BlendingCurve,
    FunctionLocal,
    SplineLocal,
    one_sided_derivatives,
)
from cadblend.blending import _convert as cv
from cadblend.blending.curve_examples import (
    CARDIOID_DOMAIN,
    CIRCLE_DOMAIN,
    ROSE_DOMAIN,
    cardioid,
    circle,
    rose,
)
from cadblend.errors import ExactnessError, InputError, KnotVectorError, ParameterError

HYP = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
REF_KNOTS = [0, 0, 1, 2.5, 3, 4.5, 4.5]  # a reference example (open, n = 5)
CLOSED_KNOTS = [-1.0, 0.0, 1.0, 2.2, 3.0, 4.0, 5.0]  # t_6 - t_5 = t_1 - t_0


def random_beziers(rng, n, d, dim=3):
    return [BezierLocal(rng.normal(size=(d + 1, dim))) for _ in range(n)]


def knot_mults(curve):
    vals, counts = np.unique(curve.knots, return_counts=True)
    return vals, counts


def samples(c, m=10_000):
    a, b = c.domain
    return np.linspace(a, b, m, endpoint=not c.closed)


def assert_exact(blend, spline):
    t = samples(blend)
    ref = blend.evaluate(t)
    size = cb.tolerance.model_size(ref)
    dev = np.max(np.linalg.norm(spline.evaluate(t) - ref, axis=1))
    assert dev <= 1e-12 * size, (dev, size)
    assert spline.fidelity.exact
    assert spline.fidelity.max_deviation <= 1e-12 * size
    return size


def jump_orders(c, x, top, hmin, size):
    """Orders 0..top at which the one-sided derivatives of ``c`` (a blending curve or a
    B-spline) at ``x`` differ (relative test)."""
    if isinstance(c, cb.BSplineCurve):
        left = one_sided_derivatives(c, x, top, "left")
        right = one_sided_derivatives(c, x, top, "right")
    else:
        left, right = c.one_sided(x, top, "left"), c.one_sided(x, top, "right")
    out = []
    for j in range(top + 1):
        scale = max(np.linalg.norm(left[j]), np.linalg.norm(right[j]), size / hmin**j)
        out.append(bool(np.linalg.norm(left[j] - right[j]) > 1e-8 * scale))
    return out


# =============================================================================================
# §7.2.2: joining two Bézier curves
# =============================================================================================

C1 = [(1, 1), (2, 2), (3.6, 1), (3.9, 2)]
C3 = [(4, 1.5), (4, 3), (5, 4), (6, 3)]


def test_join_reference_values_and_exact_degree_6():
    f = BlendingCurve.join(C1, C3, 0.6, beta(1, 1))
    t = [0.3, 0.6, 0.8, 1.0, 1.3, 1.6]
    ref = [(2.0107, 1.468), (3.0376, 1.504), (3.8456, 1.968), (4.416, 2.964), (5.127, 3.4005),
           (6, 3)]
    np.testing.assert_allclose(f.evaluate(t), ref, atol=1e-12)
    np.testing.assert_allclose(f.evaluate([0.6, 1.0], 1), [(3.108, 0.12), (1.92, 2.58)], atol=1e-12)
    s = f.to_bspline()
    assert s.degree == 6 and not s.is_rational
    vals, counts = knot_mults(s)
    np.testing.assert_allclose(vals, [0, 0.6, 1, 1.6])
    assert counts.tolist() == [7, 5, 5, 7]
    size = assert_exact(f, s)
    for x in (0.6, 1.0):  # C1, not C2
        assert jump_orders(s, x, 2, 0.4, size) == [False, False, True]
        assert jump_orders(f, x, 2, 0.4, size) == [False, False, True]
    assert s.fidelity.continuity == {"t=0.6": (1, 1), "t=1": (1, 1)}


# =============================================================================================
# §7.3 reference example: degree d + 2S + 1, multiplicity d + S + 1, exactly C^S
# =============================================================================================


@pytest.mark.parametrize("d,S", [(1, 1), (2, 1), (2, 2), (3, 1), (3, 3)])
def test_reference_example_exact_degree_multiplicity_continuity(d, S):
    rng = np.random.default_rng(10 * d + S)
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, d), beta(S, S))
    s = c.to_bspline()
    D = d + 2 * S + 1
    assert s.degree == D
    vals, counts = knot_mults(s)
    np.testing.assert_allclose(vals, [0, 1, 2.5, 3, 4.5])
    assert counts.tolist() == [D + 1] + [d + S + 1] * 3 + [D + 1]
    size = assert_exact(c, s)
    for x in (1.0, 2.5, 3.0):
        expect = [False] * (S + 1) + [True]
        assert jump_orders(c, x, S + 1, 0.5, size) == expect  # the evaluator itself
        assert jump_orders(s, x, S + 1, 0.5, size) == expect  # and the exported B-spline
        assert s.fidelity.continuity[f"t={x:.12g}"] == (S, S)


@pytest.mark.parametrize("d,S", [(1, 1), (2, 2), (3, 3)])
def test_hermite_interpolation_property_8_8(d, S):
    """c^(j)(t_i) = c_{i-1}^(j)(t_i) for j <= S, and generically not for S + 1."""
    rng = np.random.default_rng(d + 7 * S)
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, d), beta(S, S))
    for i in range(1, 5):
        ti = c.knots[i]
        local = c.local_jets(i - 1, [ti], S + 1)[:, 0]
        here = c.derivatives([ti], S + 1)[:, 0]
        scale = np.abs(local).max(axis=1) + 1
        err = np.linalg.norm(here - local, axis=1) / scale
        assert np.all(err[: S + 1] < 1e-12)
        if i not in (1,):  # at t_1 = t_0 the first curve is alone (open end)
            assert err[S + 1] > 1e-6


@pytest.mark.parametrize("a,b", [(1, 2), (2, 1), (0, 2), (3, 1)])
def test_nonsymmetric_beta_multiplicity_D_minus_min(a, b):
    rng = np.random.default_rng(a * 5 + b)
    d = 2
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, d, 2), beta(a, b))
    s = c.to_bspline()
    D = d + a + b + 1
    assert s.degree == D
    _, counts = knot_mults(s)
    assert counts[1:-1].tolist() == [D - min(a, b)] * 3
    size = assert_exact(c, s)
    S = min(a, b)
    assert jump_orders(s, 2.5, S + 1, 0.5, size) == [False] * (S + 1) + [True]


@given(st.integers(1, 3), st.integers(1, 3), st.integers(0, 10**6))
@HYP
def test_exact_conversion_property_random_knots(d, S, seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    inner = np.sort(rng.uniform(0, 10, n))
    if np.min(np.diff(inner)) < 0.05:
        inner = np.linspace(0, 10, n)
    knots = np.concatenate(([inner[0]], inner, [inner[-1]]))
    c = BlendingCurve(knots, random_beziers(rng, n, d), beta(S, S))
    s = c.to_bspline()
    assert s.degree == d + 2 * S + 1
    assert_exact(c, s)


# =============================================================================================
# closed knot vectors
# =============================================================================================


@pytest.mark.parametrize("d,S", [(1, 1), (2, 2), (3, 1)])
def test_closed_periodic_exact_every_knot_multiplicity(d, S):
    rng = np.random.default_rng(3 + d + S)
    c = BlendingCurve(CLOSED_KNOTS, random_beziers(rng, 5, d), beta(S, S), closed=True)
    assert c.domain == (0.0, 5.0) and c.period == 5.0
    s = c.to_bspline()
    assert s.periodic
    p = s.degree
    assert p == d + 2 * S + 1
    window = s.knots[p : s.n + 1]
    vals, counts = np.unique(window, return_counts=True)
    np.testing.assert_allclose(vals, [0, 1, 2.2, 3, 4, 5])
    assert counts[1:-1].tolist() == [d + S + 1] * 4  # every knot d + S + 1 (seam included)
    assert counts[0] + counts[-1] - 1 == d + S + 1
    size = assert_exact(c, s)
    # closed: c(t_1) = c(t_{n+1}^-) with S derivatives; the seam is C^S, not C^{S+1}
    assert jump_orders(c, 0.0, S + 1, 1.0, size) == [False] * (S + 1) + [True]
    np.testing.assert_allclose(c.evaluate([7.5]), c.evaluate([2.5]), atol=1e-13)  # wraps


def test_closed_single_local_curve_falls_back_to_clamped():
    """n = 1 (the book's one-point circle): too few distinct poles for a periodic spline of
    that degree, so the exact curve is clamped but still closed."""
    c = BlendingCurve.copy(circle, 1, degree=2, bfunction=beta(2, 2), closed=True,
                           domain=CIRCLE_DOMAIN)
    s = c.to_bspline()
    assert not s.periodic and s.is_closed(1e-12)
    assert_exact(c, s)


# =============================================================================================
# rational: RB / Rμ B-functions, NURBS local curves
# =============================================================================================


@pytest.mark.parametrize("bf", [rb(1, 1), rb(2, 2), rmu(2, 1, 0.3), rb(0, 0)],
                         ids=lambda b: b.name)
@pytest.mark.parametrize("closed", [False, True])
def test_rational_bfunction_exact_nurbs(bf, closed):
    rng = np.random.default_rng(5)
    knots = CLOSED_KNOTS if closed else REF_KNOTS
    c = BlendingCurve(knots, random_beziers(rng, 5, 2, 2), bf, closed=closed)
    s = c.to_bspline()
    S = min(bf.orders)
    if S:  # rb(0, 0) = t / (t + 1 - t) = t: equal weights, stored as a plain B-spline
        assert s.is_rational and np.all(s.weights > 0)
    size = assert_exact(c, s)
    # the rational curve is C^S at the knots although the homogeneous form is only C0 there
    expect = [False] * (S + 1) + [True]
    assert jump_orders(s, 2.2 if closed else 2.5, S + 1, 0.5, size) == expect


def test_rb_zero_weight_is_elevated():
    """RB B_1 = t^2 / (t^2 + (1-t)^2): denominator Bernstein coefficients (1, 0, 1); the NURBS
    is elevated once so that every weight is positive."""
    rng = np.random.default_rng(2)
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, 1, 2), rb(1, 1))
    s = c.to_bspline()
    assert s.degree == 1 + 3  # d + deg(B) after one elevation (2 -> 3)
    assert np.all(s.weights > 0)
    assert_exact(c, s)


def test_rational_local_curves_exact_nurbs():
    rng = np.random.default_rng(4)
    locs = [BezierLocal(rng.normal(size=(3, 2)), rng.uniform(0.5, 2, 3)) for _ in range(5)]
    c = BlendingCurve(REF_KNOTS, locs, beta(1, 1))
    s = c.to_bspline()
    assert s.is_rational and s.degree == 2 * 2 + 3  # 2q + 2S + 1
    assert_exact(c, s)


def nurbs_circle():
    w = math.sqrt(0.5)
    P = [(1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (1, 0)]
    return cb.BSplineCurve(2, [0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 4], P, [1, w, 1, w, 1, w, 1, w, 1])


def test_subcurves_of_nurbs_exact_and_closed():
    circ = nurbs_circle()
    c = BlendingCurve.subcurves(circ, n=4, bfunction=beta(1, 1))
    assert c.closed
    t = np.linspace(0, 4, 401)
    np.testing.assert_allclose(c.evaluate(t), circ.evaluate(t), atol=1e-14)  # identity frames
    e = c.transform_local([1, 3], 0.6 * np.eye(2))
    s = e.to_bspline()
    assert s.is_rational and s.degree == 2 + 3
    assert_exact(e, s)
    assert np.linalg.norm(e.evaluate([0.0]) - e.evaluate([4.0])) < 1e-14


# =============================================================================================
# sub-curve construction (§8.3) with a B-spline φ
# =============================================================================================


def cubic_phi():
    rng = np.random.default_rng(11)
    return cb.BSplineCurve(3, [0, 0, 0, 0, 0.35, 0.7, 1, 1, 1, 1], rng.normal(size=(6, 3)))


def test_subcurves_identity_common_matrix_and_interpolation():
    phi = cubic_phi()
    c = BlendingCurve.subcurves(phi, n=5, bfunction=beta(2, 2))
    t = np.linspace(0, 1, 501)
    np.testing.assert_allclose(c.evaluate(t), phi.evaluate(t), atol=1e-14)
    M = np.array([[0.0, -1.2, 0.1], [1.1, 0.0, 0.0], [0.0, 0.2, 0.9]])
    v = np.array([0.5, -2.0, 1.0])
    np.testing.assert_allclose(c.transformed(M, v).evaluate(t), phi.evaluate(t) @ M.T + v,
                               atol=1e-13)
    rng = np.random.default_rng(1)
    e = c
    for i in range(5):
        e = e.transform_local(i, np.eye(3) + 0.3 * rng.normal(size=(3, 3)),
                              rng.normal(size=3) * 0.2)
    A = e.transforms
    for i in range(5):  # c^(j)(t_{i+1}) = A_i φ^(j)(t_{i+1}) for j <= S
        x = e.knots[i + 1]
        J = e.derivatives([x], 2)[:, 0]
        P = phi.derivatives([x], 2)[:, 0]
        np.testing.assert_allclose(J[0], A[i, :3, :3] @ P[0] + A[i, :3, 3], atol=1e-12)
        np.testing.assert_allclose(J[1:], P[1:] @ A[i, :3, :3].T, atol=1e-10)


def test_subcurves_exact_knots_of_phi_and_blend():
    """Digest §10: degree q + 2S + 1; φ's knots get multiplicity (theirs + 2S + 1), the blend
    knots q + S + 1."""
    phi = cubic_phi()
    rng = np.random.default_rng(2)
    c = BlendingCurve.subcurves(phi, n=5, bfunction=beta(1, 1))
    for i in range(5):
        c = c.transform_local(i, np.eye(3) + 0.2 * rng.normal(size=(3, 3)))
    s = c.to_bspline()
    assert s.degree == 3 + 3
    vals, counts = knot_mults(s)
    got = dict(zip(np.round(vals, 12).tolist(), counts.tolist(), strict=True))
    assert got == {0.0: 7, 0.25: 5, 0.35: 4, 0.5: 5, 0.7: 4, 0.75: 5, 1.0: 7}
    assert_exact(c, s)


def test_subcurve_of_edge_like_periodic_curve_wraps():
    c0 = BlendingCurve.subcurves(nurbs_circle().reparametrize(0, 1), knots=[-0.25, 0, 0.25, 0.5,
                                 0.75, 1.0], bfunction=beta(2, 2), closed=True)
    t = np.linspace(0, 1, 101)
    np.testing.assert_allclose(np.linalg.norm(c0.evaluate(t), axis=1), 1.0, atol=1e-14)


# =============================================================================================
# basis properties, local support, affine invariance
# =============================================================================================


@pytest.mark.parametrize("closed", [False, True])
def test_partition_of_unity_and_local_support(closed):
    knots = CLOSED_KNOTS if closed else REF_KNOTS
    n = len(knots) - 2
    t = np.linspace(*((0.0, 5.0) if closed else (0.0, 4.5)), 2001)
    total = np.zeros(t.size)
    for k in range(n):
        locs = [BezierLocal([[1.0 if i == k else 0.0]]) for i in range(n)]
        b = BlendingCurve(knots, locs, beta(2, 2), closed=closed).evaluate(t)[:, 0]
        assert b.min() >= -1e-15 and b.max() <= 1 + 1e-15
        lo, hi = knots[k], knots[k + 2]
        outside = (t < lo) | (t > hi)
        if closed and k == 0:  # c_0 also lives one period on, on (t_n, t_{n+1})
            outside &= t <= knots[n]
        assert np.all(np.abs(b[outside]) < 1e-15)
        total += b
    np.testing.assert_allclose(total, 1.0, atol=1e-14)


def test_local_support_perturbing_one_local_curve():
    rng = np.random.default_rng(8)
    locs = random_beziers(rng, 5, 2)
    c = BlendingCurve(REF_KNOTS, locs, beta(2, 2))
    locs2 = list(locs)
    locs2[2] = BezierLocal(locs[2].poles + 0.3)
    c2 = BlendingCurve(REF_KNOTS, locs2, beta(2, 2))
    t = np.linspace(0, 4.5, 3001)
    moved = np.linalg.norm(c.evaluate(t) - c2.evaluate(t), axis=1) > 0
    lo, hi = REF_KNOTS[2], REF_KNOTS[4]
    assert not np.any(moved & ((t <= lo) | (t >= hi)))
    assert np.all(moved[(t > lo + 1e-2) & (t < hi - 1e-2)])


@pytest.mark.parametrize("bf", [beta(2, 2), erb(), trig(3), fabius()], ids=lambda b: b.name)
def test_affine_invariance(bf):
    rng = np.random.default_rng(9)
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, 2), bf)
    M = rng.normal(size=(3, 3))
    v = rng.normal(size=3)
    t = np.linspace(0, 4.5, 777)
    np.testing.assert_allclose(c.transformed(M, v).evaluate(t), c.evaluate(t) @ M.T + v,
                               atol=1e-12)
    np.testing.assert_allclose(c.transformed(M, v).evaluate(t, 1), c.evaluate(t, 1) @ M.T,
                               atol=1e-11)
    # every A_i -> [M v] A_i, done one local curve at a time about the origin
    e = c.transform_local(None, M, v, about="origin")
    np.testing.assert_allclose(e.evaluate(t), c.evaluate(t) @ M.T + v, atol=1e-12)


def test_transform_local_about_point_and_frenet_identity():
    rng = np.random.default_rng(6)
    c = BlendingCurve.copy(rose, 12, degree=2, bfunction=beta(2, 2), closed=True,
                           domain=ROSE_DOMAIN)
    p = c.interpolation_points()
    e = c.transform_local(None, 0.5 * np.eye(2))  # scale about the interpolation points
    np.testing.assert_allclose(e.interpolation_points(), p, atol=1e-13)
    np.testing.assert_allclose(e.evaluate(e.knots[1:13], 1), 0.5 * c.evaluate(c.knots[1:13], 1),
                               atol=1e-12)
    f = c.transform_local(None, np.eye(2), frame="frenet")
    t = np.linspace(*ROSE_DOMAIN, 999)
    np.testing.assert_allclose(f.evaluate(t), c.evaluate(t), atol=1e-12)
    R = np.array([[0.0, -1.0], [1.0, 0.0]])
    g = c.transform_local(3, R, frame="frenet")  # rotate local curve 3 by 90° in its frame
    d = g.evaluate([g.knots[4]], 1)[0]
    d0 = c.evaluate([c.knots[4]], 1)[0]
    np.testing.assert_allclose(d, R @ d0, atol=1e-12)
    assert rng is not None


# =============================================================================================
# Hermite interpolation and the copy (§8.2.2–§8.2.4)
# =============================================================================================


def test_hermite_constructor_interpolates_data():
    rng = np.random.default_rng(12)
    knots = [0, 0, 1, 2, 3.5, 4, 4]
    data = rng.normal(size=(5, 3, 2))  # position, 1st and 2nd derivative
    c = BlendingCurve.hermite(knots, data, beta(2, 2))
    for i in range(5):
        J = c.derivatives([knots[i + 1]], 2)[:, 0]
        np.testing.assert_allclose(J, data[i], atol=1e-11)
    assert_exact(c, c.to_bspline())


@pytest.mark.parametrize(
    "curve,dom,n,d,S",
    [(rose, ROSE_DOMAIN, 56, 1, 1), (rose, ROSE_DOMAIN, 56, 2, 2),
     (cardioid, CARDIOID_DOMAIN, 7, 3, 3), (cardioid, CARDIOID_DOMAIN, 7, 3, 1)],
)
def test_copy_reproduces_derivatives_and_exports_exactly(curve, dom, n, d, S):
    c = BlendingCurve.copy(curve, n, degree=d, bfunction=beta(S, S), closed=True, domain=dom)
    ts = c.knots[1 : n + 1]
    for j in range(min(d, S) + 1):
        np.testing.assert_allclose(c.evaluate(ts, j), curve(ts, j), atol=1e-10)
    s = c.to_bspline()
    assert s.periodic and s.degree == d + 2 * S + 1
    assert_exact(c, s)


def test_copy_rose_speed_and_bulge_match_the_book():
    """§8.2.4 (a)/(c): with d = 1 the copy bulges; with d = 2 it is much closer. The rose's own
    speed is 1 at the petal tips and 1.75 at the centre."""
    t = np.linspace(*ROSE_DOMAIN, 8001)
    speed = np.linalg.norm(rose(t, 1), axis=1)
    assert abs(speed.min() - 1) < 1e-6 and abs(speed.max() - 1.75) < 1e-6
    r = np.linalg.norm(rose(t), axis=1)
    assert abs(speed[np.argmax(r)] - 1) < 1e-3 and abs(speed[np.argmin(r)] - 1.75) < 1e-3
    errs = []
    for d in (1, 2):
        c = BlendingCurve.copy(rose, 56, degree=d, bfunction=erb(), closed=True,
                               domain=ROSE_DOMAIN)
        errs.append(np.max(np.linalg.norm(c.evaluate(t) - rose(t), axis=1)))
    assert errs[1] < errs[0] / 5


def test_copy_of_bspline_curve_open():
    phi = cubic_phi()
    c = BlendingCurve.copy(phi, 6, degree=2, bfunction=beta(2, 2))
    assert not c.closed and c.domain == (0.0, 1.0)
    ts = c.knots[1:7]
    for j in range(3):
        np.testing.assert_allclose(c.evaluate(ts, j), phi.evaluate(ts, j), atol=1e-10)


# =============================================================================================
# §8.1: B-splines with B-functions and the second-order B-spline (8.4)
# =============================================================================================


def test_bspline_with_bfunction_partition_continuity_exact():
    knots = [0, 0, 0, 0, 0.9, 2.2, 3, 3, 3, 3]  # Fig. 8.1 / 8.2, made non-uniform (uniform
    # knots can give one order more)
    rng = np.random.default_rng(3)
    P = rng.normal(size=(6, 2))
    for S in (1, 2):
        c = BFunctionSpline(3, knots, P, beta(S, S))
        const = BFunctionSpline(3, knots, np.ones((6, 1)), beta(S, S))
        np.testing.assert_allclose(const.evaluate(np.linspace(0, 3, 301)), 1.0, atol=1e-14)
        s = c.to_bspline()
        assert s.degree == 3 * (2 * S + 1)
        t = np.linspace(0, 3, 10_000)
        ref = c.evaluate(t)
        size = cb.tolerance.model_size(ref)
        assert np.max(np.linalg.norm(s.evaluate(t) - ref, axis=1)) <= 1e-12 * size
        for x in (0.9, 2.2):  # C^S, not C^{S+1} (less than the cubic's C^2)
            assert jump_orders(c, x, S + 1, 0.8, size) == [False] * (S + 1) + [True]
            assert jump_orders(s, x, S + 1, 0.8, size) == [False] * (S + 1) + [True]
    # B = t is the ordinary cubic B-spline
    lin = BFunctionSpline(3, knots, P, beta(0, 0))
    ref = cb.BSplineCurve(3, knots, P)
    t = np.linspace(0, 3, 500)
    np.testing.assert_allclose(lin.evaluate(t), ref.evaluate(t), atol=1e-14)
    np.testing.assert_allclose(lin.evaluate(t, 2), ref.evaluate(t, 2), atol=1e-12)


@pytest.mark.parametrize("bf", [beta(2, 2), rb(1, 1), erb()], ids=lambda b: b.name)
def test_second_order_bspline_on_polygon(bf):
    rng = np.random.default_rng(4)
    P = rng.normal(size=(5, 2))
    knots = [0, 0, 1, 2, 3, 4, 4]
    c = BFunctionSpline(1, knots, P, bf)
    poly = BlendingCurve.polygon(P, knots, bf)
    t = np.linspace(0, 4, 1601)
    X = c.evaluate(t)
    np.testing.assert_allclose(X, poly.evaluate(t), atol=1e-14)
    i = np.clip(np.floor(t).astype(int), 0, 3)
    a, b = P[i], P[i + 1]
    u = np.einsum("ij,ij->i", X - a, b - a) / np.einsum("ij,ij->i", b - a, b - a)
    dist = np.linalg.norm(a + u[:, None] * (b - a) - X, axis=1)
    assert dist.max() < 1e-14  # on the polygon legs (8.4)
    S = min(bf.orders)
    D = c.derivatives(np.arange(1.0, 4.0), int(min(S, 3)))  # derivatives vanish at the points
    assert np.abs(D[1:]).max() < 1e-9


# =============================================================================================
# approximation path: TB, ERB, Fabius, callables
# =============================================================================================


@pytest.mark.parametrize("bf", [trig(2), trig(1), erb(), erb_z(), fabius()],
                         ids=lambda b: b.name)
def test_approximation_meets_tolerance_on_dense_grid(bf):
    rng = np.random.default_rng(13)
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, 2, 2), bf)
    tol = 1e-6
    s = c.to_bspline(tol=tol)
    fid = s.fidelity
    assert not fid.exact and 0 < fid.max_deviation <= tol
    assert f"{s.n} poles" in fid.note and "10x" in fid.note
    assert s.degree in (5, 7, 9, 11)  # Hermite order 2..5, the fewest poles
    assert s.n <= c.to_bspline(tol=tol, order=2).n
    # independent check on a grid denser than the 10x check grid
    t = np.linspace(0, 4.5, 40_001)
    dev = np.max(np.linalg.norm(s.evaluate(t) - c.evaluate(t), axis=1))
    assert dev <= tol
    # C^min(2, S) at the knots (Hermite-matched), measured
    k = int(min(2, min(bf.orders)))
    size = cb.tolerance.model_size(s.poles)
    for x in (1.0, 2.5, 3.0):
        jumps = jump_orders(s, x, k, 0.5, size)
        assert not any(jumps)
        assert fid.continuity[f"t={x:.12g}"][1] >= k
    if min(bf.orders) == 1:  # TB_1: the true curve is only C1 there; the approximation too
        assert jump_orders(s, 2.5, 2, 0.5, size) == [False, False, True]


def test_approximation_closed_callable_rose_and_pole_count():
    c = BlendingCurve.subcurves(rose, n=14, bfunction=erb(), closed=True, domain=ROSE_DOMAIN)
    c = c.transform_local(range(0, 14, 2), 0.8 * np.eye(2))
    s = c.to_bspline(tol=1e-5)
    assert s.periodic and not s.fidelity.exact
    t = np.linspace(*ROSE_DOMAIN, 20_001)
    assert np.max(np.linalg.norm(s.evaluate(t) - c.evaluate(t), axis=1)) <= 1e-5
    assert s.fidelity.max_deviation <= 1e-5
    # a tighter tolerance needs more poles (Hermite quintic: about tol^(-1/6) growth)
    s2 = c.to_bspline(tol=1e-8)
    assert s2.n > s.n and s2.fidelity.max_deviation <= 1e-8


def test_exact_when_possible_even_with_tol_and_forced_approximation():
    rng = np.random.default_rng(1)
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, 2), beta(1, 1))
    assert c.to_bspline(tol=1e-3).fidelity.exact
    a = c.to_bspline(exact=False)
    assert not a.fidelity.exact and a.fidelity.max_deviation <= 1e-7 * c.size()
    a3 = c.to_bspline(tol=1e-6, exact=False, order=3)
    assert a3.degree == 7


# =============================================================================================
# the conversion machinery (_convert), reusable for surfaces
# =============================================================================================


def test_bernstein_product_restrict_blossom():
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=4), rng.normal(size=(3, 2))
    u = np.linspace(0, 1, 50)
    prod = cv.bernstein_product(a, b)
    assert prod.shape == (6, 2)
    np.testing.assert_allclose(cv.bernstein_eval(prod, u)[0],
                               cv.bernstein_eval(a, u)[0][:, None] * cv.bernstein_eval(b, u)[0],
                               atol=1e-14)
    r = cv.bernstein_restrict(b, 0.2, 0.7)
    np.testing.assert_allclose(cv.bernstein_eval(r, u)[0], cv.bernstein_eval(b, 0.2 + 0.5 * u)[0],
                               atol=1e-14)
    c = rng.normal(size=(5, 3))
    args = rng.uniform(size=(1, 4))
    perm = args[:, [2, 0, 3, 1]]
    np.testing.assert_allclose(cv.blossom(c, args), cv.blossom(c, perm), atol=1e-15)
    diag = np.full((7, 4), 0.3)
    np.testing.assert_allclose(cv.blossom(c, diag)[0], cv.bernstein_eval(c, [0.3])[0, 0],
                               atol=1e-15)
    x, y = rng.uniform(size=2)
    lhs = cv.blossom(c, [[0.4 * x + 0.6 * y, 0.1, 0.5, 0.9]])
    rhs = 0.4 * cv.blossom(c, [[x, 0.1, 0.5, 0.9]]) + 0.6 * cv.blossom(c, [[y, 0.1, 0.5, 0.9]])
    np.testing.assert_allclose(lhs, rhs, atol=1e-15)  # multi-affine


def test_compose_blend_and_assemble_reusable():
    """The composition step alone: Beta B_2 blend of two cubic pieces is one degree-8 Bézier
    equal to (1 - B) c_l + B c_r."""
    rng = np.random.default_rng(3)
    L, R = rng.normal(size=(4, 3)), rng.normal(size=(4, 3))
    H = lambda X: np.concatenate((X, np.ones((X.shape[0], 1))), axis=1)  # noqa: E731
    N, D = cv.bfunction_bernstein(beta(2, 2))
    C, shared = cv.compose_blend(N, D, H(L), H(R), False)
    assert C.shape == (9, 4) and shared
    u = np.linspace(0, 1, 101)
    B = beta(2, 2)(u)[:, None]
    ref = (1 - B) * cv.bernstein_eval(L, u)[0] + B * cv.bernstein_eval(R, u)[0]
    np.testing.assert_allclose(cv.bernstein_eval(C[:, :-1], u)[0], ref, atol=1e-14)
    with pytest.raises(ExactnessError, match="transcendental|nowhere analytic|expo-rational"):
        cv.bfunction_bernstein(erb())


def test_hermite_bezier_matches_end_jets():
    rng = np.random.default_rng(5)
    j0, j1 = rng.normal(size=(3, 4, 2)), rng.normal(size=(3, 4, 2))
    h = rng.uniform(0.5, 2, 4)
    P = cv.hermite_bezier(j0, j1, h)
    assert P.shape == (4, 6, 2)
    for s in range(4):
        e0 = cv.bernstein_eval(P[s], [0.0], 2)[:, 0] / h[s] ** np.arange(3)[:, None]
        e1 = cv.bernstein_eval(P[s], [1.0], 2)[:, 0] / h[s] ** np.arange(3)[:, None]
        np.testing.assert_allclose(e0, j0[:, s], atol=1e-12)
        np.testing.assert_allclose(e1, j1[:, s], atol=1e-12)


# =============================================================================================
# errors
# =============================================================================================


def test_bad_knots_and_counts():
    rng = np.random.default_rng(0)
    locs = random_beziers(rng, 2, 1)
    with pytest.raises(KnotVectorError, match="too short"):
        BlendingCurve([0, 1, 2], random_beziers(rng, 1, 1))
    with pytest.raises(KnotVectorError, match="too short"):
        BlendingCurve([0, 1], random_beziers(rng, 0, 1) or [], closed=True)
    with pytest.raises(InputError, match="do not match"):
        BlendingCurve([0, 0, 1, 2, 2], locs)
    with pytest.raises(KnotVectorError, match="decrease"):
        BlendingCurve([0, 0, 2, 1, 1], random_beziers(rng, 3, 1))
    with pytest.raises(KnotVectorError, match="non-empty|double knot"):
        BlendingCurve([0, 0, 1, 1, 2, 2], random_beziers(rng, 4, 1))
    with pytest.raises(KnotVectorError, match="t_1 - t_0"):
        BlendingCurve([0, 1, 2, 3.5], random_beziers(rng, 2, 1), closed=True)
    with pytest.raises(InputError, match="B-function"):
        BlendingCurve([0, 0, 1, 1], locs, bfunction=lambda t: t)
    with pytest.raises(InputError, match="transforms"):
        BlendingCurve([0, 0, 1, 1], locs, transforms=[None])


def test_parameters_outside_domain_and_bad_orders():
    rng = np.random.default_rng(0)
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, 1))
    with pytest.raises(ParameterError, match="outside the domain"):
        c.evaluate([4.6])
    with pytest.raises(ParameterError, match="outside the domain"):
        c.derivatives([-0.1], 1)
    with pytest.raises(ParameterError):
        c.evaluate([np.nan])
    with pytest.raises(ParameterError, match="non-negative"):
        c.evaluate([1.0], -1)
    closed = BlendingCurve(CLOSED_KNOTS, random_beziers(rng, 5, 1), closed=True)
    closed.evaluate([-3.0, 12.0])  # closed curves wrap


@pytest.mark.parametrize("bf", [erb(), trig(3), fabius()], ids=lambda b: b.name)
def test_transcendental_exact_requests_raise_with_reason(bf):
    rng = np.random.default_rng(0)
    c = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, 1), bf)
    with pytest.raises(ExactnessError, match="transcendental.*pass tol="):
        c.to_bspline()
    with pytest.raises(ExactnessError, match="transcendental"):
        c.to_bspline(tol=1e-3, exact=True)
    with pytest.raises(ExactnessError, match="transcendental"):
        BFunctionSpline(2, [0, 0, 0, 1, 2, 2, 2], rng.normal(size=(4, 2)), bf).to_bspline()


def test_callable_and_degree_limits_raise():
    c = BlendingCurve.copy(rose, 8, degree=1, bfunction=beta(1, 1), closed=True,
                           domain=ROSE_DOMAIN)
    c.to_bspline()  # the copy has Bézier local curves: exact
    sub = BlendingCurve.subcurves(rose, n=8, bfunction=beta(1, 1), closed=True,
                                  domain=ROSE_DOMAIN)
    with pytest.raises(ExactnessError, match="callable"):
        sub.to_bspline()
    rng = np.random.default_rng(0)
    big = BlendingCurve(REF_KNOTS, random_beziers(rng, 5, 10), beta(8, 8))
    with pytest.raises(ExactnessError, match="degree 27.*25"):
        big.to_bspline()
    assert not big.to_bspline(tol=1e-4).fidelity.exact  # falls back to the approximation
    values_only = FunctionLocal(lambda s: np.column_stack((s, s**2)))
    vc = BlendingCurve([0, 0, 1, 1], [values_only, values_only])
    vc.evaluate([0.5])
    with pytest.raises(ParameterError, match="values only"):
        vc.evaluate([0.5], 1)
    with pytest.raises(InputError, match="defined on"):
        BlendingCurve([0, 0, 1, 2, 2], [SplineLocal(cubic_phi(), "global")] * 3)
    with pytest.raises(InputError, match="tolerance|tol"):
        BlendingCurve(REF_KNOTS, random_beziers(rng, 5, 1), erb()).to_bspline(tol=-1.0)


def test_blendingcurve_is_public_and_pure_numpy():
    import subprocess
    import sys

    assert cb.BlendingCurve is BlendingCurve
    code = ("import sys, cadblend as cb; from cadblend.bfunctions import beta; "
            "c = cb.BlendingCurve([0, 0, 1, 1], [[(0, 0), (1, 1)], [(1, 0), (2, 1)]]); "
            "c.to_bspline(); assert 'OCP' not in sys.modules, 'OCP imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


# =============================================================================================
# OpenCascade and the front ends
# =============================================================================================


@pytest.mark.occ
def test_occ_round_trip_of_exact_conversions():
    from OCP.gp import gp_Pnt

    for closed in (False, True):
        rng = np.random.default_rng(7)
        knots = CLOSED_KNOTS if closed else REF_KNOTS
        c = BlendingCurve(knots, random_beziers(rng, 5, 2), beta(2, 2), closed=closed)
        s = c.to_bspline()
        g = cb.occ.to_geom(s)
        assert g.Degree() == 7 and g.IsPeriodic() == closed
        t = samples(c, 200)
        P = np.array([[p.X(), p.Y(), p.Z()] for p in (g.Value(float(x)) for x in t)])
        np.testing.assert_allclose(P, c.evaluate(t), atol=1e-12)
        assert isinstance(gp_Pnt(), gp_Pnt)
        r = c.with_bfunction(rb(2, 2)).to_bspline()
        gr = cb.occ.to_geom(r)
        assert gr.IsRational()
        P = np.array([[p.X(), p.Y(), p.Z()] for p in (gr.Value(float(x)) for x in t)])
        np.testing.assert_allclose(P, c.with_bfunction(rb(2, 2)).evaluate(t), atol=1e-12)


@pytest.mark.occ
def test_occ_planar_face_extrude_and_pipe():
    c = BlendingCurve.copy(circle, 4, degree=2, bfunction=beta(2, 2), closed=True,
                           domain=CIRCLE_DOMAIN).transformed(10 * np.eye(2))
    s = c.to_bspline().with_dim(3)
    solid = cb.occ.extrude(cb.occ.planar_face(s), (0, 0, 3))
    rep = cb.occ.validate(solid)
    assert rep.valid and rep.closed and rep.volume > 0
    assert abs(rep.volume - 3 * math.pi * 100) < 0.05 * 3 * math.pi * 100
    tube = cb.occ.pipe(s, 1.0, binormal=(0, 0, 1))  # a planar spine: sections stay normal
    rep = cb.occ.validate(tube)
    assert rep.valid and rep.closed and rep.volume > 0
    assert cb.occ.pipe_deviation(tube, s, 1.0) < 1e-4
    # Pappus: a tube of radius 1 about a closed curve of length L has volume pi L
    t = np.linspace(*s.domain, 20001)
    length = np.sum(np.linalg.norm(np.diff(s.evaluate(t), axis=0), axis=1))
    assert rep.volume == pytest.approx(math.pi * length, rel=1e-4)
    with pytest.raises(InputError):
        cb.occ.pipe(s, -1.0)
    with pytest.raises(cb.GeometryError):
        cb.occ.planar_face(cb.BSplineCurve.line((0, 0, 0), (1, 0, 0)))


@pytest.mark.occ
def test_pipe_refuses_tilted_sections_and_measures_the_tube():
    """A fixed binormal on a spine that leaves the plane normal to it tilts the sections: the
    tube is thinner than its radius by a measured amount, and pipe refuses it (a valid-looking
    wrong solid); the default frame keeps the sections normal (Pappus' volume)."""
    from cadblend.blending.curve_examples import ROSE_DOMAIN, lifted_rose

    rose = BlendingCurve.copy(lifted_rose, 56, degree=2, bfunction=beta(2, 2), closed=True,
                              domain=ROSE_DOMAIN).transformed(20 * np.eye(3)).to_bspline()
    with pytest.raises(cb.GeometryError, match=r"is 0\.05\d* from the exact tube"):
        cb.occ.pipe(rose, 0.6, binormal=(0, 0, 1))
    tube = cb.occ.pipe(rose, 0.6)
    rep = cb.occ.validate(tube)
    assert rep.valid and rep.closed
    dev = cb.occ.pipe_deviation(tube, rose, 0.6)
    assert 0 < dev < 1e-4
    t = np.linspace(*rose.domain, 200001)
    length = np.sum(np.linalg.norm(np.diff(rose.evaluate(t), axis=0), axis=1))
    assert rep.volume == pytest.approx(math.pi * 0.36 * length, rel=1e-4)


@pytest.mark.cadquery
def test_cadquery_blend_edge_and_wire_and_edge_input():
    import cadquery as cq

    import cadblend.cq as cbq

    f = BlendingCurve.join(C1, C3, 0.6, beta(1, 1))
    e = cbq.blend_edge(f)
    assert isinstance(e, cq.Edge) and e.isValid()
    P = f.evaluate(np.linspace(0, 1.6, 20_001))
    assert abs(e.Length() - np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1))) < 1e-6
    ends = np.array([e.startPoint().toTuple(), e.endPoint().toTuple()])
    np.testing.assert_allclose(ends[:, :2], [(1, 1), (6, 3)], atol=1e-12)
    w = cbq.blend_wire([f, f.transformed(offset=(5, 2))])
    assert isinstance(w, cq.Wire)
    # a CadQuery edge as a local curve (sub-curve, exact through OCC)
    arc = cq.Edge.makeSpline([cq.Vector(0, 0, 0), cq.Vector(1, 1, 0), cq.Vector(2, 0, 0)])
    c = BlendingCurve.subcurves(arc, n=4, bfunction=beta(1, 1))
    s = c.transform_local(1, 0.9 * np.eye(3)).to_bspline()
    assert s.fidelity.exact


@pytest.mark.build123d
def test_build123d_blend_edge_and_edge_input():
    import build123d as bd

    import cadblend.bd as cbd

    f = BlendingCurve.join(C1, C3, 0.6, beta(1, 1))
    e = cbd.blend_edge(f)
    assert isinstance(e, bd.Edge) and e.is_valid
    np.testing.assert_allclose(tuple(e.position_at(0))[:2], (1, 1), atol=1e-12)
    w = cbd.blend_wire([f])
    assert isinstance(w, bd.Wire)
    edge = bd.Edge.make_spline([(0, 0, 0), (1, 1, 0), (2, 0, 0)])
    c = BlendingCurve.copy(edge, 5, degree=2, bfunction=beta(2, 2))
    assert c.to_bspline().fidelity.exact


def test_callable_local_curves_given_as_derivative_sequences():
    """Local curves as callables in the blending spline's own parameter: a sequence (f, f', f'')
    supports the order-2 Hermite approximation (higher orders are skipped automatically)."""
    f = [lambda s: np.column_stack((np.cos(s), np.sin(s))),
         lambda s: np.column_stack((-np.sin(s), np.cos(s))),
         lambda s: np.column_stack((-np.cos(s), -np.sin(s)))]
    loc = FunctionLocal(f, domain=(0.0, 2 * np.pi), parameter="global", periodic=True)
    c = BlendingCurve(BlendingCurve.uniform_knots(6, (0, 2 * np.pi), closed=True), [loc] * 6,
                      erb(), closed=True).transform_local([0, 3], 1.2 * np.eye(2))
    s = c.to_bspline(tol=1e-6)
    assert s.degree == 5 and s.fidelity.max_deviation <= 1e-6
    t = np.linspace(0, 2 * np.pi, 5001)
    assert np.max(np.linalg.norm(s.evaluate(t) - c.evaluate(t), axis=1)) <= 1e-6
    with pytest.raises(ParameterError, match="derivatives up to order 2"):
        c.to_bspline(tol=1e-6, order=3)
