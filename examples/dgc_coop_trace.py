"""Trace the pairs of a dgc-coop fleet that pass inside 0.98 R0 (docs/algorithm.md, "A squeezed sender says so").

    python examples/dgc_coop_trace.py SPEC [--law-param key=value ...] [--set path=value ...] [--near 65]

Flies SPEC (``ring:200``, ``utm:5``, ...) with every vehicle on dgc-coop, seed 0, on the compiled
fleet stepper stepped from Python (the flight of ``uavdaa run SPEC --fleet dgc-coop``), and logs at
every step each pair closer than ``--near`` m with each side's treatment of the other, re-made by
`uavdaa.guidance.coop_kernel.treat_rows` on the stepper's own intent tables at the decision's time
and positions (the true positions stand for the measured ones, so a conformance test may differ
from the flight's by the sensor's error): the treatment, the age of the message held, whether it
said resolving or squeezed, its aim and defining vehicle, and how far its prediction was from the
truth. Prints the run's figures (as `uavdaa.experiments.dense.fly_dense`: minimum separation,
losses of separation, arrival, mean delay; and the intent broadcasts per vehicle and second airborne) and, for every pair below 0.98 R0, the 2.5 s before its
closest approach: (t, distance, the first's view of the second, the second's of the first, their
headings in degrees).
"""
import argparse
import json
import math

import numpy as np

from uavdaa.experiments.dense import _pairs_within
from uavdaa.guidance.coop_kernel import C_SIZE, treat_rows
from uavdaa.guidance.dgc_coop import TREATMENTS
from uavdaa.scenario.io import fleet_override_list, load_scenario
from uavdaa.sim.fleet import FleetStepper


def _value(text):
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        return text


def trace(spec, law_params=None, overrides=(), near=65.0):
    """(row of figures, {(i, j): [per-step log]} of the pairs below 0.98 R0, vehicle ids)."""
    sc = load_scenario(spec, overrides=fleet_override_list(spec, "dgc-coop") + list(overrides))
    p = sc.parameters
    sim = FleetStepper(sc, seed=0, fleet_law_overrides={"dgc-coop": dict(law_params)} if law_params else None)
    ids = [v.id for v in sc.vehicles]
    net = sim._net
    coop, m_stamp, m_pos, m_speed, m_resolving, m_aim, m_defining = (net[0], net[2], net[3], net[4], net[5], net[7],
                                                                      net[8])
    r_stamp, r_slot, plan, rank, m_squeezed = net[9], net[10], net[20], net[21], net[24]
    prm = sim.aux[0, :C_SIZE].copy()

    def view(a, b, t, P, V):
        """What vehicle a's decision at t made of vehicle b (P, V: positions and velocities at t)."""
        pos, vel = P[[b]].copy(), V[[b]].copy()
        c, _ = treat_rows(np.array([b]), pos, vel, np.array([p.sensor.sigma]), P[a, 0], P[a, 1], V[a, 0], V[a, 1], t,
                          coop, r_stamp[a], r_slot[a], m_stamp, m_pos, m_speed, m_resolving, m_aim, plan, rank,
                          rank[a], prm, m_squeezed, net[26])
        q, st = r_slot[a, b], r_stamp[a, b]
        held = bool(np.isfinite(st) and m_stamp[b, q] == st)
        resolving = held and bool(m_resolving[b, q])
        return {"treatment": TREATMENTS[c[0]] if c[0] >= 0 else "far", "age": round(float(t - st), 2) if held else None,
                "resolving": resolving, "squeezed": held and bool(m_squeezed[b, q]),
                "aim": round(math.degrees(m_aim[b, q]), 1) if resolving else None,
                "defining": ids[m_defining[b, q]] if held and m_defining[b, q] >= 0 else None,
                "off": round(math.dist(pos[0], P[b]), 1) if c[0] in (0, 1) else None}

    logs, los, n_los, airborne = {}, set(), 0, 0
    while not sim.done:
        P, V, H, k = sim.pos.copy(), sim.vel.copy(), sim.heading.copy(), sim.k
        sim.step()  # the decisions of step k saw P and the intent tables as they are now (after step k's tick)
        idx = np.flatnonzero(sim.active)
        airborne += idx.size
        now = _pairs_within(sim.pos, idx, p.R0)
        n_los += len(now - los)
        los = now
        t = k * p.dt
        for a, b in _pairs_within(P, idx, near):
            logs.setdefault((a, b), []).append((round(t, 1), round(math.dist(P[a], P[b]), 2), view(a, b, t, P, V),
                                                view(b, a, t, P, V), round(math.degrees(H[a]), 1),
                                                round(math.degrees(H[b]), 1)))
    vs = sc.vehicles
    straight = np.array([(math.dist(v.start, v.goal) - p.capture_radius) / v.speed for v in vs])
    arrived = np.isfinite(sim.arrived_at)
    dep = np.array([v.departure for v in vs])
    delay = sim.arrived_at[arrived] - dep[arrived] - straight[arrived]
    row = {"scenario": sc.name, "law_params": law_params, "overrides": list(overrides),
           "fleet_min_separation_vehicles_m": sim.metrics()["fleet_min_separation_vehicles_m"],
           "losses_of_separation": n_los, "arrival_rate": float(arrived.mean()),
           "mean_delay_s": float(delay.mean()) if delay.size else None,
           "broadcasts_per_vehicle_s": float(net[15][0]) / (airborne * p.dt)}
    bad = {q: v for q, v in logs.items() if min(x[1] for x in v) < 0.98 * p.R0}
    return row, bad, ids


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("spec")
    ap.add_argument("--law-param", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    ap.add_argument("--near", type=float, default=65.0)
    a = ap.parse_args()
    lp = {k: _value(v) for k, v in (s.split("=", 1) for s in a.law_param)} or None
    row, bad, ids = trace(a.spec, lp, a.set, a.near)
    print(json.dumps(row))
    for (i, j), log in sorted(bad.items(), key=lambda kv: min(x[1] for x in kv[1])):
        d = [x[1] for x in log]
        k = d.index(min(d))
        print(f"--- {ids[i]} (rank {i}) and {ids[j]} (rank {j}): {min(d)} m at t = {log[k][0]} s")
        for x in log[max(0, k - 25):k + 1]:
            print("  ", json.dumps(x))
