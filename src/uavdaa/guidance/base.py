"""What every guidance law sees and returns.

A law is a stateless strategy: ``reset(own, world, *, rng, forecast) -> memory`` before flight, then
``command(own, world, memory) -> Command`` at every decision. Whatever it must remember between
decisions (the side it committed to, a planned path) travels in ``Command.memory`` and comes back as
the next call's ``memory``; the caller owns it. Every command carries a `DecisionRecord`.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

from uavdaa.geometry.polygon import polygon_radius


@dataclass(frozen=True)
class OwnState:
    """The deciding vehicle: position (m), heading (rad, from +x counter-clockwise), speed (m/s).

    In a 3-D scenario also its ``altitude`` (m), ``vertical_speed`` (m/s, up positive), the
    ``goal_altitude`` (m) it flies to and its vertical-speed limits ``climb_rate`` / ``descent_rate``
    (m/s, >= 0); a 2-D run leaves ``altitude`` None. ``turn_rate`` (rad/s, > 0 left) is the vehicle's
    current turn rate when the simulator knows it: the unicycle's last heading-rate command, a JSBSim
    aircraft's measured yaw rate (docs/dynamics.md); None unknown (read as 0 where a law needs it).
    """

    position: np.ndarray
    heading: float
    speed: float
    goal: np.ndarray
    time: float = 0.0
    altitude: float | None = None
    vertical_speed: float = 0.0
    goal_altitude: float | None = None
    climb_rate: float = 0.0
    descent_rate: float = 0.0
    turn_rate: float | None = None


class PolygonSet:
    """Static polygons packed once for the compiled kernels.

    Parameters
    ----------
    polygons : sequence of (n_j, 2) arrays
        Vertices in metres, either orientation.
    names : sequence of str, optional
    recognition_factor : float
        R_RC,j = factor * r_j (Table 1: 3).
    """

    def __init__(self, polygons=(), names=None, *, recognition_factor: float = 3.0):
        verts = [np.asarray(p, dtype=float).reshape(-1, 2) for p in polygons]
        self.vertices = verts
        self.names = list(names) if names is not None else [f"polygon {j}" for j in range(len(verts))]
        sizes = [len(v) for v in verts]
        self.offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        self.x = np.ascontiguousarray(np.concatenate([v[:, 0] for v in verts]) if verts else np.empty(0))
        self.y = np.ascontiguousarray(np.concatenate([v[:, 1] for v in verts]) if verts else np.empty(0))
        self.radius = np.array([polygon_radius(v) for v in verts], dtype=float)
        self.recognition_range = recognition_factor * self.radius
        self.centroids = np.array([v.mean(axis=0) for v in verts]).reshape(-1, 2)

    def __len__(self) -> int:
        return len(self.vertices)


EMPTY_POLYGONS = PolygonSet(())


@dataclass(frozen=True)
class Perception:
    """What a vehicle knows of the world at one decision.

    ``intruder_positions`` and ``intruder_velocities`` are (N, 2) estimates; ``intruder_sigma``
    the isotropic standard deviation sqrt(sigma_x sigma_y) (m) of each relative position estimate
    (eq. 3); ``intruder_cov`` the full (N, 2, 2) covariance where known; ``intruder_ids`` names.
    ``intruder_future`` is an optional callable t -> (N, 2) true positions, for planners that the
    paper allows to know the intruders' trajectories (PSO).

    In a 3-D scenario ``intruder_altitudes`` (N,) (m), ``intruder_vertical_speeds`` (N,) (m/s) and
    ``intruder_sigma_z`` (N,), the standard deviation of each altitude estimate (m); None in 2-D.
    ``polygons`` are then the zones whose vertical limits the vehicle's altitude band meets.
    ``intents`` is the intent the
    intruders broadcast (a `uavdaa.guidance.intent.IntentView`, aligned with ``intruder_ids``) when
    the vehicle is cooperative, else None; laws that do not read it fly as without it.
    """

    polygons: PolygonSet = EMPTY_POLYGONS
    intruder_positions: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    intruder_velocities: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    intruder_sigma: np.ndarray = field(default_factory=lambda: np.empty(0))
    intruder_cov: np.ndarray | None = None
    intruder_ids: tuple = ()
    intruder_future: Any = None
    intruder_altitudes: np.ndarray | None = None
    intruder_vertical_speeds: np.ndarray | None = None
    intruder_sigma_z: np.ndarray | None = None
    intents: Any = None


class Command:
    """A heading-rate command (rad/s), the record that explains it, and memory for the next call.

    ``vertical_speed`` (m/s, up positive) is a 3-D law's vertical command; None lets the simulator fly
    the vehicle to its goal altitude (`uavdaa.kinematics.altitude_capture_rate`).
    """

    __slots__ = ("heading_rate", "record", "memory", "vertical_speed")

    def __init__(self, heading_rate: float, record: Any = None, memory: Any = None, vertical_speed=None):
        self.heading_rate = heading_rate
        self.record = record
        self.memory = memory
        self.vertical_speed = vertical_speed

    def __repr__(self):
        vz = "" if self.vertical_speed is None else f", vertical_speed={self.vertical_speed!r}"
        return (f"Command(heading_rate={self.heading_rate!r}, record={self.record!r}, memory={self.memory!r}"
                f"{vz})")


def _json_float(x):
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


class DecisionRecord:
    """What a law decided at one decision, and why: the fields every law fills.

    ``time`` (s) and ``heading_rate`` (rad/s, before the vehicle's own rate clip) of the decision;
    ``status`` a short word of the law's own ('clear', 'resolving', 'steering', 'planned', ...);
    ``side`` 'left' or 'right' while the law resolves a conflict to one side, else None (side
    switches are counted from it); ``defining_object`` the name of the intruder or zone the decision
    is about, or None. Laws with more to say subclass it (`uavdaa.DGCRecord`); `to_dict` is the JSON
    form (``uavdaa run --decisions``) and `to_row` a flat row of scalars for a pandas DataFrame.
    """

    __slots__ = ("time", "heading_rate", "status", "side", "defining_object")
    COMMON = ("time", "heading_rate", "status", "side", "defining_object")

    def __init__(self, time, heading_rate, status="steering", side=None, defining_object=None):
        self.time = time
        self.heading_rate = heading_rate
        self.status = status
        self.side = side
        self.defining_object = defining_object

    def extra(self) -> dict:
        """The law's own fields (JSON-ready), beyond the common ones."""
        return {}

    def to_dict(self) -> dict:
        d = {"time": _json_float(self.time), "heading_rate": _json_float(self.heading_rate), "status": self.status,
             "side": self.side, "defining_object": self.defining_object}
        d.update(self.extra())
        return d

    def to_row(self) -> dict:
        """The record as one flat row: the common fields and the law's scalar fields (lists left out)."""
        return {k: v for k, v in self.to_dict().items() if v is None or isinstance(v, (bool, int, float, str))}

    def __repr__(self):
        return (f"{type(self).__name__}(t={float(self.time):.1f}, status={self.status!r}, side={self.side!r}, "
                f"defining_object={self.defining_object!r})")


@runtime_checkable
class GuidanceLaw(Protocol):
    """The protocol every law implements (check one with `uavdaa.check_law`).

    ``name``: the law's registry name. ``reset(own, world, *, rng, forecast)`` is called once before
    flight with the vehicle's initial state and perception, the run's `numpy.random.Generator`
    (a law that draws numbers takes them from it, or from a stream it derives from it) and
    ``forecast``, a callable with no argument that returns the other vehicles' future true
    positions (a `uavdaa.guidance.pso.TrafficForecast`) for planners the paper lets know them
    (PSO), or None; it returns the law's first ``memory``. ``command(own, world, memory)`` returns a
    `Command` whose ``memory`` is handed back at the next call: a law keeps nothing else between
    calls, so a flight replays from its seed.
    """

    name: str

    def reset(self, own: OwnState, world: Perception, *, rng, forecast=None) -> Any: ...

    def command(self, own: OwnState, world: Perception, memory: Any = None) -> Command: ...


# scenario `Parameters` fields a law takes from the scenario when it has a parameter of that name
SCENARIO_KEYS = ("K", "R0", "dt", "capture_radius", "time_limit", "turn_rate_limit", "recognition_range_intruder",
                 "side_rule", "h0", "lookahead_time")


def law_parameters(cls_or_law) -> tuple:
    """The (name, default) of every parameter of a law class built on `LawBase`."""
    return tuple((f.name, f.default) for f in dataclasses.fields(cls_or_law))


class LawBase:
    """What every law repeats: keyword-only parameters, validation, `from_parameters`, the rate clamp.

    A law is a frozen keyword-only dataclass that subclasses this base (decorate it with
    `law_config`): its fields are its parameters, with units in the class docstring, so
    ``help(Law)`` and an IDE show each with its default, an unknown keyword is a ``TypeError``, and
    the repr names every value. ``validate`` checks the values (raise ``ValueError`` naming the
    parameter); ``prepare`` builds caches (set them with ``self._cache(name, value)``).
    """

    name: ClassVar[str] = ""

    def __post_init__(self):
        object.__setattr__(self, "_params", {f.name: getattr(self, f.name) for f in dataclasses.fields(self)})
        self.validate()
        self.prepare()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first bad parameter."""
        if "turn_rate_limit" in self._params:
            require_rate_limit(self._params)

    def prepare(self) -> None:
        """Build what the law caches from its parameters (compiled configurations)."""

    def _cache(self, name, value):
        object.__setattr__(self, name, value)

    @property
    def params(self):
        """The parameters as a read-only mapping {name: value}."""
        return MappingProxyType(self._params)

    @classmethod
    def from_parameters(cls, p, **overrides):
        """The law configured from a scenario's `Parameters`: every parameter of the law that the
        scenario also has (R0, K, dt, turn_rate_limit, ...), then ``overrides``."""
        names = {f.name for f in dataclasses.fields(cls)}
        kw = {k: getattr(p, k) for k in SCENARIO_KEYS if k in names and hasattr(p, k)}
        kw.update(overrides)
        return cls(**kw)

    def replace(self, **changes):
        """A copy with some parameters changed."""
        return dataclasses.replace(self, **changes)

    def clamp(self, u: float) -> float:
        """u limited to +-turn_rate_limit when the law has one."""
        r = self._params.get("turn_rate_limit")
        if r is not None:
            return max(-r, min(r, u))
        return u

    def reset(self, own: OwnState, world: Perception, *, rng=None, forecast=None):
        """Before flight: the first memory (None for a law that needs none)."""
        return None


def law_config(cls):
    """Class decorator: a law's parameters as a frozen, keyword-only dataclass (see `LawBase`).

    An unknown keyword is a ``TypeError`` that lists the known ones.
    """
    cls = dataclasses.dataclass(frozen=True, kw_only=True, eq=False)(cls)
    init = cls.__init__
    known = tuple(f.name for f in dataclasses.fields(cls))

    @functools.wraps(init)
    def __init__(self, *args, **kw):
        unknown = sorted(set(kw) - set(known))
        if args or unknown:
            what = f"positional argument(s) {args!r}" if args else f"unknown parameter(s) {', '.join(unknown)}"
            raise TypeError(f"{cls.__name__}: {what}; parameters are keyword-only: {', '.join(known)}")
        init(self, **kw)

    cls.__init__ = __init__
    return cls


def require_positive(p: dict, keys, *, allow_inf: bool = False) -> None:
    """Each of ``keys`` must be a positive number (finite unless ``allow_inf``); the error names it."""
    for key in keys:
        v = p[key]
        ok = isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 and (allow_inf or v < float("inf"))
        if not ok:
            raise ValueError(f"{key}: must be a positive number, got {v!r}")


def require_rate_limit(p: dict) -> None:
    """``turn_rate_limit`` is None (no limit) or a positive rate (rad/s)."""
    r = p["turn_rate_limit"]
    if r is not None and not (isinstance(r, (int, float)) and r > 0):
        raise ValueError(f"turn_rate_limit: must be positive or None, got {r!r}")
