"""Artificial potential field (APF), the paper's first benchmark: eq. (23).

Lee, Shin and Tsourdos write the APF law directly as a heading rate (Section 4.1, eq. 23)::

    u = k_way psi_way (exp(-R_way / R0) + 1)
        - sum_i k_in  psi_in_i     exp(-R_in_i / R0)
        - sum_j k_obs psi_j,centre exp(-(R_j,centre - r_j) / R0)

with psi_* the bearing of the object relative to the current heading, W(bearing - heading) (eq. 5).
As ``docs/algorithm.md`` reads it ("The baselines' reading"): k_way = 1; the step h(.) of Table 1 switches
a repulsive term on only inside its range, k_in = 1 while R_in < 55 m and k_obs = 1 while
R_centre - r_j < 75 m (else 0); obstacles are circles of radius r_j (the largest centroid-vertex
distance, `PolygonSet.radius`) about their vertex centroids (`PolygonSet.centroids`), because
"conventional APF can consider only circular/ellipsoidal obstacles". The law uses the perceived
(filtered) intruder positions. See ``docs/baselines.md``.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_scalar
from uavdaa.guidance.base import (
    Command,
    DecisionRecord,
    LawBase,
    OwnState,
    Perception,
    law_config,
    require_positive,
)


def apf_heading_rate(position, heading, goal, *, intruder_positions=(), obstacle_centres=(), obstacle_radii=(),
                     k_way=1.0, k_in=1.0, k_obs=1.0, R0=50.0, intruder_range=55.0, obstacle_range=75.0):
    """Heading rate of the paper's potential-field law, eq. (23).

    Parameters
    ----------
    position : (2,) array_like
        Own position (m).
    heading : float
        Own heading phi (rad, from +x counter-clockwise).
    goal : (2,) array_like
        Waypoint (m).
    intruder_positions : (N, 2) array_like
        (Estimated) intruder positions (m).
    obstacle_centres : (J, 2) array_like
        Centres of the circular obstacle models (m).
    obstacle_radii : (J,) array_like
        Their radii r_j (m).
    k_way, k_in, k_obs : float
        Gains of the attractive and the two repulsive terms (Table 1: 1).
    R0 : float
        Length scale of the exponentials, the minimum separation (m), 50.
    intruder_range : float
        k_in acts only while R_in < intruder_range (Table 1: 55 m).
    obstacle_range : float
        k_obs acts only while R_centre - r_j < obstacle_range (Table 1: 75 m).

    Returns
    -------
    float
        u (rad/s), unlimited.

    Notes
    -----
    Eq. (23) with psi = W(bearing - phi) (eq. 5). At the goal itself (R_way = 0) the attractive
    bearing is taken as 0 (no pull); an object exactly at the own position has bearing 0 too.

    Examples
    --------
    >>> apf_heading_rate((0, 0), 0.0, (1000, 0))
    0.0
    >>> round(apf_heading_rate((0, 0), 0.0, (0, 1000)), 6)  # pi/2 * (exp(-20) + 1)
    1.570796
    """
    p = np.asarray(position, dtype=float).reshape(2)
    g = np.asarray(goal, dtype=float).reshape(2)
    q = np.ascontiguousarray(np.asarray(intruder_positions, dtype=float).reshape(-1, 2))
    c = np.asarray(obstacle_centres, dtype=float).reshape(-1, 2)
    rad = np.ascontiguousarray(np.asarray(obstacle_radii, dtype=float).reshape(-1))
    return float(apf_rate_kernel(float(p[0]), float(p[1]), float(heading), float(g[0]), float(g[1]), q,
                                 np.ascontiguousarray(c[:, 0]), np.ascontiguousarray(c[:, 1]), rad, float(k_way),
                                 float(k_in), float(k_obs), float(R0), float(intruder_range), float(obstacle_range)))


@numba.njit(cache=True)
def apf_rate_kernel(x, y, heading, gx, gy, intruders, ocx, ocy, orad, k_way, k_in, k_obs, R0, intruder_range,
                    obstacle_range):
    """Eq. (23) compiled, the one implementation of the APF law (the step loop and the fleet stepper).

    ``intruders`` is (N, 2), the obstacle circles ``ocx, ocy, orad`` (J,); the terms are summed in
    index order, the intruders' sum then the obstacles' subtracted from the attraction. A NaN
    intruder position (never measured) repels nothing.
    """
    dx = gx - x
    dy = gy - y
    R_way = math.hypot(dx, dy)
    psi_way = wrap_scalar(math.atan2(dy, dx) - heading) if R_way > 0.0 else 0.0
    u = k_way * psi_way * (math.exp(-R_way / R0) + 1.0)
    s = 0.0
    for q in range(intruders.shape[0]):
        rx = intruders[q, 0] - x
        ry = intruders[q, 1] - y
        R = math.hypot(rx, ry)
        if R < intruder_range:
            s += k_in * _bearing(rx, ry, heading) * math.exp(-R / R0)
    u -= s
    s = 0.0
    for j in range(orad.shape[0]):
        rx = ocx[j] - x
        ry = ocy[j] - y
        gap = math.hypot(rx, ry) - orad[j]
        if gap < obstacle_range:
            s += k_obs * _bearing(rx, ry, heading) * math.exp(-gap / R0)
    return u - s


@numba.njit(cache=True)
def _bearing(rx, ry, heading):
    """W(atan2(r) - heading), 0 for an object exactly at the own position."""
    if rx == 0.0 and ry == 0.0:
        return 0.0
    return wrap_scalar(math.atan2(ry, rx) - heading)


def obstacle_circles(polygons):
    """The circles APF models obstacles by: centre x, centre y (vertex centroids) and radius (m), (J,) each."""
    if not len(polygons):
        z = np.empty(0)
        return z, z, z
    c = polygons.centroids
    return (np.ascontiguousarray(c[:, 0]), np.ascontiguousarray(c[:, 1]),
            np.ascontiguousarray(polygons.radius, dtype=float))


@law_config
class APF(LawBase):
    """The paper's artificial-potential-field benchmark, eq. (23).

    Parameters (keyword-only)
    -------------------------
    k_way, k_in, k_obs : float
        Gains (Table 1: 1, and h(.) switches the repulsive ones).
    R0 : float
        Length scale of the exponentials (m), 50.
    intruder_range : float
        Range (m) below which an intruder repels, 55.
    obstacle_range : float
        Gap R_centre - r_j (m) below which an obstacle's circle repels, 75.
    turn_rate_limit : float or None
        |u| is clipped to this (rad/s); None for no limit (the paper's simulations).
    """

    name = "apf"
    k_way: float = 1.0
    k_in: float = 1.0
    k_obs: float = 1.0
    R0: float = 50.0
    intruder_range: float = 55.0
    obstacle_range: float = 75.0
    turn_rate_limit: float | None = None

    def validate(self):
        super().validate()
        p = self.params
        require_positive(p, ("R0", "intruder_range", "obstacle_range"))
        for key in ("k_way", "k_in", "k_obs"):
            if not (isinstance(p[key], (int, float)) and math.isfinite(p[key])):
                raise ValueError(f"{key}: must be a finite number, got {p[key]!r}")

    def command(self, own: OwnState, world: Perception, memory=None) -> Command:
        """Heading rate (rad/s) of eq. (23) from the perceived intruders and the obstacle circles."""
        p = self.params
        poly = world.polygons
        cx, cy, rad = obstacle_circles(poly)
        q = np.ascontiguousarray(np.asarray(world.intruder_positions, dtype=float).reshape(-1, 2))
        u = apf_rate_kernel(float(own.position[0]), float(own.position[1]), float(own.heading), float(own.goal[0]),
                            float(own.goal[1]), q, cx, cy, rad, float(p["k_way"]), float(p["k_in"]),
                            float(p["k_obs"]), float(p["R0"]), float(p["intruder_range"]), float(p["obstacle_range"]))
        u = float(self.clamp(u))
        return Command(heading_rate=u, record=DecisionRecord(own.time, u, "steering"))
