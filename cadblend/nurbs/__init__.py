"""The one vocabulary: B-spline and NURBS curves and surfaces, and their exact algebra.

Plain containers of numpy arrays (full knot vectors with repeats, poles ``[..., dim]``, optional
weights) with vectorised evaluation of points and derivatives and the exact operations the
constructions need: knot insertion (Boehm, Lakså (6.14)), knot removal (exact when possible, the
error reported otherwise), degree elevation (Lakså §6.2.7), Bézier extraction and reassembly,
affine reparametrisation, reversal, splitting, and making several curves compatible.

Rational splines are handled in homogeneous coordinates (Lakså §6.6, (6.24)): every algebraic
operation acts on ``(w·x, w)``, which keeps it exact for NURBS too.

Modules:

* :mod:`~cadblend.nurbs.basis`: knot vectors and basis functions (spans, values, derivatives,
  collocation matrices, knot checks and runs).
* :mod:`~cadblend.nurbs.algebra`: exact one-direction algebra on homogeneous poles (insertion,
  removal, elevation, Bézier decomposition, clamping).
* :mod:`~cadblend.nurbs.bernstein`: Bernstein polynomials and their conversions (float and
  exact).
* :mod:`~cadblend.nurbs.spline`: what curves and surfaces share (pole and weight checks, the
  periodic convention, the quotient rule).
* :mod:`~cadblend.nurbs.curve`, :mod:`~cadblend.nurbs.surface`: :class:`BSplineCurve`,
  :class:`BSplineSurface`, :class:`PatchSet`.
* :mod:`~cadblend.nurbs.fidelity`: :class:`Fidelity`.
* :mod:`~cadblend.nurbs.evaluator`: the power-form tables and kernels behind ``evaluate``.
* :mod:`~cadblend.nurbs.stacked`: several curves or surfaces of one space evaluated at once.

This package never imports OCP.
"""

from __future__ import annotations

from .algebra import _clamp as _clamp  # used by cadblend.patches.cardinal
from .algebra import remove_knot_at
from .basis import (
    basis_derivatives,
    basis_functions,
    basis_matrix,
    find_span,
    knot_runs,
    param_pairs,
)
from .curve import BSplineCurve, make_compatible
from .fidelity import Fidelity
from .spline import _rational_derivs_2d as _rational_derivs_2d  # blending._surface_convert
from .surface import BSplineSurface, PatchSet, make_compatible_surfaces

__all__ = [
    "Fidelity",
    "BSplineCurve",
    "BSplineSurface",
    "PatchSet",
    "make_compatible",
    "make_compatible_surfaces",
    "find_span",
    "basis_functions",
    "basis_derivatives",
    "basis_matrix",
    "knot_runs",
    "remove_knot_at",
    "param_pairs",
]
