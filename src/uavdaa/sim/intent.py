"""The simulated intent network: what cooperative vehicles broadcast and when the others get it.

Every cooperative vehicle (``cooperative: true``) broadcasts its intent every ``1 / rate_hz`` s
(rounded to whole steps, at least one) from t = 0: its position and speed, its remaining flight
plan (its goal), and, while its law resolves a conflict, its committed side, the heading it aims
at and the object it resolves against. Each cooperative receiver gets each broadcast
``latency_s`` later (rounded up to whole steps) unless it loses it, with probability ``loss``,
independently per receiver and broadcast. The loss draws come from their own generator, spawned
from the run's seed with `INTENT_STREAM_KEY`, so the sensor noise of a run is the same with or
without intent sharing. A receiver holds the latest message of each sender it received, for at
most `HISTORY` broadcast periods (then it is gone, as if lost).

Priority ranks are the vehicles' order in the scenario (the order the flights were filed: first
filed, first served); `uavdaa.guidance.dgc_coop` documents what the law does with them.
"""
from __future__ import annotations

import math

import numpy as np

from uavdaa.guidance.intent import SIDE_CODES, IntentView

INTENT_STREAM_KEY = 0x494E54  # 'INT': the loss draws' stream, apart from the sensors' and the laws'
HISTORY = 16  # broadcast periods a received message is kept (beyond the latency)


class IntentNetwork:
    """Broadcast, latency and loss of the cooperative vehicles' intent in one run.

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
        self.coop = np.array([v.cooperative for v in vs], dtype=bool)
        self.period = max(1, int(round(1.0 / (ip.rate_hz * p.dt))))
        self.delay = max(0, int(math.ceil(ip.latency_s / p.dt - 1e-9)))
        self.loss = float(ip.loss)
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
        self.m_defining = np.full((n, K), None, dtype=object)
        self.count = np.zeros(n, dtype=np.int64)
        # per receiver and sender: the stamp and slot of the latest message received
        self.r_stamp = np.full((n, n), -np.inf)
        self.r_slot = np.zeros((n, n), dtype=np.int64)
        self.pending = []  # (delivery step, senders, slots, stamp, received mask (n, senders))
        self.broadcasts = 0
        self.lost = 0

    def tick(self, k: int, pos, speed, active, resolution) -> None:
        """Step ``k``: broadcast (on the period) and deliver what is due.

        ``resolution[i]`` is vehicle i's (resolving, side name, aimed heading, defining id) of its
        latest decision.
        """
        t = k * self.dt
        if k % self.period == 0:
            senders = np.flatnonzero(self.coop & active)
            if senders.size:
                slots = self.count[senders] % self.slots
                self.count[senders] += 1
                for s, q in zip(senders, slots):
                    resolving, side, aim, defining = resolution[s]
                    self.m_stamp[s, q] = t
                    self.m_pos[s, q] = pos[s]
                    self.m_speed[s, q] = speed[s]
                    self.m_resolving[s, q] = bool(resolving)
                    self.m_side[s, q] = SIDE_CODES.get(side, 0) if resolving else 0
                    self.m_aim[s, q] = aim if resolving else np.nan
                    self.m_defining[s, q] = defining if resolving else None
                got = np.broadcast_to(self.coop[:, None], (self.n, senders.size)).copy()
                got[senders, np.arange(senders.size)] = False  # a sender does not receive itself
                if self.loss > 0.0:
                    drop = self.rng.random((self.n, senders.size)) < self.loss
                    self.lost += int((drop & got).sum())
                    got &= ~drop
                self.broadcasts += int(senders.size)
                self.pending.append((k + self.delay, senders, slots, t, got))
        while self.pending and self.pending[0][0] <= k:
            _, senders, slots, stamp, got = self.pending.pop(0)
            r, c = np.nonzero(got)
            self.r_stamp[r, senders[c]] = stamp
            self.r_slot[r, senders[c]] = slots[c]

    def view(self, i: int, others, t: float) -> IntentView:
        """What receiver ``i`` holds of the vehicles ``others`` (indices) at time ``t`` (tables, not copies)."""
        return IntentView(own_id=self.ids[i], own_rank=int(i), time=t, others=np.asarray(others, dtype=np.int64),
                          shares=self.coop, held_stamp=self.r_stamp[i], held_slot=self.r_slot[i], stamp=self.m_stamp,
                          position=self.m_pos, speed=self.m_speed, resolving=self.m_resolving, side=self.m_side,
                          aim=self.m_aim, defining=self.m_defining, plan=self.plan, rank=self.rank)


def has_intent(scenario) -> bool:
    """Whether any vehicle of the scenario shares intent."""
    return any(v.cooperative for v in scenario.vehicles)
