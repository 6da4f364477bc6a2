"""N-sided fill-in (Lakså (2022) ch. 14 extended to N = 3..6 sides): holes cut into a sphere, a
torus and a plane, G1 to the neighbours and between the quads, sewn shells, bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import cadblend as cb
from cadblend.patches.coons_g1 import project_to_surface
from cadblend.patches.fill import FillReport, fill
from cadblend.tools.gallery import load_script

BENCH = Path(__file__).resolve().parent.parent / "bench" / "bench_fill.py"
Z0 = 0.5  # the holes in the unit sphere are bounded by the circle z = Z0
CAP = 1.0 - Z0  # their cap height
GRID = np.linspace(0.0, 1.0, 31)
UU, VV = (x.ravel() for x in np.meshgrid(GRID, GRID, indexing="ij"))


def arc(a0: float, a1: float) -> tuple[np.ndarray, np.ndarray]:
    """Poles and weights of the rational quadratic unit-circle arc from angle a0 to a1."""
    m, h = 0.5 * (a0 + a1), 0.5 * (a1 - a0)
    P = np.array([[np.cos(a0), np.sin(a0)], [np.cos(m) / np.cos(h), np.sin(m) / np.cos(h)],
                  [np.cos(a1), np.sin(a1)]])
    return P, np.array([1.0, np.cos(h), 1.0])


def revolve(profile: np.ndarray, pw: np.ndarray, a0: float, a1: float) -> cb.BSplineSurface:
    """The exact NURBS of a rational quadratic profile ``(x, z)`` turned about the z axis from
    angle a0 to a1 (u: the turn, v: the profile)."""
    C, cw = arc(a0, a1)
    P = np.stack([np.stack([profile[:, 0] * c[0], profile[:, 0] * c[1], profile[:, 1]], -1)
                  for c in C])
    W = np.outer(cw, pw)
    k = [0, 0, 0, 1, 1, 1]
    return cb.BSplineSurface(2, 2, k, k, P, W)


def sphere_band(k: int, n: int) -> cb.BSplineSurface:
    """The part of the unit sphere between the equator and latitude 30 degrees over longitudes
    [2 pi k / n, 2 pi (k + 1) / n]: the neighbour of the k-th boundary arc."""
    prof, pw = arc(0.0, np.arcsin(Z0))
    return revolve(prof, pw, 2 * np.pi * k / n, 2 * np.pi * (k + 1) / n)


def sphere_hole(n: int):
    bands = [sphere_band(k, n) for k in range(n)]
    return [b.iso_curve(1.0, "v") for b in bands], bands


def sphere_deviation(ps) -> float:
    return max(float(np.max(np.abs(np.linalg.norm(q.evaluate(UU, VV), axis=1) - 1.0)))
               for q in ps)


def assert_g1(rep: FillReport, bound: float = 1e-7) -> None:
    assert max(rep.boundary_angles.values()) <= bound
    assert max(rep.seam_angles.values()) <= bound
    assert rep.boundary_gap <= 1e-12
    assert rep.seam_gap <= 1e-12


# ------------------------------------------------------------------------------------------------
# holes in a sphere: the fill comes back to the sphere
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("n", [3, 4, 5, 6])
def test_sphere_hole_is_g1_and_close_to_the_sphere(n):
    curves, bands = sphere_hole(n)
    ps, rep = fill(curves, bands, report=True)
    assert isinstance(ps, cb.PatchSet) and len(ps) == n
    assert_g1(rep)
    assert sphere_deviation(ps) <= 1e-3 * CAP
    np.testing.assert_allclose(rep.centre, [0, 0, 1], atol=1e-12)
    assert all(m == "exact" for m in rep.methods.values())
    for q in ps:
        assert q.degree_u <= 7 and q.degree_v <= 7
    assert ps.fidelity.exact
    assert ps.shared == [(k, "u1", (k + 1) % n, "v1", "G1") for k in range(n)]
    assert ps.fidelity.continuity["curve 0"][0] == "G1"
    assert ps.fidelity.continuity["spoke 0"][1] <= 1e-7
    # a G1 construction: the curvature across the boundary is matched approximately only
    assert rep.continuity == "G1"
    assert 0 < max(rep.boundary_curvature_jumps.values()) < 0.05


def test_shared_edges_coincide_to_round_off():
    curves, bands = sphere_hole(5)
    ps = fill(curves, bands)
    t = np.linspace(0, 1, 57)
    one, zero = np.ones_like(t), np.zeros_like(t)
    for k in range(5):
        a, b = ps[k].evaluate(one, t), ps[(k + 1) % 5].evaluate(t, one)
        assert np.max(np.linalg.norm(a - b, axis=1)) <= 1e-13
        # the quads' boundary halves are the given curve's halves, exactly
        half = curves[k].split(0.5)[0].reparametrize(0, 1)
        assert np.max(np.linalg.norm(ps[k].evaluate(t, zero) - half.evaluate(t), axis=1)) <= 1e-13


def test_any_order_and_orientation():
    curves, bands = sphere_hole(4)
    order = [2, 0, 3, 1]
    shuffled = [curves[i].reversed() if i % 2 else curves[i] for i in order]
    ps, rep = fill(shuffled, [bands[i] for i in order], report=True)
    assert_g1(rep)
    assert sphere_deviation(ps) <= 1e-3 * CAP
    assert sorted(rep.boundary_angles) == [0, 1, 2, 3]
    assert {i for i, _ in rep.order} == {0, 1, 2, 3}


def test_continuity_g2_request_reports_what_was_reached():
    curves, bands = sphere_hole(3)
    ps, rep = fill(curves, bands, "G2", report=True)
    assert rep.continuity == "G1"  # the sphere's curvature is matched to about 1 %
    assert "continuity reached G1" in ps.fidelity.note


# ------------------------------------------------------------------------------------------------
# a torus and a plane
# ------------------------------------------------------------------------------------------------


def torus_patch(R=3.0, r=1.0):
    prof, pw = arc(-0.9, 0.9)
    prof = np.stack([R + r * prof[:, 0], r * prof[:, 1]], axis=1)
    return revolve(prof, pw, -0.6, 0.6)


def test_torus_hole_comes_back_to_the_torus():
    S = torus_patch()
    a0, a1, b0, b1 = 0.3, 0.7, 0.3, 0.7
    curves = [S.iso_curve(b0, "v").segment(a0, a1), S.iso_curve(a1, "u").segment(b0, b1),
              S.iso_curve(b1, "v").segment(a0, a1), S.iso_curve(a0, "u").segment(b0, b1)]
    ps, rep = fill(curves, [S] * 4, report=True)
    assert_g1(rep)
    su, sv = np.meshgrid(np.linspace(a0, a1, 21), np.linspace(b0, b1, 21), indexing="ij")
    inside = S.evaluate(su.ravel(), sv.ravel())
    B = np.concatenate([c.evaluate(np.linspace(*c.domain, 33)) for c in curves])
    normal = np.linalg.svd(B - B.mean(0))[2][2]
    cap = float(np.max(np.abs((inside - B.mean(0)) @ normal)))
    dev = max(float(np.max(project_to_surface(S, q.evaluate(UU, VV))[2])) for q in ps)
    # measured 8.3e-4 of the cap height (the thin plate misses a cap by tens of per cent)
    assert dev <= 2e-3 * cap
    # the hole's corners are right angles: two torus lines of curvature, one second form
    assert max(rep.twist_mismatch.values()) <= 1e-12


def test_planar_hole_is_planar_and_g2():
    corners = np.array([[0, 0, 0], [4, 0, 0], [5, 3, 0], [2, 5, 0], [-1, 3, 0]], float)
    plane = cb.BSplineSurface(1, 1, [0, 0, 1, 1], [0, 0, 1, 1],
                              np.array([[[-3, -3, 0], [-3, 8, 0]], [[8, -3, 0], [8, 8, 0]]], float))
    curves = [cb.BSplineCurve.line(corners[i], corners[(i + 1) % 5]) for i in range(5)]
    ps, rep = fill(curves, [plane] * 5, report=True)
    assert_g1(rep)
    assert max(float(np.max(np.abs(q.evaluate(UU, VV)[:, 2]))) for q in ps) <= 1e-12
    assert rep.continuity == "G2"


# ------------------------------------------------------------------------------------------------
# bad input
# ------------------------------------------------------------------------------------------------


def test_boundary_not_closed():
    curves, bands = sphere_hole(4)
    curves[2] = curves[2].transformed(offset=(0.0, 0.0, 0.01))
    with pytest.raises(cb.CompatibilityError, match="not closed"):
        fill(curves, bands)


def test_neighbour_that_does_not_touch_its_curve():
    curves, bands = sphere_hole(4)
    bands[1] = bands[1].transformed(offset=(0.0, 0.0, 0.05))
    with pytest.raises(cb.CompatibilityError, match="neighbour 1 does not touch boundary curve 1"):
        fill(curves, bands)


def test_neighbour_whose_tangent_plane_misses_the_corner():
    S = torus_patch()
    curves = [S.iso_curve(0.3, "v").segment(0.3, 0.7), S.iso_curve(0.7, "u").segment(0.3, 0.7),
              S.iso_curve(0.7, "v").segment(0.3, 0.7), S.iso_curve(0.3, "u").segment(0.3, 0.7)]
    # a wall standing on curve 0 along the torus normal: it touches the curve, but the curves
    # 1 and 3 leave its tangent plane at the corners, so no G1 fill exists
    c = curves[0]
    t = np.linspace(*c.domain, 9)
    u, v, _ = project_to_surface(S, c.evaluate(t))
    n = np.cross(S.evaluate(u, v, du=1), S.evaluate(u, v, dv=1))
    n = np.mean(n / np.linalg.norm(n, axis=1)[:, None], axis=0)
    wall = cb.BSplineSurface(c.degree, 1, c.knots, [0, 0, 1, 1],
                             np.stack([c.poles - n, c.poles + n], axis=1),
                             np.stack([c.weights, c.weights], axis=1))
    with pytest.raises(cb.CompatibilityError, match="tangent plane"):
        fill(curves, [wall, S, S, S])


def test_counts_and_options():
    curves, bands = sphere_hole(4)
    with pytest.raises(cb.InputError, match="3 to 6 boundary curves"):
        fill(curves[:2], bands[:2])
    with pytest.raises(cb.InputError, match="one neighbour face per boundary curve"):
        fill(curves, bands[:3])
    with pytest.raises(cb.InputError, match="continuity"):
        fill(curves, bands, "C3")
    with pytest.raises(cb.InputError, match="face or surface"):
        fill(curves, [None] * 4)


# ------------------------------------------------------------------------------------------------
# sewing, OCC inputs, front ends
# ------------------------------------------------------------------------------------------------


def occ_sphere_hole(n: int):
    """The bench's holes from OpenCascade: sphere segments below z = Z0 and their top edges."""
    return load_script(BENCH).occ_sphere_hole(n, Z0)


@pytest.mark.occ
def test_occ_faces_and_a_closed_sphere():
    edges, faces = occ_sphere_hole(5)
    ps, rep = fill(edges, faces, report=True)
    assert_g1(rep)
    assert sphere_deviation(ps) <= 1e-3 * CAP
    shell, sew = cb.occ.sew(ps, report=True)
    v = cb.occ.validate(shell)
    assert v.valid and v.n_faces == 5
    assert sew.n_free_edges == 10  # the five boundary arcs, each in two halves
    closed = cb.occ.sew(list(ps) + faces, closed=True)
    solid = cb.occ.make_solid(closed)
    vs = cb.occ.validate(solid)
    assert vs.valid and vs.closed
    assert abs(vs.volume - 4 * np.pi / 3) <= 1e-3 * 4 * np.pi / 3


@pytest.mark.cadquery
def test_cadquery_front_end():
    import cadquery as cq

    import cadblend.cq as cbq

    edges, faces = occ_sphere_hole(3)
    shell = cbq.fill([cq.Edge(e) for e in edges], [cq.Face(f) for f in faces])
    assert isinstance(shell, cq.Shell) and shell.isValid()
    assert len(shell.Faces()) == 3
    quads = cbq.fill([cq.Edge(e) for e in edges], [cq.Face(f) for f in faces], faces=True)
    assert all(isinstance(f, cq.Face) for f in quads)
    assert cb.fill is fill


@pytest.mark.build123d
def test_build123d_front_end():
    import build123d as bd

    import cadblend.bd as cbd

    edges, faces = occ_sphere_hole(4)
    shell = cbd.fill([bd.Edge(e) for e in edges], [bd.Face(f) for f in faces])
    assert isinstance(shell, bd.Shell) and shell.is_valid
    assert len(shell.faces()) == 4


def test_parameter_sets_are_symmetric():
    """A reversed side reuses what is known of the side through ``x -> 1 - x``: every
    parameter set the fill asks neighbours at must be symmetric about 1/2."""
    from cadblend.patches import fill as fill_module

    for x, perm in zip(fill_module._PARAM_SETS, fill_module._MIRRORS, strict=True):
        assert np.max(np.abs(x[perm] - (1.0 - x))) <= 1e-15


def test_projection_onto_several_surfaces_matches_one_at_a_time():
    """``project_to_surfaces`` (one Newton for all neighbours, stacked evaluations) finds the
    closest points ``project_to_surface`` finds, for surfaces of different spaces (a rational
    sphere piece, a bicubic bump, and another sphere piece sharing the first one's space)."""
    from cadblend.patches.measure import project_to_surface, project_to_surfaces

    rng = np.random.default_rng(5)
    u = np.linspace(0, 1, 4)
    bump = cb.BSplineSurface(3, 3, [0] * 4 + [1] * 4, [0] * 4 + [1] * 4,
                             np.stack([*np.meshgrid(u, u, indexing="ij"),
                                       0.2 * rng.standard_normal((4, 4))], axis=2))
    w = np.sqrt(0.5)
    arc = np.array([[1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    poles = np.stack([arc, arc + [0, 0, 1]], axis=1)
    cyl = cb.BSplineSurface(2, 1, [0, 0, 0, 1, 1, 1], [0, 0, 1, 1], poles,
                            np.array([[1, 1], [w, w], [1, 1]]))
    cyl2 = cb.BSplineSurface(2, 1, [0, 0, 0, 1, 1, 1], [0, 0, 1, 1], 2.0 * poles,
                             np.array([[1, 1], [w, w], [1, 1]]))
    surfaces = [cyl, bump, cyl2]
    s = rng.uniform(0.05, 0.95, (3, 17, 2))
    pts = np.stack([S.evaluate(x[:, 0], x[:, 1]) + 0.01 * rng.standard_normal((17, 3))
                    for S, x in zip(surfaces, s, strict=True)])
    U, V, D = project_to_surfaces(surfaces, pts)
    for q, S in enumerate(surfaces):
        u1, v1, d1 = project_to_surface(S, pts[q])
        assert np.max(np.abs(U[q] - u1)) <= 1e-12 and np.max(np.abs(V[q] - v1)) <= 1e-12
        assert np.max(np.abs(D[q] - d1)) <= 1e-14
    U2, V2, _ = project_to_surfaces(surfaces, pts, (U + 1e-4, V - 1e-4))
    assert np.max(np.abs(U2 - U)) <= 1e-12 and np.max(np.abs(V2 - V)) <= 1e-12
    # the derivative tables it returns are those at the closest points, settled or not
    from cadblend.nurbs.stacked import stacked_derivatives

    for g in ((U + 1e-4, V - 1e-4), (U, V)):
        U3, V3, _, D = project_to_surfaces(surfaces, pts, g, jets=True)
        ref = stacked_derivatives(surfaces, U3, V3, 2)
        for k, l in ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2)):
            assert np.max(np.abs(D[k, l] - ref[k, l])) <= 1e-12 * max(1.0, np.abs(ref[k, l]).max())
