"""The boundaries of the code base, checked: no import circle, math without OCP, explicit names.

* Every module of ``cadblend/`` and ``exporters/`` is read with :mod:`ast` (imports inside
  functions included, ``if TYPE_CHECKING:`` blocks left out) and the import graph has no circle
  (a package importing its own submodules in ``__init__`` is not one).
* The math modules (everything but the OCC adapter, the exporters, the front ends, the gallery
  runner and the command line) import, in a fresh interpreter, without loading any ``OCP``,
  CadQuery or build123d module, and none of them names ``cadblend.occ`` or ``OCP`` in an
  import anywhere (only ``cadblend._inputs``, the edge, hands host objects to the adapter).
* Nothing in code, docs, gallery, benchmarks or tests refers outside the repository.
* Every name in ``__all__`` of ``cadblend``, ``cadblend.cq`` and ``cadblend.bd`` resolves and
  ``dir()`` lists it; no submodule of the packages is hidden behind a function of its name.
"""

from __future__ import annotations

import ast
import importlib
import json
import os
import pkgutil
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TOPS = ("cadblend", "exporters")

#: modules that may import OCP (and the OCC adapter): the adapter, the exporters, the front ends
EDGE = ("cadblend.occ", "exporters", "cadblend.cq", "cadblend.bd", "cadblend._frontend",
        "cadblend.cq_plugin", "cadblend.bd_objects", "cadblend.tools", "cadblend.__main__")


def _modules() -> dict[str, tuple[Path, bool]]:
    """Dotted name -> (file, is a package) for every module of cadblend/ and exporters/."""
    out = {}
    for top in TOPS:
        for f in sorted((ROOT / top).rglob("*.py")):
            parts = list(f.relative_to(ROOT).with_suffix("").parts)
            pkg = parts[-1] == "__init__"
            out[".".join(parts[:-1] if pkg else parts)] = (f, pkg)
    return out


MODULES = _modules()


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imported_names(name: str) -> set[str]:
    """Every dotted name the module imports anywhere (functions included), outside
    ``if TYPE_CHECKING:`` blocks; ``from a import b`` gives ``a.b`` when that is a module."""
    path, is_pkg = MODULES[name]
    package = name if is_pkg else name.rpartition(".")[0]
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for n in node.orelse:
                visit(n)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                found.add(sub if sub in MODULES else base)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(ast.parse(path.read_text(encoding="utf-8")))
    return found


def _import_graph() -> dict[str, set[str]]:
    graph = {}
    for name, (_, is_pkg) in MODULES.items():
        edges = set()
        for target in _imported_names(name):
            while target and target not in MODULES:  # `import a.b.c` of a name inside a module
                target = target.rpartition(".")[0]
            if not target or target == name:
                continue
            if is_pkg and target.startswith(name + "."):  # a package importing its submodule
                continue
            edges.add(target)
        graph[name] = edges
    return graph


def _circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return out


def _is_edge(name: str) -> bool:
    return any(name == e or name.startswith(e + ".") for e in EDGE)


MATH = sorted(n for n in MODULES if not _is_edge(n))


def test_the_walk_sees_every_kind_of_import():
    graph = _import_graph()
    assert len(MODULES) > 60
    # a relative import inside a function (the edge handing host objects to the adapter)
    assert "cadblend.occ" in graph["cadblend._inputs"]
    # from-imports of a module and of a name, relative to a package and to a module
    assert "cadblend.subdivision.schemes" in graph["cadblend.subdivision.limit"]
    assert "cadblend.occ.compat" in graph["exporters.step"]
    # TYPE_CHECKING imports are left out: cadblend/__init__ names .occ only there
    assert "cadblend.occ" not in graph["cadblend"]


def test_no_import_circle():
    circles = _circles(_import_graph())
    assert not circles, "import circles: " + "; ".join(" <-> ".join(c) for c in circles)


def test_math_modules_name_neither_occ_nor_ocp():
    bad = {}
    for name in MATH:
        if name == "cadblend._inputs":  # the edge: hands host objects to the adapter
            continue
        hits = sorted(t for t in _imported_names(name)
                      if t.split(".")[0] in ("OCP", "cadquery", "build123d")
                      or t == "cadblend.occ" or t.startswith("cadblend.occ."))
        if hits:
            bad[name] = hits
    assert not bad, f"math modules importing the OCC side: {bad}"


def test_the_shared_front_end_reaches_ocp_only_through_the_adapter():
    """``cadblend._frontend`` (what ``cadblend.cq`` and ``cadblend.bd`` share) may call the OCC
    adapter but imports no OCP module itself: host shapes are unwrapped in ``cadblend.occ``."""
    hits = sorted(t for t in _imported_names("cadblend._frontend") if t.split(".")[0] == "OCP")
    assert not hits, f"cadblend._frontend imports {hits}"


def test_math_modules_load_no_ocp():
    code = textwrap.dedent(f"""
        import importlib, json, sys
        for name in {MATH!r}:
            importlib.import_module(name)
        loaded = sorted(m for m in sys.modules
                        if m.split(".")[0] in ("OCP", "cadquery", "build123d")
                        or m == "cadblend.occ" or m.startswith("cadblend.occ."))
        print(json.dumps({{"n": len({MATH!r}), "loaded": loaded}}))
    """)
    env = {**os.environ, "PYTHONPATH": str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", "")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                         cwd=ROOT, timeout=300)
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert res["n"] == len(MATH) > 40
    assert res["loaded"] == [], f"importing the math modules loaded {res['loaded'][:10]}"


@pytest.mark.parametrize("module", ["cadblend", "cadblend.cq", "cadblend.bd"])
def test_public_names_resolve_and_are_listed(module):
    if module == "cadblend":
        pytest.importorskip("OCP")  # cadblend.occ is one of the names
    mod = importlib.import_module(module)
    names = mod.__all__
    assert len(names) == len(set(names)), "a name is listed twice"
    listed = dir(mod)
    for name in names:
        assert getattr(mod, name) is not None, name
        assert name in listed, f"dir({module}) does not list {name}"
    with pytest.raises(AttributeError):
        mod.no_such_name  # noqa: B018


PACKAGES = ["cadblend", "cadblend.nurbs", "cadblend.bfunctions", "cadblend.patches",
            "cadblend.occ", "cadblend.blending", "cadblend.subdivision",
            "cadblend.subdivision.schemes", "exporters"]


@pytest.mark.parametrize("package", PACKAGES)
def test_no_submodule_hidden_behind_a_function(package):
    pytest.importorskip("OCP")
    pkg = importlib.import_module(package)
    for info in pkgutil.iter_modules(pkg.__path__):
        sub = importlib.import_module(f"{package}.{info.name}")
        if hasattr(pkg, info.name):
            assert getattr(pkg, info.name) is sub, (
                f"{package}.{info.name} is a {type(getattr(pkg, info.name)).__name__}, "
                "not the module")


#: what a clone of the repository does not have: the development machine's shared folder and
#: its notes, an absolute path of one machine, the tracker's issue numbers
OUTSIDE = re.compile(r"\.\./shared|/work/|CADBLEND_SHARED|the digest|digest's|anchors-[a-z]"
                     r"|research note|\bissue \d+", re.IGNORECASE)


def test_nothing_refers_outside_the_repository():
    """Code, docs, gallery, benchmarks and tests cite books, papers and public URLs only."""
    hits = []
    for top in ("cadblend", "exporters", "gallery", "bench", "docs", "tests"):
        for path in sorted((ROOT / top).rglob("*")):
            if path.suffix not in (".py", ".md", ".toml", ".json") or "__pycache__" in path.parts:
                continue
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                if OUTSIDE.search(line) and path.name != "test_architecture.py":
                    hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    for name in ("README.md", "pyproject.toml"):
        for n, line in enumerate((ROOT / name).read_text(encoding="utf-8").splitlines(), 1):
            if OUTSIDE.search(line):
                hits.append(f"{name}:{n}: {line.strip()}")
    assert not hits, "\n".join(hits)
