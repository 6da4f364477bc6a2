"""The vocabulary: evaluation against scipy, exact algebra, bad input (Lakså §6.2, §6.6)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from scipy.interpolate import BSpline, NdBSpline

import cadblend as cb
from cadblend import errors
from tests.strategies import curves, random_curve, random_surface, surfaces

FAST = settings(max_examples=40, deadline=None)


def scipy_curve(c: cb.BSplineCurve):
    """scipy reference: numerator and denominator B-splines (periodic wraps like ours)."""
    ext = "periodic" if c.periodic else True
    w = np.ones(c.n) if c.weights is None else c.weights
    num = BSpline(c.knots, c.poles * w[:, None], c.degree, extrapolate=ext)
    den = BSpline(c.knots, w, c.degree, extrapolate=ext)
    return num, den


def samples(c: cb.BSplineCurve, m: int = 400) -> np.ndarray:
    """Parameters across the domain and at every knot. A periodic curve's seam is taken from
    the start only: at t = b we use the last span (like OCCT), scipy wraps to the first, and
    one-sided derivatives there differ where the seam is a kink."""
    a, b = c.domain
    t = np.concatenate((np.linspace(a, b, m), np.unique(c.knots[c.degree : c.n + 1])))
    return t[t < b] if c.periodic else t


# -- evaluation ------------------------------------------------------------------------------


def test_book_basis_example():
    """Lakså §6.2.5: quadratic, knots {0,1,2,3}, t = 3/2 gives basis (1/8, 3/4, 1/8)."""
    c = cb.BSplineCurve(2, [-1, 0, 1, 2, 3, 4], np.eye(3))  # uniform: only 0..3 act
    np.testing.assert_allclose(c.evaluate([1.5])[0], [1 / 8, 3 / 4, 1 / 8], atol=1e-16)


@FAST
@given(curves(rational=False))
def test_curve_matches_scipy(c):
    num, _ = scipy_curve(c)
    t = samples(c)
    size = c.size()
    for k in range(c.degree + 1):
        ref = num(t, k)
        scale = max(1.0, np.abs(ref).max())
        assert np.abs(c.evaluate(t, k) - ref).max() <= 1e-12 * scale * max(size, 1)
        assert np.abs(c.derivatives(t, k)[k] - ref).max() <= 1e-12 * scale * max(size, 1)


@FAST
@given(curves(rational=True))
def test_rational_curve_matches_quotient(c):
    num, den = scipy_curve(c)
    t = samples(c)
    ref = num(t) / den(t)[:, None]
    assert np.abs(c.evaluate(t) - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max())
    # first derivative by the quotient rule
    d1 = (num(t, 1) * den(t)[:, None] - num(t) * den(t, 1)[:, None]) / den(t)[:, None] ** 2
    assert np.abs(c.evaluate(t, 1) - d1).max() <= 1e-10 * max(1.0, np.abs(d1).max())


def test_periodic_wraps():
    c = random_curve(np.random.default_rng(3), 3, 9, periodic=True)
    a, b = c.domain
    t = np.linspace(a, b, 50)
    np.testing.assert_allclose(c(t + (b - a)), c(t), atol=1e-13)
    np.testing.assert_allclose(c(t - 2 * (b - a)), c(t), atol=1e-13)
    # C^(p-1) across the seam
    for k in range(c.degree):
        np.testing.assert_allclose(c.evaluate([a], k), c.evaluate([b - 1e-14], k), atol=1e-9)


@FAST
@given(surfaces(rational=False))
def test_surface_matches_scipy(s):
    rng = np.random.default_rng(1)
    (a, b), (c, d) = s.domain
    u = rng.uniform(a, b, 500)
    v = rng.uniform(c, d, 500)
    nd = NdBSpline((s.knots_u, s.knots_v), s.poles, (s.degree_u, s.degree_v))
    for du in range(min(s.degree_u, 3) + 1):
        for dv in range(min(s.degree_v, 3) + 1):
            ref = nd(np.c_[u, v], nu=(du, dv))
            scale = max(1.0, np.abs(ref).max())
            assert np.abs(s.evaluate(u, v, du, dv) - ref).max() <= 1e-12 * scale * s.size()
            assert np.abs(s.derivatives(u, v, 3)[du, dv] - ref).max() <= 1e-12 * scale * s.size()


@FAST
@given(surfaces(rational=True, periodic=False))
def test_rational_surface_matches_quotient(s):
    rng = np.random.default_rng(2)
    u = rng.uniform(0, 1, 300)
    v = rng.uniform(0, 1, 300)
    k = (s.degree_u, s.degree_v)
    num = NdBSpline((s.knots_u, s.knots_v), s.poles * s.weights[..., None], k)
    den = NdBSpline((s.knots_u, s.knots_v), s.weights, k)
    x = np.c_[u, v]
    ref = num(x) / den(x)[:, None]
    assert np.abs(s.evaluate(u, v) - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max())
    # mixed derivatives: basis path and power path agree
    D = s.derivatives(u, v, 2)
    for du in range(3):
        for dv in range(3):
            got = s.evaluate(u, v, du, dv)
            assert np.abs(got - D[du, dv]).max() <= 1e-9 * max(1.0, np.abs(D[du, dv]).max())


def test_fast_and_basis_paths_agree_high_degree():
    rng = np.random.default_rng(5)
    s = random_surface(rng, 9, 8, 12, 11)
    u, v = rng.uniform(0, 1, 200), rng.uniform(0, 1, 200)
    for du, dv in ((0, 0), (1, 0), (0, 2), (3, 1)):
        a = s.evaluate(u, v, du, dv)
        b = s.derivatives(u, v, 3)[du, dv]
        assert np.abs(a - b).max() <= 1e-11 * max(1.0, np.abs(b).max())


def test_grid_like_broadcast_and_scalar_params():
    s = random_surface(np.random.default_rng(0), 3, 2, 5, 4)
    p = s.evaluate(0.3, [0.1, 0.2, 0.9])
    assert p.shape == (3, 3)
    np.testing.assert_allclose(p[1], s.evaluate([0.3], [0.2])[0])


# -- exact algebra ---------------------------------------------------------------------------


def _max_move(c1, c2, t):
    return np.abs(c1(t) - c2(t)).max()


@FAST
@given(curves())
def test_knot_insertion_moves_nothing(c):
    a, b = c.domain
    rng = np.random.default_rng(0)
    t = samples(c)
    for val in rng.uniform(a, b, 3):
        c2 = c.insert_knot(float(val))
        assert c2.n == c.clamped().n + 1
        assert _max_move(c, c2, t) <= 1e-12 * c.size()
    # inserting an existing knot raises its multiplicity
    inner = c.knots[(c.knots > a) & (c.knots < b)]
    if inner.size:
        k0 = inner[0]
        m0 = np.count_nonzero(c.knots == k0)
        if m0 < c.degree:
            c3 = c.insert_knot(float(k0))
            assert np.count_nonzero(c3.knots == k0) == m0 + 1


@FAST
@given(curves())
def test_removal_of_inserted_knot_restores_original(c):
    base = c.clamped()
    a, b = base.domain
    val = a + 0.37 * (b - a)
    if np.any(base.knots == val):
        return
    c2 = base.insert_knot(val, 1)
    back, err = c2.remove_knot(val)
    assert err <= 1e-12 * max(base.size(), 1.0)
    assert back.n == base.n
    np.testing.assert_array_equal(back.knots, base.knots)
    assert np.abs(back.poles - base.poles).max() <= 1e-12 * max(base.size(), 1.0)


def test_removal_of_needed_knot_reports_error():
    c = cb.BSplineCurve(1, [0, 0, 0.5, 1, 1], [[0, 0], [0.5, 1.0], [1, 0]])
    same, err = c.remove_knot(0.5)  # a kink: not removable exactly
    assert same.n == 3 and err == 0.0
    moved, err2 = c.remove_knot(0.5, tol=10.0)
    assert moved.n == 2
    # the straight line from (0,0) to (1,0) is 1 away from the kink at worst; the bound is >= 0.5
    assert 0.5 <= err2 <= 1.0 + 1e-12


@FAST
@given(curves(max_degree=5))
def test_degree_elevation_moves_nothing(c):
    t = samples(c)
    for times in (1, 2):
        e = c.elevate_degree(times)
        assert e.degree == c.degree + times
        assert _max_move(c, e, t) <= 1e-12 * max(c.size(), 1.0)
        # every distinct knot gained `times` in multiplicity (interior ones)
        base = c.clamped()
        vals, cnt = np.unique(base.knots, return_counts=True)
        vals2, cnt2 = np.unique(e.knots, return_counts=True)
        np.testing.assert_array_equal(vals, vals2)
        np.testing.assert_array_equal(cnt2, cnt + times)


def test_book_elevation_example():
    """Lakså §6.2.7, 3 -> 4 on {0^4, 1.08, 2, 3.2, 4, 5.1, 6.5, 7^4}: 10 -> 17 poles."""
    k = [0] * 4 + [1.08, 2, 3.2, 4, 5.1, 6.5] + [7] * 4
    c = cb.BSplineCurve(3, k, np.random.default_rng(0).normal(size=(10, 2)))
    e = c.elevate_degree()
    assert e.n == 17
    np.testing.assert_allclose(e.knots, [0] * 5 + sum(([x, x] for x in k[4:10]), []) + [7] * 5)
    t = np.linspace(0, 7, 701)
    assert _max_move(c, e, t) < 1e-14 * 10


@FAST
@given(curves())
def test_bezier_extraction_and_reassembly(c):
    t = samples(c)
    segs = c.bezier_segments()
    n_spans = np.unique(c.knots[c.degree : c.n + 1]).size - 1
    assert len(segs) == n_spans
    for s in segs:
        a, b = s.domain
        tt = np.linspace(a, b, 17)
        assert s.n == c.degree + 1
        assert np.abs(s(tt) - c(tt)).max() <= 1e-12 * max(c.size(), 1.0)
    joined = cb.BSplineCurve.from_bezier_segments(segs)
    assert _max_move(c, joined, t) <= 1e-12 * max(c.size(), 1.0)
    # reassembly removes the join knots again (a knot of a very short span may go too, when
    # removing it moves the curve by less than round-off): never more poles than the original
    assert joined.n <= c.clamped().n


def test_reassembly_restores_pole_count():
    c = cb.BSplineCurve(
        3, [0, 0, 0, 0, 0.3, 0.3, 0.6, 1, 1, 1, 1], np.random.default_rng(2).normal(size=(7, 3))
    )
    joined = cb.BSplineCurve.from_bezier_segments(c.bezier_segments())
    np.testing.assert_array_equal(joined.knots, c.knots)
    assert np.abs(joined.poles - c.poles).max() < 1e-14


def test_split_reparametrize_reverse_segment():
    c = random_curve(np.random.default_rng(7), 4, 9, rational=True)
    left, right = c.split(0.4)
    assert left.domain == (0.0, 0.4) and right.domain == (0.4, 1.0)
    t = np.linspace(0, 0.4, 50)
    assert np.abs(left(t) - c(t)).max() < 1e-13
    t = np.linspace(0.4, 1, 50)
    assert np.abs(right(t) - c(t)).max() < 1e-13
    r = c.reparametrize(2.0, 5.0)
    assert r.domain == (2.0, 5.0)
    np.testing.assert_allclose(r(np.linspace(2, 5, 30)), c(np.linspace(0, 1, 30)), atol=1e-14)
    rv = c.reversed()
    np.testing.assert_allclose(rv(np.linspace(0, 1, 30)), c(np.linspace(1, 0, 30)), atol=1e-14)
    seg = c.segment(0.2, 0.7)
    np.testing.assert_allclose(
        seg(np.linspace(0.2, 0.7, 30)), c(np.linspace(0.2, 0.7, 30)), atol=1e-13
    )
    # derivative scales with the reparametrisation
    np.testing.assert_allclose(r.evaluate([3.0], 1) * 3.0, c.evaluate([1 / 3], 1), rtol=1e-12)


def test_make_compatible():
    rng = np.random.default_rng(11)
    cs = [
        random_curve(rng, 2, 5, domain=(0, 3)),
        random_curve(rng, 3, 7),
        random_curve(rng, 4, 6, rational=True, domain=(-1, 1)),
    ]
    out = cb.make_compatible(cs)
    assert {c.degree for c in out} == {4}
    for c in out[1:]:
        np.testing.assert_array_equal(c.knots, out[0].knots)
    for c, o in zip(cs, out, strict=True):
        a, b = c.domain
        s = np.linspace(0, 1, 200)
        assert np.abs(o(s) - c(a + s * (b - a))).max() < 1e-12 * max(c.size(), 1)


def test_surface_algebra_moves_nothing():
    rng = np.random.default_rng(4)
    for rational in (False, True):
        s = random_surface(rng, 3, 2, 7, 6, rational=rational)
        u, v = rng.uniform(0, 1, 2000), rng.uniform(0, 1, 2000)
        ref = s(u, v)
        tol = 1e-12 * s.size()
        assert np.abs(s.insert_knot(0.3, "u", 2)(u, v) - ref).max() <= tol
        assert np.abs(s.insert_knot(0.55, "v")(u, v) - ref).max() <= tol
        e = s.elevate_degree(1, 2)
        assert (e.degree_u, e.degree_v) == (4, 4)
        assert np.abs(e(u, v) - ref).max() <= tol
        back, err = s.insert_knot(0.41, "v").remove_knot(0.41, "v")
        assert err <= tol and back.nv == s.nv
        assert np.abs(back.poles - s.poles).max() <= tol
        for row in s.bezier_patches():
            for patch in row:
                (a, b), (c, d) = patch.domain
                uu, vv = rng.uniform(a, b, 50), rng.uniform(c, d, 50)
                assert np.abs(patch(uu, vv) - s(uu, vv)).max() <= tol
        iso = s.iso_curve(0.37, "u")
        assert np.abs(iso(v) - s(np.full_like(v, 0.37), v)).max() <= tol
        iso = s.iso_curve(0.61, "v")
        assert np.abs(iso(u) - s(u, np.full_like(u, 0.61))).max() <= tol
        t = s.transposed()
        assert np.abs(t(v, u) - ref).max() <= tol
        r = s.reversed("v")
        assert np.abs(r(u, 1 - v) - ref).max() <= tol


def test_periodic_surface_clamp_ops():
    rng = np.random.default_rng(8)
    s = random_surface(rng, 3, 2, 9, 5, periodic_u=True)
    u, v = rng.uniform(0, 1, 500), rng.uniform(0, 1, 500)
    ref = s(u, v)
    s2 = s.insert_knot(0.5, "u")
    assert not s2.periodic_u
    assert np.abs(s2(u, v) - ref).max() <= 1e-12 * s.size()


# -- bad input -------------------------------------------------------------------------------


def test_bad_input_messages():
    good_k = [0, 0, 0, 0.5, 1, 1, 1]
    P = np.zeros((4, 3))
    with pytest.raises(errors.PoleError, match=r"pole 2 is \[nan"):
        Q = P.copy()
        Q[2, 0] = np.nan
        cb.BSplineCurve(2, good_k, Q)
    with pytest.raises(errors.KnotVectorError, match="wrong knot count: 6 knots for 4 poles"):
        cb.BSplineCurve(2, good_k[:-1], P)
    with pytest.raises(errors.KnotVectorError, match="decrease at index 3"):
        cb.BSplineCurve(2, [0, 0, 0, 0.7, 0.5, 1, 1], P)
    with pytest.raises(errors.DegreeError, match="degree 26 exceeds"):
        cb.BSplineCurve(26, [0] * 27 + [1] * 27, np.zeros((27, 3)))
    with pytest.raises(errors.DegreeError, match="integer"):
        cb.BSplineCurve(2.5, good_k, P)
    with pytest.raises(errors.WeightError, match="3 weights"):
        cb.BSplineCurve(2, good_k, P, [1, 1, 1])
    with pytest.raises(errors.WeightError, match="weight 1 is -1"):
        cb.BSplineCurve(2, good_k, P, [1, -1, 1, 1])
    with pytest.raises(errors.KnotVectorError, match="finite"):
        cb.BSplineCurve(2, [0, 0, 0, np.inf, 1, 1, 1], P)
    with pytest.raises(errors.PoleError, match="too few"):
        cb.BSplineCurve(3, [0, 0, 0, 1, 1, 1], np.zeros((2, 3)))
    with pytest.raises(errors.KnotVectorError, match="multiplicity 3 > degree 2"):
        cb.BSplineCurve(2, [0, 0, 0, 0.5, 0.5, 0.5, 1, 1, 1], np.zeros((6, 3)))
    c = cb.BSplineCurve(2, good_k, P)
    with pytest.raises(errors.ParameterError, match="outside the domain"):
        c.evaluate([1.5])
    with pytest.raises(errors.ParameterError, match="non-negative integer"):
        c.evaluate([0.5], derivative=-1)
    with pytest.raises(errors.PoleError, match="pole \\(1, 2\\)"):
        Q = np.zeros((3, 3, 3))
        Q[1, 2, 1] = np.inf
        cb.BSplineSurface(2, 2, [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], Q)
    with pytest.raises(errors.WeightError, match="do not match"):
        cb.BSplineSurface(
            2, 2, [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], np.zeros((3, 3, 3)), np.ones((3, 2))
        )
    # every one of these is also a ValueError and a CadblendError
    assert issubclass(errors.KnotVectorError, ValueError)
    assert issubclass(errors.KnotVectorError, errors.CadblendError)


def test_tolerance_context():
    with cb.tolerances(max_degree=3):
        with pytest.raises(errors.DegreeError, match="exceeds"):
            cb.BSplineCurve(4, [0] * 5 + [1] * 5, np.zeros((5, 2)))
    cb.BSplineCurve(4, [0] * 5 + [1] * 5, np.zeros((5, 2)))
    with pytest.raises(errors.InputError, match="unknown tolerance"):
        with cb.tolerances(nonsense=1):
            pass


@pytest.mark.parametrize("rational", [False, True])
def test_evaluate_grid_equals_scattered(rational):
    rng = np.random.default_rng(9)
    s = random_surface(rng, 3, 4, 8, 9, rational=rational)
    u, v = np.linspace(0, 1, 23), np.sort(rng.uniform(0, 1, 17))
    U, V = (x.ravel() for x in np.meshgrid(u, v, indexing="ij"))
    for du, dv in ((0, 0), (1, 0), (0, 1), (2, 1)):
        g = s.evaluate_grid(u, v, du, dv)
        ref = s.evaluate(U, V, du, dv).reshape(u.size, v.size, 3)
        assert np.abs(g - ref).max() <= 1e-11 * max(1.0, np.abs(ref).max())


def test_make_compatible_surfaces_then_add_poles():
    rng = np.random.default_rng(12)
    a = random_surface(rng, 2, 3, 5, 6)
    b = random_surface(rng, 3, 1, 6, 4)
    c = random_surface(rng, 1, 2, 3, 5, periodic_u=False)
    out = cb.make_compatible_surfaces([a, b, c])
    for s in out[1:]:
        assert (s.degree_u, s.degree_v) == (out[0].degree_u, out[0].degree_v)
        np.testing.assert_array_equal(s.knots_u, out[0].knots_u)
        np.testing.assert_array_equal(s.knots_v, out[0].knots_v)
    u, v = rng.uniform(0, 1, 500), rng.uniform(0, 1, 500)
    for s, o in zip((a, b, c), out, strict=True):
        assert np.abs(s(u, v) - o(u, v)).max() <= 1e-12 * max(1, s.size())
    total = cb.BSplineSurface(
        out[0].degree_u,
        out[0].degree_v,
        out[0].knots_u,
        out[0].knots_v,
        out[0].poles + out[1].poles - out[2].poles,
    )
    assert np.abs(total(u, v) - (a(u, v) + b(u, v) - c(u, v))).max() <= 1e-12 * 10


def test_periodic_layout_with_repeated_knot_at_domain_end():
    """A periodic layout whose period starts with a double knot at t_n: span n-1 is empty, the
    right end must use the last non-empty span (was NaN)."""
    p, m = 3, 5
    base = np.array([0.0, 0.0, 0.3, 0.55, 0.8])  # double knot at the seam
    idx = np.arange(-p, m + p + 1)
    knots = base[idx % m] + np.floor_divide(idx, m)
    P = np.random.default_rng(4).normal(size=(m, 3))
    c = cb.BSplineCurve(p, knots, np.concatenate((P, P[:p])), periodic=True)
    a, b = c.domain
    d = c.derivatives([a, b, 0.5 * (a + b)], 2)
    assert np.all(np.isfinite(d))
    np.testing.assert_allclose(c.evaluate([b])[0], c.evaluate([a])[0], atol=1e-14)
