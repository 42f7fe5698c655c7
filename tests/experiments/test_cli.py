"""`uavdaa montecarlo` and `uavdaa reproduce` through a subprocess, as a user runs them."""
import json
import os
import subprocess
import sys

import pyarrow.dataset as ds
import pytest

UAVDAA = [sys.executable, "-m", "uavdaa"]


def run(*args):
    return subprocess.run(UAVDAA + [str(a) for a in args], capture_output=True, text=True, env=os.environ.copy())


def test_montecarlo_runs_with_listed_reference_and_a_clean_dataset(tmp_path):
    out = tmp_path / "mc"
    p = run("montecarlo", "head-on", "--runs", "2", "--methods", "dgc,straight", "--seed", "3", "--out", out,
            "--workers", "1")
    assert p.returncode == 0, p.stderr
    assert "risk ratio DGC" in p.stdout
    t = ds.dataset(str(out), format="parquet").to_table().to_pandas()
    assert sorted(zip(t["method"], t["run"])) == [("dgc", 0), ("dgc", 1), ("straight", 0), ("straight", 1)]
    assert set(t["repetition"]) == {0, 1} and (t["status"] == "ok").all()
    assert t["seed"].nunique() == 2  # fresh noise per run, the same for both methods of a run
    assert not list((out / ".reference").glob("part-*"))  # straight was listed: no separate reference
    s = json.loads((out / "_summary" / "summary.json").read_text())
    assert set(s["methods"]) == {"dgc", "straight"} and s["risk_ratios"][0]["reference"] == "straight"
    rr = json.loads((out / "_summary" / "risk_ratios.json").read_text())
    assert {r["event"] for r in rr} == {"loss_of_separation", "loss_of_separation_vehicles", "nmac"}
    assert (out / "_summary" / "summary.md").read_text().startswith("# Campaign")


def test_montecarlo_user_errors_are_one_line_exit_2(tmp_path, capsys):
    from uavdaa.cli.main import main

    f = tmp_path / "file"
    f.write_text("x")
    for args, msg in ((["paper", "--methods", "dgc,nope", "--out", tmp_path / "x"], "unknown guidance law"),
                      (["paper", "--runs", "1", "--out", f / "sub"], "cannot create"),
                      (["paper", "--runs", "0", "--out", tmp_path / "y"], "at least one run"),
                      (["paper", "--ring-radius", "5", "--out", tmp_path / "z"], "only with --intruder-ring"),
                      (["paper", "--scheduler", "tcp://x:1", "--out", tmp_path / "w"], "only with --executor dask")):
        code = main(["montecarlo", *[str(a) for a in args]])
        err = capsys.readouterr().err
        assert code == 2, (args, err)
        assert msg in err and len(err.strip().splitlines()) == 1, err


def test_reproduce_table2_quick(tmp_path):
    out = tmp_path / "out"
    p = run("reproduce", "table2", "--runs", "3", "--out", out)
    assert p.returncode == 0, p.stderr
    t2 = json.loads((out / "table2.json").read_text())
    paper = json.loads((out / "summary.json").read_text())["experiments"]["table2"]["paper"]
    for m in ("DGC", "APF", "PSO"):
        assert set(paper[m]) <= set(t2[m])
        assert len(t2[m]["min_distance_m"]) == 2 and len(t2[m]["flight_time_s"]) == 2
        assert t2[m]["compute_s_per_scenario"] > 0 and t2[m]["runs"] == 3
        d = t2[m]["min_distance"]
        assert d["min"] <= t2[m]["min_distance_m"][0] <= t2[m]["min_distance_m"][1] <= d["max"]
        assert len(d["mean_ci95"]) == 2 and "std" in d
    assert (out / "figures" / "fig6-boxplots.png").stat().st_size > 5000
    assert "Table 2" in (out / "summary.md").read_text()
    rr = json.loads((out / "risk_ratios.json").read_text())
    assert {r["method"] for r in rr["table2"]} == {"dgc", "apf", "pso"}
    # the results (not the reference runs) in results/, readable without uavdaa
    t = ds.dataset(str(out / "results"), format="parquet").to_table().to_pandas()
    assert len(t) == 9 and set(t["method"]) == {"dgc", "apf", "pso"}
    again = run("reproduce", "table2", "--runs", "3", "--out", out)
    assert again.returncode == 0 and "0 runs flown, 12 reused" in again.stdout


@pytest.mark.slow
def test_reproduce_all_quick(tmp_path):
    out = tmp_path / "out"
    p = run("reproduce", "all", "--runs", "2", "--out", out)
    assert p.returncode == 0, p.stderr
    s = json.loads((out / "summary.json").read_text())
    assert set(s["experiments"]) == {"table2", "fig5", "fig7", "fig8", "fig9"}
    for f in ("fig5-dgc", "fig5-apf", "fig5-pso", "fig5-overlay", "fig6", "fig7", "fig8", "fig9"):
        assert (out / s["figures"][f]).stat().st_size > 5000, f
    assert s["experiments"]["fig9"]["ours"]["growth"]["fleet_compute_per_step_s"]["slope"] is not None
    assert [r["sigma_m"] for r in s["experiments"]["fig7"]["ours"]] == [float(x) for x in range(0, 101, 10)]
