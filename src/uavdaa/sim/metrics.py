"""The metrics of a run, accumulated step by step the same way by both engines.

`step_metrics` is called after every move (and at t = 0) by the readable loop and by the compiled
fleet stepper; it keeps running minima and the ownship's path in an accumulator vector ``A``, and
`metrics_dict` turns that vector into the metrics of ``uavdaa run --json``.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.polygon import signed_distance_kernel
from uavdaa.sim.spatial import grid_min_pair_below

# layout of the accumulator vector A (metrics and counters carried across steps)
(A_FLEET_OBS, A_FLEET_VEH, A_OWN_OBS, A_OWN_VEH, A_LOST, A_PATH, A_SWITCHES, A_LAST_SIDE, A_PREV_X,
 A_PREV_Y, A_HAS_PREV, A_CAND, A_REC, A_CAND_LAST, A_REC_LAST, A_DEC_LAST, A_EPISODES, A_LAST_RES) = range(18)
A_SIZE = 18
# the decision statuses that are a resolution (DGC's, in 2-D and 3-D, and the other laws' words for it);
# the ownship's resolution episodes are its runs of consecutive decisions with one of them
RESOLUTION_STATUSES = frozenset(("resolving", "escape", "inside", "vertical", "holding"))


def new_accumulator() -> np.ndarray:
    A = np.zeros(A_SIZE)
    A[[A_FLEET_OBS, A_FLEET_VEH, A_OWN_OBS, A_OWN_VEH]] = np.inf
    return A


@numba.njit(cache=True)
def step_metrics(pos, active, guided, poly_x, poly_y, poly_off, A, own_dobs, own_dveh, dense, pair_h):
    """Separations of the current state; updates the minima and the ownship's path in ``A``.

    ``guided`` flags the vehicles whose distance to the zones counts in the fleet minimum (a recorded
    track's does not). Fills the ownship's signed distance to each zone and distance to each vehicle
    (NaN where not defined) and returns the ownship's separation (inf when it is not flying).
    ``dense`` compares every pair; else a grid search finds the closest pair below ``pair_h``.
    """
    n = pos.shape[0]
    J = poly_off.shape[0] - 1
    own_sep = np.inf
    own_active = active[0]
    for j in range(J):
        own_dobs[j] = np.nan
    if J > 0:
        for i in range(n):
            if not active[i]:
                continue
            for j in range(J):
                sd = signed_distance_kernel(pos[i, 0], pos[i, 1], poly_x[poly_off[j]:poly_off[j + 1]],
                                            poly_y[poly_off[j]:poly_off[j + 1]])
                if guided[i]:
                    A[A_FLEET_OBS] = min(A[A_FLEET_OBS], sd)
                if i == 0:
                    own_dobs[j] = sd
                    A[A_OWN_OBS] = min(A[A_OWN_OBS], sd)
                    own_sep = min(own_sep, sd)
    if dense:
        for i in range(n):
            if not active[i]:
                continue
            for j in range(i + 1, n):
                if active[j]:
                    d = math.hypot(pos[i, 0] - pos[j, 0], pos[i, 1] - pos[j, 1])
                    A[A_FLEET_VEH] = min(A[A_FLEET_VEH], d)
    else:
        d = grid_min_pair_below(pos[:, 0].copy(), pos[:, 1].copy(), active, pair_h, A[A_FLEET_VEH])
        A[A_FLEET_VEH] = min(A[A_FLEET_VEH], d)
    for j in range(n):
        own_dveh[j] = np.nan
    if own_active:
        for j in range(1, n):
            if active[j]:
                d = math.hypot(pos[0, 0] - pos[j, 0], pos[0, 1] - pos[j, 1])
                own_dveh[j] = d
                A[A_OWN_VEH] = min(A[A_OWN_VEH], d)
                own_sep = min(own_sep, d)
        if A[A_HAS_PREV] > 0.0:
            A[A_PATH] += math.hypot(pos[0, 0] - A[A_PREV_X], pos[0, 1] - A[A_PREV_Y])
        A[A_PREV_X] = pos[0, 0]
        A[A_PREV_Y] = pos[0, 1]
        A[A_HAS_PREV] = 1.0
    return own_sep


def count_side(A, side) -> None:
    """Count a switch of the ownship's resolution side (+1 left, -1 right, 0 none) in ``A``."""
    if side != 0:
        if A[A_LAST_SIDE] != 0.0 and side != A[A_LAST_SIDE]:
            A[A_SWITCHES] += 1.0
        A[A_LAST_SIDE] = side


@numba.njit(cache=True)
def count_episode(A, resolving):
    """Book one ownship decision in ``A``: a resolving one after a non-resolving one (or the first)
    starts a new resolution episode."""
    if resolving and A[A_LAST_RES] == 0.0:
        A[A_EPISODES] += 1.0
    A[A_LAST_RES] = 1.0 if resolving else 0.0


def _fin(x):
    x = float(x)
    return x if math.isfinite(x) else None


def metrics_dict(scenario, *, method, seed, engine, A, arrived_at, steps, dt, decisions, compute_time, guided,
                 initial_separation_lost) -> dict:
    """The metrics of ``uavdaa run --json`` from the accumulator ``A`` and the run's counters.

    ``guided`` lists the vehicles that must arrive for ``fleet_arrived``; ``compute_time`` is per vehicle (s).
    """
    p = scenario.parameters
    arrived = bool(np.isfinite(arrived_at[0]))
    flight = float(arrived_at[0]) if arrived else float(steps * dt)
    v0 = scenario.vehicles[0]
    straight = float(np.hypot(*(v0.goal - v0.start)))
    d_obs = float(A[A_OWN_OBS])
    d_veh = float(A[A_OWN_VEH])
    path = float(A[A_PATH])
    return {
        "scenario": scenario.name,
        "method": method,
        "seed": int(seed) if seed is not None else 0,
        "engine": engine,
        "min_separation_m": _fin(min(d_obs, d_veh)),
        "min_separation_obstacles_m": _fin(d_obs),
        "min_separation_vehicles_m": _fin(d_veh),
        "fleet_min_separation_m": _fin(min(A[A_FLEET_OBS], A[A_FLEET_VEH])),
        "fleet_min_separation_obstacles_m": _fin(A[A_FLEET_OBS]),
        "fleet_min_separation_vehicles_m": _fin(A[A_FLEET_VEH]),
        "flight_time_s": flight,
        "arrived": arrived,
        "fleet_arrived": bool(all(np.isfinite(arrived_at[i]) for i in guided)),
        "path_length_m": path,
        "detour_ratio": path / straight if straight > 0 else None,
        "time_separation_lost_s": float(A[A_LOST]),
        "loss_of_separation": bool(min(d_obs, d_veh) < p.R0),
        "nmac": bool(d_veh < p.nmac_radius),
        "initial_separation_lost": bool(initial_separation_lost),
        "side_switches": int(A[A_SWITCHES]),
        "resolution_episodes": int(A[A_EPISODES]),
        "compute_time_s": float(compute_time[0]),
        "fleet_compute_time_s": float(np.sum(compute_time)),
        "decisions": int(decisions[0]),
        "fleet_decisions": int(np.sum(decisions)),
        "steps": int(steps),
        "vehicles": int(len(scenario.vehicles)),
        "R0_m": float(p.R0),
    }
