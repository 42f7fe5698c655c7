"""`uavdaa run` on scenarios with JSBSim vehicles and wind, through a subprocess as a user runs it."""
import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("jsbsim", reason="JSBSim is not installed (pip install 'uavdaa[jsbsim]')")


def _file(tmp_path, dynamics, speed=42.0):
    d = {"format": "uavdaa-scenario/1", "name": "cub",
         "parameters": {"R0": 100.0, "time_limit": 30.0, "wind": {"speed": 5.0, "direction_deg": 90.0}},
         "vehicles": [{"id": "own", "start": [0, 0], "goal": [5000, 0], "speed": speed, "dynamics": dynamics}]}
    f = tmp_path / "s.json"
    f.write_text(json.dumps(d))
    return str(f)


def run(*args):
    return subprocess.run([sys.executable, "-m", "uavdaa", *args], capture_output=True, text=True, env=os.environ.copy())


def test_unknown_aircraft_is_one_line_exit_2(tmp_path):
    p = run("run", _file(tmp_path, {"model": "jsbsim", "aircraft": "zeppelin9"}))
    assert p.returncode == 2
    assert "s.json: vehicles[0].dynamics.aircraft: 'zeppelin9' is not an aircraft of JSBSim" in p.stderr
    assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1


def test_untrimmable_speed_is_one_line_exit_2(tmp_path):
    p = run("run", _file(tmp_path, {"model": "jsbsim", "aircraft": "J3Cub"}, speed=3.0))
    assert p.returncode == 2, p.stderr
    assert "vehicles[0].dynamics: JSBSim cannot trim 'J3Cub' in level flight at 3 m/s" in p.stderr
    assert "Traceback" not in p.stderr


def test_run_flies_a_jsbsim_vehicle_in_wind(tmp_path):
    p = run("run", _file(tmp_path, {"model": "jsbsim", "aircraft": "J3Cub"}, speed=28.0), "--json")
    assert p.returncode == 0, p.stderr
    m = json.loads(p.stdout)
    assert m["engine"] == "step"
    assert "JSBSim" not in p.stdout  # no banner in the JSON output
