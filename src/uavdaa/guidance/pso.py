"""Particle swarm optimisation (PSO) path planning, the paper's second benchmark: eq. (24).

The paper's PSO "is computed with the future trajectory of the intruder UAV" and plans the path
once, before flight, minimising (eq. 24)::

    J = t_f + lambda f + lambda sum_i g_i,
    f   = -min(1 - R_way(t_f) / 10, 0),
    g_i = integral_0^t_f max(1 - R_i(t) / R0, 0) dt,

with 30 particles, 20 iterations and lambda = 100 (Table 1). As ``docs/algorithm.md`` reads it
("The baselines' reading"), g_i counts the intruders (R_i their true distance, known in advance) and the obstacles
(R_i the signed distance to the polygon, negative inside).

Decision variables (the project's choice; the paper does not say): M = ``n_knots`` bearing offsets
delta_k (rad) from the waypoint bearing, at the progress values s_k = k / M (k = 0 .. M-1), where the
progress is s = 1 - R_way / R_way(0), with delta = 0 at s = 1 and delta(s) linear in between. The
candidate path is the closed-loop flight u = K W(theta_way + delta(s) - phi) (limited to r_max if
set), rolled out with the exact arc kinematics (`uavdaa.kinematics.arc_step`) at the scenario's
dt until the capture radius. Each |delta_k| <= ``max_offset`` (60 deg): the range to the waypoint
then keeps falling, so every candidate arrives and t_f is its arrival time (f stays in J, and acts
only when a path is cut by the time limit). delta = 0 everywhere is the straight flight.

The flight follows the plan: the command is the same law with the optimised offsets evaluated at
the current state, so it reproduces the planned path exactly (the own state is known exactly).

Timing: `PSO.reset` (called by the engine before flight) only gathers what the planner is allowed to
know: the obstacles and, by simulating the scenario without this vehicle, the others' future true
positions. The optimisation itself runs on the first `PSO.command`, which the engine times, so
the run's ``compute_time_s`` includes it.

The swarm update is the canonical global-best PSO with inertia weight (Shi & Eberhart 1998) and
Clerc & Kennedy's (2002) constriction values w = 0.7298, c1 = c2 = 1.49618, velocity clamping at 20 %
of the box (pymoo's default), absorbing bounds; it is one pure function, `pso_equation`, as in
pymoo. The random numbers come from the `numpy.random.Generator` that the simulator hands to
`PSO.reset` (the vehicle's own stream, spawned from the run's seed and the vehicle's index). See ``docs/baselines.md``.
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_angle, wrap_scalar
from uavdaa.geometry.polygon import signed_distance_kernel
from uavdaa.guidance.base import (
    Command,
    DecisionRecord,
    EMPTY_POLYGONS,
    LawBase,
    OwnState,
    Perception,
    PolygonSet,
    law_config,
    require_positive,
)
from uavdaa.kinematics import arc_step, arc_step_kernel




# ------------------------------------------------------------------------------------ the swarm
def pso_equation(X, P_X, S_X, V, V_max, *, w, c1, c2, r1, r2, xl, xu):
    """One velocity and position update of the whole swarm (global-best PSO).

    Parameters
    ----------
    X : (n, m) ndarray
        Particle positions.
    P_X : (n, m) ndarray
        Each particle's best position so far.
    S_X : (m,) or (n, m) ndarray
        The social (swarm) best.
    V : (n, m) ndarray
        Velocities.
    V_max : (m,) ndarray
        Velocity clamp per variable.
    w, c1, c2 : float
        Inertia, cognitive and social weights.
    r1, r2 : (n, m) ndarray
        Uniform [0, 1) draws.
    xl, xu : (m,) ndarray
        Bounds; a particle leaving them is put back on the bound with that velocity component zeroed.

    Returns
    -------
    X, V : (n, m) ndarray
        New positions and velocities (new arrays; the inputs are not modified).

    Notes
    -----
    v <- w v + c1 r1 (p - x) + c2 r2 (s - x), clamped to [-V_max, V_max]; x <- x + v
    (Shi & Eberhart 1998; pymoo's ``pso_equation``).

    Examples
    --------
    A swarm sitting on its bests with no velocity stays put:

    >>> X = np.zeros((3, 2)); z = np.zeros_like(X); one = np.ones(2)
    >>> Xn, Vn = pso_equation(X, X, X[0], z, one, w=0.7, c1=1.5, c2=1.5, r1=z + 0.5, r2=z + 0.5, xl=-one, xu=one)
    >>> bool(np.all(Xn == 0) and np.all(Vn == 0))
    True
    """
    V_new = w * V + c1 * r1 * (P_X - X) + c2 * r2 * (S_X - X)
    V_new = np.clip(V_new, -V_max, V_max)
    X_new = X + V_new
    out = (X_new < xl) | (X_new > xu)
    X_new = np.clip(X_new, xl, xu)
    V_new = np.where(out, 0.0, V_new)
    return X_new, V_new


# --------------------------------------------------------------------------- the candidate paths
def offset_knots(x):
    """Append the terminal knot delta(1) = 0: (n, M) -> (n, M + 1)."""
    x = np.atleast_2d(np.asarray(x, dtype=float))
    return np.concatenate([x, np.zeros((x.shape[0], 1))], axis=1)


def bearing_offset(knots, s):
    """delta(s), piecewise linear through ``knots`` (M + 1 values at s = 0, 1/M, ..., 1).

    ``knots`` is (..., M + 1) and ``s`` broadcasts against its leading shape; s is clipped to [0, 1].
    """
    knots = np.asarray(knots, dtype=float)
    M = knots.shape[-1] - 1
    q = np.clip(np.asarray(s, dtype=float), 0.0, 1.0) * M
    i = np.minimum(np.floor(q).astype(np.int64), M - 1)
    fr = q - i
    lo = np.take_along_axis(knots, np.asarray(i)[..., None], axis=-1)[..., 0] if knots.ndim > 1 else knots[i]
    hi = np.take_along_axis(knots, np.asarray(i + 1)[..., None], axis=-1)[..., 0] if knots.ndim > 1 else knots[i + 1]
    return lo * (1.0 - fr) + hi * fr


def steering(x, y, heading, goal, R_start, knots, *, K, turn_rate_limit=None):
    """Heading rate of the offset-pursuit law: u = K W(theta_way + delta(s) - phi), limited."""
    dx = goal[0] - x
    dy = goal[1] - y
    s = 1.0 - np.hypot(dx, dy) / R_start
    u = K * wrap_angle(np.arctan2(dy, dx) + bearing_offset(knots, s) - heading)
    if turn_rate_limit is not None:
        u = np.clip(u, -turn_rate_limit, turn_rate_limit)
    return u


def rollout_swarm(start, heading, speed, goal, knots, *, K, dt, capture_radius, n_max, turn_rate_limit=None):
    """Fly every candidate at once with `arc_step` (the reference; `_rollout_kernel` is the fast path).

    Parameters
    ----------
    start, goal : (2,) array_like
        Own position and waypoint (m).
    heading, speed : float
        Initial heading (rad) and speed (m/s).
    knots : (n, M + 1) ndarray
        Bearing offsets of each candidate, terminal knot included.
    K, dt, capture_radius, n_max, turn_rate_limit
        Gain (1/s), step (s), capture radius (m), step budget, rate limit (rad/s) or None.

    Returns
    -------
    xs, ys : (n, n_max + 1) ndarray
        Positions at t = k dt; NaN after capture.
    n_done : (n,) ndarray of int
        Step at which each candidate is captured (n_max if never).
    """
    knots = np.asarray(knots, dtype=float)
    n = knots.shape[0]
    g = np.asarray(goal, dtype=float)
    x = np.full(n, float(start[0]))
    y = np.full(n, float(start[1]))
    phi = np.full(n, float(heading))
    R_start = max(math.hypot(g[0] - start[0], g[1] - start[1]), 1e-9)
    xs = np.full((n, n_max + 1), np.nan)
    ys = np.full((n, n_max + 1), np.nan)
    xs[:, 0], ys[:, 0] = x, y
    n_done = np.full(n, n_max, dtype=np.int64)
    active = np.ones(n, dtype=bool)
    for k in range(n_max):
        if not np.any(active):
            break
        u = steering(x, y, phi, g, R_start, knots, K=K, turn_rate_limit=turn_rate_limit)
        x, y, phi = arc_step(x, y, phi, speed, u, dt)
        xs[active, k + 1] = x[active]
        ys[active, k + 1] = y[active]
        hit = active & (np.hypot(g[0] - x, g[1] - y) <= capture_radius)
        n_done[hit] = k + 1
        active &= ~hit
    return xs, ys, n_done


@numba.njit(cache=True)
def pso_follow_rate(x, y, phi, gx, gy, R_start, knots, K, rmax):
    """`steering` compiled for one vehicle: u = K W(theta_way + delta(s) - phi), limited to rmax if > 0.

    The one implementation of the flown plan: the rollouts that the swarm scores, the law's
    command in the step loop and the fleet stepper all call it, so a plan is flown exactly as scored.
    ``knots`` is the (M + 1,) offsets (rad), terminal zero included.
    """
    dx = gx - x
    dy = gy - y
    return _follow_rate(dx, dy, math.hypot(dx, dy), phi, R_start, knots, K, rmax)


@numba.njit(cache=True)
def _follow_rate(dx, dy, R_way, phi, R_start, knots, K, rmax):
    """`pso_follow_rate` from the offset to the goal (dx, dy) and its length R_way (m)."""
    M = knots.shape[0] - 1
    s = 1.0 - R_way / R_start
    if s < 0.0:
        s = 0.0
    elif s > 1.0:
        s = 1.0
    q = s * M
    i = int(math.floor(q))
    if i > M - 1:
        i = M - 1
    fr = q - i
    delta = knots[i] * (1.0 - fr) + knots[i + 1] * fr
    u = K * wrap_scalar(math.atan2(dy, dx) + delta - phi)
    if rmax > 0.0:
        if u > rmax:
            u = rmax
        elif u < -rmax:
            u = -rmax
    return u


@numba.njit(cache=True)
def _rollout_kernel(x0, y0, phi0, V, gx, gy, R_start, knots, K, rmax, dt, capture, n_max, xs, ys, n_done):
    """`rollout_swarm` compiled, particle by particle: the flown law (`pso_follow_rate`) and the engines' arc
    step (`arc_step_kernel`, heading wrapped), so a candidate is the path the vehicle would fly."""
    P = knots.shape[0]
    for p in range(P):
        x = x0
        y = y0
        phi = phi0
        xs[p, 0] = x
        ys[p, 0] = y
        n = n_max
        kp = knots[p]
        for k in range(n_max):
            u = pso_follow_rate(x, y, phi, gx, gy, R_start, kp, K, rmax)
            x, y, phi = arc_step_kernel(x, y, phi, V, u, dt)
            xs[p, k + 1] = x
            ys[p, k + 1] = y
            if math.hypot(gx - x, gy - y) <= capture:
                n = k + 1
                break
        n_done[p] = n
        for k in range(n + 1, n_max + 1):
            xs[p, k] = np.nan
            ys[p, k] = np.nan


def rollout_swarm_fast(start, heading, speed, goal, knots, *, K, dt, capture_radius, n_max, turn_rate_limit=None):
    """`rollout_swarm` through the compiled kernel, trimmed to the longest candidate."""
    knots = np.ascontiguousarray(knots, dtype=float)
    n = knots.shape[0]
    xs = np.empty((n, n_max + 1))
    ys = np.empty((n, n_max + 1))
    n_done = np.empty(n, dtype=np.int64)
    R_start = max(math.hypot(goal[0] - start[0], goal[1] - start[1]), 1e-9)
    _rollout_kernel(float(start[0]), float(start[1]), float(heading), float(speed), float(goal[0]), float(goal[1]),
                    R_start, knots, float(K), float(turn_rate_limit or 0.0), float(dt), float(capture_radius),
                    int(n_max), xs, ys, n_done)
    T = int(n_done.max()) + 1
    return xs[:, :T], ys[:, :T], n_done


# ------------------------------------------------------------------------------------ the cost
@numba.njit(cache=True)
def _polygon_penalty(xs, ys, n_done, poly_x, poly_y, poly_off, R0, dt):
    """(P, J) integrals of max(1 - d_j / R0, 0) dt over k = 1 .. n_done, d_j signed distances."""
    P = xs.shape[0]
    J = poly_off.shape[0] - 1
    out = np.zeros((P, J))
    box = _bounding_boxes(poly_x, poly_y, poly_off)
    for p in range(P):
        op = out[p]
        for k in range(1, n_done[p] + 1):
            _add_polygon_penalty(op, xs[p, k], ys[p, k], poly_x, poly_y, poly_off, box, R0, dt)
    return out


@numba.njit(cache=True)
def _bounding_boxes(poly_x, poly_y, poly_off):
    """(J, 4) x min, x max, y min, y max of each polygon's vertices."""
    J = poly_off.shape[0] - 1
    box = np.empty((J, 4))
    for j in range(J):
        lo = poly_off[j]
        hi = poly_off[j + 1]
        box[j, 0] = poly_x[lo:hi].min()
        box[j, 1] = poly_x[lo:hi].max()
        box[j, 2] = poly_y[lo:hi].min()
        box[j, 3] = poly_y[lo:hi].max()
    return box


@numba.njit(cache=True)
def _add_polygon_penalty(out, x, y, poly_x, poly_y, poly_off, box, R0, dt):
    """out[j] += max(1 - d_j / R0, 0) dt at one sample; a point more than R0 outside a polygon's
    bounding box is more than R0 from the polygon and adds nothing, so its edges are skipped."""
    for j in range(box.shape[0]):
        if x < box[j, 0] - R0 or x > box[j, 1] + R0 or y < box[j, 2] - R0 or y > box[j, 3] + R0:
            continue
        lo = poly_off[j]
        hi = poly_off[j + 1]
        d = signed_distance_kernel(x, y, poly_x[lo:hi], poly_y[lo:hi])
        if d < R0:
            out[j] += (1.0 - d / R0) * dt


@numba.njit(cache=True)
def _evaluate_kernel(x0, y0, phi0, V, gx, gy, R_start, knots, K, rmax, dt, capture, n_max, F, R0, poly_x, poly_y,
                     poly_off, n_done, R_f, g_in, g_obs):
    """Eq. (24)'s parts for every candidate in one pass, without storing the paths: `rollout_swarm_fast`
    then `eq24_cost`, sample by sample (the same arithmetic; ``g_in`` is left undivided by dt,
    as eq24_cost sums before multiplying). ``F`` (T, N, 2) is the traffic at t = k dt, T > n_max."""
    P = knots.shape[0]
    N = F.shape[1]
    box = _bounding_boxes(poly_x, poly_y, poly_off)
    for p in range(P):
        gp = g_obs[p]
        x = x0
        y = y0
        phi = phi0
        kp = knots[p]
        n = n_max
        R_way = math.hypot(gx - x, gy - y)  # carried from one step to the next
        for k in range(n_max):
            u = _follow_rate(gx - x, gy - y, R_way, phi, R_start, kp, K, rmax)
            x, y, phi = arc_step_kernel(x, y, phi, V, u, dt)
            for j in range(N):
                # an absent intruder (NaN) adds nothing: NaN > 0 is false
                pen = 1.0 - math.hypot(x - F[k + 1, j, 0], y - F[k + 1, j, 1]) / R0
                if pen > 0.0:
                    g_in[p, j] += pen
            _add_polygon_penalty(gp, x, y, poly_x, poly_y, poly_off, box, R0, dt)
            R_way = math.hypot(gx - x, gy - y)
            if R_way <= capture:
                n = k + 1
                break
        n_done[p] = n
        R_f[p] = R_way


def evaluate_swarm(start, heading, speed, goal, knots, *, K, dt, capture_radius, n_max, R0, lam, traffic=None,
                   polygons=EMPTY_POLYGONS, turn_rate_limit=None):
    """Eq. (24) for every candidate, compiled in one pass: what ``eq24_cost(*rollout_swarm_fast(...))`` gives.

    ``traffic`` is the intruders' true positions at t = k dt, (n_max + 1, N, 2) (NaN when absent).
    Returns ``J`` (n,) and ``parts`` as `eq24_cost`.
    """
    knots = np.ascontiguousarray(knots, dtype=float)
    n = knots.shape[0]
    F = np.zeros((n_max + 1, 0, 2)) if traffic is None else np.ascontiguousarray(_pad_time(traffic, n_max + 1))
    N = F.shape[1]
    J_poly = len(polygons)
    n_done = np.empty(n, dtype=np.int64)
    R_f = np.empty(n)
    g_in = np.zeros((n, N))
    g_obs = np.zeros((n, J_poly))
    R_start = max(math.hypot(goal[0] - start[0], goal[1] - start[1]), 1e-9)
    px = polygons.x if J_poly else np.empty(0)
    py = polygons.y if J_poly else np.empty(0)
    po = polygons.offsets if J_poly else np.zeros(1, dtype=np.int64)
    _evaluate_kernel(float(start[0]), float(start[1]), float(heading), float(speed), float(goal[0]), float(goal[1]),
                     R_start, knots, float(K), float(turn_rate_limit or 0.0), float(dt), float(capture_radius),
                     int(n_max), F, float(R0), px, py, po, n_done, R_f, g_in, g_obs)
    return _combine(n_done * dt, R_f, g_in * dt, g_obs, lam)


def _combine(t_f, R_f, g_in, g_obs, lam):
    f = -np.minimum(1.0 - R_f / 10.0, 0.0)
    J = t_f + lam * f + lam * (g_in.sum(axis=1) + g_obs.sum(axis=1))
    return J, {"t_f": t_f, "f": f, "g_intruders": g_in, "g_obstacles": g_obs}


def eq24_cost(xs, ys, n_done, goal, *, dt, R0, lam, traffic=None, polygons=EMPTY_POLYGONS):
    """Eq. (24) for every candidate path at once.

    Parameters
    ----------
    xs, ys : (n, T) ndarray
        Positions at t = k dt (k = 0 .. T-1), NaN after the end of the path.
    n_done : (n,) ndarray of int
        Last step of each path: t_f = n_done dt.
    goal : (2,) array_like
        Waypoint (m).
    dt, R0, lam : float
        Step (s), minimum separation (m), penalty weight lambda.
    traffic : (T', N, 2) ndarray, optional
        The intruders' true positions at the same times (NaN when absent); T' >= T or padded.
    polygons : PolygonSet

    Returns
    -------
    J : (n,) ndarray
        Cost (s).
    parts : dict
        ``t_f`` (n,), ``f`` (n,), ``g_intruders`` (n, N), ``g_obstacles`` (n, J).

    Notes
    -----
    f = -min(1 - R_way(t_f)/10, 0); g = sum_k max(1 - R(t_k)/R0, 0) dt over k = 1 .. n_done (the
    samples at which the simulator checks separation).
    """
    n, T = xs.shape
    g = np.asarray(goal, dtype=float)
    rows = np.arange(n)
    t_f = n_done * dt
    R_f = np.hypot(g[0] - xs[rows, n_done], g[1] - ys[rows, n_done])
    k = np.arange(T)
    valid = (k[None, :] >= 1) & (k[None, :] <= n_done[:, None])
    if traffic is not None and traffic.shape[1]:
        F = _pad_time(traffic, T)
        d = np.hypot(xs[:, :, None] - F[None, :, :, 0], ys[:, :, None] - F[None, :, :, 1])
        pen = np.maximum(1.0 - d / R0, 0.0)
        pen = np.where(np.isnan(pen) | ~valid[:, :, None], 0.0, pen)
        g_in = pen.sum(axis=1) * dt
    else:
        g_in = np.zeros((n, 0))
    if len(polygons):
        g_obs = _polygon_penalty(xs, ys, n_done.astype(np.int64), polygons.x, polygons.y, polygons.offsets,
                                 float(R0), float(dt))
    else:
        g_obs = np.zeros((n, 0))
    return _combine(t_f, R_f, g_in, g_obs, lam)


def _pad_time(traffic, T):
    if traffic.shape[0] >= T:
        return traffic[:T]
    pad = np.full((T - traffic.shape[0],) + traffic.shape[1:], np.nan)
    return np.concatenate([traffic, pad], axis=0)


# ------------------------------------------------------------------- what the planner may know
@dataclass(frozen=True)
class TrafficForecast:
    """The other vehicles' true positions on a time grid (from a simulation without the planner).

    ``positions`` is (T, N, 2) at ``t0 + k dt``; NaN once a vehicle has left the airspace.
    Calling the forecast with times (s) interpolates linearly: shape ``times.shape + (N, 2)``.
    """

    t0: float
    dt: float
    positions: np.ndarray
    ids: tuple = ()

    def __call__(self, times):
        t = np.asarray(times, dtype=float)
        T = self.positions.shape[0]
        q = (t - self.t0) / self.dt
        i = np.clip(np.floor(q).astype(np.int64), 0, max(T - 2, 0))
        w = (q - i)[..., None, None]
        a = self.positions[i]
        b = self.positions[np.minimum(i + 1, T - 1)]
        out = a * (1.0 - w) + b * w
        outside = (q < -1e-9) | (q > T - 1 + 1e-9)
        return np.where(outside[..., None, None], np.nan, out)


@dataclass(frozen=True)
class PSOContext:
    """What `PSO.reset` hands to the first command: the obstacles, the traffic forecast and the
    generator of the swarm's random numbers."""

    polygons: PolygonSet
    traffic: TrafficForecast | None
    rng: np.random.Generator


@dataclass(frozen=True)
class PSOPlan:
    """The optimised plan: bearing offsets (rad, terminal zero included) and the reference range."""

    knots: np.ndarray
    R_start: float
    cost: float


class PSORecord(DecisionRecord):
    """The planning decision: the cost and its parts for the best path, and the effort."""

    __slots__ = ("cost", "t_f", "f", "g_intruders", "g_obstacles", "offsets", "evaluations", "planning_time_s",
                 "history")

    def __init__(self, time, heading_rate, cost, t_f, f, g_intruders, g_obstacles, offsets, evaluations,
                 planning_time_s, history):
        DecisionRecord.__init__(self, time, heading_rate, "planned")
        self.cost = cost
        self.t_f = t_f
        self.f = f
        self.g_intruders = g_intruders
        self.g_obstacles = g_obstacles
        self.offsets = offsets
        self.evaluations = evaluations
        self.planning_time_s = planning_time_s
        self.history = history

    def extra(self):
        return {"cost": self.cost,
                "t_f": self.t_f, "f": self.f, "g_intruders": list(self.g_intruders),
                "g_obstacles": list(self.g_obstacles), "offsets": list(self.offsets),
                "evaluations": self.evaluations, "planning_time_s": self.planning_time_s,
                "best_cost_per_iteration": list(self.history)}

    def __repr__(self):
        return (f"PSORecord(cost={self.cost:.2f}, t_f={self.t_f:.1f}, evaluations={self.evaluations}, "
                f"planning_time_s={self.planning_time_s:.3f})")


_WARM = [False]


def _warm_up():
    """Compile (or load from the cache) the kernels once per process, outside any timing."""
    if _WARM[0]:
        return
    xs = np.empty((1, 3))
    ys = np.empty((1, 3))
    nd = np.empty(1, dtype=np.int64)
    _rollout_kernel(0.0, 0.0, 0.0, 10.0, 100.0, 0.0, 100.0, np.zeros((1, 2)), 1.0, 0.0, 0.1, 5.0, 2, xs, ys, nd)
    sq = PolygonSet([[(50, -10), (60, -10), (60, 10), (50, 10)]])
    _polygon_penalty(xs, ys, nd, sq.x, sq.y, sq.offsets, 50.0, 0.1)
    _WARM[0] = True


@law_config
class PSO(LawBase):
    """Eq. (24) path planning by particle swarm, flown as planned.

    Parameters (keyword-only)
    -------------------------
    n_particles, n_iterations : int
        Swarm size and iterations (Table 1: 30, 20).
    lam : float
        lambda of eq. (24), 100.
    R0 : float
        Minimum separation (m) in g_i, 50.
    n_knots : int
        M, the number of bearing offsets (decision variables), 8.
    max_offset : float
        Bound on |delta_k| (rad), pi/3.
    K : float
        Gain (1/s) of the offset-pursuit law, 1.
    dt, capture_radius, time_limit : float
        The rollout's step (s), capture radius (m) and time budget (s), from the scenario.
    turn_rate_limit : float or None
        r_max (rad/s) in the rollout and the flight.
    inertia, c1, c2 : float
        PSO weights (Clerc & Kennedy constriction values).
    max_velocity_rate : float
        Velocity clamp as a fraction of the box width, 0.2.
    """

    name = "pso"
    n_particles: int = 30
    n_iterations: int = 20
    lam: float = 100.0
    R0: float = 50.0
    n_knots: int = 8
    max_offset: float = math.pi / 3
    K: float = 1.0
    dt: float = 0.1
    capture_radius: float = 5.0
    time_limit: float = 400.0
    turn_rate_limit: float | None = None
    inertia: float = 0.7298
    c1: float = 1.49618
    c2: float = 1.49618
    max_velocity_rate: float = 0.2

    def validate(self):
        super().validate()
        p = self.params
        for key in ("n_particles", "n_iterations", "n_knots"):
            if not (isinstance(p[key], int) and not isinstance(p[key], bool) and p[key] >= 1):
                raise ValueError(f"{key}: must be a positive integer, got {p[key]!r}")
        require_positive(p, ("lam", "R0", "K", "dt", "capture_radius", "time_limit", "max_velocity_rate"))
        if not (0 < p["max_offset"] < math.pi / 2):
            raise ValueError(f"max_offset: must lie in (0, pi/2) so that every path closes on the waypoint, "
                             f"got {p['max_offset']!r}")

    def prepare(self):
        _warm_up()

    # ------------------------------------------------------------------ before flight (untimed)
    def reset(self, own: OwnState, world: Perception, *, rng=None, forecast=None) -> PSOContext:
        """Gather the planner's knowledge: the obstacles it sees and the traffic it is told about.

        ``forecast`` is a callable with no argument returning the other vehicles' future true
        positions (a `TrafficForecast`); the simulator provides it (`uavdaa.sim.forecast`), so the
        law itself never runs a simulation. ``rng`` drives the swarm.
        """
        traffic = forecast() if forecast is not None else None
        return PSOContext(polygons=world.polygons, traffic=traffic,
                          rng=rng if rng is not None else np.random.default_rng(0))

    # ------------------------------------------------------------------------------ the planner
    def optimise(self, own: OwnState, context: PSOContext):
        """Run the swarm from the own state; return the `PSOPlan` and its `PSORecord`."""
        p = self.params
        t_start = _time.perf_counter()
        rng = context.rng
        M, n = p["n_knots"], p["n_particles"]
        xl = np.full(M, -p["max_offset"])
        xu = np.full(M, p["max_offset"])
        V_max = p["max_velocity_rate"] * (xu - xl)
        n_max = max(1, int(math.ceil((p["time_limit"] - own.time) / p["dt"] - 1e-9)))
        start = np.asarray(own.position, dtype=float)
        goal = np.asarray(own.goal, dtype=float)
        traffic = None
        if context.traffic is not None and context.traffic.positions.shape[1]:
            times = own.time + p["dt"] * np.arange(n_max + 1)
            traffic = context.traffic(times)

        def evaluate(X):
            return evaluate_swarm(start, own.heading, own.speed, goal, offset_knots(X), K=p["K"], dt=p["dt"],
                                  capture_radius=p["capture_radius"], n_max=n_max, R0=p["R0"], lam=p["lam"],
                                  traffic=traffic, polygons=context.polygons, turn_rate_limit=p["turn_rate_limit"])

        X = xl + rng.random((n, M)) * (xu - xl)
        V = (2.0 * rng.random((n, M)) - 1.0) * V_max
        J, parts = evaluate(X)
        P_X, P_J = X.copy(), J.copy()
        b = int(np.argmin(P_J))
        history = [float(P_J[b])]
        best_parts = {k: v[b] for k, v in parts.items()}
        for _ in range(p["n_iterations"]):
            X, V = pso_equation(X, P_X, P_X[b], V, V_max, w=p["inertia"], c1=p["c1"], c2=p["c2"],
                                r1=rng.random((n, M)), r2=rng.random((n, M)), xl=xl, xu=xu)
            J, parts = evaluate(X)
            better = J < P_J
            P_X[better] = X[better]
            P_J[better] = J[better]
            i = int(np.argmin(P_J))
            if P_J[i] < history[-1]:
                best_parts = {k: v[i] for k, v in parts.items()}
            b = i
            history.append(float(P_J[b]))
        knots = offset_knots(P_X[b])[0]
        R_start = max(float(np.hypot(*(goal - start))), 1e-9)
        elapsed = _time.perf_counter() - t_start
        plan = PSOPlan(knots=knots, R_start=R_start, cost=float(P_J[b]))
        record = PSORecord(own.time, None, float(P_J[b]), float(best_parts["t_f"]), float(best_parts["f"]),
                           [float(x) for x in best_parts["g_intruders"]], [float(x) for x in best_parts["g_obstacles"]],
                           [float(x) for x in P_X[b]], n * (p["n_iterations"] + 1), elapsed, history)
        return plan, record

    # ----------------------------------------------------------------------------------- flight
    def command(self, own: OwnState, world: Perception, memory=None) -> Command:
        """The planned law at the current state; the first call plans (and is timed by the engine).

        ``memory`` is the `PSOContext` from `plan` before the first call, then the `PSOPlan`. Called
        without a plan (memory None), the law plans from what ``world`` shows: its polygons and, if
        given, ``world.intruder_future`` (a callable t -> (N, 2)).
        """
        record = None
        plan = memory
        if not isinstance(plan, PSOPlan):
            context = memory if isinstance(memory, PSOContext) else self._context_from(own, world)
            plan, record = self.optimise(own, context)
        r = self.params["turn_rate_limit"]
        u = float(pso_follow_rate(float(own.position[0]), float(own.position[1]), float(own.heading),
                                  float(own.goal[0]), float(own.goal[1]), float(plan.R_start), plan.knots,
                                  float(self.params["K"]), float(r) if r is not None else 0.0))
        if record is not None:
            record.heading_rate = u
        else:
            record = DecisionRecord(own.time, u, "following plan")
        return Command(heading_rate=u, record=record, memory=plan)

    def _context_from(self, own, world):
        traffic = None
        if world.intruder_future is not None:
            dt = self.params["dt"]
            n = int(math.ceil((self.params["time_limit"] - own.time) / dt - 1e-9)) + 1
            times = own.time + dt * np.arange(n)
            pos = np.asarray([world.intruder_future(t) for t in times], dtype=float).reshape(n, -1, 2)
            traffic = TrafficForecast(own.time, dt, pos, tuple(world.intruder_ids))
        return PSOContext(polygons=world.polygons, traffic=traffic, rng=np.random.default_rng(0))
