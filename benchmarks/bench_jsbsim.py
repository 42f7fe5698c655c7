"""DGC flying a unicycle vs JSBSim aircraft, in calm air and in wind: separation, flight time, losses.

Usage: python benchmarks/bench_jsbsim.py [--quick] [--json FILE] [--seeds START --count N] [--models M,...]

The encounters: the paper's single scenario ('paper': three zones, one DGC intruder) and held-out
draws of the open-sky family of the tests (`uavdaa.envs.EncounterFamily`, seeds 1601-1604 with one
intruder and 1605-1606 with two), every length (positions, zones, R0, NMAC radius, recognition
range, capture radius, sensor sigmas) and speed scaled by k = V_aircraft / 14 m/s, so that the
unicycle flies the same encounter in the same time (R0 is the paper's 50 m times k, not the
``well_clear`` preset). The ownship flies a unicycle, the c172x (its own roll autopilot) or the J3Cub
(our roll loop), with the turn-rate limit g tan(30 deg) / V known to the law or not; the other
vehicles are unicycles; '<aircraft>+lead5' adds DGC's look-ahead lead_time = 5 s (chosen on
these same encounters among 1.5, 3, 5 and 8 s, so not a held-out figure); 'unicycle-limited' is the unicycle flying that limit (scenario
``turn_rate_limit``), the limit without the roll dynamics. Wind: calm, or 10 m/s from 300 deg with moderate turbulence (JSBSim's
Milspec model; the unicycles drift with the steady part). Seed 0 for every run.

'+kin' rows fly DGC with ``kinematic_bands`` ('+kin+lead5' with the lead too): the bands of the
turn at r_max then the straight, no parameter to tune. '+kin+roll' adds the roll-in
(``turn_accel_limit`` = g p / V from the roll-rate limit p = 10 deg/s: the turn rate ramps to r_max
over 3.3 s first; `roll_in_rate`), '+kin+roll+lead5' the lead too; '+kin+rollid' the roll-in
identified from the aircraft's own step response (`uavdaa.dynamics.jsbsim.roll_in_time`: 5.3 s for
the c172x, 4.6 s for the J3Cub), '+kin+rollid+lead5' with the lead (the roll-in's ramp starts from
the aircraft's measured turn rate, `OwnState.turn_rate`); '+kin+rollid+rollout' (and '+lead5') the
heading capture that anticipates the roll-out too (DGC's ``roll_out``); '+lag' adds DGC's
``perception_lag`` = the sensor's low-pass tau (its exact lag on a constant velocity; none with
'lowpass-predict'), '+turnrc' DGC's ``turn_recognition`` (the recognition range derived from the turn
with its roll-in), 'unicycle-limited+kin+lag+turnrc' both on the limited unicycle (no roll-in);
'+bank' gives the law the coordinated turn rate of the aircraft's bank as its own turn rate (the
dynamics' ``turn_rate`` 'bank') instead of its yaw rate, which turbulence shakes; '+joint' DGC's
``joint_recognition`` (several intruders recognised together at the last decision from which a turn
clears them all; 'unicycle-limited+kin+lag+turnrc+joint' and '<aircraft>+kin+rollid+rollout+lag+turnrc+joint+bank');
'+keep' DGC's ``squeeze_keep_side`` (with every heading blocked, the least margin that frees a heading
on the side committed to; '<aircraft>+kin+rollid+rollout+lag+turnrc+keep+bank', with '+joint' too as
'...+lag+turnrc+joint+keep+bank', and 'unicycle-limited+kin+lag+turnrc+keep'). ``--seeds START --count N`` replaces the encounters by N held-out draws of the
same family, seeds START .. START+N-1 (the first half with one intruder, the rest with two; no
'paper'); ``--models`` keeps only the ownship models named (e.g. ``unicycle,c172x+kin``); ``--sigma S``
sets the sensor's position sigma (m at the paper's scale, scaled by k; 0: exact positions) and
``--filter F`` its filter ('lowpass-predict': no lag; with --sigma 0, perfect perception).
``--json`` is rewritten after every encounter ("complete": false until the end).
"""
import argparse
import copy
import json
import sys
import time

import math

import _setup  # noqa: F401
import numpy as np

from uavdaa.envs.families import EncounterFamily
from uavdaa.scenario.builtin import builtin_dict
from uavdaa.scenario.flight import G
from uavdaa.scenario.model import scenario_from_dict
from uavdaa.sim.engine import simulate

PAPER_SPEED = 14.0
AIRCRAFT = {"c172x": 42.0, "J3Cub": 28.0}
ROLL_RATE_DEG = 10.0  # the inner loop's roll-rate limit (`uavdaa.scenario.flight.Dynamics`'s default), deg/s
LEAD = 5.0  # DGC lead_time (s) of the '+lead' rows: tried 1.5, 3, 5 and 8 s on these encounters, 5 kept
WINDS = {"calm": None, "wind": {"speed": 10.0, "direction_deg": 300.0, "turbulence": "moderate"}}


def scaled(d, k):
    """Scenario dict ``d`` with every length and speed times ``k`` (times unchanged)."""
    d = copy.deepcopy(d)
    p = d.setdefault("parameters", {})
    p.setdefault("R0", 50.0)
    for key in ("R0", "nmac_radius", "recognition_range_intruder", "capture_radius"):
        if p.get(key) is not None:
            p[key] *= k
    p.setdefault("recognition_range_intruder", 250.0 * k)
    p.setdefault("capture_radius", 5.0 * k)
    s = p.setdefault("sensor", {})
    s["sigma"] = s.get("sigma", 50.0) * k
    for key in ("velocity_sigma", "accel_sigma"):
        if s.get(key):
            s[key] *= k
    for o in d.get("obstacles", []):
        o["vertices"] = [[x * k, y * k] for x, y in o["vertices"]]
    for v in d["vehicles"]:
        v["start"] = [c * k for c in v["start"]]
        v["goal"] = [c * k for c in v["goal"]]
        v["speed"] *= k
    return d


def encounters(quick, start=None, count=None):
    if start is not None:
        seeds = [(start + j, 1 if j < count // 2 else 2) for j in range(count)]
        out = []
    else:
        out = [("paper", builtin_dict("paper"))]
        seeds = [(1601, 1), (1602, 1), (1603, 1), (1604, 1), (1605, 2), (1606, 2)]
    for seed, n in seeds[: 2 if quick else None]:
        out.append((f"family-{seed}", EncounterFamily(intruders=n)(np.random.default_rng(seed))))
    return out


def configs():
    for aircraft, V in AIRCRAFT.items():
        yield aircraft, V, "unicycle", None
        # the unicycle with the aircraft's turn-rate limit (the law's and the vehicle's): the limit alone,
        # without roll dynamics
        yield aircraft, V, "unicycle-limited", None
        yield aircraft, V, "unicycle-limited+kin", None
        for knows in (True, False):
            yield aircraft, V, aircraft, {"model": "jsbsim", "aircraft": aircraft, "law_knows_limit": knows}
        # the limit known and DGC's look-ahead (lead_time, s), or its kinematic bands
        yield aircraft, V, f"{aircraft}+lead{LEAD:g}", {"model": "jsbsim", "aircraft": aircraft, "law_knows_limit": True}
        yield aircraft, V, f"{aircraft}+kin", {"model": "jsbsim", "aircraft": aircraft, "law_knows_limit": True}
        yield aircraft, V, f"{aircraft}+kin+lead{LEAD:g}", {"model": "jsbsim", "aircraft": aircraft,
                                                          "law_knows_limit": True}
        # the kinematic bands with the roll-in (turn_accel_limit, `roll_in_rate`), alone and with the lead
        yield aircraft, V, f"{aircraft}+kin+roll", {"model": "jsbsim", "aircraft": aircraft, "law_knows_limit": True}
        yield aircraft, V, f"{aircraft}+kin+roll+lead{LEAD:g}", {"model": "jsbsim", "aircraft": aircraft,
                                                               "law_knows_limit": True}
        # the roll-in identified from the aircraft's own step response (`uavdaa.dynamics.jsbsim.roll_in_time`)
        yield aircraft, V, f"{aircraft}+kin+rollid", {"model": "jsbsim", "aircraft": aircraft, "law_knows_limit": True}
        yield aircraft, V, f"{aircraft}+kin+rollid+lead{LEAD:g}", {"model": "jsbsim", "aircraft": aircraft,
                                                                 "law_knows_limit": True}
        # and the heading capture that anticipates the roll-out (DGC's roll_out)
        yield aircraft, V, f"{aircraft}+kin+rollid+rollout", {"model": "jsbsim", "aircraft": aircraft,
                                                            "law_knows_limit": True}
        yield aircraft, V, f"{aircraft}+kin+rollid+rollout+lead{LEAD:g}", {"model": "jsbsim", "aircraft": aircraft,
                                                                         "law_knows_limit": True}
        # and the perception lag undone (DGC's perception_lag = the filter's tau), the recognition range
        # derived from the turn (DGC's turn_recognition), each and both
        for extra in ("+lag", "+turnrc", "+lag+turnrc"):
            yield aircraft, V, f"{aircraft}+kin+rollid+rollout{extra}", {"model": "jsbsim", "aircraft": aircraft,
                                                                        "law_knows_limit": True}
        yield aircraft, V, "unicycle-limited+kin+lag+turnrc", None
        yield aircraft, V, "unicycle-limited+kin+lag+turnrc+joint", None
        yield aircraft, V, "unicycle-limited+kin+lag+turnrc+keep", None
        # the own turn rate from the bank (the dynamics' turn_rate 'bank') instead of the yaw rate; and
        # the joint recognition of several intruders (DGC's joint_recognition), the squeeze rule keeping
        # the committed side (DGC's squeeze_keep_side)
        for extra in ("", "+lag+turnrc", "+lag+turnrc+joint", "+lag+turnrc+keep", "+lag+turnrc+joint+keep"):
            yield aircraft, V, f"{aircraft}+kin+rollid+rollout{extra}+bank", {
                "model": "jsbsim", "aircraft": aircraft, "law_knows_limit": True, "turn_rate": "bank"}


def roll_in_rate(V, roll_rate_deg=ROLL_RATE_DEG):
    """The roll-in of the '+roll' rows, DGC's turn_accel_limit (rad/s^2): g p / V, the least rate of
    growth of the coordinated turn rate g tan(bank) / V when the bank grows at the roll-rate limit p
    (d/dt g tan(bank) / V = g p / (V cos^2 bank) >= g p / V), so the ramp to r_max = g tan(30 deg) / V
    takes tan(30 deg) / p = 3.3 s against the 3.0 s of the bank's own ramp at p."""
    return G * math.radians(roll_rate_deg) / V


_IDENTIFIED = {}


def identified_roll_in(aircraft, V):
    """The '+rollid' rows' turn_accel_limit (rad/s^2): r_max / T, T the roll-in of the aircraft's own
    step response at V in calm air (`uavdaa.dynamics.jsbsim.roll_in_time`), measured once per run."""
    if (aircraft, V) not in _IDENTIFIED:
        from uavdaa.dynamics.jsbsim import roll_in_time
        from uavdaa.scenario.flight import Dynamics

        dyn = Dynamics(aircraft=aircraft)
        T, lead = roll_in_time(dyn, V)
        print(f"{aircraft}: identified roll-in {T:.3f} s (ramp ahead by at most {math.degrees(lead):.2f} deg)",
              file=sys.stderr, flush=True)
        _IDENTIFIED[(aircraft, V)] = dyn.turn_rate_limit(V) / T
    return _IDENTIFIED[(aircraft, V)]


def filter_lag(d):
    """The low-pass filter's lag (s) of scenario dict ``d``'s sensor: its tau (`SensorParams.time_constant`),
    by which it lags a constant velocity exactly (0 for a filter without lag)."""
    p = scenario_from_dict(d).parameters
    if p.sensor.filter != "lowpass":
        return 0.0
    return p.sensor.time_constant(p.dt)


# the model suffixes that switch a DGC option on
SWITCHES = (("+turnrc", "turn_recognition"), ("+joint", "joint_recognition"), ("+keep", "squeeze_keep_side"),
            ("+kin", "kinematic_bands"))


def overrides(model, V, aircraft=None, lag=0.0):
    """DGC's parameters of a row's model at airspeed ``V`` (None: as built); ``lag`` the '+lag' rows'
    perception_lag (s)."""
    o = {}
    if "+lag" in model and lag > 0.0:
        o["perception_lag"] = lag
    o.update({key: True for suffix, key in SWITCHES if suffix in model})
    if "+lead" in model:
        o["lead_time"] = LEAD
    if "+rollid" in model:
        o["turn_accel_limit"] = identified_roll_in(aircraft, V)
    elif "+roll" in model and "+rollout" not in model:
        o["turn_accel_limit"] = roll_in_rate(V)
    if "+rollout" in model:
        o["roll_out"] = True
    return o or None


def run(quick=False, start=None, count=None, models=None, sigma=None, progress=None, filter=None):
    """The rows; ``progress(rows)`` is called after every encounter (to save what is done)."""
    rows = []
    for name, base in encounters(quick, start, count):
        if progress is not None and rows:
            progress(rows)
        for aircraft, V, model, dyn in configs():
            if models is not None and model not in models:
                continue
            k = V / PAPER_SPEED
            for wname, wind in WINDS.items():
                d = scaled(base, k)
                if sigma is not None:  # the sensor's sigma at the paper's scale (m), scaled
                    d["parameters"].setdefault("sensor", {})["sigma"] = sigma * k
                if filter is not None:
                    d["parameters"].setdefault("sensor", {})["filter"] = filter
                if wind is not None:
                    d["parameters"]["wind"] = wind
                if dyn is not None:
                    d["vehicles"][0]["dynamics"] = dyn
                if model.startswith("unicycle-limited"):
                    d["parameters"]["turn_rate_limit"] = G * math.tan(math.radians(30.0)) / V
                t0 = time.perf_counter()
                res = simulate(d, seed=0, law_overrides=overrides(model, V, aircraft, filter_lag(d)))
                m = res.metrics()
                resolving = [r for r in res.records if r.status == "resolving"]
                rows.append({
                    "encounter": name, "scale": aircraft, "k": k, "R0": 50.0 * k, "model": model,
                    "limit_known": None if dyn is None else dyn["law_knows_limit"], "air": wname,
                    "min_sep_m": m["min_separation_m"], "min_sep_R0": m["min_separation_m"] / (50.0 * k),
                    "flight_time_s": m["flight_time_s"], "arrived": m["arrived"],
                    "los": m["loss_of_separation"], "time_lost_s": m["time_separation_lost_s"],
                    "wall_s": time.perf_counter() - t0,
                    # share of the ownship's resolving decisions whose geometry Theorem 3 covers
                    "theorem3": (sum(3 in r.theorems for r in resolving) / len(resolving)) if resolving else None,
                })
                r = rows[-1]
                print(f"{name:12s} {model:8s} known={r['limit_known']!s:5s} {wname:5s} min/R0={r['min_sep_R0']:.3f} "
                      f"t={r['flight_time_s']} los={r['los']} th3={r['theorem3']} ({r['wall_s']:.1f} s)", file=sys.stderr, flush=True)
    return rows


def summary(rows):
    """Per aircraft, air and knowledge: losses, worst and mean min separation / R0, the goal's check."""
    uni = {(r["encounter"], r["scale"], r["air"]): r for r in rows if r["model"] == "unicycle"}
    out = []
    keys = sorted({(r["scale"], r["model"], r["limit_known"], r["air"]) for r in rows},
                  key=lambda t: (t[0], t[1] != "unicycle", t[3], not t[2]))
    for scale, model, known, air in keys:
        rs = [r for r in rows if (r["scale"], r["model"], r["limit_known"], r["air"]) == (scale, model, known, air)]
        tol = 0.02 if air == "calm" else 0.05
        kept = [r for r in rs if (r["encounter"], scale, air) in uni and uni[(r["encounter"], scale, air)]["min_sep_R0"] >= 1.0]
        short = [r["encounter"] for r in kept if r["min_sep_R0"] < 1.0 - tol]
        out.append({"scale": scale, "model": model, "limit_known": known, "air": air, "runs": len(rs),
                    "los": sum(r["los"] for r in rs), "worst_min_sep_R0": min(r["min_sep_R0"] for r in rs),
                    "mean_min_sep_R0": float(np.mean([r["min_sep_R0"] for r in rs])),
                    "mean_flight_time_s": float(np.mean([r["flight_time_s"] or np.nan for r in rs])),
                    "theorem3_share": float(np.mean([r["theorem3"] for r in rs if r["theorem3"] is not None] or [np.nan])),
                    "goal_tolerance": tol, "goal_kept": f"{len(kept) - len(short)}/{len(kept)}", "short_of_goal": short})
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the paper and two family draws")
    ap.add_argument("--json", help="write the rows and the summary here")
    ap.add_argument("--seeds", type=int, metavar="START", help="held-out family draws from this seed (with --count)")
    ap.add_argument("--count", type=int, default=20, help="how many held-out draws (default 20)")
    ap.add_argument("--models", help="comma-separated ownship models to fly (default all)")
    ap.add_argument("--sigma", type=float, help="sensor position sigma at the paper's scale (m; default the "
                                                "encounter's, 50 m), scaled by k like every length")
    ap.add_argument("--filter", help="the sensor filter of every vehicle (default the encounter's, 'lowpass'; "
                                     "'lowpass-predict' has no lag)")
    ap.add_argument("--from-json", nargs="+", metavar="FILE",
                    help="fly nothing: print the table of the rows saved in these files (merged; a row "
                         "of the same encounter, scale, model and air in two files is kept once)")
    a = ap.parse_args(argv)
    if a.from_json:
        rows, seen = [], set()
        for path in a.from_json:
            with open(path) as f:
                for r in json.load(f)["rows"]:
                    key = (r["encounter"], r["scale"], r["model"], r["limit_known"], r["air"])
                    if key not in seen:  # a row flown in two files (the unicycle's) is kept once
                        seen.add(key)
                        rows.append(r)
        print_table(summary(rows))
        return 0
    if a.count < 1:
        ap.error("--count: must be at least 1")
    if a.sigma is not None and not a.sigma >= 0:
        ap.error("--sigma: must be a non-negative number of metres")
    models = None if a.models is None else set(a.models.split(","))

    def save(rows):
        if a.json:
            with open(a.json, "w") as f:
                json.dump({"rows": rows, "summary": summary(rows), "complete": False}, f, indent=1)

    rows = run(a.quick, a.seeds, a.count if a.seeds is not None else None, models, a.sigma, save, a.filter)
    summ = summary(rows)
    print_table(summ)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"rows": rows, "summary": summ, "complete": True}, f, indent=1)
    return 0


def print_table(summ):
    print("| scale | ownship | limit known | air | runs | LoS | worst min/R0 | mean min/R0 | mean flight s | Thm 3 share | within goal |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for s in summ:
        print(f"| {s['scale']} | {s['model']} | {'-' if s['limit_known'] is None else s['limit_known']} | {s['air']} | "
              f"{s['runs']} | {s['los']} | {s['worst_min_sep_R0']:.3f} | {s['mean_min_sep_R0']:.3f} | "
              f"{s['mean_flight_time_s']:.1f} | {s['theorem3_share']:.2f} | {s['goal_kept']} {' '.join(s['short_of_goal'])} |")


if __name__ == "__main__":
    sys.exit(main())
