"""Errors raised by :mod:`cadblend.subdivision` (subclasses of ``cadblend.errors.InputError``)."""

from __future__ import annotations

from ..errors import GeometryError, InputError

__all__ = [
    "MeshError",
    "EmptyMeshError",
    "NonManifoldError",
    "OrientationError",
    "FaceTypeError",
    "DegenerateFaceError",
    "GeometryError",
]


class MeshError(InputError):
    """A control mesh is malformed (shape, indices, topology)."""


class EmptyMeshError(MeshError):
    """A control mesh has no vertices or no faces."""


class NonManifoldError(MeshError):
    """An edge is used by more than two faces, or a vertex's faces do not form one fan."""


class OrientationError(MeshError):
    """Two faces sharing an edge traverse it in the same direction (inconsistent winding)."""


class FaceTypeError(MeshError):
    """A scheme got faces it cannot handle (e.g. quads for Loop, triangles for Kobbelt)."""


class DegenerateFaceError(MeshError):
    """A face has fewer than three vertices or repeats a vertex."""
