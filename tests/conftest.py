"""Test set-up: tests marked ``cadquery``, ``build123d`` or ``render`` run only where that
package is installed (CadQuery 2.8 and build123d 0.13 cannot share one environment: they pin
OCP 7.9 and 8.0). Such tests are *deselected*, not skipped, and the header says which."""

from __future__ import annotations

import importlib.util

_NEEDS = {"cadquery": "cadquery", "build123d": "build123d", "render": "pyvista", "occ": "OCP"}


def _missing() -> set[str]:
    return {mark for mark, mod in _NEEDS.items() if importlib.util.find_spec(mod) is None}


def pytest_report_header(config):
    missing = _missing()
    have = sorted(set(_NEEDS) - missing)
    return [f"cadblend: optional packages present for marks {have}; deselecting marks "
            f"{sorted(missing)}"]


def pytest_collection_modifyitems(config, items):
    missing = _missing()
    if not missing:
        return
    keep, drop = [], []
    for item in items:
        (drop if any(item.get_closest_marker(m) for m in missing) else keep).append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep


# files that import OCP at module level cannot even be collected without it
collect_ignore_glob = [] if importlib.util.find_spec("OCP") else [
    "test_occ*.py", "test_export*.py", "test_coons_occ.py", "test_gallery.py"]
