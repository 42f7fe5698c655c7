"""`--fleet LAW`, intent parameters by --set, and `reproduce dense`, through a subprocess."""
import json
import os
import subprocess
import sys

UAVDAA = [sys.executable, "-m", "uavdaa"]


def run(*args, cwd=None):
    return subprocess.run(UAVDAA + list(args), capture_output=True, text=True, cwd=cwd, env=os.environ.copy())


def test_run_fleet_cooperative_with_degraded_intent():
    p = run("run", "head-on", "--fleet", "dgc-coop", "--set", "vehicles.1.sees=all", "--set",
            "parameters.intent.loss=0.2", "--set", "parameters.intent.latency_s=1.0", "--json")
    assert p.returncode == 0, p.stderr
    m = json.loads(p.stdout)
    assert m["method"] == "dgc-coop" and m["engine"] == "fleet"  # the fleet stepper flies cooperative vehicles
    assert m["fleet_arrived"] and m["fleet_min_separation_vehicles_m"] >= 0.98 * 50.0


def test_fleet_errors_are_one_line_exit_2():
    refused = ["--fleet", "dgc-coop", "--law-param", "dgc-coop.hold_time=5", "--engine", "fleet"]
    for args in (["--fleet", "nosuch"], refused, ["--set", "parameters.intent.loss=2"]):
        p = run("run", "head-on", *args)
        assert p.returncode == 2, (args, p.stderr)
        assert "Traceback" not in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    p = run("run", "head-on", *refused)
    assert "hold_time" in p.stderr  # what the fleet stepper cannot fly, by name


def test_reproduce_dense_writes_its_table(tmp_path):
    p = run("reproduce", "dense", "--out", str(tmp_path), "--ring", "2", "--density", "", "--laws", "dgc,dgc-coop",
            "--quiet")
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "dense.json").read_text())
    laws = [r["law"] for r in s["rows"]]
    assert laws == ["dgc", "dgc-coop", "dgc-coop 20% loss 1 s"]
    for r in s["rows"]:
        assert r["vehicles"] == 2 and r["all_arrived"]
        # a loss of separation is counted exactly when the fleet minimum went below R0
        assert (r["losses_of_separation"] > 0) == (r["fleet_min_separation_vehicles_m"] < r["R0_m"])
        assert r["mean_delay_s"] >= -0.1
    assert "| ring-2 | dgc-coop |" in (tmp_path / "dense.md").read_text()
    # --resume keeps the rows of the folder and flies only the missing runs, in table order
    p = run("reproduce", "dense", "--out", str(tmp_path), "--ring", "2", "--density", "", "--laws", "dgc,straight",
            "--resume")
    assert p.returncode == 0, p.stderr
    assert "ring:2 dgc: kept" in p.stderr and "ring:2 straight: kept" not in p.stderr
    s2 = json.loads((tmp_path / "dense.json").read_text())
    assert [r["law"] for r in s2["rows"]] == laws + ["straight"]
    assert s2["rows"][:3] == s["rows"]  # kept as they were, not flown again
    p = run("reproduce", "dense", "--out", str(tmp_path), "--ring", "1")
    assert p.returncode == 2 and "at least 2" in p.stderr
