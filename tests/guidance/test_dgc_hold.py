"""DGC's resolution hold (``hold_time``, issue 13) and the resolution-episode count of both engines.

References from outside the code: a status sequence traced by hand for a scripted perception
(blocked / free at known decision times), the hold's heading command computed from the record of
the last resolution, and episode counts read off a law whose statuses are scripted by time.
"""
import math

import numpy as np
import pytest

from uavdaa import load_scenario
from uavdaa.guidance.base import Command, DecisionRecord, OwnState, Perception
from uavdaa.guidance.dgc import DGC
from uavdaa.scenario.model import scenario_from_dict
from uavdaa.sim import simulate
from uavdaa.sim.fleet import fleet_unsupported

HEAD_ON = Perception(intruder_positions=np.array([[200.0, 0.0]]), intruder_velocities=np.array([[-10.0, 0.0]]),
                     intruder_sigma=np.array([0.0]), intruder_ids=("b",))
FREE = Perception()


def _fly(law, worlds, dt=0.1, heading=0.0):
    """Decisions of ``law`` at t = 0, dt, 2 dt, ... on the given perceptions, memory carried over."""
    memory, out = None, []
    for k, w in enumerate(worlds):
        own = OwnState(position=np.array([0.0, 0.0]), heading=heading, speed=10.0, goal=np.array([1000.0, 0.0]),
                       time=round(k * dt, 10))
        c = law.command(own, w, memory)
        memory = c.memory
        out.append(c)
    return out


def test_hand_traced_status_sequence():
    # blocked at t = 0, 0.1 and 0.8; hold 0.35 s: free decisions at 0.2, 0.3, 0.4 (0.1-0.3 s after
    # the last blocked one) are held, 0.5 (0.4 s) is released, 0.9 (0.1 s after 0.8) is held again
    worlds = [HEAD_ON, HEAD_ON, FREE, FREE, FREE, FREE, FREE, FREE, HEAD_ON, FREE]
    held = [c.record.status for c in _fly(DGC(hold_time=0.35), worlds)]
    assert held == ["resolving", "resolving", "resolving", "resolving", "resolving", "clear", "clear", "clear",
                    "resolving", "resolving"]
    plain = [c.record.status for c in _fly(DGC(), worlds)]
    assert plain == ["resolving", "resolving", "clear", "clear", "clear", "clear", "clear", "clear", "resolving",
                     "clear"]


def test_held_decision_repeats_the_last_resolution():
    law = DGC(hold_time=1.0, K=1.0, dt=0.1)
    cs = _fly(law, [HEAD_ON, FREE, FREE], heading=0.05)
    last = cs[0].record
    for k, c in enumerate(cs[1:], start=1):
        r = c.record
        assert r.held == pytest.approx(0.1 * k)
        assert (r.side, r.target, r.edge, r.defining_object) == (last.side, last.target, last.edge, "b")
        psi = math.remainder(last.target - 0.05, 2 * math.pi)
        assert c.heading_rate == pytest.approx(math.copysign(min(abs(psi), abs(psi) / 0.1), psi))
        assert c.memory[:2] == cs[0].memory[:2]  # the side stays committed
    assert cs[0].record.held is None and "held" not in cs[0].record.to_dict()
    assert cs[1].record.to_dict()["held"] == pytest.approx(0.1)


def test_hold_is_released_when_the_held_heading_is_blocked():
    law = DGC(hold_time=5.0)
    target = _fly(law, [HEAD_ON])[0].record.target
    # a stationary intruder 150 m away 0.25 rad beyond the held heading: its band (half-angle
    # asin(50/150) = 0.34 rad) holds the held heading and not the waypoint bearing 0
    b = target + math.copysign(0.25, target)
    other = Perception(intruder_positions=np.array([[150 * math.cos(b), 150 * math.sin(b)]]),
                       intruder_velocities=np.zeros((1, 2)), intruder_sigma=np.array([0.0]), intruder_ids=("c",))
    assert abs(b) > math.asin(50 / 150) and abs(b - target) < math.asin(50 / 150)
    cs = _fly(law, [HEAD_ON, other])
    assert cs[1].record.status == "clear" and cs[1].memory is None


def test_zero_hold_is_todays_law():
    worlds = [HEAD_ON, HEAD_ON, FREE, HEAD_ON, FREE]
    a, b = _fly(DGC(), worlds), _fly(DGC(hold_time=0.0), worlds)
    assert [(c.heading_rate, c.memory) for c in a] == [(c.heading_rate, c.memory) for c in b]
    with pytest.raises(ValueError, match="hold_time"):
        DGC(hold_time=-1.0)


class _Scripted:
    """A law whose status follows a schedule of (start time, status); it flies straight."""

    name = "scripted-status"
    turn_rate_limit = None

    def __init__(self, schedule):
        self.schedule = schedule

    def reset(self, own, world, *, rng, forecast=None):
        return None

    def command(self, own, world, memory=None):
        status = [s for t, s in self.schedule if own.time >= t - 1e-9][-1]
        return Command(0.0, DecisionRecord(own.time, 0.0, status))


def test_episodes_of_a_scripted_flight():
    sc = load_scenario("paper")
    # resolving from 2 s to 3 s, escape 3-4 s (the same episode), clear, then resolving 6-7 s and from 9 s
    sched = [(0.0, "clear"), (2.0, "resolving"), (3.0, "escape"), (4.0, "clear"), (6.0, "resolving"),
             (7.0, "steering"), (9.0, "vertical")]
    m = simulate(sc, method=_Scripted(sched), seed=0, engine="step").metrics()
    assert m["resolution_episodes"] == 3
    assert simulate(sc, method=_Scripted([(0.0, "resolving")]), engine="step").metrics()["resolution_episodes"] == 1


def test_both_engines_count_the_same_episodes_and_the_hold_flies_on_the_step_loop():
    sc = load_scenario("paper")
    step = simulate(sc, seed=2, engine="step")
    fleet = simulate(sc, seed=2, engine="fleet")
    assert step.metrics()["resolution_episodes"] == fleet.metrics()["resolution_episodes"] > 0
    assert step.metrics()["resolution_episodes"] == step.resolution_episodes()  # from the records
    assert "DGC hold_time 5 s" in fleet_unsupported(sc, law_overrides={"hold_time": 5.0})
    held = simulate(sc, seed=2, engine="auto", law_overrides={"hold_time": 5.0}, record_decisions=False)
    assert held.engine == "step"
    assert held.metrics()["resolution_episodes"] <= step.metrics()["resolution_episodes"]


def test_hold_in_3d_keeps_the_vertical_speed():
    d = {"format": "uavdaa-scenario/1", "name": "v", "parameters": {"h0": 30.0, "time_limit": 60.0},
         "vehicles": [{"id": "own", "start": [-300, 0], "goal": [300, 0], "speed": 10.0, "altitude_m": 100.0,
                       "goal_altitude_m": 100.0},
                      {"id": "b", "start": [300, 0], "goal": [-300, 0], "speed": 10.0, "altitude_m": 100.0,
                       "guidance": "straight"}]}
    sc = scenario_from_dict(d)
    res = simulate(sc, seed=0, engine="step", law_overrides={"hold_time": 3.0})
    recs = res.records
    held = [r for r in recs if r.held is not None]
    assert held
    for r in held:  # each held record repeats a resolution less than 3 s old
        assert 0.0 < r.held < 3.0
        prev = [q for q in recs if q.time < r.time and q.held is None and q.status != "clear"][-1]
        assert r.time - prev.time == pytest.approx(r.held)
        assert (r.status, r.target, r.dimension) == (prev.status, prev.target, prev.dimension)
        if prev.dimension == "vertical":
            assert r.vertical_speed == prev.vertical_speed
