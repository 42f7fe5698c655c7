"""Profile the fleet stepper on a captured state: before/after comparisons and where a step's time goes.

    python benchmarks/profile_fleet.py capture LAW N STEP FILE   # fly ring(N) on LAW to STEP, pickle the stepper
    python benchmarks/profile_fleet.py window FILE STEPS REPEATS [NPZ]
        # CPU time per step of the STEPS steps after the captured state, REPEATS times from copies of it;
        # NPZ: save the end state (positions, headings, accumulators, sides, commands) to compare two codes
    python benchmarks/profile_fleet.py same A.npz B.npz          # whether two end states are equal bit for bit
    python benchmarks/profile_fleet.py split FILE STEPS          # CPU of intent_tick, sensing, decisions, metrics
    python benchmarks/profile_fleet.py decisions FILE STEPS      # cycle counters inside the dgc-coop decision loop

The state is the stepper's arrays (pickled), so one capture serves the code before and after a change
(run `window` with each code's src on PYTHONPATH, alternating, under the same load). `split` calls the
sub-kernels of `_step` one by one on copies of the state (cold caches: only the shares count);
`decisions` runs a profiling copy of `_decide_all`'s dgc-coop branch (the code before the change in
docs/performance.md: row copies, treat_rows, dgc_decide, the reciprocal rule) with the CPU's cycle counter
(llvm.readcyclecounter) around each call (it also calls the bands and the union alone, extra calls
left out of the shares). Used for docs/performance.md, "The congested middle of ring(1000)".
"""
import copy
import math
import pickle
import sys
import time

import _setup  # noqa: F401
import numpy as np


def capture(law, n, step, out):
    from uavdaa.bench import congested_stepper

    c0 = time.process_time()
    st = congested_stepper(law, int(n), int(step))
    print(f"flown to step {st.k} in {time.process_time() - c0:.1f} s of CPU")
    with open(out, "wb") as f:
        pickle.dump(st, f)


def _load(path):
    from uavdaa.sim.fleet import warm_up

    warm_up()
    with open(path, "rb") as f:
        return pickle.load(f)


def window(path, steps, repeats, npz=None):
    from uavdaa.bench import time_window

    st = _load(path)
    per, stats = time_window(st, int(steps), int(repeats))
    if npz:
        s = copy.deepcopy(st)
        for _ in range(int(steps)):
            s.step()
        np.savez(npz, pos=s.pos, heading=s.heading, A=s.A, prev_side=s.prev_side, u=s.u)
    print(f"{path}: steps {st.k}-{st.k + int(steps)}, CPU ms per step {[round(1e3 * p, 3) for p in per]}, "
          f"best {1e3 * min(per):.3f}; {stats}")


def same(a, b):
    a, b = np.load(a), np.load(b)
    eq = {k: bool(np.array_equal(a[k], b[k], equal_nan=True)) for k in a.files}
    print(eq, "equal" if all(eq.values()) else "DIFFERENT")


def split(path, steps):
    from uavdaa.sim import fleet as F
    from uavdaa.sim.intent import intent_tick
    from uavdaa.sim.metrics import step_metrics

    st = _load(path)
    pk = st._pk
    P = pk.P
    T = dict.fromkeys(("intent", "sensing", "decisions", "metrics", "whole step"), 0.0)
    pc = time.process_time
    for w in range(int(steps) + 1):  # the first round (type dispatch, cache loads) is not counted
        s = copy.deepcopy(st)
        net = s._net
        c0 = pc()
        if net[22].shape[0] > 0:
            intent_tick(s.k, net[22], s.pos, pk.speed, s.active, *net[:20], s._irng, net[24], net[25], s.heading, net[26])
        c1 = pc()
        out = F._sense_sparse(s.k, P, s.pos, s.vel, s.active, s.active.copy(), s._S, s._Sv, s._keys, s._noise,
                              s._last, s.rng)
        c2 = pc()
        F._decide_all(s.pos, s.heading, pk.speed, pk.goal, s.active, pk.law, pk.sees, pk.cfgs, pk.commit,
                      s.prev_side, s.prev_key, s.decisions, s.u, s.A, pk.poly_x, pk.poly_y, pk.poly_off, pk.poly_rc,
                      out[0], out[1], out[2], out[3], P[F.P_SIG_ISO], s.aux, pk.poly_c, net, s.k * P[F.P_DT])
        c3 = pc()
        step_metrics(s.pos, s.active, np.ones(pk.n, dtype=np.bool_), pk.poly_x, pk.poly_y, pk.poly_off, s.A,
                     s.own_dobs, s.own_dveh, False, P[F.P_PAIR_H])
        c4 = pc()
        st.step()
        c5 = pc()
        for key, v in zip(T, (c1 - c0, c2 - c1, c3 - c2, c4 - c3, c5 - c4)):
            T[key] += v if w > 0 else 0.0
    parts = sum(v for k, v in T.items() if k != "whole step")
    print({k: f"{1e3 * v / int(steps):.3f} ms" for k, v in T.items()})
    print({k: f"{100 * v / parts:.0f} %" for k, v in T.items() if k != "whole step"})


def _decision_profiler():
    import numba
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    from uavdaa.geometry.arcs import union_kernel
    from uavdaa.guidance._kernel import CFG_CAPTURE, CFG_R0, CFG_RC, collect_bands
    from uavdaa.guidance.coop_kernel import C_HYST_FORCED, C_SIZE, reciprocal_side, treat_rows
    from uavdaa.guidance.dgc import CFG_HYST, RESOLVING, dgc_decide

    @intrinsic
    def cycles(typingctx):
        def codegen(context, builder, signature, args):
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ir.IntType(64), []),
                                                "llvm.readcyclecounter")
            return builder.call(fn, [])
        return types.int64(), codegen

    @numba.njit
    def run(pos, heading, speed, goal, active, cfgs, commit, prev_side, prev_key, indptr, idx, nb_pos, nb_vel,
            sig_iso, aux, poly_x, poly_y, poly_off, poly_rc, net, t, C):
        coop, m_stamp, m_pos, m_speed, m_resolving, m_side, m_aim, m_defining = (net[0], net[2], net[3], net[4],
                                                                                 net[5], net[6], net[7], net[8])
        r_stamp, r_slot, plan, rank = net[9], net[10], net[20], net[21]
        nb_sig = np.full(nb_pos.shape[0], sig_iso)
        no_cov = np.empty((0, 2, 2))
        state = np.empty(6)
        for i in range(pos.shape[0]):
            if not active[i]:
                continue
            c0 = cycles()
            cfg = cfgs[i]
            a = aux[i]
            state[0] = pos[i, 0]
            state[1] = pos[i, 1]
            state[2] = heading[i]
            state[3] = speed[i]
            state[4] = goal[i, 0]
            state[5] = goal[i, 1]
            lo = indptr[i]
            hi = indptr[i + 1]
            r_pos = nb_pos[lo:hi].copy()
            r_vel = nb_vel[lo:hi].copy()
            r_sig = nb_sig[lo:hi].copy()
            r_idx = idx[lo:hi]
            code = np.empty(0, dtype=np.int64)
            kept = np.empty(0, dtype=np.int64)
            if coop[i] and hi > lo:
                c1 = cycles()
                code, keep = treat_rows(r_idx, r_pos, r_vel, r_sig, pos[i, 0], pos[i, 1],
                                        speed[i] * math.cos(heading[i]), speed[i] * math.sin(heading[i]), t, coop,
                                        r_stamp[i], r_slot[i], m_stamp, m_pos, m_speed, m_resolving, m_aim, plan,
                                        rank, rank[i], a[:C_SIZE], net[24], net[26])
                C[1] += cycles() - c1
                kept = np.flatnonzero(keep)
                if kept.shape[0] < hi - lo:
                    r_pos = r_pos[kept]
                    r_vel = r_vel[kept]
                    r_sig = r_sig[kept]
                    r_idx = r_idx[kept]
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
            cb = cycles()
            out = collect_bands(state[0], state[1], state[2], state[3], state[4], state[5], poly_x, poly_y,
                                poly_off, poly_rc, r_pos, r_vel, r_sig, no_cov, False, cfg[CFG_RC], cfg[CFG_R0],
                                cfg[CFG_CAPTURE], np.empty((0, 3)), np.empty(4), 0.0, 0.0)
            C[5] += cycles() - cb
            cu = cycles()
            union_kernel(out[0], out[1], out[2], out[2], out[0].shape[0])
            C[6] += cycles() - cu
            c2 = cycles()
            res = dgc_decide(state, poly_x, poly_y, poly_off, poly_rc, r_pos, r_vel, r_sig, cfg, prev, prev_owner,
                             no_cov)
            C[2] += cycles() - c2
            if coop[i] and hi > lo and res[1] == RESOLVING and 0 <= res[3] < N:
                theirs = reciprocal_side(res[1], res[2], code[kept[res[3]]], r_idx[res[3]], r_stamp[i], r_slot[i],
                                         m_stamp, m_resolving, m_side, m_defining, rank, rank[i], i)
                if theirs != 0:
                    c3 = cycles()
                    forced = cfg.copy()
                    forced[CFG_HYST] = a[C_HYST_FORCED]
                    dgc_decide(state, poly_x, poly_y, poly_off, poly_rc, r_pos, r_vel, r_sig, forced, theirs, res[3],
                               no_cov)
                    C[3] += cycles() - c3
                    C[4] += 1
            C[0] += cycles() - c0
        return 0

    return run


def decisions(path, steps):
    from uavdaa.sim import fleet as F
    from uavdaa.sim.intent import intent_tick

    run = _decision_profiler()
    st = _load(path)
    pk = st._pk
    P = pk.P
    C = np.zeros(8, dtype=np.int64)
    for _ in range(int(steps)):
        s = copy.deepcopy(st)
        net = s._net
        if net[22].shape[0] > 0:
            intent_tick(s.k, net[22], s.pos, pk.speed, s.active, *net[:20], s._irng, net[24], net[25], s.heading, net[26])
        out = F._sense_sparse(s.k, P, s.pos, s.vel, s.active, s.active.copy(), s._S, s._Sv, s._keys, s._noise,
                              s._last, s.rng)
        run(s.pos, s.heading, pk.speed, pk.goal, s.active, pk.cfgs, pk.commit, s.prev_side, s.prev_key, out[0],
            out[1], out[2], out[3], P[F.P_SIG_ISO], s.aux, pk.poly_x, pk.poly_y, pk.poly_off, pk.poly_rc, net,
            s.k * P[F.P_DT], C)
        st.step()
    total = C[0] - C[5] - C[6]  # without the extra calls (bands and union alone)
    print(f"cycles per step: decision loop {total / int(steps):.3g}")
    for q, name in ((1, "treat_rows"), (2, "dgc_decide"), (3, "dgc_decide again (reciprocal rule)")):
        print(f"  {name}: {100 * C[q] / total:.0f} %")
    print(f"  the rest (row copies, fancy indexing, setup): {100 * (total - C[1] - C[2] - C[3]) / total:.0f} %")
    print(f"  second decisions per step {C[4] / int(steps):.1f}")


if __name__ == "__main__":
    cmd, args = sys.argv[1], sys.argv[2:]
    {"capture": capture, "window": window, "same": same, "split": split, "decisions": decisions}[cmd](*args)
