"""Vehicle dynamics beyond the unicycle: JSBSim aircraft and wind (docs/dynamics.md).

`Flight` moves the vehicles of a scenario that has a JSBSim vehicle or a wind: the unicycles along
their arcs in the air mass plus the wind's drift (ground velocity = air velocity + wind, in closed
form), the JSBSim aircraft through `uavdaa.dynamics.jsbsim`. Everything the law and the other
vehicles' sensors see is the measured ground state: position, velocity over the ground, course and
ground speed. A scenario with neither has no `Flight` (`make_flight` returns None) and flies exactly
as before.
"""
from __future__ import annotations

import numpy as np

from uavdaa.kinematics import arc_step_inplace


def has_flight(scenario) -> bool:
    """True when a vehicle flies JSBSim or the scenario has a wind."""
    return scenario.parameters.wind is not None or any(v.dynamics is not None for v in scenario.vehicles)


def fleet_refusal(scenario) -> str | None:
    """What the compiled fleet stepper cannot fly here, by name (None: nothing)."""
    for i, v in enumerate(scenario.vehicles):
        if v.dynamics is not None:
            return f"vehicles[{i}] ('{v.id}'): JSBSim dynamics ({v.dynamics.aircraft})"
    if scenario.parameters.wind is not None:
        return "parameters.wind (the step loop flies the wind's drift)"
    return None


def projection_of(scenario):
    """The scenario's local plane: about its ``origin_lonlat``, or the default origin."""
    from uavdaa.dynamics.jsbsim import DEFAULT_ORIGIN
    from uavdaa.scenario.importers.geodesy import LocalProjection

    return LocalProjection(*(scenario.origin_lonlat or DEFAULT_ORIGIN))


def jsbsim_seed(seed: int, index: int) -> int:
    """JSBSim's random seed of vehicle ``index`` in a run of ``seed`` (its turbulence)."""
    return int(np.random.SeedSequence(entropy=int(seed), spawn_key=(0x4A5342, int(index))).generate_state(1)[0])


class Flight:
    """The motion of every vehicle of a scenario with JSBSim vehicles or a wind.

    Parameters
    ----------
    scenario : Scenario
    pos, heading, speed, vel : ndarray
        The engine's state arrays at t = 0 (m, rad, m/s, m/s): the vehicles' air headings and
        airspeeds on entry; replaced in place by the measured ground state.
    seed : int
        The run's seed (JSBSim's turbulence streams derive from it).
    """

    def __init__(self, scenario, pos, heading, speed, vel, seed=0):
        p = scenario.parameters
        self.dt = p.dt
        self.wind = p.wind.vector() if p.wind is not None else np.zeros(2)
        self.air_heading = heading.copy()
        self.air_speed = speed.copy()
        self.air_vel = vel.copy()
        self.aircraft = {}
        self.frames = {}
        n = len(scenario.vehicles)
        self.unicycle = np.ones(n, dtype=np.bool_)
        for i, v in enumerate(scenario.vehicles):
            if v.trajectory is not None:
                self.unicycle[i] = False  # a recorded track is flown by the engine, over the ground
            if v.dynamics is None:
                continue
            from uavdaa.dynamics.jsbsim import JSBSimAircraft

            if not self.aircraft:
                self.projection = projection_of(scenario)
            self.aircraft[i] = JSBSimAircraft(v.dynamics, pos[i], heading[i], speed[i], self.projection,
                                              wind=p.wind, seed=jsbsim_seed(seed, i), where=f"vehicles[{i}].dynamics")
            self.frames[i] = int(round(v.dynamics.rate_hz * p.dt))
            self.unicycle[i] = False
        self._ground(pos, heading, speed, vel, self.unicycle)
        for i in self.aircraft:
            self._measure(i, pos, heading, speed, vel)

    def _ground(self, pos, heading, speed, vel, m):
        vel[m] = self.air_vel[m] + self.wind
        heading[m] = np.arctan2(vel[m, 1], vel[m, 0])
        speed[m] = np.hypot(vel[m, 0], vel[m, 1])

    def _measure(self, i, pos, heading, speed, vel):
        pos[i], vel[i], heading[i], speed[i] = self.aircraft[i].measured()

    def step(self, pos, heading, speed, vel, u, moving):
        """Advance the vehicles flagged in ``moving`` by one step with heading rates ``u`` (rad/s), in place."""
        m = moving & self.unicycle
        # the unicycle in the air mass, exactly along its arc, then the wind's drift over the step
        arc_step_inplace(pos, self.air_heading, self.air_speed, self.air_vel, u, m, self.dt)
        pos[m] += self.wind * self.dt
        self._ground(pos, heading, speed, vel, m)
        for i, ac in self.aircraft.items():
            if moving[i]:
                ac.step(float(u[i]), self.frames[i])
                self._measure(i, pos, heading, speed, vel)


    def measured_turn_rates(self, rates):
        """Replace the JSBSim vehicles' entries of ``rates`` (rad/s, > 0 left) by their measured yaw rate."""
        for i, ac in self.aircraft.items():
            rates[i] = ac.turn_rate()


def make_flight(scenario, pos, heading, speed, vel, seed=0):
    """A `Flight` when the scenario needs one (`has_flight`), else None (the engines' own arc step)."""
    if not has_flight(scenario):
        return None
    return Flight(scenario, pos, heading, speed, vel, seed=seed)
