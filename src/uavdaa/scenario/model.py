"""The scenario format ``uavdaa-scenario/1``: typed model and validation.

Every field is checked; a problem raises `ScenarioError` with a one-line message that names the
field by its path (``vehicles[1].speed: must be positive, got -3``). See docs/scenario-format.md.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from uavdaa.errors import ValidationError
from uavdaa.geometry.polygon import point_in_polygon, polygon_is_simple
from uavdaa.guidance.registry import SCRIPTED, is_law_name, law_names
from uavdaa.scenario.flight import Dynamics, Wind, check_frames, parse_dynamics, parse_wind, wind_to_dict
from uavdaa.scenario.zonepolicy import ZonesPolicy, applies_at, blocks, parse_applicability, parse_datetime, parse_policy

FORMAT = "uavdaa-scenario/1"
SEES = ("all", "obstacles", "none")
FILTERS = ("lowpass", "lowpass-predict", "kalman", "none")
FT = 0.3048
SEPARATION_PRESETS = {"paper": 50.0, "nmac": 500 * FT, "well_clear": 2000 * FT, "do365": 4000 * FT,
                      "do365-noncoop": 2200 * FT}
# the vertical separation (m) a preset sets with it when parameters.h0 is not given: DO-365's well-clear
# volumes are cylinders (the other presets stay 2-D, as they were)
SEPARATION_PRESETS_H0 = {"do365": 450 * FT, "do365-noncoop": 450 * FT}
DEFAULT_CLIMB_RATE = 2.5  # m/s, a vehicle's vertical-speed limits when its scenario gives none
DEFAULT_DESCENT_RATE = 2.5


class ScenarioError(ValidationError):
    """A scenario that cannot be flown; the message names the field and the problem."""


@dataclass(frozen=True)
class SensorParams:
    sigma: float = 50.0
    velocity_sigma: float = 0.0
    filter: str = "lowpass"
    tau: float | None = None
    accel_sigma: float = 0.5
    dropout: float = 0.0
    sigma_z: float = 0.0

    def time_constant(self, dt: float) -> float:
        """Low-pass time constant (s): given, or eq. (25) tau = max(0.01, 0.002 sigma) / dt."""
        if self.tau is not None:
            return float(self.tau)
        return max(0.01, 0.002 * self.sigma) / dt


@dataclass(frozen=True)
class IntentParams:
    """How cooperative vehicles share intent (``parameters.intent``; docs/scenario-format.md).

    ``rate_hz`` broadcasts per second, ``latency_s`` delay from broadcast to reception (s),
    ``loss`` the probability that one receiver misses one broadcast (independent draws);
    ``on_change`` a sender also broadcasts at once when its resolution changes (its resolving
    status, side or defining vehicle) or it becomes squeezed, besides every period (the default:
    docs/algorithm.md, "A squeezed sender says so", measured it). ``aim_error_m`` (m, None: off) makes
    the on-change broadcast also fire when a resolving sender's aim has moved from its latest
    message's by an angle d whose prediction error over one broadcast period, 2 V T sin(d / 2),
    exceeds it; the default 3 m is dgc-coop's ``intent_sigma``, the error its receivers assume of a
    fresh intent (docs/algorithm.md, "A clear sender turning back to its plan", measured it).
    """

    rate_hz: float = 1.0
    latency_s: float = 0.0
    loss: float = 0.0
    on_change: bool = True
    aim_error_m: float | None = 3.0


def default_nmac_radius(R0: float, separation: str | None) -> float:
    """The NMAC radius when none is given: 500 ft under the manned-aircraft presets (well_clear, nmac, do365,
    do365-noncoop), else R0 / 2 (m)."""
    return 500 * FT if separation in ("well_clear", "nmac", "do365", "do365-noncoop") else 0.5 * R0


@dataclass(frozen=True)
class Parameters:
    """The scenario's ``parameters`` (docs/scenario-format.md); defaults are the file's defaults.

    ``nmac_radius`` None means the default, `default_nmac_radius` of ``R0`` and ``separation``, filled
    in at construction (so ``Parameters().nmac_radius`` is 25 m, as a file without it gives).

    Examples
    --------
    >>> Parameters().nmac_radius, Parameters(R0=100.0).nmac_radius
    (25.0, 50.0)
    """

    R0: float = 50.0
    separation: str | None = None
    nmac_radius: float | None = None
    dt: float = 0.1
    K: float = 1.0
    recognition_range_intruder: float = 250.0
    recognition_range_obstacle_factor: float = 3.0
    capture_radius: float = 5.0
    time_limit: float = 400.0
    turn_rate_limit: float | None = None
    side_rule: str = "waypoint"
    altitude: float | None = None
    sensor: SensorParams = field(default_factory=SensorParams)
    wind: Wind | None = None  # None: calm (uavdaa.scenario.flight)
    intent: IntentParams = field(default_factory=IntentParams)
    h0: float | None = None
    altitude_reference: str | None = None
    lookahead_time: float | None = None

    @property
    def is_3d(self) -> bool:
        """Whether the scenario flies in 3-D: a vertical separation ``h0`` (m) is set."""
        return self.h0 is not None

    def __post_init__(self):
        if self.nmac_radius is None:
            object.__setattr__(self, "nmac_radius", default_nmac_radius(self.R0, self.separation))


@dataclass(frozen=True)
class Trajectory:
    t: np.ndarray
    xy: np.ndarray
    sigma_xy: np.ndarray | None = None
    z: np.ndarray | None = None
    sigma_z: np.ndarray | None = None

    def at_z(self, time: float, default: float = 0.0):
        """Altitude (m), vertical speed (m/s) and vertical sigma (m, or None) at ``time``, linearly
        interpolated like `at`; a track without ``z`` flies level at ``default``."""
        if self.z is None:
            return float(default), 0.0, None
        t = self.t
        tt = min(max(time, t[0]), t[-1])
        i = min(max(int(np.searchsorted(t, tt, side="right")) - 1, 0), len(t) - 2)
        h = t[i + 1] - t[i]
        w = (tt - t[i]) / h
        z = self.z[i] + w * (self.z[i + 1] - self.z[i])
        sig = None
        if self.sigma_z is not None:
            sig = float(self.sigma_z[i] + w * (self.sigma_z[i + 1] - self.sigma_z[i]))
        return float(z), float((self.z[i + 1] - self.z[i]) / h), sig

    def at(self, time: float):
        """Position, velocity and sigma (or None) at ``time`` by linear interpolation."""
        t, xy = self.t, self.xy
        tt = min(max(time, t[0]), t[-1])
        i = int(np.searchsorted(t, tt, side="right")) - 1
        i = min(max(i, 0), len(t) - 2)
        h = t[i + 1] - t[i]
        w = (tt - t[i]) / h
        pos = xy[i] + w * (xy[i + 1] - xy[i])
        vel = (xy[i + 1] - xy[i]) / h
        sig = None
        if self.sigma_xy is not None:
            sig = self.sigma_xy[i] + w * (self.sigma_xy[i + 1] - self.sigma_xy[i])
        return pos, vel, sig


@dataclass(frozen=True)
class Vehicle:
    id: str
    start: np.ndarray
    goal: np.ndarray
    speed: float
    guidance: str = "dgc"
    sees: str = "all"
    heading: float | None = None
    trajectory: Trajectory | None = None
    dynamics: Dynamics | None = None  # None: the unicycle (uavdaa.scenario.flight)
    altitude: float | None = None  # start altitude (m); None: not given (0 m in a 3-D run)
    goal_altitude: float | None = None  # None: hold the start altitude
    climb_rate: float = DEFAULT_CLIMB_RATE  # vertical-speed limits (m/s, both >= 0)
    descent_rate: float = DEFAULT_DESCENT_RATE

    @property
    def start_altitude(self) -> float:
        """The altitude at t = 0 (m): ``altitude_m``, a track's first ``z``, else 0."""
        if self.altitude is not None:
            return float(self.altitude)
        if self.trajectory is not None and self.trajectory.z is not None:
            return float(self.trajectory.z[0])
        return 0.0

    @property
    def target_altitude(self) -> float:
        """The altitude the vehicle flies to (m): ``goal_altitude_m``, else its start altitude."""
        return float(self.goal_altitude) if self.goal_altitude is not None else self.start_altitude
    cooperative: bool = False  # broadcasts its intent (parameters.intent) and reads the others'
    departure: float = 0.0  # s: enters the airspace at this time (0: at the start)


@dataclass(frozen=True)
class Obstacle:
    name: str
    vertices: np.ndarray
    restriction: str | None = None
    lower_limit_m: float | None = None
    upper_limit_m: float | None = None
    vertical_reference: str | None = None
    source: str | None = None
    identifier: str | None = None
    applicability: list | None = None  # as in the file: see uavdaa.scenario.zonepolicy


@dataclass(frozen=True)
class Scenario:
    """A validated scenario.

    ``obstacles`` are the polygons that block (what the simulator flies around); ``informative`` the
    zones kept for information only: their restriction does not block under ``zones_policy``, or their
    applicability does not hold at ``start_time`` (`uavdaa.scenario.zonepolicy`).
    """

    name: str
    vehicles: tuple
    obstacles: tuple = ()
    parameters: Parameters = field(default_factory=Parameters)
    about: str = ""
    origin_lonlat: tuple | None = None
    raw: dict | None = field(default=None, compare=False, repr=False)
    informative: tuple = ()
    start_time: str | None = None
    zones_policy: ZonesPolicy = field(default_factory=ZonesPolicy)

    @property
    def ownship(self) -> Vehicle:
        return self.vehicles[0]

    def with_vehicles(self, vehicles) -> "Scenario":
        return replace(self, vehicles=tuple(vehicles))

    def to_dict(self) -> dict:
        """The scenario as a plain dict in the file format."""
        return scenario_to_dict(self)


# ---------------------------------------------------------------- validation helpers
def _fail(path, msg):
    raise ScenarioError(f"{path}: {msg}")


def _check_keys(d, path, allowed, required=()):
    if not isinstance(d, dict):
        _fail(path, f"expected an object, got {type(d).__name__}")
    unknown = [k for k in d if k not in allowed]
    if unknown:
        _fail(f"{path}.{unknown[0]}" if path else unknown[0], f"unknown key (known: {', '.join(allowed)})")
    for k in required:
        if k not in d:
            _fail(f"{path}.{k}" if path else k, "missing")


def _number(v, path, *, positive=False, nonneg=False, allow_none=False, maximum=1e9, minimum_positive=0.0):
    if v is None and allow_none:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        _fail(path, f"expected a number, got {v!r}")
    try:
        x = float(v)
    except OverflowError:
        _fail(path, f"number too large: {v!r}")
    if not math.isfinite(x):
        _fail(path, f"must be finite, got {v!r}")
    if positive and not x > 0:
        _fail(path, f"must be positive, got {v!r}")
    if nonneg and not x >= 0:
        _fail(path, f"must be non-negative, got {v!r}")
    if abs(x) > maximum:
        _fail(path, f"{v!r} is out of range (at most {maximum:g} in magnitude)")
    if positive and x < minimum_positive:
        _fail(path, f"{v!r} is too small (at least {minimum_positive:g})")
    return x


def _probability(v, path):
    x = _number(v, path, nonneg=True)
    if x >= 1.0:
        _fail(path, f"must be a probability below 1, got {v!r}")
    return x


def _string(v, path, choices=None, allow_none=False):
    if v is None and allow_none:
        return None
    if not isinstance(v, str) or not v:
        _fail(path, f"expected a non-empty string, got {v!r}")
    if choices is not None and v not in choices:
        _fail(path, f"must be one of {', '.join(choices)}, got {v!r}")
    return v


def _point(v, path):
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        _fail(path, f"expected [x, y], got {v!r}")
    return np.array([_number(v[0], f"{path}[0]", maximum=1e7), _number(v[1], f"{path}[1]", maximum=1e7)])


def _points(v, path, min_len=1):
    if not isinstance(v, (list, tuple)):
        _fail(path, f"expected a list of [x, y], got {type(v).__name__}")
    if len(v) < min_len:
        _fail(path, f"needs at least {min_len} points, got {len(v)}")
    return np.array([_point(p, f"{path}[{i}]") for i, p in enumerate(v)]).reshape(-1, 2)


def _sensor(d, path):
    allowed = ("sigma", "velocity_sigma", "filter", "tau", "accel_sigma", "dropout", "sigma_z")
    _check_keys(d, path, allowed)
    return SensorParams(
        sigma=_number(d.get("sigma", 50.0), f"{path}.sigma", nonneg=True, maximum=1e6),
        velocity_sigma=_number(d.get("velocity_sigma", 0.0), f"{path}.velocity_sigma", nonneg=True, maximum=1e4),
        filter=_string(d.get("filter", "lowpass"), f"{path}.filter", FILTERS),
        tau=_number(d.get("tau"), f"{path}.tau", positive=True, allow_none=True),
        accel_sigma=_number(d.get("accel_sigma", 0.5), f"{path}.accel_sigma", nonneg=True),
        dropout=_probability(d.get("dropout", 0.0), f"{path}.dropout"),
        sigma_z=_number(d.get("sigma_z", 0.0), f"{path}.sigma_z", nonneg=True, maximum=1e6),
    )


def _intent(d, path):
    _check_keys(d, path, ("rate_hz", "latency_s", "loss", "on_change", "aim_error_m"))
    on_change = d.get("on_change", True)
    if not isinstance(on_change, bool):
        _fail(f"{path}.on_change", f"expected true or false, got {on_change!r}")
    return IntentParams(
        on_change=on_change,
        rate_hz=_number(d.get("rate_hz", 1.0), f"{path}.rate_hz", positive=True, maximum=1e3, minimum_positive=1e-6),
        latency_s=_number(d.get("latency_s", 0.0), f"{path}.latency_s", nonneg=True, maximum=1e4),
        loss=_probability(d.get("loss", 0.0), f"{path}.loss"),
        aim_error_m=_number(d.get("aim_error_m", IntentParams.aim_error_m), f"{path}.aim_error_m", nonneg=True,
                            allow_none=True, maximum=1e6),
    )


def _parameters(d, path="parameters"):
    allowed = ("R0", "separation", "nmac_radius", "dt", "K", "recognition_range_intruder",
               "recognition_range_obstacle_factor", "capture_radius", "time_limit", "turn_rate_limit",
               "side_rule", "altitude", "sensor", "wind", "h0", "altitude_reference", "lookahead_time", "intent")
    _check_keys(d, path, allowed)
    sep = _string(d.get("separation"), f"{path}.separation", tuple(SEPARATION_PRESETS), allow_none=True)
    R0 = d.get("R0")
    R0 = _number(R0, f"{path}.R0", positive=True, maximum=1e6) if R0 is not None else (SEPARATION_PRESETS[sep] if sep else 50.0)
    p = Parameters(
        R0=R0,
        separation=sep,
        nmac_radius=_number(d.get("nmac_radius"), f"{path}.nmac_radius", positive=True, maximum=1e6, allow_none=True),
        dt=_number(d.get("dt", 0.1), f"{path}.dt", positive=True, maximum=1e4, minimum_positive=1e-6),
        K=_number(d.get("K", 1.0), f"{path}.K", positive=True, maximum=1e3),
        recognition_range_intruder=_number(d.get("recognition_range_intruder", 250.0), f"{path}.recognition_range_intruder", positive=True),
        recognition_range_obstacle_factor=_number(d.get("recognition_range_obstacle_factor", 3.0), f"{path}.recognition_range_obstacle_factor", positive=True),
        capture_radius=_number(d.get("capture_radius", 5.0), f"{path}.capture_radius", positive=True),
        time_limit=_number(d.get("time_limit", 400.0), f"{path}.time_limit", positive=True, maximum=1e7),
        turn_rate_limit=_number(d.get("turn_rate_limit"), f"{path}.turn_rate_limit", positive=True, allow_none=True, maximum=1e3),
        side_rule=_string(d.get("side_rule", "waypoint"), f"{path}.side_rule", ("waypoint", "heading")),
        altitude=_number(d.get("altitude"), f"{path}.altitude", allow_none=True),
        sensor=_sensor(d.get("sensor", {}), f"{path}.sensor"),
        wind=parse_wind(d.get("wind"), f"{path}.wind", _number),
        h0=_h0(d, sep, path),
        altitude_reference=_string(d.get("altitude_reference"), f"{path}.altitude_reference", allow_none=True),
        lookahead_time=_number(d.get("lookahead_time"), f"{path}.lookahead_time", positive=True, allow_none=True,
                               maximum=1e5),
        intent=_intent(d.get("intent", {}), f"{path}.intent"),
    )
    if p.dt > p.time_limit:
        _fail(f"{path}.dt", f"step {p.dt} s is longer than the time limit {p.time_limit} s")
    if p.time_limit / p.dt > 5e6:
        _fail(f"{path}.time_limit", f"{p.time_limit / p.dt:.3g} steps is too many (at most 5e6)")
    return p


def _h0(d, sep, path):
    """``h0`` (m): given, else the preset's vertical separation, else None (2-D)."""
    if d.get("h0") is not None:
        return _number(d["h0"], f"{path}.h0", positive=True, maximum=1e5)
    return SEPARATION_PRESETS_H0.get(sep)


def _obstacle(d, path):
    allowed = ("name", "vertices", "restriction", "lower_limit_m", "upper_limit_m", "vertical_reference", "source",
               "identifier", "applicability")
    _check_keys(d, path, allowed, required=("name", "vertices"))
    name = _string(d["name"], f"{path}.name")
    v = _points(d["vertices"], f"{path}.vertices", min_len=3)
    if len(v) > 3 and np.array_equal(v[0], v[-1]):
        v = v[:-1]  # a repeated closing vertex
    distinct = np.unique(v, axis=0)
    if len(distinct) < 3:
        _fail(f"{path}.vertices", f"needs at least 3 distinct vertices, got {len(distinct)}")
    if not polygon_is_simple(v):
        _fail(f"{path}.vertices", f"polygon '{name}' is self-intersecting or has repeated or collinear-folded vertices")
    area2 = float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))
    if area2 == 0.0:
        _fail(f"{path}.vertices", f"polygon '{name}' has zero area")
    if area2 < 0:
        v = v[::-1].copy()  # counter-clockwise inside the library
    lo = _number(d.get("lower_limit_m"), f"{path}.lower_limit_m", allow_none=True)
    hi = _number(d.get("upper_limit_m"), f"{path}.upper_limit_m", allow_none=True)
    if lo is not None and hi is not None and hi < lo:
        _fail(f"{path}.upper_limit_m", f"upper limit {hi} is below the lower limit {lo}")
    return Obstacle(
        name=name, vertices=v,
        restriction=_string(d.get("restriction"), f"{path}.restriction", allow_none=True),
        lower_limit_m=lo, upper_limit_m=hi,
        vertical_reference=_string(d.get("vertical_reference"), f"{path}.vertical_reference", allow_none=True),
        source=_string(d.get("source"), f"{path}.source", allow_none=True),
        identifier=_string(d.get("identifier"), f"{path}.identifier", allow_none=True),
        applicability=_applicability(d.get("applicability"), f"{path}.applicability"),
    )


def _applicability(v, path):
    parse_applicability(v, path)  # validated here, evaluated against the start time by the scenario
    return copy.deepcopy(v)


def _trajectory(d, path):
    _check_keys(d, path, ("t", "xy", "sigma_xy", "z", "sigma_z"), required=("t", "xy"))
    t = d["t"]
    if not isinstance(t, (list, tuple)) or len(t) < 2:
        _fail(f"{path}.t", "needs at least two times")
    t = np.array([_number(x, f"{path}.t[{i}]") for i, x in enumerate(t)])
    if np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0)) + 1
        _fail(f"{path}.t[{i}]", "times must increase strictly")
    xy = _points(d["xy"], f"{path}.xy", min_len=2)
    if len(xy) != len(t):
        _fail(f"{path}.xy", f"has {len(xy)} points for {len(t)} times")
    sig = None
    if d.get("sigma_xy") is not None:
        sig = _points(d["sigma_xy"], f"{path}.sigma_xy", min_len=2)
        if len(sig) != len(t):
            _fail(f"{path}.sigma_xy", f"has {len(sig)} rows for {len(t)} times")
        if np.any(sig < 0):
            _fail(f"{path}.sigma_xy", "standard deviations must be non-negative")
    if t[0] < 0:
        _fail(f"{path}.t[0]", f"times are seconds from the scenario's start and may not be negative, got {t[0]}")
    z = _series(d.get("z"), f"{path}.z", len(t))
    sig_z = _series(d.get("sigma_z"), f"{path}.sigma_z", len(t), nonneg=True)
    if sig_z is not None and z is None:
        _fail(f"{path}.sigma_z", "given without z (altitudes)")
    return Trajectory(t=t, xy=xy, sigma_xy=sig, z=z, sigma_z=sig_z)


def _series(v, path, n, nonneg=False):
    """An optional list of ``n`` numbers (one per trajectory time) as an array, or None."""
    if v is None:
        return None
    if not isinstance(v, (list, tuple)):
        _fail(path, f"expected a list of numbers, got {type(v).__name__}")
    if len(v) != n:
        _fail(path, f"has {len(v)} values for {n} times")
    return np.array([_number(x, f"{path}[{i}]", nonneg=nonneg, maximum=1e6) for i, x in enumerate(v)])


def _vertical_speed(v, path):
    """``vertical_speed``: {"climb": m/s, "descent": m/s}, both >= 0 (defaults 2.5 m/s)."""
    if v is None:
        return DEFAULT_CLIMB_RATE, DEFAULT_DESCENT_RATE
    _check_keys(v, path, ("climb", "descent"))
    return (_number(v.get("climb", DEFAULT_CLIMB_RATE), f"{path}.climb", nonneg=True, maximum=1e3),
            _number(v.get("descent", DEFAULT_DESCENT_RATE), f"{path}.descent", nonneg=True, maximum=1e3))


def _vehicle(d, path):
    allowed = ("id", "start", "goal", "speed", "heading_deg", "guidance", "sees", "trajectory", "dynamics",
               "altitude_m", "goal_altitude_m", "vertical_speed", "cooperative", "departure")
    _check_keys(d, path, allowed, required=("id",))
    vid = _string(d["id"], f"{path}.id")
    guidance = _string(d.get("guidance", "dgc"), f"{path}.guidance")
    if guidance != SCRIPTED and not is_law_name(guidance):
        _fail(f"{path}.guidance", f"must be one of {', '.join(law_names() + [SCRIPTED])}, got {guidance!r}")
    traj = None
    if guidance == "scripted":
        if "trajectory" not in d:
            _fail(f"{path}.trajectory", "missing (a scripted vehicle flies a recorded trajectory)")
        traj = _trajectory(d["trajectory"], f"{path}.trajectory")
        start = traj.xy[0] if "start" not in d else _point(d["start"], f"{path}.start")
        goal = traj.xy[-1] if "goal" not in d else _point(d["goal"], f"{path}.goal")
        seg = np.hypot(*np.diff(traj.xy, axis=0).T)
        dflt = float(seg.sum() / (traj.t[-1] - traj.t[0]))
        speed = _number(d.get("speed", dflt), f"{path}.speed", nonneg=True, maximum=1e4)
    else:
        if "trajectory" in d:
            _fail(f"{path}.trajectory", f"only a 'scripted' vehicle has a trajectory (guidance is '{guidance}')")
        for k in ("start", "goal", "speed"):
            if k not in d:
                _fail(f"{path}.{k}", "missing")
        start = _point(d["start"], f"{path}.start")
        goal = _point(d["goal"], f"{path}.goal")
        speed = _number(d["speed"], f"{path}.speed", positive=True, maximum=1e4, minimum_positive=1e-3)
    hd = _number(d.get("heading_deg"), f"{path}.heading_deg", allow_none=True)
    dyn = parse_dynamics(d.get("dynamics"), f"{path}.dynamics", _number)
    if dyn is not None and traj is not None:
        _fail(f"{path}.dynamics", "a scripted vehicle flies its recorded trajectory and has no dynamics")
    alt = _number(d.get("altitude_m"), f"{path}.altitude_m", allow_none=True, maximum=1e5)
    goal_alt = _number(d.get("goal_altitude_m"), f"{path}.goal_altitude_m", allow_none=True, maximum=1e5)
    if guidance == SCRIPTED:
        for k in ("goal_altitude_m", "vertical_speed"):
            if d.get(k) is not None:
                _fail(f"{path}.{k}", "a 'scripted' vehicle flies its trajectory's z (give trajectory.z instead)")
        if alt is not None and traj.z is not None:
            _fail(f"{path}.altitude_m", "given with trajectory.z (the track's first z is its start altitude)")
    climb, descent = _vertical_speed(d.get("vertical_speed"), f"{path}.vertical_speed")
    coop = d.get("cooperative", False)
    if not isinstance(coop, bool):
        _fail(f"{path}.cooperative", f"expected true or false, got {coop!r}")
    departure = _number(d.get("departure", 0.0), f"{path}.departure", nonneg=True, maximum=1e7)
    if departure > 0 and traj is not None:
        _fail(f"{path}.departure", "a scripted vehicle enters at its trajectory's first time, not at a departure")
    if coop and traj is not None:
        _fail(f"{path}.cooperative", "a scripted vehicle flies a recorded track and shares no intent")
    return Vehicle(
        id=vid, start=start, goal=goal, speed=speed, guidance=guidance,
        sees=_string(d.get("sees", "all"), f"{path}.sees", SEES),
        heading=math.radians(hd) if hd is not None else None, trajectory=traj, dynamics=dyn,
        altitude=alt, goal_altitude=goal_alt, climb_rate=climb, descent_rate=descent, cooperative=coop,
        departure=departure,
    )


def scenario_from_dict(d: Any, *, where: str = "") -> Scenario:
    """Validate a scenario dict and return the typed `Scenario`.

    ``where`` (a file name) prefixes error messages.
    """
    try:
        return _scenario_from_dict(d)
    except ValidationError as e:  # ScenarioError, or the zone policy's checks
        if where:
            raise ScenarioError(f"{where}: {e}") from None
        if not isinstance(e, ScenarioError):
            raise ScenarioError(str(e)) from None
        raise


def _scenario_from_dict(d):
    allowed = ("format", "name", "about", "origin_lonlat", "start_time", "zones_policy", "parameters", "obstacles",
               "vehicles")
    if not isinstance(d, dict):
        raise ScenarioError(f"expected a scenario object at the top level, got {type(d).__name__}")
    _check_keys(d, "", allowed, required=("format", "name", "vehicles"))
    if d["format"] != FORMAT:
        _fail("format", f"must be {FORMAT!r}, got {d['format']!r}")
    name = _string(d["name"], "name")
    about = d.get("about", "")
    if not isinstance(about, str):
        _fail("about", "expected a string")
    origin = d.get("origin_lonlat")
    if origin is not None:
        o = _point(origin, "origin_lonlat")
        if not (-180 <= o[0] <= 180 and -90 <= o[1] <= 90):
            _fail("origin_lonlat", f"not a longitude/latitude pair: {origin!r}")
        origin = (float(o[0]), float(o[1]))
    params = _parameters(d.get("parameters", {}))
    obs_raw = d.get("obstacles", [])
    if not isinstance(obs_raw, list):
        _fail("obstacles", "expected a list")
    every = tuple(_obstacle(o, f"obstacles[{i}]") for i, o in enumerate(obs_raw))
    start_time = d.get("start_time")
    t0 = parse_datetime(start_time, "start_time") if start_time is not None else None
    policy = parse_policy(d.get("zones_policy"))
    active = [blocks(o.restriction, o.identifier, o.name, policy)
              and applies_at(parse_applicability(o.applicability, "applicability"), t0) for o in every]
    obstacles = tuple(o for o, a in zip(every, active) if a)
    informative = tuple(o for o, a in zip(every, active) if not a)
    veh_raw = d["vehicles"]
    if not isinstance(veh_raw, list) or not veh_raw:
        _fail("vehicles", "expected a non-empty list (the first vehicle is the ownship)")
    vehicles = tuple(_vehicle(v, f"vehicles[{i}]") for i, v in enumerate(veh_raw))
    for i, v in enumerate(vehicles):
        if v.dynamics is not None:
            check_frames(v.dynamics, params.dt, f"vehicles[{i}].dynamics")
    ids = set()
    for i, v in enumerate(vehicles):
        if v.id in ids:
            _fail(f"vehicles[{i}].id", f"duplicate id {v.id!r}")
        ids.add(v.id)
    if vehicles[0].guidance == "scripted":
        _fail("vehicles[0].guidance", "the ownship cannot be scripted")
    if vehicles[0].departure > 0:
        _fail("vehicles[0].departure", "the ownship is in the air at the start (its metrics are timed from 0)")
    # starts and goals inside obstacles
    for i, v in enumerate(vehicles):
        for key, pt in (("start", v.start), ("goal", v.goal)):
            if v.guidance == "scripted":
                continue
            for o in obstacles:
                if point_in_polygon(pt, o.vertices):
                    _fail(f"vehicles[{i}].{key}", f"{pt.tolist()} is inside obstacle '{o.name}'")
    seen = {}
    for i, v in enumerate(vehicles):
        if v.guidance == "scripted":
            continue
        key = (float(v.start[0]), float(v.start[1]))
        if key in seen:
            j = seen[key]
            _fail(f"vehicles[{i}].start", f"same start as vehicles[{j}] ('{vehicles[j].id}')")
        seen[key] = i
    return Scenario(name=name, vehicles=vehicles, obstacles=obstacles, parameters=params, about=about,
                    origin_lonlat=origin, raw=copy.deepcopy(d), informative=informative,
                    start_time=start_time, zones_policy=policy)


def scenario_to_dict(s: Scenario) -> dict:
    """Serialise a `Scenario` back into the file format."""
    p = s.parameters
    sensor = dict(sigma=p.sensor.sigma, velocity_sigma=p.sensor.velocity_sigma, filter=p.sensor.filter,
                  tau=p.sensor.tau, accel_sigma=p.sensor.accel_sigma, dropout=p.sensor.dropout)
    if p.sensor.sigma_z != 0.0:
        sensor["sigma_z"] = p.sensor.sigma_z
    params = dict(R0=p.R0, separation=p.separation, nmac_radius=p.nmac_radius, dt=p.dt, K=p.K,
                  recognition_range_intruder=p.recognition_range_intruder,
                  recognition_range_obstacle_factor=p.recognition_range_obstacle_factor,
                  capture_radius=p.capture_radius, time_limit=p.time_limit, turn_rate_limit=p.turn_rate_limit,
                  side_rule=p.side_rule, altitude=p.altitude, sensor=sensor)
    if p.wind is not None:
        params["wind"] = wind_to_dict(p.wind)
    if p.h0 is not None:  # a 2-D scenario's dict stays as it was
        params["h0"] = p.h0
    if p.altitude_reference is not None:
        params["altitude_reference"] = p.altitude_reference
    if p.lookahead_time is not None:
        params["lookahead_time"] = p.lookahead_time
    if p.intent != IntentParams():  # written only when set, so a scenario without it reads back unchanged
        params["intent"] = dict(rate_hz=p.intent.rate_hz, latency_s=p.intent.latency_s, loss=p.intent.loss)
        if p.intent.on_change != IntentParams.on_change:
            params["intent"]["on_change"] = p.intent.on_change
        if p.intent.aim_error_m != IntentParams.aim_error_m:
            params["intent"]["aim_error_m"] = p.intent.aim_error_m
    obstacles = []
    for o in s.obstacles + s.informative:  # the blocking ones first; the policy sorts them again on reading
        od = {"name": o.name, "vertices": o.vertices.tolist()}
        for k in ("restriction", "lower_limit_m", "upper_limit_m", "vertical_reference", "source", "identifier",
                  "applicability"):
            if getattr(o, k) is not None:
                od[k] = getattr(o, k)
        obstacles.append(od)
    vehicles = []
    for v in s.vehicles:
        vd = {"id": v.id, "guidance": v.guidance, "sees": v.sees}
        if v.trajectory is not None:
            td = {"t": v.trajectory.t.tolist(), "xy": v.trajectory.xy.tolist()}
            if v.trajectory.sigma_xy is not None:
                td["sigma_xy"] = v.trajectory.sigma_xy.tolist()
            for k in ("z", "sigma_z"):
                if getattr(v.trajectory, k) is not None:
                    td[k] = getattr(v.trajectory, k).tolist()
            vd["trajectory"] = td
        else:
            vd.update(start=v.start.tolist(), goal=v.goal.tolist(), speed=v.speed)
            if v.heading is not None:
                vd["heading_deg"] = math.degrees(v.heading)
            if v.dynamics is not None:
                vd["dynamics"] = v.dynamics.to_dict()
            if v.goal_altitude is not None:
                vd["goal_altitude_m"] = v.goal_altitude
            if (v.climb_rate, v.descent_rate) != (DEFAULT_CLIMB_RATE, DEFAULT_DESCENT_RATE):
                vd["vertical_speed"] = {"climb": v.climb_rate, "descent": v.descent_rate}
        if v.altitude is not None:
            vd["altitude_m"] = v.altitude
        if v.cooperative:
            vd["cooperative"] = True
        if v.departure > 0:
            vd["departure"] = v.departure
        vehicles.append(vd)
    d = {"format": FORMAT, "name": s.name}
    if s.about:
        d["about"] = s.about
    if s.origin_lonlat is not None:
        d["origin_lonlat"] = list(s.origin_lonlat)
    if s.start_time is not None:
        d["start_time"] = s.start_time
    if s.zones_policy != ZonesPolicy():
        d["zones_policy"] = s.zones_policy.to_dict()
    d.update(parameters=params, obstacles=obstacles, vehicles=vehicles)
    return d
