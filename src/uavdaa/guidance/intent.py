"""What a cooperative vehicle knows of the others' intent, and where that intent puts them now.

Pure data and NumPy: the simulated network that carries the broadcasts is `uavdaa.sim.intent`;
the law that reads them is `uavdaa.guidance.dgc_coop.DGCCoop`. docs/algorithm.md, "Cooperative
DGC", states the model and the guarantee.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_scalar
from uavdaa.kinematics import arc_step_kernel

SIDE_CODES = {"left": 1, "right": -1, None: 0}


@dataclass(frozen=True)
class IntentRows:
    """The latest intent held of some intruders (one row each).

    ``shares`` flags the intruders that broadcast intent at all (cooperative vehicles); ``age``
    (s) is the time since the stamp of the latest message received from each (inf: none held). A
    message carries the sender's ``position`` (N, 2) m and ``speed`` (m/s) at its stamp, its
    remaining flight plan ``plan`` (N, M, 2) m (waypoints in order, NaN rows after the last),
    whether it was ``resolving`` a conflict, then its committed ``side`` (+1 left, -1 right, 0
    none), ``aim`` (rad, the heading it steered to) and ``defining`` (id of the object it resolved
    against, or None), and the sender's priority ``rank`` (lower flies first). ``squeezed`` (N,)
    flags a sender whose message says it was squeezed (every heading blocked, intruder margin given
    up, since its previous broadcast); None: no sender was. ``heading`` (N,) rad is the heading the
    sender flew at the stamp (read for a clear sender with `DGCCoop.clear_intent` 'turn'); None: not
    carried (NaN).
    """

    shares: np.ndarray
    age: np.ndarray
    position: np.ndarray
    speed: np.ndarray
    plan: np.ndarray
    resolving: np.ndarray
    side: np.ndarray
    aim: np.ndarray
    defining: tuple
    rank: np.ndarray
    squeezed: np.ndarray = None
    heading: np.ndarray = None


@dataclass(frozen=True)
class IntentView:
    """What one receiver holds of every vehicle's intent at one decision: message tables, read lazily.

    ``others`` (N,) are the table rows of the perceived intruders, in the order of
    ``Perception.intruder_ids``; a law reads the rows it needs with `take`, so a decision that
    looks at a few near intruders does not pay for the whole fleet. Tables over the V vehicles:
    ``shares`` (V,) cooperative flags, ``held_stamp`` (V,) the stamp of the latest message this
    receiver got from each (-inf: none) and ``held_slot`` (V,) where it is in the senders' message
    buffers ``stamp`` (V, K), ``position`` (V, K, 2), ``speed``, ``resolving``, ``side``, ``aim``,
    ``defining`` (V, K; the table row of the vehicle the sender resolved against, -1 for none or a
    zone); ``plan`` (V, M, 2) the flight plans; ``rank`` (V,) priorities. ``time`` (s) is the
    decision's; ``own_id``, ``own_rank`` and ``own_index`` (its table row) the receiver's; ``ids``
    (V,) the vehicles' ids; ``squeezed`` (V, K) whether the sender was squeezed when it sent it
    (None: no table, none was); ``heading`` (V, K) the heading (rad) it flew at the stamp (None: no
    table, NaN). A held message whose buffer slot has since been overwritten is no
    longer held.
    """

    own_id: str
    own_rank: int
    time: float
    others: np.ndarray
    shares: np.ndarray
    held_stamp: np.ndarray
    held_slot: np.ndarray
    stamp: np.ndarray
    position: np.ndarray
    speed: np.ndarray
    resolving: np.ndarray
    side: np.ndarray
    aim: np.ndarray
    defining: np.ndarray
    plan: np.ndarray
    rank: np.ndarray
    own_index: int = -1
    ids: tuple = ()
    squeezed: np.ndarray = None
    heading: np.ndarray = None

    def squeezed_table(self) -> np.ndarray:
        """(V, K) the ``squeezed`` flags of the message buffers (all False when the view has none)."""
        if self.squeezed is None:
            return np.zeros(self.stamp.shape, dtype=np.bool_)
        return self.squeezed

    def heading_table(self) -> np.ndarray:
        """(V, K) the headings (rad) the messages carry (all NaN when the view has none)."""
        if self.heading is None:
            return np.full(self.stamp.shape, np.nan)
        return self.heading

    def shares_intent(self) -> np.ndarray:
        """(N,) whether each perceived intruder is cooperative."""
        return self.shares[self.others]

    def take(self, q) -> IntentRows:
        """The intent held of perceived intruders ``q`` (indices into ``others``)."""
        v = self.others[np.asarray(q, dtype=np.int64)]
        stamp = self.held_stamp[v]
        slot = self.held_slot[v]
        held = np.isfinite(stamp) & (self.stamp[v, slot] == stamp)
        return IntentRows(
            shares=self.shares[v], age=np.where(held, self.time - stamp, np.inf),
            position=np.where(held[:, None], self.position[v, slot], np.nan),
            speed=np.where(held, self.speed[v, slot], 0.0), plan=self.plan[v],
            resolving=held & self.resolving[v, slot], side=np.where(held, self.side[v, slot], 0),
            aim=np.where(held, self.aim[v, slot], np.nan),
            defining=tuple(self.ids[d] if h and d >= 0 else None for d, h in zip(self.defining[v, slot], held)),
            rank=self.rank[v], squeezed=held & self.squeezed_table()[v, slot],
            heading=np.where(held, self.heading_table()[v, slot], np.nan))

    @classmethod
    def from_rows(cls, rows: IntentRows, *, own_id: str, own_rank: int, time: float = 0.0) -> "IntentView":
        """A view holding exactly ``rows`` (one message each, stamped ``time - age``): for tests and tools.

        The tables have the rows' intruders first (``others`` = 0..N-1), then the receiver, then any
        other vehicle a row's ``defining`` names (neither sharing nor heard).
        """
        n = rows.age.shape[0]
        extra = tuple(dict.fromkeys(d for d in rows.defining if d is not None and d != own_id))
        ids = tuple(f"row {q}" for q in range(n)) + (own_id,) + extra
        pad = len(ids) - n
        index = {d: q for q, d in enumerate(ids)}
        held = np.isfinite(rows.age)
        stamp = np.where(held, time - np.where(held, rows.age, 0.0), -np.inf)

        def one(a, fill):  # one buffer slot per sender, padded for the vehicles after the rows
            a = np.asarray(a)
            return np.concatenate([a, np.full((pad,) + a.shape[1:], fill, dtype=a.dtype)])[:, None]

        plan = np.asarray(rows.plan, float)
        return cls(own_id=own_id, own_rank=int(own_rank), time=float(time), others=np.arange(n),
                   shares=np.concatenate([np.asarray(rows.shares, dtype=bool), np.zeros(pad, dtype=bool)]),
                   held_stamp=np.concatenate([stamp, np.full(pad, -np.inf)]),
                   held_slot=np.zeros(n + pad, dtype=np.int64), stamp=one(np.where(held, stamp, np.nan), np.nan),
                   position=one(np.asarray(rows.position, float), np.nan),
                   speed=one(np.asarray(rows.speed, float), 0.0),
                   resolving=one(np.asarray(rows.resolving, dtype=bool), False),
                   side=one(np.asarray(rows.side, dtype=np.int64), 0), aim=one(np.asarray(rows.aim, float), np.nan),
                   defining=one(np.array([index.get(d, -1) for d in rows.defining], dtype=np.int64), -1),
                   plan=np.concatenate([plan, np.full((pad,) + plan.shape[1:], np.nan)]),
                   rank=np.concatenate([np.asarray(rows.rank, dtype=np.int64), np.full(pad, n + pad, dtype=np.int64)]),
                   own_index=n, ids=ids,
                   squeezed=one(np.zeros(n, dtype=bool) if rows.squeezed is None else np.asarray(rows.squeezed, bool),
                                False),
                   heading=one(np.full(n, np.nan) if rows.heading is None else np.asarray(rows.heading, float),
                               np.nan))


def predict_along_plan(position, speed, plan, elapsed):
    """Where a vehicle flying its plan is ``elapsed`` seconds later, and its velocity there.

    The plan is piecewise straight: from ``position`` to each waypoint of ``plan`` in turn at
    ``speed``; the vehicle stops at the last waypoint (it has arrived and leaves the airspace).

    Parameters
    ----------
    position : (N, 2) array
        Positions at the stamp (m).
    speed : (N,) array
        Speeds (m/s).
    plan : (N, M, 2) array
        Waypoints (m); rows of NaN after a plan's last waypoint.
    elapsed : (N,) array
        Time flown since the stamp (s), non-negative.

    Returns
    -------
    pos : (N, 2) array
        Predicted positions (m).
    vel : (N, 2) array
        Predicted velocities (m/s); zero once the plan is flown.
    done : (N,) bool array
        Whether the plan is flown (the vehicle has arrived).

    Examples
    --------
    >>> p, v, d = predict_along_plan(np.zeros((1, 2)), np.array([10.0]), np.array([[[100.0, 0.0], [100.0, 100.0]]]),
    ...                              np.array([15.0]))
    >>> p.round(6).tolist(), v.round(6).tolist(), d.tolist()
    ([[100.0, 50.0]], [[0.0, 10.0]], [False])
    """
    position = np.asarray(position, dtype=float)
    plan = np.asarray(plan, dtype=float)
    n = position.shape[0]
    pos = position.copy()
    vel = np.zeros((n, 2))
    left = np.asarray(speed, dtype=float) * np.asarray(elapsed, dtype=float)  # distance still to fly (m)
    done = np.ones(n, dtype=bool)
    speed = np.asarray(speed, dtype=float)
    for m in range(plan.shape[1]):
        wp = plan[:, m]
        valid = ~np.isnan(wp[:, 0]) & done  # `done` here: no earlier leg still being flown
        d = wp - pos
        L = np.hypot(d[:, 0], d[:, 1])
        unit = np.divide(d, L[:, None], out=np.zeros_like(d), where=L[:, None] > 0)
        on_leg = valid & (left < L)
        passed = valid & ~on_leg
        pos = np.where(on_leg[:, None], pos + unit * left[:, None], np.where(passed[:, None], wp, pos))
        vel = np.where(on_leg[:, None], unit * speed[:, None], vel)
        left = np.where(passed, left - L, np.where(on_leg, 0.0, left))
        done = done & ~on_leg
    return pos, vel, done


def predict_intent(view: IntentRows, capture_radius: float = 0.0):
    """Each intruder's position and velocity now, predicted along its latest intent.

    A sender that was resolving is predicted straight along its aimed heading at its speed; one
    that was not, along its remaining plan (`predict_along_plan`) from its position at the stamp,
    over the message's age (the rule ``DGCCoop.clear_intent='plan'``; the turn back to the plan of
    'turn' is `turn_to_plan_kernel`, inside `treat_kernel`). Rows without a message are NaN.

    Returns ``(pos, vel, arrived)``: (N, 2) m, (N, 2) m/s and (N,) bool (its plan flown to within
    ``capture_radius`` of the last waypoint: by its intent it has left the airspace).
    """
    age = np.where(np.isfinite(view.age), view.age, np.nan)
    pos, vel, done = predict_along_plan(view.position, view.speed, view.plan, np.nan_to_num(age))
    aim_v = view.speed[:, None] * np.stack([np.cos(view.aim), np.sin(view.aim)], axis=1)
    res = view.resolving & np.isfinite(view.aim)
    pos = np.where(res[:, None], view.position + aim_v * np.nan_to_num(age)[:, None], pos)
    vel = np.where(res[:, None], aim_v, vel)
    last = _last_waypoint(view.plan)
    d_last = np.hypot(*(last - pos).T)
    arrived = ~res & (done | (d_last <= capture_radius))
    none = ~np.isfinite(view.age)
    pos[none] = np.nan
    vel[none] = np.nan
    return pos, vel, arrived & ~none


def _last_waypoint(plan):
    """(N, 2) last non-NaN waypoint of each plan."""
    ok = ~np.isnan(plan[:, :, 0])
    idx = np.where(ok.any(axis=1), plan.shape[1] - 1 - np.argmax(ok[:, ::-1], axis=1), 0)
    return plan[np.arange(plan.shape[0]), idx]


TURN_ROUND = 1e-3  # rad: a clear sender whose heading is this close to its plan bearing has come round


@numba.njit(cache=True)
def turn_to_plan_kernel(x, y, heading, speed, gx, gy, age, K, dt, r_max):
    """A clear sender's turn back towards its plan, as the clear law flies it, over ``age`` s.

    From (``x``, ``y``) m at ``heading`` rad and ``speed`` m/s, the vehicle steers to the waypoint
    (``gx``, ``gy``) as DGC's clear law does (Algorithm 1, eq. 11, without overshoot): at each step
    of ``dt`` s its heading rate is u = K W(theta_way - phi), at most |W(theta_way - phi)| / dt and
    ``r_max`` (rad/s; 0: no limit), held over the step (`uavdaa.kinematics.arc_step_kernel`, the
    engines' arc step). It stops at the first step at which its heading has come round (within
    `TURN_ROUND` of the bearing, or within 1e-9 m of the waypoint), from where it flies its plan.
    ``age`` need not be a whole number of steps (the last step is then shorter).

    Returns ``(x, y, heading, t_left)``: where it is and its heading when it has come round or the
    age is flown, and the time (s) of the age left to fly along its plan (0: still turning).

    Examples
    --------
    >>> x, y, h, t = turn_to_plan_kernel(0.0, 0.0, math.pi / 2, 10.0, 1000.0, 0.0, 0.5, 1.0, 0.1, 0.0)
    >>> round(h, 6) < math.pi / 2, t  # turned towards the east, not yet round after 0.5 s
    (True, 0.0)
    >>> turn_to_plan_kernel(0.0, 0.0, 0.0, 10.0, 1000.0, 0.0, 0.5, 1.0, 0.1, 0.0)  # on its plan bearing
    (0.0, 0.0, 0.0, 0.5)
    """
    steps = age / dt
    n = int(math.floor(steps + 1e-6))
    rest = age - n * dt if steps - n > 1e-6 else 0.0
    for k in range(n + 1):
        h_step = dt if k < n else rest
        if not (h_step > 0.0):
            break
        dx = gx - x
        dy = gy - y
        if math.hypot(dx, dy) <= 1e-9:
            return x, y, heading, age - k * dt
        psi = wrap_scalar(math.atan2(dy, dx) - heading)
        if abs(psi) <= TURN_ROUND:
            return x, y, heading, age - k * dt
        u = math.copysign(min(K * abs(psi), abs(psi) / dt), psi)
        if r_max > 0.0:
            u = min(max(u, -r_max), r_max)
        x, y, heading = arc_step_kernel(x, y, heading, speed, u, h_step)
    return x, y, heading, 0.0


# treatment codes of `treat_kernel`, in the order of uavdaa.guidance.dgc_coop.TREATMENTS
T_COOPERATIVE, T_GIVE_WAY, T_NOT_SHARING, T_NO_INTENT, T_STALE, T_NONCONFORMING, T_ARRIVED, T_SQUEEZED = range(8)
# how a fresh intent whose sender says it is squeezed is read (`DGCCoop.squeezed_intent`)
SQ_TRUST, SQ_SENSED, SQ_ANY_TURN, SQ_STAMP = 0, 1, 2, 3


@numba.njit(cache=True)
def treat_kernel(v, meas, time, shares, held_stamp, held_slot, stamp, position, speed, resolving, aim, plan, rank,
                 own_rank, own_x, own_y, own_vx, own_vy, stale_after, bound, capture_radius, R0, horizon, out_pos,
                 out_vel, out_age, squeezed, squeezed_mode, heading, clear_K, clear_dt, clear_rmax):
    """`predict_intent` and the conformance, staleness and give-way tests of `DGCCoop.treat`, compiled.

    ``v`` are the table rows of the near intruders, ``meas`` (k, 2) their measured positions; writes
    the intent-predicted positions and velocities of the cooperative ones into ``out_pos`` /
    ``out_vel``, the messages' ages (s) into ``out_age``, and returns the (k,) treatment codes (T_*).
    ``squeezed`` (V, K) flags the messages whose sender was squeezed; such a fresh message gives
    ``T_SQUEEZED`` (never left out to give way) with ``squeezed_mode`` ``SQ_SENSED`` (the sender is
    treated as non-cooperative: nothing is written, its sensed row stands) or ``SQ_ANY_TURN`` (once it
    conforms, its intent's prediction is written, to be read with the any-turn bound of
    `age_margin_kernel`) or ``SQ_STAMP`` (its position at the stamp of its message is written, the velocity
    left to the sensed row's: `coop_kernel.treat_rows` gives it the disc bound, the farthest it can have
    flown since; non-conforming when measured farther than ``bound`` plus that); with ``SQ_TRUST`` it is
    read as any other.

    A clear (not resolving) sender is predicted along its plan from its stamp position; with
    ``clear_K`` > 0 (`DGCCoop.clear_intent` 'turn') and the heading it flew at the stamp in
    ``heading`` (V, K; NaN: not carried), it is first predicted turning back towards its plan as the
    clear law steers (`turn_to_plan_kernel`: u = K W(bearing - heading), at most |W| / ``clear_dt``
    and ``clear_rmax``, over steps of ``clear_dt``) until its heading has come round, then along its
    plan from there.
    """
    k = v.shape[0]
    code = np.empty(k, dtype=np.int64)
    for r in range(k):
        j = v[r]
        if not shares[j]:
            code[r] = T_NOT_SHARING
            continue
        st = held_stamp[j]
        q = held_slot[j]
        if not (st > -np.inf) or stamp[j, q] != st:
            code[r] = T_NO_INTENT
            continue
        age = time - st
        out_age[r] = age
        if age > stale_after:
            code[r] = T_STALE
            continue
        flagged = squeezed_mode != SQ_TRUST and squeezed[j, q]
        if flagged and squeezed_mode == SQ_SENSED:
            code[r] = T_SQUEEZED
            continue
        if flagged and squeezed_mode == SQ_STAMP:
            px = position[j, q, 0]
            py = position[j, q, 1]
            if not (math.hypot(px - meas[r, 0], py - meas[r, 1]) <= bound + speed[j, q] * age):
                code[r] = T_NONCONFORMING
                continue
            code[r] = T_SQUEEZED
            out_pos[r, 0] = px
            out_pos[r, 1] = py
            out_vel[r, 0] = 0.0
            out_vel[r, 1] = 0.0
            continue
        px = position[j, q, 0]
        py = position[j, q, 1]
        s = speed[j, q]
        arrived = False
        if resolving[j, q] and aim[j, q] == aim[j, q]:
            vx = s * math.cos(aim[j, q])
            vy = s * math.sin(aim[j, q])
            px += vx * age
            py += vy * age
        else:
            t_left = age
            h = heading[j, q]
            turning = clear_K > 0.0 and h == h and plan.shape[1] > 0 and plan[j, 0, 0] == plan[j, 0, 0]
            if turning:
                px, py, h, t_left = turn_to_plan_kernel(px, py, h, s, plan[j, 0, 0], plan[j, 0, 1], age, clear_K,
                                                        clear_dt, clear_rmax)
            left = s * t_left
            vx = 0.0
            vy = 0.0
            done = True
            lx = px
            ly = py
            if turning and not (t_left > 0.0):  # still turning at the decision: its heading's velocity
                vx = s * math.cos(h)
                vy = s * math.sin(h)
                done = False
                left = -1.0  # no plan leg flown (the last waypoint only is looked up below)
            for m in range(plan.shape[1]):
                wx = plan[j, m, 0]
                wy = plan[j, m, 1]
                if wx != wx:
                    break
                lx = wx
                ly = wy
                if left < 0.0:
                    continue
                dx = wx - px
                dy = wy - py
                L = math.hypot(dx, dy)
                if left < L:
                    px += dx / L * left
                    py += dy / L * left
                    vx = dx / L * s
                    vy = dy / L * s
                    done = False
                    break
                px = wx
                py = wy
                left -= L
            arrived = done or math.hypot(lx - px, ly - py) <= capture_radius
        if arrived:
            code[r] = T_ARRIVED
            continue
        if not (math.hypot(px - meas[r, 0], py - meas[r, 1]) <= bound):
            code[r] = T_NONCONFORMING
            continue
        code[r] = T_SQUEEZED if flagged else T_COOPERATIVE
        out_pos[r, 0] = px
        out_pos[r, 1] = py
        out_vel[r, 0] = vx
        out_vel[r, 1] = vy
        if rank[j] > own_rank and not flagged:
            rx = px - own_x
            ry = py - own_y
            wx = vx - own_vx
            wy = vy - own_vy
            w2 = wx * wx + wy * wy
            t = -(rx * wx + ry * wy) / w2 if w2 > 0.0 else 0.0
            t = min(max(t, 0.0), horizon)
            if math.hypot(rx + wx * t, ry + wy * t) > R0:
                code[r] = T_GIVE_WAY
    return code


@numba.njit(cache=True)
def age_margin_kernel(code, pos, vel, age, sigma0, growth, turn, give_way_turn, own_x, own_y, own_vx, own_vy, R0,
                      horizon, out_sigma):
    """The uncertainty of an aged intent, and the give-way test with its margin, compiled (after `treat_kernel`).

    A sender may have changed its heading since the stamp of the message held of it, by up to
    ``turn`` (rad) unannounced: flying at its speed V it is then off the prediction by at most
    delta(a) = V a min(turn, 2) (a, s, the message's age; the arc bound V a turn, capped at 2 V a,
    the diameter of the disc of radius V a about its stamp position that holds both it and the
    prediction), plus ``growth`` * 3 a for any other drift (m/s). Writes, for every cooperative or
    give-way row, sigma(a) = ``sigma0`` + delta(a) / 3 into ``out_sigma`` (so that 3 sigma(a) =
    3 sigma0 + delta(a) in eqs. (3) and (6)); and turns a give-way row (``T_GIVE_WAY``) back into a
    cooperative one (``T_COOPERATIVE``: taken into the bands) when its intent comes within
    R0 + delta_g(a) of the own ship's current track over ``horizon`` s, where delta_g is delta with
    the turn max(``turn``, ``give_way_turn``): a vehicle is left to give way only on what it may
    have done since its stamp (``give_way_turn`` = pi: any turn, delta_g = 2 V a + 3 growth a). A
    squeezed row (``T_SQUEEZED``) gets the any-turn bound in its sigma: sigma0 + (2 V + 3 growth) a / 3.
    ``pos``, ``vel`` (k, 2) are the intent-predicted states (`treat_kernel`'s outputs); ``code``
    (k,) is changed in place. With ``turn`` = ``give_way_turn`` = ``growth`` = 0 nothing changes.

    Examples
    --------
    >>> code = np.array([T_GIVE_WAY]); sig = np.zeros(1)
    >>> age_margin_kernel(code, np.array([[200.0, 60.0]]), np.array([[-14.0, 0.0]]), np.array([2.0]), 3.0, 0.0,
    ...                   0.5, 0.0, 0.0, 0.0, 14.0, 0.0, 50.0, 10.0, sig)
    >>> int(code[0]) == T_COOPERATIVE, round(float(sig[0]), 3)  # 60 m < R0 + 14 * 2 * 0.5 = 64 m
    (True, 7.667)
    >>> code = np.array([T_GIVE_WAY])  # 0.5 s old, any turn: 60 m < R0 + 2 * 14 * 0.5 = 64 m
    >>> age_margin_kernel(code, np.array([[200.0, 60.0]]), np.array([[-14.0, 0.0]]), np.array([0.5]), 3.0, 0.0,
    ...                   0.0, math.pi, 0.0, 0.0, 14.0, 0.0, 50.0, 10.0, sig)
    >>> int(code[0]) == T_COOPERATIVE, float(sig[0])  # its sigma in the bands stays sigma0 (turn = 0)
    (True, 3.0)
    >>> code = np.array([T_SQUEEZED])  # a squeezed sender 0.6 s old: 3 + 2 * 14 * 0.6 / 3 = 8.6 m, whatever turn
    >>> age_margin_kernel(code, np.array([[200.0, 60.0]]), np.array([[-14.0, 0.0]]), np.array([0.6]), 3.0, 0.0,
    ...                   0.0, 0.0, 0.0, 0.0, 14.0, 0.0, 50.0, 10.0, sig)
    >>> int(code[0]) == T_SQUEEZED, round(float(sig[0]), 9)
    (True, 8.6)
    """
    for r in range(code.shape[0]):
        if code[r] == T_SQUEEZED:
            out_sigma[r] = sigma0 + max(age[r], 0.0) * (2.0 * math.hypot(vel[r, 0], vel[r, 1]) + 3.0 * growth) / 3.0
            continue
        if code[r] != T_COOPERATIVE and code[r] != T_GIVE_WAY:
            continue
        a = max(age[r], 0.0)
        v = math.hypot(vel[r, 0], vel[r, 1])
        delta = a * (v * min(turn, 2.0) + 3.0 * growth)
        out_sigma[r] = sigma0 + delta / 3.0
        delta = a * (v * min(max(turn, give_way_turn), 2.0) + 3.0 * growth)
        if code[r] == T_GIVE_WAY and delta > 0.0:
            rx = pos[r, 0] - own_x
            ry = pos[r, 1] - own_y
            wx = vel[r, 0] - own_vx
            wy = vel[r, 1] - own_vy
            w2 = wx * wx + wy * wy
            t = -(rx * wx + ry * wy) / w2 if w2 > 0.0 else 0.0
            t = min(max(t, 0.0), horizon)
            if not (math.hypot(rx + wx * t, ry + wy * t) > R0 + delta):
                code[r] = T_COOPERATIVE
