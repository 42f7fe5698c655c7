"""The fast fleet stepper: every vehicle's sensing, DGC decision and motion in compiled loops.

`uavdaa.sim.engine.simulate` is the readable reference (and the test oracle); this module flies
the same scenarios, for fleets in which every vehicle flies 'dgc', 'dgc-coop', 'straight', 'apf' or 'pso', with the
same semantics step for step (cooperative vehicles, the intent network and departures included), and scales
to 10 000 vehicles:

* one compiled step (`_step`) does sensing, all decisions (the compiled `dgc_decide` called from a
  numba loop over vehicles, each vehicle's intruders given as a CSR row, for DGC-coop first treated by
  `coop_kernel.treat_rows` and checked by `coop_kernel.reciprocal_side` as `DGCCoop.command` does; the
  intent network's `intent_tick` before sensing, departures after motion; APF's `apf_rate_kernel` on
  the same row; PSO's `pso_follow_rate` along the plan made before flight), kinematics, metrics and
  arrivals; a compiled run loop (`_run`) repeats it, so a whole flight costs one Python call;
* **dense sensing** reproduces the engine exactly: the same noise draws from the same
  `numpy.random.Generator` in the same order (observers x targets x 2 positions, then velocities),
  the same low-pass arithmetic, every active vehicle handed to every observer. Its cost is
  O(observers x vehicles) per step, for small fleets and the single-intruder campaigns;
* **sparse sensing** is O(N log N) per step: a uniform-grid neighbour search
  (`uavdaa.sim.spatial`) finds each observer's candidate intruders, and only those pairs carry a
  filter. It relies on the low-pass filter being linear: an estimate is the filtered true track of
  the target (one per target, shared by all observers) plus an observer-target noise that is an
  AR(1) process with known marginal and transition laws. A pair's noise is drawn from its exact
  marginal when the pair first becomes a candidate and propagated exactly over any gap when it
  returns, so estimates have the engine's distribution (not its draws). Candidates are the targets
  whose filtered track lies within the recognition range plus 7.75 noise standard deviations
  (a missed recognition has probability below 1e-13 per pair and step); the guidance kernel
  applies the exact recognition test to the estimate as in the engine.

Both engines share the setup (`uavdaa.sim.setup`: zones in force, initial headings, step count,
laws), the arc step (`uavdaa.kinematics.arc_step_kernel`), the laws' compiled
cores (`straight_heading_rate`, `apf_rate_kernel`, `pso_follow_rate`; PSO plans with `PSO.optimise` on
both) and the metrics (`uavdaa.sim.metrics`). What this stepper does not fly it refuses by name
(`fleet_unsupported`): recorded trajectories, the Kalman filter, laws other than DGC, DGC-coop, straight,
APF and PSO (and subclasses of them), sensor dropouts with sparse sensing, PSO vehicles departing after 0,
dgc-coop with probability 'exact'. It keeps no decision records (``records`` is empty; the ownship's
side switches are counted inside the loop), and ``compute_time`` apportions the measured wall time of the run to the vehicles
by their numbers of decisions. See docs/performance.md.

The dense-traffic baselines MVP, VO and ORCA fly here too (`_decide_baseline`, on the compiled cores
their laws' ``command`` calls in the step loop: `mvp_kernel.mvp_decide`, whose pairs in resolution are
kept as a flag row per MVP vehicle in ``net[23]``; `vo_kernel.vo_rate`; `orca_kernel.orca_decide`, the
port of RVO2 with its obstacles, the zones). See docs/baselines.md.
"""
from __future__ import annotations

import functools
import math
import time as _time

import numba
import numpy as np

from uavdaa.dynamics import fleet_refusal
from uavdaa.guidance.dgc import (
    CFG_DT,
    CFG_HYST,
    CFG_K,
    CFG_PLAG,
    CFG_R0,
    CFG_RC,
    CFG_RMAX,
    CFG_SIZE,
    CLEAR,
    ESCAPE,
    INSIDE,
    RESOLVING,
    decision_squeezed,
    dgc_decide_3d,
    packed_recognised,
)
from uavdaa.guidance.apf import apf_rate_kernel, obstacle_circles
from uavdaa.guidance.coop_kernel import C_BOUND, C_HYST_FORCED, C_RC, C_SIZE, reciprocal_side, treat_rows
from uavdaa.guidance.mvp_kernel import M_SIZE, MODE_NAVIGATING, mvp_decide
from uavdaa.guidance.orca_kernel import O_SIZE, ORCA_RESOLVING, orca_decide
from uavdaa.guidance.pso import pso_follow_rate
from uavdaa.guidance.vo_kernel import V_SIZE, VO_ESCAPE, vo_rate
from uavdaa.guidance.straight import straight_heading_rate
from uavdaa.kinematics import arc_step_kernel
from uavdaa.sim.metrics import (
    A_CAND,
    A_CAND_LAST,
    A_DEC_LAST,
    A_FLEET_OBS,
    A_FLEET_VEH,
    A_LAST_SIDE,
    A_LOST,
    A_REC,
    A_REC_LAST,
    A_SWITCHES,
    count_episode,
    metrics_dict,
    new_accumulator,
    step_metrics,
)
from uavdaa.sim.intent import IntentNetwork, has_intent, intent_tick
from uavdaa.sim.result import SimResult
from uavdaa.sim.setup import as_scenario, initial_headings, polygon_set, resolve_laws, steps_max
from uavdaa.sim.spatial import grid_neighbours

__all__ = ["FleetStepper", "fleet_unsupported", "simulate_batch", "simulate_fleet"]

# vehicle codes
LAW_DGC, LAW_STRAIGHT, LAW_APF, LAW_PSO, LAW_DGC_COOP = 0, 1, 2, 3, 4
LAW_MVP, LAW_VO, LAW_ORCA = 5, 6, 7  # the dense-traffic baselines (docs/baselines.md)
# layout of a vehicle's row of `aux` (the parameters of the laws other than DGC and straight)
(APF_K_WAY, APF_K_IN, APF_K_OBS, APF_R0, APF_IN_RANGE, APF_OBS_RANGE, APF_RMAX) = range(7)
(PSO_R_START, PSO_K, PSO_RMAX, PSO_M, PSO_KNOTS) = range(5)
SEES_ALL, SEES_OBSTACLES, SEES_NONE = 0, 1, 2
FILTER_LOWPASS, FILTER_PREDICT, FILTER_NONE = 0, 1, 2
DENSE, SPARSE = 0, 1

# layout of the parameter vector P
(P_DT, P_R0, P_CAPTURE, P_STEPS, P_RMAX, P_SIGMA, P_VSIGMA, P_ALPHA, P_FILTER, P_RC, P_SIG_ISO, P_KEEP,
 P_MARGIN_K, P_PAIR_H, P_DROPOUT) = range(15)
P_SIZE = 15


DENSE_MAX = 64  # 'auto' sensing is dense up to this many vehicles
MARGIN_SIGMAS = 7.75  # exp(-7.75^2 / 2) < 1e-13: chance that noise carries a non-candidate inside R_RC
KEEP_CORRELATION = 1e-9  # drop a pair's noise state once its correlation with the future is below this


# ----------------------------------------------------------------------------- compiled core
@numba.njit(cache=True)
def _sense_dense(k, P, pos, vel, observer, obs_row, active, deciding, e_pos, e_vel, rng):
    """The engine's sensing, draw for draw: every observer measures every target, then filters.

    Returns CSR arrays over the deciding vehicles: each active observer's row holds every other
    active vehicle, in index order, as engine.simulate passes them.
    """
    n = pos.shape[0]
    n_obs = e_pos.shape[0]
    if n_obs > 0:
        zp = np.empty((n_obs, n, 2))
        zv = np.empty((n_obs, n, 2))
        for r in range(n_obs):
            for j in range(n):
                for c in range(2):
                    zp[r, j, c] = rng.standard_normal()
        for r in range(n_obs):
            for j in range(n):
                for c in range(2):
                    zv[r, j, c] = rng.standard_normal()
        drop = P[P_DROPOUT]
        lost = np.zeros((n_obs, n), dtype=np.bool_)
        if drop > 0.0:
            for r in range(n_obs):
                for j in range(n):
                    lost[r, j] = rng.random() < drop
        sig = P[P_SIGMA]
        vs = P[P_VSIGMA]
        alpha = P[P_ALPHA]
        kind = int(P[P_FILTER])
        dt = P[P_DT]
        first = k == 0
        # sim.sensing.LowPassFilter / NoFilter, element by element; a lost measurement is NaN and the
        # filter predicts through it; an estimate that never had a measurement starts at the next one
        for r in range(n_obs):
            for j in range(n):
                got = not lost[r, j]
                has = not math.isnan(e_pos[r, j, 0])
                for c in range(2):
                    mp = pos[j, c] + zp[r, j, c] * sig if got else np.nan
                    mv = vel[j, c] + zv[r, j, c] * vs if got else np.nan
                    if first or kind == FILTER_NONE:
                        e_pos[r, j, c] = mp
                        e_vel[r, j, c] = mv
                        continue
                    if kind == FILTER_PREDICT and not math.isnan(e_vel[r, j, c]):
                        e_pos[r, j, c] = e_pos[r, j, c] + e_vel[r, j, c] * dt
                    if got:
                        if has:
                            e_pos[r, j, c] += alpha * (mp - e_pos[r, j, c])
                        else:
                            e_pos[r, j, c] = mp
                        if vs == 0.0:
                            e_vel[r, j, c] = mv
                        elif has:
                            e_vel[r, j, c] = e_vel[r, j, c] + alpha * (mv - e_vel[r, j, c])
                        else:
                            e_vel[r, j, c] = mv
    n_act = 0
    for j in range(n):
        if active[j]:
            n_act += 1
    indptr = np.zeros(n + 1, dtype=np.int64)
    m = 0
    for i in range(n):
        indptr[i] = m
        if active[i] and deciding[i] and observer[i]:
            m += n_act - 1
    indptr[n] = m
    nb_pos = np.empty((m, 2))
    nb_vel = np.empty((m, 2))
    idx = np.empty(m, dtype=np.int64)
    q = 0
    for i in range(n):
        if not (active[i] and deciding[i] and observer[i]):
            continue
        r = obs_row[i]
        for j in range(n):
            if j != i and active[j]:
                idx[q] = j
                nb_pos[q, 0] = e_pos[r, j, 0]
                nb_pos[q, 1] = e_pos[r, j, 1]
                nb_vel[q, 0] = e_vel[r, j, 0]
                nb_vel[q, 1] = e_vel[r, j, 1]
                q += 1
    return indptr, idx, nb_pos, nb_vel


@numba.njit(cache=True)
def _ar1_var(s, a, b, k):
    """Variance of the filtered noise k steps after the first measurement (x_0 = s z_0)."""
    if b <= 0.0:
        return s * s
    b2k = b ** (2 * k)
    return s * s * (b2k + a * a * (1.0 - b2k) / (1.0 - b * b))


@numba.njit(cache=True)
def _ar1_gap(s, a, b, d):
    """(coefficient, innovation std) of the filtered noise over d >= 1 steps."""
    if b <= 0.0:
        return 0.0, s
    b2d = b ** (2 * d)
    return b ** d, s * a * math.sqrt((1.0 - b2d) / (1.0 - b * b))


@numba.njit(cache=True)
def _sense_sparse(k, P, pos, vel, active, querying, S, Sv, keys, noise, last, rng):
    """Sensing of candidate pairs only; see the module notes. Returns CSR rows and the new pair state."""
    n = pos.shape[0]
    sig = P[P_SIGMA]
    vs = P[P_VSIGMA]
    alpha = P[P_ALPHA]
    kind = int(P[P_FILTER])
    dt = P[P_DT]
    a = 1.0 if kind == FILTER_NONE else alpha
    b = 1.0 - a
    # filtered true tracks, one per target
    for j in range(n):
        for c in range(2):
            if k == 0 or kind == FILTER_NONE:
                S[j, c] = pos[j, c]
            else:
                if kind == FILTER_PREDICT:
                    S[j, c] = S[j, c] + Sv[j, c] * dt
                S[j, c] += alpha * (pos[j, c] - S[j, c])
            if k == 0 or kind == FILTER_NONE or vs == 0.0:
                Sv[j, c] = vel[j, c]
            else:
                Sv[j, c] = Sv[j, c] + alpha * (vel[j, c] - Sv[j, c])
    var_p = _ar1_var(sig, a, b, k)
    var_v = _ar1_var(vs, a, b, k)
    sd_p = math.sqrt(var_p)
    sd_v = math.sqrt(var_v)
    radius = P[P_RC] + max(1.0, P[P_MARGIN_K] * sd_p)
    indptr, idx = grid_neighbours(pos[:, 0].copy(), pos[:, 1].copy(), querying, S[:, 0].copy(), S[:, 1].copy(),
                                  active, radius, True)
    m = idx.shape[0]
    nb_pos = np.empty((m, 2))
    nb_vel = np.empty((m, 2))
    mo = keys.shape[0]
    keep = int(P[P_KEEP])
    out_keys = np.empty(m + mo, dtype=np.int64)
    out_noise = np.empty((m + mo, 4))
    out_last = np.empty(m + mo, dtype=np.int64)
    cp1, ip1 = _ar1_gap(sig, a, b, 1)
    cv1, iv1 = _ar1_gap(vs, a, b, 1)
    p = 0
    w = 0
    for i in range(n):
        for q in range(indptr[i], indptr[i + 1]):
            j = idx[q]
            key = np.int64(i) * n + j
            while p < mo and keys[p] < key:
                if k - last[p] < keep:
                    out_keys[w] = keys[p]
                    out_last[w] = last[p]
                    for c in range(4):
                        out_noise[w, c] = noise[p, c]
                    w += 1
                p += 1
            nx = 0.0
            ny = 0.0
            nvx = 0.0
            nvy = 0.0
            if p < mo and keys[p] == key:
                d = k - last[p]
                if d == 1:  # the usual gap, computed once per step
                    cp, ip, cv, iv = cp1, ip1, cv1, iv1
                else:
                    cp, ip = _ar1_gap(sig, a, b, d)
                    cv, iv = _ar1_gap(vs, a, b, d)
                if sig > 0.0:
                    nx = cp * noise[p, 0] + ip * rng.standard_normal()
                    ny = cp * noise[p, 1] + ip * rng.standard_normal()
                if vs > 0.0:
                    nvx = cv * noise[p, 2] + iv * rng.standard_normal()
                    nvy = cv * noise[p, 3] + iv * rng.standard_normal()
                p += 1
            else:
                if sig > 0.0:
                    nx = sd_p * rng.standard_normal()
                    ny = sd_p * rng.standard_normal()
                if vs > 0.0:
                    nvx = sd_v * rng.standard_normal()
                    nvy = sd_v * rng.standard_normal()
            out_keys[w] = key
            out_last[w] = k
            out_noise[w, 0] = nx
            out_noise[w, 1] = ny
            out_noise[w, 2] = nvx
            out_noise[w, 3] = nvy
            w += 1
            nb_pos[q, 0] = S[j, 0] + nx
            nb_pos[q, 1] = S[j, 1] + ny
            if vs > 0.0:
                nb_vel[q, 0] = Sv[j, 0] + nvx
                nb_vel[q, 1] = Sv[j, 1] + nvy
            else:
                nb_vel[q, 0] = Sv[j, 0]
                nb_vel[q, 1] = Sv[j, 1]
    while p < mo:
        if k - last[p] < keep:
            out_keys[w] = keys[p]
            out_last[w] = last[p]
            for c in range(4):
                out_noise[w, c] = noise[p, c]
            w += 1
        p += 1
    return indptr, idx, nb_pos, nb_vel, out_keys[:w].copy(), out_noise[:w].copy(), out_last[:w].copy()


@numba.njit(cache=True)
def _decide_all(pos, heading, speed, goal, active, law, sees, cfgs, commit, prev_side, prev_key, decisions, u, A,
                poly_x, poly_y, poly_off, poly_rc, indptr, idx, nb_pos, nb_vel, sig_iso, aux, poly_c, net, t):
    """Every active vehicle's decision: the compiled DGC kernel on its CSR row of intruders, or the
    compiled straight, APF (eq. 23, `apf_rate_kernel`) or PSO plan-following (`pso_follow_rate`) law.

    The memory of a DGC vehicle is what `DGC.command` keeps: the side it resolved on and the
    object that defined the edge, by a stable key (``prev_key``: vehicle index j >= 0 for an
    intruder, -2 - p for polygon p, -1 for none), mapped to the kernel's object index of this call.

    A cooperative vehicle flying DGC-coop decides as `DGCCoop.command`: `treat_rows` on its row
    (``net``: the intent network's arrays, ``t`` the time), the DGC kernel on the rows kept, then
    `reciprocal_side` and, when it names a side, the kernel again with that side kept; every
    cooperative vehicle's decision is what its next broadcast says of its resolution, and a squeezed
    decision (escape, inside, or intruder margin given up: `DGCRecord.squeezed`) marks the next
    broadcast squeezed (``net[25]``).
    """
    coop, m_stamp, m_pos, m_speed, m_resolving, m_side, m_aim, m_defining = net[0], net[2], net[3], net[4], net[5], \
        net[6], net[7], net[8]
    r_stamp, r_slot, res_resolving, res_side, res_aim, res_defining, plan, rank = net[9], net[10], net[16], net[17], \
        net[18], net[19], net[20], net[21]
    n = pos.shape[0]
    m = nb_pos.shape[0]
    nb_sig = np.full(m, sig_iso)
    no_cov = np.empty((0, 2, 2))  # the fleet has no Kalman filter: the kernel uses the isotropic sigmas
    no_vert = np.empty((0, 3))  # no vertical: `dgc_decide_3d` with these is `dgc_decide`, without its two
    # allocations per call
    no_own = np.empty(4)
    no_code = np.empty(0, dtype=np.int64)
    state = np.empty(7)  # [x, y, heading, speed, goal, turn rate]: the last step's command (DGC's roll-in)
    cand = 0
    rec = 0
    dec = 0
    for i in range(n):
        state[6] = u[i]
        u[i] = 0.0
        if not active[i]:
            continue
        dec += 1
        decisions[i] += 1
        cfg = cfgs[i]
        if law[i] == LAW_STRAIGHT:
            u[i] = straight_heading_rate(pos[i, 0], pos[i, 1], heading[i], goal[i, 0], goal[i, 1], cfg[CFG_K],
                                         cfg[CFG_RMAX])
            continue
        a = aux[i]
        if law[i] == LAW_PSO:
            M = int(a[PSO_M])
            u[i] = pso_follow_rate(pos[i, 0], pos[i, 1], heading[i], goal[i, 0], goal[i, 1], a[PSO_R_START],
                                   a[PSO_KNOTS:PSO_KNOTS + M + 1], a[PSO_K], a[PSO_RMAX])
            continue
        if law[i] == LAW_APF:
            lo = indptr[i]
            hi = indptr[i + 1] if sees[i] == SEES_ALL else lo
            J = 0 if sees[i] == SEES_NONE else poly_c.shape[0]
            ui = apf_rate_kernel(pos[i, 0], pos[i, 1], heading[i], goal[i, 0], goal[i, 1], nb_pos[lo:hi],
                                 poly_c[:J, 0], poly_c[:J, 1], poly_c[:J, 2], a[APF_K_WAY], a[APF_K_IN], a[APF_K_OBS],
                                 a[APF_R0], a[APF_IN_RANGE], a[APF_OBS_RANGE])
            r = a[APF_RMAX]
            if r > 0.0:
                ui = max(-r, min(r, ui))
            u[i] = ui
            continue
        if law[i] == LAW_MVP or law[i] == LAW_VO or law[i] == LAW_ORCA:
            cand += _decide_baseline(i, pos, heading, speed, goal, law[i], sees[i], u, A, poly_x, poly_y, poly_off,
                                     poly_rc, indptr, idx, nb_pos, nb_vel, a, net[23])
            continue
        state[0] = pos[i, 0]
        state[1] = pos[i, 1]
        state[2] = heading[i]
        state[3] = speed[i]
        state[4] = goal[i, 0]
        state[5] = goal[i, 1]
        lo = indptr[i]
        hi = indptr[i + 1]
        if sees[i] != SEES_ALL:
            lo = hi
        if sees[i] == SEES_NONE:
            px = poly_x[:0]
            py = poly_y[:0]
            po = poly_off[:1]
            prc = poly_rc[:0]
        else:
            px = poly_x
            py = poly_y
            po = poly_off
            prc = poly_rc
        # the row's views: this vehicle's rows are its own (no other decision reads them), so
        # DGC-coop's treatment changes them in place and drops the give-way rows by moving the
        # kept ones to the front, in order
        r_pos = nb_pos[lo:hi]
        r_vel = nb_vel[lo:hi]
        r_sig = nb_sig[lo:hi]
        r_idx = idx[lo:hi]
        treated = law[i] == LAW_DGC_COOP and coop[i] and hi > lo
        code = no_code
        if treated:  # DGCCoop.treat: the cooperative intruders on their intent, the give-way ones left out
            code, keep = treat_rows(r_idx, r_pos, r_vel, r_sig, pos[i, 0], pos[i, 1], speed[i] * math.cos(heading[i]),
                                    speed[i] * math.sin(heading[i]), t, coop, r_stamp[i], r_slot[i], m_stamp, m_pos,
                                    m_speed, m_resolving, m_aim, plan, rank, rank[i], a[:C_SIZE], net[24], net[26])
            w = 0
            for q in range(hi - lo):
                if keep[q]:
                    if w < q:
                        r_pos[w, 0] = r_pos[q, 0]
                        r_pos[w, 1] = r_pos[q, 1]
                        r_vel[w, 0] = r_vel[q, 0]
                        r_vel[w, 1] = r_vel[q, 1]
                        r_sig[w] = r_sig[q]
                        r_idx[w] = r_idx[q]
                        code[w] = code[q]
                    w += 1
            if w < hi - lo:
                r_pos = r_pos[:w]
                r_vel = r_vel[:w]
                r_sig = r_sig[:w]
                r_idx = r_idx[:w]
        N = r_idx.shape[0]
        prev = 0
        prev_owner = -1
        if commit[i] and prev_side[i] != 0:
            prev = prev_side[i]
            key = prev_key[i]
            if key <= -2:
                prev_owner = N + (-2 - key)
            elif key >= 0:
                for q in range(N):
                    if r_idx[q] == key:
                        prev_owner = q
                        break
        res = dgc_decide_3d(state, px, py, po, prc, r_pos, r_vel, r_sig, cfg, prev, prev_owner, no_cov, no_vert,
                            no_own)
        if treated and res[1] == RESOLVING and 0 <= res[3] < N:
            theirs = reciprocal_side(res[1], res[2], code[res[3]], r_idx[res[3]], r_stamp[i], r_slot[i], m_stamp,
                                     m_resolving, m_side, m_defining, rank, rank[i], i)
            if theirs != 0:  # the reciprocal rule (DGCCoop._forced): the stand-on vehicle's side, kept
                forced = cfg.copy()
                forced[CFG_HYST] = a[C_HYST_FORCED]
                res = dgc_decide_3d(state, px, py, po, prc, r_pos, r_vel, r_sig, forced, theirs, res[3], no_cov,
                                    no_vert, no_own)
        if sees[i] == SEES_ALL:
            cand += N
            for q in range(N):
                if packed_recognised(res[5], q):
                    rec += 1
        u[i] = res[0]
        status = res[1]
        side = res[2]
        owner = res[3]
        if i == 0:
            count_episode(A, status != CLEAR)
        if coop[i]:  # what its next broadcast says (IntentNetwork.decided)
            res_resolving[i] = status == RESOLVING
            res_side[i] = side if status == RESOLVING else 0
            res_aim[i] = res[5][3] if status == RESOLVING else np.nan
            res_defining[i] = r_idx[owner] if status == RESOLVING and 0 <= owner < N else -1
            if decision_squeezed(status, res[5]):  # as DGCRecord.squeezed
                net[25][i] = True
        if status == RESOLVING:
            prev_side[i] = side
            if owner < 0:
                prev_key[i] = -1
            elif owner < N:
                prev_key[i] = r_idx[owner]
            else:
                prev_key[i] = -2 - (owner - N)
            if i == 0:
                if A[A_LAST_SIDE] != 0.0 and side != A[A_LAST_SIDE]:
                    A[A_SWITCHES] += 1.0
                A[A_LAST_SIDE] = side
        else:
            prev_side[i] = 0
            prev_key[i] = -1
    A[A_CAND] += cand
    A[A_REC] += rec
    A[A_CAND_LAST] = cand
    A[A_REC_LAST] = rec
    A[A_DEC_LAST] = dec


@numba.njit(cache=True)
def _decide_baseline(i, pos, heading, speed, goal, code, sees, u, A, poly_x, poly_y, poly_off, poly_rc, indptr, idx,
                     nb_pos, nb_vel, a, mem):
    """Vehicle i's decision with a dense-traffic baseline, the compiled core its law's ``command`` calls
    in the step loop: MVP (`mvp_decide`; its pairs in resolution kept in ``mem``, the row ``a[M_SIZE]``
    of flags over vehicle indices then zone indices), VO (`vo_rate`), ORCA (`orca_decide`, the port of
    RVO2, among the zones as RVO2's obstacles). Returns the intruders handed to it."""
    lo = indptr[i]
    hi = indptr[i + 1] if sees == SEES_ALL else lo
    J = 0 if sees == SEES_NONE else poly_off.shape[0] - 1
    po = poly_off[:J + 1]
    m = hi - lo
    n = pos.shape[0]
    if code == LAW_MVP:
        row = mem[int(a[M_SIZE])]
        was = np.zeros(m + J, dtype=np.bool_)
        for q in range(m):
            was[q] = row[idx[lo + q]]
        for p in range(J):
            was[m + p] = row[n + p]
        conflict = np.zeros(m + J, dtype=np.bool_)
        keep = np.zeros(m + J, dtype=np.bool_)
        ui, mode, _ = mvp_decide(pos[i, 0], pos[i, 1], heading[i], speed[i], goal[i, 0], goal[i, 1], nb_pos[lo:hi],
                                 nb_vel[lo:hi], poly_x, poly_y, po, a[:M_SIZE], was, conflict, keep)
        row[:] = False
        for q in range(m):
            if keep[q]:
                row[idx[lo + q]] = True
        for p in range(J):
            if keep[m + p]:
                row[n + p] = True
        resolving = mode != MODE_NAVIGATING
    elif code == LAW_VO:
        ui, _, status = vo_rate(pos[i, 0], pos[i, 1], heading[i], speed[i], goal[i, 0], goal[i, 1], nb_pos[lo:hi],
                                nb_vel[lo:hi], poly_x, poly_y, po, a[:V_SIZE])
        resolving = status == VO_ESCAPE
    else:  # LAW_ORCA, the zones it sees as RVO2's obstacles
        ui, _, _, _, status, _ = orca_decide(pos[i, 0], pos[i, 1], heading[i], speed[i], goal[i, 0], goal[i, 1],
                                             nb_pos[lo:hi], nb_vel[lo:hi], poly_x, poly_y, po, poly_rc[:J],
                                             a[:O_SIZE])
        resolving = status == ORCA_RESOLVING
    u[i] = ui
    if i == 0:
        count_episode(A, resolving)
    return m


@numba.njit(cache=True)
def _step(k, mode, P, pos, heading, speed, vel, goal, active, law, sees, observer, obs_row, cfgs, commit,
          prev_side, prev_key, arrived_at, decisions, u, A, poly_x, poly_y, poly_off, poly_rc, e_pos, e_vel, S, Sv,
          keys, noise, last, own_dobs, own_dveh, rng, aux, poly_c, hist, net, irng, dep):
    """One step k -> k + 1 of engine.simulate's loop for the whole fleet; returns the pair state.

    ``hist`` = (positions, headings, commands, ownship's obstacle distances, its vehicle distances),
    (steps + 1, ...) arrays filled with NaN that get row k + 1 (the commands row k) as the step
    loop records them, before the step's arrivals; zero rows for no record. ``net`` is the intent
    network's state (`FleetStepper._net`: `IntentNetwork.arrays`, the plans, the ranks, its
    settings (empty: no network)), ``irng`` its generator (the loss draws), ``dep`` (enters_at,
    departing, departed_at) the departures."""
    n = pos.shape[0]
    dt = P[P_DT]
    settings = net[22]
    if settings.shape[0] > 0:  # the intent network's step k (IntentNetwork.tick), before sensing
        intent_tick(k, settings, pos, speed, active, net[0], net[1], net[2], net[3], net[4], net[5], net[6], net[7],
                    net[8], net[9], net[10], net[11], net[12], net[13], net[14], net[15], net[16], net[17], net[18],
                    net[19], irng, net[24], net[25], heading, net[26])
    guided = np.ones(n, dtype=np.bool_)  # no recorded tracks here
    deciding = np.zeros(n, dtype=np.bool_)
    for i in range(n):
        deciding[i] = (law[i] == LAW_DGC or law[i] == LAW_APF or law[i] == LAW_DGC_COOP or law[i] >= LAW_MVP) and \
            sees[i] == SEES_ALL
    if mode == DENSE:
        indptr, idx, nb_pos, nb_vel = _sense_dense(k, P, pos, vel, observer, obs_row, active, deciding, e_pos, e_vel,
                                              rng)
    else:
        querying = np.zeros(n, dtype=np.bool_)
        for i in range(n):
            querying[i] = active[i] and deciding[i]
        indptr, idx, nb_pos, nb_vel, keys, noise, last = _sense_sparse(k, P, pos, vel, active, querying, S, Sv, keys,
                                                                  noise, last, rng)
    _decide_all(pos, heading, speed, goal, active, law, sees, cfgs, commit, prev_side, prev_key, decisions, u, A,
                poly_x, poly_y, poly_off, poly_rc, indptr, idx, nb_pos, nb_vel, P[P_SIG_ISO], aux, poly_c, net, k * dt)
    rmax = P[P_RMAX]
    pos_h, head_h, cmd_h, dobs_h, dveh_h = hist
    # kinematics: the one arc step of both engines
    for i in range(n):
        if not active[i]:
            continue
        ui = u[i]
        if rmax > 0.0:
            ui = min(max(ui, -rmax), rmax)
            u[i] = ui
        if pos_h.shape[0] > 0:
            cmd_h[k, i] = ui
        x, y, h = arc_step_kernel(pos[i, 0], pos[i, 1], heading[i], speed[i], ui, dt)
        pos[i, 0] = x
        pos[i, 1] = y
        heading[i] = h
        vel[i, 0] = speed[i] * math.cos(h)
        vel[i, 1] = speed[i] * math.sin(h)
    t = (k + 1) * dt
    enters_at, departing, departed_at = dep
    if departing.shape[0] > 0:
        # engine.Simulation.step: a departure due is held on the ground while another vehicle flies
        # within 2 R0 of its start
        for i in range(n):
            if active[i] or not departing[i] or not math.isnan(arrived_at[i]) or not enters_at[i] <= t + 1e-9:
                continue
            held = False
            for j in range(n):
                if active[j] and math.hypot(pos[j, 0] - pos[i, 0], pos[j, 1] - pos[i, 1]) < 2.0 * P[P_R0]:
                    held = True
                    break
            if not held:
                active[i] = True
                departed_at[i] = t
    own_sep = step_metrics(pos, active, guided, poly_x, poly_y, poly_off, A, own_dobs, own_dveh, mode == DENSE,
                           P[P_PAIR_H])
    if own_sep < P[P_R0] and active[0]:
        A[A_LOST] += dt
    if pos_h.shape[0] > 0:
        r = k + 1
        for i in range(n):
            if active[i]:
                pos_h[r, i, 0] = pos[i, 0]
                pos_h[r, i, 1] = pos[i, 1]
                head_h[r, i] = heading[i]
        dobs_h[r, :] = own_dobs
        dveh_h[r, :] = own_dveh
    cap = P[P_CAPTURE]
    for i in range(n):
        if active[i] and math.hypot(goal[i, 0] - pos[i, 0], goal[i, 1] - pos[i, 1]) <= cap:
            active[i] = False
            arrived_at[i] = t
    return keys, noise, last


@numba.njit(cache=True)
def _flying(k, dt, active, must_arrive, dep):
    """Whether a vehicle that must arrive is in the air or still to depart at step k (engine's ``done``)."""
    enters_at, departing = dep[0], dep[1]
    for i in range(active.shape[0]):
        if must_arrive[i] and (active[i] or (departing.shape[0] > 0 and departing[i] and enters_at[i] > k * dt + 1e-9)):
            return True
    return False


@numba.njit(cache=True)
def _run(k, mode, P, pos, heading, speed, vel, goal, active, must_arrive, law, sees, observer, obs_row, cfgs,
         commit, prev_side, prev_key, arrived_at, decisions, u, A, poly_x, poly_y, poly_off, poly_rc, e_pos, e_vel,
         S, Sv, keys, noise, last, own_dobs, own_dveh, rng, aux, poly_c, hist, net, irng, dep):
    """Steps until every vehicle that must arrive has, or the time limit; returns (k, pair state)."""
    steps_max = int(P[P_STEPS])
    while k < steps_max:
        if not _flying(k, P[P_DT], active, must_arrive, dep):
            break
        keys, noise, last = _step(k, mode, P, pos, heading, speed, vel, goal, active, law, sees, observer, obs_row,
                                  cfgs, commit, prev_side, prev_key, arrived_at, decisions, u, A, poly_x, poly_y,
                                  poly_off, poly_rc, e_pos, e_vel, S, Sv, keys, noise, last, own_dobs, own_dveh, rng,
                                  aux, poly_c, hist, net, irng, dep)
        k += 1
    return k, keys, noise, last


# ----------------------------------------------------------------------------- packing
FLEET_FILTERS = ("lowpass", "lowpass-predict", "none")


def _fleet_code(law):
    """The code of a law the stepper compiles (exactly the classes DGC, Straight, APF and PSO), else None."""
    from uavdaa.guidance.apf import APF
    from uavdaa.guidance.dgc import DGC
    from uavdaa.guidance.dgc_coop import DGCCoop
    from uavdaa.guidance.pso import PSO
    from uavdaa.guidance.straight import Straight

    code = {DGC: LAW_DGC, Straight: LAW_STRAIGHT, APF: LAW_APF, PSO: LAW_PSO, DGCCoop: LAW_DGC_COOP}.get(type(law))
    return code if code is not None else _baseline_code(law)


def _baseline_code(law):
    """The code of a dense-traffic baseline the stepper compiles (exactly MVP, VelocityObstacle, ORCA), else None."""
    from uavdaa.guidance.mvp import MVP
    from uavdaa.guidance.orca import ORCA
    from uavdaa.guidance.vo import VelocityObstacle

    return {MVP: LAW_MVP, VelocityObstacle: LAW_VO, ORCA: LAW_ORCA}.get(type(law))


def _baseline_refusal(code, law, sensing, n):
    """Why the stepper cannot fly this baseline vehicle, or None."""
    if code == LAW_VO and math.isinf(law.params["time_horizon"]) and _sensing_mode(sensing, n) == "sparse":
        return "vo with an infinite time_horizon and sparse sensing (dense sensing, up to 64 vehicles, has it)"
    return None


def _baseline_range(code, law, speed, v_max, v_sigma):
    """The farthest intruder a baseline vehicle's decision can depend on (sparse sensing's candidate range):
    MVP's conflicts need |d| <= R0 + |v_rel| lookahead, VO skips those beyond R0 + 1 m + (V + |v_i|) tau
    (`vo_kernel.vo_decide`); |v_i| is bounded by the fastest vehicle plus 7.75 velocity-noise sigmas;
    ORCA hands RVO2 the intruders within its neighbour distance."""
    q = law.params
    if code == LAW_ORCA:
        return q["recognition_range_intruder"]
    v = speed + v_max + MARGIN_SIGMAS * v_sigma
    if code == LAW_MVP:
        return q["R0"] + 1.0 + v * q["lookahead"]
    return q["R0"] + 1.0 + v * q["time_horizon"]


FLEET_LAWS = "'dgc', 'dgc-coop', 'straight', 'apf', 'pso', 'mvp', 'vo' and 'orca'"


def fleet_unsupported(scenario, *, method=None, laws=None, filter=None, law_overrides=None, fleet_law_overrides=None,
                      sensing="auto") -> str | None:
    """None when the fleet stepper can fly the scenario, else the feature it cannot fly, by name.

    It flies DGC, DGC-coop, straight, APF and PSO (`uavdaa.DGC`, `DGCCoop`, `Straight`, `APF`, `PSO` objects or
    their names), cooperative vehicles with the intent network, departures over time, the 'lowpass',
    'lowpass-predict' and 'none' filters, sensor dropouts (dense sensing), the altitude zone
    filter, turn-rate limits and fleets of any size, and MVP, VO and ORCA (`_baseline_code`; VO with an
    infinite horizon only with dense sensing); not recorded trajectories, the Kalman filter,
    other laws, decision records, JSBSim vehicles or wind (`uavdaa.dynamics.fleet_refusal`), PSO
    vehicles that depart later, nor dgc-coop with probability 'exact'.
    """
    sc = scenario
    why = fleet_refusal(sc)  # JSBSim vehicles, wind
    if why is not None:
        return why
    if sc.parameters.h0 is not None:
        return "a 3-D scenario (parameters.h0 is set; the step loop flies altitudes)"
    if sc.parameters.lookahead_time is not None:
        return "parameters.lookahead_time (recognition by time; the step loop has it)"
    kind = filter or sc.parameters.sensor.filter
    if kind not in FLEET_FILTERS:
        return f"filter {kind!r} (the fleet stepper has {', '.join(map(repr, FLEET_FILTERS))})"
    for i, v in enumerate(sc.vehicles):
        if v.trajectory is not None:
            return f"vehicles[{i}] ('{v.id}'): a recorded trajectory"
    resolved = resolve_laws(sc, method=method, laws=laws, law_overrides=law_overrides,
                            fleet_law_overrides=fleet_law_overrides)
    for i, (name, law) in enumerate(zip(resolved.names, resolved.objects)):
        code = _fleet_code(law)
        if code is None:
            return f"vehicles[{i}] ('{sc.vehicles[i].id}') flies {name!r} (the fleet stepper flies {FLEET_LAWS})"
        if getattr(law, "turn_recognition", False) and _sensing_mode(sensing, len(sc.vehicles)) == "sparse":
            return (f"vehicles[{i}] ('{sc.vehicles[i].id}'): DGC turn_recognition with sparse sensing (its range "
                    "has no bound to cull by; dense sensing, up to 64 vehicles, has it)")
        if getattr(law, "hold_time", 0.0):
            return f"vehicles[{i}] ('{sc.vehicles[i].id}'): DGC hold_time {law.hold_time:g} s (the step loop has it)"
        if code == LAW_PSO and sc.vehicles[i].departure > 0:
            return (f"vehicles[{i}] ('{sc.vehicles[i].id}'): PSO with a departure time (the step loop plans at "
                    "the departure)")
        if code >= LAW_MVP:
            why = _baseline_refusal(code, law, sensing, len(sc.vehicles))
            if why is not None:
                return f"vehicles[{i}] ('{sc.vehicles[i].id}'): {why}"
        if code == LAW_DGC_COOP and law.probability == "exact":
            return (f"vehicles[{i}] ('{sc.vehicles[i].id}'): dgc-coop with probability 'exact' (the intent's "
                    "covariance; the step loop has it)")
    own_filter = sc.parameters.sensor.filter
    if own_filter not in FLEET_FILTERS and any(c == LAW_PSO and v.sees == "all" for c, v in
                                               zip(map(_fleet_code, resolved.objects), sc.vehicles)):
        # PSO's forecast flies the others with the scenario's own filter, as the step loop's does
        return f"a PSO traffic forecast with the scenario's filter {own_filter!r}"
    if sc.parameters.sensor.dropout > 0 and _sensing_mode(sensing, len(sc.vehicles)) == "sparse":
        return "parameters.sensor.dropout with sparse sensing (dense sensing, up to 64 vehicles, has it)"
    return None


def _sensing_mode(sensing, n):
    if sensing == "auto":
        return "dense" if n <= DENSE_MAX else "sparse"
    if sensing not in ("dense", "sparse"):
        raise ValueError(f"sensing: must be 'auto', 'dense' or 'sparse', got {sensing!r}")
    return sensing


class _Packed:
    """A scenario as the arrays the compiled loop reads."""

    def __init__(self, sc, method=None, laws=None, law_overrides=None, fleet_law_overrides=None, filter=None,
                 sensing="auto"):
        why = fleet_unsupported(sc, method=method, laws=laws, filter=filter, law_overrides=law_overrides,
                                fleet_law_overrides=fleet_law_overrides, sensing=sensing)
        if why is not None:
            raise ValueError(f"fleet stepper: cannot fly {why}; use engine 'step'")
        p = sc.parameters
        self.scenario = sc
        n = len(sc.vehicles)
        self.n = n
        resolved = resolve_laws(sc, method=method, laws=laws, law_overrides=law_overrides,
                                fleet_law_overrides=fleet_law_overrides)
        self.guidance = resolved.names
        sees_code = {"all": SEES_ALL, "obstacles": SEES_OBSTACLES, "none": SEES_NONE}
        self.laws = resolved.objects
        self.law = np.array([_fleet_code(law) for law in resolved.objects], dtype=np.int64)
        self.sees = np.array([sees_code[v.sees] for v in sc.vehicles], dtype=np.int64)
        cfgs = np.zeros((n, CFG_SIZE))
        commit = np.zeros(n, dtype=np.bool_)
        widths = [PSO_KNOTS + law.params["n_knots"] + 1 for law, c in zip(resolved.objects, self.law) if c == LAW_PSO]
        aux = np.zeros((n, max([APF_RMAX + 1, C_SIZE, M_SIZE + 1, V_SIZE, O_SIZE] + widths)))
        cache = {}
        for i, law in enumerate(resolved.objects):
            if self.law[i] == LAW_APF:
                q = law.params
                r = q["turn_rate_limit"]
                aux[i, :APF_RMAX + 1] = (q["k_way"], q["k_in"], q["k_obs"], q["R0"], q["intruder_range"],
                                         q["obstacle_range"], float(r) if r is not None else 0.0)
            elif self.law[i] == LAW_PSO:  # the plan (R_start, knots) is made by FleetStepper
                q = law.params
                r = q["turn_rate_limit"]
                aux[i, [PSO_K, PSO_RMAX, PSO_M]] = (q["K"], float(r) if r is not None else 0.0, q["n_knots"])
            if self.law[i] >= LAW_MVP:  # the baselines: their parameters in aux, no DGC configuration
                self._pack_baseline(i, law, aux)
                continue
            if self.law[i] in (LAW_APF, LAW_PSO):
                c = np.zeros(CFG_SIZE)
                c[CFG_RC] = law.params["intruder_range"] if self.law[i] == LAW_APF else 0.0
                cfgs[i] = c
                continue
            if self.law[i] == LAW_DGC_COOP:
                aux[i, :C_SIZE] = law.coop_config()
            if id(law) not in cache:
                if self.law[i] in (LAW_DGC, LAW_DGC_COOP):
                    cache[id(law)] = law.kernel_config()
                else:
                    c = np.zeros(CFG_SIZE)
                    c[CFG_K] = law.K
                    c[CFG_R0] = p.R0
                    c[CFG_DT] = p.dt
                    c[CFG_RC] = p.recognition_range_intruder
                    c[CFG_RMAX] = float(law.turn_rate_limit) if law.turn_rate_limit is not None else 0.0
                    cache[id(law)] = (c, False)
            cfgs[i], commit[i] = cache[id(law)]
        self.cfgs = cfgs
        self.commit = commit
        self.aux = aux
        self.speed = np.array([v.speed for v in sc.vehicles], dtype=float)
        self.pos0 = np.array([v.start for v in sc.vehicles], dtype=float).reshape(n, 2)
        self.goal = np.ascontiguousarray(np.array([v.goal for v in sc.vehicles], dtype=float).reshape(n, 2))
        self.heading0 = initial_headings(sc)
        self.vel0 = np.ascontiguousarray(np.stack([self.speed * np.cos(self.heading0),
                                                   self.speed * np.sin(self.heading0)], axis=1))
        self.observer = np.array([v.sees == "all" for v in sc.vehicles], dtype=np.bool_)
        self.obs_row = np.where(self.observer, np.cumsum(self.observer) - 1, -1).astype(np.int64)
        self.must_arrive = np.array([i == 0 or v.sees == "all" for i, v in enumerate(sc.vehicles)], dtype=np.bool_)
        polys = polygon_set(sc)  # the zones in force at parameters.altitude, as the step engine
        self.polys = polys
        self.poly_x = np.ascontiguousarray(polys.x, dtype=float)
        self.poly_y = np.ascontiguousarray(polys.y, dtype=float)
        self.poly_off = np.ascontiguousarray(polys.offsets, dtype=np.int64)
        self.poly_rc = np.ascontiguousarray(polys.recognition_range, dtype=float)
        self.poly_c = np.ascontiguousarray(np.stack(obstacle_circles(polys), axis=1)).reshape(len(polys), 3)
        kind = filter or p.sensor.filter
        self.filter = kind
        fcode = {"lowpass": FILTER_LOWPASS, "lowpass-predict": FILTER_PREDICT, "none": FILTER_NONE}[kind]
        dt = p.dt
        alpha = dt / (p.sensor.time_constant(dt) + dt)
        sensing = _sensing_mode(sensing, n)
        if sensing == "sparse" and fcode == FILTER_PREDICT and p.sensor.velocity_sigma > 0:
            raise ValueError("fleet stepper: sparse sensing has 'lowpass-predict' only without velocity noise")
        self.sensing = sensing
        self.mode = DENSE if sensing == "dense" else SPARSE
        b = 0.0 if fcode == FILTER_NONE else 1.0 - alpha
        keep = math.ceil(math.log(KEEP_CORRELATION) / math.log(b)) if 0.0 < b < 1.0 else 0
        s2 = np.float64(p.sensor.sigma) ** 2
        sig_iso = float(np.sqrt(np.sqrt(np.clip(s2, 0, None) * np.clip(s2, 0, None))))
        # sparse sensing hands an observer the targets within this range (plus noise margins): the
        # farthest any of its laws looks (DGC's recognition range, APF's repulsion range)
        # (DGC-coop's: plus its conformance bound, where it treats intruders)
        # (DGC's perception_lag moves an estimate ahead by up to the lag times the fastest speed, with
        # its velocity noise)
        reach = self.speed.max() + MARGIN_SIGMAS * p.sensor.velocity_sigma
        ranges = [cfgs[i, CFG_RC] + (cfgs[i, CFG_PLAG] * reach if self.law[i] == LAW_DGC else 0.0)
                  for i in range(n) if self.law[i] in (LAW_DGC, LAW_APF)]
        ranges += [aux[i, C_RC] + aux[i, C_BOUND] + cfgs[i, CFG_PLAG] * reach for i in range(n)
                   if self.law[i] == LAW_DGC_COOP]
        ranges += [_baseline_range(self.law[i], self.laws[i], self.speed[i], self.speed.max(), p.sensor.velocity_sigma)
                   for i in range(n) if self.law[i] >= LAW_MVP]
        rc = float(max(ranges or [p.recognition_range_intruder]))
        P = np.zeros(P_SIZE)
        P[P_DT] = dt
        P[P_R0] = p.R0
        P[P_CAPTURE] = p.capture_radius
        P[P_STEPS] = steps_max(p)
        P[P_DROPOUT] = p.sensor.dropout
        P[P_RMAX] = float(p.turn_rate_limit) if p.turn_rate_limit is not None else 0.0
        P[P_SIGMA] = p.sensor.sigma
        P[P_VSIGMA] = p.sensor.velocity_sigma
        P[P_ALPHA] = alpha
        P[P_FILTER] = fcode
        P[P_RC] = rc
        P[P_SIG_ISO] = sig_iso
        P[P_KEEP] = keep
        P[P_MARGIN_K] = MARGIN_SIGMAS
        P[P_PAIR_H] = max(rc, 2.0 * p.R0)
        self.P = P
        self.steps_max = int(P[P_STEPS])

    def _pack_baseline(self, i, law, aux):
        """A baseline vehicle's parameters in its row of aux (MVP: `mvp_config` and its memory row)."""
        from uavdaa.guidance.mvp_kernel import mvp_config
        from uavdaa.guidance.orca_kernel import orca_config
        from uavdaa.guidance.vo_kernel import vo_config

        if self.law[i] == LAW_MVP:
            aux[i, :M_SIZE] = mvp_config(law.params)
            aux[i, M_SIZE] = int(np.count_nonzero(self.law[:i] == LAW_MVP))
        elif self.law[i] == LAW_VO:
            aux[i, :V_SIZE] = vo_config(law.params)
        else:
            aux[i, :O_SIZE] = orca_config(law.params)

    def baseline_memory(self):
        """MVP's pairs in resolution, a flag row per MVP vehicle over vehicle indices then zone indices."""
        return np.zeros((int(np.count_nonzero(self.law == LAW_MVP)), self.n + len(self.polys)), dtype=np.bool_)


# ----------------------------------------------------------------------------- Python face
class FleetStepper:
    """A scenario's fleet flying step by step through the compiled loop.

    Parameters
    ----------
    scenario : Scenario or dict
        Every vehicle flies 'dgc', 'straight', 'apf' or 'pso' (see `fleet_unsupported`).
    seed, rng, method, laws, law_overrides, fleet_law_overrides, filter
        As `uavdaa.simulate`.
    sensing : {'auto', 'dense', 'sparse'}
        'dense' reproduces engine.simulate draw for draw (O(N^2) per step); 'sparse' scales
        (O(N log N)) with the same distribution; 'auto' is dense up to 64 vehicles.

    ``step()`` advances one step; ``run()`` flies to the end and returns the `SimResult`.
    """

    def __init__(self, scenario, *, seed=0, rng=None, method=None, laws=None, law_overrides=None,
                 fleet_law_overrides=None, filter=None, sensing="auto"):
        warm_up()  # loading the kernels is not the flight's compute time
        sc = as_scenario(scenario)
        self._pk = pk = _Packed(sc, method=method, laws=laws, law_overrides=law_overrides,
                                fleet_law_overrides=fleet_law_overrides, filter=filter, sensing=sensing)
        self.scenario = sc
        self.seed = seed
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        n = pk.n
        self.pos = pk.pos0.copy()
        self.heading = pk.heading0.copy()
        self.vel = pk.vel0.copy()
        # departures (engine.Simulation): a vehicle enters at its departure time, held while another
        # flies within 2 R0 of its start
        dep_t = np.array([v.departure for v in sc.vehicles], dtype=float)
        self.active = np.ascontiguousarray(dep_t <= 0.0)
        departing = dep_t > 0.0
        self.departed_at = np.where(self.active, 0.0, np.nan)
        self._dep = ((dep_t, departing, self.departed_at) if departing.any() else
                     (dep_t, np.zeros(0, dtype=np.bool_), self.departed_at))
        # the intent network (sim.intent), its state advanced by the compiled step; None: no sharing
        self.intent = IntentNetwork(sc, seed) if has_intent(sc) else None
        self._net, self._irng = _net_arrays(self.intent, n)
        # net[23]: the baselines' memory (MVP); net[24], net[25]: the squeezed flags (IntentNetwork.squeeze_arrays);
        # net[26]: the headings broadcast (IntentNetwork.heading_arrays)
        self._net = self._net + (pk.baseline_memory(),) + _squeeze_arrays(self.intent, n) + \
            _heading_arrays(self.intent)
        self.prev_side = np.zeros(n, dtype=np.int64)
        self.prev_key = np.full(n, -1, dtype=np.int64)
        self.arrived_at = np.full(n, np.nan)
        self.decisions = np.zeros(n, dtype=np.int64)
        self.u = np.zeros(n)
        self.A = A = new_accumulator()
        n_obs = int(pk.observer.sum()) if pk.mode == DENSE else 0
        self._e_pos = np.zeros((n_obs, n, 2))
        self._e_vel = np.zeros((n_obs, n, 2))
        self._S = np.zeros((n, 2))
        self._Sv = np.zeros((n, 2))
        self._keys = np.zeros(0, dtype=np.int64)
        self._noise = np.zeros((0, 4))
        self._last = np.zeros(0, dtype=np.int64)
        self.own_dobs = np.full(len(pk.polys), np.nan)
        self.own_dveh = np.full(n, np.nan)
        self.k = 0
        self.wall_time = 0.0
        self.aux = pk.aux.copy()
        self.extra_compute = np.zeros(n)  # PSO's planning, booked to its vehicle as the step loop times it
        for i in np.flatnonzero(pk.law == LAW_PSO):
            self._plan(int(i))
        own_sep = step_metrics(self.pos, self.active, np.ones(n, dtype=np.bool_), pk.poly_x, pk.poly_y, pk.poly_off,
                               A, self.own_dobs, self.own_dveh, pk.mode == DENSE, pk.P[P_PAIR_H])
        self.initial_separation_lost = bool(own_sep < pk.P[P_R0])

    def _plan(self, i):
        """Vehicle ``i``'s PSO plan before flight, as the step loop makes it: `PSO.reset` with the
        traffic forecast and the law's own generator, then `PSO.optimise` from the start (timed)."""
        from uavdaa.guidance.base import EMPTY_POLYGONS, OwnState, Perception
        from uavdaa.sim.forecast import forecast_traffic
        from uavdaa.sim.setup import law_rng

        pk = self._pk
        sc = self.scenario
        law = pk.laws[i]
        sees = sc.vehicles[i].sees
        own = OwnState(position=self.pos[i].copy(), heading=float(self.heading[i]), speed=float(pk.speed[i]),
                       goal=pk.goal[i].copy(), time=0.0)
        world = Perception(polygons=EMPTY_POLYGONS if sees == "none" else pk.polys)
        forecast = None
        if sees == "all":
            def forecast():
                return forecast_traffic(sc, i, pk.guidance, seed=self.seed, laws=pk.laws,
                                        simulate=functools.partial(_forecast_flight, sensing=pk.sensing))
        context = law.reset(own, world, rng=law_rng(self.seed, i), forecast=forecast)
        t0 = _time.perf_counter()
        plan, _ = law.optimise(own, context)
        self.extra_compute[i] += _time.perf_counter() - t0
        self.aux[i, PSO_R_START] = plan.R_start
        self.aux[i, PSO_KNOTS:PSO_KNOTS + len(plan.knots)] = plan.knots

    @property
    def n(self) -> int:
        return self._pk.n

    @property
    def sensing(self) -> str:
        return self._pk.sensing

    @property
    def t(self) -> float:
        return self.k * self._pk.P[P_DT]

    @property
    def done(self) -> bool:
        return self.k >= self._pk.steps_max or not _flying(self.k, self._pk.P[P_DT], self.active,
                                                           self._pk.must_arrive, self._dep)

    @property
    def last_step_stats(self) -> dict:
        """Decisions, candidate intruders handed to them and intruders recognised, in the last step."""
        return {"decisions": int(self.A[A_DEC_LAST]), "candidates": int(self.A[A_CAND_LAST]),
                "recognised": int(self.A[A_REC_LAST])}

    def step(self):
        """Advance one step (even past the end condition; see `done`)."""
        pk = self._pk
        t0 = _time.perf_counter()
        self._keys, self._noise, self._last = _step(
            self.k, pk.mode, pk.P, self.pos, self.heading, pk.speed, self.vel, pk.goal, self.active, pk.law, pk.sees,
            pk.observer, pk.obs_row, pk.cfgs, pk.commit, self.prev_side, self.prev_key, self.arrived_at,
            self.decisions, self.u, self.A, pk.poly_x, pk.poly_y, pk.poly_off, pk.poly_rc, self._e_pos, self._e_vel,
            self._S, self._Sv, self._keys, self._noise, self._last, self.own_dobs, self.own_dveh, self.rng, self.aux,
            pk.poly_c, self._history(0), self._net, self._irng, self._dep)
        self.wall_time += _time.perf_counter() - t0
        self.k += 1
        return self

    def advance(self, k: int):
        """Fly in one compiled call (no record) until step ``k``, the end condition or the time limit."""
        pk = self._pk
        P = pk.P.copy()
        P[P_STEPS] = min(int(k), pk.steps_max)
        t0 = _time.perf_counter()
        self.k, self._keys, self._noise, self._last = _run(
            self.k, pk.mode, P, self.pos, self.heading, pk.speed, self.vel, pk.goal, self.active,
            pk.must_arrive, pk.law, pk.sees, pk.observer, pk.obs_row, pk.cfgs, pk.commit, self.prev_side,
            self.prev_key, self.arrived_at, self.decisions, self.u, self.A, pk.poly_x, pk.poly_y, pk.poly_off,
            pk.poly_rc, self._e_pos, self._e_vel, self._S, self._Sv, self._keys, self._noise, self._last,
            self.own_dobs, self.own_dveh, self.rng, self.aux, pk.poly_c, self._history(0), self._net, self._irng,
            self._dep)
        self.wall_time += _time.perf_counter() - t0
        return self

    def run(self, *, record=False, record_every=1, progress=None) -> SimResult:
        """Fly to the end and return the `SimResult`.

        ``record`` keeps the state every ``record_every`` steps and at the end (else only the final
        state; memory grows as recorded steps x vehicles). ``progress(k, steps_max)`` is called
        after every step. Without either the whole flight is one compiled call.
        """
        pk = self._pk
        every = int(record_every)
        if every < 1:
            raise ValueError(f"record_every: must be a positive integer, got {record_every!r}")
        if progress is None and (not record or every == 1):  # the whole flight in one compiled call
            hist = self._history(pk.steps_max + 1 if record else 0)  # rows by step number
            k0 = self.k
            if record:
                self._write_initial(hist, k0)
            t0 = _time.perf_counter()
            self.k, self._keys, self._noise, self._last = _run(
                self.k, pk.mode, pk.P, self.pos, self.heading, pk.speed, self.vel, pk.goal, self.active,
                pk.must_arrive, pk.law, pk.sees, pk.observer, pk.obs_row, pk.cfgs, pk.commit, self.prev_side,
                self.prev_key, self.arrived_at, self.decisions, self.u, self.A, pk.poly_x, pk.poly_y, pk.poly_off,
                pk.poly_rc, self._e_pos, self._e_vel, self._S, self._Sv, self._keys, self._noise, self._last,
                self.own_dobs, self.own_dveh, self.rng, self.aux, pk.poly_c, hist, self._net, self._irng, self._dep)
            self.wall_time += _time.perf_counter() - t0
            if not record:
                return self.result()
            sl = slice(k0, self.k + 1)
            return self.result({"k": list(range(k0, self.k + 1)), "pos": hist[0][sl], "head": hist[1][sl],
                                "cmd": {k: hist[2][k] for k in range(k0, self.k)}, "dobs": hist[3][sl],
                                "dveh": hist[4][sl]})
        hist = None
        if record:
            hist = {"k": [], "pos": [], "head": [], "cmd": {}, "dobs": [], "dveh": []}
            self._snapshot(hist, None)
        while not self.done:
            before = self.active.copy()
            k = self.k
            self.step()
            if record:
                if k % every == 0:
                    hist["cmd"][k] = np.where(before, self.u, np.nan)
                if self.k % every == 0 or self.done:
                    self._snapshot(hist, before)
            if progress is not None:
                progress(self.k, pk.steps_max)
        return self.result(hist)

    def _history(self, rows):
        """The compiled loop's record arrays (NaN) for ``rows`` recorded states (0: no record)."""
        n = self._pk.n
        return (np.full((rows, n, 2), np.nan), np.full((rows, n), np.nan), np.full((rows, n), np.nan),
                np.full((rows, len(self._pk.polys)), np.nan), np.full((rows, n), np.nan))

    def _write_initial(self, hist, k):
        # row k (the state now), as _snapshot; the compiled loop writes the rows after it
        act = self.active
        hist[0][k] = np.where(act[:, None], self.pos, np.nan)
        hist[1][k] = np.where(act, self.heading, np.nan)
        hist[3][k] = self.own_dobs
        hist[4][k] = self.own_dveh

    def _snapshot(self, hist, before):
        # the state at step k, as engine.simulate's metrics_at records it (before that step's arrivals)
        act = self.active.copy() if before is None else before
        hist["k"].append(self.k)
        hist["pos"].append(np.where(act[:, None], self.pos, np.nan))
        hist["head"].append(np.where(act, self.heading, np.nan))
        hist["dobs"].append(self.own_dobs.copy())
        hist["dveh"].append(self.own_dveh.copy())

    def metrics(self) -> dict:
        """The run's metrics so far, under the names of `SimResult.metrics` (``engine``: 'fleet')."""
        pk = self._pk
        sc = self.scenario
        total_dec = int(self.decisions.sum())
        share = self.wall_time / total_dec if total_dec else 0.0
        guided = [i for i in range(pk.n) if pk.must_arrive[i]]
        return metrics_dict(sc, method=pk.guidance[0], seed=self.seed, engine="fleet", A=self.A,
                            arrived_at=self.arrived_at, steps=self.k, dt=float(pk.P[P_DT]), decisions=self.decisions,
                            compute_time=self.decisions * share + self.extra_compute, guided=guided,
                            initial_separation_lost=self.initial_separation_lost)

    def result(self, hist=None) -> SimResult:
        """The `SimResult` (metrics precomputed; arrays per step when recorded, else the final state)."""
        pk = self._pk
        n = pk.n
        dt = float(pk.P[P_DT])
        if hist is not None:
            pos = np.array(hist["pos"])
            head = np.array(hist["head"])
            nan = np.full(n, np.nan)
            cmd = np.array([hist["cmd"].get(k, nan) for k in hist["k"]])
            dobs = np.array(hist["dobs"]).reshape(len(hist["dobs"]), len(pk.polys))
            dveh = np.array(hist["dveh"])
            times = np.array(hist["k"]) * dt
        else:
            act = self.active
            pos = np.where(act[:, None], self.pos, np.nan)[None]
            head = np.where(act, self.heading, np.nan)[None]
            cmd = np.full((1, n), np.nan)
            dobs = self.own_dobs.copy()[None]
            dveh = self.own_dveh.copy()[None]
            times = np.array([self.k * dt])
        T = len(times)
        share = self.wall_time / max(1, int(self.decisions.sum()))
        res = SimResult(
            scenario=self.scenario, method=pk.guidance[0], seed=self.seed, dt=dt, steps=self.k, times=times,
            positions=pos, estimates=np.full((T, n, 2), np.nan) if hist is not None else np.full((1, n, 2), np.nan),
            estimate_sigma=np.full((T, n), np.nan), headings=head, commands=cmd, distance_obstacles=dobs,
            distance_vehicles=dveh, records=[], arrived_at=self.arrived_at.copy(),
            compute_time=self.decisions * share + self.extra_compute, decisions=self.decisions.copy(),
            fleet_min_obstacles=float(self.A[A_FLEET_OBS]), fleet_min_vehicles=float(self.A[A_FLEET_VEH]),
            time_separation_lost=float(self.A[A_LOST]), initial_separation_lost=self.initial_separation_lost,
            guidance=pk.guidance, obstacle_names=tuple(pk.polys.names), engine="fleet",
        )
        res._metrics = self.metrics()
        return res


def _squeeze_arrays(net, n):
    """The network's (m_squeezed, res_squeezed), or empty arrays of their types when no vehicle shares intent."""
    if net is not None:
        return net.squeeze_arrays()
    return np.zeros((0, 0), dtype=np.bool_), np.zeros(n, dtype=np.bool_)


def _heading_arrays(net):
    """The network's (m_heading,), or an empty array of its type when no vehicle shares intent."""
    if net is not None:
        return net.heading_arrays()
    return (np.zeros((0, 0)),)


def _net_arrays(net, n):
    """The ``net`` tuple and generator the compiled step reads: the network's arrays, plans, ranks and
    settings, or empty arrays of the same types (and empty settings) when no vehicle shares intent."""
    if net is not None:
        return net.arrays() + (net.plan, net.rank.astype(np.int64), net.settings()), net.rng
    f, i, b = np.float64, np.int64, np.bool_
    z = np.zeros
    arrays = (z(n, b), z(0, i), z((0, 0), f), z((0, 0, 2), f), z((0, 0), f), z((0, 0), b), z((0, 0), i), z((0, 0), f),
              z((0, 0), i), z((0, 0), f), z((0, 0), i), z(0, i), z(0, f), z((0, 0), i), z((0, 0, 0), b), z(2, i),
              z(0, b), z(0, i), z(0, f), z(0, i), z((0, 1, 2), f), z(0, i), z(0, f))
    return arrays, np.random.default_rng(0)


def _forecast_flight(scenario, *, seed, record_decisions=False, laws=None, sensing="auto") -> SimResult:
    """A forecast flight for PSO's planner (`uavdaa.sim.forecast`) on this stepper, every step recorded:
    with dense sensing the positions the step loop's forecast gives (`fleet_unsupported` has checked
    that it can fly it)."""
    return FleetStepper(scenario, seed=seed, laws=laws, sensing=sensing).run(record=True)


def simulate_fleet(scenario, *, seed=0, rng=None, method=None, laws=None, law_overrides=None, fleet_law_overrides=None,
                   filter=None, sensing="auto", record=False, record_every=1, progress=None) -> SimResult:
    """Fly a scenario with the fast fleet stepper and return a `SimResult` with its metrics.

    ``uavdaa.simulate(..., engine="fleet")`` calls it; for fleets where every vehicle flies 'dgc' or
    'straight' (see `fleet_unsupported`); ``res.metrics()`` has the same keys. With the default
    ``record=False`` the arrays hold only the final state and there are no decision records;
    ``record=True`` keeps positions, headings, commands and the ownship's distances every
    ``record_every`` steps and at the end (memory grows as recorded steps x vehicles: for a figure of
    a 1000-UAV ring, ``record_every=10``).

    Examples
    --------
    >>> from uavdaa.sim.fleet import simulate_fleet
    >>> from uavdaa import load_scenario
    >>> m = simulate_fleet(load_scenario("ring:5"), seed=0).metrics()  # the step engine's metrics, engine aside
    >>> m["fleet_arrived"], m["vehicles"], m["engine"]
    (True, 5, 'fleet')
    """
    return FleetStepper(scenario, seed=seed, rng=rng, method=method, laws=laws, law_overrides=law_overrides,
                        fleet_law_overrides=fleet_law_overrides, filter=filter,
                        sensing=sensing).run(record=record, record_every=record_every, progress=progress)


_WARM = [False]


def warm_up():
    """Compile (or load from numba's cache) the fleet kernels, outside any timing (once per process)."""
    if _WARM[0]:
        return
    _WARM[0] = True
    d = {"format": "uavdaa-scenario/1", "name": "warm-up",
         "parameters": {"time_limit": 0.3, "sensor": {"sigma": 10.0}},
         "obstacles": [{"name": "box", "vertices": [[100, 100], [120, 100], [120, 120], [100, 120]]}],
         "vehicles": [{"id": "a", "start": [0, 0], "goal": [300, 0], "speed": 14.0},
                      {"id": "b", "start": [300, 10], "goal": [0, 0], "speed": 14.0},
                      {"id": "c", "start": [0, 300], "goal": [0, -300], "speed": 14.0, "sees": "obstacles"},
                      {"id": "d", "start": [10, 300], "goal": [0, -300], "speed": 14.0, "guidance": "straight"}]}
    for sensing in ("dense", "sparse"):
        st = FleetStepper(d, sensing=sensing)
        st.step()
        st.run()
    _WARM[0] = True


def _batch_chunk(args):
    items, kw = args
    out = []
    for sc, seed in items:
        out.append(FleetStepper(sc, seed=seed, **kw).run().metrics())
    return out


def simulate_batch(scenarios, *, seeds=0, processes=1, method=None, law_overrides=None, filter=None,
                   sensing="dense") -> list:
    """Fly many independent scenarios, each as one compiled run, on ``processes`` processes.

    Returns the metrics dicts (as `SimResult.metrics`) in the order of ``scenarios``. ``seeds``
    is one seed for every run or one per run. With dense sensing (the default) each run reproduces
    ``uavdaa.sim.simulate(scenario, seed=seed).metrics()`` (compute times aside). The workers are
    forked after the kernels are compiled, so they start in milliseconds (POSIX).
    """
    scs = [as_scenario(s) for s in scenarios]
    if isinstance(seeds, (int, np.integer)):
        seeds = [int(seeds)] * len(scs)
    seeds = list(seeds)
    if len(seeds) != len(scs):
        raise ValueError(f"seeds: {len(seeds)} seeds for {len(scs)} scenarios")
    kw = {"method": method, "law_overrides": law_overrides, "filter": filter, "sensing": sensing}
    items = list(zip(scs, seeds))
    warm_up()
    processes = max(1, min(int(processes), len(items)))
    if processes == 1:
        return _batch_chunk((items, kw))
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else None
    # interleaved chunks balance long and short runs
    chunks = [(items[c::processes], kw) for c in range(processes)]
    with ProcessPoolExecutor(max_workers=processes, mp_context=ctx) as ex:
        parts = list(ex.map(_batch_chunk, chunks))
    out = [None] * len(items)
    for c, part in enumerate(parts):
        for q, m in enumerate(part):
            out[c + q * processes] = m
    return out
