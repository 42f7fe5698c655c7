"""The typed result of one simulation: arrays, decision records and metrics."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def _finite_or_none(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _rounded(x, nd):
    """``x`` rounded to ``nd`` decimals, None when not finite (JSON has no NaN)."""
    x = float(x)
    return round(x, nd) if math.isfinite(x) else None


def _rounded_rows(a, nd):
    return [[_rounded(v, nd) for v in row] for row in np.asarray(a, dtype=float)]


@dataclass
class SimResult:
    """Everything one run produced.

    Arrays are indexed by step k (time ``times[k]``) and vehicle i (the ownship is 0). Positions of
    vehicles that have left the airspace are NaN. ``estimates`` are the ownship's filtered estimates
    of the others; ``distance_obstacles`` the ownship's signed distance to each obstacle;
    ``distance_vehicles`` its distance to each other vehicle. ``records`` are the ownship's
    decision records (`DecisionRecord`; the DGC law's are `DGCRecord`). ``engine`` is 'step' or
    'fleet', the engine that flew it. A 3-D run (`uavdaa.sim.vertical`) adds ``altitudes`` (m) and
    ``vertical_commands`` (m/s), indexed like ``positions``; None in 2-D.
    """

    scenario: object
    method: str
    seed: int
    dt: float
    steps: int
    times: np.ndarray
    positions: np.ndarray
    estimates: np.ndarray
    estimate_sigma: np.ndarray
    headings: np.ndarray
    commands: np.ndarray
    distance_obstacles: np.ndarray
    distance_vehicles: np.ndarray
    records: list
    arrived_at: np.ndarray
    compute_time: np.ndarray
    decisions: np.ndarray
    fleet_min_obstacles: float
    fleet_min_vehicles: float
    time_separation_lost: float
    initial_separation_lost: bool
    guidance: tuple = ()
    obstacle_names: tuple = ()
    engine: str = "step"
    _metrics: dict | None = field(default=None, repr=False)
    altitudes: np.ndarray | None = field(default=None, repr=False)  # (K, n) m, 3-D runs only
    vertical_commands: np.ndarray | None = field(default=None, repr=False)  # (K, n) m/s, 3-D runs only

    # ------------------------------------------------------------------ metrics
    @property
    def arrived(self) -> bool:
        return bool(np.isfinite(self.arrived_at[0]))

    @property
    def flight_time(self) -> float:
        return float(self.arrived_at[0]) if self.arrived else float(self.times[-1])

    def _own_min(self, arr):
        if arr.size == 0 or np.all(np.isnan(arr)):
            return math.inf
        return float(np.nanmin(arr))

    def side_switches(self) -> int:
        """Changes of the chosen side (left/right) between consecutive resolving decisions."""
        n, last = 0, None
        for r in self.records:
            side = getattr(r, "side", None)
            if side is None:
                continue
            if last is not None and side != last:
                n += 1
            last = side
        return n

    def resolution_episodes(self) -> int:
        """Runs of consecutive ownship decisions whose status is a resolution (`RESOLUTION_STATUSES`)."""
        from uavdaa.sim.metrics import RESOLUTION_STATUSES

        n, last = 0, False
        for r in self.records:
            res = getattr(r, "status", None) in RESOLUTION_STATUSES
            n += res and not last
            last = res
        return n

    def metrics(self) -> dict:
        """The run's metrics under the names of ``uavdaa run --json``."""
        if self._metrics is not None:
            return dict(self._metrics)
        own = self.positions[:, 0]
        ok = ~np.isnan(own[:, 0])
        seg = np.diff(own[ok], axis=0)
        path = float(np.hypot(seg[:, 0], seg[:, 1]).sum()) if len(seg) else 0.0
        v0 = self.scenario.vehicles[0]
        straight = float(np.hypot(*(v0.goal - v0.start)))
        d_obs = self._own_min(self.distance_obstacles)
        d_veh = self._own_min(self.distance_vehicles)
        p = self.scenario.parameters
        vs = self.scenario.vehicles
        guided = [i for i, g in enumerate(self.guidance) if g != "scripted" and (i == 0 or vs[i].sees == "all")]
        m = {
            "scenario": self.scenario.name,
            "method": self.method,
            "seed": int(self.seed),
            "min_separation_m": _finite_or_none(min(d_obs, d_veh)),
            "min_separation_obstacles_m": _finite_or_none(d_obs),
            "min_separation_vehicles_m": _finite_or_none(d_veh),
            "fleet_min_separation_m": _finite_or_none(min(self.fleet_min_obstacles, self.fleet_min_vehicles)),
            "fleet_min_separation_obstacles_m": _finite_or_none(self.fleet_min_obstacles),
            "fleet_min_separation_vehicles_m": _finite_or_none(self.fleet_min_vehicles),
            "flight_time_s": self.flight_time,
            "arrived": self.arrived,
            "fleet_arrived": bool(all(np.isfinite(self.arrived_at[i]) for i in guided)),
            "path_length_m": path,
            "detour_ratio": path / straight if straight > 0 else None,
            "time_separation_lost_s": float(self.time_separation_lost),
            "loss_of_separation": bool(min(d_obs, d_veh) < p.R0),
            "nmac": bool(d_veh < p.nmac_radius),
            "initial_separation_lost": bool(self.initial_separation_lost),
            "side_switches": self.side_switches(),
            "resolution_episodes": self.resolution_episodes(),
            "compute_time_s": float(self.compute_time[0]),
            "fleet_compute_time_s": float(self.compute_time.sum()),
            "decisions": int(self.decisions[0]),
            "fleet_decisions": int(self.decisions.sum()),
            "steps": int(self.steps),
            "vehicles": int(len(self.scenario.vehicles)),
            "R0_m": float(p.R0),
        }
        self._metrics = m
        return dict(m)

    # ------------------------------------------------------------------ views
    def replay_data(self, *, every: int = 5) -> dict:
        """The run as compact JSON-ready data for a replay player (the HTML report's).

        Every ``every`` steps (and the last): the true positions and headings of all vehicles, the
        ownship's estimates of the others with their isotropic sigma, and, at the steps where the
        ownship's law left a DGC decision record (`uavdaa.guidance.dgc.DGCRecord`), its status, side,
        edge, target heading, waypoint bearing, defining object, blocked arcs, theorems and Rp per
        recognised intruder; other laws' records are not drawn. Numbers are rounded to what a picture
        needs (0.1 m, 1e-3 rad, 0.01 s), non-finite ones (a vehicle gone) become None, so a 100-s run
        is a few tens of kilobytes of JSON.

        A 3-D run (``altitudes`` set) adds ``h0`` (m) and ``altitude_reference``, each frame's ``alt``
        (every vehicle's altitude, m), each obstacle's ``lower`` / ``upper`` vertical limits (m, None
        when open) and ``ref``, and to a DGC record its ``dimension``, ``vz`` (vertical-speed command,
        m/s) and ``reason`` when the record has them. A 2-D run's replay is as before.

        Returns
        -------
        dict
            ``scenario``, ``method``, ``seed``, ``R0`` (m), ``vehicles`` (id, guidance, start, goal),
            ``obstacles`` (name, vertices) and ``frames`` (``t``, ``pos``, ``est``, ``sig``, ``hdg``,
            and ``dgc`` where there is a record); docs/report.md describes the fields.
        """
        from uavdaa.guidance.dgc import DGCRecord

        sc = self.scenario
        last = self.positions.shape[0] - 1
        idx = np.arange(0, last + 1, max(1, int(every)))
        if idx[-1] != last:
            idx = np.append(idx, last)
        recs = {round(float(r.time) / self.dt): r for r in self.records if isinstance(r, DGCRecord)}
        three_d = self.altitudes is not None
        frames = []
        for k in idx:
            f = {
                "t": _rounded(self.times[k], 2),
                "pos": _rounded_rows(self.positions[k], 1),
                "est": _rounded_rows(self.estimates[k], 1),
                "sig": [_rounded(v, 1) for v in self.estimate_sigma[k]],
                "hdg": [_rounded(v, 3) for v in self.headings[k]],
            }
            if three_d:
                f["alt"] = [_rounded(v, 1) for v in self.altitudes[k]]
            r = recs.get(int(k))
            if r is not None:
                rp = {}
                for j, name in enumerate(r.intruder_ids):
                    if j < len(r.protected_radius) and r.recognised[j]:
                        rp[name] = _rounded(r.protected_radius[j], 1)
                f["dgc"] = {
                    "status": r.status, "side": r.side, "edge": _rounded(r.edge, 3) if r.edge is not None else None,
                    "target": _rounded(r.target, 3), "theta_way": _rounded(r.theta_way, 3), "by": r.defining_object,
                    "arcs": [[_rounded(a, 3), _rounded(b, 3)] for a, b in r.arcs], "Rp": rp,
                    "theorems": list(r.theorems),
                }
                if three_d:
                    for key, value in (("dimension", r.dimension), ("reason", r.reason)):
                        if value is not None:
                            f["dgc"][key] = value
                    if r.vertical_speed is not None:
                        f["dgc"]["vz"] = _rounded(r.vertical_speed, 2)
            frames.append(f)
        out = {
            "scenario": sc.name,
            "method": self.method,
            "seed": int(self.seed),
            "R0": float(sc.parameters.R0),
            "vehicles": [{"id": v.id, "guidance": g, "start": v.start.tolist(), "goal": v.goal.tolist()}
                         for v, g in zip(sc.vehicles, self.guidance)],
            "obstacles": [{"name": o.name, "vertices": _rounded_rows(o.vertices, 1)} for o in sc.obstacles],
            "frames": frames,
        }
        if three_d:
            out["h0"] = float(sc.parameters.h0)
            out["altitude_reference"] = sc.parameters.altitude_reference
            for o, d in zip(sc.obstacles, out["obstacles"]):
                d.update({"lower": None if o.lower_limit_m is None else _rounded(o.lower_limit_m, 1),
                          "upper": None if o.upper_limit_m is None else _rounded(o.upper_limit_m, 1),
                          "ref": o.vertical_reference})
        return out

    def to_frame(self):
        """Long table (pandas DataFrame) of time, vehicle, x, y, heading, command."""
        import pandas as pd

        T, n = self.headings.shape
        ids = [v.id for v in self.scenario.vehicles]
        return pd.DataFrame({
            "time": np.repeat(self.times, n),
            "vehicle": np.tile(ids, T),
            "x": self.positions[..., 0].ravel(),
            "y": self.positions[..., 1].ravel(),
            "heading": self.headings.ravel(),
            "heading_rate": self.commands.ravel(),
        })
