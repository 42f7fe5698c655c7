"""The simulated intent network: what cooperative vehicles broadcast and when the others get it.

Every cooperative vehicle (``cooperative: true``) broadcasts its intent every ``1 / rate_hz`` s
(rounded to whole steps, at least one) from t = 0: its position, heading and speed, its remaining
flight plan (its goal), and, while its law resolves a conflict, its committed side, the heading it aims
at and the object it resolves against, and whether it was squeezed (every heading blocked: its
law gave up intruder margin under the squeeze rule, or found no heading) at any decision since its
previous broadcast. Each cooperative receiver gets each broadcast
``latency_s`` later (rounded up to whole steps) unless it loses it, with probability ``loss``,
independently per receiver and broadcast. The loss draws come from their own generator, spawned
from the run's seed with `INTENT_STREAM_KEY`, so the sensor noise of a run is the same with or
without intent sharing. A receiver holds the latest message of each sender it received, for at
most `HISTORY` broadcast periods (then it is gone, as if lost).

With ``on_change`` (the default) a sender also broadcasts at any step at which what its latest message said of its
resolution no longer holds: it resolves or stops resolving, changes its side or the vehicle it
resolves against, or is squeezed where its last message said it was not (as ASTM F3548 updates an
operational intent when it changes); the periodic broadcasts go on as before. With ``aim_error_m`` (3 m by
default; null: off) it also broadcasts when, still resolving on the same side against the same vehicle, its
aim has turned from its latest message's by an angle d that, flown at its speed V for one broadcast period T,
would put it further than ``aim_error_m`` from where its receivers predict it: 2 V T sin(d / 2) >
``aim_error_m`` (the chord between the two headings' positions after T).

Priority ranks are the vehicles' order in the scenario (the order the flights were filed: first
filed, first served); `uavdaa.guidance.dgc_coop` documents what the law does with them.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.guidance.intent import SIDE_CODES, IntentView

INTENT_STREAM_KEY = 0x494E54  # 'INT': the loss draws' stream, apart from the sensors' and the laws'
HISTORY = 16  # broadcast periods a received message is kept (beyond the latency)


class IntentNetwork:
    """Broadcast, latency and loss of the cooperative vehicles' intent in one run.

    The state is arrays (the senders' message buffers, what each receiver holds, the broadcasts in
    transit) that the compiled `intent_tick` advances; the step loop calls it through `tick`, the
    fleet stepper from its compiled step, on the same arrays.

    Parameters
    ----------
    scenario : Scenario
        Its vehicles' ``cooperative`` flags and ``parameters.intent``.
    seed : int
        The run's seed; the loss draws take a generator spawned from it.
    """

    def __init__(self, scenario, seed: int):
        p = scenario.parameters
        ip = p.intent
        vs = scenario.vehicles
        n = self.n = len(vs)
        self.dt = p.dt
        self.ids = tuple(v.id for v in vs)
        self.index = {d: q for q, d in enumerate(self.ids)}
        self.coop = np.array([v.cooperative for v in vs], dtype=bool)
        self.period = max(1, int(round(1.0 / (ip.rate_hz * p.dt))))
        self.delay = max(0, int(math.ceil(ip.latency_s / p.dt - 1e-9)))
        self.loss = float(ip.loss)
        self.on_change = bool(ip.on_change)
        aim_error = getattr(ip, "aim_error_m", None)
        self.aim_error = math.nan if aim_error is None else float(aim_error)
        self.rng = np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(INTENT_STREAM_KEY,)))
        K = self.slots = self.delay // self.period + HISTORY
        self.plan = np.array([v.goal for v in vs], dtype=float).reshape(n, 1, 2)  # the plan: the goal
        self.rank = np.arange(n)  # priority: the order of filing
        # the senders' ring buffers of messages, slot = broadcast count mod K
        self.m_stamp = np.full((n, K), np.nan)
        self.m_pos = np.full((n, K, 2), np.nan)
        self.m_speed = np.zeros((n, K))
        self.m_resolving = np.zeros((n, K), dtype=bool)
        self.m_side = np.zeros((n, K), dtype=np.int64)
        self.m_aim = np.full((n, K), np.nan)
        self.m_defining = np.full((n, K), -1, dtype=np.int64)  # vehicle index resolved against, -1: none or a zone
        self.count = np.zeros(n, dtype=np.int64)
        # per receiver and sender: the stamp and slot of the latest message received
        self.r_stamp = np.full((n, n), -np.inf)
        self.r_slot = np.zeros((n, n), dtype=np.int64)
        # the broadcasts in transit, a ring by broadcast number: due step (-1: none), stamp, the
        # senders' slots and who receives it (receiver, sender)
        # (by step instead when a broadcast may come at any step: on_change)
        T = self.delay + 2 if self.on_change else self.delay // self.period + 2
        self.p_due = np.full(T, -1, dtype=np.int64)
        self.p_stamp = np.zeros(T)
        self.p_slot = np.zeros((T, n), dtype=np.int64)
        self.p_got = np.zeros((T, n, n) if self.coop.any() else (T, 0, 0), dtype=bool)
        self.tally = np.zeros(2, dtype=np.int64)  # broadcasts, receptions lost
        # each vehicle's latest decision as it broadcasts it: resolving, side (+1 left, -1 right),
        # aimed heading (rad), vehicle resolved against (-1: none or a zone)
        self.res_resolving = np.zeros(n, dtype=bool)
        self.res_side = np.zeros(n, dtype=np.int64)
        self.res_aim = np.full(n, np.nan)
        self.res_defining = np.full(n, -1, dtype=np.int64)
        # squeezed at any decision since the last broadcast (reset by each broadcast), and per message
        self.res_squeezed = np.zeros(n, dtype=bool)
        self.m_squeezed = np.zeros((n, K), dtype=bool)
        self.m_heading = np.full((n, K), np.nan)  # the heading flown at the stamp (rad)

    @property
    def broadcasts(self) -> int:
        """Messages broadcast so far (one per sender and broadcast)."""
        return int(self.tally[0])

    @property
    def lost(self) -> int:
        """Receptions lost so far (one per receiver and message)."""
        return int(self.tally[1])

    def arrays(self):
        """The state `intent_tick` advances, in its argument order (the fleet stepper passes them on)."""
        return (self.coop, self.count, self.m_stamp, self.m_pos, self.m_speed, self.m_resolving, self.m_side,
                self.m_aim, self.m_defining, self.r_stamp, self.r_slot, self.p_due, self.p_stamp, self.p_slot,
                self.p_got, self.tally, self.res_resolving, self.res_side, self.res_aim, self.res_defining)

    def squeeze_arrays(self):
        """(m_squeezed, res_squeezed): the squeezed flags `intent_tick` broadcasts, after the generator."""
        return self.m_squeezed, self.res_squeezed

    def heading_arrays(self):
        """(m_heading,): the message buffers of the headings flown, `intent_tick`'s last argument."""
        return (self.m_heading,)

    def settings(self):
        """(dt, period, delay, loss, on_change, aim_error) as `intent_tick` reads them (aim_error NaN: off)."""
        return np.array([self.dt, self.period, self.delay, self.loss, 1.0 if self.on_change else 0.0,
                         self.aim_error])

    def decided(self, i: int, record) -> None:
        """Vehicle ``i``'s law decided with ``record``: what its next broadcast says of its resolution."""
        resolving = getattr(record, "status", None) == "resolving"
        self.res_resolving[i] = resolving
        self.res_side[i] = SIDE_CODES.get(getattr(record, "side", None), 0) if resolving else 0
        self.res_aim[i] = float(getattr(record, "target", math.nan)) if resolving else math.nan
        self.res_defining[i] = self.index.get(getattr(record, "defining_object", None), -1) if resolving else -1
        if getattr(record, "squeezed", False):
            self.res_squeezed[i] = True

    def tick(self, k: int, pos, speed, active, heading=None) -> None:
        """Step ``k``: broadcast (on the period) and deliver what is due (`intent_tick`); ``heading``
        (rad) the vehicles' headings (None: not carried, NaN in the messages)."""
        if heading is None:
            heading = np.full(self.n, np.nan)
        intent_tick(k, self.settings(), np.ascontiguousarray(pos, dtype=float),
                    np.ascontiguousarray(speed, dtype=float), np.asarray(active, dtype=np.bool_), *self.arrays(),
                    self.rng, *self.squeeze_arrays(), np.ascontiguousarray(heading, dtype=float),
                    *self.heading_arrays())

    def view(self, i: int, others, t: float) -> IntentView:
        """What receiver ``i`` holds of the vehicles ``others`` (indices) at time ``t`` (tables, not copies)."""
        return IntentView(own_id=self.ids[i], own_rank=int(i), time=t, others=np.asarray(others, dtype=np.int64),
                          shares=self.coop, held_stamp=self.r_stamp[i], held_slot=self.r_slot[i], stamp=self.m_stamp,
                          position=self.m_pos, speed=self.m_speed, resolving=self.m_resolving, side=self.m_side,
                          aim=self.m_aim, defining=self.m_defining, plan=self.plan, rank=self.rank, own_index=int(i),
                          ids=self.ids, squeezed=self.m_squeezed, heading=self.m_heading)


@numba.njit(cache=True)
def _deliver(k, p_due, p_stamp, p_slot, p_got, r_stamp, r_slot):
    """Deliver the broadcasts in transit due by step k, oldest first."""
    while True:
        e = -1
        for q in range(p_due.shape[0]):
            if 0 <= p_due[q] <= k and (e < 0 or p_due[q] < p_due[e]):
                e = q
        if e < 0:
            return
        n = p_got.shape[1]
        for r in range(n):
            for s in range(n):
                if p_got[e, r, s]:
                    r_stamp[r, s] = p_stamp[e]
                    r_slot[r, s] = p_slot[e, s]
        p_due[e] = -1


@numba.njit(cache=True)
def aim_moved(aim_sent, aim_now, speed, horizon, error):
    """Whether a sender at ``speed`` (m/s) that announced ``aim_sent`` and now aims at ``aim_now`` (rad) is
    further than ``error`` (m) from where it was predicted after ``horizon`` s flown on each:
    2 speed horizon sin(d / 2) > error, d the angle between the aims (NaN error or aims: never)."""
    if not (error >= 0.0) or not (aim_sent == aim_sent) or not (aim_now == aim_now):
        return False
    d = abs(aim_now - aim_sent) % (2.0 * math.pi)
    d = min(d, 2.0 * math.pi - d)
    return 2.0 * speed * horizon * math.sin(0.5 * d) > error


@numba.njit(cache=True)
def _changed(s, count, m_resolving, m_side, m_defining, m_squeezed, res_resolving, res_side, res_defining,
             res_squeezed, m_aim, res_aim, speed, horizon, aim_error):
    """Whether sender s's latest decisions no longer say what its latest message did: it resolves or stops
    resolving, changes side or defining vehicle, is squeezed where the message said it was not, or (with
    ``aim_error`` not NaN) its aim has moved by more than `aim_moved` allows over ``horizon`` s."""
    c = count[s]
    if c == 0:
        return True
    q = (c - 1) % m_resolving.shape[1]
    if m_resolving[s, q] != res_resolving[s]:
        return True
    if res_resolving[s] and (m_side[s, q] != res_side[s] or m_defining[s, q] != res_defining[s]):
        return True
    if res_resolving[s] and aim_moved(m_aim[s, q], res_aim[s], speed[s], horizon, aim_error):
        return True
    return res_squeezed[s] and not m_squeezed[s, q]


@numba.njit(cache=True)
def intent_tick(k, settings, pos, speed, active, coop, count, m_stamp, m_pos, m_speed, m_resolving, m_side, m_aim,
                m_defining, r_stamp, r_slot, p_due, p_stamp, p_slot, p_got, tally, res_resolving, res_side, res_aim,
                res_defining, rng, m_squeezed, res_squeezed, heading, m_heading):
    """Step ``k`` of the network: every active cooperative vehicle broadcasts (on the period), then
    what is due is delivered. A broadcast carries ``res_squeezed`` (squeezed since the previous
    broadcast) into ``m_squeezed`` and resets it, and the sender's ``heading`` (rad, its state) into
    ``m_heading``. With on_change (``settings[4]``) a sender whose
    resolution differs from its latest message's (`_changed`; its aim by `aim_moved` over one period with
    the error ``settings[5]``, NaN: off) broadcasts at any step. The loss draws
    are ``rng.random()`` per (receiver, sender) in that order, every receiver included (as
    ``rng.random((vehicles, senders))``)."""
    dt = settings[0]
    period = int(settings[1])
    delay = int(settings[2])
    loss = settings[3]
    n = coop.shape[0]
    _deliver(k, p_due, p_stamp, p_slot, p_got, r_stamp, r_slot)
    on_change = settings.shape[0] > 4 and settings[4] > 0.5
    aim_error = settings[5] if settings.shape[0] > 5 else np.nan
    periodic = k % period == 0
    if periodic or on_change:
        t = k * dt
        K = m_stamp.shape[1]
        send = np.zeros(n, dtype=np.bool_)
        m = 0
        for s in range(n):
            if coop[s] and active[s] and (periodic or _changed(s, count, m_resolving, m_side, m_defining, m_squeezed,
                                                               res_resolving, res_side, res_defining, res_squeezed,
                                                               m_aim, res_aim, speed, period * dt, aim_error)):
                send[s] = True
                m += 1
        if m > 0:
            e = (k % p_due.shape[0]) if on_change else (k // period) % p_due.shape[0]
            senders = np.empty(m, dtype=np.int64)
            m = 0
            for s in range(n):
                if send[s]:
                    senders[m] = s
                    m += 1
                    q = count[s] % K
                    count[s] += 1
                    resolving = res_resolving[s]
                    m_stamp[s, q] = t
                    m_pos[s, q, 0] = pos[s, 0]
                    m_pos[s, q, 1] = pos[s, 1]
                    m_heading[s, q] = heading[s]
                    m_speed[s, q] = speed[s]
                    m_resolving[s, q] = resolving
                    m_side[s, q] = res_side[s] if resolving else 0
                    m_aim[s, q] = res_aim[s] if resolving else np.nan
                    m_defining[s, q] = res_defining[s] if resolving else -1
                    m_squeezed[s, q] = res_squeezed[s]
                    res_squeezed[s] = False
                    p_slot[e, s] = q
            p_got[e, :, :] = False
            for r in range(n):
                for c in range(m):
                    s = senders[c]
                    got = coop[r] and r != s  # a sender does not receive itself
                    if loss > 0.0:
                        if rng.random() < loss:
                            if got:
                                tally[1] += 1
                            got = False
                    p_got[e, r, s] = got
            tally[0] += m
            p_due[e] = k + delay
            p_stamp[e] = t
    _deliver(k, p_due, p_stamp, p_slot, p_got, r_stamp, r_slot)


def has_intent(scenario) -> bool:
    """Whether any vehicle of the scenario shares intent."""
    return any(v.cooperative for v in scenario.vehicles)
