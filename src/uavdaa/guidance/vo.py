"""Velocity obstacle (VO) heading selection, a baseline the paper does not have.

At every decision the law forms the set of own headings (at the own, fixed speed) whose velocity
lies inside some object's velocity obstacle, and flies the free heading closest to the waypoint
bearing:

* Intruder i (perceived position p_i and velocity v_i): the truncated velocity obstacle of
  van den Berg et al. (RVO/ORCA practice; the cone of Fiorini & Shiller truncated at a time
  horizon tau). Heading theta is blocked when the relative track r - (V u(theta) - v_i) t comes within
  R0 for some t in (0, tau] and closer than it is now. Outside R0 the second condition follows from
  the first; inside R0 it blocks only the closing headings, so being inside alone never fills the
  circle.
* Polygon j: its collision cone, the angular extent of the polygon buffered by R0
  (eqs. 7-8; the compiled `uavdaa.guidance._kernel.polygon_band`, the same cone DGC sees), for
  polygons within V tau + R0 (reachable within the horizon) and not beyond the waypoint.
  A static object's VO is its cone (Fiorini & Shiller 1998).

Headings are evaluated on a grid of ``n_headings`` offsets from the waypoint bearing (the bearing
itself included), so "closest" is exact to the grid step. Ties between the two sides go right
(clockwise), as the rules of the air turn head-on traffic. If every heading is blocked, the law
takes the heading outside all polygon cones that maximises the smallest predicted miss distance
to the intruders (the least violation, as ORCA's fallback program does); if the polygons alone
block everything (inside one), it flies the escape heading away from the nearest boundary point.
The chosen heading is tracked with the bounded proportional rate u = K W(theta* - phi), |u| <= r_max.
There is no reciprocity (the intruders do not cooperate) and no memory.

References
----------
P. Fiorini and Z. Shiller, "Motion planning in dynamic environments using velocity obstacles",
Int. J. Robotics Research 17(7), 760-772, 1998.
J. van den Berg, M. Lin and D. Manocha, "Reciprocal velocity obstacles for real-time multi-agent
navigation", IEEE ICRA 2008; J. van den Berg, S. J. Guy, M. Lin and D. Manocha, "Reciprocal
n-body collision avoidance" (ORCA), Robotics Research, Springer STAR 70, 3-19, 2011.
"""
from __future__ import annotations

import math

import numpy as np

from uavdaa.guidance.base import (
    Command,
    DecisionRecord,
    LawBase,
    OwnState,
    Perception,
    law_config,
    require_positive,
)
from uavdaa.guidance.vo_kernel import STATUSES, miss_matrix, offsets_kernel, vo_config, vo_decide, vo_rate


def heading_offsets(n_headings: int) -> np.ndarray:
    """Offsets 0, -d, +d, -2d, +2d, ... (d = 2 pi / n): the search order, right before left."""
    return offsets_kernel(int(n_headings))


def intruder_miss_distance(headings, speed, rel_position, velocity, time_horizon):
    """Closest approach within (0, tau] of the track held at each heading, per intruder.

    Parameters
    ----------
    headings : (H,) array_like
        Candidate own headings (rad).
    speed : float
        Own speed V (m/s).
    rel_position : (N, 2) array_like
        Intruder positions relative to the own ship (m).
    velocity : (N, 2) array_like
        Intruder velocities (m/s).
    time_horizon : float
        tau (s); ``inf`` gives the untruncated cone.

    Returns
    -------
    d_min : (H, N) ndarray
        Smallest distance (m) over t in [0, tau].
    closing : (H, N) ndarray of bool
        Whether the track gets closer than it is now (by more than 1e-9 m): the heading closes on
        the intruder.

    Examples
    --------
    >>> d, c = intruder_miss_distance([0.0, np.pi / 2, np.pi], 10.0, [[100.0, 0.0]], [[0.0, 0.0]], 30.0)
    >>> d.round(6).tolist(), c.tolist()
    ([[0.0], [100.0], [100.0]], [[True], [False], [False]])
    """
    th = np.ascontiguousarray(np.asarray(headings, dtype=float).reshape(-1))
    r = np.ascontiguousarray(np.asarray(rel_position, dtype=float).reshape(-1, 2))
    v = np.ascontiguousarray(np.asarray(velocity, dtype=float).reshape(-1, 2))
    # own velocity relative to each intruder: w = V u(theta) - v_i; the gap is r - w t (compiled: miss_kernel)
    return miss_matrix(th, float(speed), r, v, float(time_horizon))


def in_arc(headings, start, length):
    """Whether each heading lies in the counter-clockwise arc (start, length)."""
    if length >= 2.0 * math.pi:
        return np.ones(np.shape(headings), dtype=bool)
    return np.mod(np.asarray(headings) - start, 2.0 * math.pi) <= length


def vo_heading(position, speed, goal, *, intruder_positions=(), intruder_velocities=(), polygons=None,
               R0=50.0, time_horizon=30.0, n_headings=360):
    """The free heading nearest the waypoint bearing, and why.

    Parameters
    ----------
    position, goal : (2,) array_like
        Own position and waypoint (m).
    speed : float
        Own speed (m/s).
    intruder_positions, intruder_velocities : (N, 2) array_like
        Perceived intruder states (m, m/s).
    polygons : PolygonSet, optional
    R0 : float
        Protected radius (m).
    time_horizon : float
        tau (s) of the truncated velocity obstacles.
    n_headings : int
        Grid size on the circle.

    Returns
    -------
    heading : float
        The chosen heading (rad), wrapped.
    status : str
        'clear' (waypoint bearing free), 'deviating' (nearest free heading), 'least-violation'
        (no free heading; the best miss distance outside the polygons), 'escape' (inside a
        polygon's cone everywhere).
    """
    p = np.asarray(position, dtype=float).reshape(2)
    g = np.asarray(goal, dtype=float).reshape(2)
    q = np.ascontiguousarray(np.asarray(intruder_positions, dtype=float).reshape(-1, 2))
    v = np.ascontiguousarray(np.asarray(intruder_velocities, dtype=float).reshape(-1, 2))
    px, py, po = _poly_arrays(polygons)
    heading, status = vo_decide(float(p[0]), float(p[1]), float(speed), float(g[0]), float(g[1]), q, v, px, py, po,
                                float(R0), float(time_horizon), int(n_headings))
    return float(heading), STATUSES[status]


def _poly_arrays(polygons):
    if polygons is None or not len(polygons):
        return np.zeros(0), np.zeros(0), np.zeros(1, dtype=np.int64)
    return (np.ascontiguousarray(polygons.x, dtype=float), np.ascontiguousarray(polygons.y, dtype=float),
            np.ascontiguousarray(polygons.offsets, dtype=np.int64))


class VORecord(DecisionRecord):
    """The decision: time, chosen heading (rad), status and the commanded heading rate."""

    __slots__ = ("heading",)

    def __init__(self, time, heading, status, heading_rate):
        DecisionRecord.__init__(self, time, heading_rate, status)
        self.heading = heading

    def extra(self):
        return {"heading": self.heading}

    def __repr__(self):
        return f"VORecord(t={self.time:.1f}, status={self.status!r}, heading={self.heading:.3f})"


@law_config
class VelocityObstacle(LawBase):
    """Velocity-obstacle heading selection (Fiorini & Shiller 1998; truncated as in RVO/ORCA).

    Parameters (keyword-only)
    -------------------------
    K : float
        Heading gain (1/s) of u = K W(theta* - phi), 1.
    R0 : float
        Protected radius (m), 50.
    time_horizon : float
        tau (s) of the intruders' truncated velocity obstacles; polygons count within V tau + R0. 30.
    n_headings : int
        Candidate headings on the circle, 360 (1 degree).
    turn_rate_limit : float or None
        |u| <= r_max (rad/s); None for none.
    """

    name = "vo"
    K: float = 1.0
    R0: float = 50.0
    time_horizon: float = 30.0
    n_headings: int = 360
    turn_rate_limit: float | None = None

    def validate(self):
        super().validate()
        p = self.params
        require_positive(p, ("K", "R0", "time_horizon"), allow_inf=True)
        if not (isinstance(p["n_headings"], int) and not isinstance(p["n_headings"], bool) and p["n_headings"] >= 8):
            raise ValueError(f"n_headings: must be an integer >= 8, got {p['n_headings']!r}")

    def command(self, own: OwnState, world: Perception, memory=None) -> Command:
        """Steer to the free heading closest to the waypoint bearing."""
        p = self.params
        pos, goal = own.position, own.goal
        q = np.ascontiguousarray(np.asarray(world.intruder_positions, dtype=float).reshape(-1, 2))
        v = np.ascontiguousarray(np.asarray(world.intruder_velocities, dtype=float).reshape(-1, 2))
        px, py, po = _poly_arrays(world.polygons)
        u, target, status = vo_rate(float(pos[0]), float(pos[1]), float(own.heading), float(own.speed), float(goal[0]),
                                    float(goal[1]), q, v, px, py, po, vo_config(p))
        u, target, status = float(u), float(target), STATUSES[status]
        return Command(heading_rate=u, record=VORecord(own.time, target, status, u))
