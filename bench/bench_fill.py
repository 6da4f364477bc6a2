"""N-sided holes in a unit sphere: ``cadblend.fill`` beside OCCT's ``BRepFill_Filling``, one run.

The holes (N = 3..6): the unit sphere below the circle ``z = 0.5`` cut into N segments
(``BRepPrimAPI_MakeSphere`` with the angle ``2 pi / N``, turned about z); the hole is bounded by
their N top arcs, each segment is the neighbour of its arc. The exact answer is the spherical cap
(height 0.5). Both methods get the same OCC edges and faces:

* ``BRepFill_Filling(3, 15, 2, False, 1e-5, 1e-4, 0.01, 0.1, 8, 9)`` (the parameters of
  CadQuery's ``makeNSidedSurface`` and build123d's ``make_surface``) with every edge added at
  ``GeomAbs_C0`` (their default) and, with its face, at ``GeomAbs_G1``; ``GeomAbs_G2`` is tried
  too (OCCT refuses it);
* ``cadblend.fill(edges, faces)``, which reads the OCC objects itself inside the timed call.

Every result is measured the same way, with OCC's own tools on the OCC faces
(``cadblend.occ.to_face`` for cadblend's quads): 200 points of the boundary circle are projected
on the fill (``GeomAPI_ProjectPointOnSurf``, nearest face): the distance is the *boundary gap*,
the angle between the fill's normal there (``GeomLProp_SLProps``) and the sphere's is the
*boundary normal angle*; 11 x 36 points of the exact cap are projected on the fill: the largest
distance divided by the cap height is the *interior deviation*. Across cadblend's internal seams
(the spokes between its quads) the normal angle is compared at 99 points per spoke; OCCT's fill is
one face and has none. OCC's projection is accurate to about 1e-11 in distance and 2e-8 rad in
the normal it evaluates there, which bounds what it can see of cadblend's fill; the row "own
report" gives cadblend's measurement by exact evaluation (the quads' edges are the boundary
curves' halves). Times are the best of five calls (the 2-core machine is shared), each on the
hole turned by another angle about z (new poles, the same cap: no cache can serve a repeat); ratios
are cadblend / OCCT G1.

    python bench/bench_fill.py [--n 3 4 5 6]
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

Z0 = 0.5
CAP = 1.0 - Z0
TIMED = 5  # timed calls per method and N, each on a hole of its own


def occ_sphere_hole(n: int, z0: float = Z0, turn: float = 0.0) -> tuple[list, list]:
    """The N top arcs (``TopoDS_Edge``, with their pcurves on the faces) and the N sphere
    segments (``TopoDS_Face``) around the hole above ``z = z0`` in the unit sphere, the
    segments turned by ``turn`` (radians) about z (the same hole, other poles)."""
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.BRepBuilderAPI import BRepBuilderAPI_Transform
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeSphere
    from OCP.gp import gp_Ax1, gp_Ax2, gp_Dir, gp_Pnt, gp_Trsf
    from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE
    from OCP.TopExp import TopExp_Explorer

    import cadblend as cb

    compat = cb.occ.compat
    edges, faces = [], []
    for i in range(n):
        seg = BRepPrimAPI_MakeSphere(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 1.0,
                                     -math.pi / 2, math.asin(z0), 2 * math.pi / n).Shape()
        tr = gp_Trsf()
        tr.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 2 * math.pi * i / n + turn)
        seg = BRepBuilderAPI_Transform(seg, tr, True).Shape()
        face = compat.as_face(TopExp_Explorer(seg, TopAbs_FACE).Current())
        ex = TopExp_Explorer(face, TopAbs_EDGE)
        while ex.More():
            e = compat.downcast(ex.Current())
            if not BRep_Tool.Degenerated_s(e):
                c = BRepAdaptor_Curve(e)
                p = c.Value(0.5 * (c.FirstParameter() + c.LastParameter()))
                if abs(p.Z() - z0) < 1e-9:
                    edges.append(e)
            ex.Next()
        faces.append(face)
    return edges, faces


# ------------------------------------------------------------------------------------------------
# the two methods
# ------------------------------------------------------------------------------------------------


def occt_fill(edges, faces, order: str):
    """``BRepFill_Filling`` with the edges at ``order`` (C0, G1, G2): (face, seconds)."""
    from OCP.BRepFill import BRepFill_Filling
    from OCP.GeomAbs import GeomAbs_C0, GeomAbs_G1, GeomAbs_G2

    shape = {"C0": GeomAbs_C0, "G1": GeomAbs_G1, "G2": GeomAbs_G2}[order]
    t0 = time.perf_counter()
    f = BRepFill_Filling(3, 15, 2, False, 1e-5, 1e-4, 0.01, 0.1, 8, 9)
    for e, face in zip(edges, faces, strict=True):
        if order == "C0":
            f.Add(e, shape, True)
        else:
            f.Add(e, face, shape, True)
    f.Build()
    dt = time.perf_counter() - t0
    if not f.IsDone():
        raise RuntimeError("BRepFill_Filling: not done")
    return [f.Face()], dt


def cadblend_fill(edges, faces):
    """``cadblend.fill``: (quads as faces, seconds, report)."""
    import cadblend as cb

    t0 = time.perf_counter()
    ps, rep = cb.fill(edges, faces, report=True)
    dt = time.perf_counter() - t0
    return ps, dt, rep


def best_of(run, holes):
    """The fastest of ``run(edges, faces)`` over the holes (each call gets a hole it has not
    seen: nothing either method keeps between calls can make a repeated input faster)."""
    best = None
    for edges, faces in holes:
        out = run(edges, faces)
        if best is None or out[1] < best[1]:
            best = out
    return best


# ------------------------------------------------------------------------------------------------
# measuring (the same OCC tools for both)
# ------------------------------------------------------------------------------------------------


def _surfaces(faces):
    from OCP.BRep import BRep_Tool

    import cadblend as cb

    return [cb.occ.compat.geom_downcast(BRep_Tool.Surface_s(f)) for f in faces]


def _nearest(surfaces, p):
    """(distance, unit normal) of the nearest of the surfaces to the point ``p``."""
    from OCP.GeomAPI import GeomAPI_ProjectPointOnSurf
    from OCP.GeomLProp import GeomLProp_SLProps
    from OCP.gp import gp_Pnt

    best = None
    for s in surfaces:
        pr = GeomAPI_ProjectPointOnSurf(gp_Pnt(*map(float, p)), s)
        if pr.NbPoints() == 0:
            continue
        d = pr.LowerDistance()
        if best is None or d < best[0]:
            u, v = pr.LowerDistanceParameters()
            props = GeomLProp_SLProps(s, u, v, 1, 1e-9)
            n = None
            if props.IsNormalDefined():
                nn = props.Normal()
                n = np.array([nn.X(), nn.Y(), nn.Z()])
            best = (d, n)
    return best


def measure(faces) -> dict:
    """Boundary gap, boundary normal angle (rad) and interior deviation / cap height."""
    surfaces = _surfaces(faces)
    r0 = math.sqrt(1 - Z0 * Z0)
    gaps, angles = [], []
    for a in np.linspace(0.0, 2 * math.pi, 200, endpoint=False):
        p = np.array([r0 * math.cos(a), r0 * math.sin(a), Z0])
        d, n = _nearest(surfaces, p)
        gaps.append(d)
        if n is not None:
            angles.append(math.acos(min(1.0, abs(float(n @ p)))))
    dev = []
    for lat in np.linspace(math.asin(Z0), math.pi / 2, 12)[1:]:
        for a in np.linspace(0.0, 2 * math.pi, 36, endpoint=False):
            p = np.array([math.cos(lat) * math.cos(a), math.cos(lat) * math.sin(a),
                          math.sin(lat)])
            dev.append(_nearest(surfaces, p)[0])
    return {"gap": max(gaps), "angle": max(angles), "dev": max(dev) / CAP}


def seam_angle(ps) -> float:
    """The largest normal angle (rad) across cadblend's spokes, from the quads themselves."""
    t = np.linspace(0.0, 1.0, 101)[1:-1]
    one = np.ones_like(t)
    worst = 0.0
    for k in range(len(ps)):
        a, b = ps[k], ps[(k + 1) % len(ps)]
        na = np.cross(a.evaluate(one, t, du=1), a.evaluate(one, t, dv=1))
        nb = np.cross(b.evaluate(t, one, du=1), b.evaluate(t, one, dv=1))
        c = np.linalg.norm(np.cross(na, nb), axis=1) / np.abs(np.sum(na * nb, axis=1))
        worst = max(worst, float(np.max(np.arctan(c))))
    return worst


def shape_of(faces) -> str:
    surfaces = _surfaces(faces)
    degs = {(s.UDegree(), s.VDegree()) for s in surfaces}
    poles = {(s.NbUPoles(), s.NbVPoles()) for s in surfaces}
    deg = "/".join(f"{u}x{v}" for u, v in sorted(degs))
    pol = "/".join(f"{u}x{v}" for u, v in sorted(poles))
    return f"{len(faces)} x deg {deg}, {pol} poles" if len(faces) > 1 else f"deg {deg}, {pol}"


# ------------------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, nargs="*", default=[3, 4, 5, 6])
    args = ap.parse_args(argv)

    import cadblend as cb

    head = (f"{'N':>2} {'method':<14} {'gap':>9} {'angle bnd':>10} {'angle seams':>11} "
            f"{'dev/cap':>9} {'shape':<34} {'ms':>7}")
    print(head)
    print("-" * len(head))
    summary = []
    for n in args.n:
        cadblend_fill(*occ_sphere_hole(n, turn=0.5))  # the first call pays the imports
        # each timed call gets the hole turned by another angle about z (the same cap)
        holes = [occ_sphere_hole(n, turn=0.1 * (k + 1)) for k in range(TIMED)]
        rows = {}
        for order in ("C0", "G1", "G2"):
            try:
                fs, dt = best_of(lambda e, f, o=order: occt_fill(e, f, o), holes)
            except Exception as exc:  # OCCT refuses G2
                print(f"{n:>2} {'OCCT ' + order:<14} refused: {type(exc).__name__}: {exc}")
                continue
            m = measure(fs)
            rows[order] = (m, dt)
            print(f"{n:>2} {'OCCT ' + order:<14} {m['gap']:9.2e} {m['angle']:10.2e} "
                  f"{'-':>11} {m['dev']:9.2e} {shape_of(fs):<34} {dt * 1e3:7.1f}")
        ps, dt, rep = best_of(cadblend_fill, holes)
        occ_faces = [cb.occ.to_face(q) for q in ps]
        m = measure(occ_faces)
        seams = seam_angle(ps)
        print(f"{n:>2} {'cadblend G1':<14} {m['gap']:9.2e} {m['angle']:10.2e} {seams:11.2e} "
              f"{m['dev']:9.2e} {shape_of(occ_faces):<34} {dt * 1e3:7.1f}")
        print(f"{'':>2} {'  (own report)':<14} {rep.boundary_gap:9.2e} "
              f"{max(rep.boundary_angles.values()):10.2e} {max(rep.seam_angles.values()):11.2e}"
              f"   continuity reached {rep.continuity}, largest curvature jump "
              f"{max(rep.boundary_curvature_jumps.values()):.2g}")
        g1 = rows.get("G1")
        if g1:
            summary.append((n, g1[0]["dev"] / m["dev"], g1[0]["angle"] / max(m["angle"], 1e-300),
                            dt / g1[1]))
    print()
    print("ratios (OCCT G1 / cadblend for deviation and boundary angle; cadblend / OCCT G1 time)")
    for n, dev, ang, t in summary:
        print(f"  N = {n}: interior deviation {dev:8.1f}x smaller, boundary angle {ang:9.2g}x "
              f"smaller, time {t:5.1f}x")


if __name__ == "__main__":
    main()
