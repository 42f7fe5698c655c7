"""DGC on generated squeeze encounters, before and after the squeeze rule (docs/algorithm.md).

    python examples/dgc_squeeze.py [N] [--processes 2] [--seed 0] [--json out.json] [--keep-side]

Flies N encounters of `uavdaa.scenario.squeeze.squeeze_scenario` (encounter k from
``SeedSequence([seed, k])``: the field from its first child, the sensor noise from its state, so
encounter k is reproducible alone) with ``squeeze='nearest'``
(before: escape from the nearest object) and ``squeeze='keep-zones'`` (after), and prints the table;
``--keep-side`` flies a third mode, 'keep-side': the squeeze rule with DGC's ``squeeze_keep_side``.
"""
import argparse
import json
import math
from multiprocessing import Pool

import numpy as np

from uavdaa.scenario.squeeze import squeeze_scenario
from uavdaa.sim.fleet import simulate_fleet

MODES = ("nearest", "keep-zones")
KEEP_SIDE = "keep-side"  # the squeeze rule keeping the committed side (DGC's squeeze_keep_side)


def fly(key, mode):
    """Metrics of encounter ``key`` = (seed, k) flown with one squeeze mode."""
    ss = np.random.SeedSequence(list(key))
    scenario = squeeze_scenario(np.random.default_rng(ss.spawn(1)[0]))
    # the compiled fleet stepper: the same flight and metrics as uavdaa.simulate, several times faster
    over = {"squeeze": "keep-zones", "squeeze_keep_side": True} if mode == KEEP_SIDE else {"squeeze": mode}
    res = simulate_fleet(scenario, seed=int(ss.generate_state(1)[0]), law_overrides=over, record=True)
    m = res.metrics()
    h = res.headings[:, 0]
    h = np.unwrap(h[np.isfinite(h)])
    return {"zone_m": m["min_separation_obstacles_m"], "intruder_m": m["min_separation_vehicles_m"],
            "switches": m["side_switches"], "arrived": m["arrived"], "time_s": m["flight_time_s"],
            "circles": float((h.max() - h.min()) / (2 * math.pi)) if h.size else 0.0}


def _task(args):
    return fly(*args)


def run(n, processes=2, seed=0, modes=MODES):
    """``{mode: [metrics of encounter k]}`` over n encounters."""
    tasks = [((seed, k), mode) for mode in modes for k in range(n)]
    if processes > 1:
        with Pool(processes) as pool:
            out = pool.map(_task, tasks, chunksize=4)
    else:
        out = [_task(t) for t in tasks]
    return {mode: out[i * n:(i + 1) * n] for i, mode in enumerate(modes)}


def table(res):
    """Markdown table: every run, then the runs whose flight the rule changed, per mode."""
    rows = ["| runs | squeeze | n | arrived | zone sep. min / 1st pct (m) | below R0 - 0.5 m | intruder sep. min / "
            "median (m) | below R0 | side switches mean / max | runs turning >= 1 circle |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    base, after = res[MODES[0]], res[MODES[1]]
    changed = [k for k, (b, m) in enumerate(zip(base, after)) if b != m]
    for label, keep in (("all", range(len(base))), ("changed by the rule", changed)):
        for mode in res:
            ms = [res[mode][k] for k in keep]
            if not ms:
                continue
            z = np.array([m["zone_m"] for m in ms], float)
            v = np.array([m["intruder_m"] for m in ms], float)
            sw = np.array([m["switches"] for m in ms])
            rows.append(f"| {label} | {mode} | {len(ms)} | {sum(m['arrived'] for m in ms)} | {z.min():.2f} / "
                        f"{np.percentile(z, 1):.2f} | {int((z < 49.5).sum())} | {v.min():.2f} / {np.median(v):.2f} | "
                        f"{int((v < 50.0).sum())} | {sw.mean():.2f} / {sw.max()} | "
                        f"{sum(m['circles'] >= 1.0 for m in ms)} |")
    return "\n".join(rows)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=int, default=1000)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="write the per-run metrics to this file")
    ap.add_argument("--keep-side", action="store_true", help="fly the 'keep-side' mode too")
    ap.add_argument("--table", metavar="JSON", help="print the table of a file written by --json, fly nothing")
    a = ap.parse_args()
    if a.table:
        with open(a.table) as f:
            print(table(json.load(f)))
        raise SystemExit(0)
    if not 1 <= a.processes <= 2:
        ap.error("--processes: 1 or 2 (the machine is shared)")
    res = run(a.n, a.processes, a.seed, MODES + ((KEEP_SIDE,) if a.keep_side else ()))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f)
    print(table(res))
