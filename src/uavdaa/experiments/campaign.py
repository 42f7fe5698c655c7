"""Campaigns: many runs of one or more methods (intruder rings, noise repetitions, sweeps, encounter sets).

A `Campaign` is a name, a tuple of runs (each a validated scenario dict and the parameter columns that
describe it), the methods flown by the ownship, and a root seed. Run k of every method flies with the
seed ``int(SeedSequence(seed).spawn(N)[k].generate_state(1)[0])``, so run k is reproducible alone and
the methods meet the same noise (paired comparisons). Every campaign also flies the unequipped
reference (method ``straight``) for the risk ratios unless it is among the methods; those rows are kept
apart from the results (see `uavdaa.experiments.store`).

`run_campaign` flies the runs not yet in the store on an executor and writes each row as it arrives,
so a campaign that is interrupted (even by SIGKILL) and rerun ends with exactly the rows of an
uninterrupted one.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from uavdaa.errors import ValidationError

REFERENCE_METHOD = "straight"


@dataclass(frozen=True)
class RunSpec:
    """One run of a campaign: the scenario (a validated dict in the file format) and its parameter columns."""

    scenario: dict
    params: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Campaign:
    """A named set of runs flown by each of ``methods``.

    Parameters
    ----------
    name : str
        The campaign's name (the ``campaign`` column; letters, digits, '_', '.', '-').
    runs : tuple of RunSpec
        The runs, in order; run k is the k-th.
    methods : tuple of str or GuidanceLaw
        Guidance laws of the ownship: names (built-in or registered, see `uavdaa.guidance.registry`)
        or law objects (any `uavdaa.GuidanceLaw`; its ``name`` names its rows).
    seed : int
        Root seed; run k's seed is spawned from it.
    reference : str or None
        The unequipped method flown for the risk ratios (``"straight"``), or None for none.
    filter : str or None
        Override of the sensor filter.
    kind : str
        What the runs are ("intruder-ring", "repetitions", "sweep", "encounters", "fleet", ...).
    keep_results : bool
        Always fly the runs (no resume) and hand the `SimResult` objects back (for figures of single runs).
    engine : {'auto', 'step', 'fleet'}
        The simulation engine (`uavdaa.simulate`); 'auto' flies a run on the compiled fleet stepper
        when it can and the run keeps no decision records, else on the step loop. Each row's
        ``engine`` column says which ran (the two give the same metrics; see docs/performance.md).
    law_params : dict
        ``{law name: {keyword: value}}`` for every vehicle flying that law (``--law-param``).
    fixed_seeds : tuple of int, optional
        The seed of each run itself instead of seeds spawned from ``seed`` (Fig. 5 flies ``uavdaa run``'s
        seed, so that its runs are the command line's).
    """

    name: str
    runs: tuple
    methods: tuple = ("dgc",)
    seed: int = 0
    reference: str | None = REFERENCE_METHOD
    filter: str | None = None
    kind: str = "runs"
    about: str = ""
    keep_results: bool = False
    engine: str = "auto"
    law_params: dict = field(default_factory=dict)
    fixed_seeds: tuple | None = None

    def __post_init__(self):
        from uavdaa.experiments.store import safe_name

        if safe_name(self.name) != self.name:
            raise ValidationError(f"campaign name {self.name!r}: use letters, digits, '_', '.' and '-' only")
        if not self.methods:
            raise ValidationError(f"campaign {self.name!r}: needs at least one method")
        if self.engine not in ("auto", "step", "fleet"):
            raise ValidationError(f"engine: must be 'auto', 'step' or 'fleet', got {self.engine!r}")
        names = self.method_names()
        if len(set(names)) != len(names):
            raise ValidationError(f"campaign {self.name!r}: a method is listed twice ({', '.join(names)})")
        if not self.runs:
            raise ValidationError(f"campaign {self.name!r}: has no runs")
        if int(self.seed) < 0:
            raise ValidationError(f"campaign {self.name!r}: seed must be non-negative, got {self.seed}")
        if self.fixed_seeds is not None and (len(self.fixed_seeds) != len(self.runs) or min(map(int, self.fixed_seeds)) < 0):
            raise ValidationError(f"campaign {self.name!r}: fixed_seeds needs one non-negative seed per run "
                                  f"({len(self.runs)}), got {list(self.fixed_seeds)}")

    # ------------------------------------------------------------------ derived
    def method_names(self) -> tuple:
        """The methods' names (a law object's ``name``)."""
        from uavdaa.guidance.registry import law_name

        return tuple(law_name(m) for m in self.methods)

    @property
    def n_runs(self) -> int:
        return len(self.runs)

    def seeds(self) -> list[int]:
        """The integer seed of each run: ``fixed_seeds`` when given, else from `numpy.random.SeedSequence(seed).spawn`."""
        if self.fixed_seeds is not None:
            return [int(s) for s in self.fixed_seeds]
        return run_seeds(self.seed, len(self.runs))

    def reference_methods(self) -> tuple:
        """The reference method when it has to be flown besides the methods (else empty)."""
        if self.reference is None or self.reference in self.method_names():
            return ()
        return (self.reference,)

    def config_hash(self) -> str:
        """12 hex digits identifying everything that decides the rows except the list of methods."""
        doc = {"v": 1, "name": self.name, "seed": int(self.seed), "filter": self.filter,
               "runs": [[r.scenario, r.params] for r in self.runs]}
        # a law given as an object or with parameters decides its rows too (absent: the hash of before)
        objects = {law_name: repr(m) for law_name, m in zip(self.method_names(), self.methods) if not isinstance(m, str)}
        if objects:
            doc["law_objects"] = objects
        if self.law_params:
            doc["law_params"] = self.law_params
        if self.fixed_seeds is not None:
            doc["fixed_seeds"] = [int(s) for s in self.fixed_seeds]
        text = json.dumps(doc, sort_keys=True, separators=(",", ":"), allow_nan=True)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:12]

    def tasks(self, config_hash: str | None = None) -> list[dict]:
        """One task per (run, method), run by run; reference runs flagged ``reference=True``."""
        h = config_hash or self.config_hash()
        seeds = self.seeds()
        out = []
        laws = list(zip(self.method_names(), self.methods))
        for k, (r, s) in enumerate(zip(self.runs, seeds)):
            for (m, law), ref in [(x, False) for x in laws] + [((m, m), True) for m in self.reference_methods()]:
                out.append({"campaign": self.name, "config_hash": h, "method": m, "run": k, "seed": s,
                            "scenario": r.scenario, "params": dict(r.params), "filter": self.filter,
                            "reference": ref, "keep_result": self.keep_results, "law": law,
                            "engine": self.engine, "law_params": self.law_params, "replay": not ref})
        return out

    def check_methods(self) -> None:
        """Raise ValidationError naming the first method that is unknown or not available."""
        from uavdaa.errors import as_validation_error
        from uavdaa.guidance.registry import law_class

        for m in tuple(self.methods) + self.reference_methods():
            if isinstance(m, str):
                with as_validation_error():
                    law_class(m)
        for m in self.law_params:
            with as_validation_error():
                law_class(m)


def run_seeds(seed: int, n: int) -> list[int]:
    """Seeds of runs 0..n-1: ``int(SeedSequence(seed).spawn(n)[k].generate_state(1)[0])``."""
    return [int(c.generate_state(1)[0]) for c in np.random.SeedSequence(int(seed)).spawn(int(n))]


# ---------------------------------------------------------------------- building campaigns
def _canonical(d: dict, where: str = "") -> dict:
    """Validate a scenario dict and return it in the canonical form of `scenario_to_dict`."""
    from uavdaa.scenario.model import scenario_from_dict, scenario_to_dict

    return scenario_to_dict(scenario_from_dict(d, where=where))


def _base_dict(scenario, overrides=()) -> dict:
    from uavdaa.scenario.io import load_scenario

    return load_scenario(scenario, overrides=list(overrides)).to_dict()


def intruder_ring_campaign(scenario="paper", n: int = 100, *, radius: float | None = None, methods=("dgc",),
                           seed: int = 0, name: str = "montecarlo", overrides=(), filter=None,
                           reference=REFERENCE_METHOD) -> Campaign:
    """The paper's Monte-Carlo campaign (Table 2): one intruder per run, starting around a ring.

    Run k replaces the scenario's other vehicles by one intruder that starts at angle 2 pi k / n on the
    circle of radius ``radius`` about the origin and flies to the opposite point at the ownship's speed,
    avoiding the obstacles with DGC and ignoring the ownship (``sees: obstacles``), as in the paper
    (Section 4.1).

    Parameters
    ----------
    scenario : str, dict or Scenario
        The base scenario (its ownship and obstacles are kept).
    n : int
        Number of runs (intruder start angles).
    radius : float, optional
        Ring radius (m); default the ownship's start distance from the origin (693 m for ``paper``).
    methods : sequence of str
        The ownship's guidance laws.
    seed : int
        Root seed of the runs.
    name : str
        The campaign's name.
    overrides : sequence of str
        ``key.path=value`` overrides of the base scenario.

    Returns
    -------
    Campaign

    Examples
    --------
    >>> c = intruder_ring_campaign("paper", 4)
    >>> [round(r.params["intruder_angle"], 3) for r in c.runs]
    [0.0, 1.571, 3.142, 4.712]
    """
    n = int(n)
    if n < 1:
        raise ValidationError(f"--intruder-ring: need at least one intruder, got {n}")
    base = _base_dict(scenario, overrides)
    own = base["vehicles"][0]
    R = float(np.hypot(*own["start"])) if radius is None else float(radius)
    if not R > 0:
        raise ValidationError(f"--ring-radius: must be positive, got {R:g} (the ownship starts at the origin: give --ring-radius)")
    ids = {own["id"]}
    iid = "intruder" if "intruder" not in ids else "intruder1"
    runs = []
    for k in range(n):
        a = 2 * math.pi * k / n
        start = [R * math.cos(a), R * math.sin(a)]
        d = copy.deepcopy(base)
        d["vehicles"] = [own, {"id": iid, "start": start, "goal": [-start[0], -start[1]], "speed": own["speed"],
                               "guidance": "dgc", "sees": "obstacles"}]
        runs.append(RunSpec(_canonical(d, where=f"intruder {k} (angle {math.degrees(a):.1f} deg)"),
                            {"intruder_angle": a, "ring_radius": R}))
    return Campaign(name=name, runs=tuple(runs), methods=tuple(methods), seed=seed, filter=filter,
                    reference=reference, kind="intruder-ring",
                    about=f"{n} intruders evenly spaced on a ring of radius {R:g} m, each flying to the opposite point")


def repeat_campaign(scenario, runs: int = 10, *, methods=("dgc",), seed: int = 0, name: str = "montecarlo",
                    overrides=(), filter=None, reference=REFERENCE_METHOD) -> Campaign:
    """The scenario flown ``runs`` times with fresh sensor noise (run k's spawned seed)."""
    runs = int(runs)
    if runs < 1:
        raise ValidationError(f"--runs: need at least one run, got {runs}")
    base = _canonical(_base_dict(scenario, overrides))
    specs = tuple(RunSpec(base, {"repetition": k}) for k in range(runs))
    return Campaign(name=name, runs=specs, methods=tuple(methods), seed=seed, filter=filter, reference=reference,
                    kind="repetitions", about=f"{base['name']} flown {runs} times with fresh sensor noise")


def sweep_campaign(scenario, key: str, values, repetitions: int, *, column: str, methods=("dgc",), seed: int = 0,
                   name: str = "sweep", overrides=(), filter=None, reference=REFERENCE_METHOD) -> Campaign:
    """The scenario with ``key`` (a ``key.path``) set to each of ``values``, ``repetitions`` runs each.

    Run ``i * repetitions + r`` is value i, repetition r; ``column`` names the parameter column.
    """
    from uavdaa.scenario.io import apply_overrides

    repetitions = int(repetitions)
    if repetitions < 1:
        raise ValidationError(f"repetitions: need at least one, got {repetitions}")
    base = _base_dict(scenario, overrides)
    specs = []
    for v in values:
        d = _canonical(apply_overrides(base, [(key.split("."), v)]), where=f"{key}={v}")
        for r in range(repetitions):
            specs.append(RunSpec(d, {column: v, "repetition": r}))
    return Campaign(name=name, runs=tuple(specs), methods=tuple(methods), seed=seed, filter=filter,
                    reference=reference, kind="sweep",
                    about=f"{base['name']} with {key} in {list(values)}, {repetitions} repetitions each")


SCENARIO_SUFFIXES = (".json", ".yaml", ".yml")


def encounter_files(folder) -> list[Path]:
    """The files of an encounter-set folder, sorted by name (hidden files left out)."""
    folder = Path(folder)
    return sorted(p for p in folder.iterdir() if p.is_file() and not p.name.startswith((".", "_")))


def read_encounter(path, *, overrides=()) -> dict | None:
    """One encounter file as a scenario dict: a scenario file, or any format the importers read.

    Returns None for a file that is neither (e.g. a README).
    """
    from uavdaa.scenario.io import apply_overrides, read_scenario_file
    from uavdaa.scenario.model import FORMAT

    path = Path(path)
    d = None
    if path.suffix.lower() in SCENARIO_SUFFIXES:
        d = read_scenario_file(path)
        if not (isinstance(d, dict) and d.get("format") == FORMAT):
            d = None
    if d is None:
        try:
            from uavdaa.scenario.importers import (
                ImportFormatError,
                detect_format,
                import_file,
            )
        except ImportError:
            return None
        try:
            detect_format(path)
        except ImportFormatError:
            return None
        d = import_file(path)
    return apply_overrides(d, overrides) if overrides else d


def encounter_set_campaign(folder, *, methods=("dgc",), seed: int = 0, name: str = "montecarlo", overrides=(),
                           filter=None, reference=REFERENCE_METHOD) -> Campaign:
    """One run per encounter file of ``folder`` (scenario files, or files the importers read), by name."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such folder")
    specs = []
    skipped = []
    for p in encounter_files(folder):
        d = read_encounter(p, overrides=overrides)
        if d is None:
            skipped.append(p.name)
            continue
        specs.append(RunSpec(_canonical(d, where=str(p)), {"encounter": p.name}))
    if not specs:
        raise ValidationError(f"{folder}: no scenario or encounter files"
                         + (f" (not recognised: {', '.join(skipped[:5])})" if skipped else ""))
    about = f"{len(specs)} encounters from {folder}"
    if skipped:
        about += f" ({len(skipped)} files not recognised: {', '.join(skipped[:5])}{'...' if len(skipped) > 5 else ''})"
    return Campaign(name=name, runs=tuple(specs), methods=tuple(methods), seed=seed, filter=filter,
                    reference=reference, kind="encounters", about=about)


# ---------------------------------------------------------------------- one run
_WARM = set()  # methods flown once in this process, so their compiled kernels are loaded


def warm_up(method, scenario: dict) -> None:
    """Fly a few steps of ``scenario`` with ``method`` once per process, so that loading the compiled
    kernels (Numba) is not counted in the first run's compute time. Errors are left to the real run."""
    key = method if isinstance(method, str) else id(method)
    if key in _WARM:
        return
    _WARM.add(key)
    from uavdaa.sim.fleet import warm_up as warm_fleet

    warm_fleet()
    from uavdaa.scenario.model import scenario_from_dict
    from uavdaa.sim.engine import simulate

    try:
        d = copy.deepcopy(scenario)
        p = d.setdefault("parameters", {})
        p["time_limit"] = 20 * float(p.get("dt", 0.1))
        simulate(scenario_from_dict(d), method=method, seed=0)
    except Exception:  # noqa: BLE001 - the real run reports it
        pass


# methods that ignore what the ownship senses: with them, and no other vehicle sensing ('sees: all'),
# a flight does not depend on the seed
SEED_FREE_METHODS = ("straight",)
_SEED_FREE = {}  # (method, filter, scenario hash) -> (metrics, replay or None) of the one flight in this process


def _seed_free_key(task):
    if task["method"] not in SEED_FREE_METHODS or task.get("keep_result"):
        return None
    vs = task["scenario"].get("vehicles", [])
    if any(v.get("sees", "all") == "all" and v.get("guidance") != "scripted" for v in vs[1:]):
        return None
    # nothing senses in such a flight, so the sensor's parameters cannot change it either
    d = copy.deepcopy(task["scenario"])
    d.get("parameters", {}).pop("sensor", None)
    text = json.dumps(d, sort_keys=True, allow_nan=True)
    return (task["method"], task.get("filter"), hashlib.sha256(text.encode()).hexdigest())


def _engine_for(task, sc) -> str:
    """'fleet' or 'step' for a task: 'auto' takes the fleet stepper when it can fly the run and the
    run keeps nothing the stepper does not have (decision records for a replay, the `SimResult`)."""
    from uavdaa.sim.fleet import fleet_unsupported

    engine = task.get("engine", "auto")
    if engine == "step":
        return "step"
    why = fleet_unsupported(sc, method=task.get("law", task["method"]), filter=task.get("filter"),
                            fleet_law_overrides=task.get("law_params") or None)
    if engine == "fleet":
        if why is not None:
            raise ValueError(f"engine fleet: cannot fly {why}")
        return "fleet"
    if why is not None or task.get("keep_result"):
        return "step"
    return "fleet"


def fly_task(task: dict, *, engine: str | None = None, scenario=None):
    """The `SimResult` of one task on ``engine`` (default: as the task says); ``scenario`` is the
    task's scenario already validated (`scenario_from_dict`), when the caller has it."""
    from uavdaa.scenario.model import scenario_from_dict
    from uavdaa.sim.engine import simulate

    sc = scenario if scenario is not None else scenario_from_dict(task["scenario"])
    eng = engine or _engine_for(task, sc)
    return simulate(sc, method=task.get("law", task["method"]), seed=task["seed"], filter=task.get("filter"),
                    fleet_law_overrides=task.get("law_params") or None, engine=eng,
                    record_decisions=eng == "step")


def replay_blob(result) -> bytes:
    """A run's replay for the HTML report, gzipped JSON (a few kB)."""
    from uavdaa.experiments.store import replay_bytes

    return replay_bytes(result.replay_data())


def execute_task(task: dict) -> dict:
    """Fly one task and return its row; a run whose guidance raises becomes a row with status 'failed'.

    The row has the columns of `uavdaa.experiments.store.RESULT_COLUMNS` plus ``_reference`` (where it
    is stored) and, for campaigns with ``keep_results``, ``_result`` (the `SimResult`). A run flown on
    the step engine carries its replay (``_replay``); the fleet stepper's runs get theirs, for the few
    runs a report shows, from `replay_runs`.
    """
    from uavdaa.scenario.model import scenario_from_dict

    row = {k: task[k] for k in ("campaign", "method", "run", "seed", "config_hash")}
    row.update(task["params"])
    row["scenario"] = task["scenario"].get("name")
    warm_up(task.get("law", task["method"]), task["scenario"])
    t0 = time.perf_counter()
    result = None
    try:
        sc = scenario_from_dict(task["scenario"])
        p = sc.parameters
        row.setdefault("sigma", p.sensor.sigma)
        row.setdefault("n_vehicles", len(sc.vehicles))
        row.setdefault("nmac_radius_m", p.nmac_radius)
        key = _seed_free_key(task)
        replay = None
        if key is not None and key in _SEED_FREE and (task["reference"] or _SEED_FREE[key][1] is not None):
            m, replay = _SEED_FREE[key]  # the same flight: the straight ownship ignores the noise
            m = dict(m)
        else:
            result = fly_task(task, scenario=sc)
            m = result.metrics()
            if task.get("replay") and result.engine == "step":
                replay = replay_blob(result)
            if key is not None:
                if len(_SEED_FREE) > 1000:
                    _SEED_FREE.clear()
                _SEED_FREE[key] = (dict(m), replay)
        for k in ("method", "seed"):
            m.pop(k, None)
        row.update(m)
        if replay is not None and task.get("replay"):
            row["_replay"] = replay
        row["status"] = "ok"
        row["error"] = None
    except Exception as e:  # noqa: BLE001 - a failed run is a row, the campaign goes on
        row["status"] = "failed"
        msg = str(e).strip().splitlines()[0] if str(e).strip() else ""
        row["error"] = f"{type(e).__name__}: {msg}" if msg else type(e).__name__
    row["wall_time_s"] = time.perf_counter() - t0
    row["_reference"] = bool(task["reference"])
    if task.get("keep_result"):
        row["_result"] = result
    return row


def replay_choice(rows) -> list:
    """The runs of one (campaign, method) worth a replay: the first, the closest approach, the longest flight."""
    ok = [r for r in rows if r.get("status") == "ok"]
    if not ok:
        return []
    pick = [min(ok, key=lambda r: r["run"])]
    seps = [r for r in ok if r.get("min_separation_m") is not None]
    if seps:
        pick.append(min(seps, key=lambda r: (r["min_separation_m"], r["run"])))
    pick.append(max(ok, key=lambda r: (r.get("flight_time_s") or 0.0, -r["run"])))
    out = []
    for r in pick:
        if r["run"] not in out:
            out.append(r["run"])
    return out


def replay_runs(tasks, rows, out, *, log=None, map=map) -> int:
    """Give the chosen fleet-flown runs (`replay_choice`) their replays, re-flying them on the step engine.

    The dense fleet stepper reproduces the step engine draw for draw, so the replay is the flight of
    the stored row; the replay's own metrics are checked against the row. ``map`` flies the runs
    (an executor's, to fly them in parallel). Returns the number written.
    """
    from uavdaa.experiments.store import replay_path
    from uavdaa.files import atomic_write_bytes

    by_key = {}
    for r in rows:
        if r.get("engine") == "fleet" and not r.get("_reference"):
            by_key.setdefault((r["campaign"], r["method"]), []).append(r)
    task_of = {(t["campaign"], t["method"], t["run"]): t for t in tasks if not t["reference"]}
    todo = []
    for (campaign, method), rs in by_key.items():
        for run in replay_choice(rs):
            t = task_of.get((campaign, method, run))
            path = replay_path(out, campaign, method, run)
            if t is not None and not path.exists():
                todo.append((t, path, next(r for r in rs if r["run"] == run)))
    n = 0
    where = {(t["campaign"], t["method"], t["run"]): (t, path, row) for t, path, row in todo}
    for key, sep, blob in map(_replay_of, [t for t, _, _ in todo]):  # in completion order
        t, path, row = where[key]
        if sep != row.get("min_separation_m") and log:
            log(f"{t['campaign']} {t['method']} run {t['run']}: the step engine's replay differs from the fleet row "
                f"({sep} vs {row.get('min_separation_m')} m)")
        atomic_write_bytes(path, blob)
        n += 1
    return n


def _replay_of(task):
    """((campaign, method, run), minimum separation, replay blob) of a task re-flown on the step engine."""
    res = fly_task(task, engine="step")
    return (task["campaign"], task["method"], task["run"]), res.metrics()["min_separation_m"], replay_blob(res)


# ---------------------------------------------------------------------- running
def _progress_bar(total, progress, desc):
    from tqdm.auto import tqdm

    disable = None if progress is None else (not progress)  # None: shown only on a terminal
    return tqdm(total=total, desc=desc, unit="run", disable=disable, file=sys.stderr, dynamic_ncols=True,
                smoothing=0.1)


@dataclass
class CampaignRun:
    """What `run_campaigns` did: the rows of each campaign (results and reference) and the counts."""

    campaigns: list
    results: object  # pandas DataFrame
    reference: object  # pandas DataFrame
    flown: int = 0
    skipped: int = 0
    failed: int = 0
    discarded: int = 0
    wall_time_s: float = 0.0
    sim_results: dict = field(default_factory=dict)  # (campaign, method, run) -> SimResult (keep_results)
    executor: str = ""
    replays: int = 0  # replays made by re-flying fleet runs on the step engine


def run_campaigns(campaigns, out, *, executor="local", workers=None, scheduler=None, progress=None,
                  log=None, compact: bool = False) -> CampaignRun:
    """Fly every run of ``campaigns`` not yet stored in ``out`` on one executor; see `run_campaign`.

    ``compact`` merges the folder's row files into one per folder when the flights are done
    (`ResultStore.compact`), so that it reads fast afterwards."""
    from uavdaa.experiments.executors import make_executor
    from uavdaa.experiments.store import ResultStore, replay_path
    from uavdaa.files import atomic_write_bytes

    campaigns = [campaigns] if isinstance(campaigns, Campaign) else list(campaigns)
    names = [c.name for c in campaigns]
    if len(set(names)) != len(names):
        raise ValidationError(f"campaign names must differ, got {names}")
    for c in campaigns:
        c.check_methods()
    log = log or (lambda msg: None)
    store = ResultStore(out)
    store.prepare()
    t0 = time.perf_counter()
    pending, skipped, discarded = [], 0, 0
    hashes = {}
    done = {False: store.identities(), True: store.identities(reference=True)}
    for c in campaigns:
        h = hashes[c.name] = c.config_hash()
        n = store.discard_other_configs(c.name, h)
        if n:
            discarded += n
            log(f"{out}: campaign {c.name!r} has a new configuration; removed {n} rows of the previous one")
            done = {False: store.identities(), True: store.identities(reference=True)}
        for t in c.tasks(h):
            if not c.keep_results and (c.name, h, t["method"], t["run"]) in done[t["reference"]]:
                skipped += 1
            else:
                pending.append(t)
    # figure runs first (their results are wanted), then the rest in order
    pending.sort(key=lambda t: not t["keep_result"])
    run = CampaignRun(campaigns=campaigns, results=None, reference=None, skipped=skipped, discarded=discarded)
    # load the compiled kernels here, so forked workers inherit them
    for t in {t["method"]: t for t in pending}.values():
        warm_up(t["method"], t["scenario"])
    if skipped:
        log(f"{out}: {skipped} runs already done, {len(pending)} to fly")
    if pending:
        ex = make_executor(executor, workers=workers, scheduler=scheduler) if isinstance(executor, str) else executor
        run.executor = repr(ex)
        owned = isinstance(executor, str)
        try:
            if owned:
                ex.__enter__()
            desc = campaigns[0].name if len(campaigns) == 1 else "campaigns"
            with _progress_bar(len(pending), progress, desc) as bar:
                flown_rows = []
                for row in ex.map(execute_task, pending):
                    flown_rows.append({k: row.get(k) for k in ("campaign", "method", "run", "engine", "status",
                                                               "min_separation_m", "flight_time_s", "_reference")})
                    ref = row.pop("_reference")
                    res = row.pop("_result", None)
                    replay = row.pop("_replay", None)
                    if replay is not None:  # before the row: a stored row always has its replay
                        atomic_write_bytes(replay_path(out, row["campaign"], row["method"], row["run"]), replay)
                    store.write_row(row, reference=ref)
                    if res is not None:
                        run.sim_results[(row["campaign"], row["method"], row["run"])] = res
                    run.flown += 1
                    if row["status"] != "ok":
                        run.failed += 1
                        bar.write(f"{row['campaign']} {row['method']} run {row['run']} failed: {row['error']}",
                                  file=sys.stderr)
                    bar.update()
            run.replays = replay_runs(pending, flown_rows, out, log=log, map=ex.map)
        finally:
            if owned:
                ex.__exit__(None, None, None)
    run.wall_time_s = time.perf_counter() - t0
    if compact and run.flown:
        store.compact()
    res_df = store.read(campaigns=names)
    ref_df = store.read(reference=True, campaigns=names)
    run.results = _select(res_df, campaigns, hashes, reference=False)
    run.reference = _select(ref_df, campaigns, hashes, reference=True)
    return run


def _select(df, campaigns, hashes, *, reference):
    import pandas as pd

    parts = []
    for c in campaigns:
        methods = c.reference_methods() if reference else c.method_names()
        sel = df[(df["campaign"] == c.name) & (df["config_hash"] == hashes[c.name]) & df["method"].isin(methods)]
        parts.append(sel)
    out = pd.concat(parts, ignore_index=True) if parts else df.iloc[:0]
    return out.reset_index(drop=True)


def run_campaign(campaign, out, *, executor="local", workers=None, scheduler=None, progress=None, log=None,
                 reference: bool = False):
    """Fly a campaign (or several) into the results folder ``out`` and return its rows.

    Runs already stored (same campaign, method, run and configuration hash) are skipped, so rerunning
    an interrupted campaign completes it; rows of the same campaign name with another configuration
    are removed first (and ``log`` is told). Each row is written as it arrives.

    Parameters
    ----------
    campaign : Campaign or list of Campaign
    out : str or path
        The results folder (created; checked writable before any run starts).
    executor : {"local", "dask"} or executor object
        Local processes (``workers``; 1 runs in this process) or Dask (``scheduler`` address, or a
        `LocalCluster`), or any object with ``map(fn, tasks)``.
    workers : int, optional
        Number of workers (default ``os.cpu_count()``).
    progress : bool, optional
        Show a progress bar; default only when stderr is a terminal.
    reference : bool
        Also return the reference rows (method ``straight``) flown for the risk ratios.

    Returns
    -------
    pandas.DataFrame
        The campaign's result rows (``run_campaigns`` returns more detail).
    """
    import pandas as pd

    r = run_campaigns(campaign, out, executor=executor, workers=workers, scheduler=scheduler, progress=progress,
                      log=log)
    if reference and len(r.reference):
        return pd.concat([r.results, r.reference], ignore_index=True)
    return r.results
