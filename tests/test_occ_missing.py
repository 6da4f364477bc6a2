"""Without OCP, importing the adapter or an exporter raises MissingDependencyError with a hint."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest


@pytest.mark.parametrize("module", ["cadblend.occ", "exporters.step"])
def test_missing_ocp_gives_install_hint(module):
    code = textwrap.dedent(f"""
        import sys
        sys.modules["OCP"] = None  # makes `import OCP` fail like a missing package
        from cadblend.errors import MissingDependencyError
        try:
            import {module}
        except MissingDependencyError as exc:
            assert isinstance(exc, ImportError)
            msg = str(exc)
            assert "pip install cadblend[ocp]" in msg and "CadQuery" in msg and "build123d" in msg
            print("OK")
        else:
            raise SystemExit("no error")
    """)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = {**os.environ, "PYTHONPATH": root + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "OK"
