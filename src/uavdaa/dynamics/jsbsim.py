"""One aircraft flown by JSBSim, following a law's heading-rate command (docs/dynamics.md).

JSBSim (the flight dynamics model of FlightGear and ArduPilot SITL, ``pip install 'uavdaa[jsbsim]'``)
integrates the aircraft's six-degree-of-freedom rigid-body equations over the WGS84 Earth, with its
aerodynamics, engine and propeller, flight controls and the atmosphere (steady wind and turbulence).
uavdaa drives it with no window and no network: the ``FGFDMExec`` of the aircraft data shipped in the
wheel.

The inner loop, run at every JSBSim frame (``rate_hz``):

- roll: the heading-rate command u of the law becomes the bank of a coordinated turn,
  phi_c = atan(V u / g), clipped to +-``bank_limit_deg``. An aircraft with JSBSim's generic
  ``Autopilot`` system (c172x) holds it with that autopilot in roll-angle mode (its roll-rate limit set
  to ``roll_rate_limit_deg``); any other with our PID on the ailerons:
  aileron = 1.5 (phi_r - phi) + 0.2 int(phi_r - phi) dt - 0.3 p, where phi_r follows phi_c at the roll
  rate limit, and a turn coordinator on the rudder, rudder = -2 beta (rad, normalised commands).
- altitude: ours for every aircraft (c172x's own ``ap/altitude_hold`` loses 30 m in a 30 deg turn):
  theta_c = theta_trim + clip(0.01 (h_c - h) - 0.03 h' + 0.001 int(h_c - h) dt, +-0.17 rad),
  elevator = elevator_trim + 3 (theta - theta_c) + 0.5 q.
- speed: our PI on the throttle for every aircraft, throttle = throttle_trim + 0.1 (V_c - V)
  + 0.02 int(V_c - V) dt (V true airspeed, m/s).

Frames: the scenario's plane is the local East-North plane of the azimuthal equidistant projection
about the scenario's ``origin_lonlat`` (`uavdaa.scenario.importers.geodesy.LocalProjection`), or about
`DEFAULT_ORIGIN` when it has none; headings are counter-clockwise from east there, JSBSim's yaw
clockwise from north. The measured state handed back is the ground track: position, velocity over the
ground (east, north), course atan2(v_n, v_e) and ground speed.
"""
from __future__ import annotations

import math
import os

import numpy as np

from uavdaa.errors import ValidationError
from uavdaa.scenario.flight import EXTRA, G

FT = 0.3048
DEFAULT_ORIGIN = (21.43, 38.37)  # lon, lat (deg): the paper's Messolonghi site, when a scenario has no origin
# our inner loop's gains (normalised surface commands per rad, rad/s, m, m/s; see the module docstring)
ROLL_KP, ROLL_KI, ROLL_KD, RUDDER_K_BETA = 1.5, 0.2, 0.3, 2.0
ALT_KH, ALT_KHDOT, ALT_KI, PITCH_MAX, PITCH_KP, PITCH_KQ = 0.01, 0.03, 0.001, 0.17, 3.0, 0.5
THROTTLE_KP, THROTTLE_KI = 0.1, 0.02


def _jsbsim():
    os.environ.setdefault("JSBSIM_DEBUG", "0")  # no banner on stdout
    try:
        import jsbsim
    except ImportError:
        raise ValidationError(f"JSBSim is not installed ({EXTRA})") from None
    return jsbsim


def _clip(x, lo, hi):
    return lo if x < lo else hi if x > hi else x


class JSBSimAircraft:
    """A JSBSim aircraft in trimmed level flight that follows heading-rate commands.

    Parameters
    ----------
    dynamics : uavdaa.scenario.flight.Dynamics
        The vehicle's configuration (aircraft, rate, altitude, limits).
    position : (2,) array_like
        Start in the scenario's plane (m, east and north).
    heading : float
        Initial heading (rad, counter-clockwise from east): the aircraft's yaw.
    speed : float
        True airspeed to trim at and hold (m/s).
    projection : LocalProjection
        The scenario's plane.
    wind : uavdaa.scenario.flight.Wind or None
        Steady wind and turbulence of JSBSim's atmosphere.
    seed : int
        JSBSim's random seed (its turbulence draws).
    where : str
        Prefix of error messages (``vehicles[1].dynamics``).
    """

    def __init__(self, dynamics, position, heading, speed, projection, wind=None, seed=0, where="dynamics"):
        jsbsim = _jsbsim()
        self.dyn = dynamics
        self.projection = projection
        self.speed_c = float(speed)
        self.bank_limit = math.radians(dynamics.bank_limit_deg)
        self.roll_rate = math.radians(dynamics.roll_rate_limit_deg)
        self.frame_dt = 1.0 / dynamics.rate_hz
        fdm = self.fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
        fdm.set_debug_level(0)
        if not fdm.load_model(dynamics.aircraft):
            raise ValidationError(f"{where}.aircraft: JSBSim could not load {dynamics.aircraft!r}")
        fdm.set_dt(self.frame_dt)
        pm = self._pm = fdm.get_property_manager()
        fdm["simulation/randomseed"] = int(seed) % (2 ** 31 - 1)
        lon, lat = projection.inverse(float(position[0]), float(position[1]))
        fdm["ic/lat-geod-deg"] = float(lat)
        fdm["ic/long-gc-deg"] = float(lon)
        fdm["ic/terrain-elevation-ft"] = 0.0
        fdm["ic/h-agl-ft"] = dynamics.altitude / FT
        we, wn = wind.vector() if wind is not None else (0.0, 0.0)
        if wind is not None and wind.speed > 0.0:
            # JSBSim's initial wind: its magnitude and the direction it blows towards (deg from north)
            fdm["ic/vw-mag-fps"] = wind.speed / FT
            fdm["ic/vw-dir-deg"] = math.degrees(math.atan2(we, wn)) % 360.0
        fdm["ic/psi-true-deg"] = (90.0 - math.degrees(heading)) % 360.0
        # the velocity over the ground of the air velocity along the heading plus the wind: no sideslip
        fdm["ic/vn-fps"] = (self.speed_c * math.sin(heading) + wn) / FT
        fdm["ic/ve-fps"] = (self.speed_c * math.cos(heading) + we) / FT
        fdm["ic/vd-fps"] = 0.0
        if not fdm.run_ic():
            raise ValidationError(f"{where}: JSBSim could not initialise {dynamics.aircraft!r}")
        fdm["propulsion/set-running"] = -1
        fdm["fcs/mixture-cmd-norm"] = 1.0
        try:
            fdm["simulation/do_simple_trim"] = 1
        except jsbsim.TrimFailureError:
            raise ValidationError(f"{where}: JSBSim cannot trim {dynamics.aircraft!r} in level flight at "
                                  f"{self.speed_c:g} m/s and {dynamics.altitude:g} m") from None
        if wind is not None and wind.severity > 0:
            fdm["atmosphere/turb-type"] = 3  # Milspec: Dryden spectrum, MIL-F-8785C intensities
            fdm["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = wind.w20 / FT
            fdm["atmosphere/turbulence/milspec/severity"] = wind.severity
        self.throttle0 = fdm["fcs/throttle-cmd-norm"]
        self.elevator0 = fdm["fcs/elevator-cmd-norm"]
        self.theta0 = fdm["attitude/theta-rad"]
        self.h_c = dynamics.altitude
        node = pm.get_node
        self._n = {k: node(k) for k in (
            "attitude/phi-rad", "attitude/theta-rad", "velocities/p-rad_sec", "velocities/q-rad_sec",
            "velocities/vt-fps", "velocities/h-dot-fps", "position/h-agl-ft", "aero/beta-rad",
            "fcs/throttle-cmd-norm", "fcs/aileron-cmd-norm", "fcs/elevator-cmd-norm", "fcs/rudder-cmd-norm",
            "velocities/v-north-fps", "velocities/v-east-fps", "position/lat-geod-deg", "position/long-gc-deg")}
        # the aircraft's own autopilot: JSBSim's generic roll-angle hold, and an altitude hold
        self.own_roll = pm.hasNode("ap/roll-attitude-mode") and pm.hasNode("navigation/actual-heading-rad")
        # the altitude is ours for every aircraft: c172x's own altitude hold loses 30 m in a 30 deg turn
        self.own_altitude = False
        if self.own_roll:
            fdm["guidance/roll-angle-limit"] = self.bank_limit
            fdm["guidance/roll-rate-limit"] = self.roll_rate
            fdm["guidance/heading-selector-switch"] = 1
            fdm["ap/roll-attitude-mode"] = 1
            fdm["ap/autopilot-roll-on"] = 1
            self._n["nav"] = node("navigation/actual-heading-rad")
            self._n["spec"] = node("guidance/specified-heading-rad")
        self.phi_ref = 0.0
        self.i_roll = self.i_alt = self.i_speed = 0.0
        self.bank_c = 0.0
        self.frames = 0

    @property
    def autopilot(self) -> str:
        """Who holds the bank and the altitude: 'aircraft' (its autopilot) or 'uavdaa' (our loops)."""
        return f"roll: {'aircraft' if self.own_roll else 'uavdaa'}, altitude: " \
               f"{'aircraft' if self.own_altitude else 'uavdaa'}, speed: uavdaa"

    def bank_command(self, heading_rate: float) -> float:
        """phi_c = -atan(V u / g) clipped to the bank limit (rad), V the true airspeed.

        The minus: u > 0 turns counter-clockwise (to the left) in the East-North plane, which is a
        negative bank (left wing down) in JSBSim's body axes.
        """
        V = self._n["velocities/vt-fps"].get_double_value() * FT
        return _clip(-math.atan(V * heading_rate / G), -self.bank_limit, self.bank_limit)

    def step(self, heading_rate: float, frames: int) -> None:
        """Follow ``heading_rate`` (rad/s) for ``frames`` JSBSim frames."""
        n = self._n
        dt = self.frame_dt
        self.bank_c = phi_c = self.bank_command(heading_rate)
        run = self.fdm.run
        for _ in range(frames):
            if self.own_roll:
                n["spec"].set_double_value(n["nav"].get_double_value() + phi_c)
            else:
                step = self.roll_rate * dt
                self.phi_ref += _clip(phi_c - self.phi_ref, -step, step)
                e = self.phi_ref - n["attitude/phi-rad"].get_double_value()
                self.i_roll = _clip(self.i_roll + e * dt, -1.0, 1.0)
                a = ROLL_KP * e + ROLL_KI * self.i_roll - ROLL_KD * n["velocities/p-rad_sec"].get_double_value()
                n["fcs/aileron-cmd-norm"].set_double_value(_clip(a, -1.0, 1.0))
                n["fcs/rudder-cmd-norm"].set_double_value(
                    _clip(-RUDDER_K_BETA * n["aero/beta-rad"].get_double_value(), -1.0, 1.0))
            if not self.own_altitude:
                dh = self.h_c - n["position/h-agl-ft"].get_double_value() * FT
                self.i_alt = _clip(self.i_alt + dh * dt, -100.0, 100.0)
                hdot = n["velocities/h-dot-fps"].get_double_value() * FT
                th_c = self.theta0 + _clip(ALT_KH * dh - ALT_KHDOT * hdot + ALT_KI * self.i_alt, -PITCH_MAX, PITCH_MAX)
                th = n["attitude/theta-rad"].get_double_value()
                el = self.elevator0 + PITCH_KP * (th - th_c) + PITCH_KQ * n["velocities/q-rad_sec"].get_double_value()
                n["fcs/elevator-cmd-norm"].set_double_value(_clip(el, -1.0, 1.0))
            dv = self.speed_c - n["velocities/vt-fps"].get_double_value() * FT
            self.i_speed = _clip(self.i_speed + dv * dt, -20.0, 20.0)
            n["fcs/throttle-cmd-norm"].set_double_value(
                _clip(self.throttle0 + THROTTLE_KP * dv + THROTTLE_KI * self.i_speed, 0.0, 1.0))
            run()
        self.frames += frames

    def measured(self):
        """(position (2,) m, ground velocity (2,) m/s [east, north], course rad, ground speed m/s)."""
        n = self._n
        x, y = self.projection.forward(n["position/long-gc-deg"].get_double_value(),
                                       n["position/lat-geod-deg"].get_double_value())
        ve = n["velocities/v-east-fps"].get_double_value() * FT
        vn = n["velocities/v-north-fps"].get_double_value() * FT
        return np.array([float(x), float(y)]), np.array([ve, vn]), math.atan2(vn, ve), math.hypot(ve, vn)

    def turn_rate(self) -> float:
        """The turn rate the law is given (rad/s, counter-clockwise positive: ENU): the measured yaw rate,
        or with the dynamics' ``turn_rate`` 'bank' the coordinated turn rate of the measured bank,
        -g tan(bank) / V (V the true airspeed; a right bank, positive in JSBSim, turns clockwise)."""
        if self.dyn.turn_rate == "bank":
            n = self._n
            V = n["velocities/vt-fps"].get_double_value() * FT
            return -G * math.tan(n["attitude/phi-rad"].get_double_value()) / V
        return -float(self.fdm["velocities/psidot-rad_sec"])

    def telemetry(self) -> dict:
        """Altitude (m), true airspeed (m/s), bank and its command (rad), sideslip (rad), yaw (rad, ENU)."""
        f = self.fdm
        return {"altitude": f["position/h-agl-ft"] * FT, "airspeed": f["velocities/vt-fps"] * FT,
                "bank": f["attitude/phi-rad"], "bank_command": self.bank_c, "sideslip": f["aero/beta-rad"],
                "yaw": math.pi / 2 - f["attitude/psi-rad"], "yaw_rate": f["velocities/psidot-rad_sec"]}


def roll_in_time(dynamics, speed, horizon=15.0, projection=None):
    """The roll-in of an aircraft's inner loop as a ramp of the turn rate: (T s, lead rad). DGC's
    turn_accel_limit is r_max / T (docs/dynamics.md, "The roll-in").

    Flies the aircraft from trimmed level flight at ``speed`` (m/s, calm air) with the heading-rate
    command r_max = g tan(bank limit) / V held for ``horizon`` s, and measures the course turned
    psi(t) every 0.1 s. Its lag behind the turn at r_max begun at once is L(t) = t - psi(t) / r_max.
    A turn whose rate ramps linearly from 0 to r_max over T s lags by t - t^2 / (2 T) (t <= T), then
    by T / 2: T = 2 max L, the ramp whose lag once rolled in is the aircraft's largest. ``lead`` is
    the most the ramp's heading runs ahead of the aircraft's at any sample (rad; early in the roll,
    where the aircraft's response starts slower than a ramp).
    """
    proj = projection
    if proj is None:
        from uavdaa.scenario.importers.geodesy import LocalProjection

        proj = LocalProjection(*DEFAULT_ORIGIN)
    ac = JSBSimAircraft(dynamics, np.zeros(2), 0.0, float(speed), proj)
    r_max = dynamics.turn_rate_limit(float(speed))
    frames = int(round(dynamics.rate_hz * 0.1))
    n = int(round(horizon / 0.1))
    t = np.arange(1, n + 1) * (frames / dynamics.rate_hz)
    course = np.empty(n)
    for k in range(n):
        ac.step(r_max, frames)
        course[k] = ac.measured()[2]
    psi = np.unwrap(course)
    T = 2.0 * float(np.max(t - psi / r_max))
    ramp = np.where(t <= T, 0.5 * r_max * t * t / T, r_max * (t - 0.5 * T))
    return T, float(max(0.0, np.max(ramp - psi)))
