"""Risk ratios: paired rates, bootstrap over encounters, induced and resolved events."""
import numpy as np
import pandas as pd
import pytest

from uavdaa.experiments.risk import paired_risk_ratio, risk_ratios


def test_paired_risk_ratio_by_hand():
    with_m = [True, False, False, True, False, False]
    without = [True, True, True, False, False, False]
    r = paired_risk_ratio(with_m, without, seed=1)
    assert r["encounters"] == 6 and r["events_with"] == 2 and r["events_without"] == 3
    assert r["risk_ratio"] == pytest.approx(2 / 3)
    assert r["induced"] == 1 and r["resolved"] == 2 and r["unresolved"] == 1
    assert r["ci_low"] <= r["risk_ratio"] <= r["ci_high"]
    assert paired_risk_ratio(with_m, without, seed=1) == r


def test_no_unequipped_events_gives_no_ratio():
    r = paired_risk_ratio([True, False], [False, False])
    assert r["risk_ratio"] is None and r["induced"] == 1


def _rows(method, events, *, campaign="c", lost0=()):
    n = len(events)
    return pd.DataFrame({
        "campaign": campaign, "config_hash": "h", "method": method, "run": np.arange(n), "status": "ok",
        "initial_separation_lost": [k in lost0 for k in range(n)],
        "loss_of_separation": events, "nmac": events,
        "min_separation_vehicles_m": np.where(events, 10.0, 400.0), "R0_m": 50.0,
    })


def test_risk_ratios_pair_runs_and_leave_out_initial_losses():
    res = _rows("dgc", [False, False, True, False, True])
    ref = _rows("straight", [True, True, True, False, False], lost0=(4,))
    t = risk_ratios(res, ref, n_boot=200)
    row = t[(t["method"] == "dgc") & (t["event"] == "loss_of_separation")].iloc[0]
    assert row["encounters"] == 4 and row["excluded"] == 1
    assert row["risk_ratio"] == pytest.approx(1 / 3)
    assert row["induced"] == 0 and row["resolved"] == 2
    v = t[t["event"] == "loss_of_separation_vehicles"].iloc[0]
    assert v["risk_ratio"] == pytest.approx(1 / 3)
    # reference rows may also come inside df
    t2 = risk_ratios(pd.concat([res, ref]), n_boot=200)
    assert t2["risk_ratio"].tolist() == t["risk_ratio"].tolist()
