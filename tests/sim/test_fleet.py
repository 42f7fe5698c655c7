"""The fast fleet stepper against its oracle, engine.simulate; the neighbour search; the batched campaign."""
import math

import numpy as np
import pytest

from uavdaa.bench import paper_ring_scenarios, ring_scenario
from uavdaa.scenario import load_scenario, ring
from uavdaa.sim import fleet, simulate
from uavdaa.sim.fleet import (
    FleetStepper,
    fleet_unsupported,
    simulate_batch,
    simulate_fleet,
)
from uavdaa.sim.spatial import min_pair_distance, neighbours

TIMING = ("compute_time_s", "fleet_compute_time_s")
ENGINE = ("engine",)
SUMMED = ()  # every metric is accumulated by the same code on both engines


def assert_same_metrics(m_engine, m_fleet, engines=("step", "fleet")):
    assert set(m_engine) == set(m_fleet)
    assert (m_engine["engine"], m_fleet["engine"]) == engines
    for k, v in m_engine.items():
        if k in TIMING or k in ENGINE:
            continue
        if k in SUMMED and v is not None:
            assert m_fleet[k] == pytest.approx(v, rel=1e-12, abs=1e-9), k
        else:
            assert m_fleet[k] == v, (k, v, m_fleet[k])


@pytest.fixture(scope="module", autouse=True)
def _compiled():
    fleet.warm_up()


# ----------------------------------------------------------------------------- reproduction of the engine
@pytest.mark.parametrize("spec,seed", [("paper", 0), ("paper", 3), ("ring:5", 0), ("ring:5", 1), ("ring:9", 0),
                                       ("ring:9", 2)])
def test_dense_reproduces_engine_with_noise(spec, seed):
    """Same noise draws in the same order: the metrics are the engine's, bit for bit."""
    assert_same_metrics(simulate(load_scenario(spec), seed=seed).metrics(), simulate_fleet(load_scenario(spec), seed=seed).metrics())


def test_every_step_matches_engine():
    """Recorded trajectories, commands and distances agree with the engine's at every step."""
    e = simulate(load_scenario("ring:5"), seed=4)
    f = simulate_fleet(load_scenario("ring:5"), seed=4, record=True)
    assert f.steps == e.steps
    np.testing.assert_array_equal(f.times, e.times)
    for name in ("positions", "headings", "commands", "distance_obstacles", "distance_vehicles"):
        np.testing.assert_array_equal(getattr(f, name), getattr(e, name), err_msg=name)
    np.testing.assert_array_equal(f.arrived_at, e.arrived_at)
    np.testing.assert_array_equal(f.decisions, e.decisions)


@pytest.mark.parametrize("n", [5, 9, 12])
@pytest.mark.parametrize("sensing", ["dense", "sparse"])
def test_no_noise_exact(n, sensing):
    """sigma = 0: dense and sparse sensing both give the engine's metrics exactly."""
    d = ring(n, sigma=0.0)
    assert_same_metrics(simulate(d, seed=7).metrics(), simulate_fleet(d, seed=7, sensing=sensing).metrics())


@pytest.mark.parametrize("sensing", ["dense", "sparse"])
def test_perception_lag_matches_engine_with_sparse_culling(sensing):
    """DGC's perception_lag moves every estimate ahead by lag x velocity: sparse sensing's culling range
    grows by that much, so with sigma 0 and a long filter lag both sensings fly the engine exactly."""
    d = ring(9, sigma=0.0)
    d["parameters"]["sensor"]["tau"] = 4.0  # the low-pass filter lags by 14 m/s x 4 s = 56 m
    over = {"dgc": {"perception_lag": 4.0}}
    e = simulate(d, seed=7, fleet_law_overrides=over)
    assert_same_metrics(e.metrics(), simulate_fleet(d, seed=7, sensing=sensing, fleet_law_overrides=over).metrics())
    assert e.metrics() != simulate(d, seed=7).metrics()


@pytest.mark.parametrize("spec,kw", [
    ("head-on", {}),  # a 'straight' intruder that sees nothing
    ("crossing", {"method": "straight"}),
    ("paper", {"law_overrides": {"commit": False}}),
    ("paper", {"law_overrides": {"edge_margin": 0.0, "K": 2.0}}),
    ("paper", {"filter": "none"}),
    ("paper", {"filter": "lowpass-predict"}),
])
def test_laws_filters_and_overrides_match_engine(spec, kw):
    assert_same_metrics(simulate(load_scenario(spec), seed=1, **kw).metrics(), simulate_fleet(load_scenario(spec), seed=1, **kw).metrics())


def test_velocity_noise_and_turn_rate_limit_match_engine():
    over = ["parameters.sensor.velocity_sigma=1.5", "parameters.turn_rate_limit=0.3"]
    sc = load_scenario("ring:5", overrides=over)
    assert_same_metrics(simulate(sc, seed=2).metrics(), simulate_fleet(sc, seed=2).metrics())


def test_decimated_record_is_a_subsample():
    full = simulate_fleet(load_scenario("ring:5"), seed=4, record=True)
    dec = simulate_fleet(load_scenario("ring:5"), seed=4, record=True, record_every=7)
    keep = list(range(0, full.steps + 1, 7))
    if keep[-1] != full.steps:
        keep.append(full.steps)
    np.testing.assert_array_equal(dec.times, full.times[keep])
    np.testing.assert_array_equal(dec.positions, full.positions[keep])
    np.testing.assert_array_equal(dec.commands[:-1], full.commands[keep[:-1]])
    assert dec.metrics() == {**full.metrics(), **{k: dec.metrics()[k] for k in TIMING}}


def test_the_compiled_record_is_the_step_by_step_record():
    # record=True flies in one compiled call unless a progress callback asks for the Python loop
    sc = load_scenario("ring:5", overrides=["parameters.sensor.sigma=20"])
    fast = simulate_fleet(sc, seed=6, record=True)
    slow = simulate_fleet(sc, seed=6, record=True, progress=lambda k, n: None)
    for name in ("times", "positions", "headings", "commands", "distance_obstacles", "distance_vehicles", "arrived_at"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name), err_msg=name)
    st = FleetStepper(sc, seed=6)
    for _ in range(25):
        st.step()
    rest = st.run(record=True)  # from step 25 on
    assert rest.times[0] == pytest.approx(2.5) and rest.steps == fast.steps
    np.testing.assert_array_equal(rest.positions, fast.positions[25:])
    np.testing.assert_array_equal(rest.commands[:-1], fast.commands[25:-1])


def test_result_is_a_simresult():
    r = simulate_fleet(load_scenario("ring:5"), seed=0)
    m = r.metrics()
    assert m["vehicles"] == 5 and m["fleet_decisions"] == int(r.decisions.sum())
    assert r.records == [] and r.positions.shape == (1, 5, 2)
    assert m["fleet_compute_time_s"] > 0


def test_unsupported_scenarios_are_refused():
    paper = load_scenario("paper")
    assert fleet_unsupported(paper) is None
    assert "kalman" in fleet_unsupported(paper, filter="kalman")
    assert fleet_unsupported(paper, method="orca") is None  # the zones as RVO2's obstacles, ported
    assert fleet_unsupported(paper, method="vo") is None and fleet_unsupported(paper, method="mvp") is None
    assert fleet_unsupported(paper, method="apf") is None and fleet_unsupported(paper, method="pso") is None
    with pytest.raises(ValueError, match="engine 'step'"):
        FleetStepper(load_scenario("paper"), filter="kalman")
    with pytest.raises(ValueError, match="sensing"):
        FleetStepper(load_scenario("paper"), sensing="psychic")


# ----------------------------------------------------------------------------- sparse sensing: statistics
def _sparse_pairs(n_side=12, spacing=60.0, steps=40, off=()):
    """Noise of every (observer, target) pair over steps, static targets, sigma 50 m, tau 1 s."""
    d = {"format": "uavdaa-scenario/1", "name": "grid", "parameters": {"sensor": {"sigma": 50.0}},
         "vehicles": [{"id": f"v{i}", "start": [spacing * (i % n_side), spacing * (i // n_side)],
                       "goal": [spacing * (i % n_side) + 1e4, spacing * (i // n_side)], "speed": 14.0}
                      for i in range(n_side * n_side)]}
    st = FleetStepper(d, sensing="sparse", seed=11)
    pk = st._pk
    n = pk.n
    pos = st.pos.copy()
    vel = np.zeros_like(pos)
    act = np.ones(n, dtype=bool)
    keys, noise, last = st._keys, st._noise, st._last
    S = np.zeros((n, 2))
    Sv = np.zeros((n, 2))
    out = []
    for k in range(steps):
        q = act.copy() if k not in off else np.zeros(n, dtype=bool)
        indptr, idx, nb_pos, _, keys, noise, last = fleet._sense_sparse(k, pk.P, pos, vel, act, q, S, Sv, keys,
                                                                        noise, last, st.rng)
        rows = np.repeat(np.arange(n), np.diff(indptr))
        err = nb_pos - S[idx]
        out.append({(int(r) * n + int(j)): e for r, j, e in zip(rows, idx, err)})
    return out, pk.P[fleet.P_ALPHA]


def test_sparse_noise_has_the_filters_law():
    """Marginal variance s^2 (b^2k + a^2 (1 - b^2k) / (1 - b^2)) and lag-1 correlation b = 1 - alpha."""
    hist, a = _sparse_pairs()
    b = 1.0 - a
    s = 50.0
    for k in (0, 3, 39):
        e = np.array(list(hist[k].values()))
        var = s * s * (b ** (2 * k) + a * a * (1 - b ** (2 * k)) / (1 - b * b))
        assert e.var() == pytest.approx(var, rel=0.08), k
        assert abs(e.mean()) < 4 * math.sqrt(var / e.size)
    common = sorted(set(hist[38]) & set(hist[39]))
    x = np.array([hist[38][c][0] for c in common])
    y = np.array([hist[39][c][0] for c in common])
    assert np.corrcoef(x, y)[0, 1] == pytest.approx(b, abs=0.03)


def test_sparse_noise_bridges_gaps_exactly():
    """A pair out of sight for some steps comes back as the filter would have it: n_15 = b^6 n_9 + e."""
    off = set(range(10, 15))
    hist, a = _sparse_pairs(steps=16, off=off)
    b = 1.0 - a

    def var(k):
        return 2500.0 * (b ** (2 * k) + a * a * (1 - b ** (2 * k)) / (1 - b * b))

    assert not hist[12]
    common = sorted(set(hist[9]) & set(hist[15]))
    x = np.array([hist[9][c][0] for c in common])
    y = np.array([hist[15][c][0] for c in common])
    assert np.corrcoef(x, y)[0, 1] == pytest.approx(b ** 6 * math.sqrt(var(9) / var(15)), abs=0.04)
    assert y.var() == pytest.approx(var(15), rel=0.1)


def test_sparse_agrees_statistically_with_dense():
    """With noise, sparse sensing flies the engine's distribution: same metric means over seeds."""
    d = ring(7, with_obstacles=False, radius=500.0)
    seeds = range(24)
    dense = [simulate_fleet(d, seed=s, sensing="dense").metrics() for s in seeds]
    sparse = [simulate_fleet(d, seed=s, sensing="sparse").metrics() for s in seeds]
    for key in ("fleet_min_separation_m", "flight_time_s", "path_length_m"):
        x = np.array([m[key] for m in dense])
        y = np.array([m[key] for m in sparse])
        se = math.sqrt(x.var(ddof=1) / len(x) + y.var(ddof=1) / len(y))
        assert abs(x.mean() - y.mean()) <= 4 * se + 1e-9 * abs(x.mean()), key
    assert all(m["fleet_arrived"] for m in dense + sparse)


# ----------------------------------------------------------------------------- neighbour search
@pytest.mark.parametrize("radius", [3.0, 25.0, 250.0])
def test_grid_neighbours_match_brute_force_and_kdtree(radius):
    rng = np.random.default_rng(5)
    p = rng.uniform(-400, 400, (600, 2))
    p[::7] = np.round(p[::7] / 50.0) * 50.0  # points on cell boundaries
    mask = rng.random(600) > 0.1
    for kw in ({}, {"mask": mask}):
        ref = neighbours(p, radius, method="brute", **kw)
        for method in ("grid", "kdtree"):
            got = neighbours(p, radius, method=method, **kw)
            np.testing.assert_array_equal(got[0], ref[0])
            np.testing.assert_array_equal(got[1], ref[1])
    q = rng.uniform(-500, 500, (50, 2))
    ref = neighbours(p, radius, q, method="brute")
    got = neighbours(p, radius, q, method="grid")
    np.testing.assert_array_equal(got[0], ref[0])
    np.testing.assert_array_equal(got[1], ref[1])


def test_min_pair_distance():
    rng = np.random.default_rng(2)
    for n, spread in ((2, 1e4), (50, 1e5), (400, 3e3)):
        p = rng.uniform(0, spread, (n, 2))
        d = np.hypot(*(p[:, None, :] - p[None, :, :]).transpose(2, 0, 1))
        np.fill_diagonal(d, np.inf)
        assert min_pair_distance(p) == pytest.approx(d.min(), rel=1e-15)
    assert min_pair_distance(np.zeros((1, 2))) == math.inf


def test_min_pair_below_an_upper_bound_is_the_brute_force_minimum():
    """The fleet's running minimum: the closest pair exactly (the same float) when it is below the
    bound, else inf, whatever the bound (the search starts at cells of the bound's width)."""
    from uavdaa.sim.spatial import grid_min_pair_below

    rng = np.random.default_rng(11)
    for n, spread in ((2, 300.0), (60, 2e3), (500, 3e4), (500, 2e2)):
        p = rng.uniform(-spread, spread, (n, 2))
        p[::9] = np.round(p[::9] / 50.0) * 50.0  # points on cell boundaries
        mask = rng.random(n) > 0.2
        x, y = p[:, 0].copy(), p[:, 1].copy()
        idx = np.flatnonzero(mask)
        best = math.inf
        for a in range(len(idx)):  # the kernel's own expression, pair by pair (i < j)
            for b in range(a + 1, len(idx)):
                i, j = idx[a], idx[b]
                best = min(best, math.hypot(x[i] - x[j], y[i] - y[j]))
        for upper in (math.inf, 1e4, 350.0, 2.0 * best, best, 0.5 * best, 1e-9, 0.0):
            want = best if best < upper else math.inf
            assert grid_min_pair_below(x, y, mask, 350.0, upper) == want, (n, spread, upper)


def test_recognition_is_not_quadratic():
    """Each UAV of a 2000-ring is handed a handful of candidate intruders, not the fleet."""
    st = FleetStepper(ring_scenario(2000), sensing="sparse")
    for _ in range(30):
        st.step()
    s = st.last_step_stats
    assert s["decisions"] == 2000
    assert s["candidates"] <= 6 * 2000
    assert s["recognised"] >= 1.8 * 2000  # both neighbours, 200 m away, inside 250 m (noise aside)


def test_ring_scenario_is_the_validated_ring():
    a = ring_scenario(60)
    b = load_scenario(ring(60))
    assert a.parameters == b.parameters and a.name == b.name
    for u, v in zip(a.vehicles, b.vehicles):
        np.testing.assert_array_equal(u.start, v.start)
        np.testing.assert_array_equal(u.goal, v.goal)
        assert (u.speed, u.guidance, u.sees) == (v.speed, v.guidance, v.sees)


# ----------------------------------------------------------------------------- the campaign
def test_paper_ring_campaign_holds_the_paper_scenario():
    """The bench flies the Table 2 campaign of `reproduce`; its run 5 is the 'paper' scenario (to the mm)."""
    from uavdaa.experiments.paper import table2_campaign

    scs = paper_ring_scenarios(100)
    assert len(scs) == 100
    assert [s.to_dict() for s in scs] == [r.scenario for r in table2_campaign(100).runs]
    # 'paper' is ring encounter 37 (issue 18), 'paper-k5' the one it was before
    for k, name in ((37, "paper"), (5, "paper-k5")):
        paper = load_scenario(name)
        np.testing.assert_allclose(scs[k].vehicles[1].start, paper.vehicles[1].start, atol=1e-3)
        np.testing.assert_allclose(scs[k].vehicles[1].goal, paper.vehicles[1].goal, atol=1e-3)
        assert scs[k].vehicles[1].sees == "obstacles"
    np.testing.assert_array_equal(scs[0].vehicles[1].start, [693.0, 0.0])


@pytest.mark.parametrize("k", [0, 5, 29, 50, 73])
def test_batch_matches_engine_on_the_campaign(k):
    sc = paper_ring_scenarios(100)[k]
    assert_same_metrics(simulate(sc, seed=k).metrics(), simulate_batch([sc], seeds=k)[0])


def test_batch_without_noise_is_exact():
    scs = paper_ring_scenarios(100, sigma=0.0)[::20]
    got = simulate_batch(scs, seeds=0)
    for sc, m in zip(scs, got):
        assert_same_metrics(simulate(sc, seed=0).metrics(), m)


def test_batch_on_two_processes_keeps_order():
    scs = paper_ring_scenarios(100)[10:16]
    one = simulate_batch(scs, seeds=range(10, 16))
    two = simulate_batch(scs, seeds=range(10, 16), processes=2)
    assert [m["scenario"] for m in two] == [s.name for s in scs]
    for a, b in zip(one, two):
        assert_same_metrics(a, b, engines=("fleet", "fleet"))
    with pytest.raises(ValueError, match="seeds"):
        simulate_batch(scs, seeds=[1, 2])


@pytest.mark.slow
def test_whole_campaign_matches_engine():
    scs = paper_ring_scenarios(100)
    got = simulate_batch(scs, seeds=range(100), processes=2)
    for k, (sc, m) in enumerate(zip(scs, got)):
        assert_same_metrics(simulate(sc, seed=k).metrics(), m)


def test_bench_reports_a_missing_bluesky(monkeypatch):
    from uavdaa import bench

    monkeypatch.setattr(bench, "bluesky_version", lambda: None)
    (r,) = bench.group_bluesky()
    assert r["status"] == "not available" and "pip install bluesky-simulator" in r["details"]["why"]
    report = {"machine": bench.machine_info(), "groups": [{"group": "bluesky", "results": [r]}]}
    assert "bluesky: not available" in bench.format_table(report)
