"""What `make demo` runs, `uavdaa reproduce all`, timed through the command line as a user runs it.

Usage: python benchmarks/bench_demo.py [--runs N] [--cold] [--json FILE]

Flies the paper's experiments twice into fresh temporary folders: with the default engine ('auto':
runs that keep no decision records on the compiled fleet stepper) and, as the peer measured in the
same run, with every run in the readable step loop (`--engine step`). Reports both wall times,
their ratio, that the two give the same Table 2 (compute times aside), the CPU, the cores and the
load average, since machines differ. The issue's target for the first is 60 s on 2 cores. Both use
numba's cache as it is (warm after the first run on a machine); ``--cold`` also times a first run with
an empty cache (``NUMBA_CACHE_DIR`` set to a new folder), as on a fresh clone, the kernels' compilation
included.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import _setup  # noqa: F401  (the checkout's src/ on the path)


def cpu_name():
    from uavdaa.bench import machine_info

    return machine_info()["cpu_model"]


def uavdaa_cmd():
    exe = shutil.which("uavdaa")
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir, ".venv", "bin", "uavdaa")
    if os.path.exists(here):
        return [here]
    return [exe] if exe else [sys.executable, "-m", "uavdaa"]


def timed(engine, runs, cache_dir=None):
    out = tempfile.mkdtemp(prefix=f"uavdaa-demo-{engine}-")
    cmd = uavdaa_cmd() + ["reproduce", "all", "--out", out, "--engine", engine]
    if runs:
        cmd += ["--runs", str(runs)]
    env = dict(os.environ)
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = cache_dir
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed: {p.stderr.strip()[-300:]}")
    with open(os.path.join(out, "table2.json")) as f:
        t2 = json.load(f)
    shutil.rmtree(out, ignore_errors=True)
    return wall, t2


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, help="Table 2 intruders and Fig. 7 repetitions (default: the paper's)")
    ap.add_argument("--cold", action="store_true", help="also time a first run with an empty numba cache")
    ap.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = ap.parse_args(argv)
    load0 = os.getloadavg()
    cold = None
    if args.cold:
        cache = tempfile.mkdtemp(prefix="uavdaa-numba-cold-")
        cold, _ = timed("auto", args.runs, cache_dir=cache)
        shutil.rmtree(cache, ignore_errors=True)
    timed("auto", args.runs)  # numba's cache filled for these sources, outside the timings
    auto, t_auto = timed("auto", args.runs)
    step, t_step = timed("step", args.runs)
    same = all(t_auto[m]["min_distance_m"] == t_step[m]["min_distance_m"]
               and t_auto[m]["flight_time_s"] == t_step[m]["flight_time_s"] for m in t_auto if isinstance(t_auto[m], dict))
    res = {"reproduce_all_auto_s": round(auto, 1), "reproduce_all_step_s": round(step, 1),
           "speedup": round(step / auto, 2), "same_table2": same, "target_s": 60, "cpu": cpu_name(),
           "cores": os.cpu_count(), "load_average_before": load0, "load_average_after": os.getloadavg(),
           "reproduce_all_cold_cache_s": None if cold is None else round(cold, 1)}
    print(f"uavdaa reproduce all: {auto:.1f} s (engine auto; target <= 60 s) vs {step:.1f} s with every run in the "
          f"step loop: {step / auto:.2f}x; Table 2 the same: {same}")
    if cold is not None:
        print(f"first run with an empty numba cache (compilation included): {cold:.1f} s")
    print(f"CPU {res['cpu']}, {res['cores']} cores, load average {load0[0]:.2f} before, "
          f"{res['load_average_after'][0]:.2f} after")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(res, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
