"""Writers for OCC, CadQuery and build123d shapes: STEP and STL (3MF, GLB, OpenSCAD to come).

Together with ``cadblend/occ/`` this is the only code that imports OCP. Importing an exporter
without OCP raises :class:`cadblend.errors.MissingDependencyError` with an install hint.
"""

from __future__ import annotations

# first: without OCP this raises MissingDependencyError with an install hint
from cadblend.occ import compat as _compat  # noqa: F401

from .step import export_step, import_step
from .stl import STLReport, export_stl, mesh

__all__ = ["export_step", "import_step", "export_stl", "mesh", "STLReport"]
