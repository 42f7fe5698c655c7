"""The readable step loop: sensing, guidance, kinematics and metrics for every vehicle of a scenario.

`Simulation` is the stepper (``perceive`` / ``step`` / ``done`` / ``result``), which the Gymnasium
environments and `simulate` drive; any object that implements `uavdaa.GuidanceLaw` flies in it.
The compiled fleet stepper (`uavdaa.sim.fleet`) flies the same scenarios for the laws it compiles
(DGC, DGC-coop, straight, APF and PSO) with the same setup (`uavdaa.sim.setup`), step (`uavdaa.kinematics`) and metrics
(`uavdaa.sim.metrics`); `simulate(engine=...)` chooses between them.
"""
from __future__ import annotations

import math
import time as _time

import numpy as np

from uavdaa.dynamics import make_flight
from uavdaa.guidance.base import OwnState, Perception, PolygonSet
from uavdaa.guidance.registry import SCRIPTED
from uavdaa.kinematics import arc_step_inplace
from uavdaa.sim.metrics import (
    A_DEC_LAST,
    A_LOST,
    RESOLUTION_STATUSES,
    count_episode,
    count_side,
    metrics_dict,
    new_accumulator,
    step_metrics,
)
from uavdaa.sim.result import SimResult
from uavdaa.sim.intent import IntentNetwork, has_intent
from uavdaa.sim.sensing import isotropic_sigma, make_filter, measure
from uavdaa.sim.setup import as_scenario, initial_headings, law_rng, polygon_set, resolve_laws, steps_max

ENGINES = ("auto", "step", "fleet")
_SIDES = {"left": 1, "right": -1}


class Simulation:
    """One flight, step by step, in the readable loop.

    Parameters are those of `simulate` (except ``engine`` and ``progress``). The loop at step k:
    every observer measures the others at time k dt (`perceive`, one draw of the run's generator per
    step), every flying vehicle's law decides on what it perceives (`step`; a heading rate given for a
    vehicle replaces its law's decision), the turn-rate limit clips, the vehicles move along their arcs,
    then metrics and arrivals are taken. ``done`` when every vehicle that must arrive has, or at the
    time limit.
    """

    def __init__(self, scenario, *, method=None, laws=None, seed=0, rng=None, filter=None, law_overrides=None,
                 fleet_law_overrides=None, record_decisions=True):
        sc = as_scenario(scenario)
        if sc.parameters.h0 is not None and type(self) is Simulation:
            raise ValueError(f"scenario '{sc.name}' is 3-D (parameters.h0 is set): fly it with "
                             "uavdaa.sim.vertical.Simulation3D (simulate() picks it)")
        self.scenario = sc
        self.seed = seed
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        self.record_decisions = record_decisions
        p = sc.parameters
        self.dt = dt = p.dt
        n = self.n = len(sc.vehicles)
        self.polys = polys = polygon_set(sc)
        self._no_polys = PolygonSet(())
        resolved = resolve_laws(sc, method=method, laws=laws, law_overrides=law_overrides,
                                fleet_law_overrides=fleet_law_overrides)
        self.guidance = resolved.names
        self.laws = resolved.objects
        self.scripted = np.array([g == SCRIPTED for g in self.guidance])
        self.sees = [v.sees for v in sc.vehicles]
        self.ids = tuple(v.id for v in sc.vehicles)
        self.speed = np.array([v.speed for v in sc.vehicles], dtype=float)
        self.pos = np.array([v.start for v in sc.vehicles], dtype=float).reshape(n, 2)
        self.goal = np.array([v.goal for v in sc.vehicles], dtype=float).reshape(n, 2)
        self.heading = initial_headings(sc)
        self.vel = np.stack([self.speed * np.cos(self.heading), self.speed * np.sin(self.heading)], axis=1)
        self.extra_sigma = None
        for i, v in enumerate(sc.vehicles):
            if v.trajectory is not None:
                self._set_from_track(i, 0.0)
        # JSBSim vehicles and wind (uavdaa.dynamics); None: the unicycle's arc step, as always
        self.flight = make_flight(sc, self.pos, self.heading, self.speed, self.vel, seed)
        # each vehicle's current turn rate (rad/s) as its law sees it (OwnState.turn_rate): the last
        # heading rate flown (a JSBSim aircraft's measured yaw rate), 0 before the first step
        self.turn_rate = np.zeros(n)
        self.observers = [i for i in range(n) if self.sees[i] == "all" and not self.scripted[i]]
        self._obs_row = {i: r for r, i in enumerate(self.observers)}
        self.filt = make_filter(filter or p.sensor.filter, (len(self.observers), n), dt, p.sensor)
        # a recorded track enters the airspace at its first time, a guided vehicle at its departure
        self.enters_at = np.array([v.trajectory.t[0] if v.trajectory is not None else v.departure
                                   for v in sc.vehicles])
        self.active = self.enters_at <= 0.0
        self._departing = np.array([v.trajectory is None and v.departure > 0 for v in sc.vehicles])
        self._to_reset = []  # vehicles that departed at the last step: their laws' reset is due
        self.departed_at = np.where(self.active, 0.0, np.nan)  # when each guided vehicle took off (s)
        # intent sharing among cooperative vehicles (sim.intent); None when no vehicle shares
        self.intent = IntentNetwork(sc, seed) if has_intent(sc) else None
        self.arrived_at = np.full(n, np.nan)
        self.must_arrive = np.array([not self.scripted[i] and (i == 0 or self.sees[i] == "all") for i in range(n)])
        self.guided = np.array([not s for s in self.scripted], dtype=np.bool_)
        self._has_tracks = bool(self.scripted.any())
        self._moving = ~self.scripted
        self._others = {}  # (observer, active set) -> indices of the others it perceives
        self.steps_max = steps_max(p)
        self.R0 = p.R0
        T = self.steps_max + 1
        self.traj = np.full((T, n, 2), np.nan)
        self.est = np.full((T, n, 2), np.nan)  # the ownship's estimates of the others
        self.est_sigma = np.full((T, n), np.nan)
        self.head_hist = np.full((T, n), np.nan)
        self.cmd_hist = np.full((T, n), np.nan)
        self.d_obs_hist = np.full((T, len(polys)), np.nan)
        self.d_veh_hist = np.full((T, n), np.nan)
        self.records = []
        self.compute = np.zeros(n)
        self.decisions = np.zeros(n, dtype=np.int64)
        self.A = new_accumulator()
        self._own_dobs = np.full(len(polys), np.nan)
        self._own_dveh = np.full(n, np.nan)
        self.k = 0
        self._perceived = None
        self.initial_separation_lost = bool(self._metrics_at(0) < self.R0)
        # before flight: each law's first memory (PSO plans on the forecast of the others' flight)
        self.memory = [None] * n
        worlds = None
        for i, law in enumerate(self.laws):
            if law is None or not self.active[i]:
                continue
            if worlds is None:
                worlds = self.perceive()
            forecast = None
            if self.sees[i] == "all":
                from uavdaa.sim.forecast import forecast_traffic

                forecast = (lambda i=i: forecast_traffic(sc, i, self.guidance, seed=seed, simulate=simulate,
                                                            laws=self.laws))
            self.memory[i] = law.reset(self._own_state(i), worlds[i], rng=law_rng(seed, i), forecast=forecast)

    # ------------------------------------------------------------------ state
    def _set_from_track(self, i, t):
        ppos, pvel, psig = self.scenario.vehicles[i].trajectory.at(t)
        self.pos[i], self.vel[i] = ppos, pvel
        self.speed[i] = float(np.hypot(*pvel))
        self.heading[i] = math.atan2(pvel[1], pvel[0])
        if psig is not None:
            if self.extra_sigma is None:
                self.extra_sigma = np.zeros((self.n, 2))
            self.extra_sigma[i] = psig

    @property
    def t(self) -> float:
        return self.k * self.dt

    @property
    def done(self) -> bool:
        flying = self.active
        if self._departing.any():  # a flight not yet departed is still to fly
            flying = flying | (self._departing & np.isnan(self.arrived_at) & (self.enters_at > self.t + 1e-9))
        return self.k >= self.steps_max or not (flying & self.must_arrive).any()

    def _own_state(self, i) -> OwnState:
        return OwnState(position=self.pos[i].copy(), heading=float(self.heading[i]), speed=float(self.speed[i]),
                        goal=self.goal[i].copy(), time=self.t, turn_rate=float(self.turn_rate[i]))

    def own_state(self, i) -> OwnState:
        """Vehicle ``i``'s state as its law sees it at the current step (a copy)."""
        return self._own_state(i)

    def count_decision(self, i, *, record=None, compute_time=0.0) -> None:
        """Book a decision made outside the loop for vehicle ``i`` (a policy whose heading rate is
        given to `step`): counted in ``decisions`` and ``compute`` (s), and for the ownship its
        ``record``'s side in the side switches and the record kept, as `step` does for a law."""
        self.decisions[i] += 1
        self.compute[i] += compute_time
        if i == 0:
            count_episode(self.A, getattr(record, "status", None) in RESOLUTION_STATUSES)
        if i == 0 and record is not None:
            count_side(self.A, _SIDES.get(getattr(record, "side", None), 0))
            if self.record_decisions:
                self.records.append(record)

    def _metrics_at(self, k):
        self.traj[k] = np.where(self.active[:, None], self.pos, np.nan)
        self.head_hist[k] = np.where(self.active, self.heading, np.nan)
        own_sep = step_metrics(self.pos, self.active, self.guided, self.polys.x, self.polys.y, self.polys.offsets,
                               self.A, self._own_dobs, self._own_dveh, True, 0.0)
        if self.active[0]:
            self.d_obs_hist[k] = self._own_dobs
            self.d_veh_hist[k] = self._own_dveh
        return own_sep

    # hooks of the 3-D loop (`uavdaa.sim.vertical.Simulation3D`); nothing in 2-D
    def _on_command(self, i, command) -> None:
        """Vehicle ``i``'s law has decided ``command`` at this step."""

    def _after_move(self) -> None:
        """The vehicles have moved horizontally (before the recorded tracks and the metrics)."""

    # ------------------------------------------------------------------ one step
    def perceive(self) -> list:
        """What every vehicle perceives at the current step (a `Perception`, None for a recorded track).

        The sensors draw once per step: calling it again in the same step returns the same worlds.
        """
        if self._perceived is not None and self._perceived[0] == self.k:
            return self._perceived[1]
        p = self.scenario.parameters
        n = self.n
        if self.intent is not None:
            self.intent.tick(self.k, self.pos, self.speed, self.active, self.heading)
        if self.observers:
            zp, zv, sig = measure(self.rng, self.pos, self.vel, (len(self.observers), n), p.sensor.sigma,
                                  p.sensor.velocity_sigma, self.extra_sigma, p.sensor.dropout)
            e_pos, e_vel, e_cov = self.filt.update(zp, zv, sig, p.sensor.velocity_sigma)
            e_sig = isotropic_sigma(e_cov)
        worlds = [None] * n
        for i in range(n):
            if self.scripted[i]:
                continue
            if self.sees[i] == "none":
                worlds[i] = Perception(polygons=self._no_polys)
            elif self.sees[i] == "obstacles":
                worlds[i] = Perception(polygons=self.polys)
            else:
                r = self._obs_row[i]
                key = (i, self.active.tobytes())
                if key not in self._others:
                    if len(self._others) > 4 * n + 64:
                        self._others.clear()
                    idx = np.flatnonzero(self.active & (np.arange(n) != i))
                    self._others[key] = (idx, tuple(self.ids[j] for j in idx))
                others, other_ids = self._others[key]
                intents = None
                if self.intent is not None and self.intent.coop[i]:
                    intents = self.intent.view(i, others, self.t)
                worlds[i] = Perception(polygons=self.polys, intruder_positions=e_pos[r, others],
                                       intruder_velocities=e_vel[r, others], intruder_sigma=e_sig[r, others],
                                       intruder_cov=e_cov[r, others], intruder_ids=other_ids, intents=intents)
                if i == 0:
                    self.est[self.k, others] = e_pos[r, others]
                    self.est_sigma[self.k, others] = e_sig[r, others]
        self._perceived = (self.k, worlds)
        return worlds

    def step(self, heading_rates=None):
        """Advance one step; ``heading_rates`` ({vehicle index: rad/s}) replace those vehicles' laws."""
        worlds = self.perceive()
        n = self.n
        k = self.k
        for i in self._to_reset:  # departed at the last step: the law starts now
            self.memory[i] = self.laws[i].reset(self._own_state(i), worlds[i], rng=law_rng(self.seed, i), forecast=None)
        self._to_reset = []
        u = np.zeros(n)
        given = heading_rates or {}
        dec = 0
        for i in range(n):
            if not self.active[i] or self.scripted[i]:
                continue
            if i in given:
                u[i] = float(given[i])
                continue
            own = self._own_state(i)
            t0 = _time.perf_counter()
            c = self.laws[i].command(own, worlds[i], self.memory[i])
            self.compute[i] += _time.perf_counter() - t0
            self.decisions[i] += 1
            dec += 1
            self.memory[i] = c.memory
            u[i] = c.heading_rate
            self._on_command(i, c)
            if self.intent is not None and self.intent.coop[i]:
                self.intent.decided(i, c.record)
            if i == 0:
                count_episode(self.A, getattr(c.record, "status", None) in RESOLUTION_STATUSES)
            if i == 0 and c.record is not None:
                count_side(self.A, _SIDES.get(getattr(c.record, "side", None), 0))
                if self.record_decisions:
                    self.records.append(c.record)
        self.A[A_DEC_LAST] = dec
        rmax = self.scenario.parameters.turn_rate_limit
        if rmax is not None:
            u = np.clip(u, -rmax, rmax)
        self.cmd_hist[k] = np.where(self.active, u, np.nan)
        if self.flight is None:
            arc_step_inplace(self.pos, self.heading, self.speed, self.vel, u, self.active & self._moving, self.dt)
        else:
            self.flight.step(self.pos, self.heading, self.speed, self.vel, u, self.active & self._moving)
        self.turn_rate = np.where(self.active, u, 0.0)
        if self.flight is not None:
            self.flight.measured_turn_rates(self.turn_rate)
        self._after_move()
        t = (k + 1) * self.dt
        if self._has_tracks:
            for i in np.flatnonzero(self.active & self.scripted):
                tr = self.scenario.vehicles[i].trajectory
                if t > tr.t[-1] + 1e-9:
                    self.active[i] = False
                    self.arrived_at[i] = tr.t[-1]
                    continue
                self._set_from_track(i, t)
            for i in np.flatnonzero(~self.active & np.isnan(self.arrived_at) & (self.enters_at > 0.0)
                                    & (self.enters_at <= t + 1e-9)):
                self._set_from_track(i, t)
                self.active[i] = True
        if self._departing.any():
            # a departure is held on the ground while another vehicle flies within 2 R0 of its start
            for i in np.flatnonzero(~self.active & self._departing & np.isnan(self.arrived_at)
                                    & (self.enters_at <= t + 1e-9)):
                near = np.hypot(*(self.pos[self.active] - self.pos[i]).T)
                if near.size and near.min() < 2.0 * self.R0:
                    continue
                self.active[i] = True
                self.departed_at[i] = t
                self._to_reset.append(i)
        self.k = k + 1
        own_sep = self._metrics_at(self.k)
        if own_sep < self.R0 and self.active[0]:
            self.A[A_LOST] += self.dt
        # arrivals leave the airspace
        d = np.hypot(self.goal[:, 0] - self.pos[:, 0], self.goal[:, 1] - self.pos[:, 1])
        done = self.active & self._moving & (d <= self.scenario.parameters.capture_radius)
        if done.any():
            self.active[done] = False
            self.arrived_at[done] = t
        return self

    def run(self, progress=None) -> SimResult:
        """Step to the end and return the `SimResult`; ``progress(k, steps_max)`` after every step."""
        while not self.done:
            self.step()
            if progress is not None:
                progress(self.k, self.steps_max)
        return self.result()

    def metrics(self) -> dict:
        guided = [i for i in range(self.n) if self.must_arrive[i]]
        return metrics_dict(self.scenario, method=self.guidance[0], seed=self.seed, engine="step", A=self.A,
                            arrived_at=self.arrived_at, steps=self.k, dt=self.dt, decisions=self.decisions,
                            compute_time=self.compute, guided=guided,
                            initial_separation_lost=self.initial_separation_lost)

    def result(self) -> SimResult:
        K = self.k + 1
        res = SimResult(
            scenario=self.scenario, method=self.guidance[0], seed=self.seed, dt=self.dt, steps=self.k,
            times=np.arange(K) * self.dt, positions=self.traj[:K].copy(), estimates=self.est[:K].copy(),
            estimate_sigma=self.est_sigma[:K].copy(), headings=self.head_hist[:K].copy(),
            commands=self.cmd_hist[:K].copy(), distance_obstacles=self.d_obs_hist[:K].copy(),
            distance_vehicles=self.d_veh_hist[:K].copy(), records=list(self.records),
            arrived_at=self.arrived_at.copy(), compute_time=self.compute.copy(), decisions=self.decisions.copy(),
            fleet_min_obstacles=float(self.A[0]), fleet_min_vehicles=float(self.A[1]),
            time_separation_lost=float(self.A[A_LOST]), initial_separation_lost=self.initial_separation_lost,
            guidance=self.guidance, obstacle_names=tuple(self.polys.names), engine="step",
        )
        res._metrics = self.metrics()
        return res


_STEPPERS = {}  # steppers built on Simulation in other modules, by kind (register_stepper)


def register_stepper(kind: str, cls) -> None:
    """Make ``cls`` (a `Simulation` subclass) the step loop `simulate` flies scenarios of ``kind`` with
    ('3d': `uavdaa.sim.vertical.Simulation3D`, which registers itself), so this module need not import it."""
    _STEPPERS[kind] = cls


def simulate(scenario, *, method=None, laws=None, seed=0, rng=None, filter=None, law_overrides=None,
             fleet_law_overrides=None, record_decisions=True, progress=None, engine="step", sensing="auto"):
    """Fly a scenario and return a `SimResult`.

    Parameters
    ----------
    scenario : Scenario or dict
        A validated scenario (`uavdaa.load_scenario` reads names and files) or a dict in the file format.
    method : str or GuidanceLaw, optional
        The ownship's law (the first vehicle), by name (built-in or registered) or any object that
        implements `uavdaa.GuidanceLaw`, overriding the scenario's.
    laws : mapping, optional
        ``{vehicle index or id: name or law}``: any vehicle's law.
    seed : int
        Seed of the run's `numpy.random.Generator` (ignored when ``rng`` is given) and of the laws' own streams.
    rng : numpy.random.Generator, optional
        The generator every sensor draw takes.
    filter : str, optional
        Override of the sensor filter ('lowpass', 'lowpass-predict', 'kalman', 'none').
    law_overrides : dict, optional
        Keyword overrides for the ownship's law (e.g. ``{"edge_margin": 0}``).
    fleet_law_overrides : dict, optional
        ``{law name: {keyword: value}}`` overrides for every vehicle flying that law.
    record_decisions : bool
        Keep the ownship's decision records (the step engine only).
    progress : callable, optional
        ``progress(k, steps_max)`` after every step.
    engine : {'step', 'fleet', 'auto'}
        'step' the readable loop; 'fleet' the compiled stepper (DGC, DGC-coop, straight, APF and PSO laws, no decision
        records; refuses by name what it cannot fly); 'auto' the fleet stepper when it can fly the
        scenario and no decision records are asked for, else the step loop. ``result.engine`` and
        the metrics' ``engine`` say which ran.
    sensing : {'auto', 'dense', 'sparse'}
        The fleet stepper's sensing (see `uavdaa.sim.fleet.FleetStepper`).

    Returns
    -------
    SimResult
    """
    if engine not in ENGINES:
        raise ValueError(f"engine: must be one of {', '.join(ENGINES)}, got {engine!r}")
    sc = as_scenario(scenario)
    if engine != "step":
        from uavdaa.sim.fleet import fleet_unsupported, simulate_fleet

        why = fleet_unsupported(sc, method=method, laws=laws, filter=filter, law_overrides=law_overrides,
                                fleet_law_overrides=fleet_law_overrides, sensing=sensing)
        if engine == "fleet" and why is not None:
            raise ValueError(f"engine fleet: cannot fly {why}; use engine 'step'")
        if engine == "fleet" or (why is None and not record_decisions):
            return simulate_fleet(sc, seed=seed, rng=rng, method=method, laws=laws, law_overrides=law_overrides,
                                  fleet_law_overrides=fleet_law_overrides, filter=filter, sensing=sensing,
                                  progress=progress)
    cls = Simulation
    if sc.parameters.h0 is not None:
        cls = _STEPPERS["3d"]  # uavdaa.sim.vertical.Simulation3D, registered when uavdaa.sim is imported
    sim = cls(sc, method=method, laws=laws, seed=seed, rng=rng, filter=filter, law_overrides=law_overrides,
              fleet_law_overrides=fleet_law_overrides, record_decisions=record_decisions)
    return sim.run(progress=progress)
