"""The command line through a subprocess, as a user runs it."""
import json
import os
import subprocess
import sys

import pytest

UAVDAA = [sys.executable, "-m", "uavdaa"]


def run(*args, cwd=None):
    return subprocess.run(UAVDAA + list(args), capture_output=True, text=True, cwd=cwd, env=os.environ.copy())


def test_run_paper_json_has_the_metrics():
    p = run("run", "paper", "--method", "dgc", "--seed", "3", "--json")
    assert p.returncode == 0, p.stderr
    m = json.loads(p.stdout)
    for k in ("min_separation_m", "min_separation_obstacles_m", "min_separation_vehicles_m", "fleet_min_separation_m",
              "flight_time_s", "arrived", "path_length_m", "compute_time_s", "decisions", "steps", "seed"):
        assert k in m
    assert m["seed"] == 3 and m["arrived"] and m["min_separation_m"] >= 48


def test_human_summary_and_plot(tmp_path):
    f = tmp_path / "fig5.png"
    p = run("run", "head-on", "--plot", str(f))
    assert p.returncode == 0, p.stderr
    assert "min separation" in p.stdout
    assert f.stat().st_size > 10000


def test_same_seed_same_result_different_seed_different_noise(tmp_path):
    a = json.loads(run("run", "crossing", "--seed", "5", "--json").stdout)
    b = json.loads(run("run", "crossing", "--seed", "5", "--json").stdout)
    c = json.loads(run("run", "crossing", "--seed", "6", "--json").stdout)
    drop = ("compute_time_s", "fleet_compute_time_s", "seed")
    strip = lambda m: {k: v for k, v in m.items() if k not in drop}
    assert strip(a) == strip(b)
    assert strip(a) != strip(c)


@pytest.mark.parametrize("args,pattern", [
    (["run", "no-such-scenario"], "no-such-scenario: no such file or built-in scenario"),
    (["run", "paper", "--set", "parameters.sensor.sigma=-4"], r"parameters\.sensor\.sigma: must be non-negative"),
    (["run", "paper", "--set", "oops"], "expected key=value"),
    (["run", "paper", "--method", "warp"], "unknown guidance law 'warp'"),
    (["run", "paper", "--seed", "-1"], "--seed: must be non-negative"),
])
def test_errors_are_one_line_exit_2(args, pattern):
    import re

    p = run(*args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and re.search(pattern, lines[0]), p.stderr
    assert "Traceback" not in p.stderr


def test_bad_file_is_one_line(tmp_path):
    f = tmp_path / "s.json"
    f.write_text('{"format": "uavdaa-scenario/1", "name": "x", "vehicles": [{"id": "a", "start": [0, 0], "goal": [1, 1], "speed": 0}]}')
    p = run("run", str(f))
    assert p.returncode == 2 and "s.json: vehicles[0].speed: must be positive" in p.stderr
    f.write_text("[1, 2]")
    p = run("run", str(f))
    assert p.returncode == 2 and "top level" in p.stderr


def test_plot_into_missing_folder_fails_before_running(tmp_path):
    p = run("run", "paper", "--plot", str(tmp_path / "nope" / "f.png"))
    assert p.returncode == 2 and "does not exist" in p.stderr


def test_scenarios_lists_the_builtins():
    p = run("scenarios")
    assert p.returncode == 0
    for name in ("paper", "head-on", "crossing", "overtaking", "fast-intruder", "u-zone", "fleet9", "ring:N"):
        assert name in p.stdout
