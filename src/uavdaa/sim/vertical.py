"""The 3-D step loop: altitudes, vertical speeds, zones by altitude band and cylinder separation.

A scenario with ``parameters.h0`` set flies here (`simulate` picks it; the compiled fleet stepper
refuses it by name). `Simulation3D` is the readable loop of `uavdaa.sim.engine` with the vertical
added through its hooks, so the horizontal sensing, laws, kinematics and metrics are the 2-D ones:

- every vehicle has an altitude z (m) and a vertical speed w (m/s, up positive); a law's
  ``Command.vertical_speed`` is flown bounded by the vehicle's limits (`uavdaa.kinematics.vertical_step`),
  None (any 2-D law) flies to the goal altitude (`uavdaa.kinematics.altitude_capture_rate`, gain ``K``);
  a recorded track flies its ``z`` (level at its start altitude without one);
- observers measure altitudes with the sensor's ``sigma_z`` (plus a track's own ``sigma_z`` in
  quadrature), from a stream of their own spawned from the run's seed, so the horizontal draws are
  those of the same seed in 2-D; vertical speeds are perceived without error;
- each vehicle's law perceives the zones whose vertical limits meet its band [z - h0, z + h0]
  (`uavdaa.sim.setup.zones_in_band`), as do the ownship's zone separations;
- separation is a cylinder: lost while the horizontal distance is under R0 and the vertical under h0
  (zones: signed distance under R0 while the zone is in the band). The metrics add the horizontal and
  vertical separation at the closest 3-D approach and the altitude deviation of the ownship.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from uavdaa.guidance.base import OwnState, PolygonSet
from uavdaa.kinematics import altitude_capture_rate, vertical_step
from uavdaa.sim.engine import Simulation, register_stepper
from uavdaa.sim.setup import zones_in_band

VERTICAL_STREAM_KEY = 0x5A4C54  # spawn key of the altitude measurements' stream
NMAC_VERTICAL = 100 * 0.3048  # the NMAC cylinder's half height (100 ft), m


class Simulation3D(Simulation):
    """One flight in 3-D, step by step (parameters as `uavdaa.sim.engine.Simulation`)."""

    def __init__(self, scenario, *, seed=0, **kw):
        from uavdaa.sim.setup import as_scenario

        sc = as_scenario(scenario)
        p = sc.parameters
        if p.h0 is None:
            raise ValueError("Simulation3D: parameters.h0 is not set (a 2-D scenario flies in Simulation)")
        vs = sc.vehicles
        n = len(vs)
        self.h0 = float(p.h0)
        self.z = np.array([v.start_altitude for v in vs], dtype=float)
        self.w = np.zeros(n)
        self.z_goal = np.array([v.target_altitude for v in vs], dtype=float)
        self.climb = np.array([v.climb_rate for v in vs], dtype=float)
        self.descent = np.array([v.descent_rate for v in vs], dtype=float)
        self.extra_sigma_z = np.zeros(n)
        self.z_nominal = float(self.z[0])  # the ownship's altitude had it met no one
        self._w_cmd = np.full(n, np.nan)
        self.z_rng = np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(VERTICAL_STREAM_KEY,)))
        self._zone_sets = {}
        self._perceived3 = None
        self.A3 = {"lost": 0.0, "d3": np.inf, "dh_at": np.nan, "dz_at": np.nan, "min_dz_in_R0": np.inf,
                   "own_obs_band": np.inf, "alt_dev": 0.0, "nmac": False, "lost_any": False}
        self._steps_made = 0
        super().__init__(sc, seed=seed, **kw)
        T = self.steps_max + 1
        self.alt_hist = np.full((T, n), np.nan)
        self.wcmd_hist = np.full((T, n), np.nan)
        self.alt_hist[0] = np.where(self.active, self.z, np.nan)
        self.initial_separation_lost = bool(self._cyl_lost_now())

    # ------------------------------------------------------------------ state
    def _set_from_track(self, i, t):
        super()._set_from_track(i, t)
        tr = self.scenario.vehicles[i].trajectory
        z, w, sz = tr.at_z(t, default=self.scenario.vehicles[i].start_altitude)
        self.z[i], self.w[i] = z, w
        self.extra_sigma_z[i] = sz if sz is not None else 0.0

    def _own_state(self, i) -> OwnState:
        own = super()._own_state(i)
        return dataclasses.replace(own, altitude=float(self.z[i]), vertical_speed=float(self.w[i]),
                                   goal_altitude=float(self.z_goal[i]), climb_rate=float(self.climb[i]),
                                   descent_rate=float(self.descent[i]))

    def zones_for(self, i) -> np.ndarray:
        """Which of the zones block vehicle ``i`` at its current altitude (`zones_in_band`)."""
        return zones_in_band(self.scenario.obstacles, self.z[i], self.h0, self.scenario.parameters.altitude_reference)

    def _zone_set(self, mask) -> PolygonSet:
        key = mask.tobytes()
        ps = self._zone_sets.get(key)
        if ps is None:
            obs = [o for o, m in zip(self.scenario.obstacles, mask) if m]
            ps = PolygonSet([o.vertices for o in obs], [o.name for o in obs],
                            recognition_factor=self.scenario.parameters.recognition_range_obstacle_factor)
            self._zone_sets[key] = ps
        return ps

    # ------------------------------------------------------------------ perception
    def perceive(self) -> list:
        """The 2-D worlds with the altitudes of the others and the zones in each vehicle's band."""
        if self._perceived3 is not None and self._perceived3[0] == self.k:
            return self._perceived3[1]
        worlds = super().perceive()
        p = self.scenario.parameters
        n = self.n
        sz = np.sqrt(p.sensor.sigma_z ** 2 + self.extra_sigma_z ** 2)
        z_meas = self.z[None, :] + self.z_rng.standard_normal((n, n)) * sz[None, :]
        out = list(worlds)
        for i, w in enumerate(worlds):
            if w is None:
                continue
            polys = w.polygons
            if len(polys) > 0:
                polys = self._zone_set(self.zones_for(i))
            others = self._others_of(i)
            out[i] = dataclasses.replace(w, polygons=polys, intruder_altitudes=z_meas[i, others],
                                         intruder_vertical_speeds=self.w[others].copy(),
                                         intruder_sigma_z=sz[others].copy())
        self._perceived3 = (self.k, out)
        return out

    def _others_of(self, i):
        if self.sees[i] != "all":
            return np.empty(0, dtype=np.int64)
        return self._others[(i, self.active.tobytes())][0]

    # ------------------------------------------------------------------ hooks of the step loop
    def _on_command(self, i, command) -> None:
        vz = getattr(command, "vertical_speed", None)
        if vz is not None:
            self._w_cmd[i] = float(vz)

    def _after_move(self) -> None:
        moving = self.active & self._moving
        nominal = altitude_capture_rate(self.z, self.z_goal, self.scenario.parameters.K, self.climb, self.descent,
                                        self.dt)
        cmd = np.where(np.isnan(self._w_cmd), nominal, self._w_cmd)
        self.wcmd_hist[self.k] = np.where(moving, cmd, np.nan)
        z_new, w_new = vertical_step(self.z, cmd, self.climb, self.descent, self.dt)
        if moving[0]:
            self.z_nominal += self.dt * float(altitude_capture_rate(self.z_nominal, self.z_goal[0], self.scenario.parameters.K,
                                                                     self.climb[0], self.descent[0], self.dt))
        self.z = np.where(moving, z_new, self.z)
        self.w = np.where(moving, w_new, self.w)
        self._w_cmd[:] = np.nan

    # ------------------------------------------------------------------ metrics
    def _cyl_lost_now(self) -> bool:
        """Whether the ownship is inside another's cylinder or within R0 of a zone in its band."""
        if not self.active[0]:
            return False
        p = self.scenario.parameters
        lost = False
        for j in range(1, self.n):
            if self.active[j]:
                dh = math.hypot(self.pos[0, 0] - self.pos[j, 0], self.pos[0, 1] - self.pos[j, 1])
                dz = abs(self.z[0] - self.z[j])
                if dh < p.R0 and dz < self.h0:
                    lost = True
        d_band = self._own_band_zone_distance()
        return lost or d_band < p.R0

    def _own_band_zone_distance(self) -> float:
        if len(self.polys) == 0 or not self.active[0]:
            return np.inf
        mask = self.zones_for(0)
        d = self._own_dobs[mask]
        return float(np.nanmin(d)) if d.size and not np.all(np.isnan(d)) else np.inf

    def _metrics_at(self, k):
        own_sep = super()._metrics_at(k)
        if not hasattr(self, "alt_hist"):  # the 2-D loop's first call, inside its __init__
            return own_sep
        self.alt_hist[k] = np.where(self.active, self.z, np.nan)
        A3 = self.A3
        p = self.scenario.parameters
        if self.active[0]:
            A3["own_obs_band"] = min(A3["own_obs_band"], self._own_band_zone_distance())
            A3["alt_dev"] = max(A3["alt_dev"], abs(self.z[0] - self.z_nominal))
            for j in range(1, self.n):
                if not self.active[j]:
                    continue
                dh = math.hypot(self.pos[0, 0] - self.pos[j, 0], self.pos[0, 1] - self.pos[j, 1])
                dz = abs(self.z[0] - self.z[j])
                d3 = math.hypot(dh, dz)
                if d3 < A3["d3"]:
                    A3["d3"], A3["dh_at"], A3["dz_at"] = d3, dh, dz
                if dh < p.R0:
                    A3["min_dz_in_R0"] = min(A3["min_dz_in_R0"], dz)
                if dh < p.nmac_radius and dz < NMAC_VERTICAL:
                    A3["nmac"] = True
        lost = self._cyl_lost_now()
        A3["lost_any"] = A3["lost_any"] or lost
        # the 2-D loop adds dt to the time separation was lost when the value returned is under R0
        return own_sep if lost else np.inf

    def metrics(self) -> dict:
        m = super().metrics()
        A3 = self.A3
        fin = (lambda x: float(x) if math.isfinite(x) else None)
        m.update({
            "h0_m": self.h0,
            "loss_of_separation": bool(A3["lost_any"]),
            "nmac": bool(A3["nmac"]),
            "min_separation_obstacles_m": fin(A3["own_obs_band"]),
            "closest_3d_m": fin(A3["d3"]),
            "closest_3d_horizontal_m": fin(A3["dh_at"]),
            "closest_3d_vertical_m": fin(A3["dz_at"]),
            "min_vertical_within_R0_m": fin(A3["min_dz_in_R0"]),
            "max_altitude_deviation_m": float(A3["alt_dev"]),
            "final_altitude_m": fin(float(self.z[0])),
        })
        m["min_separation_m"] = fin(min(A3["own_obs_band"], m["min_separation_vehicles_m"] or np.inf))
        return m

    def result(self):
        res = super().result()
        K = self.k + 1
        res.altitudes = self.alt_hist[:K].copy()
        res.vertical_commands = self.wcmd_hist[:K].copy()
        res._metrics = self.metrics()
        return res


register_stepper("3d", Simulation3D)
