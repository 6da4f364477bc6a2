"""Property-based checks of the subdivision operators (Hypothesis): random closed meshes
(convex hulls of random points), random crease tags, random open grids.

Set ``SUBDIV_EXAMPLES=200`` for a longer run (the default keeps the file fast)."""

from __future__ import annotations

import os

import numpy as np
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import cadblend.subdivision as sd

SETTINGS = settings(max_examples=int(os.environ.get("SUBDIV_EXAMPLES", "12")), deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])


def hull(seed: int, n: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    pts = rng.standard_normal((n, 3))
    h = trimesh.convex.convex_hull(pts)
    return np.asarray(h.vertices, float), np.asarray(h.faces)


@SETTINGS
@given(seed=st.integers(0, 10_000), n=st.integers(6, 30),
       scheme=st.sampled_from(sorted(sd.SCHEMES)), levels=st.integers(1, 2))
def test_random_closed_meshes(seed, n, scheme, levels):
    V, F = hull(seed, n)
    if scheme == "kobbelt":
        V, F = sd.quadrangulate((V, F))
    S, faces = sd.OPERATORS[scheme](F, len(V), levels=levels)
    assert np.abs(np.asarray(S.sum(axis=1)).ravel() - 1).max() < 1e-13
    v = S @ V
    tm = sd.to_trimesh((v, faces))
    assert tm.is_watertight and tm.is_winding_consistent and tm.euler_number == 2
    assert tm.volume > 0
    if scheme in ("butterfly", "kobbelt"):
        assert np.array_equal(v[: len(V)], V)


@SETTINGS
@given(seed=st.integers(0, 10_000), scheme=st.sampled_from(["catmull_clark", "loop"]),
       sharp=st.lists(st.floats(0.0, 12.0), min_size=1, max_size=6),
       corner=st.floats(0.0, 3.0), levels=st.integers(1, 3))
def test_random_crease_tags(seed, scheme, sharp, corner, levels):
    V, F = hull(seed, 12)
    if scheme == "catmull_clark":
        V, F = sd.quadrangulate((V, F))
    topo = sd.Topology(len(V), F.reshape(-1), np.full(len(F), F.shape[1]))
    rng = np.random.default_rng(seed)
    e = topo.edges[rng.choice(topo.n_edges, len(sharp), replace=False)]
    S, faces = sd.OPERATORS[scheme](F, len(V), levels=levels, creases=(e, sharp),
                                   corners={0: corner})
    assert np.abs(np.asarray(S.sum(axis=1)).ravel() - 1).max() < 1e-13
    assert S.data.min() > -1e-15  # creased CC/Loop stay convex combinations
    tm = sd.to_trimesh((S @ V, faces))
    assert tm.is_watertight and tm.is_winding_consistent


@SETTINGS
@given(nu=st.integers(2, 6), nv=st.integers(2, 6), seed=st.integers(0, 1000),
       scheme=st.sampled_from(sorted(sd.SCHEMES)),
       boundary=st.sampled_from(["edge_only", "edge_and_corner"]))
def test_open_grids(nu, nv, seed, scheme, boundary):
    rng = np.random.default_rng(seed)
    surf = rng.standard_normal((nu, nv, 3)) + np.stack(
        np.meshgrid(np.arange(nu), np.arange(nv), [0], indexing="ij"), -1)[:, :, 0, :]
    v, f = sd.preview(surf, scheme, levels=2, boundary=boundary)
    tm = sd.to_trimesh((v, f))
    assert tm.is_winding_consistent and tm.euler_number == 1
    assert np.isfinite(v).all()
