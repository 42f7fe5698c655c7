"""DGC's squeeze_keep_side: with every heading blocked, the least intruder margin that frees a heading on
the side committed to, checked against a brute-force search over the margin given up and the headings."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from uavdaa.guidance import DGC, OwnState, Perception, PolygonSet

R0 = 50.0
V = 14.0
STEP = 2.0 / 2 ** 7  # the kernel's bisection resolution on the margin g in [0, 2]
HEADINGS = np.linspace(-math.pi, math.pi, 14400, endpoint=False)  # 0.025 deg


def _radii(rp0, g):
    """The squeeze rule's radii (docs/algorithm.md): Rp - g (Rp - R0) up to g = 1, then R0 (2 - g)."""
    return rp0 - g * (rp0 - R0) if g <= 1.0 else np.full(rp0.shape, R0 * max(0.0, 2.0 - g))


def _miss(pos, vel, theta):
    """Closest future distance (m) to each intruder (rows) for the own ship flying each heading (columns)."""
    wx = V * np.cos(theta)[None, :] - vel[:, :1]
    wy = V * np.sin(theta)[None, :] - vel[:, 1:]
    rx, ry = pos[:, :1], pos[:, 1:]
    w2 = wx * wx + wy * wy
    t = np.clip((rx * wx + ry * wy) / np.maximum(w2, 1e-12), 0.0, None)
    return np.hypot(rx - wx * t, ry - wy * t)


def _free(pos, vel, rp0, g, theta):
    return np.all(_miss(pos, vel, theta) >= _radii(rp0, g)[:, None], axis=0)


def _least_on_side(pos, vel, rp0, phi, side):
    """The least g on the bisection's grid whose radii free a heading reached from phi by a turn of less
    than pi towards ``side`` (1 left, -1 right), by brute force over the headings; None when none does."""
    turn = side * ((HEADINGS - phi + math.pi) % (2 * math.pi) - math.pi)
    miss = _miss(pos, vel, HEADINGS[(turn > 0.0) & (turn < math.pi)])
    for k in range(129):
        if np.any(np.all(miss >= _radii(rp0, k * STEP)[:, None], axis=0)):
            return k * STEP
    return None


def _world(pos, vel, sigma):
    return Perception(polygons=PolygonSet([], []), intruder_positions=pos, intruder_velocities=vel,
                      intruder_sigma=np.full(len(pos), sigma), intruder_ids=tuple(f"i{k}" for k in range(len(pos))))


@st.composite
def squeezes(draw):
    """4-6 intruders spread round the own ship, 1.15 to 1.6 R0 away, slow, from any direction."""
    n = draw(st.integers(4, 6))
    phi = draw(st.floats(-math.pi, math.pi))
    base = draw(st.floats(0.0, 2 * math.pi))
    pos, vel = [], []
    for k in range(n):
        a = base + 2 * math.pi * k / n + draw(st.floats(-0.4, 0.4))
        d = R0 * draw(st.floats(1.15, 1.6))
        pos.append([d * math.cos(a), d * math.sin(a)])
        s = draw(st.floats(0.0, 5.0))
        b = draw(st.floats(-math.pi, math.pi))
        vel.append([s * math.cos(b), s * math.sin(b)])
    return phi, np.array(pos), np.array(vel), draw(st.floats(1.0, 5.0)), draw(st.sampled_from([1, -1]))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow])
@given(squeezes())
def test_the_margin_given_up_is_the_least_that_frees_the_committed_side(case):
    phi, pos, vel, sigma, side = case
    goal = 1.0e4 * np.array([math.cos(phi + 0.3), math.sin(phi + 0.3)])
    own = OwnState(position=np.zeros(2), heading=phi, speed=V, goal=goal, turn_rate=0.1 * side)
    memory = (side, None)  # the side committed to at the previous decision
    w = _world(pos, vel, sigma)
    law = dict(recognition_range_intruder=1000.0)
    plain = DGC(squeeze="nearest", **law).command(own, w, memory).record
    assume(plain.status == "escape")  # every heading blocked
    rp0 = np.asarray(plain.protected_radius)
    assume(np.all(np.hypot(pos[:, 0], pos[:, 1]) > rp0 + 1.0))  # outside every band radius: cones only
    kept = DGC(squeeze_keep_side=True, **law).command(own, w, memory).record
    default = DGC(**law).command(own, w, memory).record
    # with no side committed (no memory), the turn in progress commits to nothing: the rule without it
    a = DGC(squeeze_keep_side=True, **law).command(own, w, None).record
    b = DGC(**law).command(own, w, None).record
    assert (a.given_up, a.target, a.psi_d) == (b.given_up, b.target, b.psi_d)
    ref = _least_on_side(pos, vel, rp0, phi, side)
    if ref is None:  # no margin frees that side: the rule without it
        assert kept.given_up == default.given_up and kept.target == default.target
        return
    g = kept.given_up
    # the brute-force grid of headings can only miss a freed gap narrower than its step
    assert ref - STEP - 1e-12 <= g <= ref + 1e-12, (g, ref)
    assert g >= default.given_up - 1e-12  # never less than the least margin freeing any heading
    np.testing.assert_allclose(kept.protected_radius, _radii(rp0, g), rtol=1e-12)
    # the heading aimed at is free of every intruder at the radii flown
    assert _free(pos, vel, rp0, g - 1e-9, np.array([kept.target]))[0]
    if _free(pos, vel, rp0, g + 1e-9, np.array([phi]))[0]:
        return  # the margin freed the current heading itself: the decision as without a kept side
    assert kept.status == "resolving" and kept.side == ("left" if side == 1 else "right")
    # turning that way, to an edge less than pi away (the target is the edge plus the edge margin)
    assert side * kept.psi_d > 0.0 and (side * (kept.edge - phi)) % (2 * math.pi) < math.pi
    if abs(default.psi_d) < math.pi and default.psi_d * side > 0.0:
        # the least margin anywhere already opened the committed side: nothing to change
        assert g == default.given_up


def test_the_squeeze_keeps_a_turn_the_rule_without_it_reverses():
    """A squeeze whose least opening is on the right, the left freed only by more margin: committed
    left, the kept rule turns left; without it the law turns right."""
    pos = np.array([[-45.0, -53.8], [10.8, -63.2], [70.4, 49.7], [29.8, 60.0], [-69.9, 26.6]])
    vel = np.zeros((5, 2))
    own = OwnState(position=np.zeros(2), heading=0.0, speed=V, goal=np.array([1.0e4, 0.0]))
    w = _world(pos, vel, 20.0)
    law = dict(recognition_range_intruder=1000.0)
    default = DGC(**law).command(own, w, (1, None)).record
    kept = DGC(squeeze_keep_side=True, **law).command(own, w, (1, None)).record
    rp0 = np.asarray(DGC(squeeze="nearest", **law).command(own, w).record.protected_radius)
    assert default.squeezed and default.psi_d < 0.0
    assert kept.psi_d > 0.0 and kept.given_up > default.given_up
    ref = _least_on_side(pos, vel, rp0, 0.0, 1)
    assert ref - STEP - 1e-12 <= kept.given_up <= ref + 1e-12


def test_squeeze_keep_side_is_checked():
    with pytest.raises(ValueError, match="squeeze_keep_side"):
        DGC(squeeze_keep_side=1)
    with pytest.raises(ValueError, match="squeeze_keep_side"):
        DGC(squeeze="nearest", squeeze_keep_side=True)


def test_with_the_committed_side_walled_off_the_rule_without_it_decides():
    """Zones ahead, on the left and behind block every left turn of less than pi at any intruder margin,
    two intruders the right: committed left, the kept rule gives up the least margin anywhere and decides
    as the rule without it."""
    zones = [np.array([[100.0, -30.0], [2000.0, -30.0], [2000.0, 2000.0], [100.0, 2000.0]]),
             np.array([[-2000.0, 100.0], [2000.0, 100.0], [2000.0, 2000.0], [-2000.0, 2000.0]]),
             np.array([[-2000.0, -2000.0], [-100.0, -2000.0], [-100.0, 2000.0], [-2000.0, 2000.0]])]
    pos = np.array([[0.0, -70.0], [60.0, -50.0]])
    w = Perception(polygons=PolygonSet(zones, ["ahead", "left", "behind"]), intruder_positions=pos,
                   intruder_velocities=np.zeros((2, 2)), intruder_sigma=np.full(2, 3.0), intruder_ids=("a", "b"))
    own = OwnState(position=np.zeros(2), heading=0.0, speed=V, goal=np.array([1.0e4, 0.0]))
    law = dict(recognition_range_intruder=1000.0)
    assert DGC(squeeze="nearest", **law).command(own, w, (1, None)).record.status == "escape"
    default = DGC(**law).command(own, w, (1, None)).record
    kept = DGC(squeeze_keep_side=True, **law).command(own, w, (1, None)).record
    assert default.squeezed and default.given_up > 0.0 and default.psi_d < 0.0
    assert (kept.given_up, kept.target, kept.psi_d, kept.side) == (default.given_up, default.target, default.psi_d,
                                                                   default.side)
