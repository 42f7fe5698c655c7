"""ORCA (optimal reciprocal collision avoidance) as RVO2 computes it, on the paper's vehicles.

A dense-traffic baseline (docs/baselines.md). At every decision the own ship takes the velocity
RVO2 would give it in a simulation of itself and the intruders it recognises (within
``recognition_range_intruder``, at their perceived positions and velocities, each preferring to
keep its velocity), with the zones it recognises as RVO2 obstacles, after one step of ``dt``:
ORCA's velocity, the one closest to its preferred one (``speed`` towards the waypoint) in the
intersection of the half-planes of the reciprocal velocity obstacles over ``time_horizon`` and of
the zones over ``time_horizon_obstacles`` (van den Berg, Guy, Lin and Manocha 2011). The
decision is computed by the compiled port of RVO2 (`uavdaa.guidance.orca_kernel`, the fleet
stepper's too), which equals RVO2 itself (``pyrvo``, the optional extra ``uavdaa[orca]``, that
`rvo2_velocity` drives) to the bit. The law needs no pyrvo: pyrvo is the reference the port is held to. Every agent has the radius R0 / 2, so ORCA keeps the centres
R0 apart when both sides apply it, and the own ship's centre R0 / 2 from a zone.

The vehicles keep their speed (a unicycle at constant speed, like every law here): the law takes
the direction of ORCA's velocity as the heading to fly and commands ``u = W(theta - phi) / dt``,
the rate that reaches it in one step, within the turn-rate limit. Where ORCA would slow down the
vehicle flies on at its speed, which is where ORCA's guarantee is lost on these vehicles; when
ORCA's velocity is (numerically) zero the heading is kept.

Reference: J. van den Berg, S. J. Guy, M. Lin and D. Manocha, "Reciprocal n-body collision
avoidance", Robotics Research (ISRR 2009), Springer Tracts in Advanced Robotics 70, 2011, 3-19;
RVO2 library https://gamma.cs.unc.edu/RVO2/, Python bindings https://github.com/hanruihua/pyrvo.
"""
from __future__ import annotations

import math

import numpy as np

from uavdaa.guidance.base import Command, DecisionRecord, LawBase, OwnState, Perception, law_config, require_positive
from uavdaa.guidance.orca_kernel import STATUSES as ORCA_STATUSES
from uavdaa.guidance.orca_kernel import orca_config, orca_decide, zone_obstacles


def _pyrvo():
    try:
        import pyrvo
    except ImportError:  # pragma: no cover - exercised only without the extra
        raise ImportError("rvo2_velocity (RVO2 itself, the ORCA port's reference) needs pyrvo: "
                          "pip install 'uavdaa[orca]'") from None
    return pyrvo


class ORCARecord(DecisionRecord):
    """An ORCA decision: ``status`` 'clear' (ORCA keeps the preferred velocity) or 'resolving';
    ``target`` the heading of ORCA's velocity (rad), ``orca_speed`` its magnitude (m/s), and
    ``neighbours`` the intruders handed to RVO2."""

    __slots__ = ("target", "orca_speed", "neighbours")

    def __init__(self, time, heading_rate, status, target, orca_speed, neighbours, defining_object=None):
        DecisionRecord.__init__(self, time, heading_rate, status, None, defining_object)
        self.target = target
        self.orca_speed = orca_speed
        self.neighbours = neighbours

    def extra(self) -> dict:
        return {"target": float(self.target), "orca_speed": float(self.orca_speed), "neighbours": list(self.neighbours)}


@law_config
class ORCA(LawBase):
    """ORCA as RVO2 computes it (the compiled port of RVO2), heading-only at constant speed.

    Parameters (keyword-only)
    -------------------------
    R0 : float
        Separation (m); every agent's radius is R0 / 2.
    recognition_range_intruder : float
        RVO2's neighbour distance (m), the paper's R_RC,i, 250.
    time_horizon : float
        ORCA's time horizon for other agents (s), 10.
    time_horizon_obstacles : float
        ORCA's time horizon for obstacles (s), 5.
    max_neighbors : int
        RVO2's maximum number of neighbours, 20.
    dt : float
        Decision period (s): RVO2's time step, and the time the commanded turn takes.
    turn_rate_limit : float or None
        |u| <= r_max (rad/s); None for none.
    capture_radius : float
        Waypoint capture radius (m): inside it the preferred velocity is zero.

    Examples
    --------
    >>> ORCA(R0=50.0).time_horizon
    10.0
    """

    name = "orca"
    R0: float = 50.0
    recognition_range_intruder: float = 250.0
    time_horizon: float = 10.0
    time_horizon_obstacles: float = 5.0
    max_neighbors: int = 20
    dt: float = 0.1
    turn_rate_limit: float | None = None
    capture_radius: float = 5.0

    def validate(self):
        super().validate()
        p = self.params
        require_positive(p, ("R0", "recognition_range_intruder", "time_horizon", "time_horizon_obstacles", "dt"))
        m = p["max_neighbors"]
        if isinstance(m, bool) or not isinstance(m, int) or m < 1:
            raise ValueError(f"max_neighbors: must be a positive integer, got {m!r}")

    def command(self, own: OwnState, world: Perception, memory=None) -> Command:
        """Heading rate (rad/s) towards the heading of ORCA's velocity, with its `ORCARecord`.

        The decision is the compiled port of RVO2 (`orca_kernel.orca_decide`, RVO2's velocity to the
        bit among intruders and zones, the one the fleet stepper calls); `rvo2_velocity` asks RVO2
        itself (pyrvo) for the same velocity."""
        p = self.params
        rc = p["recognition_range_intruder"]
        ids = world.intruder_ids
        rel = world.intruder_positions - own.position
        near_idx = np.flatnonzero(np.hypot(rel[:, 0], rel[:, 1]) < rc)
        near = tuple(ids[q] if q < len(ids) else f"intruder {q}" for q in near_idx)
        poly = world.polygons
        u, target, nvx, nvy, status, _ = orca_decide(
            float(own.position[0]), float(own.position[1]), float(own.heading), float(own.speed),
            float(own.goal[0]), float(own.goal[1]),
            np.ascontiguousarray(np.asarray(world.intruder_positions, dtype=float).reshape(-1, 2)),
            np.ascontiguousarray(np.asarray(world.intruder_velocities, dtype=float).reshape(-1, 2)),
            *_polygon_arrays(poly), orca_config(p))
        u = float(u)
        record = ORCARecord(own.time, u, ORCA_STATUSES[status], float(target), math.hypot(nvx, nvy), near)
        return Command(u, record, None)

    def zone_obstacles(self, own, world):
        """The zones the own ship recognises, as RVO2 obstacles (counter-clockwise, in its frame): those
        whose boundary is nearer than max(their recognition range, ``recognition_range_intruder``), the
        polygons themselves (no margin: the own ship's radius R0 / 2 keeps its centre R0 / 2 off them)."""
        ox, oy, off = zone_obstacles(float(own.position[0]), float(own.position[1]), *_polygon_arrays(world.polygons),
                                     float(self.params["recognition_range_intruder"]))
        return [list(zip(ox[lo:hi].tolist(), oy[lo:hi].tolist())) for lo, hi in zip(off[:-1], off[1:])]


def _polygon_arrays(poly):
    return (np.ascontiguousarray(poly.x, dtype=float), np.ascontiguousarray(poly.y, dtype=float),
            np.ascontiguousarray(poly.offsets, dtype=np.int64), np.ascontiguousarray(poly.recognition_range,
                                                                                     dtype=float))


def rvo2_velocity(params, own, world, near_idx, obstacles=()):
    """ORCA's new velocity of the own ship from RVO2 itself (pyrvo): one RVO2 simulation of the own
    ship and the intruders ``near_idx``, with ``obstacles`` (RVO2 polygons), one step of ``dt``.
    Returns (new velocity, preferred velocity) as tuples."""
    pyrvo = _pyrvo()
    p = params
    rc, r = p["recognition_range_intruder"], 0.5 * p["R0"]
    V = float(own.speed)
    sim = pyrvo.RVOSimulator()
    sim.set_time_step(p["dt"])
    # RVO2 computes in single precision: the own ship sits at the origin of its frame
    o = np.asarray(own.position, dtype=float)
    vel = (V * math.cos(own.heading), V * math.sin(own.heading))
    args = (rc, p["max_neighbors"], p["time_horizon"], p["time_horizon_obstacles"], r)
    sim.add_agent((0.0, 0.0), *args, V, vel)
    g = own.goal - own.position
    dg = math.hypot(g[0], g[1])
    pref = (V * g[0] / dg, V * g[1] / dg) if dg > p["capture_radius"] else (0.0, 0.0)
    sim.set_agent_pref_velocity(0, pref)
    for q in near_idx:
        pos = world.intruder_positions[q] - o
        v = world.intruder_velocities[q]
        v = (0.0, 0.0) if not np.all(np.isfinite(v)) else (float(v[0]), float(v[1]))
        a = sim.add_agent((float(pos[0]), float(pos[1])), *args, max(V, math.hypot(*v)), v)
        sim.set_agent_pref_velocity(a, v)
    for verts in obstacles:
        sim.add_obstacle(verts)
    if obstacles:
        sim.process_obstacles()
    sim.do_step()
    return sim.get_agent_velocity(0).to_tuple(), pref


__all__ = ["ORCA", "ORCARecord", "rvo2_velocity"]
