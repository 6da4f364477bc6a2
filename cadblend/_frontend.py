"""What the CadQuery and build123d front ends share: wrap cadblend results in the host's classes.

Both hosts wrap OCP shapes the same way (``Face(topods_face)``, ``shape.wrapped``), so one
:class:`FrontEnd` serves both; :mod:`cadblend.cq` and :mod:`cadblend.bd` name the package and
export its bound methods.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from typing import Any

from .errors import CompatibilityError, GeometryError, InputError, MissingDependencyError
from .nurbs import BSplineCurve, BSplineSurface, PatchSet


class FrontEnd:
    """Functions returning ``package``'s Face/Shell/Solid/Edge/Wire objects."""

    def __init__(self, package: str, extra: str) -> None:
        self.package = package
        self.extra = extra

    def module(self) -> Any:
        try:
            return importlib.import_module(self.package)
        except ImportError as exc:
            raise MissingDependencyError(
                f"this front end needs {self.package}: pip install 'cadblend[{self.extra}]' ({exc})"
            ) from exc

    def _wrap(self, kind: str, shape: Any) -> Any:
        return getattr(self.module(), kind)(shape)

    @staticmethod
    def _occ() -> Any:
        from . import occ

        return occ

    # -- from cadblend to the host ------------------------------------------------------------
    def face(self, surface: Any) -> Any:
        """A host ``Face`` of a cadblend surface (exact: same poles, knots and weights), of a
        blending surface (through its ``.to_bspline()``, :class:`cadblend.BlendingSurface`) or
        of a host face (returned as a host face).

        A set of patches — a :class:`~cadblend.nurbs.PatchSet` or anything with
        ``.to_patchset()`` (``cb.PatchComplex``, ``cb.StarJunction``, scattered-data and
        triangle surfaces) — gives its one ``Face`` when it holds a single patch, and otherwise
        the sewn ``Shell`` of its faces, as :meth:`shell` makes it (a shell, not a compound:
        the faces share their edges)."""
        if hasattr(surface, "to_patchset") or isinstance(surface, PatchSet):
            patches = surface.to_patchset() if hasattr(surface, "to_patchset") else surface
            if len(patches) == 1:
                return self.face(patches[0])
            return self._wrap("Shell", self._sewn(patches, None))
        return self._wrap("Face", self._occ().to_face(self._surface(surface, "face")))

    def _surface(self, obj: Any, what: str) -> Any:
        """One surface or face of what a user passes to :meth:`face` or :meth:`solid`: a
        BlendingSurface is converted, a host face unwrapped; anything else is refused naming
        what it is and what to pass instead."""
        if isinstance(obj, BSplineSurface):
            return obj
        if hasattr(obj, "to_bspline") and not isinstance(obj, BSplineCurve):
            obj = obj.to_bspline()
            if isinstance(obj, BSplineSurface):
                return obj
        return self._occ().shapes.one_surface(obj, what)

    def edge(self, curve: BSplineCurve) -> Any:
        """A host ``Edge`` of a cadblend curve (exact)."""
        return self._wrap("Edge", self._occ().to_edge(curve))

    def wire(self, curves: Iterable[BSplineCurve]) -> Any:
        """A host ``Wire`` through consecutive curves."""
        return self._wrap("Wire", self._occ().to_wire(list(curves)))

    def shell(self, surfaces: PatchSet | Iterable[Any], tol: float | None = None) -> Any:
        """The sewn ``Shell`` of several surfaces or faces. A PatchSet that lists its shared
        edges (or a ``cb.PatchComplex`` / ``cb.StarJunction``) goes through
        :func:`cadblend.occ.to_shell`: its free edges are then exactly the outer boundary plus one
        closed wire per hole."""
        return self._wrap("Shell", self._sewn(surfaces, tol))

    def _sewn(self, obj: Any, tol: float | None) -> Any:
        occ = self._occ()
        if hasattr(obj, "to_patchset"):
            obj = obj.to_patchset()
        if isinstance(obj, PatchSet) and obj.shared:
            return occ.to_shell(obj, tol)
        return occ.sew(obj, tol)

    def solid(self, obj: Any, thickness: float | None = None, tol: float | None = None) -> Any:
        """A ``Solid``: a closed set of surfaces sewn and closed; one surface closed in one
        direction (a tube, two open end loops) capped with planar ends
        (:func:`cadblend.occ.capped_solid`); or, with ``thickness``, an open surface/face/shell
        thickened (positive along the surface normal; refused at or beyond the smallest radius
        of curvature on that side, see :func:`cadblend.occ.thicken`). BlendingSurfaces
        (``.to_bspline()``) and patch complexes (``.to_patchset()``) are converted first."""
        occ = self._occ()
        if hasattr(obj, "to_bspline") and not isinstance(obj, (BSplineSurface, BSplineCurve)):
            obj = self._surface(obj, "solid")
        if thickness is not None:
            if isinstance(obj, BSplineSurface):
                obj = occ.to_face(obj)
            elif isinstance(obj, (PatchSet, list, tuple)) or hasattr(obj, "to_patchset"):
                obj = self._sewn(obj, tol)
            return self._wrap("Solid", occ.thicken(occ.compat.unwrap(obj), thickness, tol=tol))
        if isinstance(obj, BSplineSurface):
            try:
                return self._wrap("Solid", occ.capped_solid(obj))
            except (CompatibilityError, GeometryError) as exc:
                raise InputError(
                    "solid: one open surface is not a solid and it is not a tube either (closed "
                    f"in one direction) that planar caps could close ({exc}); pass "
                    "thickness=..., or several surfaces that close up") from exc
        if hasattr(obj, "to_patchset") or isinstance(obj, PatchSet) and obj.shared:
            return self._wrap("Solid", occ.make_solid(self._sewn(obj, tol)))
        items = obj if isinstance(obj, (PatchSet, list, tuple)) else [obj]
        return self._wrap("Solid", occ.make_solid(occ.sew(items, tol, closed=True)))

    # -- from the host to cadblend ------------------------------------------------------------
    def curve(self, edge: Any) -> BSplineCurve:
        """The exact B-spline of a host edge or wire (see :func:`cadblend.occ.curve_from`)."""
        return self._occ().curve_from(edge)

    def surface(self, face: Any) -> BSplineSurface:
        """The exact B-spline surface of a host face."""
        return self._occ().surface_from(face)

    # -- constructions returning host objects -------------------------------------------------
    def coons(self, *edges: Any, thickness: float | None = None, **options: Any) -> Any:
        """A Coons patch (Lakså (9.38)) of four edges as a host ``Face``, or a thickened
        ``Solid`` when ``thickness`` is given. ``options`` go to :func:`cadblend.coons`
        (``tol``, and ``blend``/``exact``/``fit_tol`` for a B-function-blended patch)."""
        from .patches.coons import coons

        surface = coons(*edges, **options)
        return self.solid(surface, thickness) if thickness is not None else self.face(surface)

    def coons_bicubic(self, c0: Any, c1: Any, g0: Any, g1: Any, **options: Any) -> Any:
        """A bicubic Coons patch (Lakså (9.39)) as a host ``Face``: the boundaries ``c0, c1,
        g0, g1`` and the keyword-only cross-derivatives ``c2, c3, g2, g3`` of
        :func:`cadblend.coons_bicubic` (edges, B-splines, vectors or functions) and its
        options."""
        from .patches.coons_bicubic import coons_bicubic

        return self.face(coons_bicubic(c0, c1, g0, g1, **options))

    def coons_g1(
        self, edges: Iterable[Any], faces: Iterable[Any], *, thickness: float | None = None,
        **options: Any,
    ) -> Any:
        """A host ``Face`` closing the hole bounded by four ``edges`` and tangent (G1) to the
        host ``faces`` beside them (one per edge, or None), see :func:`cadblend.coons_g1`;
        a thickened ``Solid`` with ``thickness``. The measured normal angles are in the
        surface's fidelity: use :func:`cadblend.coons_g1` with ``report=True`` to get them."""
        from .patches.coons_g1 import coons_g1

        surface = coons_g1(list(edges), list(faces), **options)
        return self.solid(surface, thickness) if thickness is not None else self.face(surface)

    def blend_edge(self, curve: Any, tol: float | None = None) -> Any:
        """A host ``Edge`` of a blending curve (Lakså §8.2, :class:`cadblend.BlendingCurve`) on
        its exact B-spline/NURBS, or on the approximation to ``tol`` where no exact one exists
        (see :meth:`cadblend.BlendingCurve.to_bspline`)."""
        return self.edge(curve.to_bspline(tol))

    def blend_wire(self, curves: Iterable[Any], tol: float | None = None) -> Any:
        """A host ``Wire`` through consecutive blending curves (each converted as in
        :meth:`blend_edge`)."""
        return self.wire([c.to_bspline(tol) for c in curves])

    def gordon(self, profiles: Any, guides: Any, *, solid: bool = False,
               thickness: float | None = None, **options: Any) -> Any:
        """A Gordon surface (Lakså (9.41)) of a curve network as a host ``Face``.

        ``profiles`` and ``guides`` are host edges or wires (or anything
        :func:`cadblend.gordon` accepts, with the same ``options``). With ``solid=True`` a
        network closed in one direction (a fuselage, a nacelle) becomes a ``Solid`` with planar
        caps on its open ends; with ``thickness`` an open surface is thickened instead."""
        from .patches.gordon import gordon

        surface = gordon(profiles, guides, **options)
        if solid:
            return self._wrap("Solid", self._occ().capped_solid(surface))
        return self.solid(surface, thickness) if thickness is not None else self.face(surface)

    def fill(self, boundary: Iterable[Any], neighbours: Iterable[Any], continuity: str = "G1", *,
             faces: bool = False, tol: float | None = None, **options: Any) -> Any:
        """An N-sided hole (N = 3..6) closed by N quads G1 to the host ``neighbours`` faces
        along the ``boundary`` edges (see :func:`cadblend.fill`): the sewn host ``Shell``, or
        with ``faces=True`` the list of host ``Face`` objects. The measured continuity is in
        :func:`cadblend.fill`'s result (``report=True``)."""
        from .patches.fill import fill

        patches = fill(list(boundary), list(neighbours), continuity, tol=tol, **options)
        if faces:
            return [self.face(s) for s in patches]
        return self.shell(patches, tol)
