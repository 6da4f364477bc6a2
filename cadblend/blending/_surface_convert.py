"""Blending-spline surfaces (Lakså Ch. 12) → one B-spline/NURBS surface, exact or approximate.

Exact path ("exact Bernstein assembly of one patch", generalised):

* the B-function is ``B = N / D`` in Bernstein form on [0, 1] (``D = 1`` for Beta; RB/Rμ
  denominators elevated to positive weights and, when ``D(0) != D(1)`` (Rμ, ``mu != 1/2``),
  multiplied by the positive linear factor ``(1-t)/D(0) + t/D(1)`` so that the homogeneous patches
  meet with equal weights); ``1 - B = (D - N) / D``;
* the parameter domain is cut into *cells*: every blending knot, plus every knot of a
  B-spline/NURBS local surface inside the domain;
* on a cell inside blending patch ``(i, j)``, each of the four corner local surfaces is a
  homogeneous Bézier net (a Bézier local restricted by de Casteljau subdivision, or a Bézier
  patch of the spline φ, with its frame ``A`` applied: ``(X, W) -> (L X + t W, W)``), and

      S^w = Σ_corners Ñ_u(ū) Ñ_v(v̄) · (A_c s_c)^w,     Ñ ∈ {D - N, N} restricted to the cell,

  a tensor product of Bernstein products (the homogeneous weight comes out as ``D_u D_v w``; for
  Beta and polynomial locals it is 1 and is dropped). Degree ``deg B + d`` per direction:
  ``2S + 1 + d`` for Beta ``B_S``, ``2S + 1 + p_φ`` for sub-surfaces (§12.4);
* the cells are assembled per direction by :func:`cadblend.blending._convert.assemble_spline`
  (poles as blossoms of the pieces) with the continuity each break is known to have: ``S`` at
  blending knots (``0`` for rational B-functions, whose homogeneous form is only ``C^0``),
  φ's own continuity at φ's knots. Closed directions become periodic.

Approximation: bi-``(2r+1)`` two-point Hermite patches from the evaluator's jets at
the corners of a grid of break points (blending knots, plus ``t_i + mu h`` where an ERB B_d loses
smoothness), adaptively bisected per row/column until the deviation measured on a check grid is
within the tolerance. Edges are functions of the jets sampled along them only, so neighbouring
patches (and neighbouring surfaces with the same break points) share their edges exactly.

Both paths measure the deviation against the blending surface's own evaluator and the
continuity across every knot line (one-sided derivatives of the result), and store both in the
result's :class:`~cadblend.nurbs.Fidelity`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from .. import tolerance
from ..errors import CadblendError, InputError
from ..nurbs import BSplineSurface, Fidelity, _rational_derivs_2d, basis_derivatives
from ..nurbs.spline import tensor_derivatives
from ._convert import (
    assemble_spline,
    bernstein_basis,
    bernstein_elevate,
    bernstein_product,
    bernstein_restrict,
    bfunction_bernstein,
    hermite_bezier,
    measure_continuity,
)

__all__ = ["ExactPlan", "exact_plan", "convert_exact", "approximate", "surface_jets",
           "knot_line_continuity"]

_BEZIER, _SPLINE, _CALL = 0, 1, 2


# ------------------------------------------------------------------------------------------------
# the plan: can it be exact, with which degrees
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass
class ExactPlan:
    ok: bool
    reason: str = ""
    degree_error: bool = False
    degrees: tuple[int, int] | None = None
    N: tuple[np.ndarray, np.ndarray] | None = None  # B-function numerators per direction
    D: tuple[np.ndarray, np.ndarray] | None = None  # denominators (ones for polynomial)
    rational_b: tuple[bool, bool] = (False, False)
    local_degrees: tuple[int, int] = (0, 0)
    rational: bool = False


def _normalised_bfunction(bf: Any) -> tuple[np.ndarray, np.ndarray, bool]:
    """Bernstein ``(N, D, rational)`` of ``B = N / D`` with ``D(0) = D(1) = 1``."""
    N, D = bfunction_bernstein(bf)
    if D is None:
        return N, np.ones(N.size), False
    d0, d1 = float(D[0]), float(D[-1])
    if d0 != d1:
        # multiply by L(t) = (1-t)/D(0) + t/D(1) > 0: weights meet at the knots (degree + 1)
        L = np.array([1.0 / d0, 1.0 / d1])
        N, D = bernstein_product(L, N), bernstein_product(L, D)
    elif d0 != 1.0:
        N, D = N / d0, D / d0
    return N, D, True


def exact_plan(bs: Any) -> ExactPlan:
    """Whether the blending surface has an exact B-spline/NURBS form, and its degrees."""
    Ns, Ds, rats = [], [], []
    for name, bf in (("u", bs.bfunction_u), ("v", bs.bfunction_v)):
        rep = bf.representation
        if rep.kind == "none":
            return ExactPlan(False, f"the {bf.name} B-function ({name}) is transcendental "
                                    f"({rep.reason})")
        N, D, r = _normalised_bfunction(bf)
        Ns.append(N)
        Ds.append(D)
        rats.append(r)
    tab = bs._table
    calls = np.argwhere(tab.kind == _CALL)
    if calls.size:
        k, l = calls[0]
        return ExactPlan(False, f"local surface ({k}, {l}) is a callable; its exact form is "
                                "unknown (use Bézier nets or B-spline/NURBS surfaces)")
    du = dv = 0
    if tab.bdeg is not None:
        du, dv = tab.bdeg
    rational_phi = []
    for obj in tab.objects:
        phi = obj.surface
        if obj.parameters != "global":
            return ExactPlan(False, "a B-spline local surface with parameters='support' is not "
                                    "converted exactly; use parameters='global' or a Bézier net")
        du, dv = max(du, phi.degree_u), max(dv, phi.degree_v)
        if phi.is_rational:
            rational_phi.append(phi)
        (a, b), (c, d) = phi.domain
        (A, B), (C, Dd) = bs.domain
        slack = 1e-10 * max(1.0, abs(A), abs(B), abs(C), abs(Dd))
        if A < a - slack or B > b + slack or C < c - slack or Dd > d + slack:
            return ExactPlan(False, f"the local B-spline surface on [{a:g}, {b:g}] x [{c:g}, "
                                    f"{d:g}] does not cover the blending domain [{A:g}, {B:g}] x "
                                    f"[{C:g}, {Dd:g}]")
    if rational_phi:
        if len(tab.objects) > 1 or tab.bdeg is not None:
            return ExactPlan(False, "NURBS local surfaces mixed with other local surfaces: the "
                                    "exact blend needs a common weight function")
    pu, pv = Ns[0].size - 1 + du, Ns[1].size - 1 + dv
    maxd = tolerance.current().max_degree
    for name, p, bf, d in (("u", pu, bs.bfunction_u, du), ("v", pv, bs.bfunction_v, dv)):
        if p > maxd:
            return ExactPlan(
                False,
                f"the exact surface has degree {p} in {name} (B-function {bf.name} of degree "
                f"{p - d} + local degree {d}; 2S+1+d for Beta), above OpenCascade's maximum "
                f"{maxd}; use a lower-order B-function or lower-degree local surfaces",
                degree_error=True,
                degrees=(pu, pv),
            )
    return ExactPlan(True, "", False, (pu, pv), (Ns[0], Ns[1]), (Ds[0], Ds[1]),
                     (rats[0], rats[1]), (du, dv), bool(rats[0] or rats[1] or rational_phi))


# ------------------------------------------------------------------------------------------------
# cells of one direction
# ------------------------------------------------------------------------------------------------


@dataclasses.dataclass
class _Cells:
    breaks: np.ndarray  # (Nc + 1,)
    interval: np.ndarray  # (Nc,) 0-based blending interval
    ubar: np.ndarray  # (Nc, 2) range of w_{1,i} on the cell
    k: np.ndarray  # (2, Nc) local surfaces (k0, k1)
    shift: np.ndarray  # (2, Nc) period subtracted for support parameters
    is_knot: np.ndarray  # (Nc + 1,) break is a blending knot
    closed: bool


def _cells(K: Any, extra: np.ndarray) -> _Cells:
    br_b = K.breaks
    scale = max(1.0, float(np.abs(br_b).max()))
    tol = 1e-12 * scale
    ex = np.asarray(extra, dtype=float)
    ex = ex[(ex > K.a + tol) & (ex < K.b - tol)]
    if ex.size:
        j = np.clip(np.searchsorted(br_b, ex), 1, br_b.size - 1)
        near = np.minimum(np.abs(br_b[j] - ex), np.abs(br_b[j - 1] - ex))
        ex = ex[near > tol]
    br = np.unique(np.concatenate((br_b, ex)))
    keep = np.concatenate(([True], np.diff(br) > tol))
    br = br[keep]
    br[0], br[-1] = K.a, K.b
    mid = 0.5 * (br[:-1] + br[1:])
    i0 = np.clip(np.searchsorted(br_b, mid, side="right") - 1, 0, K.n_int - 1)
    lo, hi = br_b[i0], br_b[i0 + 1]
    ubar = np.stack([(br[:-1] - lo) / (hi - lo), (br[1:] - lo) / (hi - lo)], axis=1)
    ubar = np.clip(ubar, 0.0, 1.0)
    is_knot = np.isin(br, br_b)
    k0, k1, sh = K.vertices(i0)
    return _Cells(br, i0, ubar, np.stack([k0, k1]), np.stack([np.zeros(i0.size), sh]),
                  is_knot, K.closed)


def _prod_matrix(W: np.ndarray, d: int) -> np.ndarray:
    """Matrix of "multiply by the Bernstein polynomial W" on degree-d coefficients:
    ``(len(W) + d, d + 1)``."""
    return bernstein_product(W, np.eye(d + 1))


def _weight_ops(cells: _Cells, N: np.ndarray, D: np.ndarray, d: int) -> np.ndarray:
    """``P[s, c]``: multiply by ``Ñ_s`` (``D - N`` for the first local, ``N`` for the second)
    restricted to cell ``c``: ``(2, Nc, n + d + 1, d + 1)``."""
    Nc = cells.interval.size
    n = N.size - 1
    out = np.empty((2, Nc, n + d + 1, d + 1))
    DmN = D - N
    for c in range(Nc):
        a, b = cells.ubar[c]
        for s, W in enumerate((DmN, N)):
            out[s, c] = _prod_matrix(bernstein_restrict(W, a, b), d)
    return out


def _restrict_ops(cells: _Cells, K: Any, pb: int, d: int) -> np.ndarray:
    """``R[s, c]``: restrict local ``k_s(c)``'s Bézier net (support parameter) to cell ``c`` and
    elevate ``pb -> d``: ``(2, Nc, d + 1, pb + 1)``."""
    Nc = cells.interval.size
    E = bernstein_elevate(np.eye(pb + 1), d - pb)
    out = np.empty((2, Nc, d + 1, pb + 1))
    eye = np.eye(pb + 1)
    for s in range(2):
        k = cells.k[s]
        t0, t2 = K.t[k], K.t[k + 2]
        for c in range(Nc):
            x0 = cells.breaks[c] - cells.shift[s, c]
            x1 = cells.breaks[c + 1] - cells.shift[s, c]
            h = t2[c] - t0[c]
            out[s, c] = E @ bernstein_restrict(eye, (x0 - t0[c]) / h, (x1 - t0[c]) / h)
    return out


# ------------------------------------------------------------------------------------------------
# B-spline locals: Bézier nets on the cell grid, knot continuity
# ------------------------------------------------------------------------------------------------


def _spline_knots(phi: BSplineSurface, is_u: bool) -> tuple[np.ndarray, np.ndarray]:
    """Distinct interior knots of φ (clamped) in one direction and the continuity at each."""
    s = phi.clamped()
    k, p = (s.knots_u, s.degree_u) if is_u else (s.knots_v, s.degree_v)
    n = s.nu if is_u else s.nv
    a, b = k[p], k[n]
    vals, counts = np.unique(k[(k > a) & (k < b)], return_counts=True)
    return vals, p - counts


def _snap_phi(phi: BSplineSurface, ku: np.ndarray, kv: np.ndarray) -> BSplineSurface:
    """φ with knots within round-off of a blending knot moved onto it (no sliver cells)."""
    def snap(k, targets):
        scale = max(1.0, float(np.abs(targets).max()))
        j = np.clip(np.searchsorted(targets, k), 0, targets.size - 1)
        jm = np.clip(j - 1, 0, targets.size - 1)
        near = np.where(np.abs(targets[j] - k) <= np.abs(targets[jm] - k), j, jm)
        close = (np.abs(targets[near] - k) <= 1e-12 * scale) & (targets[near] != k)
        return np.where(close, targets[near], k), bool(close.any())

    k1, c1 = snap(phi.knots_u, ku)
    k2, c2 = snap(phi.knots_v, kv)
    if not (c1 or c2):
        return phi
    return BSplineSurface(phi.degree_u, phi.degree_v, k1, k2, phi.poles, phi.weights,
                          phi.periodic_u, phi.periodic_v)


def _spline_nets(phi: BSplineSurface, cu: _Cells, cv: _Cells, du: int, dv: int) -> np.ndarray:
    """Homogeneous Bézier nets of φ on the cell grid, elevated to ``(du, dv)``:
    ``(Ncu, Ncv, du + 1, dv + 1, dim + 1)``."""
    s = phi.clamped()
    for is_u, cells in ((True, cu), (False, cv)):
        k = s.knots_u if is_u else s.knots_v
        p = s.degree_u if is_u else s.degree_v
        n = s.nu if is_u else s.nv
        a, b = k[p], k[n]
        ins = [float(x) for x in cells.breaks if a < x < b and not np.any(k == x)]
        if ins:
            s = s.insert_knots(ins, "u" if is_u else "v")
    patches = s.bezier_patches()
    (a, b), (c, d) = s.domain
    bu = np.array([patches[0][0].domain[0][0]] + [row[0].domain[0][1] for row in patches])
    bv = np.array([patches[0][0].domain[1][0]] + [q.domain[1][1] for q in patches[0]])
    H = np.stack([np.stack([q.homogeneous for q in row]) for row in patches])
    mu = 0.5 * (cu.breaks[:-1] + cu.breaks[1:])
    mv = 0.5 * (cv.breaks[:-1] + cv.breaks[1:])
    iu = np.clip(np.searchsorted(bu, mu, side="right") - 1, 0, bu.size - 2)
    iv = np.clip(np.searchsorted(bv, mv, side="right") - 1, 0, bv.size - 2)
    H = H[iu][:, iv]  # (Ncu, Ncv, q+1, r+1, D)
    q, r = s.degree_u, s.degree_v
    Eu = bernstein_elevate(np.eye(q + 1), du - q)
    Ev = bernstein_elevate(np.eye(r + 1), dv - r)
    return np.einsum("pa,cdabx,qb->cdpqx", Eu, H, Ev)


def _seam_continuity(phi: BSplineSurface, is_u: bool) -> float:
    """Continuity of φ's homogeneous form across the seam of a closed direction."""
    per = phi.periodic_u if is_u else phi.periodic_v
    k, p = (phi.knots_u, phi.degree_u) if is_u else (phi.knots_v, phi.degree_v)
    n = phi.nu if is_u else phi.nv
    if per:
        return float(p - int(np.count_nonzero(k[p:n] == k[p])))
    # clamped closed: compare one-sided homogeneous jets at both ends
    Pw = phi.homogeneous
    H = BSplineSurface(phi.degree_u, phi.degree_v, phi.knots_u, phi.knots_v, Pw)
    (a, b), (c, d) = phi.domain
    t = c + (d - c) * (np.arange(7) + 0.5) / 7 if is_u else a + (b - a) * (np.arange(7) + 0.5) / 7
    if is_u:
        L = surface_jets(H, np.full(7, b), t, p, 0, "left", "right")[:, 0]
        R = surface_jets(H, np.full(7, a), t, p, 0, "right", "right")[:, 0]
    else:
        L = surface_jets(H, t, np.full(7, d), 0, p, "right", "left")[0]
        R = surface_jets(H, t, np.full(7, c), 0, p, "right", "right")[0]
    size = tolerance.model_size(Pw)
    h = (b - a) if is_u else (d - c)
    out = -1
    for j in range(p + 1):
        scale = max(float(np.abs(L[j]).max()), float(np.abs(R[j]).max()), size / h**j)
        if float(np.abs(L[j] - R[j]).max()) <= 1e-9 * scale:
            out = j
        else:
            break
    return float(out)


# ------------------------------------------------------------------------------------------------
# the exact conversion
# ------------------------------------------------------------------------------------------------


def _frame_homogeneous(L: np.ndarray, T: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``(X, W) -> (L X + T W, W)`` with per-cell ``L (..., dim, dim)``, ``T (..., dim)``."""
    out = X.copy()
    Xp = np.einsum("cdij,cdabj->cdabi", L, X[..., :-1])
    out[..., :-1] = Xp + X[..., -1:] * T[:, :, None, None, :]
    return out


def convert_exact(bs: Any, plan: ExactPlan, check: int = 10) -> BSplineSurface:
    """The exact B-spline/NURBS of a blending surface; see the module doc."""
    tab = bs._table
    ku, kv = bs._ku, bs._kv
    du, dv = plan.local_degrees
    pu, pv = plan.degrees
    dim = bs.dim
    # distinct B-spline locals, snapped onto the blending knots
    phis = [_snap_phi(o.surface, ku.breaks, kv.breaks) for o in tab.objects]
    extra_u = [_spline_knots(p, True) for p in phis]
    extra_v = [_spline_knots(p, False) for p in phis]
    cu = _cells(ku, np.concatenate([e[0] for e in extra_u]) if phis else np.empty(0))
    cv = _cells(kv, np.concatenate([e[0] for e in extra_v]) if phis else np.empty(0))
    Ncu, Ncv = cu.interval.size, cv.interval.size
    Wu = _weight_ops(cu, plan.N[0], plan.D[0], du)  # (2, Ncu, pu+1, du+1)
    Wv = _weight_ops(cv, plan.N[1], plan.D[1], dv)
    patch = np.zeros((Ncu, Ncv, pu + 1, pv + 1, dim + 1))
    if tab.bdeg is not None:
        pbu, pbv = tab.bdeg
        Ru = _restrict_ops(cu, ku, pbu, du)  # (2, Ncu, du+1, pbu+1)
        Rv = _restrict_ops(cv, kv, pbv, dv)
        nets = np.concatenate((tab.nets, np.ones(tab.nets.shape[:-1] + (1,))), axis=-1)
    if phis:
        Phi = np.stack([_spline_nets(p, cu, cv, du, dv) for p in phis])
    for su in range(2):
        K = cu.k[su]
        for sv in range(2):
            L = cv.k[sv]
            kind = tab.kind[K[:, None], L[None, :]]  # (Ncu, Ncv)
            if tab.bdeg is not None and np.any(kind == _BEZIER):
                C = nets[K[:, None], L[None, :]] * (kind == _BEZIER)[:, :, None, None, None]
                Tu = np.einsum("cpa,cab->cpb", Wu[su], Ru[su])
                Tv = np.einsum("cpa,cab->cpb", Wv[sv], Rv[sv])
                patch += np.einsum("cpa,cdabx,dqb->cdpqx", Tu, C, Tv, optimize=True)
            sel = kind == _SPLINE
            if phis and np.any(sel):
                sid = tab.sid[K[:, None], L[None, :]]
                Q = Phi[np.maximum(sid, 0), np.arange(Ncu)[:, None], np.arange(Ncv)[None, :]]
                Q = _frame_homogeneous(tab.L[K[:, None], L[None, :]],
                                       tab.T[K[:, None], L[None, :]], Q)
                Q *= sel[:, :, None, None, None]
                patch += np.einsum("cpa,cdabx,dqb->cdpqx", Wu[su], Q, Wv[sv], optimize=True)
    # continuity of every break (homogeneous form) and of the seams
    cont_u = _break_continuity(cu, bs.orders[0], plan.rational_b[0], phis, extra_u, True)
    cont_v = _break_continuity(cv, bs.orders[1], plan.rational_b[1], phis, extra_v, False)
    rational = plan.rational
    if not rational:
        patch = patch[..., :-1]
    surf = _assemble(patch, cu, cv, cont_u, cont_v, rational, pu, pv)
    caps = (_caps(cu, cont_u, plan.rational_b[0]), _caps(cv, cont_v, plan.rational_b[1]))
    fid = _fidelity(bs, surf, cu, cv, check, exact_path=True, order=None, caps=caps)
    return _with_fidelity(surf, fid)


def _caps(cells: _Cells, cont: list, rational_b: bool) -> dict:
    """Knot value -> continuity claimed there when a local B-spline lowers it (blending knots
    only; with a rational B-function the homogeneous 0 says nothing about the geometry)."""
    if rational_b:
        return {}
    out = {}
    br = list(cells.breaks[1:-1]) + ([cells.breaks[0]] if cells.closed else [])
    for x, knot, c in zip(br, list(cells.is_knot[1:-1]) + [True] * cells.closed, cont,
                          strict=True):
        if knot and math.isfinite(c):
            out[float(x)] = c
    return out


def _break_continuity(cells: _Cells, S: float, rational_b: bool, phis, extra, is_u) -> list:
    """Continuity (homogeneous) at the interior breaks, plus the seam for a closed direction."""
    Sh = 0.0 if rational_b else float(S)
    out = []
    br = cells.breaks
    for x, knot in zip(br[1:-1], cells.is_knot[1:-1], strict=True):
        c = Sh if knot else math.inf
        for vals, conts in extra:
            hit = np.flatnonzero(vals == x)
            if hit.size:
                c = min(c, float(conts[hit[0]]))
        out.append(c)
    if cells.closed:
        c = Sh
        for phi in phis:
            c = min(c, _seam_continuity(phi, is_u))
        out.append(c)
    return out


def _assemble(patch: np.ndarray, cu: _Cells, cv: _Cells, cont_u: list, cont_v: list,
              rational: bool, pu: int, pv: int) -> BSplineSurface:
    """Cell nets ``(Ncu, Ncv, pu+1, pv+1, D)`` → one B-spline surface (v first, then u)."""
    per_u, per_v = cu.closed, cv.closed

    def closes(axis: int) -> bool:
        # the pieces meet across the seam (homogeneous rows equal): periodic layout possible
        if axis == 0:
            a, b = patch[0, :, 0], patch[-1, :, -1]
        else:
            a, b = patch[:, 0, :, 0], patch[:, -1, :, -1]
        size = max(float(np.abs(patch).max()), 1e-300)
        return float(np.abs(a - b).max()) <= 1e-11 * size

    pu_ok = per_u and closes(0)
    pv_ok = per_v and closes(1)
    cu_list = [int(min(max(x, 0), pu - 1)) if math.isfinite(x) else pu - 1 for x in cont_u]
    cv_list = [int(min(max(x, 0), pv - 1)) if math.isfinite(x) else pv - 1 for x in cont_v]
    if per_u and (not pu_ok or cont_u[-1] < 0):
        cu_list, pu_ok = cu_list[:-1], False
    if per_v and (not pv_ok or cont_v[-1] < 0):
        cv_list, pv_ok = cv_list[:-1], False
    Ncu, Ncv = patch.shape[:2]
    coeffs_v = patch.transpose(1, 3, 0, 2, 4)  # (Ncv, pv+1, Ncu, pu+1, D)
    kv, Pv, pv_ok = assemble_spline(cv.breaks, coeffs_v, cv_list, pv_ok)
    coeffs_u = Pv.transpose(1, 2, 0, 3)  # (Ncu, pu+1, nv, D)
    ku, Pu, pu_ok = assemble_spline(cu.breaks, coeffs_u, cu_list, pu_ok)
    if rational:
        W = Pu[..., -1]
        if np.any(W <= 0):
            raise CadblendError("exact conversion produced non-positive weights; this should "
                                "not happen for positive B-function denominators")
        return BSplineSurface(pu, pv, ku, kv, Pu[..., :-1] / W[..., None], W, pu_ok, pv_ok)
    return BSplineSurface(pu, pv, ku, kv, Pu, None, pu_ok, pv_ok)


def _with_fidelity(s: BSplineSurface, fid: Fidelity) -> BSplineSurface:
    return BSplineSurface(s.degree_u, s.degree_v, s.knots_u, s.knots_v, s.poles, s.weights,
                          s.periodic_u, s.periodic_v, fidelity=fid)


# ------------------------------------------------------------------------------------------------
# measuring: deviation per patch, continuity per knot line
# ------------------------------------------------------------------------------------------------


def _span(knots: np.ndarray, p: int, n: int, x: np.ndarray, side: str) -> np.ndarray:
    s = np.searchsorted(knots, x, side="right" if side == "right" else "left") - 1
    return np.clip(s, p, n - 1)


def surface_jets(s: BSplineSurface, u: np.ndarray, v: np.ndarray, du: int, dv: int,
                 side_u: str = "right", side_v: str = "right") -> np.ndarray:
    """One-sided derivative matrices ``(du+1, dv+1, m, dim)`` of a B-spline/NURBS surface: at a
    knot, ``side="left"`` uses the span that ends there (limits from below)."""
    u = np.asarray(u, dtype=float).reshape(-1)
    v = np.asarray(v, dtype=float).reshape(-1)
    pu, pv = s.degree_u, s.degree_v
    su = _span(s.knots_u, pu, s.nu, u, side_u)
    sv = _span(s.knots_v, pv, s.nv, v, side_v)
    Nu = basis_derivatives(s.knots_u, pu, su, u, du)
    Nv = basis_derivatives(s.knots_v, pv, sv, v, dv)
    iu = su[:, None] - pu + np.arange(pu + 1)
    iv = sv[:, None] - pv + np.arange(pv + 1)
    src = s.homogeneous if s.is_rational else s.poles
    local = src[iu[:, :, None], iv[:, None, :]]
    A = tensor_derivatives(Nu, local, Nv)
    return _rational_derivs_2d(A) if s.is_rational else A


def knot_line_continuity(bs: Any, surf: BSplineSurface, caps: tuple[dict, dict] | None = None,
                         order_cap: int | None = None, samples: int = 20
                         ) -> dict[str, tuple[float, int]]:
    """Claimed and measured continuity across every interior knot line (and seam) of the
    blending surface (T6), measured on the B-spline ``surf`` from its one-sided derivatives in
    the cross direction at ``samples`` points per line.

    The claim is the B-function's order ``S`` in that direction, capped by ``order_cap`` (the
    Hermite order of an approximation) and by ``caps`` (``{knot: continuity}`` per direction, for
    knots where a B-spline local surface is itself less smooth). Keys ``"u=<knot>"``,
    ``"v=<knot>"`` (``" (seam)"`` for the seam of a closed direction); values
    ``(claimed, measured)``.
    """
    out: dict[str, tuple[float, int]] = {}
    size = surf.size()
    caps = caps or ({}, {})
    for is_u, K, Kother, S, cap in ((True, bs._ku, bs._kv, bs.orders[0], caps[0]),
                                    (False, bs._kv, bs._ku, bs.orders[1], caps[1])):
        p = surf.degree_u if is_u else surf.degree_v
        a, b = Kother.a, Kother.b
        t = a + (b - a) * (np.arange(samples) + 0.5) / samples
        seam = K.closed
        hmin = float(np.min(np.diff(K.breaks)))
        name = "u" if is_u else "v"
        for x in list(K.breaks[1:-1]) + ([K.a] if seam else []):
            c_claim = S if order_cap is None else min(S, order_cap)
            c_claim = min(c_claim, cap.get(float(x), math.inf))
            top = int(min(p, (c_claim if math.isfinite(c_claim) else 3) + 1))
            xl = K.b if (seam and x == K.a) else x
            X_l, X_r = np.full(samples, xl), np.full(samples, x)
            if is_u:
                Lj = surface_jets(surf, X_l, t, top, 0, "left", "right")[:, 0]
                Rj = surface_jets(surf, X_r, t, top, 0, "right", "right")[:, 0]
            else:
                Lj = surface_jets(surf, t, X_l, 0, top, "right", "left")[0]
                Rj = surface_jets(surf, t, X_r, 0, top, "right", "right")[0]
            scale = np.array([max(np.abs(Lj[j]).max(), np.abs(Rj[j]).max(), size / hmin**j)
                              for j in range(top + 1)])
            meas = min(measure_continuity(Lj[:, i], Rj[:, i], scale) for i in range(samples))
            key = f"{name}={x:.12g}" + (" (seam)" if seam and x == K.a else "")
            c = int(c_claim) if math.isfinite(c_claim) else c_claim
            out[key] = (c, int(meas))
    return out


def _check_points(cells_u: _Cells, cells_v: _Cells, check: int) -> tuple[np.ndarray, np.ndarray]:
    s = np.linspace(0.0, 1.0, max(int(check), 2))
    bu, bv = cells_u.breaks, cells_v.breaks
    U = (bu[:-1, None] + (bu[1:] - bu[:-1])[:, None] * s[None, :]).ravel()
    V = (bv[:-1, None] + (bv[1:] - bv[:-1])[:, None] * s[None, :]).ravel()
    return U, V


def _deviation(bs: Any, surf: BSplineSurface, cells_u: _Cells, cells_v: _Cells, check: int
               ) -> tuple[float, float, int]:
    U, V = _check_points(cells_u, cells_v, check)
    UU, VV = np.meshgrid(U, V, indexing="ij")
    uu, vv = UU.ravel(), VV.ravel()
    ref = bs.evaluate(uu, vv)
    got = surf.evaluate(uu, vv)
    size = tolerance.model_size(ref)
    return float(np.max(np.linalg.norm(got - ref, axis=1))), size, uu.size


def _fidelity(bs: Any, surf: BSplineSurface, cu: _Cells, cv: _Cells, check: int,
              exact_path: bool, order: int | None, extra_note: str = "",
              deviation: float | None = None, npts: int | None = None,
              caps: tuple[dict, dict] | None = None) -> Fidelity:
    if deviation is None:
        dev, size, npts = _deviation(bs, surf, cu, cv, check)
    else:
        dev, size = deviation, surf.size()
    cont = knot_line_continuity(bs, surf, caps, None if exact_path else order)
    kind = "NURBS" if surf.is_rational else "B-spline"
    per = "".join(f", periodic in {x}" for x, f in (("u", surf.periodic_u),
                                                       ("v", surf.periodic_v)) if f)
    if exact_path:
        exact = dev <= tolerance.scaled(tolerance.current().exact, size)
        note = (f"exact {kind} of degrees ({surf.degree_u}, {surf.degree_v}) with "
                f"{surf.nu}x{surf.nv} poles{per}; deviation {dev:.3g} ({dev / size:.2g} x size) "
                f"measured at {npts} points ({check}x{check} per cell)")
        if not exact:
            note += "; exact in theory, but the round-off exceeds the exact tolerance"
    else:
        exact = False
        note = (f"approximation of degrees ({surf.degree_u}, {surf.degree_v}) with "
                f"{surf.nu}x{surf.nv} poles{per}; {extra_note}")
    return Fidelity(exact, dev, cont, note)


# ------------------------------------------------------------------------------------------------
# the approximation
# ------------------------------------------------------------------------------------------------


def _approx_breaks(K: Any, bf: Any, r: int) -> tuple[np.ndarray, list[float]]:
    """Initial break points of one direction (knots, plus ERB's ``t_i + mu h`` points where it is
    only finitely smooth) and the continuity at each interior break (and seam)."""
    br = [K.breaks[0]]
    cont: list[float] = []
    S = bf.order
    mu = bf.params.get("mu") if math.isfinite(getattr(bf, "continuity", math.inf)) else None
    for i in range(K.n_int):
        t0, t1 = K.breaks[i], K.breaks[i + 1]
        if mu is not None:
            br.append(t0 + float(mu) * (t1 - t0))
            cont.append(min(float(bf.continuity), r))
        br.append(t1)
        if i < K.n_int - 1 or K.closed:
            cont.append(min(S, r))
    return np.asarray(br, dtype=float), cont


def _grid_jets(bs: Any, U: np.ndarray, V: np.ndarray, r: int, sides: tuple[str, str]
               ) -> np.ndarray:
    UU, VV = np.meshgrid(U, V, indexing="ij")
    J = bs.jets(UU.ravel(), VV.ravel(), r, r, side_u=sides[0], side_v=sides[1])
    return J.reshape(r + 1, r + 1, U.size, V.size, -1)


def _hermite_nets(G: dict, U: np.ndarray, V: np.ndarray, r: int) -> np.ndarray:
    """Bi-``(2r+1)`` two-point Hermite nets of every cell: ``(Ncu, Ncv, 2r+2, 2r+2, dim)``."""
    Ncu, Ncv = U.size - 1, V.size - 1
    D = 2 * r + 2
    dim = G[("right", "right")].shape[-1]
    hu = np.repeat(np.diff(U), Ncv)
    hv = np.tile(np.diff(V), Ncu)
    N = Ncu * Ncv

    def edge(g0, g1, iv):
        # along u, at the v-breaks iv (slice); data (a, b, iu, iv, x)
        j0 = g0[:, :, :-1, iv].transpose(0, 2, 3, 1, 4).reshape(r + 1, N, (r + 1) * dim)
        j1 = g1[:, :, 1:, iv].transpose(0, 2, 3, 1, 4).reshape(r + 1, N, (r + 1) * dim)
        return hermite_bezier(j0, j1, hu).reshape(N, D, r + 1, dim)

    bottom = edge(G[("right", "right")], G[("left", "right")], slice(0, -1))
    top = edge(G[("right", "left")], G[("left", "left")], slice(1, None))
    j0 = bottom.transpose(2, 0, 1, 3).reshape(r + 1, N * D, dim)
    j1 = top.transpose(2, 0, 1, 3).reshape(r + 1, N * D, dim)
    nets = hermite_bezier(j0, j1, np.repeat(hv, D))  # (N*D, D, dim)
    return nets.reshape(Ncu, Ncv, D, D, dim)


def approximate(bs: Any, tol: float, order: int = 2, check: int = 10,
                reason: str = "", max_breaks: int = 4096) -> BSplineSurface:
    """Approximate a blending surface within ``tol`` (model units) by one C^min(r, S) B-spline
    of degree ``2r + 1``; see the module doc."""
    if not (tol > 0 and math.isfinite(tol)):
        raise InputError(f"tol must be a positive distance, got {tol!r}")
    r = int(order)
    if r < 1:
        raise InputError(f"Hermite order must be at least 1, got {order!r}")
    D = 2 * r + 1
    ku, kv = bs._ku, bs._kv
    U, cont_u = _approx_breaks(ku, bs.bfunction_u, r)
    V, cont_v = _approx_breaks(kv, bs.bfunction_v, r)
    need_u = bs.bfunction_u.order < r or any(c < r for c in cont_u)
    need_v = bs.bfunction_v.order < r or any(c < r for c in cont_v)
    s_fit = np.linspace(0.0, 1.0, 7)
    s_chk = np.linspace(0.0, 1.0, max(int(check), 6) + 1)
    B_fit, B_chk = bernstein_basis(D, s_fit), bernstein_basis(D, s_chk)
    rounds = 0
    while True:
        rounds += 1
        sides_u = ("right", "left") if need_u else ("right",)
        sides_v = ("right", "left") if need_v else ("right",)
        G = {}
        for a in sides_u:
            for b in sides_v:
                G[(a, b)] = _grid_jets(bs, U, V, r, (a, b))
        for a in ("right", "left"):
            for b in ("right", "left"):
                G.setdefault((a, b), G[(a if need_u else "right", b if need_v else "right")])
        nets = _hermite_nets(G, U, V, r)
        errs = _cell_errors(bs, nets, U, V, s_fit, B_fit)
        bad = errs.max(axis=(-1, -2)) > tol
        final = False
        if not bad.any():
            errs = _cell_errors(bs, nets, U, V, s_chk, B_chk)
            bad = errs.max(axis=(-1, -2)) > tol
            final = not bad.any()
        if final:
            break
        if U.size + V.size > max_breaks or rounds > 60:
            raise CadblendError(
                f"blending surface: cannot reach tolerance {tol:.3g} with {U.size - 1} x "
                f"{V.size - 1} cells (largest deviation {float(errs.max()):.3g}); the tolerance "
                "may be below the evaluator's round-off: pass a larger tol"
            )
        e = errs
        e_u = np.maximum(e[..., 1:-1, 0], e[..., 1:-1, -1]).max(axis=-1)  # along u on v-edges
        e_v = np.maximum(e[..., 0, 1:-1], e[..., -1, 1:-1]).max(axis=-1)
        emax = e.max(axis=(-1, -2))
        none = (e_u <= 0.25 * tol) & (e_v <= 0.25 * tol)
        split_u = bad & ((e_u > 0.25 * tol) | none | (e_u >= 0.5 * emax))
        split_v = bad & ((e_v > 0.25 * tol) | none | (e_v >= 0.5 * emax))
        col = split_u.any(axis=1)
        row = split_v.any(axis=0)
        U, cont_u = _bisect(U, cont_u, col, r, ku.closed)
        V, cont_v = _bisect(V, cont_v, row, r, kv.closed)
    dev = float(errs.max())
    P = nets  # (Ncu, Ncv, D+1, D+1, dim)
    cu = _plain_cells(U, ku.closed)
    cv = _plain_cells(V, kv.closed)
    surf = _assemble(P, cu, cv, cont_u, cont_v, False, D, D)
    note = (f"bi-degree-{D} Hermite approximation (order {r}, C^min({r}, S) at the knots) on "
            f"{U.size - 1} x {V.size - 1} cells; max deviation {dev:.3g} <= tol {tol:.3g}, "
            f"measured at {s_chk.size}x{s_chk.size} points per cell; {reason}")
    npts = (U.size - 1) * (V.size - 1) * s_chk.size ** 2
    fid = _fidelity(bs, surf, cu, cv, check, exact_path=False, order=r, extra_note=note,
                    deviation=dev, npts=npts)
    return _with_fidelity(surf, fid)


def _plain_cells(br: np.ndarray, closed: bool) -> _Cells:
    n = br.size - 1
    z = np.zeros(n, dtype=np.intp)
    return _Cells(br, z, np.zeros((n, 2)), np.stack([z, z]), np.zeros((2, n)),
                  np.zeros(br.size, dtype=bool), closed)


def _bisect(br: np.ndarray, cont: list, split: np.ndarray, r: int, closed: bool
            ) -> tuple[np.ndarray, list]:
    if not split.any():
        return br, cont
    new_br = [br[0]]
    new_c: list[float] = []
    n = br.size - 1
    for i in range(n):
        if split[i]:
            new_br.append(0.5 * (br[i] + br[i + 1]))
            new_c.append(float(r))
        new_br.append(br[i + 1])
        if i < n - 1:
            new_c.append(cont[i])
    if closed:
        new_c.append(cont[-1])
    return np.asarray(new_br), new_c


def _cell_errors(bs: Any, nets: np.ndarray, U: np.ndarray, V: np.ndarray, s: np.ndarray,
                 B: np.ndarray) -> np.ndarray:
    """Distance between the nets and the evaluator at ``s x s`` points per cell:
    ``(Ncu, Ncv, k, k)``."""
    Ncu, Ncv = U.size - 1, V.size - 1
    k = s.size
    approx = np.einsum("ia,cdabx,jb->cdijx", B, nets, B, optimize=True)
    uu = (U[:-1, None] + np.diff(U)[:, None] * s[None, :]).ravel()
    vv = (V[:-1, None] + np.diff(V)[:, None] * s[None, :]).ravel()
    UU, VV = np.meshgrid(uu, vv, indexing="ij")
    ref = bs.evaluate(UU.ravel(), VV.ravel()).reshape(Ncu, k, Ncv, k, -1).transpose(0, 2, 1, 3, 4)
    return np.linalg.norm(approx - ref, axis=-1)


