"""Cooperative DGC's compiled steps around the DGC decision, shared by `DGCCoop` and the fleet stepper.

`DGCCoop.command` (the step loop) and the compiled fleet stepper (`uavdaa.sim.fleet`) make the
same decision from the same three kernels: `treat_rows` (the conformance monitor, the intent
prediction and the give-way test of `uavdaa.guidance.intent.treat_kernel`, applied to the
perceived intruders' rows), the DGC decision (`dgc_decide`) on the rows kept, and
`reciprocal_side` (the reciprocal rule), then, when it names a side, the DGC decision again with
that side kept. ``prm`` is the law's parameter vector in the C_* layout (`DGCCoop.coop_config`).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.guidance._kernel import RESOLVING
from uavdaa.guidance.intent import SQ_ANY_TURN, SQ_STAMP, T_COOPERATIVE, T_GIVE_WAY, T_SQUEEZED, age_margin_kernel, treat_kernel

# layout of the cooperative parameter vector prm
(C_RC, C_STALE, C_BOUND, C_CAPTURE, C_R0, C_HORIZON, C_SIGMA, C_GROWTH, C_HYST_FORCED, C_TURN, C_GW_TURN,
 C_SQUEEZED, C_CLEAR_K, C_DT, C_RMAX) = range(15)
C_SIZE = 15
# C_SQUEEZED: how a fresh intent whose sender says it is squeezed is read (`DGCCoop.squeezed_intent`):
# `intent.SQ_SENSED` (1) its sensed row, `SQ_ANY_TURN` (2) its intent with the any-turn bound, `SQ_TRUST` (0)
# as any other, `SQ_STAMP` (3) where it broadcast with the disc bound
# C_CLEAR_K: the clear law's gain K with which a clear sender is predicted turning back to its plan from the
# heading its message carries (`DGCCoop.clear_intent` 'turn'), 0 for along its plan line ('plan'); C_DT, C_RMAX
# the law's step and turn-rate limit (0: none) for that prediction


@numba.njit(cache=True)
def treat_rows(others, pos, vel, sig, own_x, own_y, own_vx, own_vy, time, shares, held_stamp, held_slot, stamp,
               position, speed, resolving, aim, plan, rank, own_rank, prm, squeezed, heading):
    """Per perceived intruder, the cooperative treatment; the rows of the cooperative ones replaced.

    ``others`` (N,) are the intruders' table rows, ``pos``/``vel``/``sig`` (N, 2)/(N, 2)/(N,) what
    the sensors give (m, m/s, m), changed in place: a cooperative intruder gets its intent's
    position and velocity and the sigma of its intent's age (`uavdaa.guidance.intent.age_margin_kernel`:
    ``intent_sigma + (intent_sigma_growth + V min(unannounced_turn, 2) / 3) * age``), a give-way intruder
    within R0 + delta_g(age) of the own track being taken back into the bands (delta_g = 2 V age with
    the default ``give_way_turn`` of pi: wherever it turned since its stamp); a give-way
    intruder its intent's position and velocity. Only the intruders measured within the
    recognition range plus the conformance bound are treated. ``heading`` (V, K) are the headings the
    messages carry: a clear sender is predicted turning back to its plan from it (``prm[C_CLEAR_K]`` > 0,
    `treat_kernel`). Returns ``(code, keep)``: (N,) the
    treatment codes of `treat_kernel` (-1: too far to be treated) and (N,) bool, the rows handed to
    the DGC decision (all but the give-way ones).
    """
    n = pos.shape[0]
    code = np.full(n, -1, dtype=np.int64)
    keep = np.ones(n, dtype=np.bool_)
    reach = prm[C_RC] + prm[C_BOUND]
    # one pass gathers the near rows (their table rows and measured positions); the work arrays are
    # two allocations (fleet speed: this runs once per cooperative decision)
    iw = np.empty(2 * n, dtype=np.int64)
    near = iw[:n]
    v = iw[n:]
    meas = np.empty((n, 2))
    m = 0
    for q in range(n):
        if math.hypot(pos[q, 0] - own_x, pos[q, 1] - own_y) < reach:
            near[m] = q
            v[m] = others[q]
            meas[m, 0] = pos[q, 0]
            meas[m, 1] = pos[q, 1]
            m += 1
    if m == 0:
        return code, keep
    work = np.empty((2, m, 2))
    ipos = work[0]
    ivel = work[1]
    work1 = np.zeros(2 * m)
    age = work1[:m]
    isig = work1[m:]
    c = treat_kernel(v[:m], meas[:m], time, shares, held_stamp, held_slot, stamp, position, speed, resolving,
                     aim, plan, rank, own_rank, own_x, own_y, own_vx, own_vy, prm[C_STALE], prm[C_BOUND],
                     prm[C_CAPTURE], prm[C_R0], prm[C_HORIZON], ipos, ivel, age, squeezed,
                     int(prm[C_SQUEEZED]), heading, prm[C_CLEAR_K], prm[C_DT], prm[C_RMAX])
    # an aged intent's sigma and the give-way margin (`DGCCoop.unannounced_turn`, `give_way_turn`,
    # `intent_sigma_growth`)
    age_margin_kernel(c, ipos, ivel, age, prm[C_SIGMA], prm[C_GROWTH], prm[C_TURN], prm[C_GW_TURN], own_x, own_y,
                      own_vx, own_vy, prm[C_R0], prm[C_HORIZON], isig)
    mode = int(prm[C_SQUEEZED])
    for r in range(m):
        q = near[r]
        code[q] = c[r]
        if c[r] == T_COOPERATIVE or c[r] == T_GIVE_WAY or (c[r] == T_SQUEEZED and mode == SQ_ANY_TURN):
            pos[q, 0] = ipos[r, 0]
            pos[q, 1] = ipos[r, 1]
            vel[q, 0] = ivel[r, 0]
            vel[q, 1] = ivel[r, 1]
            if c[r] == T_GIVE_WAY:
                keep[q] = False
            else:
                sig[q] = isig[r]
        elif c[r] == T_SQUEEZED and mode == SQ_STAMP:
            # the sender is within V a of where it broadcast (a the message's age): there, with the disc
            # bound in its sigma (3 sigma = 3 intent_sigma + V a), at the velocity it is sensed to fly
            j = v[r]
            pos[q, 0] = ipos[r, 0]
            pos[q, 1] = ipos[r, 1]
            sig[q] = prm[C_SIGMA] + age[r] * (speed[j, held_slot[j]] + 3.0 * prm[C_GROWTH]) / 3.0
    return code, keep


@numba.njit(cache=True)
def reciprocal_side(status, side, owner_code, j, held_stamp, held_slot, stamp, resolving, side_tab, defining, rank,
                    own_rank, own_index):
    """The reciprocal rule: the side (+1 left, -1 right) a decision must take instead of ``side``, or 0.

    A decision resolving (``status``) against a cooperative intruder (``owner_code`` its treatment,
    ``j`` its table row) of higher priority (lower ``rank``) whose latest intent held says it is
    itself resolving against this vehicle (``own_index``) on a side other than ``side`` takes that
    side: of two cooperative vehicles the give-way one turns as the stand-on one does.
    """
    if status != RESOLVING or owner_code != T_COOPERATIVE or j < 0:
        return 0
    st = held_stamp[j]
    q = held_slot[j]
    if not (st > -np.inf and st < np.inf) or stamp[j, q] != st:
        return 0
    theirs = side_tab[j, q]
    if rank[j] < own_rank and resolving[j, q] and defining[j, q] == own_index and theirs != 0 and theirs != side:
        return theirs
    return 0
