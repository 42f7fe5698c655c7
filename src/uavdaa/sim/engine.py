"""The step loop: sensing, guidance, kinematics and metrics for every vehicle of a scenario."""
from __future__ import annotations

import math
import time as _time

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_angle
from uavdaa.geometry.polygon import signed_distance_kernel
from uavdaa.guidance.base import OwnState, Perception, PolygonSet
from uavdaa.guidance.registry import make_law
from uavdaa.sim.kinematics import arc_step
from uavdaa.sim.result import SimResult
from uavdaa.sim.sensing import make_filter, measure


@numba.njit(cache=True)
def signed_distances(px, py, poly_x, poly_y, poly_off):
    """(n, J) signed distances from n points to J polygons (negative inside)."""
    n = px.shape[0]
    J = poly_off.shape[0] - 1
    out = np.empty((n, J))
    for i in range(n):
        for j in range(J):
            out[i, j] = signed_distance_kernel(px[i], py[i], poly_x[poly_off[j]:poly_off[j + 1]],
                                               poly_y[poly_off[j]:poly_off[j + 1]])
    return out


def _isotropic_sigma(cov):
    """sqrt(sigma_x sigma_y) of each covariance, the paper's isotropic reading of eq. (3)."""
    return np.sqrt(np.sqrt(np.clip(cov[..., 0, 0], 0, None) * np.clip(cov[..., 1, 1], 0, None)))


def simulate(scenario, *, method=None, seed=0, rng=None, filter=None, law_overrides=None,
             fleet_law_overrides=None, record_decisions=True, progress=None):
    """Fly a scenario and return a `SimResult`.

    Parameters
    ----------
    scenario : Scenario, dict, str or path
        A validated scenario, a dict in the file format, a built-in name or a file.
    method : str, optional
        Guidance law of the ownship (the first vehicle), overriding the scenario's.
    seed : int
        Seed of the run's `numpy.random.Generator` (ignored when ``rng`` is given).
    rng : numpy.random.Generator, optional
        The generator every sensor draw takes.
    filter : str, optional
        Override of the sensor filter ('lowpass', 'lowpass-predict', 'kalman', 'none').
    law_overrides : dict, optional
        Keyword overrides for the ownship's law (e.g. ``{"edge_margin": 0}``).
    fleet_law_overrides : dict, optional
        ``{law name: {keyword: value}}`` overrides for every vehicle flying that law.
    record_decisions : bool
        Keep the ownship's decision records (the DGC law's explanations).

    Returns
    -------
    SimResult
    """
    from uavdaa.scenario.io import load_scenario

    sc = load_scenario(scenario)
    if rng is None:
        rng = np.random.default_rng(seed)
    p = sc.parameters
    dt = p.dt
    n = len(sc.vehicles)
    # a 2-D run flies among the zones whose vertical limits contain its altitude
    obstacles = [o for o in sc.obstacles if p.altitude is None or (
        (o.lower_limit_m is None or o.lower_limit_m <= p.altitude) and (o.upper_limit_m is None or p.altitude <= o.upper_limit_m))]
    polys = PolygonSet([o.vertices for o in obstacles], [o.name for o in obstacles],
                       recognition_factor=p.recognition_range_obstacle_factor)
    no_polys = PolygonSet(())
    guidance = [v.guidance for v in sc.vehicles]
    if method is not None:
        guidance[0] = method
    laws = []
    for i, g in enumerate(guidance):
        if g == "scripted":
            laws.append(None)
        else:
            kw = dict((fleet_law_overrides or {}).get(g, {}))
            if i == 0:
                kw.update(law_overrides or {})
            laws.append(make_law(g, p, **kw))
    scripted = np.array([g == "scripted" for g in guidance])
    sees = [v.sees for v in sc.vehicles]
    ids = tuple(v.id for v in sc.vehicles)
    speed = np.array([v.speed for v in sc.vehicles], dtype=float)
    pos = np.array([v.start for v in sc.vehicles], dtype=float)
    goal = np.array([v.goal for v in sc.vehicles], dtype=float)
    heading = np.array([
        v.heading if v.heading is not None else math.atan2(*(v.goal - v.start)[::-1]) for v in sc.vehicles
    ], dtype=float)
    vel = np.stack([speed * np.cos(heading), speed * np.sin(heading)], axis=1)
    extra_sigma = None
    for i, v in enumerate(sc.vehicles):
        if v.trajectory is not None:
            ppos, pvel, psig = v.trajectory.at(0.0)
            pos[i], vel[i] = ppos, pvel
            speed[i] = float(np.hypot(*pvel))
            heading[i] = math.atan2(pvel[1], pvel[0])
            if psig is not None:
                if extra_sigma is None:
                    extra_sigma = np.zeros((n, 2))
                extra_sigma[i] = psig
    observers = [i for i in range(n) if sees[i] == "all" and not scripted[i]]
    filt = make_filter(filter or p.sensor.filter, (len(observers), n), dt, p.sensor)
    # planners that the paper lets know the intruders' future (PSO) get it before flight
    memory = [None] * n
    for i, law in enumerate(laws):
        if law is not None and hasattr(law, "plan"):
            from uavdaa.sim.forecast import forecast_traffic

            memory[i] = law.plan(sc, i, guidance, seed=seed,
                                 forecast=lambda i=i: forecast_traffic(sc, i, guidance, seed=seed))
    # a recorded track enters the airspace at its first time
    enters_at = np.array([v.trajectory.t[0] if v.trajectory is not None else 0.0 for v in sc.vehicles])
    active = enters_at <= 0.0
    arrived_at = np.full(n, np.nan)
    must_arrive = np.array([not scripted[i] and (i == 0 or sees[i] == "all") for i in range(n)])
    steps_max = int(math.ceil(p.time_limit / dt - 1e-9))
    T = steps_max + 1
    traj = np.full((T, n, 2), np.nan)
    est = np.full((T, n, 2), np.nan)  # the ownship's estimates of the others
    est_sigma = np.full((T, n), np.nan)
    head_hist = np.full((T, n), np.nan)
    cmd_hist = np.full((T, n), np.nan)
    d_obs_hist = np.full((T, len(polys)), np.nan)  # ownship to each obstacle
    d_veh_hist = np.full((T, n), np.nan)  # ownship to each vehicle
    records = []
    compute = np.zeros(n)
    decisions = np.zeros(n, dtype=np.int64)
    fleet_min = np.inf
    fleet_min_obs = np.inf
    fleet_min_veh = np.inf
    lost_time = 0.0
    initial_lost = False
    R0 = p.R0
    k = 0
    t = 0.0

    def metrics_at(k):
        nonlocal fleet_min, fleet_min_obs, fleet_min_veh, lost_time
        traj[k] = np.where(active[:, None], pos, np.nan)
        head_hist[k] = np.where(active, heading, np.nan)
        act = np.flatnonzero(active)
        if len(polys):
            sd = signed_distances(pos[act, 0].copy(), pos[act, 1].copy(), polys.x, polys.y, polys.offsets)
            gm = sd[~scripted[act]] if np.any(~scripted[act]) else sd[:0]
            if gm.size:
                fleet_min_obs = min(fleet_min_obs, float(gm.min()))
            if active[0]:
                d_obs_hist[k] = sd[0]
        if len(act) > 1:
            dxy = pos[act, None, :] - pos[None, act, :]
            dd = np.hypot(dxy[..., 0], dxy[..., 1])
            np.fill_diagonal(dd, np.inf)
            fleet_min_veh = min(fleet_min_veh, float(dd.min()))
            if active[0]:
                d_veh_hist[k, act] = dd[0]
                d_veh_hist[k, 0] = np.nan
        fleet_min = min(fleet_min_obs, fleet_min_veh)
        if active[0]:
            own_sep = np.nanmin(np.concatenate([d_obs_hist[k], d_veh_hist[k], [np.inf]]))
            return own_sep
        return np.inf

    own_sep = metrics_at(0)
    initial_lost = bool(own_sep < R0)
    while k < steps_max and np.any(active & must_arrive):
        # sensing (true positions at t)
        if observers:
            zp, zv, sig = measure(rng, pos, vel, (len(observers), n), p.sensor.sigma, p.sensor.velocity_sigma,
                                  extra_sigma, p.sensor.dropout)
            e_pos, e_vel, e_cov = filt.update(zp, zv, sig, p.sensor.velocity_sigma)
            e_sig = _isotropic_sigma(e_cov)
        u = np.zeros(n)
        for i in range(n):
            if not active[i] or scripted[i]:
                continue
            own = OwnState(position=pos[i], heading=float(heading[i]), speed=float(speed[i]), goal=goal[i], time=t)
            if sees[i] == "none":
                world = Perception(polygons=no_polys)
            elif sees[i] == "obstacles":
                world = Perception(polygons=polys)
            else:
                r = observers.index(i)
                others = np.flatnonzero(active & (np.arange(n) != i))
                world = Perception(polygons=polys, intruder_positions=e_pos[r, others],
                                   intruder_velocities=e_vel[r, others], intruder_sigma=e_sig[r, others],
                                   intruder_cov=e_cov[r, others], intruder_ids=tuple(ids[j] for j in others))
                if i == 0:
                    est[k, others] = e_pos[r, others]
                    est_sigma[k, others] = e_sig[r, others]
            t0 = _time.perf_counter()
            c = laws[i].command(own, world, memory[i])
            compute[i] += _time.perf_counter() - t0
            decisions[i] += 1
            memory[i] = c.memory
            u[i] = c.heading_rate
            if i == 0 and record_decisions and c.record is not None:
                records.append(c.record)
        if p.turn_rate_limit is not None:
            u = np.clip(u, -p.turn_rate_limit, p.turn_rate_limit)
        cmd_hist[k] = np.where(active, u, np.nan)
        # kinematics
        nx, ny, nh = arc_step(pos[:, 0], pos[:, 1], heading, speed, u, dt)
        t = (k + 1) * dt
        for i in range(n):
            if not active[i]:
                continue
            if scripted[i]:
                tr = sc.vehicles[i].trajectory
                if t > tr.t[-1] + 1e-9:
                    active[i] = False
                    arrived_at[i] = tr.t[-1]
                    continue
                ppos, pvel, psig = tr.at(t)
                pos[i], vel[i] = ppos, pvel
                heading[i] = math.atan2(pvel[1], pvel[0])
                speed[i] = float(np.hypot(*pvel))
                if psig is not None:
                    extra_sigma[i] = psig
            else:
                pos[i] = (nx[i], ny[i])
                heading[i] = wrap_angle(nh[i])
                vel[i] = (speed[i] * math.cos(heading[i]), speed[i] * math.sin(heading[i]))
        for i in np.flatnonzero(~active & np.isnan(arrived_at) & (enters_at > 0.0) & (enters_at <= t + 1e-9)):
            ppos, pvel, psig = sc.vehicles[i].trajectory.at(t)
            pos[i], vel[i] = ppos, pvel
            heading[i] = math.atan2(pvel[1], pvel[0])
            speed[i] = float(np.hypot(*pvel))
            if psig is not None:
                extra_sigma[i] = psig
            active[i] = True
        k += 1
        own_sep = metrics_at(k)
        if own_sep < R0 and active[0]:
            lost_time += dt
        # arrivals leave the airspace
        for i in range(n):
            if active[i] and not scripted[i] and np.hypot(*(goal[i] - pos[i])) <= p.capture_radius:
                active[i] = False
                arrived_at[i] = t
        if progress is not None:
            progress(k, steps_max)
    K = k + 1
    return SimResult(
        scenario=sc, method=guidance[0], seed=seed, dt=dt, steps=k,
        times=np.arange(K) * dt, positions=traj[:K], estimates=est[:K], estimate_sigma=est_sigma[:K],
        headings=head_hist[:K], commands=cmd_hist[:K], distance_obstacles=d_obs_hist[:K],
        distance_vehicles=d_veh_hist[:K], records=records, arrived_at=arrived_at, compute_time=compute,
        decisions=decisions, fleet_min_obstacles=fleet_min_obs, fleet_min_vehicles=fleet_min_veh,
        time_separation_lost=lost_time, initial_separation_lost=initial_lost, guidance=tuple(guidance),
        obstacle_names=tuple(polys.names),
    )
