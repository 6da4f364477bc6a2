"""Gallery: the seven subdivision schemes of Lakså Ch. 10 on a cube, a tetrahedron and a torus.

One PNG: a row per scheme, three columns per control mesh (levels 1, 2, 3), the control net drawn
as a wire over each surface. Triangle schemes (Loop, sqrt3, Butterfly) get the cube and torus split
into triangles; Kobbelt (quads only) gets the tetrahedron split into quads linearly. What is shown
is the level-k *cage*, not the limit surface (OpenSubdiv's distinction).

``render(path)`` needs pyvista (imported inside, so this module imports without it); it renders
off-screen. Run ``python gallery/subdivision_schemes.py [out.png]``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import cadblend.subdivision as sd

SCHEMES = ("catmull_clark", "doo_sabin", "mid_edge", "kobbelt", "loop", "sqrt3", "butterfly")
TITLES = {
    "catmull_clark": "Catmull-Clark",
    "doo_sabin": "Doo-Sabin",
    "mid_edge": "Mid-Edge",
    "kobbelt": "Kobbelt (interp.)",
    "loop": "Loop",
    "sqrt3": "sqrt(3)",
    "butterfly": "mod. Butterfly (interp.)",
}


def control_meshes() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Cube (quads), tetrahedron (triangles), torus (8 x 4 quad grid)."""
    cube_v = np.array([[x, y, z] for z in (0, 1) for y in (0, 1) for x in (0, 1)], float) - 0.5
    cube_q = np.array([(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2),
                       (1, 3, 7, 5)])
    tet_v = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], float) * 0.6
    tet_f = np.array([[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]])
    nu, nv = 8, 4
    u = 2 * np.pi * np.arange(nu) / nu
    v = 2 * np.pi * (np.arange(nv) + 0.5) / nv
    U, W = np.meshgrid(u, v, indexing="ij")
    poles = np.stack([(0.8 + 0.35 * np.cos(W)) * np.cos(U), (0.8 + 0.35 * np.cos(W)) * np.sin(U),
                      0.35 * np.sin(W)], -1)
    torus = sd.control_mesh(poles, periodic_u=True, periodic_v=True)
    return {"cube": (cube_v, cube_q), "tetrahedron": (tet_v, tet_f), "torus": torus}


def scheme_input(scheme: str, mesh: tuple[np.ndarray, np.ndarray]) -> tuple:
    v, f = mesh
    k = np.asarray(f).shape[1]
    if scheme in ("loop", "sqrt3", "butterfly") and k != 3:
        return sd.triangulate(mesh)
    if scheme == "kobbelt" and k != 4:
        return sd.quadrangulate(mesh)
    return mesh


def _poly(pv, v: np.ndarray, faces) -> object:
    if isinstance(faces, np.ndarray):
        cells = np.hstack([np.full((len(faces), 1), faces.shape[1]), faces]).ravel()
    else:
        cells = np.concatenate([np.r_[len(p), p] for p in faces])
    return pv.PolyData(np.asarray(v, float), cells)


def render(path: str | Path, levels: tuple[int, ...] = (1, 2, 3), panel: int = 200,
           schemes: tuple[str, ...] = SCHEMES) -> Path:
    """Write one PNG with every scheme x control mesh x level; returns the path."""
    import pyvista as pv

    pv.OFF_SCREEN = True
    meshes = control_meshes()
    names = list(meshes)
    ncol = len(names) * len(levels)
    plotter = pv.Plotter(shape=(len(schemes), ncol), off_screen=True,
                         window_size=(panel * ncol, panel * len(schemes)), border=False)
    for r, scheme in enumerate(schemes):
        for m, name in enumerate(names):
            base = scheme_input(scheme, meshes[name])
            cage = _poly(pv, *base)
            for li, level in enumerate(levels):
                v, f = sd.SCHEMES[scheme](base, level)
                plotter.subplot(r, m * len(levels) + li)
                plotter.set_background("white")
                plotter.add_mesh(_poly(pv, v, f), color="#8fb3d9", show_edges=level < 3,
                                 edge_color="#34495e", line_width=0.5, smooth_shading=False)
                plotter.add_mesh(cage.extract_all_edges(), color="#c0392b", line_width=1.0)
                label = f"{TITLES[scheme]}\n{name}, level {level}" if li == 0 else f"level {level}"
                plotter.add_text(label, font_size=7, color="black", position="upper_left")
                plotter.camera_position = "iso"
                plotter.reset_camera(bounds=cage.bounds)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    plotter.screenshot(str(path))
    plotter.close()
    return path


if __name__ == "__main__":
    import sys

    out = sys.argv[1] if len(sys.argv) > 1 else "gallery/out/subdivision_schemes.png"
    print(render(out))
