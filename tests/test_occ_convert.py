"""cadblend.occ.convert: exact round trips, the periodic mapping, bad input, reading OCC curves."""

from __future__ import annotations

import math
import types

import numpy as np
import pytest

pytestmark = pytest.mark.occ

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from OCP.BRepAdaptor import BRepAdaptor_Curve  # noqa: E402
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeWire  # noqa: E402
from OCP.ElCLib import ElCLib  # noqa: E402
from OCP.Geom import (  # noqa: E402
    Geom_BezierCurve,
    Geom_BSplineCurve,
    Geom_Circle,
    Geom_Ellipse,
    Geom_Hyperbola,
    Geom_Line,
    Geom_OffsetCurve,
    Geom_Parabola,
    Geom_TrimmedCurve,
)
from OCP.Geom2d import Geom2d_BSplineCurve  # noqa: E402
from OCP.gp import gp_Ax1, gp_Ax2, gp_Dir, gp_Pnt, gp_Trsf, gp_Vec  # noqa: E402
from OCP.TopLoc import TopLoc_Location  # noqa: E402

import cadblend as cb  # noqa: E402
from cadblend import errors  # noqa: E402
from cadblend.occ import compat, convert  # noqa: E402
from cadblend.occ.convert import curve_from, curves_from, from_geom, surface_from, to_geom  # noqa: E402

REL = 1e-12


# ----------------------------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------------------------


def occ_points(g, t):
    return np.array([[q.X(), q.Y(), q.Z()] for q in (g.Value(float(x)) for x in t)])


def occ_surface_points(g, u, v):
    return np.array([[q.X(), q.Y(), q.Z()] for q in
                     (g.Value(float(a), float(b)) for a, b in zip(u, v, strict=True))])


def periodic_knots(rng, p, mults, a_off=0):
    """Full periodic knot vector for distinct knots with the given multiplicities per period;
    the first copy of t_p sits at index p - a_off."""
    mults = np.asarray(mults)
    m = int(mults.sum())
    ks = np.cumsum(np.r_[rng.uniform(-1, 1), rng.uniform(0.2, 1.0, len(mults))])
    block = np.repeat(ks[:-1], mults)
    T = ks[-1] - ks[0]
    n = m + p
    j = np.arange(n + p + 1) - p + a_off
    return block[j % m] + T * (j // m), n, m


def random_curve(rng, p, kind, rational, dim=3):
    if kind == "periodic":
        while True:
            mults = rng.integers(1, p + 1, int(rng.integers(1, 7)))
            if mults.sum() >= max(2, p):
                break
        t, n, m = periodic_knots(rng, p, mults)
        idx = np.arange(n) % m
        P = rng.normal(size=(m, dim))[idx]
        w = rng.uniform(0.3, 3.0, m)[idx] if rational else None
        return cb.BSplineCurve(p, t, P, w, periodic=True)
    n = int(rng.integers(p + 1, p + 9))
    inner = np.sort(rng.uniform(0, 1, n - p - 1))
    if p >= 2 and rng.random() < 0.3 and len(inner) > 1:  # a repeated interior knot
        inner[1] = inner[0]
    if kind == "clamped":
        t = np.r_[np.zeros(p + 1), inner, np.ones(p + 1)]
    else:  # unclamped
        t = np.sort(np.r_[rng.uniform(-1, 0, p), [0.0], inner, [1.0], rng.uniform(1, 2, p)])
    P = rng.normal(size=(n, dim)) * 10
    w = rng.uniform(0.3, 3.0, n) if rational else None
    return cb.BSplineCurve(p, t, P, w)


def assert_same_curve(a, b, knot_tol=1e-15):
    assert a.degree == b.degree
    assert a.periodic == b.periodic
    assert a.knots.shape == b.knots.shape
    assert np.max(np.abs(a.knots - b.knots)) <= knot_tol * max(1.0, np.max(np.abs(a.knots)))
    assert np.array_equal(a.poles, b.poles)
    if a.weights is None:
        assert b.weights is None
    else:
        assert np.array_equal(a.weights, b.weights)


def assert_occ_matches(c, g, n=57):
    lo, hi = c.domain
    t = np.linspace(lo, hi, n)
    ours = c.evaluate(t)
    if ours.shape[1] == 2:
        ours = np.c_[ours, np.zeros(len(t))]
    scale = max(1.0, float(np.max(np.abs(c.poles))))
    err = np.max(np.abs(ours - occ_points(g, t)))
    assert err <= REL * scale, err


# ----------------------------------------------------------------------------------------------
# compat
# ----------------------------------------------------------------------------------------------


def test_compat_arrays_and_casts():
    a = compat.array1_real([0.5, 1.5, 2.5])
    assert (a.Lower(), a.Upper(), a.Value(2)) == (1, 3, 1.5)
    p = compat.array2_pnt(np.arange(12.0).reshape(2, 2, 3))
    assert p.Value(2, 1).Z() == 8.0
    p2 = compat.array1_pnt(np.array([[1.0, 2.0]]))
    assert p2.Value(1).Z() == 0.0
    e = BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(1, 0, 0)).Edge()
    moved = e.Moved(TopLoc_Location(gp_Trsf()))  # comes back as a plain TopoDS_Shape
    assert type(compat.downcast(moved)).__name__ == "TopoDS_Edge"
    assert compat.static(convert.BRep_Tool, "Range")(e) == (0.0, 1.0)
    assert compat.HAS_COLLECTIONS == (compat.Array1OfReal.__module__.endswith("collections"))


# ----------------------------------------------------------------------------------------------
# round trips
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["clamped", "unclamped", "periodic"])
@pytest.mark.parametrize("rational", [False, True])
def test_curve_round_trip_seeded(kind, rational):
    rng = np.random.default_rng(100 + 7 * rational + len(kind))
    for _ in range(12):
        p = int(rng.integers(1, 7))
        c = random_curve(rng, p, kind, rational)
        g = to_geom(c)
        assert g.Degree() == p and g.IsPeriodic() == (kind == "periodic")
        assert g.IsRational() == rational
        assert_occ_matches(c, g)
        back = from_geom(g)
        assert isinstance(back, cb.BSplineCurve)
        assert back.fidelity.exact and back.fidelity.max_deviation == 0.0
        assert_same_curve(c, back)
        # and OCC -> ours -> OCC gives OCC's own arrays back
        g2 = to_geom(back)
        assert [g2.Knot(i) for i in range(1, g2.NbKnots() + 1)] == \
            [g.Knot(i) for i in range(1, g.NbKnots() + 1)]
        assert [g2.Multiplicity(i) for i in range(1, g2.NbKnots() + 1)] == \
            [g.Multiplicity(i) for i in range(1, g.NbKnots() + 1)]
        assert all(g2.Pole(i).IsEqual(g.Pole(i), 0.0) for i in range(1, g.NbPoles() + 1))


def test_curve_2d_gets_z_zero_and_geom2d_reads_2d():
    rng = np.random.default_rng(1)
    c = random_curve(rng, 3, "clamped", True, dim=2)
    g = to_geom(c)
    assert all(g.Pole(i).Z() == 0.0 for i in range(1, g.NbPoles() + 1))
    assert_occ_matches(c, g)
    vals, counts = np.unique(c.knots, return_counts=True)
    g2 = Geom2d_BSplineCurve(compat.array1_pnt2d(c.poles), compat.array1_real(c.weights),
                             compat.array1_real(vals), compat.array1_int(counts), 3)
    back = from_geom(g2)
    assert back.dim == 2
    assert_same_curve(c, back)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    p=st.integers(1, 8),
    kind=st.sampled_from(["clamped", "unclamped", "periodic"]),
    rational=st.booleans(),
    seed=st.integers(0, 2**32 - 1),
)
def test_curve_round_trip_hypothesis(p, kind, rational, seed):
    c = random_curve(np.random.default_rng(seed), p, kind, rational)
    g = to_geom(c)
    assert_occ_matches(c, g, n=21)
    assert_same_curve(c, from_geom(g))


def random_surface(rng, pu, pv, per_u, per_v, rational):
    def kv(p, per):
        if per:
            while True:
                mults = rng.integers(1, p + 1, int(rng.integers(1, 5)))
                if mults.sum() >= max(2, p):
                    break
            return periodic_knots(rng, p, mults)
        n = int(rng.integers(p + 1, p + 5))
        t = np.r_[np.zeros(p + 1), np.sort(rng.uniform(0, 1, n - p - 1)), np.ones(p + 1)]
        return t, n, n

    tu, nu, mu = kv(pu, per_u)
    tv, nv, mv = kv(pv, per_v)
    iu, iv = np.arange(nu) % mu, np.arange(nv) % mv
    P = rng.normal(size=(mu, mv, 3))[iu][:, iv] * 5
    w = rng.uniform(0.3, 3.0, (mu, mv))[iu][:, iv] if rational else None
    return cb.BSplineSurface(pu, pv, tu, tv, P, w, per_u, per_v)


def assert_same_surface(a, b):
    assert (a.degree_u, a.degree_v, a.periodic_u, a.periodic_v) == \
        (b.degree_u, b.degree_v, b.periodic_u, b.periodic_v)
    for ka, kb in ((a.knots_u, b.knots_u), (a.knots_v, b.knots_v)):
        assert ka.shape == kb.shape and np.max(np.abs(ka - kb)) <= 1e-15 * max(1, np.abs(ka).max())
    assert np.array_equal(a.poles, b.poles)
    assert (a.weights is None and b.weights is None) or np.array_equal(a.weights, b.weights)


@pytest.mark.parametrize("per_u,per_v", [(False, False), (True, False), (False, True),
                                         (True, True)])
@pytest.mark.parametrize("rational", [False, True])
def test_surface_round_trip_seeded(per_u, per_v, rational):
    rng = np.random.default_rng(7 + 2 * per_u + 3 * per_v + 5 * rational)
    for _ in range(5):
        pu, pv = (int(x) for x in rng.integers(1, 5, 2))
        s = random_surface(rng, pu, pv, per_u, per_v, rational)
        g = to_geom(s)
        assert (g.IsUPeriodic(), g.IsVPeriodic()) == (per_u, per_v)
        (u0, u1), (v0, v1) = s.domain
        u, v = rng.uniform(u0, u1, 40), rng.uniform(v0, v1, 40)
        err = np.max(np.abs(s.evaluate(u, v) - occ_surface_points(g, u, v)))
        assert err <= REL * max(1.0, np.abs(s.poles).max())
        back = from_geom(g)
        assert isinstance(back, cb.BSplineSurface)
        assert_same_surface(s, back)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(pu=st.integers(1, 5), pv=st.integers(1, 5), per_u=st.booleans(), per_v=st.booleans(),
       rational=st.booleans(), seed=st.integers(0, 2**32 - 1))
def test_surface_round_trip_hypothesis(pu, pv, per_u, per_v, rational, seed):
    rng = np.random.default_rng(seed)
    s = random_surface(rng, pu, pv, per_u, per_v, rational)
    back = from_geom(to_geom(s))
    assert_same_surface(s, back)


# ----------------------------------------------------------------------------------------------
# the periodic mapping, proved by evaluation
# ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize("p,mults", [(3, [1, 1, 1, 1, 1]), (3, [2, 1, 2, 1]), (2, [2, 1, 1]),
                                     (3, [3, 1]), (4, [2, 2, 1]), (1, [1, 1, 1])])
def test_periodic_mapping_from_occ(p, mults):
    """OCC periodic curve with poles P_1..P_m: cadblend's Q_i = P_{((i - (r_1 - 1)) mod m) + 1},
    knots t_i = E(i - p) with E the periodic extension of OCC's flat knots (first copy of k_1 at
    index p)."""
    rng = np.random.default_rng(sum(mults) + 10 * p)
    m = sum(mults)
    knots = np.cumsum(np.r_[0.25, rng.uniform(0.5, 1.5, len(mults))])
    occ_mults = [*mults, mults[0]]
    P = rng.normal(size=(m, 3))
    g = Geom_BSplineCurve(compat.array1_pnt(P), compat.array1_real(knots),
                          compat.array1_int(occ_mults), p, True)
    c = from_geom(g)
    r1 = mults[0]
    expected_idx = (np.arange(m + p) - (r1 - 1)) % m
    assert np.array_equal(c.poles, P[expected_idx])
    assert c.knots[p] == knots[0] and c.knots[m + p] == knots[-1]
    if r1 > 1:
        assert c.knots[p + r1 - 1] == knots[0] and c.knots[p - 1] < knots[0]
    assert c.domain == (knots[0], knots[-1])
    assert_occ_matches(c, g)
    # evaluation across the seam, outside the domain, wraps in both
    t = np.array([knots[0] - 0.1, knots[-1] + 0.3])
    assert np.max(np.abs(c.evaluate(t) - occ_points(g, t))) <= 1e-12 * max(1, np.abs(P).max())


@pytest.mark.parametrize("a_off", [1, 2])
def test_periodic_non_canonical_layout(a_off):
    """A knot vector whose first copy of t_p sits before index p is the same curve; to_geom
    rotates the poles accordingly, from_geom gives the canonical layout of the same curve."""
    rng = np.random.default_rng(a_off)
    p, mults = 3, [3, 1, 2, 1]
    t, n, m = periodic_knots(rng, p, mults, a_off=a_off)
    idx = np.arange(n) % m
    c = cb.BSplineCurve(p, t, rng.normal(size=(m, 3))[idx], rng.uniform(0.5, 2, m)[idx], True)
    g = to_geom(c)
    assert_occ_matches(c, g)
    back = from_geom(g)
    assert back.domain == c.domain
    tt = np.linspace(*c.domain, 31)
    assert np.max(np.abs(back.evaluate(tt) - c.evaluate(tt))) <= 1e-12 * 10
    assert back.knots[p - 1] < back.knots[p]  # canonical: first copy of t_p at index p


def test_occ_native_geometry_round_trip():
    """OCC-built splines (circle conversion: periodic rational; interpolation) survive
    from_geom -> to_geom unchanged."""
    circ = Geom_Circle(gp_Ax2(gp_Pnt(1, 2, 3), gp_Dir(0, 1, 1)), 2.5)
    g = convert.GeomConvert.CurveToBSplineCurve_s(circ)
    assert g.IsPeriodic() and g.IsRational()
    c = from_geom(g)
    assert c.periodic and c.is_rational
    g2 = to_geom(c)
    assert g2.NbPoles() == g.NbPoles() and g2.IsPeriodic()
    for i in range(1, g.NbPoles() + 1):
        assert g2.Pole(i).IsEqual(g.Pole(i), 0.0) and g2.Weight(i) == g.Weight(i)
    assert_occ_matches(c, g)
    r = np.linalg.norm(c.evaluate(np.linspace(*c.domain, 50)) - [1, 2, 3], axis=1)
    assert np.max(np.abs(r - 2.5)) < 1e-14 * 10


def test_to_geom_passes_occ_through_and_rejects_junk():
    g = to_geom(cb.BSplineCurve(1, [0, 0, 1, 1], [[0, 0, 0], [1, 1, 1]]))
    assert to_geom(g) is g
    with pytest.raises(errors.InputError):
        to_geom(object())
    with pytest.raises(errors.InputError):
        from_geom("not geometry")


# ----------------------------------------------------------------------------------------------
# bad input is stopped in numpy, before OCC is called
# ----------------------------------------------------------------------------------------------


@pytest.fixture()
def occ_forbidden(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("OCC was called with invalid data")

    # everything that would construct OCC geometry from the arrays
    monkeypatch.setattr(convert, "_curve_to_geom", boom)
    monkeypatch.setattr(convert, "_surface_to_geom", boom)


def fake_curve(**kw):
    base = dict(degree=3, knots=[0, 0, 0, 0, 1, 1, 1, 1], poles=np.eye(4, 3), weights=None,
                periodic=False)
    base.update(kw)
    return types.SimpleNamespace(**base)


@pytest.mark.parametrize(
    "kw,exc,text",
    [
        (dict(poles=np.array([[0, 0, 0], [1, np.nan, 0], [2, 0, 0], [3, 0, 0]])),
         errors.PoleError, "pole 1"),
        (dict(poles=np.array([[0, 0, 0], [1, np.inf, 0], [2, 0, 0], [3, 0, 0]])),
         errors.PoleError, "finite"),
        (dict(weights=[1, 0, 1, 1]), errors.WeightError, "weight 1"),
        (dict(weights=[1, -2, 1, 1]), errors.WeightError, "strictly positive"),
        (dict(weights=[1, np.nan, 1, 1]), errors.WeightError, "weight 1"),
        (dict(weights=[1, 1, 1]), errors.WeightError, "shape"),
        (dict(degree=26, knots=[0] * 27 + [1] * 27, poles=np.zeros((27, 3))),
         errors.DegreeError, "25"),
        (dict(degree=0), errors.DegreeError, "at least 1"),
        (dict(degree=2.5), errors.DegreeError, "integer"),
        (dict(knots=[0, 0, 0, 1, 1, 1, 1]), errors.KnotVectorError, "= 8"),
        (dict(knots=[0, 0, 0, 0, 1, 1, 0.5, 1]), errors.KnotVectorError, "decrease"),
        (dict(knots=[0, 0, 0, 0, 1, 1, 1, np.nan]), errors.KnotVectorError, "finite"),
        (dict(knots=[0, 0, 0, 0, 0.5, 0.5, 0.5, 0.5, 1, 1, 1, 1], poles=np.eye(8, 3)),
         errors.KnotVectorError, "multiplicity 4"),
        (dict(knots=[0, 0, 0, 0, 0, 1, 1, 1]), errors.KnotVectorError, "empty domain"),
        (dict(degree=1, knots=[0, 0, 0.5, 0.5, 1, 1][:5] + [1], poles=np.eye(4, 3)[:4]),
         errors.KnotVectorError, "multiplicity"),
        (dict(knots=[0, 0, 0, 0, 1, 1 + 1e-14, 1 + 1e-14, 1 + 1e-14]), errors.KnotVectorError,
         "knot tolerance"),
        (dict(poles=np.zeros((4, 4))), errors.PoleError, "dimension 4"),
        (dict(poles=np.zeros((2, 3)), knots=[0, 0, 0, 0, 1, 1]), errors.PoleError, "at least 4"),
    ],
)
def test_bad_curves_rejected_before_occ(occ_forbidden, kw, exc, text):
    with pytest.raises(exc, match=text):
        to_geom(fake_curve(**kw))


def test_bad_periodic_rejected_before_occ(occ_forbidden):
    rng = np.random.default_rng(0)
    t, n, m = periodic_knots(rng, 3, [1, 1, 1, 1, 1])
    P = rng.normal(size=(m, 3))[np.arange(n) % m]
    bad = P.copy()
    bad[-1] += 1e-3  # the wrap is broken
    with pytest.raises(errors.PoleError, match="repeats its first 3 poles"):
        to_geom(fake_curve(knots=t, poles=bad, periodic=True))
    t2 = t.copy()
    t2[-1] += 0.01  # the knots do not repeat with the period
    with pytest.raises(errors.KnotVectorError, match="period"):
        to_geom(fake_curve(knots=t2, poles=P, periodic=True))
    # fewer distinct poles than the degree: OCC evaluates these wrongly (measured)
    t3, n3, m3 = periodic_knots(rng, 4, [1, 1])
    P3 = rng.normal(size=(m3, 3))[np.arange(n3) % m3]
    with pytest.raises(errors.KnotVectorError, match="at least 4 distinct poles"):
        to_geom(fake_curve(degree=4, knots=t3, poles=P3, periodic=True))


def test_bad_surface_rejected_before_occ(occ_forbidden):
    good = dict(degree_u=1, degree_v=1, knots_u=[0, 0, 1, 1], knots_v=[0, 0, 1, 1],
                poles=np.zeros((2, 2, 3)), weights=None)
    P = np.zeros((2, 2, 3))
    P[1, 0, 2] = np.nan
    with pytest.raises(errors.PoleError, match=r"pole \(1, 0\)"):
        to_geom(types.SimpleNamespace(**{**good, "poles": P}))
    with pytest.raises(errors.WeightError, match=r"weight \(0, 1\)"):
        to_geom(types.SimpleNamespace(**{**good, "weights": [[1, -1], [1, 1]]}))
    with pytest.raises(errors.DegreeError, match="25"):
        to_geom(types.SimpleNamespace(**{**good, "degree_v": 30}))
    with pytest.raises(errors.KnotVectorError, match="= 4"):
        to_geom(types.SimpleNamespace(**{**good, "knots_u": [0, 1, 1]}))


def test_cadblend_errors_are_cadblend_errors():
    with pytest.raises(errors.CadblendError):
        to_geom(fake_curve(weights=[1, 0, 1, 1]))


# ----------------------------------------------------------------------------------------------
# reading Geom curves
# ----------------------------------------------------------------------------------------------


def test_curve_from_geom_line_needs_range():
    line = Geom_Line(gp_Pnt(1, 2, 3), gp_Dir(1, 1, 0))
    with pytest.raises(errors.GeometryError, match="unbounded"):
        curve_from(line)
    c = curve_from(line, t0=-1.0, t1=2.5)
    assert c.degree == 1 and c.domain == (-1.0, 2.5)
    t = np.linspace(-1, 2.5, 9)
    assert np.max(np.abs(c.evaluate(t) - occ_points(line, t))) <= 1e-14


def test_curve_from_conics_are_exact_rational():
    circ = Geom_Circle(gp_Ax2(gp_Pnt(0, 0, 1), gp_Dir(0, 0, 1)), 3.0)
    full = curve_from(circ)
    assert full.periodic and full.is_rational
    arc = curve_from(Geom_TrimmedCurve(circ, 0.5, 2.0))
    assert not arc.periodic and arc.domain == (0.5, 2.0)
    for c in (full, arc):
        q = c.evaluate(np.linspace(*c.domain, 101))
        assert np.max(np.abs(np.hypot(q[:, 0], q[:, 1]) - 3.0)) < 1e-14 * 3
        assert np.all(q[:, 2] == 1.0)
    e = Geom_Ellipse(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 4.0, 1.5)
    tc = Geom_TrimmedCurve(e, -1.0, 1.0)  # OCC moves the range into [0, 2 pi): [2 pi - 1, ...]
    c = curve_from(tc)
    assert c.domain == pytest.approx((tc.FirstParameter(), tc.LastParameter()), abs=1e-15)
    q = c.evaluate(np.linspace(*c.domain, 50))
    assert np.max(np.abs((q[:, 0] / 4) ** 2 + (q[:, 1] / 1.5) ** 2 - 1)) < 1e-14 * 10
    ends = c.evaluate(np.array(c.domain))
    assert np.allclose(ends, occ_points(e, [-1.0, 1.0]), atol=1e-14, rtol=0)
    ax = gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1))
    q = curve_from(Geom_TrimmedCurve(Geom_Parabola(ax, 1.5), -1.0, 1.2)).evaluate(
        np.linspace(-1.0, 1.2, 50))
    assert np.max(np.abs(q[:, 1] ** 2 - 6.0 * q[:, 0])) < 1e-14 * 10
    h = curve_from(Geom_TrimmedCurve(Geom_Hyperbola(ax, 3.0, 2.0), -1.0, 1.2))
    q = h.evaluate(np.linspace(*h.domain, 50))
    assert h.is_rational and np.max(np.abs((q[:, 0] / 3) ** 2 - (q[:, 1] / 2) ** 2 - 1)) < 1e-13


def test_curve_from_bezier_and_trimmed_bspline():
    P = np.array([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], float)
    bz = Geom_BezierCurve(compat.array1_pnt(P))
    c = curve_from(bz)
    assert c.degree == 3 and np.array_equal(c.poles, P)
    bs = to_geom(cb.BSplineCurve(3, [0, 0, 0, 0, 0.4, 1, 1, 1, 1],
                                 np.r_[P, [[5, 1, 1]]]))
    part = curve_from(Geom_TrimmedCurve(bs, 0.2, 0.7))
    assert part.domain == (0.2, 0.7)
    t = np.linspace(0.2, 0.7, 21)
    assert np.max(np.abs(part.evaluate(t) - occ_points(bs, t))) <= 1e-14 * 10


def test_offset_curves_exact_for_circles_else_refused():
    circ = Geom_Circle(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 2.0)
    off = Geom_OffsetCurve(circ, 0.5, gp_Dir(0, 0, 1))
    c = curve_from(off)
    q = c.evaluate(np.linspace(*c.domain, 40))
    assert np.max(np.abs(np.hypot(q[:, 0], q[:, 1]) - 2.5)) < 1e-13
    assert c.fidelity.exact
    bs = to_geom(cb.BSplineCurve(3, [0, 0, 0, 0, 1, 1, 1, 1],
                                 [[0, 0, 0], [1, 2, 0], [3, 2, 0], [4, 0, 0]]))
    off2 = Geom_OffsetCurve(bs, 0.3, gp_Dir(0, 0, 1))
    with pytest.raises(errors.ExactnessError, match="exact=False"):
        curve_from(off2)
    approx = curve_from(off2, exact=False)
    assert not approx.fidelity.exact
    assert 0 < approx.fidelity.max_deviation < 1e-3


# ----------------------------------------------------------------------------------------------
# reading edges and wires (raw TopoDS; the CadQuery/build123d versions follow)
# ----------------------------------------------------------------------------------------------


def check_edge(edge_like, n=41):
    """curve_from(edge) against BRepAdaptor_Curve of the same edge (location included;
    orientation applied by hand since the adaptor ignores it)."""
    edge = compat.unwrap(edge_like)
    ad = BRepAdaptor_Curve(edge)
    f, l_ = ad.FirstParameter(), ad.LastParameter()
    c = curve_from(edge_like)
    rev = edge.Orientation() == convert.TopAbs_REVERSED
    t = np.linspace(*c.domain, n)
    ours = c.evaluate(t)
    kind = type(BRepAdaptor_Curve(edge).Curve().Curve()).__name__
    scale = max(1.0, np.abs(ours).max())
    if ad.GetType().name.endswith("Circle"):
        circ = ad.Circle()
        u = np.array([ElCLib.Parameter_s(circ, gp_Pnt(*q)) for q in ours])
        u = np.where(u < f - 1e-9, u + 2 * math.pi, u)
        ref = occ_points(ad, u)
        assert np.all(np.diff(u) < 0) if rev else np.all(np.diff(u) > 0)
        ends = occ_points(ad, [l_, f] if rev else [f, l_])
        assert np.max(np.abs(ours[[0, -1]] - ends)) <= REL * scale
    else:
        assert c.domain == pytest.approx((f, l_), abs=1e-15)
        ref = occ_points(ad, (f + l_ - t) if rev else t)
    err = np.max(np.abs(ours - ref))
    assert err <= REL * scale, (kind, err)
    return c


def _spline_edge():
    P = np.array([[0, 0, 0], [1, 2, 0], [2, -1, 1], [4, 1, 0], [5, 0, 2]], float)
    g = to_geom(cb.BSplineCurve(3, [0, 0, 0, 0, 0.5, 1, 1, 1, 1], P))
    return BRepBuilderAPI_MakeEdge(g, 0.1, 0.9).Edge()  # a sub-range: trimmed on reading


def _moved(shape, dx=(1.0, -2.0, 3.0), rot=0.7):
    tr = gp_Trsf()
    tr.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(1, 1, 0)), rot)
    tr2 = gp_Trsf()
    tr2.SetTranslation(gp_Vec(*dx))
    return compat.downcast(shape.Moved(TopLoc_Location(tr2.Multiplied(tr))))


def test_raw_edges_line_arc_spline_reversed_moved():
    line = BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(3, 1, 2)).Edge()
    circ = Geom_Circle(gp_Ax2(gp_Pnt(1, 1, 0), gp_Dir(0, 0, 1)), 2.0)
    arc = BRepBuilderAPI_MakeEdge(circ, 0.3, 2.5).Edge()
    spline = _spline_edge()
    for e in (line, arc, spline):
        check_edge(e)
        check_edge(compat.downcast(e.Reversed()))
        check_edge(_moved(e))
        check_edge(compat.downcast(_moved(e).Reversed()))
    c = check_edge(spline)
    assert c.domain == (0.1, 0.9)


def test_periodic_bspline_edges_full_and_across_the_seam():
    circ = Geom_Circle(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 2.0)
    g = convert.GeomConvert.CurveToBSplineCurve_s(circ)  # periodic rational, [0, 2 pi]
    g.Translate(gp_Vec(0, 0, 0.5))
    full = BRepBuilderAPI_MakeEdge(g).Edge()
    c = check_edge(full)
    assert c.periodic  # the whole periodic curve stays periodic
    seam = BRepBuilderAPI_MakeEdge(g, -1.0, 1.0).Edge()  # crosses the seam at 0
    f, l_ = convert.BRep_Tool.Range_s(seam)
    c2 = check_edge(seam)
    assert not c2.periodic and c2.domain == pytest.approx((f, l_), abs=1e-15)
    check_edge(compat.downcast(_moved(seam).Reversed()))


def test_wire_in_order_and_joined():
    pts = [gp_Pnt(0, 0, 0), gp_Pnt(4, 0, 0)]
    e1 = BRepBuilderAPI_MakeEdge(pts[0], pts[1]).Edge()
    circ = Geom_Circle(gp_Ax2(gp_Pnt(4, 2, 0), gp_Dir(0, 0, 1)), 2.0)
    e2 = BRepBuilderAPI_MakeEdge(circ, -math.pi / 2, math.pi / 2).Edge()
    e3 = compat.downcast(BRepBuilderAPI_MakeEdge(gp_Pnt(0, 4, 0), gp_Pnt(4, 4, 0)).Edge()
                         .Reversed())  # runs (4,4) -> (0,4)
    mk = BRepBuilderAPI_MakeWire()
    for e in (e1, e2, e3):
        mk.Add(e)
    wire = mk.Wire()
    parts = curves_from(wire)
    assert len(parts) == 3
    starts = np.array([p.evaluate(np.array([p.domain[0]]))[0] for p in parts])
    ends = np.array([p.evaluate(np.array([p.domain[1]]))[0] for p in parts])
    assert np.allclose(starts, [[0, 0, 0], [4, 0, 0], [4, 4, 0]], atol=1e-14)
    assert np.allclose(ends, [[4, 0, 0], [4, 4, 0], [0, 4, 0]], atol=1e-14)
    joined = curve_from(wire)
    assert joined.fidelity.exact and joined.fidelity.max_deviation < 1e-12
    q = joined.evaluate(np.array(joined.domain))
    assert np.allclose(q, [[0, 0, 0], [0, 4, 0]], atol=1e-14)
    # every sample of each piece lies on the joined curve
    g = to_geom(joined)
    from OCP.GeomAPI import GeomAPI_ProjectPointOnCurve

    for p in parts:
        for x in p.evaluate(np.linspace(*p.domain, 9)):
            assert GeomAPI_ProjectPointOnCurve(gp_Pnt(*x), g).LowerDistance() < 1e-12
    # a reversed wire runs backwards
    back = curves_from(compat.downcast(wire.Reversed()))
    assert np.allclose(back[0].evaluate(np.array([back[0].domain[0]]))[0], [0, 4, 0], atol=1e-14)


def test_wire_gap_is_reported():
    e1 = BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(1, 0, 0)).Edge()
    e2 = BRepBuilderAPI_MakeEdge(gp_Pnt(1.1, 0, 0), gp_Pnt(2, 0, 0)).Edge()
    with pytest.raises(errors.CompatibilityError, match="gap of 0.1"):
        curve_from([e1, e2])
    assert len(curves_from([e1, e2])) == 2


def test_surface_from_faces_and_geom():
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder
    from OCP.TopAbs import TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer

    box = _moved(BRepPrimAPI_MakeBox(1, 2, 3).Shape())
    cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 2.0, 5.0).Shape()
    from OCP.BRepGProp import BRepGProp_Face
    from OCP.BRepTools import BRepTools

    for shape in (box, cyl):
        ex = TopExp_Explorer(shape, TopAbs_FACE)
        while ex.More():
            face = compat.as_face(ex.Current())
            ex.Next()
            s = surface_from(face)
            u0, u1, v0, v1 = BRepTools.UVBounds_s(face)
            # corners and the normal direction agree with the face
            props = BRepGProp_Face(face)
            uu, vv = 0.5 * (u0 + u1), 0.5 * (v0 + v1)
            pnt, nrm = gp_Pnt(), gp_Vec()
            props.Normal(uu, vv, pnt, nrm)  # oriented by the face orientation
            (a0, a1), (b0, b1) = s.domain
            mid = s.evaluate(np.array([0.5 * (a0 + a1)]), np.array([0.5 * (b0 + b1)]))[0]
            du = s.evaluate(np.array([0.5 * (a0 + a1)]), np.array([0.5 * (b0 + b1)]), du=1)[0]
            dv = s.evaluate(np.array([0.5 * (a0 + a1)]), np.array([0.5 * (b0 + b1)]), dv=1)[0]
            n = np.cross(du, dv)
            assert np.dot(n, [nrm.X(), nrm.Y(), nrm.Z()]) > 0
            if face_is_plane(face):
                assert np.allclose(mid, [pnt.X(), pnt.Y(), pnt.Z()], atol=1e-12)
    with pytest.raises(errors.GeometryError, match="unbounded"):
        from OCP.Geom import Geom_Plane

        surface_from(Geom_Plane(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)))


def face_is_plane(face):
    from OCP.BRep import BRep_Tool

    return type(BRep_Tool.Surface_s(face)).__name__ == "Geom_Plane"


def test_surface_from_bspline_face_is_identical():
    rng = np.random.default_rng(3)
    s = random_surface(rng, 3, 2, False, False, True)
    from cadblend.occ import to_face

    back = surface_from(to_face(s))
    assert_same_surface(s, back)
    assert surface_from(s) is s


# ----------------------------------------------------------------------------------------------
# CadQuery and build123d edges (each in its own venv)
# ----------------------------------------------------------------------------------------------


@pytest.mark.cadquery
def test_cadquery_edges():
    import cadquery as cq
    arc = cq.Edge.makeCircle(2.0, cq.Vector(1, 0, 0), cq.Vector(0, 0, 1), 30, 200)
    line = cq.Edge.makeLine(cq.Vector(0, 0, 0), cq.Vector(1, 2, 3))
    spline = cq.Edge.makeSpline([cq.Vector(0, 0, 0), cq.Vector(1, 1, 0), cq.Vector(2, 0, 1),
                                 cq.Vector(3, 1, 1)])
    loc = cq.Location(cq.Vector(1, 2, 3), cq.Vector(0, 1, 1), 35)
    for e in (arc, line, spline):
        check_edge(e)
        check_edge(e.moved(loc))
        rev = cq.Edge(compat.downcast(e.wrapped.Reversed()))
        check_edge(rev)
        check_edge(rev.moved(loc))
    wire = cq.Wire.assembleEdges([cq.Edge.makeLine(cq.Vector(0, 0, 0), cq.Vector(1, 0, 0)),
                                  cq.Edge.makeLine(cq.Vector(1, 0, 0), cq.Vector(1, 1, 0))])
    assert len(curves_from(wire)) == 2
    c = curve_from(cq.Workplane().rect(2, 3).val())
    assert c.is_closed()
    face = cq.Workplane().box(1, 2, 3).faces(">Z").val()
    s = surface_from(face)
    assert np.allclose(s.evaluate(np.array([s.domain[0][0]]), np.array([s.domain[1][0]]))[0, 2],
                       1.5)


@pytest.mark.build123d
def test_build123d_edges():
    import build123d as bd
    arc = bd.Edge.make_circle(2.0, bd.Plane.XY.offset(1), start_angle=30, end_angle=200)
    line = bd.Edge.make_line((0, 0, 0), (1, 2, 3))
    spline = bd.Edge.make_spline([(0, 0, 0), (1, 1, 0), (2, 0, 1), (3, 1, 1)])
    loc = bd.Location((1, 2, 3), (10, 20, 30))
    for e in (arc, line, spline):
        check_edge(e)
        check_edge(e.moved(loc))
        check_edge(e.reversed())
        check_edge(e.reversed().moved(loc))
    wire = bd.Wire([bd.Edge.make_line((0, 0, 0), (1, 0, 0)), bd.Edge.make_line((1, 0, 0),
                                                                               (1, 1, 0))])
    assert len(curves_from(wire)) == 2
    c = curve_from(bd.Wire.make_rect(2, 3))
    assert c.is_closed()
    face = bd.Box(1, 2, 3).faces().sort_by(bd.Axis.Z)[-1]
    s = surface_from(face)
    assert np.isclose(s.evaluate(np.array([s.domain[0][0]]), np.array([s.domain[1][0]]))[0, 2],
                      1.5)
