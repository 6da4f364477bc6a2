"""B-function-blended Coons patches: (9.38) with (1 - B, B) for a B-function B (Lakså Ch. 7)."""

from __future__ import annotations

import numpy as np
import pytest

import cadblend as cb
from tests.test_coons import grid, loop_curves

BF = cb.bfunctions


def formula(curves, bu, bv, u, v):
    """(1-B(u)) c0(v) + B(u) c1(v) + (1-B(v)) g0(u) + B(v) g1(u) - corner terms, written out."""
    k = [c.reparametrize() for c in curves]
    g0, c1, g1, c0 = k[0], k[1], k[2].reversed(), k[3].reversed()
    Bu, Bv = bu(u)[:, None], bv(v)[:, None]
    P00, P10 = g0(np.array([0.0, 1.0]))
    P01, P11 = g1(np.array([0.0, 1.0]))
    return ((1 - Bu) * c0(v) + Bu * c1(v) + (1 - Bv) * g0(u) + Bv * g1(u)
            - ((1 - Bu) * (1 - Bv) * P00 + Bu * (1 - Bv) * P10 + (1 - Bu) * Bv * P01
               + Bu * Bv * P11))


@pytest.mark.parametrize("rational", [False, True])
@pytest.mark.parametrize("bf", [BF.beta(1, 1), BF.beta(2, 3), BF.rb(1, 1), BF.rb(2, 1),
                                BF.rmu(1, 2, 0.3)], ids=lambda b: b.name)
def test_polynomial_and_rational_bfunctions_are_exact(bf, rational):
    rng = np.random.default_rng(1)
    k = loop_curves(rng, rational)
    s = cb.coons(*k, blend=bf)
    size = s.size()
    assert s.fidelity.exact and s.fidelity.max_deviation <= 1e-12 * size
    assert s.is_rational == (rational or bf.representation.kind == "rational")
    if not rational and bf.representation.kind == "polynomial":
        # "exact with raised degree": max(curve degree, Bernstein degree of B)
        assert s.degree_u == max(bf.representation.degree, max(c.degree for c in k[::2]))
    u, v = rng.uniform(0, 1, 200), rng.uniform(0, 1, 200)
    assert np.abs(s(u, v) - formula(k, bf, bf, u, v)).max() <= 1e-12 * size
    t = np.linspace(0, 1, 201)
    on = [c.reparametrize() for c in k]
    assert np.abs(s(t, 0 * t) - on[0](t)).max() <= 1e-12 * size
    assert np.abs(s(0 * t, t) - on[3].reversed()(t)).max() <= 1e-12 * size


def test_beta00_is_the_bilinear_patch_and_order_one_cross_derivative():
    rng = np.random.default_rng(2)
    k = loop_curves(rng)
    u, v = grid()
    lin = cb.coons(*k)
    assert np.abs(cb.coons(*k, blend=BF.beta(0, 0))(u, v) - lin(u, v)).max() <= 1e-12 * lin.size()
    # order >= 1: S_u(0, v) = (1 - B(v)) g0'(0) + B(v) g1'(0)
    bf = BF.beta(1, 1)
    s = cb.coons(*k, blend=bf)
    g0, g1 = k[0].reparametrize(), k[2].reversed().reparametrize()
    t = np.linspace(0, 1, 101)
    want = (1 - bf(t))[:, None] * g0.evaluate(np.zeros(1), 1) + bf(t)[:, None] * g1.evaluate(
        np.zeros(1), 1)
    got = s.evaluate(0 * t, t, du=1)
    assert np.abs(got - want).max() <= 1e-11 * np.abs(want).max()


def test_pair_of_bfunctions():
    rng = np.random.default_rng(3)
    k = loop_curves(rng)
    s = cb.coons(*k, blend=(BF.beta(2, 2), BF.rb(1, 2)))
    u, v = rng.uniform(0, 1, 100), rng.uniform(0, 1, 100)
    assert s.fidelity.exact
    ref = formula(k, BF.beta(2, 2), BF.rb(1, 2), u, v)
    assert np.abs(s(u, v) - ref).max() <= 1e-12 * s.size()


@pytest.mark.parametrize("bf", [BF.trig(1), BF.trig(2), BF.erb(), BF.fabius()],
                         ids=lambda b: b.name)
def test_transcendental_bfunctions_are_approximated_with_measured_deviation(bf):
    rng = np.random.default_rng(4)
    k = loop_curves(rng)
    s = cb.coons(*k, blend=bf)
    fid = s.fidelity
    assert not fid.exact and "no exact representation" in fid.note
    assert 0 < fid.max_deviation <= 1e-6  # fit_tol defaults to tolerance.gap
    # measured independently against the formula with the true B-function
    u, v = rng.uniform(0, 1, 300), rng.uniform(0, 1, 300)
    dev = np.abs(s(u, v) - formula(k, bf, bf, u, v)).max()
    assert dev <= fid.max_deviation * 1.5
    # the fitted blend keeps B(0) = 0 and B(1) = 1 exactly: boundaries still to round-off
    t = np.linspace(0, 1, 201)
    assert np.abs(s(t, 0 * t) - k[0].reparametrize()(t)).max() <= 1e-12 * s.size()
    coarse = cb.coons(*k, blend=bf, fit_tol=1e-3)
    assert coarse.fidelity.max_deviation <= 1e-3 and coarse.nu <= s.nu


def test_exact_true_refuses_transcendental_and_bad_blend():
    rng = np.random.default_rng(5)
    k = loop_curves(rng)
    with pytest.raises(cb.ExactnessError, match=r"trig\(1\) has no exact .*trigonometric"):
        cb.coons(*k, blend=BF.trig(1), exact=True)
    with pytest.raises(cb.ExactnessError, match="expo-rational"):
        cb.coons(*k, blend=BF.erb(), exact=True)
    assert cb.coons(*k, blend=BF.beta(1, 2), exact=True).fidelity.exact
    with pytest.raises(cb.InputError, match="blend must be a B-function"):
        cb.coons(*k, blend=lambda t: t)
    with pytest.raises(cb.InputError, match="pair"):
        cb.coons(*k, blend=(BF.beta(1, 1),) * 3)
