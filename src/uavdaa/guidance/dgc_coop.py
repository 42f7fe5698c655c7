"""Cooperative DGC: the paper's law on shared intent (its "future direction"), docs/algorithm.md.

`DGCCoop` is `uavdaa.guidance.dgc.DGC` (the same compiled decision, `dgc_decide`) with what the
intruders broadcast (`uavdaa.guidance.intent.IntentView`, in ``Perception.intents``) put in front
of it. Per intruder, per decision:

* **conformance monitor**: an intruder is treated cooperatively only while it shares intent, its
  latest message is at most ``stale_after`` s old, its intent does not say it has arrived, and
  its measured track lies within ``conformance_bound`` m of where its intent puts it now; else it
  is the paper's non-cooperative intruder (sensed position and velocity, sensor sigma), at once;
* **prediction**: a cooperative intruder's position and velocity are those of its intent
  (`predict_intent`: along its plan, or along its aimed heading while it resolves; a clear sender
  not yet on its plan bearing first turning back to it from the heading it broadcast, as the clear
  law steers, with the option ``clear_intent='turn'``, `uavdaa.guidance.intent.turn_to_plan_kernel`), with the
  uncertainty sigma(a) = ``intent_sigma`` + delta(a) / 3 in eqs. (3) and (6) in place of the
  sensor's, where delta(a) = V a min(``unannounced_turn``, 2) bounds how far a sender at speed V may
  be off a message a s old (`uavdaa.guidance.intent.age_margin_kernel`);
* **responsibility** (deterministic): of two cooperative vehicles the one of higher rank (lower
  priority: filed later) gives way. The stand-on vehicle leaves a cooperative give-way intruder
  out of its bands unless that intruder's intent (its resolution included) still brings it
  within R0 + delta_g(a) of the stand-on vehicle's current track within ``give_way_horizon`` s,
  delta_g(a) = V a min(max(``unannounced_turn``, ``give_way_turn``), 2): by default (pi) 2 V a,
  wherever the intruder may have turned since the stamp of its message;
* **a squeezed sender** (its fresh intent says that a decision since its previous broadcast found
  every heading blocked: the squeeze rule gave up intruder margin, or no heading was free) is
  never left out to give way, whatever the ranks: it cannot keep R0 from anyone, so the
  responsibility for the pair passes to the receiver; and it is not predicted along the aim it
  announced, which it does not hold while it chatters between slivers of free headings: it is the
  paper's non-cooperative intruder (``squeezed_intent='sensed'``, the default: sensed state,
  sensor sigma), or is predicted with the any-turn bound in its sigma, ``intent_sigma`` + 2 V a / 3
  (``'any-turn'``), or is placed where it broadcast, at the velocity it is sensed to fly, with the disc
  bound in its sigma, ``intent_sigma`` + V a / 3 (``'stamp'``); ``'trust'`` is the rule before
  (treatment 'squeezed', docs/algorithm.md);
* **reciprocity**: when a vehicle resolves against a cooperative intruder (not a squeezed one) of
  higher priority that is itself resolving against it, it takes the intruder's sense of rotation,
  so the two never mirror each other (both turn right or both turn left, each in its own frame).
"""
from __future__ import annotations

import dataclasses
import math
from typing import ClassVar

import numpy as np

from uavdaa.guidance.base import Command, law_config, require_positive
from uavdaa.guidance.dgc import DGC, DGCRecord
from uavdaa.guidance._kernel import RESOLVING
from uavdaa.guidance.coop_kernel import (
    C_BOUND,
    C_CAPTURE,
    C_CLEAR_K,
    C_DT,
    C_GROWTH,
    C_GW_TURN,
    C_HORIZON,
    C_HYST_FORCED,
    C_R0,
    C_RC,
    C_RMAX,
    C_SIGMA,
    C_SIZE,
    C_SQUEEZED,
    C_STALE,
    C_TURN,
    reciprocal_side,
    treat_rows,
)
from uavdaa.guidance.intent import SIDE_CODES, SQ_ANY_TURN, SQ_SENSED, SQ_STAMP, SQ_TRUST

# why an intruder was or was not treated cooperatively (DGCCoopRecord.treatment)
COOPERATIVE = "cooperative"  # predicted along its intent
GIVE_WAY = "gives-way"  # lower priority, its intent clears the own ship: left to give way
NOT_SHARING = "not-sharing"  # a non-cooperative vehicle
NO_INTENT = "no-intent"  # cooperative, but no message received yet
STALE = "stale"  # latest message older than stale_after
NONCONFORMING = "nonconforming"  # measured track off its intent by more than conformance_bound
ARRIVED = "intent-arrived"  # its intent says it has arrived, but it is still seen
SQUEEZED = "squeezed"  # its intent says it is squeezed: treated as non-cooperative, never left to give way
TREATMENTS = (COOPERATIVE, GIVE_WAY, NOT_SHARING, NO_INTENT, STALE, NONCONFORMING, ARRIVED, SQUEEZED)
_SQUEEZED_MODES = {"trust": SQ_TRUST, "sensed": SQ_SENSED, "any-turn": SQ_ANY_TURN, "stamp": SQ_STAMP}
_CLEAR_MODES = ("turn", "plan")
_FORCE_HYSTERESIS = 10.0  # rad, above any deviation difference: the kernel keeps the side it is given


class DGCCoopRecord(DGCRecord):
    """A `DGCRecord` with the cooperative treatment of each perceived intruder.

    ``treatment`` maps every perceived intruder id to one of `TREATMENTS` (why it was, or was
    not, treated cooperatively); ``reciprocal`` names the higher-priority intruder whose sense
    of rotation was taken, or None. The arcs, P and Rp are those of the intruders handed to the
    DGC decision (``intruder_ids``: the perceived ones less those left to give way).
    """

    __slots__ = ("treatment", "reciprocal")

    def extra(self) -> dict:
        d = DGCRecord.extra(self)
        d["treatment"] = dict(self.treatment)
        d["reciprocal"] = self.reciprocal
        return d

    @property
    def cooperative_ids(self) -> tuple:
        """The intruders predicted along their intent or left to give way."""
        return tuple(k for k, v in self.treatment.items() if v in (COOPERATIVE, GIVE_WAY))


def _as_coop_record(rec: DGCRecord, treatment, reciprocal) -> DGCCoopRecord:
    out = DGCCoopRecord(rec.time, rec.heading_rate, rec.status, rec.side, rec._packed, rec.defining_object,
                        rec._theorem_bits, rec.intruder_ids)
    out.treatment = treatment
    out.reciprocal = reciprocal
    return out


@law_config
class DGCCoop(DGC):
    """DGC on shared intent (cooperative DGC); every `DGC` parameter, and:

    Parameters (keyword-only)
    -------------------------
    intent_sigma : float
        Standard deviation (m) of a cooperative intruder's intent-predicted position, used in
        eqs. (3) and (6) in place of the sensor's sigma: Rp = R0 + 3 intent_sigma P.
    conformance_bound : float
        Largest distance (m) between an intruder's measured (filtered) position and its
        intent-predicted one for it to be treated cooperatively; it must cover the sensor's
        filtered error and lag (with the paper's sigma of 50 m, about 11 m and V tau = 14 m).
    stale_after : float
        Age (s) beyond which an intruder's latest intent no longer counts.
    unannounced_turn : float
        Largest heading change (rad) a sender may have made since the stamp of the message held of
        it without announcing it (it changed its resolution, or the message announcing that was
        late or lost). A sender flying at V is then at most delta(a) = V a min(``unannounced_turn``, 2)
        off an intent a s old (2 V a: any turn): its sigma in eqs. (3) and (6) is ``intent_sigma`` +
        delta(a) / 3. 0 trusts every intent in the bands as exact whatever its age.
    give_way_turn : float
        The same bound (rad) for the give-way test only: a lower-priority intruder is left out only
        while its intent clears the own track by R0 + delta_g(a), delta_g(a) = V a min(max(
        ``unannounced_turn``, ``give_way_turn``), 2). The default, pi, assumes any turn since the
        stamp (delta_g = 2 V a): a vehicle that resolves re-decides every step and may fly a heading
        its last broadcast did not announce (docs/algorithm.md, "Why pairs passed inside R0 on
        ring:200"); 0 leaves it out on its intent as exact.
    intent_sigma_growth : float
        A further growth (m/s) of that standard deviation with the age of the message: an intent
        ``a`` s old counts ``intent_sigma + (intent_sigma_growth + V unannounced_turn / 3) * a``.
    give_way_horizon : float
        Time (s) over which a stand-on vehicle checks that a lower-priority cooperative
        intruder's intent clears R0 of its own current track.
    squeezed_intent : {'sensed', 'any-turn', 'stamp', 'trust'}
        How a fresh intent is read whose sender says it is squeezed (a decision since its previous
        broadcast gave up intruder margin under the squeeze rule, or found no heading at all): such
        a sender is never left out to give way (treatment 'squeezed'), and is 'sensed', the paper's
        non-cooperative intruder (its sensed state and the sensor's sigma), or 'any-turn', predicted
        along its intent with sigma ``intent_sigma`` + 2 V a / 3 (3 sigma covers any turn since the
        stamp), or 'stamp', placed at its position at the stamp of its message with the velocity it is
        sensed to fly and sigma ``intent_sigma`` + V a / 3 (3 sigma covers the V a it can have flown
        since: the disc bound), non-conforming when measured farther than ``conformance_bound`` + V a
        from there. 'trust' reads it as any other intent (the rule before).
    clear_intent : {'turn', 'plan'}
        How a clear (not resolving) sender is predicted: 'turn' from the heading its message carries
        (the heading it flew at the stamp), turning back towards its plan bearing as the clear law
        steers, at this law's ``K``, ``dt`` and ``turn_rate_limit`` (a fleet of one law), until its
        heading has come round, then along its plan (`uavdaa.guidance.intent.turn_to_plan_kernel`);
        'plan' (the default) along its plan line from its stamp position. 'turn' predicts the
        sender where it is, but flown on utm:20, utm:5, ring:200 and ring:500 it did not do better
        (docs/algorithm.md, "A clear sender turning back to its plan").

    Examples
    --------
    >>> law = DGCCoop(R0=50.0)
    >>> law.name, law.intent_sigma, law.give_way_horizon, law.unannounced_turn, round(law.give_way_turn, 6)
    ('dgc-coop', 3.0, 6.0, 0.0, 3.141593)
    >>> law.squeezed_intent, law.clear_intent
    ('sensed', 'plan')
    """

    name = "dgc-coop"
    shares_intent: ClassVar[bool] = True  # `uavdaa run --fleet dgc-coop` makes its vehicles cooperative
    intent_sigma: float = 3.0
    conformance_bound: float = 100.0
    unannounced_turn: float = 0.0
    give_way_turn: float = math.pi
    intent_sigma_growth: float = 0.0
    stale_after: float = 0.95
    give_way_horizon: float = 6.0
    squeezed_intent: str = "sensed"
    clear_intent: str = "plan"

    def validate(self):
        super().validate()
        p = self.params
        require_positive(p, ("conformance_bound", "stale_after", "give_way_horizon"))
        if p["squeezed_intent"] not in _SQUEEZED_MODES:
            raise ValueError(f"squeezed_intent: must be one of {sorted(_SQUEEZED_MODES)}, got {p['squeezed_intent']!r}")
        if p["clear_intent"] not in _CLEAR_MODES:
            raise ValueError(f"clear_intent: must be one of {list(_CLEAR_MODES)}, got {p['clear_intent']!r}")
        for key in ("intent_sigma", "intent_sigma_growth", "unannounced_turn", "give_way_turn"):
            v = p[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < float("inf"):
                raise ValueError(f"{key}: must be a non-negative number, got {v!r}")

    def prepare(self):
        super().prepare()
        forced = self._cfg.copy()
        from uavdaa.guidance._kernel import CFG_DT, CFG_HYST, CFG_K, CFG_RMAX

        forced[CFG_HYST] = _FORCE_HYSTERESIS
        self._cache("_forced_cfg", forced)
        p = self.params
        prm = np.zeros(C_SIZE)
        keys = [C_RC, C_STALE, C_BOUND, C_CAPTURE, C_R0, C_HORIZON, C_SIGMA, C_GROWTH, C_HYST_FORCED, C_TURN, C_GW_TURN,
                C_SQUEEZED, C_CLEAR_K, C_DT, C_RMAX]
        prm[keys] = (
            p["recognition_range_intruder"], p["stale_after"], p["conformance_bound"], p["capture_radius"], p["R0"],
            p["give_way_horizon"], p["intent_sigma"], p["intent_sigma_growth"], _FORCE_HYSTERESIS,
            p["unannounced_turn"], p["give_way_turn"], float(_SQUEEZED_MODES[p["squeezed_intent"]]),
            self._cfg[CFG_K] if p["clear_intent"] == "turn" else 0.0, self._cfg[CFG_DT], self._cfg[CFG_RMAX])
        self._cache("_coop_prm", prm)

    def coop_config(self):
        """The cooperative parameter vector of `uavdaa.guidance.coop_kernel` (a copy), for the fleet stepper."""
        return self._coop_prm.copy()

    def treat(self, own, world):
        """Per perceived intruder: (treatment, keep, position, velocity, sigma) for the DGC decision.

        ``treatment`` maps the id of every intruder near enough to matter (measured within the
        recognition range plus the conformance bound) to one of `TREATMENTS`; ``keep`` (N,) flags
        the intruders handed to the decision; the arrays are the perceived ones with the
        cooperative intruders' rows replaced by their intent's (`coop_kernel.treat_rows`).
        """
        treatment, keep, pos, vel, sig, _ = self._treat(own, world)
        return treatment, keep, pos, vel, sig

    def _treat(self, own, world):
        n = world.intruder_positions.shape[0]
        pos = np.array(world.intruder_positions, dtype=float, copy=True)
        vel = np.array(world.intruder_velocities, dtype=float, copy=True)
        sig = np.array(world.intruder_sigma, dtype=float, copy=True)
        ids = world.intruder_ids or tuple(f"intruder {q}" for q in range(n))
        iv = world.intents
        if iv is None:
            rel = pos - own.position
            near = np.flatnonzero(np.hypot(rel[:, 0], rel[:, 1]) < self._coop_prm[C_RC] + self._coop_prm[C_BOUND])
            return {ids[q]: NOT_SHARING for q in near}, np.ones(n, dtype=bool), pos, vel, sig, None
        code, keep = treat_rows(np.asarray(iv.others, dtype=np.int64), pos, vel, sig, float(own.position[0]),
                                float(own.position[1]), own.speed * math.cos(own.heading),
                                own.speed * math.sin(own.heading), float(iv.time), iv.shares, iv.held_stamp,
                                iv.held_slot, iv.stamp, iv.position, iv.speed, iv.resolving, iv.aim, iv.plan,
                                iv.rank, iv.own_rank, self._coop_prm, iv.squeezed_table(), iv.heading_table())
        return {ids[q]: TREATMENTS[x] for q, x in enumerate(code) if x >= 0}, keep, pos, vel, sig, code

    def command(self, own, world, memory=None) -> Command:
        """Heading rate (rad/s) with its `DGCCoopRecord`; memory as `DGC`'s."""
        treatment, keep, pos, vel, sig, code = self._treat(own, world)
        ids = world.intruder_ids or tuple(f"intruder {q}" for q in range(len(keep)))
        cov = world.intruder_cov
        if cov is not None:
            cov = np.array(cov, dtype=float, copy=True)
            predicted = (COOPERATIVE, SQUEEZED) if self.squeezed_intent in ("any-turn", "stamp") else (COOPERATIVE,)
            coop = np.array([treatment.get(i) in predicted for i in ids], dtype=bool)
            if coop.any():
                cov[coop] = np.eye(2) * (sig[coop] ** 2)[:, None, None]  # sigma(a), isotropic
            cov = cov[keep]
        kept = np.flatnonzero(keep)
        seen = dataclasses.replace(world, intruder_positions=pos[keep], intruder_velocities=vel[keep],
                                   intruder_sigma=sig[keep], intruder_cov=cov,
                                   intruder_ids=tuple(ids[q] for q in kept), intents=None)
        c = DGC.command(self, own, seen, memory)
        reciprocal = None
        iv = world.intents
        rec = c.record
        if iv is not None and rec.status == "resolving" and rec.defining_object in seen.intruder_ids:
            q = int(kept[seen.intruder_ids.index(rec.defining_object)])
            theirs = reciprocal_side(RESOLVING, SIDE_CODES[rec.side], int(code[q]), int(iv.others[q]), iv.held_stamp,
                                     iv.held_slot, iv.stamp, iv.resolving, iv.side, iv.defining, iv.rank,
                                     iv.own_rank, iv.own_index)
            if theirs != 0:
                # the reciprocal rule: the give-way vehicle takes the stand-on vehicle's sense of rotation
                c = self._forced(own, seen, theirs, rec.defining_object)
                reciprocal = rec.defining_object
                rec = c.record
        record = _as_coop_record(rec, treatment, reciprocal)
        return Command(c.heading_rate, record, c.memory)

    def _forced(self, own, world, side, defining):
        """The DGC decision with the side ``side`` kept (the commitment of eq. 12 made unconditional)."""
        return self._decide(own, world, (side, ("intruder", defining)), self._forced_cfg, True)
