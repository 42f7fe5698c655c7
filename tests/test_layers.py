"""The maths layer (geometry, risk, guidance, kinematics) is pure: no I/O, no plotting, no Dask.

An import check on the source: the modules of the maths layer import only NumPy, SciPy, Numba, the
standard library's pure modules and each other.
"""
import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "uavdaa"
MATHS = [*sorted((SRC / "geometry").glob("*.py")), *sorted((SRC / "risk").glob("*.py")),
         *sorted((SRC / "guidance").glob("*.py")), SRC / "sim" / "kinematics.py"]
ALLOWED_TOP = {"numpy", "scipy", "numba", "math", "dataclasses", "typing", "__future__", "importlib", "functools",
               "itertools", "collections", "warnings", "enum", "abc", "time", "cmath", "operator"}
ALLOWED_OWN = ("uavdaa.geometry", "uavdaa.risk", "uavdaa.guidance", "uavdaa.sim.kinematics")
FORBIDDEN_NAMES = {"open", "print", "input", "eval", "exec"}


def _imports(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                yield "uavdaa." + (node.module or "")
            else:
                yield node.module or ""


def test_maths_layer_imports_nothing_impure():
    bad = []
    for f in MATHS:
        tree = ast.parse(f.read_text())
        for name in _imports(tree):
            top = name.split(".")[0]
            if top == "uavdaa":
                if not name.startswith(ALLOWED_OWN) and name != "uavdaa":
                    bad.append(f"{f.relative_to(SRC)} imports {name}")
            elif top not in ALLOWED_TOP:
                bad.append(f"{f.relative_to(SRC)} imports {name}")
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in FORBIDDEN_NAMES:
                bad.append(f"{f.relative_to(SRC)} calls {node.func.id}()")
    assert not bad, "\n".join(bad)


def test_nothing_happens_at_import():
    import subprocess
    import sys

    code = ("import numpy.random as r, uavdaa; s = r.get_state()[1][:4].tolist(); import uavdaa.experiments, "
            "uavdaa.scenario, uavdaa.sim; print(s == r.get_state()[1][:4].tolist())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.strip() == "True", out.stderr
