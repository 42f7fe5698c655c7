"""The compiled core of the velocity-obstacle law (`uavdaa.guidance.vo`), shared by both engines.

`vo.vo_heading` (and so `VelocityObstacle.command`, the step loop) and the fleet stepper's
`_decide_all` call the same `vo_decide`, so the two engines fly VO alike to the bit. The law has
no memory.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_scalar
from uavdaa.geometry.polygon import distance_kernel
from uavdaa.guidance._kernel import polygon_band

TWO_PI = 2.0 * math.pi
# layout of the parameter vector of the fleet stepper's VO vehicles
(V_K, V_R0, V_TAU, V_N, V_RMAX) = range(5)
V_SIZE = 5
# statuses
VO_CLEAR, VO_DEVIATING, VO_LEAST, VO_ESCAPE = 0, 1, 2, 3
STATUSES = ("clear", "deviating", "least-violation", "escape")


@numba.njit(cache=True)
def offsets_kernel(n_headings):
    """Offsets 0, -d, +d, -2d, +2d, ... (d = 2 pi / n): the search order, right before left."""
    d = TWO_PI / n_headings
    out = np.empty(n_headings)
    out[0] = 0.0
    for k in range(1, n_headings // 2 + 1):
        if 2 * k - 1 < n_headings:
            out[2 * k - 1] = -k * d
        if 2 * k < n_headings:
            out[2 * k] = k * d
    return out


@numba.njit(cache=True)
def miss_kernel(th, speed, rx, ry, vx, vy, tau):
    """Closest approach within [0, tau] of the own track held at heading ``th`` to one intruder, and
    whether the track closes on it (by more than 1e-9 m); see `vo.intruder_miss_distance`."""
    wx = speed * math.cos(th) - vx
    wy = speed * math.sin(th) - vy
    w2 = wx * wx + wy * wy
    t = (rx * wx + ry * wy) / w2 if w2 > 0.0 else 0.0
    if t < 0.0:
        t = 0.0
    elif t > tau:
        t = tau
    d = math.hypot(rx - wx * t, ry - wy * t)
    return d, d < math.hypot(rx, ry) - 1e-9


@numba.njit(cache=True)
def vo_decide(px, py, speed, gx, gy, nb_pos, nb_vel, poly_x, poly_y, poly_off, R0, tau, n_headings):
    """The free heading nearest the waypoint bearing and its status code (VO_*); see `vo.vo_heading`.

    An intruder farther than R0 + 1 m + (V + |v_i|) tau is skipped: no heading brings it within R0
    in the horizon, and (every free heading being decided by nearer ones) it cannot set the least
    violation either, so the result is that of the full sum. The headings are tried in search order
    and the search stops at the first free one; the miss distances of every heading are computed
    only when none is free.
    """
    R_way = math.hypot(gx - px, gy - py)
    theta_way = math.atan2(gy - py, gx - px)
    off = offsets_kernel(n_headings)
    H = off.shape[0]
    cand = np.empty(H)
    for h in range(H):
        cand[h] = theta_way + off[h]
    poly_blocked = np.zeros(H, dtype=np.bool_)
    escape = 0.0
    nearest = np.inf
    reach = speed * tau + R0
    for j in range(poly_off.shape[0] - 1):
        lo = poly_off[j]
        hi = poly_off[j + 1]
        xs = poly_x[lo:hi]
        ys = poly_y[lo:hi]
        s, L, _, _, dist, inside = polygon_band(px, py, xs, ys, R0)
        if not inside and (dist > reach or dist > R_way):
            continue
        for h in range(H):
            if L >= TWO_PI or (cand[h] - s) % TWO_PI <= L:
                poly_blocked[h] = True
        if abs(dist) < nearest:
            nearest = abs(dist)
            _, qx, qy = distance_kernel(px, py, xs, ys)
            escape = math.atan2(qy - py, qx - px) if inside else math.atan2(py - qy, px - qx)
    # the intruders within reach, relative to the own ship
    m = nb_pos.shape[0]
    rel = np.empty((m, 4))
    k = 0
    for q in range(m):
        rx = nb_pos[q, 0] - px
        ry = nb_pos[q, 1] - py
        vx = nb_vel[q, 0]
        vy = nb_vel[q, 1]
        if math.hypot(rx, ry) > R0 + 1.0 + (speed + math.hypot(vx, vy)) * tau:
            continue
        rel[k, 0] = rx
        rel[k, 1] = ry
        rel[k, 2] = vx
        rel[k, 3] = vy
        k += 1
    # the first heading in search order outside every cone (the search stops there)
    for h in range(H):
        if poly_blocked[h]:
            continue
        blocked = False
        for q in range(k):
            d, closing = miss_kernel(cand[h], speed, rel[q, 0], rel[q, 1], rel[q, 2], rel[q, 3], tau)
            if closing and d < R0:
                blocked = True
                break
        if not blocked:
            if h == 0:
                return wrap_scalar(theta_way), VO_CLEAR
            return wrap_scalar(cand[h]), VO_DEVIATING
    # none: the least violation outside the zones' cones (the largest smallest miss distance), else escape
    best = -1
    best_d = -np.inf
    for h in range(H):
        if poly_blocked[h]:
            continue
        worst = np.inf
        for q in range(k):
            d, closing = miss_kernel(cand[h], speed, rel[q, 0], rel[q, 1], rel[q, 2], rel[q, 3], tau)
            if closing and d < worst:
                worst = d
        if best < 0 or worst > best_d:
            best = h
            best_d = worst
    if best >= 0:
        return wrap_scalar(cand[best]), VO_LEAST
    return wrap_scalar(escape), VO_ESCAPE


@numba.njit(cache=True)
def vo_rate(px, py, heading, speed, gx, gy, nb_pos, nb_vel, poly_x, poly_y, poly_off, cfg):
    """`VelocityObstacle.command`'s decision: (u, target, status) with u = K W(theta* - phi), |u| <= r_max."""
    target, status = vo_decide(px, py, speed, gx, gy, nb_pos, nb_vel, poly_x, poly_y, poly_off, cfg[V_R0], cfg[V_TAU],
                               int(cfg[V_N]))
    u = cfg[V_K] * wrap_scalar(target - heading)
    r = cfg[V_RMAX]
    if r > 0.0:
        u = max(-r, min(r, u))
    return u, target, status


def vo_config(params) -> np.ndarray:
    """The parameter vector of `vo_rate` from a `VelocityObstacle`'s parameters."""
    c = np.zeros(V_SIZE)
    c[V_K] = params["K"]
    c[V_R0] = params["R0"]
    c[V_TAU] = params["time_horizon"]
    c[V_N] = params["n_headings"]
    r = params["turn_rate_limit"]
    c[V_RMAX] = float(r) if r is not None else 0.0
    return c


@numba.njit(cache=True)
def miss_matrix(th, speed, r, v, tau):
    """`miss_kernel` for every heading (H,) and intruder (N, 2): (H, N) distances and closing flags."""
    H = th.shape[0]
    N = r.shape[0]
    d = np.empty((H, N))
    c = np.empty((H, N), dtype=np.bool_)
    for h in range(H):
        for q in range(N):
            d[h, q], c[h, q] = miss_kernel(th[h], speed, r[q, 0], r[q, 1], v[q, 0], v[q, 1], tau)
    return d, c
