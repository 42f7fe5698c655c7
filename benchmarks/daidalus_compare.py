"""uavdaa's 3-D conflict detection and blocked headings against DAIDALUS (issue 13).

DAIDALUS (NASA, v2.0.4; NASA Open Source Agreement) is not shipped with uavdaa. When its C++ sources are
present (``UAVDAA_DAIDALUS_SRC``, else ``../shared/vendor/daidalus`` or ``../../shared/vendor/daidalus``
from the checkout), this script copies them into a cache folder (``UAVDAA_CACHE`` or
``~/.cache/uavdaa``)/daidalus, builds the library there (``make -j2 lib``) and a small driver of ours
(``benchmarks/daidalus/daa_cylinder.cpp``), and compares, with DAIDALUS configured to the same cylinder
(its CD3D configuration with DTHR = R0, ZTHR = h0, no time thresholds, the same look-ahead, recovery and
collision-avoidance bands off, 0.1 deg direction step):

- conflict detection: which intruders are in conflict (DAIDALUS: alert level > 0; uavdaa:
  `uavdaa.guidance.blocked.in_conflict_3d`) at every step of every encounter;
- blocked headings: uavdaa's `blocked_headings_3d` against DAIDALUS's horizontal direction bands on the
  0.1 deg grid, where both are defined (no RECOVERY band, the ownship not inside the cylinder already),
  a grid heading within 0.1 deg of a band edge of either counted as agreeing (DAIDALUS's bands are
  resolved to its 0.1 deg step).

Encounters: the DAIDALUS files in tests/data/daidalus (every recorded second) and N generated 3-D
encounters (random geometry, vertical offsets at the closest approach from 0 to 3 h0, climbing and
descending intruders) seen every 5 s over 60 s of straight flight.

    python benchmarks/daidalus_compare.py [--generated 200] [--seed 13] [--json out.json] [--fly]
    python benchmarks/daidalus_compare.py --encounters-only

``--fly`` also flies the 3-D DGC law through each generated encounter (uavdaa's step loop) and reports
its losses of separation (cylinder) and altitude deviation, and flies each imported file (2-D, 3-D, 3-D
with a 5 s resolution hold) for the per-intruder table (also printed as Markdown on stderr);
``--encounters-only`` computes that table alone. Exit code 3 when DAIDALUS is not available.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import _setup  # noqa: F401  (the checkout's src/ on the path)
import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
DRIVER = HERE / "daidalus" / "daa_cylinder.cpp"
FT = 0.3048
CONFLICT_REGIONS = (2, 3, 4)  # BandsRegion FAR, MID, NEAR
RECOVERY = 5


def find_sources() -> Path | None:
    """The DAIDALUS source folder (the one holding C++/ and Configurations/), or None."""
    env = os.environ.get("UAVDAA_DAIDALUS_SRC")
    cands = [Path(env)] if env else []
    cands += [ROOT.parent / "shared" / "vendor" / "daidalus", ROOT.parent.parent / "shared" / "vendor" / "daidalus"]
    for c in cands:
        if (c / "C++" / "Makefile").is_file() and (c / "Configurations" / "CD3D.conf").is_file():
            return c.resolve()
    return None


def cache_dir() -> Path:
    return Path(os.environ.get("UAVDAA_CACHE", Path.home() / ".cache" / "uavdaa")) / "daidalus"


def build(sources: Path, *, log=sys.stderr) -> Path:
    """Build DAIDALUS's library and our driver in the cache folder (once); return the driver's path."""
    cache = cache_dir()
    cache.mkdir(parents=True, exist_ok=True)
    src = cache / "src"
    if not (src / "Makefile").is_file():
        shutil.copytree(sources / "C++", src, dirs_exist_ok=True)
    libs = sorted((src / "lib").glob("DAIDALUSv*.a")) if (src / "lib").is_dir() else []
    if not libs:
        print(f"building DAIDALUS in {src} (make -j2 lib; minutes)", file=log)
        subprocess.run(["make", "-j2", "lib"], cwd=src, check=True, stdout=subprocess.DEVNULL)
        libs = sorted((src / "lib").glob("DAIDALUSv*.a"))
    key = hashlib.sha256(DRIVER.read_bytes()).hexdigest()[:12]
    exe = cache / f"daa_cylinder-{key}"
    if not exe.is_file():
        subprocess.run(["g++", "-O2", "-I", str(src / "include"), "-o", str(exe), str(DRIVER), str(libs[-1])],
                       check=True)
    return exe


def write_config(sources: Path, R0: float, h0: float, lookahead: float, path: Path) -> Path:
    """DAIDALUS's CD3D configuration set to the cylinder R0 x h0 (m) and the look-ahead (s)."""
    text = (sources / "Configurations" / "CD3D.conf").read_text()
    set_to = {
        "lookahead_time": f"{lookahead!r} [s]", "CD3D_alert_1_alerting_time": f"{lookahead!r} [s]",
        "CD3D_alert_1_early_alerting_time": f"{lookahead!r} [s]", "CD3D_det_1_D": f"{R0!r} [m]",
        "CD3D_det_1_H": f"{h0!r} [m]", "step_hdir": "0.1 [deg]", "recovery_hdir": "false", "recovery_hs": "false",
        "recovery_vs": "false", "recovery_alt": "false", "ca_bands": "false", "min_airspeed": "0.0 [knot]",
        "min_hs": "0.0 [knot]", "max_hs": "2000.0 [knot]", "min_vs": "-20000.0 [fpm]", "max_vs": "20000.0 [fpm]",
        "min_alt": "-100000.0 [ft]", "max_alt": "200000.0 [ft]",
    }
    out = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        out.append(f"{key} = {set_to.pop(key)}" if key in set_to else line)
    out += [f"{k} = {v}" for k, v in set_to.items()]
    path.write_text("\n".join(out) + "\n")
    return path


# ---------------------------------------------------------------- encounters as states
def state_line(tag, p, v):
    return tag + "".join(f" {float(x)!r}" for x in (p[0], p[1], p[2], v[0], v[1], v[2]))


def run_daidalus(exe: Path, conf: Path, cases) -> list:
    """DAIDALUS's (alert levels, bands [(low deg, high deg, region)]) for each case (own, intruders)."""
    lines = []
    for own, intr in cases:
        lines.append(f"case {len(intr)}")
        lines.append(state_line("own", *own))
        lines += [state_line("intr", *q) for q in intr]
    out = subprocess.run([str(exe), str(conf)], input="\n".join(lines) + "\n", capture_output=True, text=True,
                         check=True).stdout.split("\n")
    res = []
    k = 0
    for _ in cases:
        alerts = [int(x) for x in out[k].split()[1:]]
        nb = int(out[k + 1].split()[1])
        bands = [tuple(float(x) for x in out[k + 2 + i].split()) for i in range(nb)]
        k += 2 + nb
        res.append((alerts, bands))
    return res


def daidalus_decision_time(exe: Path, conf: Path, case, reps=20000) -> float:
    """DAIDALUS's mean seconds per decision (set the states, alert levels, direction bands) on ``case``."""
    own, intr = case
    text = "\n".join([f"time {reps}", f"case {len(intr)}", state_line("own", *own)]
                     + [state_line("intr", *q) for q in intr]) + "\n"
    out = subprocess.run([str(exe), str(conf)], input=text, capture_output=True, text=True, check=True).stdout
    return float(out.split()[1])


def ours(case, R0, h0, lookahead):
    """uavdaa's (conflict flags, blocked arcs) for a case."""
    from uavdaa.guidance.blocked import blocked_headings_3d, in_conflict_3d

    (p, v), intr = case
    flags = [in_conflict_3d(q[:2] - p[:2], w[:2] - v[:2], q[2] - p[2], w[2] - v[2], R0, h0, lookahead) for q, w in intr]
    speed = float(np.hypot(v[0], v[1]))
    arcs = blocked_headings_3d(p[:2], speed, altitude=p[2], vertical_speed=v[2],
                               intruders=[(q[:2], w[:2], q[2], w[2]) for q, w in intr], R0=R0, h0=h0,
                               lookahead=lookahead) if speed > 0 else None
    return flags, arcs


GRID = (np.arange(3600) + 0.5) * 0.1  # track angles (deg), between DAIDALUS's 0.1 deg steps


def compare_bands(arcs, bands):
    """(agreeing grid headings, compared grid headings), or None where DAIDALUS has a RECOVERY band."""
    if arcs is None or any(int(b[2]) == RECOVERY for b in bands):
        return None
    theirs = np.zeros(GRID.size, dtype=bool)
    edges = []
    for lo, hi, reg in bands:
        if int(reg) in CONFLICT_REGIONS:
            theirs |= (GRID >= lo) & (GRID <= hi)
            edges += [lo, hi]
    th = np.radians(90.0 - GRID)  # math angle from +x, counter-clockwise
    mine = np.zeros(GRID.size, dtype=bool)
    for a, b in arcs:
        d = (th - a) % (2 * np.pi)
        mine |= d <= ((b - a) % (2 * np.pi) if (a, b) != (-np.pi, np.pi) else 2 * np.pi)
        edges += [(90.0 - math.degrees(a)) % 360.0, (90.0 - math.degrees(b)) % 360.0]
    near = np.zeros(GRID.size, dtype=bool)
    for e in edges:
        dd = np.abs((GRID - e + 180.0) % 360.0 - 180.0)
        near |= dd <= 0.1 + 1e-9
    ok = (mine == theirs) | near
    return int(ok.sum()), GRID.size


def file_cases(path, *, with_ids=False, with_times=False):
    """Every recorded second of a DAIDALUS (or MIT LL) file as (own, intruders) states in local ENU metres;
    with ``with_ids`` also the intruders' names per case, with ``with_times`` also each case's time
    (s from the file's first record, the imported scenario's clock)."""
    from uavdaa.scenario.importers.encounters import read_daidalus, read_mitll
    from uavdaa.scenario.importers.geodesy import LocalProjection

    tracks = read_mitll(path) if Path(path).suffix == ".txt" else read_daidalus(path)
    if tracks[0].lonlat is not None:
        ll = np.concatenate([tr.lonlat for tr in tracks])
        proj = LocalProjection(float(ll[:, 0].mean()), float(ll[:, 1].mean()))
        xy = [proj.forward_points(tr.lonlat) for tr in tracks]
    else:
        xy = [tr.xy for tr in tracks]

    def at(k, t):
        tr = tracks[k]
        i = int(np.searchsorted(tr.t, t))
        if i >= tr.t.size or tr.t[i] != t:
            return None
        vz = np.gradient(tr.alt, tr.t)[i] if tr.t.size > 1 else 0.0
        return (np.array([xy[k][i, 0], xy[k][i, 1], tr.alt[i]]),
                np.array([tr.velocity[i, 0], tr.velocity[i, 1], vz]))

    cases, names, times = [], [], []
    t0 = min(float(tr.t[0]) for tr in tracks)
    for t in tracks[0].t:
        own = at(0, t)
        got = [(tracks[k].id, at(k, t)) for k in range(1, len(tracks))]
        got = [(n, s) for n, s in got if s is not None]
        if got:
            cases.append((own, [s for _, s in got]))
            names.append([n for n, _ in got])
            times.append(float(t) - t0)
    if with_times:
        return cases, names, times
    return (cases, names) if with_ids else cases


def markdown_table(rows) -> str:
    """The per-intruder rows of `encounter_table` as a Markdown table."""
    yn = {True: "yes", False: "no"}
    t = lambda x: "-" if x is None else f"{x:.1f}"  # noqa: E731
    hold = rows[0]["hold_s"] if rows else 0.0
    out = ["| file | intruder | 2-D uavdaa manoeuvres (first, s) | 3-D uavdaa manoeuvres (first, s) | "
           f"DAIDALUS alerts (first, s) | vertical sep. at closest 3-D approach (m) | episodes 2-D / 3-D / 3-D hold {hold:g} s | "
           "loss of separation 2-D / 3-D / 3-D hold |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        out.append(f"| {r['file']} | {r['intruder']} | {yn[r['uavdaa_2d_manoeuvres']]} ({t(r['first_2d_s'])}) | "
                   f"{yn[r['uavdaa_3d_manoeuvres']]} ({t(r['first_3d_s'])}) | {yn[r['daidalus_alerts']]} "
                   f"({t(r['first_alert_s'])}) | {t(r['closest_3d_vertical_m'])} | {r['episodes_2d']} / "
                   f"{r['episodes_3d']} / {r['episodes_3d_hold']} | {yn[r['los_2d']]} / {yn[r['los_3d']]} / "
                   f"{yn[r['los_3d_hold']]} |")
    return "\n".join(out)


def encounter_table(exe, sources, tmp, *, h0=450 * FT, lookahead=180.0, hold=5.0):
    """Per intruder of the DAIDALUS and MIT LL files: did 2-D uavdaa manoeuvre, does 3-D uavdaa (h0 set),
    does DAIDALUS alert (the same cylinder: the imported scenario's R0 by h0, the look-ahead); when each
    first did, the resolution episodes of each flight, and those of the 3-D law with the hold ``hold`` (s)."""
    from uavdaa.scenario.importers import import_file
    from uavdaa.scenario.io import load_scenario
    from uavdaa.sim.engine import simulate

    rows = []
    files = sorted((ROOT / "tests" / "data" / "daidalus").glob("*.daa")) + sorted(
        (ROOT / "tests" / "data" / "mitll-encounters").glob("*.txt"))
    for f in files:
        d = import_file(f)
        runs = {}
        for dim, ov, kw in (("2d", [], {}), ("3d", [f"parameters.h0={h0!r}"], {}),
                            ("3d_hold", [f"parameters.h0={h0!r}"], {"law_overrides": {"hold_time": hold}})):
            sc = load_scenario(d, overrides=ov)
            r = simulate(sc, **kw)
            acted = {}
            for rec in r.records:
                if rec.status != "clear" and rec.defining_object is not None:
                    acted.setdefault(rec.defining_object, rec.time)
            runs[dim] = (acted, r.metrics(), sc.parameters.R0)
        R0 = runs["2d"][2]
        conf = write_config(sources, R0, h0, lookahead, tmp / f"cyl-{R0:g}-{h0:g}-{lookahead:g}.conf")
        cases, names, times = file_cases(f, with_ids=True, with_times=True)
        alerts = run_daidalus(exe, conf, cases)
        first_alert = {}
        for t, nm, (al, _) in zip(times, names, alerts):
            for n, a in zip(nm, al):
                if a > 0:
                    first_alert.setdefault(n, t)
        for v in load_scenario(d).vehicles[1:]:
            rows.append({"file": f.name, "intruder": v.id, "uavdaa_2d_manoeuvres": v.id in runs["2d"][0],
                         "uavdaa_3d_manoeuvres": v.id in runs["3d"][0], "daidalus_alerts": v.id in first_alert,
                         "los_2d": runs["2d"][1]["loss_of_separation"], "los_3d": runs["3d"][1]["loss_of_separation"],
                         "closest_3d_vertical_m": runs["3d"][1]["closest_3d_vertical_m"],
                         "first_2d_s": runs["2d"][0].get(v.id), "first_3d_s": runs["3d"][0].get(v.id),
                         "first_alert_s": first_alert.get(v.id),
                         "episodes_2d": runs["2d"][1]["resolution_episodes"],
                         "episodes_3d": runs["3d"][1]["resolution_episodes"],
                         "episodes_3d_hold": runs["3d_hold"][1]["resolution_episodes"], "hold_s": hold,
                         "los_3d_hold": runs["3d_hold"][1]["loss_of_separation"]})
    return rows


def generated_encounters(n, rng, R0, h0):
    """n 3-D encounters: (own, intruder) initial states (ENU m, m/s), closest approach 20-50 s ahead."""
    out = []
    for _ in range(n):
        V = rng.uniform(20.0, 80.0)
        hd = rng.uniform(-np.pi, np.pi)
        wo = rng.choice([-5.0, 0.0, 5.0])
        own = (np.array([0.0, 0.0, 1000.0]), np.array([V * math.cos(hd), V * math.sin(hd), wo]))
        tc = rng.uniform(20.0, 50.0)
        miss = rng.uniform(0.0, 1.5 * R0)
        vi = rng.uniform(20.0, 120.0)
        hi = rng.uniform(-np.pi, np.pi)
        wi = rng.uniform(-10.0, 10.0)  # climbing or descending
        dz_c = rng.uniform(0.0, 3.0 * h0) * rng.choice([-1.0, 1.0])
        vel = np.array([vi * math.cos(hi), vi * math.sin(hi)])
        rel = vel - own[1][:2]
        u = rel / max(np.hypot(*rel), 1e-9)
        cpa_own = own[0][:2] + own[1][:2] * tc
        p_c = cpa_own + miss * np.array([-u[1], u[0]])  # the intruder at t_c, beside the ownship
        p0 = p_c - vel * tc
        z0 = own[0][2] + wo * tc + dz_c - wi * tc
        out.append((own, (np.array([p0[0], p0[1], z0]), np.array([vel[0], vel[1], wi]))))
    return out


def step_cases(enc, times):
    (p, v), (q, w) = enc
    return [((p + v * t, v), [(q + w * t, w)]) for t in times]


def compare(exe, sources, cases, R0, h0, T, tmp):
    conf = write_config(sources, R0, h0, T, tmp / f"cyl-{R0:g}-{h0:g}-{T:g}.conf")
    theirs = run_daidalus(exe, conf, cases)
    c_agree = c_total = b_ok = b_total = b_cases = b_exact = violated = 0
    for case, (alerts, bands) in zip(cases, theirs):
        flags, arcs = ours(case, R0, h0, T)
        c_total += len(flags)
        c_agree += sum(int(f == (a > 0)) for f, a in zip(flags, alerts))
        (p, _), intr = case
        if any(np.hypot(*(q[:2] - p[:2])) < R0 and abs(q[2] - p[2]) < h0 for q, _ in intr):
            # inside the cylinder now: without recovery bands DAIDALUS blocks every direction, the 2-D law's
            # rule blocks the closing ones (the way out); not both defined
            violated += 1
            continue
        cb = compare_bands(arcs, bands)
        if cb is not None:
            b_ok += cb[0]
            b_total += cb[1]
            b_cases += 1
            b_exact += int(cb[0] == cb[1])
    return {"steps": len(cases), "conflict_decisions": c_total, "conflict_agree": c_agree,
            "band_cases": b_cases, "band_cases_equal": b_exact, "band_cases_in_violation": violated, "band_headings": b_total, "band_headings_agree": b_ok,
            "conf": conf}


def fly_generated(encs, R0, h0, T, seed=0):
    """Fly the 3-D DGC through each generated encounter: (losses of separation, max altitude deviations)."""
    from uavdaa.scenario.model import scenario_from_dict
    from uavdaa.sim.engine import simulate

    lost, dev, vertical = 0, [], 0
    for (p, v), (q, w) in encs:
        V = float(np.hypot(v[0], v[1]))
        t_end = 100.0
        d = {"format": "uavdaa-scenario/1", "name": "gen",
             "parameters": {"R0": R0, "h0": h0, "lookahead_time": T, "dt": 0.5, "time_limit": t_end,
                            "recognition_range_intruder": 20000.0, "capture_radius": V * 0.5,
                            "sensor": {"sigma": 0.0, "filter": "none"}},
             "vehicles": [{"id": "own", "start": p[:2].tolist(), "goal": (p[:2] + v[:2] * t_end).tolist(), "speed": V,
                           "altitude_m": float(p[2]), "vertical_speed": {"climb": 10.0, "descent": 10.0}},
                          {"id": "intruder", "guidance": "scripted", "trajectory": {
                              "t": [0.0, t_end], "xy": [q[:2].tolist(), (q[:2] + w[:2] * t_end).tolist()],
                              "z": [float(q[2]), float(q[2] + w[2] * t_end)]}}]}
        # the ownship's own climb/descent of the generated state is its goal altitude's direction
        d["vehicles"][0]["goal_altitude_m"] = float(p[2] + v[2] * t_end)
        r = simulate(scenario_from_dict(d), seed=seed)
        m = r.metrics()
        lost += int(m["loss_of_separation"])
        dev.append(m["max_altitude_deviation_m"])
        vertical += int(any(getattr(rec, "dimension", None) == "vertical" for rec in r.records))
    return {"flights": len(encs), "loss_of_separation": lost, "max_altitude_deviation_m": float(np.max(dev)),
            "mean_altitude_deviation_m": float(np.mean(dev)), "flights_with_vertical_resolution": vertical}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--generated", type=int, default=200)
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--json", default=None)
    ap.add_argument("--fly", action="store_true")
    ap.add_argument("--encounters-only", action="store_true",
                    help="only the per-intruder table of the DAIDALUS and MIT LL files, as Markdown")
    a = ap.parse_args(argv)
    sources = find_sources()
    if sources is None:
        print("daidalus_compare: DAIDALUS sources not found (set UAVDAA_DAIDALUS_SRC)", file=sys.stderr)
        return 3
    exe = build(sources)
    tmp = cache_dir()
    if a.encounters_only:
        rows = encounter_table(exe, sources, tmp)
        print(markdown_table(rows))
        if a.json:
            Path(a.json).write_text(json.dumps(rows, indent=2) + "\n")
        return 0
    write_config(sources, 50.0, 30.0, 60.0, tmp / "cyl-bench.conf")  # `uavdaa bench`'s decision.daidalus
    out = {"daidalus": str(sources), "files": {}}
    R0f, h0f, Tf = 4000 * FT, 450 * FT, 180.0  # DO-365's cylinder on manned traffic
    for f in sorted((ROOT / "tests" / "data" / "daidalus").glob("*.daa")):
        r = compare(exe, sources, file_cases(f), R0f, h0f, Tf, tmp)
        r.pop("conf")
        out["files"][f.name] = r
    R0, h0, T = 2000 * FT, 450 * FT, 60.0
    rng = np.random.default_rng(a.seed)
    encs = generated_encounters(a.generated, rng, R0, h0)
    cases = [c for e in encs for c in step_cases(e, np.arange(0.0, 60.1, 5.0))]
    r = compare(exe, sources, cases, R0, h0, T, tmp)
    conf = r.pop("conf")
    r.update(encounters=a.generated, R0_m=R0, h0_m=h0, lookahead_s=T)
    out["generated"] = r
    out["daidalus_seconds_per_decision"] = daidalus_decision_time(exe, conf, cases[0])
    if a.fly:
        out["flown"] = fly_generated(encs, R0, h0, T, seed=a.seed)
        out["encounters_per_intruder"] = encounter_table(exe, sources, tmp)
    text = json.dumps(out, indent=2)
    print(text)
    if a.fly:
        print(markdown_table(out["encounters_per_intruder"]), file=sys.stderr)
    if a.json:
        Path(a.json).write_text(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
