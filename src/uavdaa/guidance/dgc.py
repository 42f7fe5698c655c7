"""The paper's law: differential geometry concept with collision probability (DGC).

Algorithm 1 of Lee, Shin and Tsourdos, with eqs. (3)-(14) as ``docs/algorithm.md`` reads them.
"""
from __future__ import annotations

import math

import numpy as np

from uavdaa.geometry.arcs import arcs_from_lengths as _to_public
from uavdaa.guidance._kernel import (
    CFG_ACCEL,
    CFG_ROLLOUT,
    CFG_CAPTURE,
    CFG_DT,
    CFG_JOINT_RC,
    CFG_SQUEEZE_SIDE,
    CFG_HYST,
    CFG_K,
    CFG_KINEMATIC,
    CFG_LEAD,
    CFG_LOOKAHEAD,
    CFG_MARGIN,
    CFG_PLAG,
    CFG_PROB,
    CFG_R0,
    CFG_RC,
    CFG_REACH,
    CFG_RMAX,
    CFG_SIDE_RULE,
    CFG_SIZE,
    CFG_SQUEEZE,
    CFG_TURN_RC,
    CLEAR,
    ESCAPE,
    INSIDE,
    RESOLVING,
    dgc_decide,
    DIM_HORIZONTAL,
    DIM_NONE,
    DIM_VERTICAL,
    WHY_ALL_BLOCKED,
    WHY_GOAL_ABOVE,
    WHY_GOAL_BELOW,
    WHY_NO_VERTICAL,
    WHY_NONE,
    dgc_command_3d,
    decision_squeezed,
    dgc_decide_3d,
    packed_given_up,
    packed_recognised,
    unpack,
)
from uavdaa.geometry.angles import wrap_scalar
from uavdaa.geometry.arcs import contains_kernel

# the compiled kernel's public face, for callers that run it themselves (the fleet stepper, benchmarks)
__all__ = ["DGC", "DGCRecord", "dgc_decide", "packed_recognised", "CFG_SIZE", "CFG_DT", "CFG_K", "CFG_R0", "CFG_RC",
           "CFG_RMAX", "RESOLVING", "CLEAR", "ESCAPE", "INSIDE"]
from uavdaa.guidance.base import (
    Command,
    DecisionRecord,
    LawBase,
    OwnState,
    Perception,
    _json_float,
    law_config,
    require_positive,
)

_WARM = [False]
_NO_COV = np.empty((0, 2, 2))  # no covariance: the kernel uses the isotropic sigmas
_NONE = np.empty(0)  # no vertical speeds / sigma_z: zeros
_DIMENSIONS = {DIM_NONE: None, DIM_HORIZONTAL: "horizontal", DIM_VERTICAL: "vertical"}
_REASONS = {WHY_NONE: None, WHY_ALL_BLOCKED: "every heading blocked", WHY_GOAL_ABOVE: "the goal altitude is above",
            WHY_GOAL_BELOW: "the goal altitude is below",
            WHY_NO_VERTICAL: "no vertical speed within the limits frees the waypoint bearing"}


def _f64(a):
    return np.ascontiguousarray(a, dtype=np.float64)


def _warm_up():
    """Compile (or load from the cache) the kernel once per process, outside any timing."""
    if _WARM[0]:
        return
    cfg = np.zeros(CFG_SIZE)
    cfg[CFG_R0] = 50.0
    cfg[CFG_K] = 1.0
    cfg[CFG_DT] = 0.1
    cfg[CFG_RC] = 250.0
    cfg[CFG_REACH] = 1.0
    sq = np.array([0.0, 10.0, 10.0, 0.0]) + 100.0
    dgc_decide(np.array([0.0, 0.0, 0.0, 10.0, 300.0, 0.0]), sq, np.array([0.0, 0.0, 10.0, 10.0]),
               np.array([0, 4], dtype=np.int64), np.array([100.0]), np.array([[50.0, 1.0]]),
               np.array([[-1.0, 0.0]]), np.array([5.0]), cfg, 0, -1, _NO_COV)
    dgc_decide_3d(np.array([0.0, 0.0, 0.0, 10.0, 300.0, 0.0]), sq, np.array([0.0, 0.0, 10.0, 10.0]),
                  np.array([0, 4], dtype=np.int64), np.array([100.0]), np.array([[50.0, 1.0]]),
                  np.array([[-1.0, 0.0]]), np.array([5.0]), cfg, 0, -1, _NO_COV, np.array([[10.0, 1.0, 0.0]]),
                  np.array([0.0, 0.0, 30.0, 60.0]))
    dgc_command_3d(np.array([0.0, 0.0, 0.0, 10.0, 300.0, 0.0]), sq, np.array([0.0, 0.0, 10.0, 10.0]),
                   np.array([0, 4], dtype=np.int64), np.array([100.0]), np.array([[50.0, 1.0]]),
                   np.array([[-1.0, 0.0]]), np.array([5.0]), cfg, cfg, 0, -1, _NO_COV, np.array([10.0]),
                   np.array([1.0]), _NONE, np.array([0.0, 0.0, 2.5, 2.5, 30.0, 60.0]), True)
    _WARM[0] = True


STATUS_NAMES = {CLEAR: "clear", RESOLVING: "resolving", ESCAPE: "escape", INSIDE: "inside"}
SIDE_NAMES = {0: None, 1: "left", -1: "right"}


class DGCRecord(DecisionRecord):
    """Why the DGC law commanded what it did at one decision.

    ``status`` is 'clear' (waypoint bearing free), 'resolving' (steering to an edge of the blocked
    component that holds the waypoint bearing), 'escape' (every heading blocked) or 'inside'
    (inside a polygon or a protected radius with no heading out). ``side`` is 'left' or 'right',
    ``edge`` the chosen edge (rad), ``target`` the heading aimed at (the edge plus the margin),
    ``defining_object`` the name of the intruder or polygon whose band defines that edge,
    ``R_d``/``V_d`` its range and relative speed (eq. 14), ``theorems`` which of Theorems 1-3 cover
    the geometry. ``arcs`` are the merged blocked arcs, ``component`` the one holding the waypoint.
    ``probability``/``protected_radius`` are P (eq. 3) and Rp (eq. 6) per perceived intruder, in
    the order of ``intruder_ids``, and ``recognised`` flags every object (intruders, then polygons).
    """

    __slots__ = ("_theorem_bits", "intruder_ids", "_packed", "dimension", "vertical_speed", "reason", "held")

    def __init__(self, time, heading_rate, status, side, packed, defining_object, theorem_bits, intruder_ids,
                 dimension=None, vertical_speed=None, reason=None, held=None):
        DecisionRecord.__init__(self, time, heading_rate, status, side, defining_object)
        self._theorem_bits = theorem_bits
        self.intruder_ids = intruder_ids
        self._packed = packed
        # 3-D only (None in 2-D): which dimension resolved ('horizontal', 'vertical' or None when
        # clear), the vertical speed commanded (m/s) and why the vertical was used
        self.dimension = dimension
        self.vertical_speed = vertical_speed
        self.reason = reason
        # the resolution hold (``DGC.hold_time``): seconds since the waypoint bearing was last
        # blocked when this decision repeats the last resolution, else None
        self.held = held

    theta_way = property(lambda self: float(self._packed[0]), doc="Bearing of the waypoint (rad).")
    edge_right = property(lambda self: float(self._packed[1]), doc="Right (clockwise) edge of the component (rad).")
    edge_left = property(lambda self: float(self._packed[2]), doc="Left (counter-clockwise) edge (rad).")
    target = property(lambda self: float(self._packed[3]), doc="Heading aimed at (rad).")
    psi_d = property(lambda self: float(self._packed[4]), doc="Desired heading change W(target - phi) (rad).")
    R_d = property(lambda self: float(self._packed[5]), doc="Range of the defining object (m), eq. (14).")
    V_d = property(lambda self: float(self._packed[6]), doc="Relative speed of the defining object (m/s), eq. (14).")
    given_up = property(lambda self: float(packed_given_up(self._packed)),
                        doc="Intruder margin g in [0, 2] the squeeze rule gave up (0: none; docs/algorithm.md).")

    @property
    def squeezed(self) -> bool:
        """Whether every heading was blocked: the squeeze rule gave up intruder margin, or none was free
        (`_kernel.decision_squeezed`, as the fleet stepper asks it)."""
        code = ESCAPE if self.status == "escape" else INSIDE if self.status == "inside" else CLEAR
        return bool(decision_squeezed(code, self._packed))

    @property
    def _arc_start(self):
        return unpack(self._packed)[1]

    @property
    def _arc_length(self):
        return unpack(self._packed)[2]

    @property
    def recognised(self):
        """Recognition flags of every object: the intruders, then the polygons."""
        return unpack(self._packed)[3]

    @property
    def probability(self):
        """P (eq. 3) of each perceived intruder (0 where not recognised)."""
        return unpack(self._packed)[4]

    @property
    def protected_radius(self):
        """Rp (eq. 6) of each perceived intruder (0 where not recognised)."""
        return unpack(self._packed)[5]

    @property
    def theorems(self) -> tuple:
        """Which of Theorems 1-3 cover the geometry of the defining object (empty: none)."""
        return tuple(k + 1 for k in range(3) if self._theorem_bits & (1 << k))

    @property
    def arcs(self):
        """Merged blocked arcs I as (start, end) tuples."""
        return _to_public(self._arc_start, self._arc_length)

    @property
    def component(self):
        """The connected blocked arc holding the waypoint bearing as (right edge, left edge), or None."""
        if self.status != "resolving":
            return None
        return (float(self.edge_right), float(self.edge_left))

    @property
    def edge(self):
        """The chosen edge (rad), or None when not resolving."""
        if self.side == "left":
            return float(self.edge_left)
        if self.side == "right":
            return float(self.edge_right)
        return None

    def extra(self) -> dict:
        f = _json_float
        d = {
            "theta_way": f(self.theta_way), "edge": self.edge, "target": f(self.target), "psi_d": f(self.psi_d),
            "R_d": f(self.R_d), "V_d": f(self.V_d), "theorems": list(self.theorems),
            "arcs": [list(a) for a in self.arcs],
            "probability": [f(x) for x in self.probability], "protected_radius": [f(x) for x in self.protected_radius],
            "intruder_ids": list(self.intruder_ids),
        }
        if self.vertical_speed is not None:  # a 3-D decision
            d.update(dimension=self.dimension, vertical_speed=f(self.vertical_speed), reason=self.reason)
        if self.held is not None:
            d["held"] = f(self.held)
        return d

    def __repr__(self):
        return (f"DGCRecord(t={self.time:.1f}, status={self.status!r}, side={self.side!r}, "
                f"edge={self.edge}, defining_object={self.defining_object!r}, theorems={self.theorems})")


@law_config
class DGC(LawBase):
    """Differential-geometry guidance with collision probability (the paper's Algorithm 1).

    Parameters (keyword-only)
    -------------------------
    K : float
        Heading gain (1/s), Table 1: 1.
    R0 : float
        Minimum separation (m), 50.
    recognition_range_intruder : float
        R_RC,i (m), Table 1: 250. Polygons use the PolygonSet's own ranges (3 r_j).
    side_rule : {'waypoint', 'heading'}
        Edge choice: eq. (12), the edge closer to the waypoint bearing, or eq. (13), closer to the
        current heading.
    turn_rate_limit : float or None
        r_max (rad/s) of Theorem 3; None for no limit (the paper's simulations).
    capture_radius : float
        Waypoint capture radius (m).
    commit : bool
        Keep the side chosen at the previous decision while the waypoint stays blocked: always while
        the same object defines the committed edge, and otherwise unless the other side is better by
        more than ``hysteresis`` (rad). False gives the paper's memoryless eq. (12).
    hysteresis : float
        See ``commit`` (rad).
    edge_margin : float
        Aim this far (rad) outside the chosen edge, never more than half the free gap beyond it:
        the discrete-time sliding of eq. (14) then stays on the free side. 0 aims at the edge.
    reachability : bool
        Theorem 3's reachability as a rate floor: while the current heading is blocked by an object
        with clearance c, turn at least at |psi_d| V / c. False gives eq. (14) alone.
    dt : float
        Decision period (s): the feed-forward of eq. (14) is limited so one step does not
        overshoot the target.
    probability : {'paper', 'exact'}
        P of eq. (6)'s Rp: 'paper' is eq. (3), an isotropic Gaussian of variance sigma_x sigma_y at the
        miss distance of eq. (4); 'exact' the probability of the full relative-position covariance
        (``Perception.intruder_cov``; the isotropic sigma where it is None) at the closest-approach
        point of eq. (4), with sigma det(cov)^(1/4) in Rp (docs/algorithm.md).
    squeeze : {'keep-zones', 'nearest'}
        When every heading is blocked: 'keep-zones' keeps the zones and gives up intruder margin
        (Rp towards R0, then below) by the least amount that frees a heading; 'nearest' escapes
        from the object with the least clearance, zone or intruder (the behaviour before).
    lead_time : float
        Look-ahead (s) for a vehicle that cannot turn at once (a rate limit, roll dynamics): each
        perceived intruder is placed where it will be relative to the own ship after ``lead_time`` of
        both holding their velocities, p_i + (v_i - v_own) lead_time, so the edge aimed at is the one
        the band will have when the turn is under way (docs/dynamics.md). The record's R_d, V_d and
        Theorem 3 are those of the placed intruders. 0 (the default) is the paper's law. 2-D only
        (the 3-D law ignores it); in the compiled kernel, so the fleet stepper flies it too.
    kinematic_bands : bool
        Bands of a vehicle that cannot turn at once: with ``turn_rate_limit`` r_max, heading phi + d
        is blocked when the path that turns from the current heading phi by d (the shorter way) at
        r_max and then flies straight loses separation, during the turn or after it, against every
        perceived intruder flown at constant velocity and every zone (DAIDALUS's kinematic direction
        bands with its ``turn_rate``; docs/dynamics.md). The edge aimed at is then one the vehicle
        can reach at its limit. False (the default) is the paper's instantaneous bands; without a
        ``turn_rate_limit`` the bands are the instantaneous ones (as DAIDALUS with turn rate and bank
        angle 0). 2-D only. The fleet stepper flies it (the compiled kernel's).
    turn_accel_limit : float or None
        With ``kinematic_bands``, the roll-in (rad/s^2): the kinematic path's turn rate ramps from the
        vehicle's current turn rate (``OwnState.turn_rate``; 0, wings level, when None; from a turn the
        other way it first passes through zero, a reversal) at this rate to ``turn_rate_limit`` and then holds it, instead of turning at the
        limit at once, so a vehicle that takes time to bank sees the headings its roll-in cannot reach
        blocked. For an aircraft with roll-rate limit p (rad/s) at airspeed V, g p / V bounds the
        rate at which its coordinated turn rate g tan(bank) / V can grow (docs/dynamics.md). None (the
        default) turns at the limit at once. The fleet stepper flies it (the compiled kernel's).
    roll_out : bool
        With ``turn_accel_limit`` a, the heading capture anticipates the roll-out: the command (eq. 14
        and the capture of the waypoint bearing) is computed from psi - r |r| / (2 a) instead of psi,
        r the own turn rate (``OwnState.turn_rate``): the heading the vehicle still turns while its
        rate ramps back to zero at a, so it rolls out before the target instead of overshooting it.
        False (the default) is eq. (14) as it is. The fleet stepper flies it (the compiled kernel's).
    perception_lag : float
        Lag (s) of the perception to undo: every perceived intruder is first moved along its perceived
        velocity, p_i + v_i perception_lag, before recognition and the bands. The paper's low-pass filter
        (x <- x + alpha (z - x), alpha = dt / (tau + dt)) lags a target flying at constant velocity v
        by exactly v tau, so perception_lag = tau (`uavdaa.scenario.model.SensorParams.time_constant`)
        recognises and bands from the lag-compensated estimate (docs/dynamics.md). 0 (the default) is
        the perception as it is. In the compiled kernel, so the fleet stepper flies it too.
    turn_recognition : bool
        Recognition range derived from the turn, for a vehicle with ``turn_rate_limit``: an intruder whose
        range is closing is also recognised within the least range of a head-on encounter (the
        intruder at its perceived speed) from which a turn at r_max, with the roll-in
        ``turn_accel_limit`` from wings level when given, still keeps R0
        (`uavdaa.guidance._kernel.turn_recognition_range`), when that is beyond
        ``recognition_range_intruder``. False (the default) is the range alone. The fleet stepper
        flies it with dense sensing (sparse sensing refuses it by name).
    joint_recognition : bool
        With ``turn_recognition``, recognition of several intruders together: the closing intruders
        not yet recognised are recognised at the last decision from which some turn (at r_max, with
        the roll-in ``turn_accel_limit`` from the own turn rate) still keeps R0 from all of them and the
        recognised ones: when, after one more decision step (``dt``) flown straight, the union of their
        kinematic bands of radius R0 would cover every heading while the recognised ones' alone would
        not (`uavdaa.guidance._kernel.joint_recognition`). Each intruder's own derived range is the
        single head-on case; two intruders can close every heading from farther. No parameter. False
        (the default) is each intruder by its own range. In the compiled kernel, so the fleet stepper
        flies it too (dense sensing).
    squeeze_keep_side : bool
        With ``squeeze='keep-zones'``: when every heading is blocked, give up the least intruder margin
        that frees a heading reached by turning less than pi towards the side committed to (the
        previous decision's side, the commitment's memory), and steer to the edge on
        that side of the blocked component holding the current heading; the least margin freeing any
        heading (the rule without it) only when no margin frees one on that side, or with no side
        committed. No parameter. False (the default) is the squeeze rule of docs/algorithm.md. In the
        compiled kernel, so the fleet stepper flies it too (docs/dynamics.md, "Two intruders at once").
    h0 : float or None
        Vertical separation (m) of the 3-D extension (docs/algorithm.md, "The vertical"); None is
        the paper's 2-D law. Used when the own state and the perception carry altitudes.
    lookahead_time : float or None
        Recognition by time: an intruder beyond ``recognition_range_intruder`` is recognised when its
        closest horizontal approach is at most this far ahead (s), as DAIDALUS's look-ahead; in 3-D
        also the look-ahead of the bands (a conflict later than this blocks nothing). None: range alone.
    vertical : bool
        In 3-D, resolve with a vertical-speed command (bounded by the vehicle's limits) when every
        heading is blocked or the goal altitude is above or below; False: horizontal only.
    hold_time : float
        Resolution hold (s), an extension (docs/algorithm.md, "The resolution hold"): a resolution,
        once begun, goes on until the waypoint bearing has been free for ``hold_time``; meanwhile the
        law keeps its committed side and steers to the heading it last aimed at (in 3-D also the
        vertical speed of a vertical resolution), released early when that heading is blocked.
        DAIDALUS's counterpart is its alerting ``hysteresis_time``/``persistence_time`` (5 s and 4 s
        in its DO-365 configurations). 0 (the default) is the paper's memoryless law; the fleet
        stepper flies only 0.

    Examples
    --------
    >>> law = DGC(R0=50.0)
    >>> law.R0, law.side_rule
    (50.0, 'waypoint')
    """

    name = "dgc"
    K: float = 1.0
    R0: float = 50.0
    recognition_range_intruder: float = 250.0
    side_rule: str = "waypoint"
    turn_rate_limit: float | None = None
    capture_radius: float = 5.0
    commit: bool = True
    hysteresis: float = 0.35
    edge_margin: float = 0.03
    reachability: bool = True
    dt: float = 0.1
    probability: str = "paper"
    squeeze: str = "keep-zones"
    lead_time: float = 0.0
    kinematic_bands: bool = False
    turn_accel_limit: float | None = None
    roll_out: bool = False
    perception_lag: float = 0.0
    turn_recognition: bool = False
    joint_recognition: bool = False
    squeeze_keep_side: bool = False
    h0: float | None = None
    lookahead_time: float | None = None
    vertical: bool = True
    hold_time: float = 0.0

    def validate(self):
        super().validate()
        p = self.params
        if p["side_rule"] not in ("waypoint", "heading"):
            raise ValueError(f"side_rule: must be 'waypoint' or 'heading', got {p['side_rule']!r}")
        require_positive(p, ("K", "R0", "recognition_range_intruder", "dt"))
        for key in ("lead_time", "hold_time", "perception_lag"):
            lt = p[key]
            if isinstance(lt, bool) or not isinstance(lt, (int, float)) or not 0.0 <= lt < float("inf"):
                raise ValueError(f"{key}: must be a non-negative number of seconds, got {lt!r}")
        if not isinstance(p["kinematic_bands"], bool):
            raise ValueError(f"kinematic_bands: must be true or false, got {p['kinematic_bands']!r}")
        if p["kinematic_bands"] and p["h0"] is not None:
            raise ValueError("kinematic_bands: the kinematic bands are 2-D; not with h0 (the 3-D law)")
        for key in ("h0", "lookahead_time", "turn_accel_limit"):
            if p[key] is not None:
                require_positive(p, (key,))
        if p["turn_accel_limit"] is not None and not p["kinematic_bands"]:
            raise ValueError("turn_accel_limit: the roll-in is part of the kinematic bands; set kinematic_bands too")
        if not isinstance(p["roll_out"], bool):
            raise ValueError(f"roll_out: must be true or false, got {p['roll_out']!r}")
        if p["roll_out"] and p["turn_accel_limit"] is None:
            raise ValueError("roll_out: the roll-out is anticipated at turn_accel_limit; set it too")
        if not isinstance(p["turn_recognition"], bool):
            raise ValueError(f"turn_recognition: must be true or false, got {p['turn_recognition']!r}")
        if p["turn_recognition"] and p["turn_rate_limit"] is None:
            raise ValueError("turn_recognition: the recognition range is derived from the turn; set turn_rate_limit")
        if not isinstance(p["joint_recognition"], bool):
            raise ValueError(f"joint_recognition: must be true or false, got {p['joint_recognition']!r}")
        if p["joint_recognition"] and not p["turn_recognition"]:
            raise ValueError("joint_recognition: recognition from the turn of several intruders; set turn_recognition too")
        if not isinstance(p["squeeze_keep_side"], bool):
            raise ValueError(f"squeeze_keep_side: must be true or false, got {p['squeeze_keep_side']!r}")
        if p["squeeze_keep_side"] and p["squeeze"] != "keep-zones":
            raise ValueError("squeeze_keep_side: a form of the squeeze rule; not with squeeze='nearest'")
        for key, allowed in (("probability", ("paper", "exact")), ("squeeze", ("keep-zones", "nearest"))):
            if p[key] not in allowed:
                raise ValueError(f"{key}: must be {' or '.join(map(repr, allowed))}, got {p[key]!r}")

    def prepare(self):
        p = self.params
        cfg = np.zeros(CFG_SIZE)
        cfg[CFG_R0] = p["R0"]
        cfg[CFG_K] = p["K"]
        cfg[CFG_CAPTURE] = p["capture_radius"]
        cfg[CFG_HYST] = p["hysteresis"]
        cfg[CFG_MARGIN] = p["edge_margin"]
        cfg[CFG_DT] = p["dt"]
        cfg[CFG_RMAX] = float(p["turn_rate_limit"]) if p["turn_rate_limit"] is not None else 0.0
        cfg[CFG_RC] = p["recognition_range_intruder"]
        cfg[CFG_SIDE_RULE] = 0 if p["side_rule"] == "waypoint" else 1
        cfg[CFG_REACH] = 1.0 if p["reachability"] else 0.0
        cfg[CFG_PROB] = 1.0 if p["probability"] == "exact" else 0.0
        cfg[CFG_SQUEEZE] = 1.0 if p["squeeze"] == "keep-zones" else 0.0
        cfg[CFG_LOOKAHEAD] = float(p["lookahead_time"]) if p["lookahead_time"] is not None else 0.0
        cfg[CFG_KINEMATIC] = 1.0 if p["kinematic_bands"] else 0.0
        cfg[CFG_LEAD] = float(p["lead_time"])
        cfg[CFG_ACCEL] = float(p["turn_accel_limit"]) if p["turn_accel_limit"] is not None else 0.0
        cfg[CFG_ROLLOUT] = 1.0 if p["roll_out"] else 0.0
        cfg[CFG_PLAG] = float(p["perception_lag"])
        cfg[CFG_TURN_RC] = 1.0 if p["turn_recognition"] else 0.0
        cfg[CFG_JOINT_RC] = 1.0 if p["joint_recognition"] else 0.0
        cfg[CFG_SQUEEZE_SIDE] = 1.0 if p["squeeze_keep_side"] else 0.0
        self._cache("_cfg", cfg)
        plain = cfg.copy()
        plain[CFG_SQUEEZE] = 0.0
        self._cache("_plain_cfg", plain)
        _warm_up()

    def kernel_config(self):
        """(cfg, commit): the compiled kernel's configuration vector (a copy) and the commit flag,
        for callers that run the kernel themselves (the fleet stepper)."""
        return self._cfg.copy(), bool(self.commit)

    def _covariance(self, world, n):
        """The (n, 2, 2) covariance the kernel reads in exact mode (none: the isotropic sigmas)."""
        cov = world.intruder_cov
        if self._cfg[CFG_PROB] == 0.0 or cov is None:
            return _NO_COV
        cov = np.asarray(cov, dtype=np.float64)
        if cov.shape != (n, 2, 2):
            raise ValueError(f"intruder_cov: expected shape ({n}, 2, 2), got {cov.shape}")
        return np.ascontiguousarray(cov)

    def command(self, own: OwnState, world: Perception, memory=None) -> Command:
        """Heading rate (rad/s) for the own ship, with its `DGCRecord`; memory is the committed side."""
        return self._decide(own, world, memory, self._cfg, self.commit)

    def _decide(self, own, world, memory, cfg, commit) -> Command:
        """`command` with the kernel configuration ``cfg`` and the commit flag given (for subclasses)."""
        poly = world.polygons
        r0 = float(own.turn_rate) if own.turn_rate is not None else 0.0  # read by the kernel with the roll-in
        state = np.array((own.position[0], own.position[1], own.heading, own.speed, own.goal[0], own.goal[1], r0),
                         dtype=np.float64)
        n = world.intruder_positions.shape[0]
        prev, prev_owner = 0, -1
        if memory is not None and commit:
            # the memory names the defining object by a stable key: ('polygon', j) or ('intruder', id)
            prev, key = memory[0], memory[1]  # (side, key) or, with a hold, (side, key, hold)
            if key is not None:
                if key[0] == "polygon":
                    prev_owner = n + key[1]
                elif key[1] in world.intruder_ids:
                    prev_owner = world.intruder_ids.index(key[1])
        int_pos = world.intruder_positions  # the lead (cfg[CFG_LEAD]) is the kernel's
        three_d = self.h0 is not None and own.altitude is not None and world.intruder_altitudes is not None
        if three_d:
            (u, status, side, owner, th, packed), w_cmd, dimension, reason = self._command_3d(
                own, world, state, prev, prev_owner, n)
        else:
            u, status, side, owner, th, packed = dgc_decide(
                state, poly.x, poly.y, poly.offsets, poly.recognition_range,
                int_pos, world.intruder_velocities, world.intruder_sigma, cfg, prev, prev_owner,
                self._covariance(world, n),
            )
        key = None
        if owner < 0:
            defining = None
        elif owner < n:
            defining = world.intruder_ids[owner] if world.intruder_ids else f"intruder {owner}"
            key = ("intruder", defining)
        else:
            defining = poly.names[owner - n]
            key = ("polygon", owner - n)
        mem = (side, key) if status == RESOLVING else None
        if three_d:
            name = "vertical" if dimension == "vertical" else STATUS_NAMES[status]
            record = DGCRecord(own.time, u, name, SIDE_NAMES[side], packed, defining, th, world.intruder_ids,
                               dimension=dimension, vertical_speed=w_cmd, reason=reason)
            resolved = dimension is not None
        else:
            record = DGCRecord(own.time, u, STATUS_NAMES[status], SIDE_NAMES[side], packed, defining, th,
                               world.intruder_ids)
            w_cmd, resolved = None, status != CLEAR
        if self.hold_time > 0.0:
            return self._hold(own, memory, record, mem, resolved)
        return Command(u, record, mem, vertical_speed=w_cmd)

    # ------------------------------------------------------------------ the resolution hold
    def _hold(self, own, memory, record, mem, resolved) -> Command:
        """The resolution hold (``hold_time`` > 0) on the decision just made (``record``, its memory ``mem``).

        A resolution (the waypoint bearing blocked, or a vertical resolution) is flown as decided and
        remembered as (side, key, (time, record)). A clear decision less than ``hold_time`` after the
        last resolution repeats it instead: the same side and edges, the heading it aimed at steered
        to as the clear law steers to the waypoint (u = K W(target - phi), no overshoot, r_max), and a
        vertical resolution's vertical speed, unless that heading is now inside a blocked arc. The
        memory then stays, so the side stays committed if the bearing is blocked again.
        """
        if resolved:
            side, key = mem if mem is not None else (0, None)
            return Command(record.heading_rate, record, (side, key, (own.time, record)),
                           vertical_speed=record.vertical_speed)
        if memory is None or len(memory) < 3:
            return Command(record.heading_rate, record, None, vertical_speed=record.vertical_speed)
        t_last, last = memory[2]
        since = own.time - t_last
        vertical = last.dimension == "vertical"
        target = last.target
        if since >= self.hold_time - 1e-9 or (not vertical and any(
                contains_kernel(s, ln, target) for s, ln in zip(record._arc_start, record._arc_length))):
            return Command(record.heading_rate, record, None, vertical_speed=record.vertical_speed)
        packed = record._packed.copy()
        if vertical:  # the heading of the clear decision, the vertical speed of the resolution
            u, w, psi = record.heading_rate, last.vertical_speed, record.psi_d
        else:
            psi = float(wrap_scalar(target - own.heading))
            u = math.copysign(min(self.K * abs(psi), abs(psi) / self.dt), psi)
            if self.turn_rate_limit is not None:
                u = min(max(u, -self.turn_rate_limit), self.turn_rate_limit)
            w = record.vertical_speed
        packed[1:5] = (last.edge_right, last.edge_left, target, psi)
        held = DGCRecord(own.time, u, last.status, last.side, packed, last.defining_object, 0, record.intruder_ids,
                         dimension=last.dimension if w is not None else None, vertical_speed=w,
                         reason=last.reason, held=since)
        return Command(u, held, memory, vertical_speed=w)

    # ------------------------------------------------------------------ the 3-D extension
    def _command_3d(self, own, world, state, prev, prev_owner, n):
        """One 3-D decision (`dgc_command_3d`, one compiled call): the kernel at the nominal vertical
        speed, then, when that leaves the waypoint bearing blocked and every heading is blocked or the
        goal altitude is above or below, at the vertical-speed limits (the first that frees the
        waypoint bearing is flown). Returns (the kernel's six values), w (m/s), dimension, reason."""
        poly = world.polygons
        z = float(own.altitude)
        vz = np.array((z, float(own.goal_altitude) if own.goal_altitude is not None else z, float(own.climb_rate),
                       float(own.descent_rate), float(self.h0),
                       float(self.lookahead_time) if self.lookahead_time is not None else np.inf))
        vs, sz = world.intruder_vertical_speeds, world.intruder_sigma_z
        out = dgc_command_3d(state, poly.x, poly.y, poly.offsets, poly.recognition_range, world.intruder_positions,
                             world.intruder_velocities, world.intruder_sigma, self._cfg, self._plain_cfg, prev,
                             prev_owner, self._covariance(world, n), _f64(world.intruder_altitudes),
                             _NONE if vs is None else _f64(vs), _NONE if sz is None else _f64(sz), vz,
                             bool(self.vertical))
        return out[:6], out[6], _DIMENSIONS[out[7]], _REASONS[out[8]]
