"""Fleet steps for N = 10 to 10 000 UAVs, and the BlueSky ring when installed; the congested ring(1000).

Usage: python benchmarks/bench_fleet.py [--quick] [--json FILE] [--no-bluesky]
(the same as `uavdaa bench --only fleet-10,fleet-100,fleet-1000,fleet-10000,bluesky`);

       python benchmarks/bench_fleet.py --congested [--json FILE]
(`uavdaa bench --only fleet-congested`: ring(1000) with every UAV on dgc-coop and on DGC, each flown to
step 24 000 (t = 2400 s), then the next 100 steps timed by CPU time, best of 5 repetitions of the same
window; about 5 minutes of CPU);

       python benchmarks/bench_fleet.py --profile-flight LAW [--ring N] [--every K]
(the whole flight of ring(N) on LAW, step by step: per block of K steps the mean CPU time per step,
candidate and recognised intruders per UAV and the vehicles resolving, to find the congested phase;
ring(1000) on dgc-coop takes about 10 minutes of CPU).
"""
import argparse
import sys
import time

import _setup  # noqa: F401

from uavdaa.bench import main


def profile_flight(law, n, every):
    import numpy as np

    from uavdaa.bench import congested_stepper

    st = congested_stepper(law, n, 0)
    print(f"ring({n}) on {law}: {st.n} UAVs, sensing {st.sensing}")
    print("steps            CPU ms/step  candidates/UAV  recognised/UAV  resolving  active")
    rows = []
    cpu = 0.0
    while not st.done:
        c0 = time.process_time()
        st.step()
        c = time.process_time() - c0
        cpu += c
        q = st.last_step_stats
        act = max(1, int(st.active.sum()))
        rows.append((c, q["candidates"] / act, q["recognised"] / act,
                     int(np.count_nonzero(st.prev_side)), act))
        if len(rows) == every or st.done:
            a = np.array(rows, dtype=float).mean(axis=0)
            print(f"{st.k - len(rows):6d}-{st.k:<6d}  {1e3 * a[0]:11.2f}  {a[1]:14.2f}  {a[2]:14.2f}  {a[3]:9.0f}  "
                  f"{a[4]:6.0f}", flush=True)
            rows = []
    m = st.metrics()
    print(f"{st.k} steps, {cpu:.1f} s of CPU, {1e3 * cpu / st.k:.2f} ms per step (wall time "
          f"{1e3 * st.wall_time / st.k:.2f} ms), fleet minimum {m['fleet_min_separation_vehicles_m']:.3f} m, all arrived: {m['fleet_arrived']}")


if __name__ == "__main__":
    argv = sys.argv[1:]
    if "--profile-flight" in argv:
        ap = argparse.ArgumentParser()
        ap.add_argument("--profile-flight", metavar="LAW", required=True)
        ap.add_argument("--ring", type=int, default=1000)
        ap.add_argument("--every", type=int, default=1000)
        a = ap.parse_args(argv)
        profile_flight(a.profile_flight, a.ring, a.every)
        sys.exit(0)
    if "--congested" in argv:
        argv.remove("--congested")
        sys.exit(main(["--only", "fleet-congested"] + argv))
    sys.exit(main(["--only", "fleet-10,fleet-100,fleet-1000,fleet-10000,bluesky"] + argv))
