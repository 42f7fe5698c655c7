"""Fuzzing the maths: whatever the geometry, the law answers with a finite rate within its limit."""
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.geometry import arc_union
from uavdaa.guidance import DGC, OwnState, Perception, PolygonSet, blocked_headings

coord = st.floats(-400, 400, allow_nan=False)
maybe_nan = st.one_of(coord, st.just(float("nan")))


@st.composite
def worlds(draw):
    n_poly = draw(st.integers(0, 4))
    polys = []
    for _ in range(n_poly):
        cx, cy = draw(coord), draw(coord)
        kind = draw(st.sampled_from(["square", "touching", "sliver", "tiny"]))
        s = {"square": 40.0, "touching": 40.0, "sliver": 0.5, "tiny": 1e-3}[kind]
        sq = np.array([[cx - s, cy - s], [cx + s, cy - s], [cx + s, cy + s], [cx - s, cy + s]])
        if kind == "sliver":
            sq[:, 0] *= 200
        polys.append(sq)
        if kind == "touching":  # a second square sharing an edge
            polys.append(sq + np.array([2 * s, 0.0]))
    n_int = draw(st.integers(0, 5))
    pos = np.array([[draw(maybe_nan), draw(maybe_nan)] for _ in range(n_int)]).reshape(-1, 2)
    vel = np.array([[draw(st.floats(-40, 40)), draw(st.floats(-40, 40))] for _ in range(n_int)]).reshape(-1, 2)
    sig = np.array([draw(st.one_of(st.floats(0, 200), st.just(float("nan")))) for _ in range(n_int)])
    if n_int and draw(st.booleans()):
        pos[0] = 0.0  # an intruder exactly at the own ship
    if n_int > 1 and draw(st.booleans()):
        vel[1] = [14.0, 0.0]  # zero relative velocity
    return polys, pos, vel, sig


@settings(max_examples=400, deadline=None)
@given(worlds(), st.floats(-math.pi, math.pi), st.one_of(st.none(), st.floats(0.05, 2.0)), coord, coord)
def test_dgc_never_returns_nan_or_exceeds_its_limit(world, heading, r_max, gx, gy):
    polys, pos, vel, sig = world
    law = DGC(turn_rate_limit=r_max)
    w = Perception(polygons=PolygonSet(polys), intruder_positions=pos, intruder_velocities=vel,
                   intruder_sigma=sig, intruder_ids=tuple(f"i{k}" for k in range(len(pos))))
    own = OwnState(position=np.zeros(2), heading=heading, speed=14.0, goal=np.array([gx, gy]))
    mem = None
    for _ in range(3):
        c = law.command(own, w, mem)
        mem = c.memory
        assert math.isfinite(c.heading_rate)
        if r_max is not None:
            assert abs(c.heading_rate) <= r_max + 1e-12
        arcs = c.record.arcs
        assert arcs == sorted(arcs)
        for s, e in arcs:
            assert -math.pi <= s <= math.pi and -math.pi <= e <= math.pi


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(coord, coord, st.floats(0, 40), st.floats(0, 40)), max_size=4), st.floats(0, 200),
       st.floats(0.1, 40))
def test_blocked_arcs_are_well_formed(intr, sigma, V):
    arcs = blocked_headings((0.0, 0.0), V, intruders=[((x, y), (vx, vy)) for x, y, vx, vy in intr], R0=50.0, sigma=sigma)
    assert arcs == sorted(arcs)
    assert arc_union(arcs) == arcs or np.allclose(arc_union(arcs), arcs)
    for s, e in arcs:
        assert -math.pi <= s <= math.pi and -math.pi <= e <= math.pi
