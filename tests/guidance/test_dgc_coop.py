"""Cooperative DGC: intent prediction against a brute-force walk, the conformance monitor, the
priority and reciprocal rules on hand-built decisions, and head-on flights judged by geometry."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.guidance.base import OwnState, Perception
from uavdaa.guidance.dgc_coop import (
    COOPERATIVE,
    GIVE_WAY,
    NONCONFORMING,
    NOT_SHARING,
    STALE,
    SQUEEZED,
    TREATMENTS,
    DGCCoop,
)
from uavdaa.guidance.intent import IntentRows, IntentView, predict_along_plan
from uavdaa.scenario.io import load_scenario
from uavdaa.sim import simulate


def _walk(start, speed, plan, elapsed, h=1e-3):
    """Brute force: fly the polyline in small steps of time h."""
    p = np.array(start, dtype=float)
    wps = [np.array(w) for w in plan]
    k = 0
    t = 0.0
    while t < elapsed - 1e-12 and k < len(wps):
        step = speed * min(h, elapsed - t)
        while step > 0 and k < len(wps):
            d = wps[k] - p
            L = math.hypot(*d)
            if L <= step:
                p = wps[k].copy()
                step -= L
                k += 1
            else:
                p = p + d / L * step
                step = 0
        t += h
    return p, k >= len(wps)


point = st.tuples(st.floats(-500, 500), st.floats(-500, 500))


@settings(max_examples=40, deadline=None)
@given(start=point, plan=st.lists(point, min_size=1, max_size=3), speed=st.floats(1.0, 30.0),
       elapsed=st.floats(0.0, 60.0))
def test_prediction_along_the_plan_is_the_walk(start, plan, speed, elapsed):
    M = 3
    arr = np.full((1, M, 2), np.nan)
    arr[0, :len(plan)] = plan
    pos, vel, done = predict_along_plan(np.array([start]), np.array([speed]), arr, np.array([elapsed]))
    ref, ref_done = _walk(start, speed, plan, elapsed)
    np.testing.assert_allclose(pos[0], ref, atol=speed * 2e-3 + 1e-6)
    total = sum(math.dist(a, b) for a, b in zip([start] + plan[:-1], plan))
    if abs(speed * elapsed - total) > 1e-3:  # away from the arrival instant
        assert bool(done[0]) == (speed * elapsed > total)
        assert math.isclose(float(np.hypot(*vel[0])), 0.0 if done[0] else speed, abs_tol=1e-9)


def _view(n, *, own_rank=1, shares=True, age=0.0, pos=None, speed=14.0, goal=None, resolving=False, side=0,
          aim=np.nan, defining=None, rank=0, squeezed=False):
    pos = np.zeros((n, 2)) if pos is None else np.asarray(pos, float).reshape(n, 2)
    goal = np.zeros((n, 2)) if goal is None else np.asarray(goal, float).reshape(n, 2)
    rows = IntentRows(shares=np.full(n, shares), age=np.full(n, float(age)), position=pos, speed=np.full(n, speed),
                      plan=goal[:, None, :], resolving=np.full(n, resolving), side=np.full(n, side),
                      aim=np.full(n, float(aim)), defining=(defining,) * n, rank=np.full(n, rank),
                      squeezed=np.full(n, squeezed))
    return IntentView.from_rows(rows, own_id="own", own_rank=own_rank, time=10.0)


def _head_on(intents, *, measured=(200.0, 0.0)):
    own = OwnState(position=np.zeros(2), heading=0.0, speed=14.0, goal=np.array([1000.0, 0.0]))
    world = Perception(intruder_positions=np.array([measured]), intruder_velocities=np.array([[-14.0, 0.0]]),
                       intruder_sigma=np.array([50.0]), intruder_ids=("other",), intents=intents)
    return own, world


def test_monitor_cooperative_stale_nonconforming_and_not_sharing():
    law = DGCCoop()
    goal = [[-1000.0, 0.0]]
    cases = [
        (_view(1, pos=[[200.0, 0.0]], goal=goal), COOPERATIVE),
        (_view(1, pos=[[200.0, 0.0]], goal=goal, age=law.stale_after + 0.1), STALE),
        # its intent puts it 300 m off the measured track
        (_view(1, pos=[[200.0, 300.0]], goal=[[-1000.0, 300.0]]), NONCONFORMING),
        (_view(1, pos=[[200.0, 0.0]], goal=goal, shares=False), NOT_SHARING),
    ]
    for view, want in cases:
        own, world = _head_on(view)
        treatment, keep, pos, vel, sig = law.treat(own, world)
        assert treatment == {"other": want}
        if want == COOPERATIVE:
            assert sig[0] == law.intent_sigma and np.allclose(vel[0], [-14.0, 0.0])
        else:
            assert sig[0] == 50.0  # the paper's non-cooperative intruder, the sensor's sigma


def test_a_squeezed_sender_is_non_cooperative_and_never_left_to_give_way():
    """A lower-priority sender whose resolution clears the own ship is left out (gives way); the same
    intent flagged squeezed keeps it in the bands on the sensor's state and sigma (the paper's
    non-cooperative intruder: Rp = R0 + 3 * 50 m * P), or, with ``squeezed_intent='any-turn'``, on its
    intent with sigma 3 + 2 V a / 3 (closed form); a stale one is stale whatever it says; with 'trust'
    the flag is ignored (the rule before)."""
    aim = math.pi + 0.6
    kw = dict(own_rank=1, rank=2, pos=[[200.0, 0.0]], goal=[[-1000.0, 0.0]], resolving=True, side=-1, aim=aim,
              defining="own")
    law = DGCCoop()
    own, world = _head_on(_view(1, **kw))
    assert law.command(own, world).record.treatment == {"other": GIVE_WAY}
    own, world = _head_on(_view(1, squeezed=True, **kw), measured=(205.0, 3.0))
    treatment, keep, pos, vel, sig = law.treat(own, world)
    assert treatment == {"other": SQUEEZED} and keep[0]
    np.testing.assert_array_equal(pos[0], [205.0, 3.0])
    np.testing.assert_array_equal(vel[0], [-14.0, 0.0])
    assert sig[0] == 50.0
    rec = law.command(own, world).record
    plain = DGCCoop().command(own, _head_on(None, measured=(205.0, 3.0))[1]).record  # no intent at all
    assert rec.status == plain.status == "resolving" and rec.heading_rate == plain.heading_rate
    np.testing.assert_array_equal(rec.protected_radius, plain.protected_radius)
    assert DGCCoop(squeezed_intent="trust").treat(own, world)[0] == {"other": GIVE_WAY}
    aged = _head_on(_view(1, squeezed=True, age=0.6, **kw), measured=(205.0, 3.0))
    treatment, keep, pos, vel, sig = DGCCoop(squeezed_intent="any-turn").treat(*aged)
    assert treatment == {"other": SQUEEZED} and keep[0]
    np.testing.assert_allclose(pos[0], [200.0 + 14.0 * 0.6 * math.cos(aim), 14.0 * 0.6 * math.sin(aim)])
    np.testing.assert_allclose(vel[0], [14.0 * math.cos(aim), 14.0 * math.sin(aim)])
    assert math.isclose(sig[0], 3.0 + 2.0 * 14.0 * 0.6 / 3.0)
    own, world = _head_on(_view(1, squeezed=True, age=law.stale_after + 0.05, **kw))
    assert law.treat(own, world)[0] == {"other": STALE}


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 12), mode=st.sampled_from(["sensed", "any-turn"]))
def test_the_squeezed_flag_changes_only_fresh_shared_intents(seed, n, mode):
    """Against the rule without the flag (``squeezed_intent='trust'``) on random intents: a row whose
    fresh intent is flagged squeezed is 'squeezed' and kept, with exactly its sensed position,
    velocity and sigma ('sensed'), or, when it conforms, its intent's prediction with sigma
    3 + 2 V a / 3 ('any-turn'); every other row (not flagged, or not sharing, unheard or stale; with
    'any-turn' also nonconforming or arrived) is treated and predicted exactly as before."""
    rng = np.random.default_rng(seed)
    rows = IntentRows(shares=rng.random(n) < 0.85,
                      age=np.where(rng.random(n) < 0.1, np.inf, rng.uniform(0.0, 1.5, n)),
                      position=rng.uniform(-250.0, 250.0, (n, 2)), speed=rng.uniform(5.0, 20.0, n),
                      plan=rng.uniform(-2000.0, 2000.0, (n, 1, 2)), resolving=rng.random(n) < 0.5,
                      side=rng.choice([-1, 1], n), aim=rng.uniform(-math.pi, math.pi, n), defining=(None,) * n,
                      rank=rng.integers(0, 6, n), squeezed=rng.random(n) < 0.5)
    own = OwnState(position=np.zeros(2), heading=float(rng.uniform(-math.pi, math.pi)), speed=14.0,
                   goal=np.array([1000.0, 0.0]))
    world = Perception(intruder_positions=rows.position + rng.normal(0.0, 60.0, (n, 2)),
                       intruder_velocities=rng.uniform(-15.0, 15.0, (n, 2)), intruder_sigma=np.full(n, 50.0),
                       intruder_ids=tuple(f"v{q}" for q in range(n)),
                       intents=IntentView.from_rows(rows, own_id="own", own_rank=3, time=10.0))
    new = DGCCoop(squeezed_intent=mode).treat(own, world)
    old = DGCCoop(squeezed_intent="trust").treat(own, world)
    fresh = rows.shares & (rows.age <= DGCCoop().stale_after)
    for q, i in enumerate(world.intruder_ids):
        if i not in new[0]:
            assert i not in old[0]
            continue
        assert new[0][i] in TREATMENTS
        predicted = old[0][i] in (COOPERATIVE, GIVE_WAY)
        if rows.squeezed[q] and fresh[q] and (mode == "sensed" or predicted):
            assert new[0][i] == SQUEEZED and new[1][q]
            assert old[0][i] not in (NOT_SHARING, STALE, "no-intent", SQUEEZED)
            if mode == "sensed":
                np.testing.assert_array_equal(new[2][q], world.intruder_positions[q])
                np.testing.assert_array_equal(new[3][q], world.intruder_velocities[q])
                assert new[4][q] == 50.0
            else:
                np.testing.assert_array_equal(new[2][q], old[2][q])
                np.testing.assert_array_equal(new[3][q], old[3][q])
                assert math.isclose(new[4][q], 3.0 + 2.0 * rows.speed[q] * rows.age[q] / 3.0, rel_tol=1e-12)
        else:
            assert new[0][i] == old[0][i] != SQUEEZED
            assert new[1][q] == old[1][q]
            for a, b in zip(new[2:], old[2:]):
                np.testing.assert_array_equal(a[q], b[q])


def test_stand_on_vehicle_leaves_a_give_way_intruder_whose_resolution_clears_it():
    law = DGCCoop()
    # a lower-priority intruder (rank 2 > own rank 1) 200 m ahead resolving to its right: its aimed
    # heading leaves our track; we keep ours
    aim = math.pi + 0.6
    own, world = _head_on(_view(1, own_rank=1, rank=2, pos=[[200.0, 0.0]], goal=[[-1000.0, 0.0]], resolving=True,
                                side=-1, aim=aim, defining="own"))
    c = law.command(own, world)
    assert c.record.treatment == {"other": GIVE_WAY}
    assert c.record.status == "clear"
    # the same intruder on a conflicting plan within the horizon: we act
    own, world = _head_on(_view(1, own_rank=1, rank=2, pos=[[60.0, 0.0]], goal=[[-1000.0, 0.0]]),
                          measured=(60.0, 0.0))
    c = law.command(own, world)
    assert c.record.treatment == {"other": COOPERATIVE}
    assert c.record.status == "resolving"


@pytest.mark.parametrize("their_side", [1, -1])
def test_give_way_vehicle_takes_the_stand_on_sense_of_rotation(their_side):
    law = DGCCoop()
    # a higher-priority intruder (rank 0) resolving against us on side their_side, head-on at 150 m
    own, world = _head_on(_view(1, own_rank=1, rank=0, pos=[[150.0, 1.0]], goal=[[-1000.0, 1.0]], resolving=True,
                                side=their_side, aim=math.pi, defining="own"), measured=(150.0, 1.0))
    c = law.command(own, world)
    assert c.record.status == "resolving"
    assert {"left": 1, "right": -1}[c.record.side] == their_side
    plain = DGCCoop().command(own, _head_on(None, measured=(150.0, 1.0))[1])
    if plain.record.side != c.record.side:
        assert c.record.reciprocal == "other"


def _coop_head_on(law, **over):
    ov = [f"vehicles.{i}.{k}" for i in range(2) for k in ("cooperative=true", f"guidance={law}", "sees=all")]
    ov += [f"parameters.{k}={v}" for k, v in over.items()]
    return load_scenario("head-on", overrides=ov)


@pytest.mark.parametrize("law", ["dgc-coop", "orca"])
def test_head_on_pair_resolves_and_passes_on_opposite_sides(law):
    """Two vehicles of one law head-on: both arrive, the fleet minimum holds 0.98 R0, and at the
    closest approach they are on opposite sides of the line between the starts (no mirroring: a
    mirrored pair turns the same way in the world and meets again)."""
    sc = _coop_head_on(law)
    res = simulate(sc, seed=0, laws={1: law})
    m = res.metrics()
    assert m["fleet_arrived"]
    assert m["fleet_min_separation_vehicles_m"] >= 0.98 * sc.parameters.R0
    d = np.hypot(*(res.positions[:, 0] - res.positions[:, 1]).T)
    k = int(np.nanargmin(d))
    dx = res.positions[k, 1] - res.positions[k, 0]
    assert abs(dx[1]) > 0.9 * sc.parameters.R0  # passing abeam, not through


def test_reciprocal_rule_never_mirrors_in_flight():
    """Both flying dgc-coop with degraded intent: whenever both resolve against each other, they turn
    with the same sense in their own frames (opposite senses in the world would be a mirror)."""
    from uavdaa.sim.engine import Simulation

    sc = _coop_head_on("dgc-coop", **{"intent.loss": 0.2, "intent.latency_s": 1.0})
    # the stand-on ownship checks the give-way intruder over a long horizon, so both resolve; both
    # trust intents up to 3 s old (by default an intent 1 s old is stale: no reciprocity to test)
    stand_on = DGCCoop.from_parameters(sc.parameters, give_way_horizon=1000.0, stale_after=3.0)
    sim = Simulation(sc, seed=3, laws={0: stand_on, 1: DGCCoop.from_parameters(sc.parameters, stale_after=3.0)})
    both = 0
    while not sim.done:
        worlds = sim.perceive()
        cmds = [sim.laws[i].command(sim.own_state(i), worlds[i], sim.memory[i]) if sim.active[i] else None
                for i in range(2)]
        if all(c is not None and c.record.status == "resolving" for c in cmds) and \
                cmds[0].record.defining_object == "intruder" and cmds[1].record.defining_object == "ownship":
            both += 1
            assert cmds[0].record.side == cmds[1].record.side
        sim.step()
    assert both > 0
    assert sim.metrics()["fleet_arrived"]


def test_compiled_treatment_predicts_as_predict_intent():
    """The law's compiled prediction (treat_kernel) against the NumPy reference predict_intent."""
    from uavdaa.guidance.intent import T_COOPERATIVE, predict_intent, treat_kernel

    rng = np.random.default_rng(11)
    n = 200
    rows = IntentRows(shares=np.ones(n, bool), age=rng.uniform(0, 2.5, n), position=rng.uniform(-300, 300, (n, 2)),
                      speed=rng.uniform(5, 25, n), plan=rng.uniform(-300, 300, (n, 1, 2)),
                      resolving=rng.random(n) < 0.4, side=np.zeros(n, int), aim=rng.uniform(-math.pi, math.pi, n),
                      defining=(None,) * n, rank=np.zeros(n, int))
    view = IntentView.from_rows(rows, own_id="own", own_rank=1, time=10.0)
    ref_pos, ref_vel, arrived = predict_intent(rows, 5.0)
    out_p, out_v, out_a = np.empty((n, 2)), np.empty((n, 2)), np.empty(n)
    code = treat_kernel(np.arange(n), ref_pos, 10.0, view.shares, view.held_stamp, view.held_slot, view.stamp,
                        view.position, view.speed, view.resolving, view.aim, view.plan, view.rank, 1, 0.0, 0.0, 14.0,
                        0.0, 3.0, 100.0, 5.0, 50.0, 6.0, out_p, out_v, out_a, view.squeezed_table(), 1,
                        view.heading_table(), 0.0, 0.1, 0.0)
    ok = code == T_COOPERATIVE
    assert ok.sum() > n // 2 and np.array_equal(~ok, arrived)
    np.testing.assert_allclose(out_p[ok], ref_pos[ok], atol=1e-9)
    np.testing.assert_allclose(out_v[ok], ref_vel[ok], atol=1e-9)
    np.testing.assert_allclose(out_a, rows.age, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(speed=st.floats(1.0, 30.0), age=st.floats(0.0, 4.0), turn=st.floats(0.0, 1.5),
       turns=st.lists(st.tuples(st.floats(0.0, 1.0), st.floats(-1.0, 1.0)), min_size=0, max_size=4))
def test_an_unannounced_turn_keeps_the_sender_within_delta_of_its_intent(speed, age, turn, turns):
    """Brute force: a sender whose heading leaves its message's by at most `turn` at any moment ends
    within delta(a) = V a turn of the prediction; age_margin_kernel's sigma is sigma0 + delta / 3."""
    from uavdaa.guidance.intent import T_COOPERATIVE, age_margin_kernel

    h = 1e-3
    n = int(round(age / h))
    psi0 = 0.3
    # heading offsets set at random instants, each within [-turn, turn]
    offs = np.zeros(n)
    for at, frac in sorted(turns):
        offs[int(at * n):] = frac * turn
    psi = psi0 + offs
    true = np.array([speed * h * np.cos(psi).sum(), speed * h * np.sin(psi).sum()])
    pred = speed * n * h * np.array([math.cos(psi0), math.sin(psi0)])
    delta = speed * age * turn
    assert math.dist(true, pred) <= delta + speed * h + 1e-9
    code = np.array([T_COOPERATIVE])
    sig = np.zeros(1)
    vel = speed * np.array([[math.cos(psi0), math.sin(psi0)]])
    age_margin_kernel(code, np.zeros((1, 2)), vel, np.array([age]), 3.0, 0.0, turn, 0.0, 500.0, 500.0, 0.0, 0.0,
                      50.0, 6.0, sig)
    assert code[0] == T_COOPERATIVE and sig[0] == pytest.approx(3.0 + delta / 3.0)


def test_an_aged_intent_widens_the_band_and_the_give_way_clearance():
    law = DGCCoop(unannounced_turn=0.5, stale_after=3.0)
    goal = [[-1000.0, 0.0]]
    # cooperative head-on intruder: sigma grows with the message's age, V a turn / 3
    for age in (0.0, 2.0):
        own, world = _head_on(_view(1, pos=[[200.0 + 14.0 * age, 0.0]], goal=goal, age=age))
        treatment, keep, pos, vel, sig = law.treat(own, world)
        assert treatment == {"other": COOPERATIVE}
        assert sig[0] == pytest.approx(law.intent_sigma + 14.0 * age * law.unannounced_turn / 3.0)
    # a lower-priority intruder whose plan passes 60 m from our track: left to give way while its
    # intent is fresh (60 m > R0), taken into the bands once it is 2 s old (60 m < R0 + 14 m)
    for age, want in ((0.0, GIVE_WAY), (2.0, COOPERATIVE)):
        own, world = _head_on(_view(1, own_rank=1, rank=2, pos=[[150.0 + 14.0 * age, 60.0]], goal=[[-1000.0, 60.0]],
                                    age=age), measured=(150.0, 60.0))
        assert law.treat(own, world)[0] == {"other": want}
    # with unannounced_turn = give_way_turn = 0 an intent counts as exact at any age
    own, world = _head_on(_view(1, own_rank=1, rank=2, pos=[[178.0, 60.0]], goal=[[-1000.0, 60.0]], age=2.0),
                          measured=(150.0, 60.0))
    assert DGCCoop(unannounced_turn=0.0, give_way_turn=0.0, stale_after=3.0).treat(own, world)[0] == {"other": GIVE_WAY}
    # by default (give_way_turn = pi) the give-way vehicle may have turned anywhere: R0 + 2 V a = 106 m
    assert DGCCoop(unannounced_turn=0.0, stale_after=3.0).treat(own, world)[0] == {"other": COOPERATIVE}


def test_intent_older_than_stale_after_flies_the_non_cooperative_dgc():
    """With 1 s latency every intent held is at least 1 s old, past the default stale_after (0.95 s):
    dgc-coop falls back to the paper's non-cooperative DGC at every decision, so the pair flies as
    two DGC vehicles do, step for step (the reference: DGC itself, same seed, same sensor draws)."""
    from uavdaa.guidance.dgc_coop import NO_INTENT

    sc = _coop_head_on("dgc-coop", **{"intent.latency_s": 1.0})
    coop = simulate(sc, seed=2, laws={1: "dgc-coop"})
    plain = simulate(sc, seed=2, method="dgc", laws={1: "dgc"})
    np.testing.assert_array_equal(coop.positions, plain.positions)
    assert {v for r in coop.records for v in r.treatment.values()} <= {STALE, NO_INTENT}
    assert coop.metrics()["fleet_min_separation_vehicles_m"] >= 0.98 * sc.parameters.R0


def _cpa(r, w, horizon):
    """Closed form: the least |r + w t| over t in [0, horizon]."""
    r, w = np.asarray(r, float), np.asarray(w, float)
    w2 = float(w @ w)
    t = min(max(-float(r @ w) / w2, 0.0), horizon) if w2 > 0 else 0.0
    return float(np.hypot(*(r + w * t)))


def test_a_give_way_vehicle_that_turned_after_its_broadcast_is_not_left_out():
    """The traced ring:200 encounter (uav6 stand-on, uav169 give-way, t = 446.7 s, docs/algorithm.md "Why
    pairs passed inside R0 on ring:200"): uav169's last broadcast, 0.7 s old, said it resolved against
    another vehicle aiming at -4.8 deg; since then it had turned to 82 deg. Its true state (closed form)
    comes within R0 of uav6's track, yet with give_way_turn = 0 uav6 left it out: its intent, taken as
    exact, cleared uav6 by 50.3 m. By default it may have turned anywhere (2 V a = 19.6 m): kept."""
    own = OwnState(position=np.array([-230.84, 188.14]), heading=0.6036, speed=14.0, goal=np.array([6253.43, 1192.91]))
    true_pos, true_head = np.array([-186.58, 211.61]), 1.4387
    rows = IntentRows(shares=np.ones(1, bool), age=np.array([0.7]), position=np.array([[-192.90, 205.22]]),
                      speed=np.array([14.0]), plan=np.array([[[3578.33, -5265.36]]]), resolving=np.ones(1, bool),
                      side=np.array([-1]), aim=np.array([-0.0841]), defining=("uav153",), rank=np.array([169]))
    view = IntentView.from_rows(rows, own_id="uav6", own_rank=6, time=446.7)
    true_vel = 14.0 * np.array([math.cos(true_head), math.sin(true_head)])
    world = Perception(intruder_positions=true_pos[None], intruder_velocities=true_vel[None],
                       intruder_sigma=np.array([11.0]), intruder_ids=("uav169",), intents=view)
    own_vel = 14.0 * np.array([math.cos(own.heading), math.sin(own.heading)])
    law = DGCCoop()
    # the reference: the true relative motion enters R0 within the give-way horizon
    assert _cpa(true_pos - own.position, true_vel - own_vel, law.give_way_horizon) < law.R0
    # the flight's law, trusting the intent as exact: left out on a prediction 8 m off the truth
    exact = DGCCoop(give_way_turn=0.0)
    treatment, keep, pos, vel, sig = exact.treat(own, world)
    assert treatment == {"uav169": GIVE_WAY} and not keep[0]
    assert 7.0 < math.dist(pos[0], true_pos) <= 2 * 14.0 * 0.7
    assert _cpa(pos[0] - own.position, vel[0] - own_vel, law.give_way_horizon) > law.R0
    # the fix: taken into the bands, and uav6 resolves against it
    c = law.command(own, world)
    assert c.record.treatment == {"uav169": COOPERATIVE}
    assert c.record.status == "resolving" and c.record.defining_object == "uav169"


@settings(max_examples=80, deadline=None)
@given(rx=st.floats(-150.0, 150.0), ry=st.floats(-150.0, 150.0), psi0=st.floats(-math.pi, math.pi),
       own_psi=st.floats(-math.pi, math.pi), speed=st.floats(5.0, 25.0), age=st.floats(0.0, 0.95),
       turns=st.lists(st.tuples(st.floats(0.0, 1.0), st.floats(-math.pi, math.pi)), min_size=0, max_size=4))
def test_a_give_way_vehicle_left_out_clears_the_own_track_wherever_it_turned(rx, ry, psi0, own_psi, speed, age,
                                                                              turns):
    """Brute force: a give-way sender announces heading psi0 (resolving) at its stamp, then flies any
    piecewise heading (turns of any size at random instants) for the message's age. Whenever the
    stand-on vehicle leaves it out, its true position, moving as announced, clears the own track by
    R0 over the horizon (sampled), so the exemption holds whatever turn the message did not carry."""
    h = 1e-3
    n = int(round(age / h))
    psi = np.full(n, psi0)
    for at, heading in sorted(turns):
        psi[int(at * n):] = heading
    start = np.array([rx, ry])
    true = start + speed * h * np.array([np.cos(psi).sum(), np.sin(psi).sum()])
    rows = IntentRows(shares=np.ones(1, bool), age=np.array([n * h]), position=start[None], speed=np.array([speed]),
                      plan=np.array([[[5000.0, 5000.0]]]), resolving=np.ones(1, bool), side=np.array([1]),
                      aim=np.array([psi0]), defining=(None,), rank=np.array([2]))
    own = OwnState(position=np.zeros(2), heading=own_psi, speed=14.0, goal=np.array([3000.0, 0.0]))
    world = Perception(intruder_positions=true[None], intruder_velocities=np.zeros((1, 2)),
                       intruder_sigma=np.array([11.0]), intruder_ids=("other",),
                       intents=IntentView.from_rows(rows, own_id="own", own_rank=1, time=10.0))
    law = DGCCoop()
    if law.treat(own, world)[0].get("other") != GIVE_WAY:
        return
    w = speed * np.array([math.cos(psi0), math.sin(psi0)]) - 14.0 * np.array([math.cos(own_psi), math.sin(own_psi)])
    t = np.linspace(0.0, law.give_way_horizon, 6001)
    assert np.hypot(*(true[None] + w[None] * t[:, None]).T).min() > law.R0 - 1e-6


def _ring200_cluster(give_way_turn, on_change=False, clear_intent="plan"):
    """Four vehicles of ring:200 as they flew at t = 456 s (positions, headings, goals, filing order),
    cooperative dgc-coop on fresh 1 Hz intent (periodic broadcasts unless ``on_change``, and clear
    senders predicted along their plan line, as when the cluster was traced), flown anew for 15 s."""
    from uavdaa.scenario.builtin import ring
    from uavdaa.scenario.model import scenario_from_dict

    d = ring(200)
    d["parameters"]["time_limit"] = 15.0
    d["parameters"]["intent"] = {"on_change": on_change}
    d["vehicles"] = [
        {"id": i, "start": s, "goal": g, "speed": 14.0, "heading_deg": h, "guidance": "dgc-coop", "sees": "all",
         "cooperative": True}
        for i, s, g, h in (("uav6", [-170.42, 172.41], [6253.43, 1192.91], -100.62),
                           ("uav11", [-170.58, 55.75], [5989.83, 2156.47], 22.84),
                           ("uav22", [-146.14, 113.1], [4905.24, 4057.97], 90.23),
                           ("uav121", [-66.9, 219.16], [-5030.28, -3901.89], 157.48))]
    return scenario_from_dict(d), {"dgc-coop": {"give_way_turn": give_way_turn, "clear_intent": clear_intent}}


def test_the_traced_cluster_loses_separation_on_exact_intent_and_keeps_it_by_default():
    """uav22 (give-way) turns after its first broadcast; with the intent taken as exact (give_way_turn
    = 0) uav6 leaves it out while the true pair closes from 64 m to below 0.98 R0; by default uav6
    takes it back into its bands within the period and the fleet keeps 0.98 R0 (periodic broadcasts, as
    traced; with each change broadcast at once, the default, even the exact-intent rule keeps it, and
    so it does with a clear sender predicted in its turn back to its plan, ``clear_intent`` 'turn').
    Separation is judged on the flown positions; both engines fly it bit for bit (dense sensing)."""
    lows = {}
    for gw in (0.0, math.pi):
        sc, e, lows[gw] = _fly_cluster(gw)
        if gw == 0.0:
            # the cause, in uav6's records: uav22 left out while its true state closes inside R0
            P = e.positions
            wrong = 0
            for k, r in enumerate(e.records):
                if r.treatment.get("uav22") != GIVE_WAY:
                    continue
                rel = P[k, 2] - P[k, 0]
                w = 14.0 * np.array([math.cos(e.headings[k, 2]) - math.cos(e.headings[k, 0]),
                                     math.sin(e.headings[k, 2]) - math.sin(e.headings[k, 0])])
                wrong += _cpa(rel, w, 6.0) < sc.parameters.R0
            assert wrong > 0
    R0 = sc.parameters.R0
    assert lows[0.0] < 0.98 * R0 <= lows[math.pi]
    # broadcasting each change of resolution at once (on_change, the default) keeps it even with the
    # intent taken as exact: uav22's turn is announced the step after it is decided
    assert _fly_cluster(0.0, on_change=True)[2] >= 0.98 * R0
    # a clear sender predicted in its turn back to its plan (the option clear_intent 'turn') keeps it too,
    # periodic and with the intent taken as exact
    assert _fly_cluster(0.0, clear_intent="turn")[2] >= 0.98 * R0


def _fly_cluster(give_way_turn, **kw):
    """`_ring200_cluster` flown on both engines (held to the same positions): (scenario, the step loop's
    result, the least distance between two of its vehicles)."""
    from uavdaa.sim.fleet import simulate_fleet

    sc, flo = _ring200_cluster(give_way_turn, **kw)
    e = simulate(sc, seed=0, engine="step", fleet_law_overrides=flo)
    f = simulate_fleet(sc, seed=0, sensing="dense", record=True, fleet_law_overrides=flo)
    np.testing.assert_array_equal(f.positions, e.positions)
    P = e.positions
    n = P.shape[1]
    return sc, e, min(float(np.nanmin(np.hypot(*(P[:, a] - P[:, b]).T))) for a in range(n) for b in range(a + 1, n))


def _zoh_turn(start, heading, speed, goal, age, K, dt, r_max, sub=400):
    """Brute force: the unicycle steered to a fixed point as the clear law steers, u = K W(bearing - phi)
    (at most |W| / dt and r_max) held over each step of dt, integrated by ``sub`` Euler sub-steps per
    step; from the first step at which the heading is within 1e-3 rad of the bearing it flies straight
    to the point (its plan). Returns the position and velocity after ``age`` s."""
    x, y = map(float, start)
    h = float(heading)
    t = 0.0
    turning = True
    while t < age - 1e-9:
        step = min(dt, age - t)
        bearing = math.atan2(goal[1] - y, goal[0] - x)
        psi = (bearing - h + math.pi) % (2 * math.pi) - math.pi
        if turning and abs(psi) <= 1e-3:
            turning = False
        if not turning:
            rest = age - t
            d = math.hypot(goal[0] - x, goal[1] - y)
            go = min(speed * rest, d)
            return (np.array([x + go * math.cos(bearing), y + go * math.sin(bearing)]),
                    speed * np.array([math.cos(bearing), math.sin(bearing)]) if go < d else np.zeros(2))
        u = math.copysign(min(K * abs(psi), abs(psi) / dt), psi)
        if r_max > 0:
            u = max(-r_max, min(r_max, u))
        hs = step / sub
        for _ in range(sub):  # midpoint rule on the heading: second order in hs
            hm = h + 0.5 * u * hs
            x += speed * hs * math.cos(hm)
            y += speed * hs * math.sin(hm)
            h += u * hs
        t += step
    return np.array([x, y]), speed * np.array([math.cos(h), math.sin(h)])


def _predict_clear(start, heading, speed, goal, age, K, dt, r_max):
    """treat_kernel's prediction of one clear sender whose message carries ``heading``."""
    from uavdaa.guidance.intent import T_COOPERATIVE, treat_kernel

    rows = IntentRows(shares=np.ones(1, bool), age=np.array([age]), position=np.array([start], float),
                      speed=np.array([speed]), plan=np.array([[goal]], float), resolving=np.zeros(1, bool),
                      side=np.zeros(1, int), aim=np.full(1, np.nan), defining=(None,), rank=np.zeros(1, int),
                      heading=np.array([heading]))
    view = IntentView.from_rows(rows, own_id="own", own_rank=1, time=10.0)
    out_p, out_v, out_a = np.empty((1, 2)), np.empty((1, 2)), np.empty(1)
    meas = _zoh_turn(start, heading, speed, goal, age, K, dt, r_max)[0][None]
    code = treat_kernel(np.arange(1), meas, 10.0, view.shares, view.held_stamp, view.held_slot, view.stamp,
                        view.position, view.speed, view.resolving, view.aim, view.plan, view.rank, 1, 1e6, 1e6, 0.0,
                        0.0, 3.0, 100.0, 5.0, 50.0, 6.0, out_p, out_v, out_a, view.squeezed_table(), 1,
                        view.heading_table(), K, dt, r_max)
    assert code[0] == T_COOPERATIVE
    return out_p[0], out_v[0]


@settings(max_examples=80, deadline=None)
@given(heading=st.floats(-math.pi, math.pi), speed=st.floats(5.0, 25.0), bearing=st.floats(-math.pi, math.pi),
       dist=st.floats(150.0, 2000.0), steps=st.integers(0, 12), K=st.floats(0.2, 3.0),
       r_max=st.sampled_from([0.0, 0.3, 1.0]))
def test_a_clear_sender_is_predicted_turning_back_to_its_plan_as_the_brute_force_unicycle(heading, speed, bearing,
                                                                                          dist, steps, K, r_max):
    """clear_intent 'turn': the prediction of a clear sender from the heading it broadcast is the unicycle
    steered to its waypoint at u = K W(bearing - phi) (rate-limited as the law is), integrated by brute
    force, to the sub-step integration's error; its velocity is that of the heading it flies then."""
    dt = 0.1
    start = np.array([30.0, -40.0])
    goal = start + dist * np.array([math.cos(bearing), math.sin(bearing)])
    age = steps * dt
    ref_p, ref_v = _zoh_turn(start, heading, speed, goal, age, K, dt, r_max)
    p, v = _predict_clear(start, heading, speed, goal, age, K, dt, r_max)
    np.testing.assert_allclose(p, ref_p, atol=1e-4)
    np.testing.assert_allclose(v, ref_v, atol=1e-3 * speed)


@given(psi0=st.floats(0.3, 3.0), K=st.floats(0.2, 3.0), steps=st.integers(1, 12))
@settings(max_examples=40, deadline=None)
def test_the_turn_towards_a_far_point_closes_its_heading_error_geometrically(psi0, K, steps):
    """Closed form: towards a point so far that its bearing does not move, the law's heading error after
    n steps is psi0 (1 - min(K dt, 1))^n (u = K psi held over each step); the predicted velocity's
    direction says so."""
    dt = 0.1
    p, v = _predict_clear([0.0, 0.0], -psi0, 14.0, [1e9, 0.0], steps * dt, K, dt, 0.0)
    expect = psi0 * (1.0 - min(K * dt, 1.0)) ** steps
    if expect > 1e-3:
        assert math.atan2(-v[1], v[0]) == pytest.approx(expect, abs=1e-6)


def test_a_flown_clear_vehicle_turning_back_is_where_its_receiver_predicts_it():
    """Two cooperative dgc-coop vehicles far from conflict, the first flying 120 deg off its goal's
    bearing: at every step of the flight, what the second's decision makes of it (`treat_rows` on the
    fleet stepper's own intent tables) is its true position with ``clear_intent`` 'turn', to 1e-6 m;
    along its plan line ('plan', the rule before) it is metres off within the period."""
    from uavdaa.guidance.coop_kernel import C_SIZE, treat_rows
    from uavdaa.scenario.builtin import ring
    from uavdaa.scenario.model import scenario_from_dict
    from uavdaa.sim.fleet import FleetStepper

    d = ring(2)
    d["parameters"]["time_limit"] = 6.0
    d["parameters"]["intent"] = {"on_change": True}
    d["obstacles"] = []
    d["vehicles"] = [
        {"id": "a", "start": [0.0, 0.0], "goal": [2000.0, 0.0], "speed": 14.0, "heading_deg": 120.0,
         "guidance": "dgc-coop", "sees": "all", "cooperative": True},
        {"id": "b", "start": [0.0, -200.0], "goal": [-2000.0, -200.0], "speed": 14.0, "heading_deg": 180.0,
         "guidance": "dgc-coop", "sees": "all", "cooperative": True}]
    worst = {}
    for mode in ("turn", "plan"):
        sim = FleetStepper(scenario_from_dict(d), seed=0, fleet_law_overrides={"dgc-coop": {"clear_intent": mode}})
        net = sim._net
        prm = sim.aux[1, :C_SIZE].copy()
        off = []
        while not sim.done:
            P, V, t = sim.pos.copy(), sim.vel.copy(), sim.k * 0.1
            sim.step()
            pos, vel = P[[0]].copy(), V[[0]].copy()
            c, _ = treat_rows(np.array([0]), pos, vel, np.array([50.0]), P[1, 0], P[1, 1], V[1, 0], V[1, 1], t,
                              net[0], net[9][1], net[10][1], net[2], net[3], net[4], net[5], net[7], net[20], net[21],
                              1, prm, net[24], net[26])
            assert c[0] == 0  # cooperative
            off.append(math.dist(pos[0], P[0]))
        worst[mode] = max(off)
    assert worst["turn"] < 1e-6
    assert worst["plan"] > 2.0


def test_a_squeezed_sender_is_placed_where_it_broadcast_with_the_disc_bound():
    """``squeezed_intent='stamp'``: a fresh squeezed sender is put at its position at the stamp of its
    message, with the velocity it is sensed to fly and sigma = intent_sigma + V a / 3 (3 sigma covers the
    V a it can have flown since: closed form), never left out; measured farther than the conformance
    bound plus V a from that position it is non-conforming (the sensed row, the sensor's sigma)."""
    aim = math.pi + 0.6
    kw = dict(own_rank=1, rank=2, pos=[[200.0, 0.0]], goal=[[-1000.0, 0.0]], resolving=True, side=-1, aim=aim,
              defining="own")
    law = DGCCoop(squeezed_intent="stamp")
    own, world = _head_on(_view(1, squeezed=True, age=0.6, **kw), measured=(195.0, 4.0))
    treatment, keep, pos, vel, sig = law.treat(own, world)
    assert treatment == {"other": SQUEEZED} and keep[0]
    np.testing.assert_array_equal(pos[0], [200.0, 0.0])
    np.testing.assert_array_equal(vel[0], [-14.0, 0.0])
    assert math.isclose(sig[0], 3.0 + 14.0 * 0.6 / 3.0)
    assert law.command(own, world).record.treatment == {"other": SQUEEZED}
    for dx, want in ((law.conformance_bound + 14.0 * 0.6 - 0.5, SQUEEZED),
                     (law.conformance_bound + 14.0 * 0.6 + 0.5, "nonconforming")):
        own, world = _head_on(_view(1, squeezed=True, age=0.6, **kw), measured=(200.0 + dx, 0.0))
        treatment, keep, pos, vel, sig = law.treat(own, world)
        assert treatment == {"other": want}
        if want != SQUEEZED:
            np.testing.assert_array_equal(pos[0], [200.0 + dx, 0.0])
            assert sig[0] == 50.0
    own, world = _head_on(_view(1, age=0.6, **kw))  # not flagged: as any other intent
    got, ref = law.treat(own, world), DGCCoop().treat(own, world)
    assert got[0] == ref[0] == {"other": COOPERATIVE}  # 0.6 s old: inside R0 + 2 V a, taken back from giving way
    for a, b in zip(got[1:], ref[1:]):
        np.testing.assert_array_equal(a, b)
