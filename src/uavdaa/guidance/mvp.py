"""Modified Voltage Potential (MVP) heading resolution, as BlueSky implements it.

A baseline the paper does not have. It follows Hoekstra, Ruigrok and van Gent (2002) as coded in
BlueSky (``bluesky/traffic/asas/statebased.py`` for detection, ``mvp.py`` for resolution and
``resolution.py`` for the resumption of navigation), in the horizontal plane, with heading-only
resolution (BlueSky's ``RMETHH HDG``: keep the speed, take the new track):

1. State-based detection: for each (perceived) intruder, relative position d = p_i - p and velocity
   v_rel = v_i - v, t_cpa = -(d . v_rel) / |v_rel|^2, d_cpa = |d + v_rel t_cpa|. A conflict is
   d_cpa < R0 with the entry time t_in = t_cpa - sqrt(R0^2 - d_cpa^2) / |v_rel| below the
   look-ahead time and the exit time t_out > 0.
2. MVP per conflict: the miss vector at CPA, d_cpa_vec = d + v_rel t_cpa, is pushed out to the
   protected zone times the resolution margin factor (``resofach``): dv = i_H d_cpa_vec / (|t_cpa| |d_cpa|)
   with the intrusion i_H = f R0 - |d_cpa|, and, when the intruder is outside f R0 and |d_cpa| < |d|,
   BlueSky's "erratum" correction (f R0 / cos(asin(f R0 / |d|) - asin(|d_cpa| / |d|)) - |d_cpa|) in place
   of i_H. Head-on (|d_cpa| <= 10 m): |d_cpa| = 10 m along the line of sight turned clockwise
   (BlueSky's exception handler), which resolves to the left. The ownship takes v - sum of dv over
   its conflicts (non-cooperative: no halving, the intruder does not help).
3. Heading only: new heading = direction of the new velocity; speed unchanged.
4. Resumption (BlueSky ``resumenav``): a pair stays in resolution until it is past CPA
   (d . v_rel > 0), out of loss of separation and not "bouncing" (tracks within 30 deg and |d| < f R0).
   While in resolution with no current conflict, BlueSky's autopilot holds the ASAS track, which
   (with the resolution recomputed from the current state) is the current heading: u = 0. Out of
   resolution the law steers to the waypoint.

The heading is tracked with u = K W(theta* - phi), |u| <= r_max (BlueSky's aircraft turn at a
bank-limited rate; the paper's vehicles turn freely).

Polygons: BlueSky's MVP has none. Here each polygon's nearest boundary point is a static intruder
(velocity zero) with the same protected radius R0, detected and resolved like any intruder
(pair name ``polygon:<name>``). Inside a polygon (after a failure) the law flies straight out to the
nearest boundary point (mode 'escape'). This is the simplest extension, documented in
``docs/baselines.md``; it does not see a polygon's extent beyond its nearest point.

Defaults: protected zone R0 = 50 m (the paper's); resolution margin 1.05 (BlueSky's ``asas_marh``
in current versions; 1.01 in older ones); look-ahead 30 s, BlueSky's 300 s at 5 NM scaled to the
ratio look-ahead x speed / protected radius of the paper's vehicles (300 s x 250 m/s / 9260 m ~ 8,
and 30 s x 14 m/s / 50 m ~ 8).

References
----------
J. M. Hoekstra, R. C. J. Ruigrok and R. N. H. W. van Gent, "Free flight in a crowded airspace?",
Progress in Astronautics and Aeronautics 193, 533-546, 2001 (NLR-TP-2000-227); J. M. Hoekstra,
"Designing for safety: the free flight air traffic management concept", PhD thesis, TU Delft, 2001.
J. M. Hoekstra and J. Ellerbroek, "BlueSky ATC simulator project: an open data and open source
approach", ICRAT 2016 (https://github.com/TUDelft-CNS-ATM/bluesky).
"""
from __future__ import annotations


import numpy as np

from uavdaa.guidance.base import (
    Command,
    DecisionRecord,
    LawBase,
    OwnState,
    Perception,
    law_config,
    require_positive,
)
from uavdaa.guidance.mvp_kernel import (
    HEAD_ON_MISS,
    MODES,
    conflict_kernel,
    mvp_config,
    mvp_decide,
    velocity_change_kernel,
)


def detect_conflict(rel_position, rel_velocity, R0, lookahead):
    """BlueSky's state-based conflict test for one pair (the compiled `mvp_kernel.conflict_kernel`).

    Parameters
    ----------
    rel_position : (2,) array_like
        Intruder position minus own position (m).
    rel_velocity : (2,) array_like
        Intruder velocity minus own velocity (m/s).
    R0 : float
        Protected-zone radius (m).
    lookahead : float
        Look-ahead time (s).

    Returns
    -------
    conflict : bool
    t_cpa : float
        Time to closest approach (s); negative once past it.
    d_cpa : float
        Miss distance at CPA (m).

    Examples
    --------
    >>> c, t_cpa, d_cpa = detect_conflict((1000.0, 10.0), (-28.0, 0.0), 50.0, 30.0)
    >>> c, round(t_cpa, 3), round(d_cpa, 6)
    (False, 35.714, 10.0)
    >>> detect_conflict((500.0, 10.0), (-28.0, 0.0), 50.0, 30.0)[0]
    True
    """
    c, tcpa, dcpa = conflict_kernel(float(rel_position[0]), float(rel_position[1]), float(rel_velocity[0]),
                                    float(rel_velocity[1]), float(R0), float(lookahead))
    return bool(c), float(tcpa), float(dcpa)


def mvp_velocity_change(rel_position, rel_velocity, t_cpa, R0, resolution_margin=1.05):
    """MVP resolution vector dv_mvp (m/s) of one conflict, as BlueSky's ``MVP.MVP`` (horizontal;
    the compiled `mvp_kernel.velocity_change_kernel`).

    The ownship's velocity change is ``-dv_mvp``. ``t_cpa`` is the detection's time to CPA.

    Examples
    --------
    A 90-degree crossing in which the intruder would be 10 m east and 10 m north of the ownship
    at CPA: dv_mvp points at that position, so the ownship (taking -dv_mvp) is pushed away from it.

    >>> dv = mvp_velocity_change((300.0, -280.0), (-14.0, 14.0), 8120.0 / 392.0, 50.0)
    >>> bool(dv[0] > 0 and dv[1] > 0)
    True
    """
    return np.array(velocity_change_kernel(float(rel_position[0]), float(rel_position[1]), float(rel_velocity[0]),
                                           float(rel_velocity[1]), float(t_cpa), float(R0),
                                           float(resolution_margin)))


class MVPRecord(DecisionRecord):
    """One decision: time, mode ('navigating', 'resolving', 'holding', 'escape'), target heading, conflicts."""

    __slots__ = ("target", "conflicts", "in_resolution")

    def __init__(self, time, mode, target, heading_rate, conflicts, in_resolution):
        DecisionRecord.__init__(self, time, heading_rate, mode)
        self.target = target
        self.conflicts = conflicts
        self.in_resolution = in_resolution

    @property
    def mode(self):
        """'navigating', 'resolving', 'holding' or 'escape' (the record's status)."""
        return self.status

    def extra(self):
        return {"mode": self.status, "target": self.target, "conflicts": list(self.conflicts),
                "in_resolution": list(self.in_resolution)}

    def __repr__(self):
        return f"MVPRecord(t={self.time:.1f}, mode={self.mode!r}, conflicts={self.conflicts})"


@law_config
class MVP(LawBase):
    """BlueSky's Modified Voltage Potential, heading-only, non-cooperative.

    Parameters (keyword-only)
    -------------------------
    K : float
        Heading gain (1/s), 1.
    R0 : float
        Protected-zone radius (m), 50.
    lookahead : float
        Conflict look-ahead time (s), 30.
    resolution_margin : float
        BlueSky's ``resofach``, the factor on R0 in the resolution, 1.05.
    turn_rate_limit : float or None
        |u| <= r_max (rad/s); None for none.
    polygons : {'nearest-point', 'ignore'}
        Treat each polygon's nearest boundary point as a static intruder, or ignore polygons
        (BlueSky's MVP as it is).
    """

    name = "mvp"
    K: float = 1.0
    R0: float = 50.0
    lookahead: float = 30.0
    resolution_margin: float = 1.05
    turn_rate_limit: float | None = None
    polygons: str = "nearest-point"

    def validate(self):
        super().validate()
        p = self.params
        require_positive(p, ("K", "R0", "lookahead", "resolution_margin"))
        if p["polygons"] not in ("nearest-point", "ignore"):
            raise ValueError(f"polygons: must be 'nearest-point' or 'ignore', got {p['polygons']!r}")

    def _names(self, world):
        """The names of the objects `mvp_kernel.mvp_decide` sees, in its order: the intruders, then the zones."""
        ids = world.intruder_ids
        names = [ids[i] if i < len(ids) else f"intruder {i}" for i in range(world.intruder_positions.shape[0])]
        if self.params["polygons"] == "nearest-point":
            names += [f"polygon:{name}" for name in world.polygons.names]
        return names

    def command(self, own: OwnState, world: Perception, memory=None) -> Command:
        """Heading rate (rad/s); memory is the set of pairs still in resolution (names).

        The decision is the compiled `mvp_kernel.mvp_decide`, the one the fleet stepper calls."""
        p = self.params
        names = self._names(world)
        held = set(memory or ())
        was = np.array([name in held for name in names], dtype=np.bool_)
        conflict = np.zeros(len(names), dtype=np.bool_)
        keep = np.zeros(len(names), dtype=np.bool_)
        poly = world.polygons
        q = np.ascontiguousarray(np.asarray(world.intruder_positions, dtype=float).reshape(-1, 2))
        v = np.ascontiguousarray(np.asarray(world.intruder_velocities, dtype=float).reshape(-1, 2))
        u, mode, target = mvp_decide(
            float(own.position[0]), float(own.position[1]), float(own.heading), float(own.speed), float(own.goal[0]),
            float(own.goal[1]), q, v, np.ascontiguousarray(poly.x, dtype=float),
            np.ascontiguousarray(poly.y, dtype=float), np.ascontiguousarray(poly.offsets, dtype=np.int64),
            mvp_config(p), was, conflict, keep)
        u = float(u)
        conflicts = tuple(name for name, c in zip(names, conflict) if c)
        kept = tuple(sorted(name for name, k in zip(names, keep) if k))
        record = MVPRecord(own.time, MODES[mode], float(target), u, conflicts, kept)
        return Command(heading_rate=u, record=record, memory=kept)


__all__ = ["MVP", "MVPRecord", "detect_conflict", "mvp_velocity_change", "past_cpa"]
