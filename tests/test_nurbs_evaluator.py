"""The nurbs package: re-exported names, the fast evaluator against the basis-function reference
(Piegl & Tiller A2.3) at every input size, and the one Bernstein module."""

from __future__ import annotations

import importlib
import math
from fractions import Fraction

import numpy as np
import pytest

import cadblend as cb
from cadblend.nurbs import bernstein, evaluator
from tests.strategies import random_curve, random_surface

# what other modules, tests, the gallery and bench imported from cadblend.nurbs before it became
# a package (the private ``_runs`` is the public ``knot_runs`` now)
IMPORTED_BEFORE = [
    "Fidelity",
    "BSplineCurve",
    "BSplineSurface",
    "PatchSet",
    "make_compatible",
    "make_compatible_surfaces",
    "find_span",
    "basis_functions",
    "basis_derivatives",
    "basis_matrix",
    "remove_knot_at",
    "param_pairs",
    "_clamp",
    "_rational_derivs_2d",
]

MODULES = ["algebra", "basis", "bernstein", "curve", "evaluator", "fidelity", "spline", "surface"]


def test_every_name_imported_before_is_importable():
    nurbs = importlib.import_module("cadblend.nurbs")
    for name in IMPORTED_BEFORE + ["knot_runs"] + list(nurbs.__all__):
        assert getattr(nurbs, name) is not None, name
    assert cb.BSplineCurve is nurbs.BSplineCurve and cb.Fidelity is nurbs.Fidelity
    vals, starts, counts = nurbs.knot_runs(np.array([0.0, 0, 0, 0.5, 1, 1]))
    assert vals.tolist() == [0.0, 0.5, 1.0] and starts.tolist() == [0, 3, 4]
    assert counts.tolist() == [3, 1, 2]


@pytest.mark.parametrize("name", MODULES)
def test_each_module_says_what_it_holds_and_no_function_shadows_it(name):
    mod = importlib.import_module(f"cadblend.nurbs.{name}")
    first = (mod.__doc__ or "").strip().splitlines()[0]
    assert len(first) > 20, name
    # ``cadblend.nurbs.<name>`` is the module, not a function of the same name
    assert importlib.import_module("cadblend.nurbs").__dict__.get(name, mod) is mod


def test_bernstein_algebra_has_one_home():
    from cadblend import bfunctions
    from cadblend.blending import _convert

    for name in ("bernstein_basis", "bernstein_eval", "bernstein_product", "bernstein_elevate",
                 "blossom", "blossom_stack", "bernstein_restrict"):
        assert getattr(_convert, name) is getattr(bernstein, name), name
    assert bfunctions.bernstein_elevate_exact is bernstein.bernstein_elevate_exact
    assert bfunctions.bernstein_to_power_exact is bernstein.bernstein_to_power_exact
    assert not hasattr(bfunctions, "bernstein_elevate")  # the float one is nurbs.bernstein's


def test_elevation_matrix_is_the_closed_form_and_the_exact_elevation():
    for p in range(0, 7):
        for t in range(0, 4):
            E = bernstein.bernstein_elevation_matrix(p, t)
            q = p + t
            for i in range(q + 1):
                for j in range(p + 1):
                    ref = (
                        math.comb(p, j) * math.comb(t, i - j) / math.comb(q, i)
                        if 0 <= i - j <= t
                        else 0.0
                    )
                    assert E[i, j] == ref  # bit for bit: one correctly rounded quotient
            c = [Fraction(k * k - 3, 7) for k in range(p + 1)]
            exact = bernstein.bernstein_elevate_exact(c, t)
            assert np.abs(E @ np.array([float(x) for x in c]) - [float(x) for x in exact]).max(
                initial=0.0
            ) <= 4e-16 * max(1, p)


def test_bernstein_eval_one_polynomial_and_many_agree():
    rng = np.random.default_rng(4)
    u = np.linspace(0.0, 1.0, 101)
    for d in (0, 1, 3, 8, 15):
        c = rng.uniform(-1, 1, d + 1)
        one = bernstein.bernstein_eval(c, u, 3)  # de Casteljau
        many = bernstein.bernstein_eval(np.stack([c, 2 * c], axis=1), u, 3)  # basis matrix
        scale = np.abs(one).max(axis=1, keepdims=True) + 1.0
        assert np.all(np.abs(one - many[..., 0]) <= 1e-14 * scale * 2**d)
        assert np.all(np.abs(2 * one - many[..., 1]) <= 2e-14 * scale * 2**d)
    # exact power form
    assert bernstein.bernstein_to_power_exact([Fraction(0), Fraction(0), Fraction(1)]) == (0, 0, 1)


def _curves():
    rng = np.random.default_rng(20)
    out = []
    for k in range(40):
        deg = 1 + k % 7
        per = k % 3 == 0
        n = deg + 1 + int(rng.integers(0, 9)) + (deg + 1 if per else 0)
        out.append(random_curve(rng, deg, n, rational=k % 2 == 1, periodic=per))
    # C0 joins (multiplicity p): the first derivative jumps there
    P = rng.normal(size=(7, 3))
    out.append(cb.BSplineCurve(3, [0, 0, 0, 0, 0.4, 0.4, 0.4, 1, 1, 1, 1], P))
    out.append(cb.BSplineCurve(2, [0, 0, 0, 0.5, 0.5, 1, 1, 1], P[:5], [1, 2, 1, 3, 1]))
    return out


@pytest.mark.parametrize("c", _curves(), ids=lambda c: repr(c))
def test_curve_evaluator_equals_the_basis_functions_at_every_size(c):
    a, b = c.domain
    rng = np.random.default_rng(1)
    knots = c.knots[(c.knots >= a) & (c.knots <= b)]
    t = np.concatenate((rng.uniform(a, b, 200), knots, [a, b]))
    nd = min(c.degree + 1, 4)
    D = c.derivatives(t, nd)
    R = c.reference_derivatives(t, nd)
    for k in range(nd + 1):
        scale = max(1.0, float(np.abs(R[k]).max()))
        assert np.abs(D[k] - R[k]).max() <= 1e-13 * scale, k
        # evaluate(t, k) is the same number, and one parameter at a time too
        assert np.array_equal(c.evaluate(t, k), D[k]) or c.is_rational
        one = np.concatenate([c.evaluate(t[i : i + 1], k) for i in range(0, t.size, 37)])
        assert np.array_equal(one, c.evaluate(t[::37], k)), k
    assert np.array_equal(c.evaluate(t), D[0])
    assert np.array_equal(c(float(t[3])), c.evaluate(t[3:4]))


def _surfaces():
    rng = np.random.default_rng(8)
    out = []
    for k in range(16):
        du, dv = 1 + k % 5, 1 + (k // 2) % 4
        pu = k % 4 == 1
        nu = du + 1 + int(rng.integers(0, 6)) + (du + 1 if pu else 0)
        nv = dv + 1 + int(rng.integers(0, 6))
        out.append(random_surface(rng, du, dv, nu, nv, rational=k % 2 == 0, periodic_u=pu))
    # uneven spans (the bucket table of the locator) and a C0 line in u
    ku = [0, 0, 0, 0.001, 0.3, 0.3, 0.9, 1, 1, 1]
    out.append(cb.BSplineSurface(2, 2, ku, [0, 0, 0, 0.5, 1, 1, 1], rng.normal(size=(7, 4, 3))))
    return out


@pytest.mark.parametrize("s", _surfaces(), ids=lambda s: repr(s))
def test_surface_evaluator_equals_the_basis_functions(s):
    (a, b), (c, d) = s.domain
    rng = np.random.default_rng(2)
    ku = s.knots_u[(s.knots_u >= a) & (s.knots_u <= b)]
    u = np.concatenate((rng.uniform(a, b, 150), ku, [a, b]))
    v = np.concatenate((rng.uniform(c, d, 150), rng.uniform(c, d, ku.size), [d, c]))
    D = s.derivatives(u, v, 2)
    R = s.reference_derivatives(u, v, 2, 2)
    for k in range(3):
        for l in range(3):
            scale = max(1.0, float(np.abs(R[k, l]).max()))
            assert np.abs(D[k, l] - R[k, l]).max() <= 1e-13 * scale, (k, l)
            assert np.abs(s.evaluate(u, v, k, l) - R[k, l]).max() <= 1e-13 * scale, (k, l)
    assert np.abs(s.evaluate(u, v) - R[0, 0]).max() <= 1e-14 * max(1.0, np.abs(R[0, 0]).max())


@pytest.mark.parametrize("s", _surfaces()[:4], ids=lambda s: repr(s))
def test_surface_reference_derivatives_up_to_a_total_order(s):
    """``total=t`` forms the partials with ``k + l <= t`` (the same numbers as the full
    table, polynomial and rational) and leaves the others NaN."""
    (a, b), (c, d) = s.domain
    rng = np.random.default_rng(3)
    u, v = rng.uniform(a, b, 9), rng.uniform(c, d, 9)
    R = s.reference_derivatives(u, v, 2, 2)
    for t in range(5):
        T = s.reference_derivatives(u, v, 2, 2, total=t)
        for k in range(3):
            for l in range(3):
                if k + l <= t:
                    scale = max(1.0, float(np.abs(R[k, l]).max()))
                    assert np.abs(T[k, l] - R[k, l]).max() <= 1e-14 * scale, (t, k, l)
                else:
                    assert np.isnan(T[k, l]).all(), (t, k, l)


@pytest.mark.parametrize("p", [1, 2, 3, 5, 7])
def test_basis_derivatives_match_scipy_and_blocks_give_the_same_bits(p):
    """``basis_derivatives`` against scipy's B-spline derivatives (de Boor's recurrence, an
    independent code) to round-off, orders above ``p`` zero, and a parameter gives the same bits
    alone and inside a call over several blocks of parameters."""
    from scipy.interpolate import BSpline

    from cadblend.nurbs import basis

    rng = np.random.default_rng(p)
    n = p + 7
    inner = np.sort(rng.uniform(0, 1, n - p - 1))
    knots = np.concatenate([np.zeros(p + 1), inner, np.ones(p + 1)])
    t = np.concatenate([[0.0, 1.0], inner, rng.uniform(0, 1, 3 * basis._BASIS_CHUNK)])
    span = basis.find_span(knots, p, n, t)
    D = basis.basis_derivatives(knots, p, span, t, p + 1)
    assert not D[p + 1].any()
    cols = span[:, None] - p + np.arange(p + 1)
    for k in range(p + 1):
        ref = np.stack([BSpline(knots, np.eye(n)[j], p).derivative(k)(t) if k else
                        BSpline(knots, np.eye(n)[j], p)(t) for j in range(n)], axis=1)
        ref = np.take_along_axis(ref, cols, axis=1)
        assert np.abs(D[k] - ref).max() <= 1e-12 * max(1.0, np.abs(ref).max()), k
    sel = rng.choice(t.size, 40, replace=False)
    assert np.array_equal(D[:, sel], basis.basis_derivatives(knots, p, span[sel], t[sel], p + 1))


def test_surface_quotient_rule_blocks_give_the_same_bits():
    """The surface quotient rule at a few points and inside a call over several blocks: the
    same bits, the partial tables (``total``) agree with the full one to round-off, and its
    pure-``u`` partials are the curve quotient rule's."""
    from cadblend.nurbs import spline

    rng = np.random.default_rng(5)
    m = 3 * spline._QUOTIENT_CHUNK + 7
    for nu, nv in [(1, 1), (2, 2), (3, 2), (1, 3)]:
        A = rng.standard_normal((nu + 1, nv + 1, m, 4))
        A[0, 0, :, 3] += 4.0
        sel = rng.choice(m, 30, replace=False)
        S = spline._rational_derivs_2d(A)
        for total in (None, 0, 1, 2, 3, 4):
            T = spline._rational_derivs_2d(A, total)
            assert np.array_equal(T[:, :, sel], spline._rational_derivs_2d(A[:, :, sel], total),
                                  equal_nan=True)
            low = np.add.outer(np.arange(nu + 1), np.arange(nv + 1)) <= (total or 0)
            if total is not None:
                assert np.isnan(T[~low]).all()
            assert np.abs(T[low] - S[low]).max() <= 1e-13 * np.abs(S).max()
        C = spline._rational_derivs(A[:, 0])
        assert np.abs(S[:, 0] - C).max() <= 1e-13 * np.abs(C).max()


def test_surface_small_and_large_inputs_give_the_same_bits():
    """Chunked and threaded (large) or one call (small): the same elementwise kernel."""
    rng = np.random.default_rng(3)
    for s in (_surfaces()[0], _surfaces()[-1], _surfaces()[3]):
        (a, b), (c, d) = s.domain
        m = 12 * evaluator._CHUNK * max(1, evaluator._THREADS) + 17  # several chunks, threads
        u, v = rng.uniform(a, b, m), rng.uniform(c, d, m)
        big = s.evaluate(u, v)
        sel = rng.choice(m, 300, replace=False)
        assert np.array_equal(big[sel], s.evaluate(u[sel], v[sel]))
        assert np.array_equal(big[sel[:1]], s.evaluate(float(u[sel[0]]), float(v[sel[0]])))
        D = s.derivatives(u[: 5 * evaluator._CHUNK], v[: 5 * evaluator._CHUNK], 1)
        assert np.array_equal(D[:, :, sel[:50] % D.shape[2]],
                              s.derivatives(u[sel[:50] % D.shape[2]], v[sel[:50] % D.shape[2]], 1))


def test_curve_small_and_large_inputs_give_the_same_bits():
    rng = np.random.default_rng(5)
    for c in _curves()[:6] + _curves()[-2:]:
        a, b = c.domain
        t = rng.uniform(a, b, 100_000)
        big, dbig = c.evaluate(t), c.derivatives(t, 2)
        for i in rng.choice(t.size, 25, replace=False):
            assert np.array_equal(big[i], c.evaluate(t[i])[0])
            assert np.array_equal(dbig[:, i], c.derivatives([t[i]], 2)[:, 0])


def test_derivative_is_taken_from_the_right_at_a_c0_join():
    """The jump of the derivative at a knot of multiplicity p: from the right, as find_span."""
    P = np.array([[0, 0, 0], [1, 2, 0], [2, 2, 0], [3, 0, 0], [5, 1, 0]], dtype=float)
    c = cb.BSplineCurve(2, [0, 0, 0, 0.5, 0.5, 1, 1, 1], P)
    left = c.evaluate([0.5 - 1e-12], 1)[0]
    right = c.evaluate([0.5], 1)[0]
    np.testing.assert_allclose(right, (P[3] - P[2]) * 2 / 0.5, rtol=1e-12)
    np.testing.assert_allclose(left, (P[2] - P[1]) * 2 / 0.5, atol=1e-9)
    s = cb.BSplineSurface(2, 1, c.knots, [0, 0, 1, 1], np.stack([P, P + [0, 0, 1]], axis=1))
    np.testing.assert_allclose(s.evaluate([0.5], [0.3], 1, 0)[0], right, rtol=1e-12)
    # the uniform locator may put a breakpoint on either side; with derivatives it may not
    u = np.full(10 * evaluator._CHUNK, 0.5)
    assert np.array_equal(s.evaluate(u, np.full(u.size, 0.3), 1, 0)[:3],
                          np.repeat(s.evaluate([0.5], [0.3], 1, 0), 3, axis=0))


def test_derivative_poles_accept_a_jump():
    """Differencing a C0 spline twice meets a knot of multiplicity p + 1: that term is 0."""
    k = np.array([0, 0, 0, 0.5, 0.5, 1, 1, 1.0])
    P = np.arange(10.0).reshape(5, 2) ** 2
    k1, Q1 = evaluator.derivative_poles(k, 2, P)
    k2, Q2 = evaluator.derivative_poles(k1, 1, Q1)
    assert np.all(np.isfinite(Q2)) and np.array_equal(Q2[1], [0.0, 0.0])
    br, C = evaluator.power_table(k1, 1, Q1)  # a jump: two independent pieces
    assert br.tolist() == [0.0, 0.5, 1.0] and C.shape == (2, 2, 2)


def test_periodic_and_unclamped_curves_equal_their_clamped_form():
    rng = np.random.default_rng(9)
    c = random_curve(rng, 4, 13, periodic=True)
    o = c.clamped()
    a, b = c.domain
    t = np.linspace(a, b, 77)
    for k in range(5):
        ref = o.reference_derivatives(t, k)[k]
        assert np.abs(c.evaluate(t, k) - ref).max() <= 1e-11 * max(1.0, np.abs(ref).max())
    u = cb.BSplineCurve(3, [-3, -2, -1, 0, 1, 2, 3, 4], rng.normal(size=(4, 2)))  # unclamped
    t = np.linspace(0, 1, 11)
    np.testing.assert_allclose(u(t), u.clamped()(t), atol=1e-14)


def test_bad_parameters_still_raise():
    c = _curves()[1]
    a, b = c.domain
    with pytest.raises(cb.errors.ParameterError, match="outside the domain"):
        c.evaluate([b + 1.0])
    with pytest.raises(cb.errors.ParameterError, match="finite"):
        c.evaluate([np.nan])
    with pytest.raises(cb.errors.ParameterError, match="finite"):
        c.derivatives(np.nan, 1)
    with pytest.raises(cb.errors.ParameterError, match="derivative order"):
        c.evaluate([a], -1)
    s = _surfaces()[0]
    with pytest.raises(cb.errors.ParameterError, match="same length"):
        s.evaluate([0.1, 0.2], [0.1, 0.2, 0.3])
    assert c.evaluate([]).shape == (0, c.dim)


def test_stacked_rational_curves_are_their_own_evaluations():
    """evaluate_curves evaluates the rational curves of one space together in homogeneous
    coordinates: bit for bit the numbers of each curve's own derivatives (and of evaluate at
    order 0), the weight function the last homogeneous column."""
    from cadblend.nurbs.stacked import evaluate_curves, homogeneous_tables

    rng = np.random.default_rng(7)
    knots = np.array([0, 0, 0, 0, 0.3, 0.55, 1, 1, 1, 1.0])
    curves = [cb.BSplineCurve(3, knots, rng.normal(size=(6, 3)), rng.uniform(0.5, 2.0, 6))
              for _ in range(4)]
    curves.append(cb.BSplineCurve(3, knots, rng.normal(size=(6, 3))))  # non-rational
    t = np.linspace(0.0, 1.0, 17)
    D = evaluate_curves(curves, t, 3)
    for c, d in zip(curves[:4], D[:4], strict=True):
        assert np.array_equal(d, c.derivatives(t, 3))
    scale = np.max(np.abs(D[4]), axis=(1, 2), keepdims=True)
    assert np.max(np.abs(D[4] - curves[4].derivatives(t, 3)) / scale) < 1e-13
    P = evaluate_curves(curves, t)[:, 0]
    for c, p in zip(curves, P, strict=True):
        assert np.array_equal(p, c.evaluate(t))
    H = homogeneous_tables(curves[:4], t, 1)
    assert H.shape == (2, t.size, 4, 4)
    for i, c in enumerate(curves[:4]):
        w = cb.BSplineCurve(3, knots, c.weights[:, None]).evaluate(t)[:, 0]
        assert np.array_equal(H[0, :, i, -1], w)
