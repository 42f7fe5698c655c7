"""Diagnoses of single held-out encounters of bench_jsbsim.py (docs/dynamics.md, "Why the aircraft fall short").

Usage:
  python benchmarks/jsbsim_diagnose.py probe AIRCRAFT MODEL AIR SEED[,SEED...] [--perfect]
  python benchmarks/jsbsim_diagnose.py timeline AIRCRAFT MODEL AIR SEED [--perfect]
  python benchmarks/jsbsim_diagnose.py trace AIRCRAFT MODEL AIR SEED [--perfect] [--every S]
  python benchmarks/jsbsim_diagnose.py roll-rate DEG AIRCRAFT AIR SEED[,SEED...] [--perfect]
  python benchmarks/jsbsim_diagnose.py turn-rate-noise AIRCRAFT [--u RATE]

The encounter is bench_jsbsim.py's held-out draw SEED (1701-1720; one intruder for 1701-1705 and
1711-1715, two for the rest) at the aircraft's scale, MODEL one of its ownship models (e.g.
c172x+kin+rollid), AIR 'calm' or 'wind'; ``--perfect`` gives the sensor sigma 0 and the filter
'lowpass-predict' (no lag).

- probe: at the ownship's first resolving decision, the true range to the nearest intruder and the
  range the law perceived (`DGCRecord.R_d`), and the share of headings whose ramped kinematic path
  (the aircraft's identified roll-in, `uavdaa.dynamics.jsbsim.roll_in_time`) keeps R0 from every
  intruder flown at its true velocity (`kinematic_band` with radius R0); the same share at the
  first step where the true range is within the recognition range. 0: no heading clears.
- timeline: every second, the true ranges, the law's status, psi_d, R_d, the band radii, the
  command u and the measured course rate.
- trace: the decisions around the encounter, every ``--every`` s (0.5 by default) from 5 s before the
  first recognition to 3 s after the closest approach: the true range to each intruder and whether
  the law recognises it, the squeeze rule's margin given up (`DGCRecord.given_up`), the status,
  psi_d, the command and the measured course rate, and the share of headings whose ramped kinematic
  path (the identified roll-in from the measured course rate) keeps R0 from each intruder alone and
  from all of them at once (true positions and velocities); then the first time of each event.
- turn-rate-noise: in the benchmark's wind, commanding u (--u, rad/s; 0: straight), the standard
  deviation and mean of the yaw rate, the course rate and the bank's coordinated turn rate
  (the dynamics' ``turn_rate`` 'yaw' and 'bank') over 30 s.
- roll-rate: the encounter flown with the aircraft's roll-rate limit set to DEG deg/s (the default
  is 10) with DGC's kinematic bands, without and with the roll-in identified again at that rate.
"""
import argparse
import json
import math
import sys

import _setup  # noqa: F401
import numpy as np

import bench_jsbsim as B
from uavdaa.dynamics.jsbsim import roll_in_time
from uavdaa.envs.families import EncounterFamily
from uavdaa.geometry import arc_contains
from uavdaa.guidance._kernel import kinematic_band
from uavdaa.scenario.flight import Dynamics
from uavdaa.sim.engine import simulate


def scenario(seed, aircraft, model, air, perfect, roll_rate=None):
    """bench_jsbsim.py's scenario dict of held-out draw ``seed`` for this ownship model."""
    n = 1 if (seed - 1701) % 10 < 5 else 2
    V = B.AIRCRAFT[aircraft]
    d = B.scaled(EncounterFamily(intruders=n)(np.random.default_rng(seed)), V / B.PAPER_SPEED)
    if perfect:
        d["parameters"]["sensor"]["sigma"] = 0.0
        d["parameters"]["sensor"]["filter"] = "lowpass-predict"
    if B.WINDS[air] is not None:
        d["parameters"]["wind"] = B.WINDS[air]
    if model.startswith(aircraft):
        d["vehicles"][0]["dynamics"] = {"model": "jsbsim", "aircraft": aircraft, "law_knows_limit": True}
        if roll_rate is not None:
            d["vehicles"][0]["dynamics"]["roll_rate_limit_deg"] = roll_rate
        if "+bank" in model:  # the own turn rate from the bank (bench_jsbsim.py's '+bank' rows)
            d["vehicles"][0]["dynamics"]["turn_rate"] = "bank"
    if model.startswith("unicycle-limited"):
        d["parameters"]["turn_rate_limit"] = B.G * math.tan(math.radians(30.0)) / V
    return d


def clear_share(P, vel, i, R0, V, r_max, a):
    """Share of headings (every 0.25 deg) whose ramped kinematic path keeps R0 from every intruder at step i."""
    o, vo = P[i, 0], vel[i, 0]
    phi = math.atan2(vo[1], vo[0])
    arcs = []
    for j in range(1, P.shape[1]):
        r, v = P[i, j] - o, vel[i, j]
        if not np.all(np.isfinite(r)):
            continue
        s, ln = np.empty(4), np.empty(4)
        k = kinematic_band(False, r[0], r[1], v[0], v[1], R0, 0.0, 0.0, np.empty(0), np.empty(0), V, phi, r_max,
                           s, ln, a)
        arcs += [(s[q], s[q] + ln[q]) for q in range(k)]
    th = np.linspace(-math.pi, math.pi, 1441)[:-1]
    return sum(not any(arc_contains(A, t) for A in arcs) for t in th) / len(th)


def probe(seed, aircraft, model, air, perfect):
    V = B.AIRCRAFT[aircraft]
    d = scenario(seed, aircraft, model, air, perfect)
    res = simulate(d, seed=0, law_overrides=B.overrides(model, V, aircraft, B.filter_lag(d)))
    R0 = d["parameters"]["R0"]
    rc = d["parameters"]["recognition_range_intruder"]
    r_max = B.G * math.tan(math.radians(30.0)) / V
    a = B.identified_roll_in(aircraft, V)
    P = res.positions
    vel = np.gradient(P, res.dt, axis=0)
    near = np.nanmin(np.where(np.isnan(res.distance_vehicles), np.inf, res.distance_vehicles), axis=1)
    out = {"encounter": seed, "model": model, "air": air, "min_sep_R0": res.metrics()["min_separation_m"] / R0}
    first = next((r for r in res.records if r.status == "resolving"), None)
    if first is not None:
        i = int(round(first.time / res.dt))
        out.update(t_resolve=first.time, true_range=float(near[i]), perceived_range=float(first.R_d),
                   clear_at_resolve=clear_share(P, vel, i, R0, V, r_max, a))
    within = np.where(near <= rc)[0]
    if len(within):
        i = int(within[0])
        out.update(t_true_within_rc=float(res.times[i]), clear_at_true_rc=clear_share(P, vel, i, R0, V, r_max, a))
    return {k: (round(v, 3) if isinstance(v, float) else v) for k, v in out.items()}


def timeline(seed, aircraft, model, air, perfect):
    V = B.AIRCRAFT[aircraft]
    d = scenario(seed, aircraft, model, air, perfect)
    res = simulate(d, seed=0, law_overrides=B.overrides(model, V, aircraft, B.filter_lag(d)))
    R0 = d["parameters"]["R0"]
    print(f"R0 {R0:g} m, min separation {res.metrics()['min_separation_m'] / R0:.3f} R0")
    recs = {round(r.time, 2): r for r in res.records}
    course = np.unwrap(res.headings[:, 0])
    for i in range(0, len(res.times) - 1, 10):
        r = recs.get(round(res.times[i], 2))
        law = "" if r is None else (f"{r.status:9s} psi_d={r.psi_d:+.2f} R_d={r.R_d:6.0f} "
                                    f"Rp={np.round(r.protected_radius, 0)}")
        rate = (course[i + 1] - course[i]) / res.dt
        print(f"t={res.times[i]:5.1f} range={np.round(res.distance_vehicles[i, 1:], 0)} u={res.commands[i, 0]:+.3f} "
              f"course rate={rate:+.3f} {law}")


def _shares(P, vel, i, R0, V, r_max, a, r0):
    """Shares of headings whose ramped path (from the turn rate r0) keeps R0 from each intruder alone and from all."""
    o, vo = P[i, 0], vel[i, 0]
    phi = math.atan2(vo[1], vo[0])
    th = np.linspace(-math.pi, math.pi, 1441)[:-1]
    blocked_all = np.zeros(th.shape, dtype=bool)
    alone = []
    for j in range(1, P.shape[1]):
        r, v = P[i, j] - o, vel[i, j]
        if not np.all(np.isfinite(r)):
            alone.append(float("nan"))
            continue
        s, ln = np.empty(4), np.empty(4)
        k = kinematic_band(False, r[0], r[1], v[0], v[1], R0, 0.0, 0.0, np.empty(0), np.empty(0), V, phi, r_max,
                           s, ln, a, r0)
        b = np.array([any(arc_contains((s[q], s[q] + ln[q]), t) for q in range(k)) for t in th])
        alone.append(1.0 - b.mean())
        blocked_all |= b
    return alone, 1.0 - blocked_all.mean()


def trace(seed, aircraft, model, air, perfect, every=0.5):
    V = B.AIRCRAFT[aircraft]
    d = scenario(seed, aircraft, model, air, perfect)
    res = simulate(d, seed=0, law_overrides=B.overrides(model, V, aircraft, B.filter_lag(d)))
    R0 = d["parameters"]["R0"]
    r_max = B.G * math.tan(math.radians(30.0)) / V
    a = B.identified_roll_in(aircraft, V)
    P = res.positions
    vel = np.gradient(P, res.dt, axis=0)
    course = np.unwrap(res.headings[:, 0])
    rate = np.gradient(course, res.dt)
    dist = res.distance_vehicles[:, 1:]
    near = np.nanmin(np.where(np.isnan(dist), np.inf, dist), axis=1)
    recs = {int(round(r.time / res.dt)): r for r in res.records}
    n = dist.shape[1]
    ids = [v["id"] for v in d["vehicles"][1:]]

    def rec(r, j):  # whether the law recognised vehicle j + 1 (the records list the perceived intruders only)
        return ids[j] in r.intruder_ids and bool(r.recognised[list(r.intruder_ids).index(ids[j])])

    speeds = [float(np.linalg.norm(vel[1, j])) for j in range(1, P.shape[1])]
    print(f"{aircraft} {model} {air} {seed}: R0 {R0:g} m, min separation {res.metrics()['min_separation_m'] / R0:.3f} R0; "
          f"intruder speeds {np.round(speeds, 1)} m/s")
    first = {}
    for i in sorted(recs):
        r = recs[i]
        for j in range(n):
            if rec(r, j) and f"recognised {j + 1}" not in first:
                first[f"recognised {j + 1}"] = (i, float(dist[i, j]))
        if r.squeezed and "squeezed" not in first:
            first["squeezed"] = (i, float(near[i]))
    i_min = int(np.argmin(near))
    i0 = min(v[0] for v in first.values()) - int(round(5.0 / res.dt)) if first else max(0, i_min - 100)
    step = max(1, int(round(every / res.dt)))
    for i in range(max(0, i0), min(len(res.times) - 1, i_min + int(round(3.0 / res.dt))) + 1, step):
        r = recs.get(i)
        alone, both = _shares(P, vel, i, R0, V, r_max, a, float(rate[i]))
        if both == 0.0 and "no clearing turn from all" not in first:
            first["no clearing turn from all"] = (i, float(near[i]))
        law = "" if r is None else (f"rec={''.join('1' if rec(r, j) else '0' for j in range(n))} "
                                    f"give={r.given_up:.2f} {r.status:9s} {r.side or '-':5s} by {r.defining_object or '-':8s} "
                                    f"psi_d={r.psi_d:+.2f} "
                                    f"Rp={np.round(r.protected_radius, 0)}")
        print(f"t={res.times[i]:5.1f} range={np.round(dist[i], 0)} u={res.commands[i, 0]:+.3f} "
              f"rate={rate[i]:+.3f} clear alone={np.round(alone, 2)} all={both:.2f} {law}")
    for k, (i, rng) in sorted(first.items(), key=lambda kv: kv[1][0]):
        print(f"first {k}: t={res.times[i]:.1f} s (nearest intruder at {rng:.0f} m)")
    print(f"closest: t={res.times[i_min]:.1f} s, {near[i_min]:.0f} m ({near[i_min] / R0:.3f} R0)")


def roll_rate(deg, seed, aircraft, air, perfect):
    V = B.AIRCRAFT[aircraft]
    dyn = Dynamics(aircraft=aircraft, roll_rate_limit_deg=deg)
    T, _ = roll_in_time(dyn, V)
    d = scenario(seed, aircraft, aircraft, air, perfect, roll_rate=deg)
    out = {"encounter": seed, "aircraft": aircraft, "air": air, "roll_rate_deg": deg, "roll_in_s": round(T, 2)}
    for name, over in (("kin", {"kinematic_bands": True}),
                       ("kin+rollid", {"kinematic_bands": True, "turn_accel_limit": dyn.turn_rate_limit(V) / T})):
        res = simulate(d, seed=0, law_overrides=over)
        out[name] = round(res.metrics()["min_separation_m"] / d["parameters"]["R0"], 3)
    return out


def turn_rate_noise(aircraft, u=0.0, seconds=35.0, seed=3):
    """Standard deviation and mean (rad/s) over the last 30 s of ``seconds`` of the yaw rate, the course rate
    and the bank's coordinated turn rate g tan(bank) / V, commanding ``u`` in bench_jsbsim.py's wind
    (10 m/s from 300 deg, moderate turbulence)."""
    from uavdaa.dynamics.jsbsim import JSBSimAircraft
    from uavdaa.scenario.flight import parse_wind
    from uavdaa.scenario.importers.geodesy import LocalProjection

    V = B.AIRCRAFT[aircraft]
    wind = parse_wind(B.WINDS["wind"], "wind", lambda x, *_, **__: float(x))
    out = {"aircraft": aircraft, "u": u}
    for kind in ("yaw", "bank"):
        ac = JSBSimAircraft(Dynamics(aircraft=aircraft, turn_rate=kind), (0.0, 0.0), 0.0, V,
                            LocalProjection(21.43, 38.37), wind=wind, seed=seed)
        rates, course = [], []
        for _ in range(int(round(seconds * 10))):
            ac.step(u, 12)
            rates.append(ac.turn_rate())
            course.append(ac.measured()[2])
        r = np.array(rates[-300:])
        out[kind] = {"sd": round(float(r.std()), 4), "mean": round(float(r.mean()), 4)}
    c = np.diff(np.unwrap(course))[-300:] / 0.1
    out["course"] = {"sd": round(float(c.std()), 4), "mean": round(float(c.mean()), 4)}
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="what", required=True)
    p = sub.add_parser("turn-rate-noise")
    p.add_argument("aircraft", choices=sorted(B.AIRCRAFT))
    p.add_argument("--u", type=float, default=0.0)
    for name in ("probe", "timeline", "trace", "roll-rate"):
        p = sub.add_parser(name)
        if name == "roll-rate":
            p.add_argument("deg", type=float)
        p.add_argument("aircraft", choices=sorted(B.AIRCRAFT))
        if name != "roll-rate":
            p.add_argument("model")
        p.add_argument("air", choices=sorted(B.WINDS))
        p.add_argument("seeds")
        p.add_argument("--perfect", action="store_true")
        if name == "trace":
            p.add_argument("--every", type=float, default=0.5)
    a = ap.parse_args(argv)
    if a.what == "turn-rate-noise":
        print(json.dumps(turn_rate_noise(a.aircraft, a.u)))
        return 0
    seeds = [int(s) for s in a.seeds.split(",")]
    for s in seeds:
        if a.what == "probe":
            print(json.dumps(probe(s, a.aircraft, a.model, a.air, a.perfect)), flush=True)
        elif a.what == "timeline":
            timeline(s, a.aircraft, a.model, a.air, a.perfect)
        elif a.what == "trace":
            trace(s, a.aircraft, a.model, a.air, a.perfect, a.every)
        else:
            print(json.dumps(roll_rate(a.deg, s, a.aircraft, a.air, a.perfect)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
