"""Spec files: every declarative gallery model rebuilds to the same solid; bad files say where."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from cadblend.tools.spec import SCHEMA_PATH, SpecError, build_spec, load_spec, parse_param, schema

ROOT = Path(__file__).resolve().parent.parent
SPECS = sorted((ROOT / "gallery" / "specs").glob("*.toml"))


def _spec_text(name):
    """The text of the gallery spec ``name``."""
    return (ROOT / "gallery" / "specs" / f"{name}.toml").read_text(encoding="utf-8")


def test_published_schema_is_the_registry_schema():
    assert json.loads(SCHEMA_PATH.read_text(encoding="utf-8")) == json.loads(json.dumps(schema()))


def test_every_gallery_model_has_its_spec():
    """Every gallery model that builds a shape (the others are pictures of B-functions and
    subdivision meshes) is also a spec file, and every spec file has its gallery model."""
    models = {p.stem for p in (ROOT / "gallery").glob("*.py")
              if "\ndef build(" in p.read_text(encoding="utf-8")}
    assert len(models) == 18
    assert {p.stem for p in SPECS} == models


@pytest.mark.occ
@pytest.mark.parametrize("spec", SPECS, ids=[p.stem for p in SPECS])
def test_spec_builds_the_gallery_solid(spec):
    from cadblend import occ
    from cadblend.tools.gallery import load_script

    built = build_spec(spec)
    model = load_script(ROOT / "gallery" / f"{spec.stem}.py").build()
    a, b = occ.validate(built.shape), occ.validate(model.shape)
    assert a.valid and a.closed == b.closed == model.expect_closed
    if b.closed:
        assert a.volume == pytest.approx(b.volume, rel=1e-9)
    else:
        assert a.n_free_edges == b.n_free_edges
    assert a.area == pytest.approx(b.area, rel=1e-9)
    assert a.n_faces == b.n_faces


def _write(tmp_path, text, name="m.toml"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


BASE = """\
[parameters]
thickness = 2.0

[curves.a]
type = "line"
from = [0, 0, 0]
to = [10, 0, 0]

[curves.b]
type = "line"
from = [10, 0, 0]
to = [10, 10, 0]

[curves.c]
type = "line"
from = [10, 10, 0]
to = [0, 10, 0]

[curves.d]
type = "line"
from = [0, 10, 0]
to = [0, 0, 0]

[surfaces.s]
type = "coons"
curves = ["a", "b", "c", "d"]

[solid]
type = "thicken"
surface = "s"
thickness = "$thickness"
"""


@pytest.mark.occ
def test_parameters_default_and_override(tmp_path):
    from cadblend import occ

    p = _write(tmp_path, BASE)
    assert occ.validate(build_spec(p).shape).volume == pytest.approx(200.0, rel=1e-12)
    assert occ.validate(build_spec(p, {"thickness": 3}).shape).volume == pytest.approx(300.0)
    with pytest.raises(SpecError, match="no parameter 'height'"):
        load_spec(p, {"height": 1.0})
    with pytest.raises(SpecError, match="expected a value like"):
        load_spec(p, {"thickness": "thick"})


def test_json_is_accepted(tmp_path):
    import tomllib

    data = tomllib.loads(BASE)
    p = _write(tmp_path, json.dumps(data, indent=1), "m.json")
    spec = load_spec(p)
    assert spec.data["solid"]["thickness"] == 2.0
    bad = dict(data, solid={**data["solid"], "colour": "red"})
    p2 = _write(tmp_path, json.dumps(bad, indent=1), "bad.json")
    with pytest.raises(SpecError) as e:
        load_spec(p2)
    lines = p2.read_text(encoding="utf-8").splitlines()
    line = next(i for i, t in enumerate(lines, 1) if '"colour"' in t)
    assert e.value.line == line and e.value.key == "solid.colour"


@pytest.mark.parametrize("edit, key, line, what", [
    ('degree = 3\n', "curves.a.degree", 7, "unknown key 'degree'"),
    ('to = [10, 0, "x"]\n', "curves.a.to[2]", 7, "is not of type 'number'"),
    ('type = "spline"\n', "curves.a.type", 7, "unknown type 'spline'"),
])
def test_bad_keys_give_file_line_and_key(tmp_path, edit, key, line, what):
    lines = BASE.splitlines(keepends=True)
    # replace line 7 (`to = [10, 0, 0]` of curve a) by the edit, or insert before it
    if edit.startswith(("to", "type")):
        idx = 6 if edit.startswith("to") else 4
        lines[idx] = edit
        line = idx + 1
    else:
        lines.insert(6, edit)
    p = _write(tmp_path, "".join(lines))
    with pytest.raises(SpecError) as e:
        load_spec(p)
    assert e.value.file == str(p) and e.value.key == key and e.value.line == line, str(e.value)
    assert what in str(e.value) and str(e.value).startswith(f"{p}:{line}: {key}: ")


@pytest.mark.occ
def test_curves_that_do_not_meet_name_the_surface(tmp_path):
    p = _write(tmp_path, BASE.replace("to = [10, 10, 0]", "to = [10, 10, 0.5]", 1))
    with pytest.raises(SpecError) as e:
        build_spec(p)
    assert e.value.key == "surfaces.s" and e.value.line == 24
    assert "coons failed" in str(e.value)


TUBES = _spec_text("fill_three_tubes")


def _line_of(text, needle, after=""):
    """The line of the first ``needle`` after the first ``after``."""
    lines = text.splitlines()
    start = next(i for i, t in enumerate(lines) if after in t) if after else 0
    return next(i for i, t in enumerate(lines[start:], start + 1) if needle in t)


def _build_error(tmp_path, text) -> SpecError:
    """The SpecError that building the spec ``text`` raises."""
    p = _write(tmp_path, text)
    with pytest.raises(SpecError) as e:
        build_spec(p)
    return e.value


@pytest.mark.occ
def test_fill_with_an_unknown_neighbour_says_where(tmp_path):
    text = TUBES.replace('"tube1_up", "strip1"', '"tube1_up", "strip9"', 1)
    err = _build_error(tmp_path, text)
    assert err.key == "surfaces.fill_up.neighbours[3]"
    assert err.line == _line_of(text, "neighbours", "[surfaces.fill_up]")
    assert "no surface named 'strip9'" in str(err) and "strip1" in str(err)


@pytest.mark.occ
def test_fill_whose_boundary_does_not_close_says_where(tmp_path):
    text = TUBES.replace('"arc1_up", "crotch1"', '"arc1_up", "crotch1_moved"', 1) + (
        '\n[curves.crotch1_moved]\ntype = "bezier"\n'
        "poles = [[0, 0, 0], [1, 0, 0], [2, 1, 0], [3, 1, 0]]\n")
    p = _write(tmp_path, text)
    with pytest.raises(SpecError) as e:
        build_spec(p)
    assert e.value.key == "surfaces.fill_up"
    assert e.value.line == _line_of(text, "[surfaces.fill_up]")
    assert "fill failed" in str(e.value) and "not closed" in str(e.value)


@pytest.mark.occ
def test_sewn_names_one_quad_of_a_fill(tmp_path):
    quads = ", ".join(f'"fill_up[{k}]"' for k in range(6))
    text = TUBES.replace('"fill_up", "fill_down"', f'{quads}, "fill_down"', 1)
    a = build_spec(_write(tmp_path, text))
    from cadblend import occ

    ref = build_spec(ROOT / "gallery" / "specs" / "fill_three_tubes.toml")
    assert occ.validate(a.shape).volume == pytest.approx(occ.validate(ref.shape).volume,
                                                         rel=1e-12)
    p = _write(tmp_path, text.replace('"fill_up[5]"', '"fill_up[6]"'), "bad.toml")
    with pytest.raises(SpecError) as e:
        build_spec(p)
    assert e.value.key == "solid.surfaces[11]" and "has 6 patches, no patch [6]" in str(e.value)
    assert e.value.line == _line_of(text, "surfaces =", "[solid]")


def test_unknown_parameter_reference_and_missing_solid(tmp_path):
    p = _write(tmp_path, BASE.replace('"$thickness"', '"$thick"'))
    with pytest.raises(SpecError) as e:
        load_spec(p)
    assert e.value.key == "solid.thickness" and e.value.line == 31
    p = _write(tmp_path, BASE.split("[solid]")[0])
    with pytest.raises(SpecError, match="'solid' is a required property"):
        load_spec(p)


def test_parse_param():
    assert parse_param("thickness=3") == ("thickness", 3)
    assert parse_param("t=2.5") == ("t", 2.5)
    assert parse_param("flag=true") == ("flag", True)
    assert parse_param("name=hello") == ("name", "hello")
    with pytest.raises(ValueError):
        parse_param("nothing")


def test_arc_is_exact():
    from cadblend.tools.spec_types import circular_arc

    a, m, b = np.array([10.0, 0, 0]), np.array([0, 10.0, 0]), np.array([-10.0, 0, 0])
    for end in (b, np.array([0, -10.0, 0]), np.array([10 * np.cos(0.3), -10 * np.sin(0.3), 0])):
        c = circular_arc(a, m, end)
        P = c.evaluate(np.linspace(0, 1, 401))
        assert np.max(np.abs(np.linalg.norm(P, axis=1) - 10.0)) < 1e-12
        assert np.allclose(P[0], a) and np.allclose(P[-1], end, atol=1e-12)
        # the arc passes through the middle point
        assert np.min(np.linalg.norm(P - m, axis=1)) < 0.1
    with pytest.raises(ValueError, match="on a line"):
        circular_arc(a, (a + b) / 2, b)


HOLE = ROOT / "gallery" / "specs" / "junction_cylinder_hole.toml"


@pytest.mark.occ
@pytest.mark.parametrize("old, new, key, what", [
    # after double_knot the complex has 5 x 6 vertices: row 5 does not exist
    ("vertex = [1, 3]", "vertex = [5, 3]", "surfaces.holed.operations[7].vertex",
     "vertex [5, 3] is outside the 5 x 6 vertices"),
    ("vertices = [[2, 0], [2, 1], [2, 4], [2, 5]]", "vertices = [[2, 0], [2, 9]]",
     "surfaces.holed.operations[1].vertices", "vertex [2, 9] is outside the 5 x 6 vertices"),
    ("index = 1", "index = 0", "surfaces.holed.operations[0]",
     "double_knot failed: double_knot: u-line 0 is not an interior line"),
])
def test_bad_complex_gives_file_line_and_key(tmp_path, old, new, key, what):
    text = HOLE.read_text(encoding="utf-8")
    assert old in text
    p = _write(tmp_path, text.replace(old, new, 1))
    with pytest.raises(SpecError) as e:
        build_spec(p)
    lines = p.read_text(encoding="utf-8").splitlines()
    target = new if key.endswith(("vertex", "vertices")) else "[[surfaces.holed.operations]]"
    line = (next(i for i, t in enumerate(lines, 1) if t == new) if target == new else
            [i for i, t in enumerate(lines, 1) if t == target][0])
    assert e.value.file == str(p) and e.value.key == key and e.value.line == line, str(e.value)
    assert what in str(e.value) and str(e.value).startswith(f"{p}:{line}: {key}: ")


def test_complex_operation_schema_names_the_key(tmp_path):
    text = HOLE.read_text(encoding="utf-8")
    p = _write(tmp_path, text.replace("radians = 0.15", "radians = 0.15\nturn = 1", 1))
    with pytest.raises(SpecError) as e:
        load_spec(p)
    lines = p.read_text(encoding="utf-8").splitlines()
    line = next(i for i, t in enumerate(lines, 1) if t == "turn = 1")
    assert e.value.key == "surfaces.holed.operations[3].turn" and e.value.line == line
    assert "unknown key 'turn'" in str(e.value)


@pytest.mark.occ
def test_add_hole_is_double_knot_and_shared_copies(tmp_path):
    """``add_hole u 1 (1, 4)`` frees the copies of rows 2, 3 only: the same complex as doubling
    the line and making rows 0, 1, 4, 5 share their partners (Lakså (12.34))."""
    from cadblend import occ

    text = HOLE.read_text(encoding="utf-8")
    ops = ('op = "double_knot"\ndirection = "u"\nindex = 1\n\n[[surfaces.holed.operations]]\n'
           'op = "remove"\nvertices = [[2, 0], [2, 1], [2, 4], [2, 5]]\n')
    assert ops in text
    p = _write(tmp_path, text.replace(ops, 'op = "add_hole"\ndirection = "u"\nline = 1\n'
                                           'span = [1, 4]\n'))
    a, b = occ.validate(build_spec(p).shape), occ.validate(build_spec(HOLE).shape)
    assert a.valid and a.closed and a.n_faces == b.n_faces == 72
    assert a.volume == pytest.approx(b.volume, rel=1e-12)


def test_a_complex_is_refused_by_one_face_solids(tmp_path):
    text = HOLE.read_text(encoding="utf-8").replace('type = "thicken"', 'type = "blend"')
    p = _write(tmp_path, text.replace("thickness = 1.2", ""))
    with pytest.raises(SpecError) as e:
        build_spec(p)
    assert e.value.key == "solid.surface" and "complex of 24 faces" in str(e.value)


LID = _spec_text("lid")


@pytest.mark.occ
def test_coons_g1_with_an_unknown_neighbour_or_a_gap_says_where(tmp_path):
    text = LID.replace('"wall_back", "wall_left"]', '"wall_back", "wall_lft"]', 1)
    err = _build_error(tmp_path, text)
    assert err.key == "surfaces.top.neighbours[3]"
    assert err.line == _line_of(text, "neighbours", "[surfaces.top]")
    assert "no surface named 'wall_lft'" in str(err)
    # a rim lifted off its wall: the patch's boundary no longer closes
    text = LID.replace("[0.0, 0.0, 40.0],\n    [20.0, 0.0, 40.0],",
                       "[0.0, 0.0, 41.0],\n    [20.0, 0.0, 40.0],", 1)
    assert _build_error(tmp_path, text).key.startswith("surfaces.top")


@pytest.mark.occ
def test_scattered_with_too_few_values_says_where(tmp_path):
    text = _spec_text("terrain")
    cut = text.index("values = [") + len("values = [")
    text = text[:cut] + text[cut:].split("\n", 2)[2]  # drop the first value
    err = _build_error(tmp_path, text)
    assert err.key == "surfaces.top.values"
    assert "150 points need 150 values, got 149" in str(err)


@pytest.mark.occ
@pytest.mark.parametrize("model, old, new, key, what", [
    ("triangle_sphere", "point = 5\noffset", "point = 6\noffset",
     "surfaces.sphere.operations[2].point", "no defining point 6 (the surface has 6"),
    ("triangle_sphere", "degrees = 90.0", "degrees = 90.0\nradians = 1.0",
     "surfaces.sphere.operations[1]", "give exactly one of degrees and radians"),
    ("junction_star", 'vertex = "U1"', 'vertex = "U3"', "surfaces.star.operations[5].vertex",
     "no vertex 'U3' (a star of 3 lines has indices 0..2)"),
    ("junction_star", "lines = 3", "lines = 3\nradius = 2.0", "surfaces.star.surface",
     "radius 2 puts the layout outside the surface's domain"),
    ("blend_cardioid", 'example = "cardioid"', 'example = "cardioid"\ncurve = "x"',
     "curves.cardioid.example", "give exactly one of example and curve"),
    ("lowrank_panel", 'method = "coons"', 'method = "coons"\nrotate_degrees = 10.0',
     "surfaces.coons.method", "rotate/rotate_degrees are CR2I's options"),
    ("blend_surface", "major_radius = 3.0", "major_radius = 3.0\nradius = 1.0",
     "surfaces.torus.radius", "the torus example has no parameter radius"),
    ("blend_surface", 'surfaces = ["torus", "sphere", "sea_shell"]',
     'surface = "torus"\nsurfaces = ["torus"]', "solid.surface",
     "give exactly one of surface and surfaces"),
    ("junction_plate_holes", 'local = "hermite"', "", "surfaces.holed.degree",
     "degree is the degree of Hermite local patches"),
])
def test_bad_new_types_give_file_line_and_key(tmp_path, model, old, new, key, what):
    text = _spec_text(model)
    assert old in text
    text = text.replace(old, new, 1)
    err = _build_error(tmp_path, text)
    assert err.key == key and what in str(err), str(err)
    assert str(err).startswith(f"{err.file}:{err.line}: {key}: ")
    field = key.split(".")[-1].split("[")[0]
    lines = text.splitlines()
    # the line is the key's own line, or the header of the table that holds it
    assert (lines[err.line - 1].startswith(field) or lines[err.line - 1].startswith("[")
            or lines[err.line - 1].startswith("op =")), lines[err.line - 1]


@pytest.mark.occ
def test_sphere_triangles_without_operations_is_the_sphere(tmp_path):
    """Identity matrices give the exact sphere: volume 4/3 π r³ to the faces' round-off."""
    from cadblend import occ

    text = _spec_text("triangle_sphere").split("[[surfaces.sphere.operations]]")[0]
    built = build_spec(_write(tmp_path, text + '[solid]\ntype = "closed"\nsurfaces = ["sphere"]\n'))
    r = occ.validate(built.shape)
    assert r.valid and r.closed and r.n_faces == 24
    assert r.volume == pytest.approx(4 / 3 * np.pi * 20.0 ** 3, rel=1e-9)
    assert r.area == pytest.approx(4 * np.pi * 20.0 ** 2, rel=1e-9)
    assert built.surfaces["sphere"].fidelity.exact


@pytest.mark.occ
def test_cylinder_and_disc_sectors_close_a_can(tmp_path):
    """Three tube pieces, two discs of three sectors: the exact cylinder (π r² h, 2π r (r + h))."""
    from cadblend import occ

    text = """
[surfaces.tube]
type = "cylinder_sectors"
sectors = 3
radius = 4.0
z0 = 0.0
z1 = 10.0

[surfaces.bottom]
type = "disc_sectors"
sectors = 3
radius = 4.0
up = false

[surfaces.top]
type = "disc_sectors"
sectors = 3
radius = 4.0
center = [0.0, 0.0, 10.0]

[solid]
type = "closed"
surfaces = ["tube", "bottom", "top"]
"""
    r = occ.validate(build_spec(_write(tmp_path, text)).shape)
    assert r.valid and r.closed and r.n_faces == 3 + 9 + 9
    assert r.volume == pytest.approx(np.pi * 16 * 10, rel=1e-9)
    assert r.area == pytest.approx(2 * np.pi * 4 * (4 + 10), rel=1e-9)


def test_blending_copy_of_a_spec_curve_reproduces_it():
    """A copy of a cubic with cubic local curves and B_3 reproduces it (Lakså §8.2.3): the exact
    B-spline of the copy lies on the cubic."""
    from cadblend.tools.spec import BuildContext, Spec
    from cadblend.tools.spec_registry import REGISTRY

    cubic = REGISTRY[("curve", "bezier")].build(
        {"poles": [[0, 0, 0], [1, 2, 0], [3, -1, 1], [4, 0, 0]]}, None)
    spec = Spec(Path("x.toml"), {}, {}, {})
    ctx = BuildContext(spec, curves={"c": cubic})
    c = REGISTRY[("curve", "blending_copy")].build(
        {"curve": "c", "points": 5, "degree": 3, "bfunction": {"type": "beta", "a": 3}}, ctx)
    t = np.linspace(0, 1, 101)
    assert c.fidelity.exact
    assert np.abs(c.evaluate(t) - cubic.evaluate(t)).max() < 1e-12


@pytest.mark.occ
def test_a_swept_tube_reports_its_measured_deviation():
    """The rose's tube is OpenCascade's approximation: the spec says so, with the deviation the
    gallery measures; an extruded exact curve stays exact."""
    from cadblend.tools.gallery import load_script

    tube = build_spec(ROOT / "gallery" / "specs" / "blend_rose.toml")
    model = load_script(ROOT / "gallery" / "blend_rose.py").build()
    assert not tube.fidelity.exact and not model.fidelity.exact
    assert tube.fidelity.max_deviation == pytest.approx(model.fidelity.max_deviation, rel=1e-9)
    assert 0 < tube.fidelity.max_deviation < 1e-4 * 0.6
    prism = build_spec(ROOT / "gallery" / "specs" / "blend_cardioid.toml")
    assert prism.fidelity.exact and prism.fidelity.max_deviation < 1e-12
