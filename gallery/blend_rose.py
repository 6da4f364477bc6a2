"""The 14-petal rose (Lakså (8.16)) copied by a blending spline and swept into a tube.

Local quadratic Bézier curves interpolate position, first and second derivative at 56 uniform
points (4 per petal, as in the book's Fig. 8.10); with the Beta B-function ``B_2`` the blending
spline is one exact periodic B-spline of degree 2 + 5 = 7 (interior multiplicity 5, ``C^2``).
All petals of the planar rose cross at its centre, so no planar face or planar tube can be made
from it without self-intersection: the rose is lifted out of its plane
(:func:`cadblend.blending.curve_examples.lifted_rose`; branches stay ≥ 0.09 × radius apart) and a
tube of 0.6 mm radius is swept along it (OpenCascade ``MakePipeShell``; its corrected-Frenet
frame comes back turned on this closed spine, the Frenet frame closes, both keep the sections
normal to the spine). The tube is OpenCascade's approximation of the sweep: the reported
deviation is measured (:func:`cadblend.occ.pipe_deviation`): the largest distance of its
surface from the exact tube, on a grid of the sweep surface. (A fixed binormal would close the
tube too, but it tilts the sections where the rose leaves its plane: 0.05 mm thinner, measured.)
"""

from __future__ import annotations

import numpy as np

import cadblend as cb
from cadblend.bfunctions import beta
from cadblend.blending.curve_examples import ROSE_DOMAIN, lifted_rose
from cadblend.nurbs import Fidelity
from cadblend.tools.gallery import GalleryModel

SCALE = 20.0
RADIUS = 0.6


def rose_curve() -> cb.BlendingCurve:
    c = cb.BlendingCurve.copy(lifted_rose, 56, degree=2, bfunction=beta(2, 2), closed=True,
                              domain=ROSE_DOMAIN)
    return c.transformed(SCALE * np.eye(3))


def build() -> GalleryModel:
    curve = rose_curve().to_bspline()  # exact periodic degree-7 B-spline
    solid, dev = cb.occ.pipe(curve, RADIUS, report=True)
    fid = Fidelity(
        exact=False,
        max_deviation=dev,
        continuity=curve.fidelity.continuity,
        note=f"spine: {curve.fidelity.note}; tube: OpenCascade sweep, {dev:.3g} from the exact "
        "tube (distance to the spine, measured on a 17 x 2001 grid of its surface)",
    )
    return GalleryModel(
        shape=solid,
        fidelity=fid,
        surfaces=[],
        description="Lakså (8.16): 14-petal rose, 56 quadratic local Béziers + B_2 (exact "
        "degree 7), lifted and swept as a 0.6 mm tube",
    )
