"""Benchmarks: Pc evaluations, DGC decisions, fleet steps, the 100-scenario campaign, memory, BlueSky.

``uavdaa bench`` (and ``python benchmarks/run_all.py``) runs every group of benchmarks in a
subprocess of its own (``python -m uavdaa.bench --group NAME``), so that each group's peak memory
(``resource.getrusage`` maxrss, after imports and compilation, and its growth during the timed
work) is its own, then prints one table and optionally writes JSON. A timing's value is the best of
several repetitions (the machine may be shared); its spread over the repetitions (min / median /
max, in the value's unit) is in ``details.spread`` and in the table.

Groups: ``pc``, ``decision``, ``intruders``, ``fleet-10``, ``fleet-100``, ``fleet-1000``,
``fleet-10000``, ``fleet-congested`` (the congested middle of ring(1000), dgc-coop and DGC; not in
``--quick``), ``campaign``, ``campaign-engine``, ``bluesky``, ``jsbsim``. See benchmarks/README.md and
docs/performance.md.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import platform
import subprocess
import sys
import time

import numpy as np

from uavdaa.errors import ValidationError

TAG = "UAVDAA-BENCH "
GROUPS = ("pc", "decision", "intruders", "fleet-10", "fleet-100", "fleet-1000", "fleet-10000", "fleet-congested",
          "campaign", "campaign-engine", "bluesky", "jsbsim")
QUICK_SKIP = ("fleet-10000", "fleet-congested")
MiB = 1024.0 * 1024.0


# ----------------------------------------------------------------------------- helpers
def machine_info() -> dict:
    """The machine and software the numbers were measured on."""
    import numba
    import scipy

    cpu = None
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = None
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemTotal"):
                    mem = round(int(line.split()[1]) / 1024 / 1024, 1)
                    break
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = os.cpu_count()
    try:
        load = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        load = None
    return {
        "nproc": usable, "cpu_count": os.cpu_count(), "cpu_model": cpu or platform.processor() or "unknown",
        "memory_gib": mem, "platform": platform.platform(), "python": platform.python_version(),
        "numpy": np.__version__, "scipy": scipy.__version__, "numba": numba.__version__,
        "bluesky_simulator": bluesky_version(), "load_average": load,
        "date": time.strftime("%Y-%m-%d %H:%M:%S %z"),
    }


def bluesky_version():
    """Version of the installed bluesky-simulator, or None."""
    try:
        from importlib.metadata import PackageNotFoundError, version

        return version("bluesky-simulator")
    except (ImportError, PackageNotFoundError):
        return None


def _maxrss_mib(who=None):
    import resource

    r = resource.getrusage(resource.RUSAGE_SELF if who is None else who)
    return r.ru_maxrss / 1024.0  # KiB on Linux


def _times(fn, number, repeat) -> np.ndarray:
    """Time per call (s) of each of ``repeat`` loops of ``number`` calls."""
    out = np.empty(int(repeat))
    for i in range(int(repeat)):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        out[i] = (time.perf_counter() - t0) / number
    return out


def _interleaved(fns, rounds, number) -> list:
    """Time per call (s) of each function in each of ``rounds`` rounds of ``number`` calls, the
    functions taking turns within a round (so that each sees the same load)."""
    out = np.empty((len(fns), int(rounds)))
    for r in range(int(rounds)):
        for i, fn in enumerate(fns):
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            out[i, r] = (time.perf_counter() - t0) / number
    return list(out)


def spread(values) -> dict:
    """``{"min", "median", "max", "repeats"}`` of a benchmark's values over its repetitions.

    Examples
    --------
    >>> spread([3.0, 1.0, 2.0])
    {'min': 1.0, 'median': 2.0, 'max': 3.0, 'repeats': 3}
    """
    v = np.asarray(values, dtype=float).ravel()
    return {"min": float(v.min()), "median": float(np.median(v)), "max": float(v.max()), "repeats": int(v.size)}


def _result(name, value, unit, *, target=None, ok=None, spread_of=None, **details):
    """One benchmark's row; ``spread_of``: its value in each repetition (same unit), summarised."""
    if spread_of is not None:
        details["spread"] = spread(spread_of)
    return {"name": name, "value": value, "unit": unit, "target": target, "ok": ok, "details": details}


def _na(name, why):
    return {"name": name, "value": None, "unit": None, "target": None, "ok": None, "status": "not available",
            "details": {"why": why}}


def _table2_campaign(n: int, sigma=None):
    """The paper's Table 2 campaign with ``n`` intruders, DGC only; at ``sigma``, Fig. 7's at that sigma."""
    from uavdaa.experiments.paper import fig7_campaign, table2_campaign

    if sigma is None:
        return table2_campaign(n, methods=("dgc",))
    return fig7_campaign(n, sigmas=[float(sigma)])


def paper_ring_scenarios(n: int = 100, *, sigma=None):
    """The scenarios of the paper's Monte-Carlo campaign (Table 2), as `Scenario` objects.

    They are the runs of `uavdaa.experiments.paper.table2_campaign` (what ``uavdaa reproduce table2``
    flies): run k has the intruder starting at angle 2 pi k / n on the 693 m ring and flying to the
    opposite point, seeing the obstacles only; the ownship is the paper's. With ``sigma`` (m), the
    same encounters at that sensor sigma (the runs of Fig. 7's campaign, `fig7_campaign`).
    Run 37 of 100 is the built-in 'paper' scenario and run 5 'paper-k5' (to the millimetre).
    """
    from uavdaa.scenario.model import scenario_from_dict

    return [scenario_from_dict(r.scenario) for r in _table2_campaign(n, sigma).runs]


def paper_ring_seeds(n: int = 100) -> list:
    """The seeds of the Table 2 campaign's runs (``SeedSequence(0).spawn(n)``, as ``uavdaa reproduce`` uses)."""
    return _table2_campaign(n).seeds()


def ring_scenario(n: int, **kw):
    """``ring(n)`` (`uavdaa.scenario.builtin.ring`) as a validated `Scenario`."""
    from uavdaa.scenario import ring, scenario_from_dict

    return scenario_from_dict(ring(n, **kw))


def _reference_world(n_intruders=1, seed=0, scattered=False):
    """Ownship, perception and law of the decision benchmarks (the paper's polygons and intruders).

    One intruder by default: the paper's, 150 m ahead and closing (recognised; the law resolves).
    ``scattered``: ``n_intruders`` uniform in a 400 m disc round the ownship (60 m clear of it),
    random headings at 14 m/s.
    """
    from uavdaa.guidance import DGC, OwnState, Perception, PolygonSet
    from uavdaa.scenario import load_scenario

    sc = load_scenario("paper")
    p = sc.parameters
    polys = PolygonSet([o.vertices for o in sc.obstacles], [o.name for o in sc.obstacles],
                       recognition_factor=p.recognition_range_obstacle_factor)
    law = DGC.from_parameters(p)
    own = OwnState(position=np.array([-420.0, 20.0]), heading=0.1, speed=14.0, goal=np.array([693.0, 0.0]))
    if not scattered:
        pos = np.array([[-280.0, -40.0]])
        vel = np.array([[-13.3, 4.3]])
    else:
        rng = np.random.default_rng(seed)
        r = np.sqrt(rng.uniform(60.0**2, 400.0**2, n_intruders))
        b = rng.uniform(-math.pi, math.pi, n_intruders)
        h = rng.uniform(-math.pi, math.pi, n_intruders)
        pos = own.position + np.stack([r * np.cos(b), r * np.sin(b)], axis=1)
        vel = 14.0 * np.stack([np.cos(h), np.sin(h)], axis=1)
    world = Perception(polygons=polys, intruder_positions=np.ascontiguousarray(pos),
                       intruder_velocities=np.ascontiguousarray(vel), intruder_sigma=np.full(len(pos), p.sensor.sigma),
                       intruder_ids=tuple(f"intruder{i}" for i in range(len(pos))))
    return own, world, law


# ----------------------------------------------------------------------------- compiled loops
_LOOPS = {}


def _kernel_state(own):
    """The DGC kernel's own-state vector (x, y, heading, speed, goal x, goal y), as `DGC.command` builds it."""
    return np.array((own.position[0], own.position[1], own.heading, own.speed, own.goal[0], own.goal[1]), dtype=float)


def _loops():
    """numba loops timing compiled callees (built on first use, compiled by `_prepare`)."""
    if not _LOOPS:
        import numba

        from uavdaa.guidance.dgc import dgc_decide

        @numba.njit
        def decide_loop(n, st, px, py, po, prc, ip, iv, isg, cfg, cov):
            acc = 0.0
            for _ in range(n):
                acc += dgc_decide(st, px, py, po, prc, ip, iv, isg, cfg, 0, -1, cov)[0]
            return acc

        _LOOPS["decide"] = decide_loop
        try:
            from uavdaa.risk.probability import pc_isotropic_scalar as pc
        except ImportError:
            pc = None
        if pc is not None:
            @numba.njit
            def pc_loop(rho, s, R):
                acc = 0.0
                for i in range(rho.shape[0]):
                    acc += pc(rho[i], s, R)
                return acc

            _LOOPS["pc"] = pc_loop
    return _LOOPS


def _prepare(name):
    """Imports, compilation and first calls of a group, before its memory baseline."""
    from uavdaa.sim import fleet

    if name.startswith(("fleet-", "campaign")) or name == "bluesky":
        fleet.warm_up()
    if name in ("decision", "intruders"):
        own, world, law = _reference_world(1)
        law.command(own, world)
        poly = world.polygons
        _loops()["decide"](1, _kernel_state(own), poly.x, poly.y, poly.offsets, poly.recognition_range,
                           world.intruder_positions, world.intruder_velocities, world.intruder_sigma,
                           law.kernel_config()[0], np.empty((0, 2, 2)))
        xworld, xlaw = _exact_world(own, world)
        xlaw.command(own, xworld)
    if name == "pc":
        try:
            from uavdaa.risk import probability as pr
        except Exception:  # noqa: BLE001 - group_pc reports it
            return
        cov = np.array([[[2500.0, 600.0], [600.0, 900.0]]])
        for f, a in ((getattr(pr, "collision_probability_isotropic", None), (np.array([1.0, 80.0]), 50.0, 50.0, 50.0)),
                     (getattr(pr, "collision_probability", None), (np.array([[80.0, 30.0]]), cov, 50.0))):
            if f is not None:
                try:
                    f(*a)
                except Exception:  # noqa: BLE001, S110 - group_pc reports a failing function
                    pass
        if "pc" in _loops():
            _loops()["pc"](np.array([1.0, 80.0]), 50.0, 50.0)


# ----------------------------------------------------------------------------- groups
def group_pc(quick=False):
    """Collision-probability evaluations per second (uavdaa.risk)."""
    try:
        from uavdaa.risk import probability as pr
    except Exception as e:  # noqa: BLE001 - reported, not raised
        return [_na("pc", f"uavdaa.risk.probability: {type(e).__name__}: {e}")]
    rep = 3 if quick else 7
    out = []
    rng = np.random.default_rng(0)
    n_batch = 20_000 if quick else 100_000
    iso = getattr(pr, "collision_probability_isotropic", None)
    if iso is None:
        out += [_na("pc.isotropic.scalar", "collision_probability_isotropic missing"),
                _na("pc.isotropic.batched", "collision_probability_isotropic missing")]
    else:
        ts = _times(lambda: iso(120.0, 50.0, 50.0, 50.0), 500, rep)
        t = ts.min()
        out.append(_result("pc.isotropic.scalar", 1.0 / t, "evals/s", call_us=1e6 * t, spread_of=1.0 / ts,
                           how="collision_probability_isotropic(120, 50, 50, 50) from Python"))
        rho = rng.uniform(0.0, 400.0, n_batch)
        ts = _times(lambda: iso(rho, 50.0, 50.0, 50.0), 1, rep)
        t = ts.min()
        out.append(_result("pc.isotropic.batched", n_batch / t, "evals/s", batch=n_batch, spread_of=n_batch / ts,
                           how="rho uniform on [0, 400] m, sigma 50 m, R0 50 m"))
    gen = getattr(pr, "collision_probability", None)
    if gen is None:
        out += [_na("pc.general.scalar", "collision_probability missing"),
                _na("pc.general.batched", "collision_probability missing")]
    else:
        m1 = np.array([80.0, 30.0])
        c1 = np.array([[2500.0, 600.0], [600.0, 900.0]])
        ts = _times(lambda: gen(m1, c1, 50.0), 200, rep)
        t = ts.min()
        out.append(_result("pc.general.scalar", 1.0 / t, "evals/s", call_us=1e6 * t, spread_of=1.0 / ts,
                           how="collision_probability(mean (2,), cov (2, 2), 50) from Python"))
        nb = n_batch // 10
        mean = rng.uniform(-300.0, 300.0, (nb, 2))
        sx = rng.uniform(5.0, 80.0, nb)
        sy = rng.uniform(5.0, 80.0, nb)
        rho_c = rng.uniform(-0.8, 0.8, nb)
        cov = np.empty((nb, 2, 2))
        cov[:, 0, 0] = sx * sx
        cov[:, 1, 1] = sy * sy
        cov[:, 0, 1] = cov[:, 1, 0] = rho_c * sx * sy
        ts = _times(lambda: gen(mean, cov, 50.0), 1, rep)
        t = ts.min()
        out.append(_result("pc.general.batched", nb / t, "evals/s", batch=nb, spread_of=nb / ts,
                           how="means uniform in a 600 m square, anisotropic correlated covariances"))
    if "pc" not in _loops():
        out.append(_na("pc.isotropic.compiled", "pc_isotropic_scalar missing"))
    else:
        loop = _loops()["pc"]
        rho = rng.uniform(0.0, 400.0, n_batch)
        ts = _times(lambda: loop(rho, 50.0, 50.0), 1, rep)
        t = ts.min()
        out.append(_result("pc.isotropic.compiled", n_batch / t, "evals/s", batch=n_batch, spread_of=n_batch / ts,
                           how="pc_isotropic_scalar in a numba loop (what the DGC kernel calls)"))
    return out


def group_decision(quick=False):
    """One DGC decision through DGC.command, and the same decision inside compiled code."""
    own, world, law = _reference_world(1)
    c = law.command(own, world)
    rep = 5 if quick else 9
    ts = _times(lambda: law.command(own, world), 1000 if quick else 3000, rep)
    t = ts.min()
    out = [_result("decision.paper", 1e6 * t, "us", target="<= 20 us", ok=bool(1e6 * t <= 20.0), spread_of=1e6 * ts,
                   status=c.record.status, defining_object=c.record.defining_object,
                   how="DGC.command from Python: 1 intruder (recognised) and the 3 polygons of 'paper'")]
    poly = world.polygons
    args = (_kernel_state(own), poly.x, poly.y, poly.offsets, poly.recognition_range, world.intruder_positions,
            world.intruder_velocities, world.intruder_sigma, law.kernel_config()[0], np.empty((0, 2, 2)))

    loop = _loops()["decide"]
    n = 20_000
    ts = _times(lambda: loop(n, *args), 1, rep) / n
    t = ts.min()
    out.append(_result("decision.paper.compiled", 1e6 * t, "us", spread_of=1e6 * ts,
                       how="the same decision, dgc_decide called in a numba loop (the fleet stepper's cost)"))
    xworld, xlaw = _exact_world(own, world)
    c = xlaw.command(own, xworld)
    t = _times(lambda: xlaw.command(own, xworld), 1000 if quick else 3000, rep).min()
    out.append(_result("decision.paper.exact", 1e6 * t, "us", target="<= 20 us", ok=bool(1e6 * t <= 20.0),
                       status=c.record.status, defining_object=c.record.defining_object,
                       how="the same decision with probability='exact': the general Pc of an anisotropic "
                           "covariance (50 m along the intruder's track, 15 m across)"))
    out += _decision_3d(own, world, law, quick=quick)
    return out


def _decision_3d(own, world, law, *, quick=False):
    """The same decision in 3-D (h0 = 30 m; the intruder 10 m above and climbing at 1 m/s: in vertical
    conflict), its ratio to the 2-D one, and DAIDALUS's time per decision when its driver is built."""
    import dataclasses

    law3 = law.replace(h0=30.0, lookahead_time=60.0)
    own3 = dataclasses.replace(own, altitude=100.0, vertical_speed=0.0, goal_altitude=100.0, climb_rate=2.5,
                               descent_rate=2.5)
    world3 = dataclasses.replace(world, intruder_altitudes=np.array([110.0]), intruder_vertical_speeds=np.array([1.0]),
                                 intruder_sigma_z=np.array([5.0]))
    c = law3.command(own3, world3)
    # the 2-D and 3-D decisions timed in alternating rounds, so that the ratio compares them under the
    # same load of the machine (a shared machine's load moves between two separate timings)
    ts2, ts3 = _interleaved([lambda: law.command(own, world), lambda: law3.command(own3, world3)],
                            10 if quick else 40, 100 if quick else 200)
    t, t2 = ts3.min(), ts2.min()
    out = [_result("decision.paper.3d", 1e6 * t, "us", target="< 30 us", ok=bool(1e6 * t < 30.0), spread_of=1e6 * ts3,
                   status=c.record.status, dimension=c.record.dimension, ratio_to_2d=t / t2,
                   decision_2d_same_rounds_us=1e6 * t2,
                   how="DGC.command in 3-D (h0 30 m, look-ahead 60 s): the paper's decision with the intruder "
                       "10 m above climbing at 1 m/s (sigma_z 5 m), the 3 polygons; ratio_to_2d against the 2-D "
                       "decision (decision.paper) timed in alternating rounds with it")]
    exe, conf = _daidalus_driver()
    if exe is None:
        out.append(_na("decision.daidalus", "DAIDALUS not built here (python benchmarks/daidalus_compare.py builds it "
                                             "when its sources are present)"))
        return out
    import subprocess

    p, v = own.position, own.speed * np.array([math.cos(own.heading), math.sin(own.heading)])
    q, w = world.intruder_positions[0], world.intruder_velocities[0]
    f = lambda *xs: " ".join(repr(float(x)) for x in xs)  # noqa: E731
    text = f"time 20000\ncase 1\nown {f(p[0], p[1], 100.0, v[0], v[1], 0.0)}\nintr {f(q[0], q[1], 110.0, w[0], w[1], 1.0)}\n"
    res = subprocess.run([str(exe), str(conf)], input=text, capture_output=True, text=True, check=True).stdout
    td = float(res.split()[1])
    out.append(_result("decision.daidalus", 1e6 * td, "us", ratio_to_uavdaa_3d=td / t,
                       how=f"DAIDALUS v2 (C++, {exe.name}): set the states, alert level and horizontal direction bands "
                           f"at 0.1 deg of the same encounter, one intruder, no zones ({conf.name})"))
    return out


def _daidalus_driver():
    """(driver, configuration) built by benchmarks/daidalus_compare.py in the cache, or (None, None)."""
    import os
    from pathlib import Path

    cache = Path(os.environ.get("UAVDAA_CACHE", Path.home() / ".cache" / "uavdaa")) / "daidalus"
    exes = sorted(cache.glob("daa_cylinder-*"), key=lambda f: f.stat().st_mtime)
    conf = cache / "cyl-bench.conf"  # the cylinder 50 m x 30 m, look-ahead 60 s
    if not exes or not conf.is_file():
        return None, None
    return exes[-1], conf


def _exact_world(own, world):
    """The decision benchmark's world with an anisotropic covariance, and the law in exact mode."""
    from uavdaa.guidance import DGC

    v = world.intruder_velocities
    h = np.arctan2(v[:, 1], v[:, 0])
    rot = np.stack([np.stack([np.cos(h), -np.sin(h)], -1), np.stack([np.sin(h), np.cos(h)], -1)], -2)
    cov = rot @ np.diag([50.0**2, 15.0**2]) @ rot.transpose(0, 2, 1)
    from uavdaa.scenario import load_scenario

    law = DGC.from_parameters(load_scenario("paper").parameters, probability="exact")
    return dataclasses.replace(world, intruder_cov=cov), law


def group_intruders(quick=False):
    """A decision against 1, 10, 100 and 1000 intruders (plus the paper's polygons)."""
    out = []
    rep = 3 if quick else 7
    for n in (1, 10, 100, 1000):
        own, world, law = _reference_world(n, seed=n, scattered=n > 1)
        c = law.command(own, world)
        number = max(20, int(20_000 / (n + 10)) // (4 if quick else 1))
        ts = _times(lambda law=law, own=own, world=world: law.command(own, world), number, rep)
        t = ts.min()
        rec = int(np.count_nonzero(c.record.recognised[:n]))
        out.append(_result(f"decision.intruders.{n}", 1e6 * t, "us", recognised=rec, status=c.record.status,
                           spread_of=1e6 * ts,
                           how="DGC.command; 1: the reference intruder of decision.paper; more: uniform in a 400 m "
                               "disc round the ownship (60 m clear), random headings at 14 m/s, sigma 50 m; "
                               "the 3 polygons of 'paper'"))
    return out


def group_fleet(n, quick=False):
    """One fleet step (every UAV deciding) on ring(n), sparse sensing."""
    from uavdaa.sim.fleet import FleetStepper, warm_up

    warm_up()
    st = FleetStepper(ring_scenario(n), seed=0, sensing="sparse")
    for _ in range(2):
        st.step()
    m = (5 if n >= 10_000 else 8) if quick else (12 if n >= 10_000 else 30)
    times = []
    stats = []
    for _ in range(m):
        t0 = time.perf_counter()
        st.step()
        times.append(time.perf_counter() - t0)
        stats.append(st.last_step_stats)
    best = min(times)
    cand = float(np.mean([s["candidates"] for s in stats])) / n
    rec = float(np.mean([s["recognised"] for s in stats])) / n
    target, ok = None, None
    if n == 1000:
        target, ok = "<= 100 ms", bool(1e3 * best <= 100.0)
    elif n == 10_000:
        target, ok = "<= 1500 ms, < 2 GiB", bool(1e3 * best <= 1500.0)
    return [_result(f"fleet.step.{n}", 1e3 * best, "ms", target=target, ok=ok, spread_of=1e3 * np.array(times),
                    median_ms=1e3 * float(np.median(times)), steps_timed=m, candidates_per_uav=cand,
                    recognised_per_uav=rec, decisions_per_step=stats[-1]["decisions"], sensing=st.sensing,
                    ring_radius_m=float(np.hypot(*st.scenario.vehicles[0].start)),
                    how="FleetStepper(ring(N), sensing='sparse').step() from the start of the flight, one core "
                        "(best of the steps timed)")]


CONGESTED_N = 1000
CONGESTED_STEP = 24_000  # t = 2400 s: the most candidate intruders per UAV of ring(1000)'s dgc-coop flight
CONGESTED_WINDOW = 100


def congested_stepper(law, n=CONGESTED_N, step=CONGESTED_STEP):
    """ring(n) with every UAV on ``law`` (as ``uavdaa reproduce dense`` flies it: a law that shares intent
    makes the fleet cooperative) on the fleet stepper, sparse sensing, flown to ``step`` in one call."""
    from uavdaa.scenario.io import fleet_override_list, load_scenario
    from uavdaa.sim.fleet import FleetStepper

    spec = f"ring:{int(n)}"
    st = FleetStepper(load_scenario(spec, overrides=fleet_override_list(spec, law)), seed=0, sensing="sparse")
    return st.advance(step)


def time_window(st, steps, repeats):
    """CPU time (``time.process_time``, s) per step of the ``steps`` steps after the state of ``st``,
    flown ``repeats`` times from copies of it (the same window each time); ``st`` is left as it was.
    Returns (per-step CPU of each repetition, mean step stats of the window)."""
    import copy

    per = []
    stats = None
    for _ in range(repeats):
        s = copy.deepcopy(st)
        cand = rec = res = 0
        cpu = 0.0
        for _ in range(steps):
            c0 = time.process_time()
            s.step()
            cpu += time.process_time() - c0
            q = s.last_step_stats
            cand += q["candidates"]
            rec += q["recognised"]
            res += int(np.count_nonzero(s.prev_side))
        per.append(cpu / steps)
        act = int(s.active.sum())
        stats = {"active": act, "candidates_per_uav": cand / steps / max(1, act),
                 "recognised_per_uav": rec / steps / max(1, act), "resolving_per_step": res / steps}
    return per, stats


def group_fleet_congested(quick=False, n=CONGESTED_N, step=CONGESTED_STEP, window=CONGESTED_WINDOW):
    """The congested middle of ring(n): dgc-coop and DGC each flown to ``step``, then a window timed by CPU."""
    from uavdaa.sim.fleet import warm_up

    warm_up()
    reps = 2 if quick else 5
    out = []
    best = {}
    for law in ("dgc-coop", "dgc"):
        c0 = time.process_time()
        st = congested_stepper(law, n, step)
        fly = time.process_time() - c0
        per, stats = time_window(st, window, reps)
        best[law] = min(per)
        out.append(_result(f"fleet.congested.{n}.{law}", 1e3 * best[law], "ms", spread_of=1e3 * np.array(per),
                           steps_timed=window, from_step=step, flown_to_step_cpu_s=fly, **stats,
                           how=f"FleetStepper(ring({n}) with every UAV on {law}, sensing='sparse').advance({step}), "
                               f"then the next {window} steps by CPU time (time.process_time), best of {reps} "
                               "repetitions of the same window from copies of the state"))
    target = "<= 10 ms" if n == 1000 else None
    out[0]["target"] = target
    out[0]["ok"] = bool(1e3 * best["dgc-coop"] <= 10.0) if target else None
    out.append(_result(f"fleet.congested.{n}.ratio", best["dgc-coop"] / best["dgc"], "x DGC",
                       how="dgc-coop's step over DGC's, same window of the same ring, same process"))
    return out


def _campaign_summary(ms):
    sep = np.array([m["min_separation_m"] if m["min_separation_m"] is not None else np.nan for m in ms])
    ft = np.array([m["flight_time_s"] for m in ms])
    return {"min_separation_m": [float(np.nanmin(sep)), float(np.nanmedian(sep)), float(np.nanmax(sep))],
            "flight_time_s": [float(ft.min()), float(np.median(ft)), float(ft.max())],
            "arrived": int(sum(m["arrived"] for m in ms)),
            "loss_of_separation": int(sum(m["loss_of_separation"] for m in ms)),
            "initial_separation_lost": int(sum(m["initial_separation_lost"] for m in ms)),
            "steps": int(sum(m["steps"] for m in ms)), "note": "[min, median, max] over the runs"}


def group_campaign(quick=False, processes=2):
    """The paper's 100-scenario DGC campaign (Table 2's DGC runs) through simulate_batch on two processes."""
    from uavdaa.sim.fleet import simulate_batch, warm_up

    warm_up()
    scs = paper_ring_scenarios(100)
    seeds = paper_ring_seeds(100)
    walls = []
    ms = None
    for _ in range(1 if quick else 3):
        t0 = time.perf_counter()
        ms = simulate_batch(scs, seeds=seeds, processes=processes)
        walls.append(time.perf_counter() - t0)
    best = min(walls)
    return [_result("campaign.dgc100", best, "s", target="<= 2 s", ok=bool(best <= 2.0), processes=processes,
                    spread_of=walls,
                    runs=100, summary=_campaign_summary(ms),
                    how="simulate_batch(paper_ring_scenarios(100), seeds=paper_ring_seeds(100), processes=2): "
                        "Table 2's DGC runs, one compiled run per scenario, dense sensing, the engine's noise draws")]


def group_campaign_engine(quick=False):
    """engine.simulate on a few of the campaign's runs: time per run, and agreement with simulate_batch."""
    from uavdaa.sim import simulate
    from uavdaa.sim.fleet import simulate_batch, warm_up

    warm_up()
    k = [5] if quick else [0, 5, 37]
    scs = paper_ring_scenarios(100)
    seeds = paper_ring_seeds(100)
    ts = []
    agree = True
    worst = 0.0
    for i in k:
        t0 = time.perf_counter()
        m = simulate(scs[i], seed=seeds[i]).metrics()
        ts.append(time.perf_counter() - t0)
        f = simulate_batch([scs[i]], seeds=seeds[i])[0]
        for key in ("min_separation_m", "flight_time_s", "arrived", "fleet_min_separation_m", "side_switches",
                    "time_separation_lost_s", "steps"):
            if m[key] != f[key]:
                agree = False
        worst = max(worst, abs(m["path_length_m"] - f["path_length_m"]))
    per = float(np.median(ts))
    return [_result("campaign.engine.per_run", per, "s", runs_timed=len(k), extrapolated_100_runs_s=100 * per,
                    spread_of=ts,
                    agrees_with_simulate_batch=agree, path_length_max_abs_diff_m=worst,
                    how="uavdaa.sim.simulate (the readable reference loop), one core")]


def jsbsim_encounter(dynamics=None) -> dict:
    """A head-on encounter at 42 m/s (R0 150 m), the ownship a unicycle or flown by ``dynamics``."""
    own = {"id": "own", "start": [-3000.0, 0.0], "goal": [3000.0, 0.0], "speed": 42.0}
    if dynamics is not None:
        own["dynamics"] = dynamics
    return {"format": "uavdaa-scenario/1", "name": "jsbsim-head-on",
            "parameters": {"R0": 150.0, "recognition_range_intruder": 750.0, "capture_radius": 15.0,
                           "time_limit": 200.0, "sensor": {"sigma": 10.0}},
            "vehicles": [own, {"id": "in", "start": [3000.0, 30.0], "goal": [-3000.0, 30.0], "speed": 42.0,
                               "guidance": "straight", "sees": "none"}]}


def group_jsbsim(quick=False):
    """One step of the readable loop with a JSBSim c172x ownship (12 frames at 120 Hz) beside the unicycle's."""
    try:
        import jsbsim  # noqa: F401
    except ImportError:
        return [_na("jsbsim.step.c172x", "JSBSim is not installed (pip install 'uavdaa[jsbsim]')")]
    from uavdaa.sim.engine import Simulation

    steps = 100 if quick else 400
    out = {}
    for key, dyn in (("unicycle", None), ("c172x", {"model": "jsbsim", "aircraft": "c172x"})):
        sims = [Simulation(jsbsim_encounter(dyn), record_decisions=False) for _ in range(3)]
        times = []
        for sim in sims:
            t0 = time.perf_counter()
            for _ in range(steps):
                sim.step()
            times.append((time.perf_counter() - t0) / steps)
        out[key] = np.array(times)
    ratio = float(out["c172x"].min() / out["unicycle"].min())
    return [_result("jsbsim.step.unicycle", 1e6 * float(out["unicycle"].min()), "us", spread_of=1e6 * out["unicycle"],
                    how="Simulation(head-on encounter, 2 vehicles).step(), the ownship a unicycle (DGC deciding)"),
            _result("jsbsim.step.c172x", 1e6 * float(out["c172x"].min()), "us", spread_of=1e6 * out["c172x"],
                    ratio_to_unicycle=ratio, frames_per_step=12,
                    how="the same step with the ownship flown by JSBSim's c172x (12 frames at 120 Hz per 0.1 s "
                        "step, the inner loop in Python)"),
            _result("jsbsim.step.ratio", ratio, "x unicycle", how="c172x step / unicycle step (best of 3 runs)")]


# ----------------------------------------------------------------------------- BlueSky peer
def bluesky_ring(n, *, dtlook=20.0, time_limit=None, workdir=None):
    """Fly ring(n) (without obstacles) in BlueSky: state-based detection, MVP resolution.

    Runs in the calling process (call it in a subprocess: BlueSky keeps global state). Rotorcraft
    'M600' at the ring's speed (TAS converted to CAS), protected zone R0 (ZONER in NM), MVP with its
    1.05 margin, lookahead ``dtlook`` s, sim step 0.1 s. A UAV arrives when within the capture radius
    of its goal, or past it within 150 m (BlueSky flies on past a last waypoint), and is deleted.
    """
    import tempfile

    import bluesky as bs

    sc = ring_scenario(n, with_obstacles=False)
    p = sc.parameters
    wd = workdir or tempfile.mkdtemp(prefix="uavdaa-bluesky-")
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()):
        bs.init(mode="sim", detached=True, workdir=wd)
    from bluesky.tools import aero

    lat0, lon0 = 38.37, 21.43
    m_lat = 111319.49
    m_lon = m_lat * math.cos(math.radians(lat0))
    alt_ft = 400.0
    V = float(sc.vehicles[0].speed)
    cas_kts = float(aero.vtas2cas(V, alt_ft * aero.ft)) / aero.kts
    cmds = [f"DT {p.dt}", "CDMETHOD CSTATEBASED", "RESO MVP", f"ZONER {p.R0 / aero.nm:.6f}", "ZONEDH 100",
            f"DTLOOK {dtlook}"]
    goals = np.array([v.goal for v in sc.vehicles])
    for k, v in enumerate(sc.vehicles):
        la, lo = lat0 + v.start[1] / m_lat, lon0 + v.start[0] / m_lon
        gla, glo = lat0 + v.goal[1] / m_lat, lon0 + v.goal[0] / m_lon
        hdg = (90.0 - math.degrees(math.atan2(*(v.goal - v.start)[::-1]))) % 360.0
        cmds += [f"CRE U{k} M600 {la:.9f} {lo:.9f} {hdg:.5f} {alt_ft:.0f} {cas_kts:.5f}",
                 f"ADDWPT U{k} {gla:.9f} {glo:.9f}", f"LNAV U{k} ON"]
    with contextlib.redirect_stdout(io.StringIO()):
        for c in cmds:
            bs.stack.stack(c)
        bs.stack.simstack.process()
    types = set(bs.traf.type)
    limit = time_limit if time_limit is not None else p.time_limit
    steps = 0
    step_time = 0.0
    fleet_min = math.inf
    arrived = {}
    prev_d = {}
    cap = p.capture_radius
    while bs.traf.ntraf and bs.sim.simt < limit - 1e-9:
        t0 = time.perf_counter()
        bs.sim.step()
        step_time += time.perf_counter() - t0
        steps += 1
        x = (np.asarray(bs.traf.lon) - lon0) * m_lon
        y = (np.asarray(bs.traf.lat) - lat0) * m_lat
        if len(x) > 1:
            from uavdaa.sim.spatial import min_pair_distance

            fleet_min = min(fleet_min, min_pair_distance(np.stack([x, y], axis=1), radius=4 * p.R0))
        ids = list(bs.traf.id)
        gone = []
        for q, acid in enumerate(ids):
            k = int(acid[1:])
            d = math.hypot(goals[k, 0] - x[q], goals[k, 1] - y[q])
            if d <= cap or (d < 150.0 and d > prev_d.get(acid, math.inf)):
                arrived[k] = float(bs.sim.simt)
                gone.append(acid)
            prev_d[acid] = d
        if gone:
            with contextlib.redirect_stdout(io.StringIO()):
                for acid in gone:
                    bs.stack.stack(f"DEL {acid}")
                bs.stack.simstack.process()
    return {"n": n, "steps": steps, "mean_step_ms": 1e3 * step_time / max(1, steps), "sim_time_s": float(bs.sim.simt),
            "fleet_min_separation_vehicles_m": fleet_min if math.isfinite(fleet_min) else None,
            "arrived": len(arrived),
            "flight_time_s": [min(arrived.values()), max(arrived.values())] if arrived else None,
            "types": sorted(types), "cas_kts": cas_kts, "dtlook_s": dtlook, "cd": "CSTATEBASED", "reso": "MVP",
            "bluesky_simulator": bluesky_version()}


def group_bluesky(quick=False, sizes=None):
    """The same rings in BlueSky (subprocess each) and in uavdaa: step-time ratio and separations."""
    if bluesky_version() is None:
        return [_na("bluesky", "bluesky-simulator is not installed (pip install bluesky-simulator)")]
    from uavdaa.sim.fleet import simulate_fleet, warm_up

    warm_up()
    sizes = sizes or ((9,) if quick else (9, 100))
    out = []
    for n in sizes:
        cmd = [sys.executable, "-m", "uavdaa.bench", "--bluesky-ring", str(n)]
        proc = subprocess.run(cmd, capture_output=True, text=True, env=_child_env(), check=False)
        line = [ln for ln in proc.stdout.splitlines() if ln.startswith(TAG)]
        if proc.returncode != 0 or not line:
            err = (proc.stderr.strip().splitlines() or ["no output"])[-1]
            out.append(_na(f"bluesky.ring.{n}", f"BlueSky run failed: {err}"))
            continue
        b = json.loads(line[-1][len(TAG):])
        mine = {}
        for sigma in (None, 0.0):
            d = ring_scenario(n, with_obstacles=False, sigma=sigma)
            r = simulate_fleet(d, seed=0)
            m = r.metrics()
            mine["sigma0" if sigma == 0.0 else "sigma_scenario"] = {
                "mean_step_ms": 1e3 * m["fleet_compute_time_s"] / max(1, m["steps"]),
                "fleet_min_separation_vehicles_m": m["fleet_min_separation_vehicles_m"],
                "fleet_arrived": m["fleet_arrived"], "steps": m["steps"], "sensing": "dense" if n <= 64 else "sparse",
                "sigma_m": float(d.parameters.sensor.sigma)}
        ratio = b["mean_step_ms"] / mine["sigma_scenario"]["mean_step_ms"]
        out.append(_result(f"bluesky.ring.{n}", ratio, "x slower", bluesky=b, uavdaa=mine,
                           how="mean step time BlueSky / uavdaa on the same ring without obstacles, whole flights; "
                               "BlueSky with perfect state, uavdaa with the scenario's sensor noise and with none"))
    return out


def _bluesky_ring_main(n):
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        res = bluesky_ring(n)
    print(TAG + json.dumps(res), flush=True)


# ----------------------------------------------------------------------------- runner
def run_group(name, quick=False):
    """Run one group in this process; returns its results with this process's memory figures."""
    t0 = time.perf_counter()
    import resource

    _prepare(name)  # imports and compilation happen before the baseline
    base = _maxrss_mib()
    if name == "pc":
        res = group_pc(quick)
    elif name == "decision":
        res = group_decision(quick)
    elif name == "intruders":
        res = group_intruders(quick)
    elif name == "fleet-congested":
        res = group_fleet_congested(quick)
    elif name.startswith("fleet-"):
        res = group_fleet(int(name.split("-", 1)[1]), quick)
    elif name == "campaign":
        res = group_campaign(quick)
    elif name == "campaign-engine":
        res = group_campaign_engine(quick)
    elif name == "bluesky":
        res = group_bluesky(quick)
    elif name == "jsbsim":
        res = group_jsbsim(quick)
    else:
        raise ValidationError(f"unknown benchmark group {name!r} (known: {', '.join(GROUPS)})")
    peak = _maxrss_mib()
    children = _maxrss_mib(resource.RUSAGE_CHILDREN)
    mem = {"baseline_mib": base, "peak_mib": peak, "growth_mib": peak - base, "children_peak_mib": children}
    for r in res:
        r["memory"] = mem
    if name == "fleet-10000":
        for r in res:
            if r.get("ok") is not None:
                r["ok"] = bool(r["ok"] and peak < 2048.0)
    return {"group": name, "results": res, "wall_s": time.perf_counter() - t0}


def _child_env():
    env = dict(os.environ)
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # the folder holding uavdaa/
    env["PYTHONPATH"] = here + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def run_group_subprocess(name, quick=False, timeout=1800):
    cmd = [sys.executable, "-m", "uavdaa.bench", "--group", name] + (["--quick"] if quick else [])
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=_child_env(), timeout=timeout,
                              check=False)
    except subprocess.TimeoutExpired:
        return {"group": name, "results": [_na(name, f"timed out after {timeout} s")], "wall_s": timeout}
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith(TAG)]
    if proc.returncode != 0 or not line:
        err = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        return {"group": name, "results": [_na(name, f"failed: {err}")], "wall_s": None}
    return json.loads(line[-1][len(TAG):])


def _fmt(v, unit):
    if v is None:
        return "-"
    if unit == "evals/s":
        return f"{v:,.0f}"
    if abs(v) >= 100:
        return f"{v:,.0f}"
    if abs(v) >= 10:
        return f"{v:.1f}"
    return f"{v:.3g}"


def format_table(report) -> str:
    """The report as a plain-text table, with notes on the campaign and the BlueSky comparison."""
    rows = [("benchmark", "value", "unit", "min / median / max (n)", "target", "ok", "peak MiB", "growth MiB")]
    missing = []
    for g in report["groups"]:
        for r in g["results"]:
            if r.get("status") == "not available":
                rows.append((r["name"], "n/a", "", "", "", "", "", ""))
                missing.append(f"{r['name']}: not available: {r['details'].get('why', '')}")
                continue
            mem = r.get("memory") or {}
            ok = "" if r.get("ok") is None else ("yes" if r["ok"] else "NO")
            peak = mem.get("peak_mib")
            if peak and mem.get("children_peak_mib"):
                peak = max(peak, mem["children_peak_mib"])
            sp = (r.get("details") or {}).get("spread")
            sp = (f"{_fmt(sp['min'], r['unit'])} / {_fmt(sp['median'], r['unit'])} / {_fmt(sp['max'], r['unit'])} "
                  f"({sp['repeats']})") if sp else ""
            rows.append((r["name"], _fmt(r["value"], r["unit"]), r["unit"] or "", sp, r.get("target") or "", ok,
                         f"{peak:.0f}" if peak else "", f"{mem['growth_mib']:.0f}" if "growth_mib" in mem else ""))
    w = [max(len(str(row[c])) for row in rows) for c in range(len(rows[0]))]
    lines = []
    for i, row in enumerate(rows):
        lines.append("  ".join(str(x).ljust(w[c]) if c in (0, 2, 4, 5) else str(x).rjust(w[c])
                               for c, x in enumerate(row)).rstrip())
        if i == 0:
            lines.append("  ".join("-" * x for x in w))
    extra = []
    for g in report["groups"]:
        for r in g["results"]:
            d = r.get("details") or {}
            if r["name"] == "campaign.dgc100" and "summary" in d:
                s = d["summary"]
                sep = s["min_separation_m"]
                ft = s["flight_time_s"]
                extra.append(f"campaign: min separation {sep[0]:.2f} / {sep[1]:.2f} / {sep[2]:.2f} m, flight time "
                             f"{ft[0]:.1f} / {ft[1]:.1f} / {ft[2]:.1f} s (min / median / max), "
                             f"arrived {s['arrived']}/100, separation lost in {s['loss_of_separation']}")
            if r["name"].startswith("bluesky.ring.") and "bluesky" in d:
                b, u = d["bluesky"], d["uavdaa"]
                extra.append(
                    f"{r['name']}: step {b['mean_step_ms']:.3f} ms (BlueSky) vs "
                    f"{u['sigma_scenario']['mean_step_ms']:.3f} ms "
                    f"(uavdaa); fleet min separation {_m(b['fleet_min_separation_vehicles_m'])} (BlueSky MVP) vs "
                    f"{_m(u['sigma_scenario']['fleet_min_separation_vehicles_m'])} (DGC, sigma "
                    f"{u['sigma_scenario']['sigma_m']:g} m) / {_m(u['sigma0']['fleet_min_separation_vehicles_m'])} "
                    f"(DGC, sigma 0); arrived {b['arrived']}/{b['n']} vs fleet arrived "
                    f"{u['sigma_scenario']['fleet_arrived']}")
            if r["name"] == "campaign.engine.per_run":
                extra.append(f"engine.simulate: {r['value']:.3f} s per run "
                             f"(100 runs ~ {d['extrapolated_100_runs_s']:.0f} s "
                             f"on one core); agrees with simulate_batch: {d['agrees_with_simulate_batch']}")
    m = report["machine"]
    head = (f"uavdaa bench on {m['cpu_model']} ({m['nproc']} cores), Python {m['python']}, numpy {m['numpy']}, "
            f"numba {m['numba']}" + (" [quick]" if report.get("quick") else ""))
    extra.append("value: the best repetition (a rate: the fastest); min / median / max over the n repetitions "
                 "in the value's unit, so the spread shows how quiet the machine was")
    extra += missing
    return "\n".join([head, ""] + lines + ([""] + extra if extra else []))


def _m(x):
    return "-" if x is None else f"{x:.1f} m"


def run_all(groups=None, *, quick=False, bluesky=None, json_path=None, echo=print, progress=None) -> dict:
    """Run the groups (each in a subprocess), print the table, write JSON; returns the report.

    ``bluesky``: True requires BlueSky, False skips it, None runs it when installed. ``progress``: a
    progress bar over the groups on stderr (None: only when stderr is a terminal; False: none).
    """
    from tqdm.auto import tqdm

    groups = list(groups) if groups else [g for g in GROUPS if not (quick and g in QUICK_SKIP)]
    unknown = [g for g in groups if g not in GROUPS]
    if unknown:
        raise ValidationError(f"unknown benchmark group(s) {', '.join(unknown)} (known: {', '.join(GROUPS)})")
    if bluesky is False and "bluesky" in groups:
        groups.remove("bluesky")
    if bluesky and bluesky_version() is None:
        raise RuntimeError("--bluesky: bluesky-simulator is not installed (pip install bluesky-simulator)")
    report = {"format": "uavdaa-bench/1", "quick": bool(quick), "machine": machine_info(), "groups": []}
    with tqdm(groups, desc="bench", unit="group", file=sys.stderr, disable=None if progress is None else not progress,
              dynamic_ncols=True) as bar:
        for g in bar:
            bar.set_postfix_str(g)
            report["groups"].append(run_group_subprocess(g, quick, timeout=7200 if g == "fleet-congested" else 1800))
    report["table"] = format_table(report)
    if echo:
        echo(report["table"])
    if json_path:
        text = json.dumps(report, indent=2, default=float) + "\n"
        if json_path == "-":
            sys.stdout.write(text)
        else:
            from uavdaa.files import atomic_write_text

            atomic_write_text(json_path, text)
    return report


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m uavdaa.bench", description=__doc__.strip().splitlines()[0])
    ap.add_argument("--group", help="run one group in this process and print its JSON line")
    ap.add_argument("--bluesky-ring", type=int, metavar="N", help=argparse.SUPPRESS)
    ap.add_argument("--only", help="comma-separated groups (default: all)")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--bluesky", action="store_true", default=None)
    ap.add_argument("--no-bluesky", dest="bluesky", action="store_false")
    a = ap.parse_args(argv)
    if a.bluesky_ring:
        _bluesky_ring_main(a.bluesky_ring)
        return 0
    if a.group:
        res = run_group(a.group, a.quick)
        print(TAG + json.dumps(res, default=float), flush=True)
        return 0
    run_all(a.only.split(",") if a.only else None, quick=a.quick, bluesky=a.bluesky, json_path=a.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
