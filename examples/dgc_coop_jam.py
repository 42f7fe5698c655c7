"""Watch a dgc-coop fleet jam (docs/algorithm.md, "utm:50: why it jams").

    python examples/dgc_coop_jam.py SPEC [LAW_PARAMS_JSON] [path=value ...]
    python examples/dgc_coop_jam.py utm:50 '{"squeezed_intent": "stamp"}' parameters.time_limit=250

Flies SPEC with every vehicle on dgc-coop (seed 0, the compiled fleet stepper stepped from Python:
the flight of ``uavdaa run SPEC --fleet dgc-coop``) and prints every 10 s: the vehicles in the air,
the departures due but held on the ground (another vehicle within 2 R0 of the start), the arrivals,
the pairs that entered R0 so far, the median over the vehicles in the air of the progress towards
the goal over the last 10 s as a fraction of the speed, the shares making less than 0.1 of it and
moving away from the goal, and the share whose latest broadcast said squeezed at some step of those
10 s. At the end, for the vehicles in the air: slow (progress < 0.1) against the others, their
distance to the zones, neighbours within 150 m and squeeze shares, and how long the held departures
have waited.
"""
import json
import sys

import numpy as np
import shapely
from scipy.spatial import cKDTree

from uavdaa.experiments.dense import _pairs_within
from uavdaa.scenario.io import fleet_override_list, load_scenario
from uavdaa.sim.fleet import FleetStepper


def main(spec, law_params, overrides, every=100):
    sc = load_scenario(spec, overrides=fleet_override_list(spec, "dgc-coop") + list(overrides))
    p = sc.parameters
    sim = FleetStepper(sc, seed=0, fleet_law_overrides={"dgc-coop": law_params} if law_params else None)
    n = sim.n
    goal = np.array([v.goal for v in sc.vehicles])
    start = np.array([v.start for v in sc.vehicles])
    dep = np.array([v.departure for v in sc.vehicles])
    speed = np.array([v.speed for v in sc.vehicles])
    count, m_squeezed = sim._net[1], sim._net[24]  # IntentNetwork.count, .m_squeezed
    K = m_squeezed.shape[1]
    zones = shapely.union_all([shapely.Polygon(o.vertices) for o in sc.obstacles]) if sc.obstacles else None
    before = np.hypot(*(goal - sim.pos).T)
    los, n_los = set(), 0
    while not sim.done:
        k0 = sim.k
        flagged = np.zeros(n)
        for _ in range(every):
            if sim.done:
                break
            sim.step()
            flagged += m_squeezed[np.arange(n), (count - 1) % K] & (count > 0) & sim.active
            now = _pairs_within(sim.pos, np.flatnonzero(sim.active), p.R0)
            n_los += len(now - los)
            los = now
        act = sim.active
        d = np.hypot(*(goal - sim.pos).T)
        prog = ((before - d) / (speed * (sim.k - k0) * p.dt))[act]
        before = d
        t = sim.k * p.dt
        held = ~act & (dep <= t) & np.isnan(sim.arrived_at) & np.isnan(sim.departed_at)
        sq = flagged[act] > 0
        print(f"t={t:6.0f} s  air={act.sum():5d} held={held.sum():4d} arrived={np.isfinite(sim.arrived_at).sum():5d} "
              f"LoS={n_los:5d} progress={np.median(prog) if prog.size else 0:5.2f} "
              f"slow={np.mean(prog < 0.1) if prog.size else 0:4.2f} away={np.mean(prog < 0) if prog.size else 0:4.2f} "
              f"flagged={np.mean(sq) if prog.size else 0:4.2f}", flush=True)
    ia = np.flatnonzero(sim.active)
    if ia.size == 0:
        return
    P = sim.pos[ia]
    dz = shapely.distance(shapely.points(P), zones) if zones is not None else np.full(ia.size, np.inf)
    nb = np.array([len(x) - 1 for x in cKDTree(P).query_ball_point(P, 150.0)])
    slow = prog < 0.1
    for name, m in (("slow", slow), ("others", ~slow)):
        if m.any():
            print(f"{name}: {m.sum()} in the air, within 100 m of a zone {np.mean(dz[m] < 100):.2f}, median distance "
                  f"to the zones {np.median(dz[m]):.0f} m, neighbours within 150 m {nb[m].mean():.2f}, flagged "
                  f"squeezed in the last window {np.mean(sq[m]):.2f}")
    if held.any():
        wait = t - dep[held]
        print(f"held departures: {held.sum()}, waiting median {np.median(wait):.1f} s, max {wait.max():.1f} s")


if __name__ == "__main__":
    args = sys.argv[1:]
    law = json.loads(args[1]) if len(args) > 1 and args[1].startswith("{") else {}
    main(args[0], law, [a for a in args[1:] if not a.startswith("{")])
