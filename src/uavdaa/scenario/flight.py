"""A vehicle's flight dynamics and the scenario's wind: the ``dynamics`` and ``wind`` keys, typed and checked.

``vehicles[i].dynamics`` is ``"unicycle"`` (the default: x' = V cos phi, y' = V sin phi, phi' = u) or
``{"model": "jsbsim", "aircraft": "c172x", ...}``, an aircraft of JSBSim's flight dynamics model
(`uavdaa.dynamics`, the optional extra ``uavdaa[jsbsim]``). ``parameters.wind`` is
``{speed, direction_deg, turbulence}``. See docs/scenario-format.md and docs/dynamics.md.

The only I/O here is the listing of the aircraft folder of the installed ``jsbsim`` package, to name
an unknown aircraft in the error.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavdaa.errors import ValidationError

G = 9.80665  # standard gravity (m/s^2)
# MIL-F-8785C's turbulence categories: (wind speed at 20 ft in kt, probability-of-exceedance curve index
# of JSBSim's Milspec model: 3 is 1e-2, 4 is 1e-3, 6 is 1e-5)
TURBULENCE = {"none": (0.0, 0), "light": (15.0, 3), "moderate": (30.0, 4), "severe": (45.0, 6)}
KT = 1852.0 / 3600.0
EXTRA = "pip install 'uavdaa[jsbsim]'"


@dataclass(frozen=True)
class Wind:
    """The scenario's wind.

    ``speed`` (m/s) blows from ``direction_deg`` (degrees clockwise from north, the meteorological
    convention: 270 is a west wind, blowing towards the east). ``turbulence`` is JSBSim's Milspec
    (Dryden) model: ``severity`` the probability-of-exceedance curve index (0 none ... 7) and
    ``w20`` the wind at 20 ft (m/s) of its low-altitude intensities.

    Examples
    --------
    >>> Wind(speed=10.0, direction_deg=270.0).vector().round(9).tolist()  # from the west: towards +x
    [10.0, 0.0]
    """

    speed: float = 0.0
    direction_deg: float = 0.0
    turbulence: str | float = "none"
    severity: int = 0
    w20: float = 0.0

    def vector(self) -> np.ndarray:
        """The air's velocity over the ground in the scenario's plane: [east, north] (m/s)."""
        d = math.radians(self.direction_deg)
        return np.array([-self.speed * math.sin(d), -self.speed * math.cos(d)])


@dataclass(frozen=True)
class Dynamics:
    """A JSBSim vehicle's configuration (``vehicles[i].dynamics``); None on a vehicle is the unicycle.

    ``aircraft`` a model of the installed ``jsbsim`` package, ``rate_hz`` JSBSim's rate (Hz; a whole
    number of frames per law step), ``altitude`` (m above the ground, which is at sea level),
    ``bank_limit_deg`` and ``roll_rate_limit_deg`` (deg, deg/s) the inner loop's limits, and
    ``law_knows_limit``: the law is given ``turn_rate_limit`` = g tan(bank limit) / V unless the
    scenario gives one. ``turn_rate`` is the own turn rate the law is given (``OwnState.turn_rate``):
    'yaw' the measured yaw rate, 'bank' the coordinated turn rate of the measured bank,
    g tan(bank) / V (V the true airspeed), which turbulence does not shake as it does the yaw rate.
    """

    model: str = "jsbsim"
    aircraft: str = "c172x"
    rate_hz: float = 120.0
    altitude: float = 300.0
    bank_limit_deg: float = 30.0
    roll_rate_limit_deg: float = 10.0
    law_knows_limit: bool = True
    turn_rate: str = "yaw"

    def turn_rate_limit(self, speed: float) -> float:
        """r_max = g tan(bank limit) / V (rad/s) of a coordinated turn at airspeed ``speed`` (m/s)."""
        return coordinated_turn_rate(math.radians(self.bank_limit_deg), speed)

    def to_dict(self) -> dict:
        d = {"model": self.model, "aircraft": self.aircraft, "rate_hz": self.rate_hz, "altitude": self.altitude,
             "bank_limit_deg": self.bank_limit_deg, "roll_rate_limit_deg": self.roll_rate_limit_deg,
             "law_knows_limit": self.law_knows_limit}
        if self.turn_rate != "yaw":
            d["turn_rate"] = self.turn_rate
        return d


def coordinated_turn_rate(bank: float, speed: float) -> float:
    """Heading rate (rad/s) of a level coordinated turn at bank ``bank`` (rad) and airspeed ``speed`` (m/s).

    Examples
    --------
    >>> round(coordinated_turn_rate(math.radians(30.0), 40.0), 6)
    0.141547
    """
    return G * math.tan(bank) / speed


def aircraft_names() -> list:
    """The aircraft of the installed ``jsbsim`` package; a `ValidationError` naming the extra if it is absent."""
    try:
        import jsbsim
    except ImportError:
        raise ValidationError(f"JSBSim is not installed ({EXTRA})") from None
    import os

    root = os.path.join(jsbsim.get_default_root_dir(), "aircraft")
    return sorted(a for a in os.listdir(root) if os.path.isfile(os.path.join(root, a, a + ".xml")))


def parse_dynamics(v, path, number):
    """``vehicles[i].dynamics`` -> None (unicycle) or `Dynamics`; ``number(value, path, **checks)`` checks numbers."""
    if v is None or v == "unicycle":
        return None
    if isinstance(v, str):
        raise ValidationError(f"{path}: must be 'unicycle' or an object with model 'jsbsim', got {v!r}")
    if not isinstance(v, dict):
        raise ValidationError(f"{path}: expected 'unicycle' or an object, got {type(v).__name__}")
    allowed = ("model", "aircraft", "rate_hz", "altitude", "bank_limit_deg", "roll_rate_limit_deg", "law_knows_limit",
               "turn_rate")
    for k in v:
        if k not in allowed:
            raise ValidationError(f"{path}.{k}: unknown key (known: {', '.join(allowed)})")
    model = v.get("model")
    if model == "unicycle" and len(v) == 1:
        return None
    if model != "jsbsim":
        raise ValidationError(f"{path}.model: must be 'jsbsim' or 'unicycle', got {model!r}")
    d = Dynamics()
    aircraft = v.get("aircraft", d.aircraft)
    if not isinstance(aircraft, str) or not aircraft:
        raise ValidationError(f"{path}.aircraft: expected an aircraft name, got {aircraft!r}")
    try:
        names = aircraft_names()
    except ValidationError as e:
        raise ValidationError(f"{path}: {e}") from None
    if aircraft not in names:
        raise ValidationError(f"{path}.aircraft: {aircraft!r} is not an aircraft of JSBSim (some: "
                              f"{', '.join(a for a in names if a in ('c172x', 'J3Cub', 'c172p', 'pa28', 'c310'))}; "
                              f"all {len(names)} in jsbsim's aircraft folder)")
    knows = v.get("law_knows_limit", True)
    if not isinstance(knows, bool):
        raise ValidationError(f"{path}.law_knows_limit: expected true or false, got {knows!r}")
    rate = v.get("turn_rate", d.turn_rate)
    if rate not in ("yaw", "bank"):
        raise ValidationError(f"{path}.turn_rate: must be 'yaw' or 'bank', got {rate!r}")
    bank = number(v.get("bank_limit_deg", d.bank_limit_deg), f"{path}.bank_limit_deg", positive=True)
    if bank >= 80.0:
        raise ValidationError(f"{path}.bank_limit_deg: must be below 80 deg, got {bank:g}")
    return Dynamics(
        model="jsbsim", aircraft=aircraft,
        rate_hz=number(v.get("rate_hz", d.rate_hz), f"{path}.rate_hz", positive=True, maximum=2000.0,
                       minimum_positive=10.0),
        altitude=number(v.get("altitude", d.altitude), f"{path}.altitude", positive=True, maximum=20000.0,
                        minimum_positive=30.0),
        bank_limit_deg=bank,
        roll_rate_limit_deg=number(v.get("roll_rate_limit_deg", d.roll_rate_limit_deg), f"{path}.roll_rate_limit_deg",
                                   positive=True, maximum=360.0),
        law_knows_limit=knows, turn_rate=rate,
    )


def check_frames(dyn: Dynamics, dt: float, path: str) -> None:
    """JSBSim runs a whole number of frames per law step of ``dt`` (s)."""
    frames = dyn.rate_hz * dt
    if abs(frames - round(frames)) > 1e-6 or round(frames) < 1:
        raise ValidationError(f"{path}.rate_hz: {dyn.rate_hz:g} Hz times the step {dt:g} s is {frames:g} frames; "
                              f"it must be a whole number")


def parse_wind(v, path, number):
    """``parameters.wind`` -> None (calm) or `Wind`."""
    if v is None:
        return None
    if not isinstance(v, dict):
        raise ValidationError(f"{path}: expected an object {{speed, direction_deg, turbulence}}, got {type(v).__name__}")
    for k in v:
        if k not in ("speed", "direction_deg", "turbulence"):
            raise ValidationError(f"{path}.{k}: unknown key (known: speed, direction_deg, turbulence)")
    speed = number(v.get("speed", 0.0), f"{path}.speed", nonneg=True, maximum=100.0)
    direction = number(v.get("direction_deg", 0.0), f"{path}.direction_deg", maximum=360.0)
    turb = v.get("turbulence", "none")
    if isinstance(turb, str):
        if turb not in TURBULENCE:
            raise ValidationError(f"{path}.turbulence: must be one of {', '.join(TURBULENCE)} or a severity 0-7, "
                                  f"got {turb!r}")
        w20_kt, severity = TURBULENCE[turb]
        w20 = w20_kt * KT
    else:
        x = number(turb, f"{path}.turbulence", nonneg=True, maximum=7.0)
        if x != int(x):
            raise ValidationError(f"{path}.turbulence: a severity is a whole number 0-7, got {turb!r}")
        severity, w20 = int(x), speed
    return Wind(speed=speed, direction_deg=direction, turbulence=turb, severity=severity, w20=w20)


def wind_to_dict(w: Wind) -> dict:
    return {"speed": w.speed, "direction_deg": w.direction_deg, "turbulence": w.turbulence}
