"""Fuzzing the scenario loader and the CLI: every mutation of a valid file runs or fails cleanly.

A clean failure is exit code 2 with one line on stderr that names a field, no traceback, and no
output file left behind.
"""
import copy
import json

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uavdaa.cli.main import main
from uavdaa.scenario.builtin import builtin_dict

BASE = builtin_dict("paper")
BASE["parameters"]["time_limit"] = 20.0

BAD_VALUES = st.one_of(
    st.just("text"), st.just(None), st.just(True), st.just([]), st.just({}), st.just([1, 2, 3]),
    st.just(float("nan")), st.just(float("inf")), st.just(-float("inf")), st.just(1e308), st.just(-1e308),
    st.just(1e-308), st.just(0), st.just(-1), st.just(-0.0), st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


ALL_PATHS = [p for p in _paths(BASE) if p]


def _get(d, path):
    for k in path[:-1]:
        d = d[k]
    return d


special = st.sampled_from([
    ("polygon empty", lambda d: d["obstacles"][0].update(vertices=[])),
    ("polygon one vertex", lambda d: d["obstacles"][0].update(vertices=[[0, 0]])),
    ("duplicate vertices", lambda d: d["obstacles"][2].update(vertices=[[230, 60], [230, 60], [380, -20], [420, 160]])),
    ("self-intersection", lambda d: d["obstacles"][2].update(vertices=[[230, 60], [420, 160], [380, -20], [250, 230]])),
    ("vehicle inside zone", lambda d: d["vehicles"][1].update(start=[0, 0])),
    ("goal inside zone", lambda d: d["vehicles"][0].update(goal=[-250, 200])),
    ("vehicles on top of each other", lambda d: d["vehicles"][1].update(start=d["vehicles"][0]["start"])),
    ("zero speed", lambda d: d["vehicles"][0].update(speed=0)),
    ("goal at start", lambda d: d["vehicles"][0].update(goal=d["vehicles"][0]["start"])),
    ("intruder in the ownship's protected radius", lambda d: d["vehicles"][1].update(start=[-690, 10])),
    ("polygons touching", lambda d: d["obstacles"].append({"name": "touch", "vertices": [[120, 30], [200, 30], [200, -50], [120, -50]]})),
    ("no vehicles", lambda d: d.update(vehicles=[])),
    ("not an object", lambda d: d.update(parameters=[1])),
])


@st.composite
def mutations(draw):
    d = copy.deepcopy(BASE)
    kind = draw(st.sampled_from(["value", "delete", "unknown", "special"]))
    if kind == "special":
        label, fn = draw(special)
        fn(d)
        return label, d
    path = draw(st.sampled_from(ALL_PATHS))
    parent = _get(d, path)
    if kind == "value":
        parent[path[-1]] = draw(BAD_VALUES)
    elif kind == "delete":
        if isinstance(parent, dict):
            del parent[path[-1]]
        else:
            parent.pop(path[-1])
    else:
        target = parent[path[-1]] if isinstance(parent[path[-1]], dict) else d
        target[draw(st.sampled_from(["sigmaa", "R_0", "veh", "speeed", "x"]))] = 1
    return f"{kind} {'.'.join(map(str, path))}", d


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutations())
def test_mutated_scenarios_run_or_fail_cleanly(tmp_path, capsys, mutation):
    _run_or_fail_cleanly(tmp_path, capsys, mutation)


@pytest.mark.slow
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(mutations())
def test_many_mutated_scenarios_run_or_fail_cleanly(tmp_path, capsys, mutation):
    _run_or_fail_cleanly(tmp_path, capsys, mutation)


def _run_or_fail_cleanly(tmp_path, capsys, mutation):
    """One mutated scenario through `uavdaa run --json --plot`: it flies, or fails in one line with exit 2
    and no figure written."""
    label, d = mutation
    f = tmp_path / "s.json"
    f.write_text(json.dumps(d))
    out = tmp_path / "fig.png"
    if out.exists():
        out.unlink()
    code = main(["run", str(f), "--json", "--plot", str(out)])
    cap = capsys.readouterr()
    if code == 0:
        m = json.loads(cap.out)
        assert m["steps"] >= 0
        assert out.exists()
    else:
        assert code == 2, (label, cap.err)
        lines = cap.err.strip().splitlines()
        assert len(lines) == 1, (label, cap.err)
        assert lines[0].startswith("uavdaa: error: "), (label, cap.err)
        assert "Traceback" not in cap.err
        assert not out.exists(), label
