"""The compiled core of BlueSky's MVP (`uavdaa.guidance.mvp`), shared by both engines.

`MVP.command` (the step loop) and the fleet stepper's `_decide_all` call the same `mvp_decide`,
so the two engines fly MVP alike to the bit. The law's memory (the pairs still in resolution,
BlueSky's ``resopairs``) goes in and out as flags over the objects of the call: the intruders of
the row, in order, then the zones (``was`` in, ``keep`` out); the step loop maps them to names,
the fleet stepper to a per-vehicle flag row over vehicle and zone indices.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_scalar
from uavdaa.geometry.polygon import distance_kernel, inside_kernel

HEAD_ON_MISS = 10.0  # m, BlueSky's lower bound on |d_cpa|

# layout of the parameter vector of `mvp_decide`
(M_K, M_R0, M_LOOKAHEAD, M_MARGIN, M_RMAX, M_POLYGONS) = range(6)
M_SIZE = 6
# modes
MODE_NAVIGATING, MODE_RESOLVING, MODE_HOLDING, MODE_ESCAPE = 0, 1, 2, 3
MODES = ("navigating", "resolving", "holding", "escape")


@numba.njit(cache=True)
def conflict_kernel(dx, dy, vx, vy, R0, lookahead):
    """BlueSky's state-based conflict test for one pair: (conflict, t_cpa, d_cpa); see `mvp.detect_conflict`."""
    v2 = max(vx * vx + vy * vy, 1e-6)
    tcpa = -(vx * dx + vy * dy) / v2
    dcpa2 = abs(dx * dx + dy * dy - tcpa * tcpa * v2)
    dcpa = math.sqrt(dcpa2)
    if dcpa2 >= R0 * R0:
        return False, tcpa, dcpa
    dt_in = math.sqrt(max(0.0, R0 * R0 - dcpa2)) / math.sqrt(v2)
    t_in = tcpa - dt_in
    t_out = tcpa + dt_in
    return t_in < lookahead and t_out > 0.0, tcpa, dcpa


@numba.njit(cache=True)
def velocity_change_kernel(dx, dy, vx, vy, t_cpa, R0, resolution_margin):
    """MVP's resolution vector dv_mvp (m/s) of one conflict; see `mvp.mvp_velocity_change`."""
    dist = math.hypot(dx, dy)
    cx = dx + vx * t_cpa
    cy = dy + vy * t_cpa
    dabs = math.hypot(cx, cy)
    rpz = R0 * resolution_margin
    iH = rpz - dabs
    if dabs <= HEAD_ON_MISS:
        dabs = HEAD_ON_MISS
        cx = dy / dist * dabs
        cy = -dx / dist * dabs
    tc = max(abs(t_cpa), 1e-9)
    if rpz < dist and dabs < dist:
        erratum = math.cos(math.asin(rpz / dist) - math.asin(dabs / dist))
        k = (rpz / erratum - dabs) / (tc * dabs)
    else:
        k = iH / (tc * dabs)
    return k * cx, k * cy


@numba.njit(cache=True)
def _keep_pair(heading, dx, dy, ivx, ivy, rvx, rvy, R0, f):
    """BlueSky's resumenav for one pair in resolution: still before CPA, in loss of separation or bouncing."""
    dist = math.hypot(dx, dy)
    if ivx != 0.0 or ivy != 0.0:
        trk = abs(math.degrees(heading - math.atan2(ivy, ivx)))
    else:
        trk = 180.0
    m = trk % 360.0
    trk = min(m, 360.0 - m)
    bouncing = trk < 30.0 and dist < R0 * f
    past = dx * rvx + dy * rvy > 0.0
    return (not past) or dist < R0 or bouncing


@numba.njit(cache=True)
def mvp_decide(px, py, heading, speed, gx, gy, nb_pos, nb_vel, poly_x, poly_y, poly_off, cfg, was, conflict, keep):
    """One MVP decision (heading-only, non-cooperative; `uavdaa.guidance.mvp`).

    Parameters
    ----------
    px, py, heading, speed, gx, gy : float
        Own position (m), heading (rad), speed (m/s) and waypoint (m).
    nb_pos, nb_vel : (m, 2) arrays
        Perceived intruder positions and velocities.
    poly_x, poly_y, poly_off : arrays
        The zones (vertices, CSR offsets); used when ``cfg[M_POLYGONS]`` is 1 (their nearest points
        are static intruders), ignored when 0.
    cfg : (M_SIZE,) array
        K, R0, look-ahead, resolution margin, turn-rate limit (0: none), polygons flag.
    was : (m + J,) bool array
        The pairs in resolution after the last decision: the intruders, then the J zones.
    conflict, keep : (m + J,) bool arrays, written
        The conflicts of this decision; the pairs in resolution after it (the next ``was``).

    Returns
    -------
    (u, mode, target) : heading rate (rad/s, clamped), a MODE_* code, target heading (rad).
    """
    K = cfg[M_K]
    R0 = cfg[M_R0]
    look = cfg[M_LOOKAHEAD]
    f = cfg[M_MARGIN]
    m = nb_pos.shape[0]
    J = poly_off.shape[0] - 1 if cfg[M_POLYGONS] != 0.0 else 0
    vox = speed * math.cos(heading)
    voy = speed * math.sin(heading)
    dvx = 0.0
    dvy = 0.0
    n_conf = 0
    n_keep = 0
    escape = 0.0
    has_escape = False
    for q in range(m + J):
        if q < m:
            dx = nb_pos[q, 0] - px
            dy = nb_pos[q, 1] - py
            ivx = nb_vel[q, 0]
            ivy = nb_vel[q, 1]
        else:
            j = q - m
            lo = poly_off[j]
            hi = poly_off[j + 1]
            _, qx, qy = distance_kernel(px, py, poly_x[lo:hi], poly_y[lo:hi])
            dx = qx - px
            dy = qy - py
            ivx = 0.0
            ivy = 0.0
            if not has_escape and inside_kernel(px, py, poly_x[lo:hi], poly_y[lo:hi]):
                escape = math.atan2(qy - py, qx - px)
                has_escape = True
        rvx = ivx - vox
        rvy = ivy - voy
        c, tcpa, _ = conflict_kernel(dx, dy, rvx, rvy, R0, look)
        conflict[q] = c
        if c:
            n_conf += 1
            ax, ay = velocity_change_kernel(dx, dy, rvx, rvy, tcpa, R0, f)
            dvx -= ax
            dvy -= ay
        k = False
        if c or was[q]:
            k = _keep_pair(heading, dx, dy, ivx, ivy, rvx, rvy, R0, f)
        keep[q] = k
        if k:
            n_keep += 1
    if has_escape:
        target = escape
        mode = MODE_ESCAPE
    elif n_conf > 0:
        target = math.atan2(voy + dvy, vox + dvx)
        mode = MODE_RESOLVING
    elif n_keep > 0:
        target = heading
        mode = MODE_HOLDING
    else:
        target = math.atan2(gy - py, gx - px)
        mode = MODE_NAVIGATING
    u = K * wrap_scalar(target - heading)
    r = cfg[M_RMAX]
    if r > 0.0:
        u = max(-r, min(r, u))
    return u, mode, target


def mvp_config(params) -> np.ndarray:
    """The parameter vector of `mvp_decide` from an `MVP`'s parameters."""
    c = np.zeros(M_SIZE)
    c[M_K] = params["K"]
    c[M_R0] = params["R0"]
    c[M_LOOKAHEAD] = params["lookahead"]
    c[M_MARGIN] = params["resolution_margin"]
    r = params["turn_rate_limit"]
    c[M_RMAX] = float(r) if r is not None else 0.0
    c[M_POLYGONS] = 1.0 if params["polygons"] == "nearest-point" else 0.0
    return c
