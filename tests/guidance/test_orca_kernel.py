"""The compiled port of RVO2's ORCA (`uavdaa.guidance.orca_kernel`) against RVO2 itself (pyrvo), a peer program.

Random own ships among random intruders, sparse and crowded (overlapping protected zones, where
RVO2 projects on the cut-off circle of one time step, and infeasible half-planes, where it falls
back to linearProgram3), with few and many neighbours: the port gives RVO2's new velocity (it
computes in RVO2's single precision, operation for operation), and `ORCA.command` the same
decision through either.
"""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

pyrvo = pytest.importorskip("pyrvo")

from uavdaa.guidance.base import OwnState, Perception  # noqa: E402
from uavdaa.guidance.orca import ORCA, rvo2_velocity  # noqa: E402
from uavdaa.guidance.orca_kernel import orca_config, orca_decide, orca_new_velocity  # noqa: E402

coord = st.floats(-1.0, 1.0, allow_nan=False)


@st.composite
def cases(draw):
    m = draw(st.integers(0, 24))
    spread = draw(st.sampled_from([40.0, 120.0, 300.0]))  # 40 m: a crowd inside the protected radius
    law = ORCA(R0=draw(st.sampled_from([30.0, 50.0])), max_neighbors=draw(st.integers(1, 12)),
               time_horizon=draw(st.sampled_from([2.0, 10.0, 30.0])),
               recognition_range_intruder=draw(st.sampled_from([100.0, 250.0])),
               dt=draw(st.sampled_from([0.1, 0.5])))
    x0, y0 = draw(st.floats(-2000, 2000)), draw(st.floats(-2000, 2000))
    own = OwnState(position=np.array([x0, y0]), heading=draw(st.floats(-4.0, 4.0)),
                   speed=draw(st.sampled_from([10.0, 14.0, 20.0])),
                   goal=np.array([x0 + draw(st.floats(-900, 900)), y0 + draw(st.floats(-900, 900))]), time=0.0)
    rel = np.array([[draw(coord), draw(coord)] for _ in range(m)]).reshape(m, 2) * spread
    vel = np.array([[draw(coord), draw(coord)] for _ in range(m)]).reshape(m, 2) * 20.0
    return law, own, own.position + rel, vel


def _near(law, own, pos):
    rel = pos - own.position
    return np.flatnonzero(np.hypot(rel[:, 0], rel[:, 1]) < law.params["recognition_range_intruder"])


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=cases())
def test_the_port_gives_rvo2s_new_velocity(case):
    law, own, pos, vel = case
    rel = (pos - own.position).astype(np.float32)
    d2 = rel[:, 0] * rel[:, 0] + rel[:, 1] * rel[:, 1]
    assume(len(np.unique(d2)) == len(d2))  # RVO2 breaks ties in distance by its kd-tree's order
    world = Perception(intruder_positions=pos, intruder_velocities=vel)
    nv, _ = rvo2_velocity(law.params, own, world, _near(law, own, pos))
    _, _, nx, ny, _, cnt = orca_decide(float(own.position[0]), float(own.position[1]), float(own.heading),
                                       float(own.speed), float(own.goal[0]), float(own.goal[1]), pos, vel,
                                       orca_config(law.params))
    assert nx == pytest.approx(nv[0], abs=1e-9) and ny == pytest.approx(nv[1], abs=1e-9)
    assert cnt == len(_near(law, own, pos))


@pytest.mark.parametrize("radius,closing,infeasible", [(30.0, 0.9, True), (45.0, 0.9, True), (80.0, 0.9, True),
                                                       (200.0, 0.0, False)])
def test_the_port_takes_rvo2s_fallback_and_collision_branches_alike(radius, closing, infeasible):
    """A ring of eight intruders closing on the own ship from every side: inside the combined radius (RVO2
    projects on the cut-off circle of one time step) the half-planes do not intersect and linearProgram3
    decides, and still at 80 m; eight static intruders at 200 m (out of reach in the 10 s horizon) leave the
    half-planes intersecting."""
    law = ORCA(R0=50.0, max_neighbors=10)
    own = OwnState(position=np.zeros(2), heading=0.0, speed=14.0, goal=np.array([500.0, 0.0]), time=0.0)
    a = np.linspace(0, 2 * math.pi, 8, endpoint=False) + 0.1
    pos = radius * np.stack([np.cos(a), np.sin(a)], axis=1)
    vel = -closing * 14.0 * np.stack([np.cos(a), np.sin(a)], axis=1)
    world = Perception(intruder_positions=pos, intruder_velocities=vel)
    nv, pref = rvo2_velocity(law.params, own, world, np.arange(8))
    _, _, nx, ny, status, _ = orca_decide(0.0, 0.0, 0.0, 14.0, 500.0, 0.0, pos, vel, orca_config(law.params))
    assert (nx, ny) == pytest.approx(nv, abs=1e-9)
    if infeasible:
        assert status == 1 and math.hypot(nx - pref[0], ny - pref[1]) > 1.0  # ORCA moves off the preferred velocity
    f = np.float32
    *_, lp3 = orca_new_velocity(f(14.0), f(0.0), f(14.0), f(0.0), f(14.0), f(25.0), pos.astype(f), vel.astype(f),
                                f(25.0), f(250.0), 10, f(10.0), f(0.1))
    assert lp3 == infeasible


def test_the_law_decides_alike_through_the_port_and_through_pyrvo(monkeypatch):
    """`ORCA.command` without zones (the port) and with RVO2 forced (an empty zone list handed to pyrvo)."""
    import uavdaa.guidance.orca as orca_mod

    rng = np.random.default_rng(3)
    law = ORCA()
    for _ in range(50):
        own = OwnState(position=rng.uniform(-100, 100, 2), heading=float(rng.uniform(-3, 3)), speed=14.0,
                       goal=rng.uniform(-800, 800, 2), time=1.0)
        pos = own.position + rng.uniform(-200, 200, (6, 2))
        vel = rng.uniform(-14, 14, (6, 2))
        world = Perception(intruder_positions=pos, intruder_velocities=vel, intruder_ids=tuple("abcdef"))
        port = law.command(own, world)
        nv, pref = rvo2_velocity(law.params, own, world, _near(law, own, pos))
        target = math.atan2(nv[1], nv[0])
        assert port.record.target == pytest.approx(target, abs=1e-12)
        assert port.record.orca_speed == pytest.approx(math.hypot(*nv), abs=1e-12)
        assert port.heading_rate == pytest.approx(law.clamp(float(orca_mod.wrap_angle(target - own.heading)) / 0.1),
                                                  abs=1e-9)
        assert port.record.neighbours == tuple("abcdef"[q] for q in _near(law, own, pos))
