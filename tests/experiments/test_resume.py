"""Resume after a real SIGKILL: the rerun ends with exactly the rows of an uninterrupted run."""
import os
import signal
import subprocess
import sys
import time

import pyarrow.dataset as ds
import pytest


def montecarlo(n, out, *extra, scenario="paper"):
    return [sys.executable, "-m", "uavdaa", "montecarlo", scenario, "--intruder-ring", str(n), "--methods", "dgc",
            "--seed", "2", "--out", str(out), *extra]


def table(path):
    t = ds.dataset(str(path), format="parquet").to_table().to_pandas()
    return t.sort_values(["method", "run"]).reset_index(drop=True)


def parts(path):
    d = path / "results"
    return [p for p in d.iterdir() if p.name.endswith(".parquet") and not p.name.startswith(".")] if d.is_dir() else []


def kill_group(p):
    os.killpg(p.pid, signal.SIGKILL)
    p.wait(timeout=30)


def check_same(a, b, n):
    ta, tb = table(a), table(b)
    assert len(ta) == len(tb) == n
    assert not tb.duplicated(["method", "run"]).any()
    assert list(ta["run"]) == list(tb["run"]) == list(range(n))
    assert ta["min_separation_m"].tolist() == tb["min_separation_m"].tolist()
    assert ta["seed"].tolist() == tb["seed"].tolist()
    assert not any(p.name.endswith(".tmp") for p in (b / "results").iterdir())


def test_sigkill_mid_campaign_then_rerun(tmp_path):
    a, b = tmp_path / "A", tmp_path / "B"
    n = 6
    done = subprocess.run(montecarlo(n, a, "--workers", "1", scenario="head-on"), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    p = subprocess.Popen(montecarlo(n, b, scenario="head-on"), start_new_session=True, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    t0 = time.monotonic()
    while len(parts(b)) < 2 and p.poll() is None and time.monotonic() - t0 < 120:
        time.sleep(0.02)
    kill_group(p)
    assert p.returncode == -signal.SIGKILL
    assert 0 < len(parts(b)) < n  # killed in the middle
    again = subprocess.run(montecarlo(n, b, scenario="head-on"), capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert "already done" in again.stderr
    check_same(a, b, n)


@pytest.mark.slow
def test_acceptance_kill_after_three_seconds(tmp_path):
    """Exactly the acceptance check: ring of 12, B killed after 3 s and rerun."""
    a, b = tmp_path / "A", tmp_path / "B"
    assert subprocess.run(montecarlo(12, a), capture_output=True).returncode == 0
    p = subprocess.Popen(montecarlo(12, b), start_new_session=True, stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL)
    time.sleep(3)
    if p.poll() is None:
        kill_group(p)
    assert subprocess.run(montecarlo(12, b), capture_output=True).returncode == 0
    check_same(a, b, 12)
