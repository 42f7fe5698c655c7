"""What every guidance law sees and returns.

A law is a stateless strategy: ``command(own, world, memory) -> Command``. Whatever it must
remember between decisions (the side it committed to, a planned path) travels in
``Command.memory`` and comes back as the next call's ``memory``; the caller owns it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from uavdaa.geometry.polygon import polygon_radius


@dataclass(frozen=True)
class OwnState:
    """The deciding vehicle: position (m), heading (rad, from +x counter-clockwise), speed (m/s)."""

    position: np.ndarray
    heading: float
    speed: float
    goal: np.ndarray
    time: float = 0.0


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
    """

    polygons: PolygonSet = EMPTY_POLYGONS
    intruder_positions: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    intruder_velocities: np.ndarray = field(default_factory=lambda: np.empty((0, 2)))
    intruder_sigma: np.ndarray = field(default_factory=lambda: np.empty(0))
    intruder_cov: np.ndarray | None = None
    intruder_ids: tuple = ()
    intruder_future: Any = None


class Command:
    """A heading-rate command (rad/s), the record that explains it, and memory for the next call."""

    __slots__ = ("heading_rate", "record", "memory")

    def __init__(self, heading_rate: float, record: Any = None, memory: Any = None):
        self.heading_rate = heading_rate
        self.record = record
        self.memory = memory

    def __repr__(self):
        return f"Command(heading_rate={self.heading_rate!r}, record={self.record!r}, memory={self.memory!r})"


@runtime_checkable
class GuidanceLaw(Protocol):
    """The one protocol every law implements."""

    name: str

    def command(self, own: OwnState, world: Perception, memory: Any = None) -> Command: ...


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


def check_params(cls_name: str, given: dict, allowed: dict) -> dict:
    """Keyword-only parameters with defaults; an unknown keyword is an error."""
    unknown = sorted(set(given) - set(allowed))
    if unknown:
        raise TypeError(f"{cls_name}: unknown parameter(s) {', '.join(unknown)}; known: {', '.join(sorted(allowed))}")
    out = dict(allowed)
    out.update(given)
    return out
