"""The folders tell the design: every module's imports obey the layers, with no cycles and no private crossings.

The layers, lowest first (docs: README.md, "Design"):

- ``files``: a leaf (the standard library only) that every layer above the maths may import;
- the maths: ``geometry``, ``risk``, ``kinematics`` (``sim/kinematics.py``) and ``guidance``, pure
  NumPy / SciPy / Numba on SI floats (no I/O, no plotting, no Dask; checked on their third-party
  imports too);
- ``scenario.model`` (the typed `Scenario`, its validation, the zone policy and the ``dynamics`` / ``wind``
  keys of ``scenario.flight``), then the rest of ``scenario`` (the file
  format, built-ins, loading, importers);
- ``dynamics``: vehicles flown by JSBSim and the wind's drift (it may use the scenario's projection);
- ``sim``: takes a `Scenario` (it may import ``scenario.model`` and ``dynamics``, never the loading);
- ``api``: the package's ``__init__`` (the curated public API over the layers below);
- ``viz``, then ``experiments``, then ``bench`` (anything but the CLI), then ``cli``.

The check parses every module of ``src/uavdaa`` with `ast` (imports inside functions included) and
asserts that (1) every module belongs to a layer, (2) each import stays within what its layer's row of
`ALLOWED` permits, (3) no modules import each other in a cycle (counting that importing ``a.b.c`` runs
``a/b/__init__.py``), (4) no module imports a private name (``_name``) or private module from another
package. Imports made by ``importlib.import_module`` with a computed name (the CLI's subcommands, the
lazy ``uavdaa.experiments`` namespace) are not seen.

`PENDING` lists the crossings known today that are being removed elsewhere, each with its reason; they
are skipped, and an entry that no check needs any more fails the test (remove it).
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "uavdaa"

MATHS = {"geometry", "risk", "kinematics", "guidance"}
BELOW_VIZ = MATHS | {"files", "scenario.model", "scenario", "dynamics", "sim", "api"}
# layer -> the layers its modules may import (besides their own)
ALLOWED = {
    "errors": set(),
    "files": set(),
    "geometry": set(),
    "risk": set(),
    "kinematics": {"geometry"},
    "guidance": {"geometry", "risk", "kinematics"},
    "scenario.model": MATHS,
    "scenario": MATHS | {"files", "scenario.model"},
    # vehicle dynamics beyond the unicycle (JSBSim, wind): the step loop moves vehicles with it
    "dynamics": MATHS | {"files", "scenario.model", "scenario"},
    "sim": MATHS | {"files", "scenario.model", "dynamics"},
    "api": MATHS | {"files", "scenario.model", "scenario", "dynamics", "sim"},
    "viz": BELOW_VIZ,
    "experiments": BELOW_VIZ | {"viz"},
    # the doors to the outside: MAVLink autopilots, Gymnasium / PettingZoo
    "mavlink": BELOW_VIZ,
    "envs": BELOW_VIZ | {"viz"},
    "bench": BELOW_VIZ | {"viz", "experiments"},
    "cli": BELOW_VIZ | {"viz", "experiments", "bench", "mavlink", "envs"},
}
for _layer, _allowed in ALLOWED.items():
    if _layer != "errors":
        _allowed.add("errors")
# The only third-party imports of the maths layer (plus the standard library's pure modules).
# shapely: GEOS geometry, no I/O; pyrvo: the RVO2 library's ORCA (C++), no I/O, for the ORCA baseline only
MATHS_THIRD_PARTY = {"numpy", "scipy", "numba", "shapely", "pyrvo"}
PURE_STDLIB = {"math", "cmath", "dataclasses", "typing", "__future__", "importlib", "functools", "itertools",
               "collections", "warnings", "enum", "abc", "time", "operator", "types", "contextlib"}
FORBIDDEN_CALLS = {"open", "print", "input", "eval", "exec"}
# Third-party packages only these modules may import.
ONLY_IN = {"dask": ("uavdaa.experiments.dask_executor",), "distributed": ("uavdaa.experiments.dask_executor",),
           "matplotlib": ("uavdaa.viz.",), "pyrvo": ("uavdaa.guidance.orca",)}

# (importing module, imported module): why it is still there. Each is being removed in the lead's
# work on the simulator and the laws; remove its entry with it.
PENDING: dict = {}


# ---------------------------------------------------------------------- reading the package
def read_sources(root: Path = SRC) -> dict:
    """{module name: source text} of every module under ``root`` (the ``uavdaa`` package folder)."""
    out = {}
    for f in sorted(root.rglob("*.py")):
        parts = list(f.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = f.read_text(encoding="utf-8")
    return out


def _is_package(name: str, sources: dict) -> bool:
    return any(m.startswith(name + ".") for m in sources)


def layer_of(module: str) -> str | None:
    """The layer of a ``uavdaa`` module (None: the module belongs to no layer)."""
    parts = module.split(".")
    if module == "uavdaa":
        return "api"
    if module == "uavdaa.__main__":
        return "cli"
    if module == "uavdaa.errors":
        return "errors"  # the one validation error type: a leaf every layer may raise
    if module == "uavdaa.numba_cache":
        return "files"  # a leaf: numba's cache keyed on the package's sources, imported first by uavdaa
    if module in ("uavdaa.scenario.model", "uavdaa.scenario.zonepolicy", "uavdaa.scenario.flight"):
        return "scenario.model"  # the typed Scenario and the zone policy it validates: no I/O
    return parts[1] if parts[1] in ALLOWED else None


def imports(sources: dict, only=None) -> list:
    """Every import of the package (of the modules ``only``) as (importer, imported module, name or None, line).

    ``from a import b`` where ``a.b`` is a module imports the module ``a.b``; relative imports are
    resolved; imports inside functions count.
    """
    out = []
    for mod, text in sources.items():
        if only is not None and mod not in only:
            continue
        pkg = mod if _is_package(mod, sources) else mod.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                out += [(mod, a.name, None, node.lineno) for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = pkg.split(".")[: len(pkg.split(".")) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                for a in node.names:
                    sub = f"{target}.{a.name}"
                    if sub in sources:
                        out.append((mod, sub, None, node.lineno))
                    else:
                        out.append((mod, target, a.name, node.lineno))
    return out


def _own(imported: str) -> bool:
    return imported == "uavdaa" or imported.startswith("uavdaa.")


def _package(module: str) -> str:
    """The top-level package of a module (``uavdaa.scenario.importers.zones`` -> ``uavdaa.scenario``)."""
    return ".".join(module.split(".")[:2])


def _private(module: str, name: str | None) -> bool:
    parts = module.split(".") + ([name] if name else [])
    return any(p.startswith("_") and not (p.startswith("__") and p.endswith("__")) for p in parts)


# ---------------------------------------------------------------------- the checks
def layer_violations(sources: dict, edges: list, pending=PENDING) -> list:
    bad = []
    for mod in sources:
        if layer_of(mod) is None:
            bad.append(f"{mod}: belongs to no layer (add its package to ALLOWED)")
    for mod, imported, name, line in edges:
        if not _own(imported) or (mod, imported) in pending:
            continue
        a, b = layer_of(mod), layer_of(imported)
        if a is None or b is None or a == b:
            continue
        if b not in ALLOWED[a]:
            what = f"{imported}.{name}" if name else imported
            bad.append(f"{mod} (line {line}, layer {a}) imports {what} (layer {b})")
    return bad


def private_crossings(edges: list, pending=PENDING) -> list:
    bad = []
    for mod, imported, name, line in edges:
        if not _own(imported) or (mod, imported) in pending:
            continue
        if _package(mod) != _package(imported) and _private(imported, name):
            what = f"{imported}.{name}" if name else imported
            bad.append(f"{mod} (line {line}) imports the private {what} of another package")
    return bad


def import_graph(sources: dict, edges: list, pending=PENDING) -> dict:
    """{module: set of modules it imports}, with the package ``__init__`` each import runs; PENDING left out."""
    graph = {m: set() for m in sources}
    for mod, imported, _, _ in edges:
        if imported not in sources or (mod, imported) in pending:
            continue
        graph[mod].add(imported)
        # importing a.b.c runs a/__init__ and a/b/__init__: those of packages the importer is not inside
        parts = imported.split(".")
        for k in range(1, len(parts)):
            parent = ".".join(parts[:k])
            if parent in sources and not (mod == parent or mod.startswith(parent + ".")):
                graph[mod].add(parent)
    return graph


def cycles(graph: dict) -> list:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph[v]:
                out.append(sorted(comp))

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 10 * len(graph) + 100))
    try:
        for v in sorted(graph):
            if v not in index:
                visit(v)
    finally:
        sys.setrecursionlimit(limit)
    return sorted(out)


# ---------------------------------------------------------------------- the tests
@pytest.fixture(scope="module")
def sources():
    return read_sources()


@pytest.fixture(scope="module")
def edges(sources):
    return imports(sources)


def _failures(sources: dict, edges: list, pending) -> int:
    return (len(layer_violations(sources, edges, pending)) + len(private_crossings(edges, pending))
            + len(cycles(import_graph(sources, edges, pending))))


def test_every_module_imports_only_lower_layers(sources, edges):
    bad = layer_violations(sources, edges)
    assert not bad, "\n".join(bad)


def test_no_import_cycles(sources, edges):
    found = cycles(import_graph(sources, edges))
    assert not found, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in found)


def test_no_private_imports_across_packages(edges):
    bad = private_crossings(edges)
    assert not bad, "\n".join(bad)


def test_pending_crossings_are_all_still_needed(sources, edges):
    """An entry of PENDING that no check needs any more must be removed, so the set only shrinks to empty."""
    stale = [k for k in PENDING if not _failures(sources, edges, {e: r for e, r in PENDING.items() if e != k})]
    assert not stale, "no longer needed, remove from PENDING: " + ", ".join(f"{a} -> {b}" for a, b in stale)


def test_maths_layer_imports_nothing_impure(sources, edges):
    """The maths modules import only NumPy, SciPy, Numba, pure standard modules and the maths; no I/O calls."""
    maths = {m for m in sources if layer_of(m) in MATHS}
    bad = []
    for mod, imported, _, line in edges:
        if mod not in maths or _own(imported):
            continue
        if imported.split(".")[0] not in MATHS_THIRD_PARTY | PURE_STDLIB:
            bad.append(f"{mod} (line {line}) imports {imported}")
    for mod in sorted(maths):
        for node in ast.walk(ast.parse(sources[mod])):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FORBIDDEN_CALLS:
                bad.append(f"{mod} (line {node.lineno}) calls {node.func.id}()")
    assert not bad, "\n".join(bad)


def test_optional_heavy_packages_stay_in_their_module(edges):
    bad = []
    for mod, imported, _, line in edges:
        top = imported.split(".")[0]
        if top in ONLY_IN and not any(mod == p or (p.endswith(".") and mod.startswith(p)) for p in ONLY_IN[top]):
            bad.append(f"{mod} (line {line}) imports {imported} (only {', '.join(ONLY_IN[top])} may)")
    assert not bad, "\n".join(bad)


def test_the_checks_see_a_new_crossing(sources, edges):
    """Each check fails on a crossing added to the real sources (so none of them passes vacuously)."""

    def _with(module, text):
        new = dict(sources, **{module: sources.get(module, "") + text})
        return new, [e for e in edges if e[0] != module] + imports(new, only={module})

    up = _with( "uavdaa.viz.figures", "\n\ndef _f():\n    from uavdaa.experiments.store import load_results\n")
    assert any("uavdaa.viz.figures" in b and "experiments" in b for b in layer_violations(*up))
    loop = _with("uavdaa.scenario.combine", "\nfrom uavdaa.scenario.io import load_scenario\n")
    assert any({"uavdaa.scenario.combine", "uavdaa.scenario.io"} <= set(c) for c in cycles(import_graph(*loop)))
    private = _with("uavdaa.scenario.io", "\nfrom uavdaa.geometry.arcs import _to_internal\n")
    assert any("_to_internal" in b for b in private_crossings(private[1]))
    stray = _with("uavdaa.stray", "import uavdaa\n")
    assert any("uavdaa.stray: belongs to no layer" in b for b in layer_violations(*stray))


def test_nothing_happens_at_import():
    code = ("import numpy.random as r, uavdaa; s = r.get_state()[1][:4].tolist(); import uavdaa.experiments, "
            "uavdaa.scenario, uavdaa.sim; print(s == r.get_state()[1][:4].tolist())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "True", out.stderr
