"""build123d front end: cadblend surfaces and constructions as build123d ``Face``/``Shell``/
``Solid``/``Edge``/``Wire`` (build123d is imported only when a function is called).

Example::

    import build123d as bd
    import cadblend.bd as cbd

    edges = bd.Rectangle(10, 8).edges()
    face = cbd.coons(*edges)                  # build123d Face
    plate = cbd.coons(*edges, thickness=1)    # build123d Solid
"""

from __future__ import annotations

from ._frontend import FrontEnd

_fe = FrontEnd("build123d", "build123d")

face = _fe.face
edge = _fe.edge
wire = _fe.wire
shell = _fe.shell
solid = _fe.solid
curve = _fe.curve
surface = _fe.surface
coons = _fe.coons
gordon = _fe.gordon
coons_bicubic = _fe.coons_bicubic
coons_g1 = _fe.coons_g1

blend_edge = _fe.blend_edge
blend_wire = _fe.blend_wire

__all__ = ["face", "edge", "wire", "shell", "solid", "curve", "surface", "coons", "gordon"]
__all__ += ["coons_bicubic", "coons_g1"]
__all__ += ["blend_edge", "blend_wire"]
