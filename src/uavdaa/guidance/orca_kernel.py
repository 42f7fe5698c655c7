"""A compiled port of RVO2's ORCA velocity for one agent among agents (no obstacles), shared by both engines.

RVO2 (``Agent::computeNewVelocity``, ``linearProgram1/2/3`` of ``Agent.cc``, RVO2 2.0.3 as
``pyrvo`` ships it) computes in single precision; this port does too, operation for operation in
RVO2's order (a vector divided by a scalar is multiplied by its inverse, as ``Vector2::operator/``
does; ``std::min``/``std::max`` keep their first argument on ties), so it gives RVO2's new
velocity to the bit (tests/guidance/test_orca_kernel.py holds it to pyrvo on random cases).
The neighbours are RVO2's: the agents within the neighbour distance (in single precision),
the ``max_neighbors`` nearest, nearest first.

Obstacles (zones) are not ported: `ORCA.command` hands decisions with zones in range to pyrvo,
and the fleet stepper refuses ORCA vehicles when zones are in force.

Reference: J. van den Berg, S. J. Guy, M. Lin and D. Manocha, "Reciprocal n-body collision
avoidance", Robotics Research, Springer STAR 70, 2011, 3-19; RVO2 https://gamma.cs.unc.edu/RVO2/.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_scalar

F = np.float32
# layout of the parameter vector of `orca_decide`
(O_R0, O_RC, O_TAU, O_TAU_OBST, O_MAXN, O_DT, O_RMAX, O_CAPTURE) = range(8)
O_SIZE = 8
ORCA_CLEAR, ORCA_RESOLVING = 0, 1
STATUSES = ("clear", "resolving")


@numba.njit(cache=True, error_model="numpy")
def _sqrt(x):
    # sqrt in double rounded to single is sqrtf (53 >= 2 x 24 + 2: no double-rounding error)
    return np.float32(math.sqrt(np.float64(x)))


@numba.njit(cache=True, error_model="numpy")
def _lp1(lp, ld, no, radius, ox, oy, direction_opt):
    """linearProgram1: (ok, x, y) on line ``no`` subject to lines 0..no-1 and the speed circle."""
    zero = np.float32(0.0)
    dot = lp[no, 0] * ld[no, 0] + lp[no, 1] * ld[no, 1]
    disc = dot * dot + radius * radius - (lp[no, 0] * lp[no, 0] + lp[no, 1] * lp[no, 1])
    if disc < zero:
        return False, zero, zero
    sq = _sqrt(disc)
    t_left = -dot - sq
    t_right = -dot + sq
    eps = np.float32(0.00001)
    for i in range(no):
        denom = ld[no, 0] * ld[i, 1] - ld[no, 1] * ld[i, 0]
        numer = ld[i, 0] * (lp[no, 1] - lp[i, 1]) - ld[i, 1] * (lp[no, 0] - lp[i, 0])
        if abs(denom) <= eps:
            if numer < zero:
                return False, zero, zero
            continue
        t = numer / denom
        if denom >= zero:
            if t < t_right:
                t_right = t
        else:
            if t_left < t:
                t_left = t
        if t_left > t_right:
            return False, zero, zero
    if direction_opt:
        if ox * ld[no, 0] + oy * ld[no, 1] > zero:
            return True, lp[no, 0] + t_right * ld[no, 0], lp[no, 1] + t_right * ld[no, 1]
        return True, lp[no, 0] + t_left * ld[no, 0], lp[no, 1] + t_left * ld[no, 1]
    t = ld[no, 0] * (ox - lp[no, 0]) + ld[no, 1] * (oy - lp[no, 1])
    if t < t_left:
        t = t_left
    elif t > t_right:
        t = t_right
    return True, lp[no, 0] + t * ld[no, 0], lp[no, 1] + t * ld[no, 1]


@numba.njit(cache=True, error_model="numpy")
def _lp2(lp, ld, L, radius, ox, oy, direction_opt, rx, ry):
    """linearProgram2 over lines 0..L-1: (index of the first line that fails, or L; x, y)."""
    zero = np.float32(0.0)
    one = np.float32(1.0)
    if direction_opt:
        rx = ox * radius
        ry = oy * radius
    elif ox * ox + oy * oy > radius * radius:
        inv = one / _sqrt(ox * ox + oy * oy)
        rx = (ox * inv) * radius
        ry = (oy * inv) * radius
    else:
        rx = ox
        ry = oy
    for i in range(L):
        if ld[i, 0] * (lp[i, 1] - ry) - ld[i, 1] * (lp[i, 0] - rx) > zero:
            ok, x, y = _lp1(lp, ld, i, radius, ox, oy, direction_opt)
            if not ok:
                return i, rx, ry
            rx = x
            ry = y
    return L, rx, ry


@numba.njit(cache=True, error_model="numpy")
def _lp3(lp, ld, L, n_obst, begin, radius, rx, ry):
    """linearProgram3: the least-violation velocity when the ORCA half-planes do not intersect."""
    eps = np.float32(0.00001)
    half = np.float32(0.5)
    one = np.float32(1.0)
    zero = np.float32(0.0)
    distance = zero
    pp = np.empty((L, 2), dtype=np.float32)
    pd = np.empty((L, 2), dtype=np.float32)
    for i in range(begin, L):
        if ld[i, 0] * (lp[i, 1] - ry) - ld[i, 1] * (lp[i, 0] - rx) > distance:
            k = 0
            for j in range(n_obst):
                pp[k, 0] = lp[j, 0]
                pp[k, 1] = lp[j, 1]
                pd[k, 0] = ld[j, 0]
                pd[k, 1] = ld[j, 1]
                k += 1
            for j in range(n_obst, i):
                det = ld[i, 0] * ld[j, 1] - ld[i, 1] * ld[j, 0]
                if abs(det) <= eps:
                    if ld[i, 0] * ld[j, 0] + ld[i, 1] * ld[j, 1] > zero:
                        continue
                    px = half * (lp[i, 0] + lp[j, 0])
                    py = half * (lp[i, 1] + lp[j, 1])
                else:
                    s = (ld[j, 0] * (lp[i, 1] - lp[j, 1]) - ld[j, 1] * (lp[i, 0] - lp[j, 0])) / det
                    px = lp[i, 0] + s * ld[i, 0]
                    py = lp[i, 1] + s * ld[i, 1]
                dx = ld[j, 0] - ld[i, 0]
                dy = ld[j, 1] - ld[i, 1]
                inv = one / _sqrt(dx * dx + dy * dy)
                pp[k, 0] = px
                pp[k, 1] = py
                pd[k, 0] = dx * inv
                pd[k, 1] = dy * inv
                k += 1
            fail, x, y = _lp2(pp, pd, k, radius, -ld[i, 1], ld[i, 0], True, rx, ry)
            if fail >= k:
                rx = x
                ry = y
            distance = ld[i, 0] * (lp[i, 1] - ry) - ld[i, 1] * (lp[i, 0] - rx)
    return rx, ry


@numba.njit(cache=True, error_model="numpy")
def orca_new_velocity(vx, vy, pref_x, pref_y, max_speed, radius, others_pos, others_vel, others_radius, neighbor_dist,
                      max_neighbors, time_horizon, time_step):
    """RVO2's new velocity of an agent at the origin among others (single precision throughout).

    Parameters are as RVO2's agent: its velocity and preferred velocity, its maximum speed and radius;
    the others' positions relative to it and velocities ((m, 2), rounded to single precision as
    pyrvo rounds them), their radius; the neighbour distance, maximum neighbours, time horizon and the
    simulation's time step. Returns the new velocity (x, y) as float32 and whether the half-planes
    did not intersect (RVO2's linearProgram3 decided).
    """
    m = others_pos.shape[0]
    zero = np.float32(0.0)
    one = np.float32(1.0)
    half = np.float32(0.5)
    # RVO2's neighbours: within the neighbour distance, the max_neighbors nearest, nearest first
    range_sq = neighbor_dist * neighbor_dist
    order = np.empty(m, dtype=np.int64)
    dist = np.empty(m, dtype=np.float32)
    cnt = 0
    for q in range(m):
        x = zero - others_pos[q, 0]
        y = zero - others_pos[q, 1]
        d2 = x * x + y * y
        if d2 < range_sq:
            if cnt < max_neighbors:
                cnt += 1
            i = cnt - 1
            while i != 0 and d2 < dist[i - 1]:
                dist[i] = dist[i - 1]
                order[i] = order[i - 1]
                i -= 1
            dist[i] = d2
            order[i] = q
            if cnt == max_neighbors:
                range_sq = dist[cnt - 1]
    lp = np.empty((cnt, 2), dtype=np.float32)
    ld = np.empty((cnt, 2), dtype=np.float32)
    inv_th = one / time_horizon
    for k in range(cnt):
        q = order[k]
        rpx = others_pos[q, 0] - zero
        rpy = others_pos[q, 1] - zero
        rvx = vx - others_vel[q, 0]
        rvy = vy - others_vel[q, 1]
        dist_sq = rpx * rpx + rpy * rpy
        cr = radius + others_radius
        cr_sq = cr * cr
        if dist_sq > cr_sq:
            wx = rvx - inv_th * rpx
            wy = rvy - inv_th * rpy
            w_len_sq = wx * wx + wy * wy
            dot = wx * rpx + wy * rpy
            if dot < zero and dot * dot > cr_sq * w_len_sq:
                w_len = _sqrt(w_len_sq)
                inv = one / w_len
                ux = wx * inv
                uy = wy * inv
                dx = uy
                dy = -ux
                c = cr * inv_th - w_len
                ux = c * ux
                uy = c * uy
            else:
                leg = _sqrt(dist_sq - cr_sq)
                inv = one / dist_sq
                if rpx * wy - rpy * wx > zero:
                    dx = (rpx * leg - rpy * cr) * inv
                    dy = (rpx * cr + rpy * leg) * inv
                else:
                    dx = -((rpx * leg + rpy * cr) * inv)
                    dy = -((-rpx * cr + rpy * leg) * inv)
                s = rvx * dx + rvy * dy
                ux = s * dx - rvx
                uy = s * dy - rvy
        else:
            inv_ts = one / time_step
            wx = rvx - inv_ts * rpx
            wy = rvy - inv_ts * rpy
            w_len = _sqrt(wx * wx + wy * wy)
            inv = one / w_len
            ex = wx * inv
            ey = wy * inv
            dx = ey
            dy = -ex
            c = cr * inv_ts - w_len
            ux = c * ex
            uy = c * ey
        lp[k, 0] = vx + half * ux
        lp[k, 1] = vy + half * uy
        ld[k, 0] = dx
        ld[k, 1] = dy
    fail, rx, ry = _lp2(lp, ld, cnt, max_speed, pref_x, pref_y, False, zero, zero)
    if fail < cnt:
        rx, ry = _lp3(lp, ld, cnt, 0, fail, max_speed, rx, ry)
    return rx, ry, fail < cnt


@numba.njit(cache=True, error_model="numpy")
def orca_decide(px, py, heading, speed, gx, gy, nb_pos, nb_vel, cfg):
    """`ORCA.command`'s decision without zones: (u, target, ORCA's velocity x, y, status code, neighbours handed).

    As the law builds its RVO2 simulation: the own ship at the origin of its frame with radius R0 / 2,
    velocity V u(heading) and preferred velocity V towards the waypoint (zero inside the capture
    radius); the intruders within the neighbour distance (in double precision) at their relative
    positions, with their velocities (zero when not finite); RVO2's velocity, then the heading rate
    u = W(theta - phi) / dt towards its direction, within the turn-rate limit.
    """
    rc = cfg[O_RC]
    m = nb_pos.shape[0]
    rel = np.empty((m, 2), dtype=np.float32)
    vel = np.empty((m, 2), dtype=np.float32)
    cnt = 0
    for q in range(m):
        dx = nb_pos[q, 0] - px
        dy = nb_pos[q, 1] - py
        if math.hypot(dx, dy) < rc:
            rel[cnt, 0] = np.float32(dx)
            rel[cnt, 1] = np.float32(dy)
            ivx = nb_vel[q, 0]
            ivy = nb_vel[q, 1]
            if not (math.isfinite(ivx) and math.isfinite(ivy)):
                ivx = 0.0
                ivy = 0.0
            vel[cnt, 0] = np.float32(ivx)
            vel[cnt, 1] = np.float32(ivy)
            cnt += 1
    V = speed
    gdx = gx - px
    gdy = gy - py
    dg = math.hypot(gdx, gdy)
    if dg > cfg[O_CAPTURE]:
        prx = V * gdx / dg
        pry = V * gdy / dg
    else:
        prx = 0.0
        pry = 0.0
    r = np.float32(0.5 * cfg[O_R0])
    nx, ny, _ = orca_new_velocity(np.float32(V * math.cos(heading)), np.float32(V * math.sin(heading)), np.float32(prx),
                               np.float32(pry), np.float32(V), r, rel[:cnt], vel[:cnt], r, np.float32(rc),
                               int(cfg[O_MAXN]), np.float32(cfg[O_TAU]), np.float32(cfg[O_DT]))
    nvx = np.float64(nx)
    nvy = np.float64(ny)
    s = math.hypot(nvx, nvy)
    target = math.atan2(nvy, nvx) if s > 1e-6 else heading
    u = wrap_scalar(target - heading) / cfg[O_DT]
    rm = cfg[O_RMAX]
    if rm > 0.0:
        u = max(-rm, min(rm, u))
    status = ORCA_RESOLVING if math.hypot(nvx - prx, nvy - pry) > 1e-3 * max(V, 1.0) else ORCA_CLEAR
    return u, target, nvx, nvy, status, cnt


def orca_config(params) -> np.ndarray:
    """The parameter vector of `orca_decide` from an `ORCA`'s parameters."""
    c = np.zeros(O_SIZE)
    c[O_R0] = params["R0"]
    c[O_RC] = params["recognition_range_intruder"]
    c[O_TAU] = params["time_horizon"]
    c[O_TAU_OBST] = params["time_horizon_obstacles"]
    c[O_MAXN] = params["max_neighbors"]
    c[O_DT] = params["dt"]
    r = params["turn_rate_limit"]
    c[O_RMAX] = float(r) if r is not None else 0.0
    c[O_CAPTURE] = params["capture_radius"]
    return c
