"""Dense traffic: whole fleets flying one law on ``ring:N`` and ``utm:DENSITY`` (``uavdaa reproduce dense``).

Every guided vehicle flies the law (``--fleet``; a law that shares intent makes them cooperative)
on the compiled fleet stepper where it flies the law (DGC, DGC-coop: `uavdaa.sim.fleet`, its
sensing 'auto': dense draw for draw up to 64 vehicles, sparse beyond), else in the readable step
loop (ORCA, MVP, VO); either way the flight is stepped from Python, which tracks, besides the run's
metrics, every pair of vehicles:

* a **loss of separation** is a pair coming closer than R0 after being farther (counted once per
  entry), an **NMAC** the same at the NMAC radius; both per flight hour of the fleet (the time
  the vehicles spend in the air, summed);
* the **arrival rate** is the share of flights that reach their goal within the time limit, the
  **delay** of a flight its flight time less the straight flight's, (|goal - start| - capture
  radius) / speed, averaged over the arrived flights;
* the **compute per step** is, in the step loop, the time all the laws' decisions of a step take
  together, on the fleet stepper the time of its whole compiled step (sensing, intent network,
  decisions, motion and metrics), in ms averaged over the steps (one process, one core);
  ``engine`` says which.

The experiment's declaration (scenarios, laws, the cooperative variant under intent loss and
latency) is ``dense_traffic`` in ``uavdaa/data/paper-experiments.json``.
"""
from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

from uavdaa.errors import ValidationError

DENSE_LAWS = ("dgc", "dgc-coop", "orca", "mvp", "vo")
# the cooperative variant the issue asks for: 20% intent loss, 1 s latency
DEGRADED = ("dgc-coop", ("parameters.intent.loss=0.2", "parameters.intent.latency_s=1.0"), "dgc-coop 20% loss 1 s")


def dense_spec() -> dict:
    """The ``dense_traffic`` declaration of the experiments file."""
    from uavdaa.experiments.paper import paper_experiments

    return paper_experiments()["dense_traffic"]


def _pairs_within(pos, idx, radius):
    """Set of (i, j) global index pairs (i < j) of the vehicles ``idx`` closer than ``radius``."""
    from scipy.spatial import cKDTree

    if idx.size < 2:
        return set()
    pr = cKDTree(pos[idx]).query_pairs(radius, output_type="ndarray")
    g = idx[pr]
    return set(zip(g[:, 0].tolist(), g[:, 1].tolist()))


def fly_dense(spec: str, law: str, *, seed: int = 0, overrides=(), label: str | None = None,
              time_limit: float | None = None, law_params: dict | None = None, engine: str = "auto") -> dict:
    """Fly scenario ``spec`` with every guided vehicle on ``law``; the row of figures (see the module notes).

    ``overrides`` are ``--set`` strings applied after the fleet's; ``time_limit`` (s) caps the flight
    (a partial run: arrivals and delays then count the flights that arrived by then);
    ``law_params`` are keyword parameters of the law for every vehicle; ``engine`` 'auto' flies on
    the fleet stepper when it can fly the run, 'step' always in the step loop (the same flight).
    """
    from uavdaa.scenario.io import fleet_override_list
    from uavdaa.scenario.io import load_scenario
    from uavdaa.sim.engine import Simulation
    from uavdaa.sim.fleet import FleetStepper, fleet_unsupported

    ov = fleet_override_list(spec, law) + list(overrides)
    if time_limit is not None:
        ov.append(f"parameters.time_limit={float(time_limit)}")
    sc = load_scenario(spec, overrides=ov)
    p = sc.parameters
    flo = {law: dict(law_params)} if law_params else None
    fleet = engine != "step" and fleet_unsupported(sc, fleet_law_overrides=flo) is None
    if fleet:
        sim = FleetStepper(sc, seed=seed, fleet_law_overrides=flo)
    else:
        sim = Simulation(sc, seed=seed, record_decisions=False, fleet_law_overrides=flo)
    los, nmac = set(), set()
    n_los = n_nmac = 0
    air_time = 0.0
    wall = 0.0
    cpu = 0.0
    while not sim.done:
        t0 = time.perf_counter()
        c0 = time.process_time()
        sim.step()
        cpu += time.process_time() - c0
        wall += time.perf_counter() - t0
        idx = np.flatnonzero(sim.active)
        air_time += idx.size * p.dt
        now = _pairs_within(sim.pos, idx, p.R0)
        n_los += len(now - los)
        los = now
        near = {q for q in now if math.dist(sim.pos[q[0]], sim.pos[q[1]]) < p.nmac_radius}
        n_nmac += len(near - nmac)
        nmac = near
    m = sim.metrics()
    vs = sc.vehicles
    straight = np.array([(math.dist(v.start, v.goal) - p.capture_radius) / v.speed for v in vs])
    dep = np.array([v.departure for v in vs])
    arrived = np.isfinite(sim.arrived_at)
    delay = sim.arrived_at[arrived] - dep[arrived] - straight[arrived]
    hours = air_time / 3600.0
    steps = max(1, sim.k)
    row = {
        "scenario": sc.name, "law": label or law, "seed": int(seed), "vehicles": len(vs), "steps": int(sim.k),
        "flight_hours": hours,
        "fleet_min_separation_vehicles_m": m["fleet_min_separation_vehicles_m"],
        "fleet_min_separation_obstacles_m": m["fleet_min_separation_obstacles_m"],
        "R0_m": p.R0,
        "losses_of_separation": n_los, "los_per_flight_hour": n_los / hours if hours > 0 else None,
        "nmacs": n_nmac, "nmac_per_flight_hour": n_nmac / hours if hours > 0 else None,
        "arrival_rate": float(arrived.mean()), "all_arrived": bool(arrived.all()),
        "mean_delay_s": float(delay.mean()) if delay.size else None,
        "engine": "fleet" if fleet else "step",
        "compute_per_step_ms": 1e3 * (sim.wall_time if fleet else float(sim.compute.sum())) / steps,
        "wall_per_step_ms": 1e3 * wall / steps,
        "cpu_per_step_ms": 1e3 * cpu / steps,  # the process's CPU time per step (a shared machine's load aside)
        "time_limit_s": p.time_limit,
        "intent": {"rate_hz": p.intent.rate_hz, "latency_s": p.intent.latency_s, "loss": p.intent.loss,
                   "aim_error_m": p.intent.aim_error_m},
    }
    if sim.intent is not None:
        row["intent_broadcasts"] = sim.intent.broadcasts
        row["intent_receptions_lost"] = sim.intent.lost
    return row


def dense_runs(rings=(), densities=(), *, laws=DENSE_LAWS, degraded=True, utm_options="", ring_time_limit=None):
    """The (spec, law, overrides, label, time limit) of the benchmark, in order."""
    out = []
    specs = [(f"ring:{int(n)}", ring_time_limit) for n in rings]
    specs += [(f"utm:{d:g}" + (f",{utm_options}" if utm_options else ""), None) for d in densities]
    for spec, tl in specs:
        for law in laws:
            out.append((spec, law, (), law, tl))
        if degraded and "dgc-coop" in laws:
            out.append((spec, DEGRADED[0], DEGRADED[1], DEGRADED[2], tl))
    return out


def run_key(spec: str, label: str, seed: int, time_limit) -> str:
    """The identity of one run of the benchmark (a row of ``dense.json``, its ``key``)."""
    return f"{spec}|{label}|seed={int(seed)}|limit={time_limit}"


def _row_order(row) -> tuple:
    """Rows in table order: ring before utm, by size, then the laws in `DENSE_LAWS` order, degraded last."""
    spec, label = row["key"].split("|")[:2]
    kind, _, rest = spec.partition(":")
    size = float(rest.split(",")[0])
    law = DENSE_LAWS.index(label) if label in DENSE_LAWS else len(DENSE_LAWS) + (label != DEGRADED[2])
    return (kind != "ring", size, spec, law, label, row["key"])


def _read_rows(out: Path) -> dict:
    """The rows of ``out/dense.json`` by key ({} without the file; rows without a key are dropped)."""
    f = out / "dense.json"
    if not f.exists():
        return {}
    try:
        rows = json.loads(f.read_text()).get("rows", [])
    except (OSError, ValueError) as e:
        raise ValidationError(f"{f}: cannot resume from it ({e})") from None
    return {r["key"]: r for r in rows if isinstance(r, dict) and "key" in r}


def _write_summary(out: Path, rows, resume: bool, head: dict) -> dict:
    """Write ``dense.json`` / ``dense.md``: ``rows``, merged with the file's (under a lock) when resuming."""
    from uavdaa.files import atomic_write_text

    lock = open(out / ".dense.lock", "a")
    try:
        try:
            import fcntl

            fcntl.flock(lock, fcntl.LOCK_EX)  # another invocation resuming into the same folder
        except ImportError:  # pragma: no cover - not POSIX: no concurrent invocations then
            pass
        merged = _read_rows(out) if resume else {}
        merged.update({r["key"]: r for r in rows})
        summary = dict(head, rows=sorted(merged.values(), key=_row_order))
        atomic_write_text(out / "dense.json", json.dumps(summary, indent=2) + "\n")
        atomic_write_text(out / "dense.md", dense_markdown(summary))
    finally:
        lock.close()
    return summary


def dense_benchmark(out, *, rings=None, densities=None, laws=None, seed: int = 0, quick: bool = False,
                   utm_options: str | None = None, ring_time_limit=None, log=None, degraded: bool = True,
                   engine: str = "auto", resume: bool = False) -> dict:
    """Fly the dense-traffic benchmark and write ``dense.json`` and ``dense.md`` in ``out``.

    Defaults from the experiments file (``dense_traffic``); ``quick`` takes its ``quick`` lists
    (small fleets, for CI); ``degraded`` False leaves out the dgc-coop runs under degraded intent;
    ``engine`` as `fly_dense`. The files are rewritten after every run, so a stopped benchmark keeps
    the rows it flew. ``resume``: the runs already in ``out/dense.json`` (same scenario, law, seed
    and time limit: the row's ``key``) are not flown again, and the table holds every row of the
    folder, those of other invocations resuming into it included (each write merges under a lock).
    Returns the summary written to ``dense.json``.
    """
    from uavdaa.guidance.registry import UnknownLawError, make_law
    from uavdaa.scenario.model import Parameters

    spec = dense_spec()
    sel = spec["quick"] if quick else spec
    rings = sel["ring_vehicles"] if rings is None else rings
    densities = sel["utm_density_per_km2"] if densities is None else densities
    utm_options = sel.get("utm_options", "") if utm_options is None else utm_options
    laws = tuple(laws or spec["laws"])
    notes = []
    ok = []
    for law in laws:
        try:
            make_law(law, Parameters())  # builds it: a law whose package is missing says so here
            ok.append(law)
        except (UnknownLawError, ImportError) as e:
            notes.append(f"{law} left out: {e}")
    log = log or (lambda msg: None)
    load0 = _load()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = _read_rows(out) if resume else {}
    rows = []
    t0 = time.perf_counter()
    head = {"command": {"rings": list(rings), "densities": list(densities), "laws": list(ok), "seed": seed,
                        "quick": quick, "utm_options": utm_options, "ring_time_limit": ring_time_limit,
                        "degraded": degraded, "engine": engine, "resume": resume}, "notes": notes}

    def write():  # after every run: an interrupted benchmark keeps the rows flown
        machine = {"cpu": _cpu_name(), "load_before": load0, "load_after": _load()}
        return _write_summary(out, rows, resume, dict(head, wall_time_s=time.perf_counter() - t0, machine=machine))

    summary = None
    kept = 0
    for spec_, law, ov, label, tl in dense_runs(rings, densities, laws=tuple(ok), utm_options=utm_options,
                                                  ring_time_limit=ring_time_limit, degraded=degraded):
        key = run_key(spec_, label, seed, tl)
        if key in done:
            log(f"dense: {spec_} {label}: kept from {out / 'dense.json'}")
            kept += 1
            head["command"]["kept"] = kept
            continue
        t1 = time.perf_counter()
        row = fly_dense(spec_, law, seed=seed, overrides=ov, label=label, time_limit=tl, engine=engine)
        row["key"] = key
        row["wall_time_s"] = time.perf_counter() - t1
        rows.append(row)
        log(f"dense: {row['scenario']} {label}: min {row['fleet_min_separation_vehicles_m']:.1f} m, LoS "
            f"{row['losses_of_separation']}, arrived {row['arrival_rate']:.3f}, delay {row['mean_delay_s']}, "
            f"{row['compute_per_step_ms']:.2f} ms per step, {row['wall_time_s']:.0f} s")
        summary = write()
    if summary is None:  # nothing flown: the table as it stands
        summary = write()
    return summary


def _load():
    """The 1, 5 and 15 min load averages (a shared machine's compute figures depend on them), or None."""
    import os

    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def _cpu_name():
    import platform

    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _f(x, nd=1):
    return "-" if x is None else f"{x:.{nd}f}"


def dense_markdown(summary: dict) -> str:
    """The benchmark's table (one row per scenario and law)."""
    lines = ["# Dense traffic", "",
             "| scenario | law | vehicles | min sep (m) | LoS | LoS / fl. h | NMAC | arrived | mean delay (s) | "
             "compute / step (ms) | CPU / step (ms) | engine |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in summary["rows"]:
        lines.append(f"| {r['scenario']} | {r['law']} | {r['vehicles']} | {_f(r['fleet_min_separation_vehicles_m'])} | "
                     f"{r['losses_of_separation']} | {_f(r['los_per_flight_hour'], 2)} | {r['nmacs']} | "
                     f"{r['arrival_rate']:.3f} | {_f(r['mean_delay_s'])} | {_f(r['compute_per_step_ms'], 2)} | "
                     f"{_f(r.get('cpu_per_step_ms'), 2)} | {r.get('engine', 'step')} |")
    c = summary["command"]
    lines += ["", f"Seed {c['seed']}; utm options '{c['utm_options']}'; ring time limit "
                  f"{c['ring_time_limit'] or 'as the scenario'}; wall time {summary['wall_time_s']:.0f} s."]
    m = summary.get("machine")
    if m:
        lines.append(f"CPU {m['cpu']}; load average {m['load_before']} before, {m['load_after']} after.")
    lines += [f"Note: {n}" for n in summary["notes"]]
    if c.get("kept"):
        lines.append(f"Resumed: {c['kept']} rows already in the folder were kept, not flown again (wall time: this "
                     "invocation's); the table holds every row of the folder.")
    return "\n".join(lines) + "\n"


def check_lists(rings, densities):
    """Reject a bad --ring / --density list with one line."""
    for n in rings:
        if int(n) < 2:
            raise ValidationError(f"--ring: fleets need at least 2 vehicles, got {n}")
    for d in densities:
        if not d > 0:
            raise ValidationError(f"--density: must be positive, got {d}")
