"""cadblend.occ.shapes and validate: faces, sewing, solids, thickening, validation reports."""

from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.occ

from OCP.BRepCheck import BRepCheck_Analyzer  # noqa: E402
from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox  # noqa: E402
from OCP.TopoDS import TopoDS_Face, TopoDS_Shell, TopoDS_Solid  # noqa: E402

import cadblend as cb  # noqa: E402
from cadblend import errors  # noqa: E402
from cadblend.occ import (  # noqa: E402
    SewReport,
    ValidationReport,
    compat,
    make_solid,
    sew,
    thicken,
    to_face,
    validate,
)

# the 8 corners of a general (non-planar-faced) hexahedron, corner[i][j][k]
RNG = np.random.default_rng(42)
BOX = np.array([[[[i * 2.0, j * 3.0, k * 4.0] for k in (0, 1)] for j in (0, 1)] for i in (0, 1)])
HEX = BOX + RNG.uniform(-0.4, 0.4, BOX.shape)


def bilinear(c00, c10, c01, c11):
    """Bilinear patch S(u, v) with S(0,0)=c00, S(1,0)=c10, S(0,1)=c01, S(1,1)=c11."""
    P = np.array([[c00, c01], [c10, c11]], float)
    return cb.BSplineSurface(1, 1, [0, 0, 1, 1], [0, 0, 1, 1], P)


def hexahedron_faces(C, refine=False):
    """Six bilinear faces of the hexahedron with corners C[i, j, k]; orientations are mixed on
    purpose (make_solid must orient the shell). With ``refine`` the faces are degree-elevated
    and get interior knots, so that neighbours no longer share a parametrisation."""
    faces = [
        bilinear(C[0, 0, 0], C[1, 0, 0], C[0, 1, 0], C[1, 1, 0]),  # k = 0
        bilinear(C[0, 0, 1], C[1, 0, 1], C[0, 1, 1], C[1, 1, 1]),  # k = 1
        bilinear(C[0, 0, 0], C[0, 1, 0], C[0, 0, 1], C[0, 1, 1]),  # i = 0
        bilinear(C[1, 0, 0], C[1, 1, 0], C[1, 0, 1], C[1, 1, 1]),  # i = 1
        bilinear(C[0, 0, 0], C[0, 0, 1], C[1, 0, 0], C[1, 0, 1]),  # j = 0
        bilinear(C[0, 1, 0], C[0, 1, 1], C[1, 1, 0], C[1, 1, 1]),  # j = 1
    ]
    if refine:
        faces = [f.elevate_degree(2, 1).insert_knot(0.3, "u").insert_knot(0.6, "v")
                 for f in faces]
    return faces


def trilinear_volume(C):
    """Exact volume enclosed by the six bilinear faces: divergence theorem, V = 1/3 ∮ x·n dA,
    integrated with Gauss-Legendre rules that are exact for the polynomial integrand."""
    x, w = np.polynomial.legendre.leggauss(4)
    x, w = 0.5 * (x + 1), 0.5 * w
    U, V = np.meshgrid(x, x, indexing="ij")
    W = np.outer(w, w)

    def flux(c00, c10, c01, c11):
        S = (c00 * ((1 - U) * (1 - V))[..., None] + c10 * (U * (1 - V))[..., None]
             + c01 * ((1 - U) * V)[..., None] + c11 * (U * V)[..., None])
        Su = (c10 - c00) * (1 - V)[..., None] + (c11 - c01) * V[..., None]
        Sv = (c01 - c00) * (1 - U)[..., None] + (c11 - c10) * U[..., None]
        return np.sum(W * np.einsum("ijk,ijk->ij", S, np.cross(Su, Sv))) / 3.0

    # outward-oriented versions of the six faces
    return (-flux(C[0, 0, 0], C[1, 0, 0], C[0, 1, 0], C[1, 1, 0])
            + flux(C[0, 0, 1], C[1, 0, 1], C[0, 1, 1], C[1, 1, 1])
            - flux(C[0, 0, 0], C[0, 1, 0], C[0, 0, 1], C[0, 1, 1])
            + flux(C[1, 0, 0], C[1, 1, 0], C[1, 0, 1], C[1, 1, 1])
            - flux(C[0, 0, 0], C[0, 0, 1], C[1, 0, 0], C[1, 0, 1])
            + flux(C[0, 1, 0], C[0, 1, 1], C[1, 1, 0], C[1, 1, 1]))


def test_to_face_is_valid_and_bounded_by_the_surface():
    s = hexahedron_faces(HEX, refine=True)[0]
    f = to_face(s)
    assert isinstance(f, TopoDS_Face) and BRepCheck_Analyzer(f).IsValid()
    r = validate(f)
    assert r.n_faces == 1 and r.n_edges == 4 and r.n_free_edges == 4 and not r.closed
    assert r.volume is None
    assert to_face(f) is f


def test_to_face_collapsed_side_gives_degenerate_edge():
    # a triangle-shaped patch: the v = 1 side collapses into one point
    P = np.array([[[0, 0, 0], [0, 1, 0.2], [0, 2, 0]], [[1, 0, 0], [1, 1, 0.5], [0, 2, 0]],
                  [[2, 0, 0], [2, 1, 0.2], [0, 2, 0]]], float).transpose(1, 0, 2)
    s = cb.BSplineSurface(2, 2, [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1], P)
    f = to_face(s)
    assert BRepCheck_Analyzer(f).IsValid()
    assert validate(f).n_free_edges == 3  # the degenerate edge is not a free edge


@pytest.mark.parametrize("refine", [False, True])
def test_six_bspline_faces_make_exact_solid(refine):
    faces = hexahedron_faces(HEX, refine=refine)
    shell, rep = sew(faces, report=True)
    assert isinstance(shell, TopoDS_Shell) and isinstance(rep, SewReport)
    assert rep.n_faces == 6 and rep.n_free_edges == 0 and rep.n_contiguous_edges == 12
    assert rep.n_multiple_edges == 0
    solid = make_solid(shell)
    assert isinstance(solid, TopoDS_Solid)
    r = validate(solid)
    exact = trilinear_volume(HEX)
    assert r.valid and r.closed and r.n_faces == 6 and r.n_free_edges == 0
    assert r.volume == pytest.approx(exact, rel=1e-9)
    # an axis-parallel box: 2 x 3 x 4
    box = make_solid(hexahedron_faces(BOX, refine=refine))  # sews on its own
    assert validate(box).volume == pytest.approx(24.0, rel=1e-9)
    assert validate(box).area == pytest.approx(2 * (6 + 8 + 12), rel=1e-9)


def test_make_solid_orients_an_inside_out_shell():
    shell = sew(hexahedron_faces(BOX))
    inside_out = compat.as_shell(shell.Reversed())
    solid = make_solid(inside_out)
    assert validate(solid).volume == pytest.approx(24.0, rel=1e-9)
    again = make_solid(compat.as_solid(solid.Reversed()))
    assert validate(again).volume == pytest.approx(24.0, rel=1e-9)


def test_open_shell_reports_free_edges_and_refuses_solid():
    faces = [f for i, f in enumerate(hexahedron_faces(BOX)) if i != 1]  # the z = 4 lid missing
    shell, rep = sew(faces, report=True)
    assert rep.n_free_edges == 4
    mids = rep.free_edge_midpoints
    assert mids.shape == (4, 3) and np.allclose(mids[:, 2], 4.0)
    with pytest.raises(errors.CompatibilityError, match="4 free edges"):
        sew(faces, closed=True)
    with pytest.raises(errors.CompatibilityError, match="open"):
        make_solid(shell)


def test_sew_gaps_and_disconnected_pieces():
    faces = hexahedron_faces(BOX)
    moved = bilinear(*(np.array(c) + [0, 0, 1e-3] for c in
                       ([0, 0, 4], [2, 0, 4], [0, 3, 4], [2, 3, 4])))
    with pytest.raises(errors.CompatibilityError):
        make_solid(faces[:1] + [moved] + faces[2:])
    # a larger tolerance bridges the 1e-3 gap
    solid = make_solid(faces[:1] + [moved] + faces[2:], tol=1e-2)
    assert validate(solid).valid
    far = bilinear([10, 10, 10], [11, 10, 10], [10, 11, 10], [11, 11, 10])
    with pytest.raises(errors.CompatibilityError, match="fall apart"):
        sew([faces[0], far])
    with pytest.raises(errors.InputError):
        sew([])


def test_sew_accepts_patchset_faces_and_wrappers():
    faces = hexahedron_faces(BOX)
    ps = cb.PatchSet(faces)
    assert validate(make_solid(sew(ps))).volume == pytest.approx(24.0, rel=1e-9)
    mixed = [to_face(faces[0])] + faces[1:]
    assert validate(sew(mixed)).closed


def wavy_surface(n=6):
    u = np.linspace(0, 1, n)
    P = np.array([[[10 * a, 10 * b, 0.8 * np.sin(3 * a) * np.cos(2 * b)] for b in u] for a in u])
    k = np.r_[0, 0, 0, 0, np.linspace(0, 1, n - 2)[1:-1], 1, 1, 1, 1]
    return cb.BSplineSurface(3, 3, k, k, P)


@pytest.mark.parametrize("thickness", [0.5, -0.5])
def test_thicken_open_bspline_face(thickness):
    s = wavy_surface()
    solid = thicken(s, thickness)
    r = validate(solid)
    assert isinstance(solid, TopoDS_Solid)
    assert r.valid and r.closed and r.n_faces == 6
    area = validate(to_face(s)).area
    assert r.volume > 0
    assert r.volume == pytest.approx(area * abs(thickness), rel=0.02)


def test_thicken_rejects_bad_thickness():
    with pytest.raises(errors.InputError, match="non-zero"):
        thicken(wavy_surface(), 0.0)
    with pytest.raises(errors.InputError, match="join"):
        thicken(wavy_surface(), 1.0, join="round")


def test_validate_known_box():
    box = BRepPrimAPI_MakeBox(10.0, 20.0, 30.0).Shape()
    r = validate(box)
    assert isinstance(r, ValidationReport)
    assert r.valid and r.closed
    assert (r.shape_type, r.n_solids, r.n_shells, r.n_faces, r.n_edges, r.n_free_edges) == \
        ("Solid", 1, 1, 6, 12, 0)
    assert r.max_tolerance == pytest.approx(1e-7)
    assert r.area == pytest.approx(2 * (200 + 300 + 600), rel=1e-12)
    assert r.volume == pytest.approx(6000.0, rel=1e-12)
    text = str(r)
    assert text.startswith("Solid: valid, closed, 6 faces, 0 free edges")
    assert "volume 6000" in text
    with pytest.raises(errors.InputError):
        validate(42)


def test_validate_seams_and_poles_are_not_free_edges():
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder, BRepPrimAPI_MakeSphere
    from OCP.gp import gp_Pnt

    cyl = validate(BRepPrimAPI_MakeCylinder(2.0, 5.0).Shape())
    assert cyl.closed and cyl.n_free_edges == 0 and cyl.n_faces == 3
    assert cyl.volume == pytest.approx(np.pi * 4 * 5, rel=1e-9)
    sph = validate(BRepPrimAPI_MakeSphere(gp_Pnt(0, 0, 0), 3.0).Shape())
    assert sph.closed and sph.n_free_edges == 0
    assert sph.volume == pytest.approx(4 / 3 * np.pi * 27, rel=1e-9)


def test_wrappers_of_cadquery_or_build123d():
    try:
        import cadquery as cq

        obj = cq.Workplane().box(1, 2, 3)
        two = cq.Workplane().box(1, 1, 1).union(cq.Workplane().box(1, 1, 1).translate((3, 0, 0)))
        assert validate(two.solids()).n_solids == 2  # a Workplane of several objects
        assy = cq.Assembly().add(cq.Workplane().box(1, 1, 1)).add(
            cq.Workplane().sphere(1), loc=cq.Location(cq.Vector(5, 0, 0)))
        assert validate(assy).n_solids == 2
    except ImportError:
        import build123d as bd
        obj = bd.Box(1, 2, 3)
    r = validate(obj)
    assert r.volume == pytest.approx(6.0, rel=1e-12) and r.valid
