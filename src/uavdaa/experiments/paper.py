"""The paper's experiments (Sections 4-5) on the reference geometry, and `reproduce`.

- Table 2 / Fig. 6: the intruder-ring campaign (`intruder_ring_campaign`) with N = 100 on the built-in
  ``paper`` scenario for DGC, APF and PSO; ranges are box-plot adjacent values.
- Fig. 5: the ``paper`` scenario (ring encounter `PAPER_RING_K`, chosen by `choose_paper_intruder`, the
  rule of docs/algorithm.md) flown once by each method at ``uavdaa run``'s seed; Fig. 8: the 9-UAV ring
  (`ring(9)`).
- Fig. 7: sensor sigma in 0, 10, ..., 100 m, DGC, tau from eq. (25) (the scenario's ``tau: null``): on the
  ``paper`` scenario itself, as in the paper (campaign ``fig7-single``), and beside it over the
  intruder-ring encounters (campaign ``fig7``).
- Fig. 9: 1 to 9 UAVs on the ring, fleet minimum separation and compute time against n.

The specification and the paper's published figures are in ``uavdaa/data/paper-experiments.json``.
"""
from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from uavdaa.errors import ValidationError

from uavdaa.experiments.campaign import (
    Campaign,
    RunSpec,
    _canonical,
    intruder_ring_campaign,
    run_campaigns,
    sweep_campaign,
)
from uavdaa.files import finite_or_none

EXPERIMENTS = ("table2", "fig5", "fig7", "fig8", "fig9")
# Default repetition counts. Table 2 keeps the paper's N = 100. Fig. 7 uses fewer repetitions per sigma
# than the paper's 100 so that `make demo` stays within its time budget on a 2-core machine
# (`--runs` raises it); the summary says so.
TABLE2_RUNS = 100
FIG7_REPETITIONS = 12
FIG9_REPETITIONS = 2
PAPER_METHODS = ("dgc", "apf", "pso")


def paper_experiments() -> dict:
    """The experiments file: the specification and the paper's Tables 1-2 (``paper-experiments.json``)."""
    return json.loads(resources.files("uavdaa").joinpath("data/paper-experiments.json").read_text())


def available_methods(methods=PAPER_METHODS):
    """The methods of ``methods`` whose guidance law exists in this installation."""
    from uavdaa.guidance.registry import law_class

    out = []
    for m in methods:
        try:
            law_class(m)
            out.append(m)
        except ValueError:
            pass
    return tuple(out)


# ---------------------------------------------------------------------- the campaigns
def table2_campaign(runs: int = TABLE2_RUNS, *, methods=PAPER_METHODS, seed: int = 0) -> Campaign:
    """Table 2 / Fig. 6: ``runs`` intruders on the ring of radius 693 m about the paper scenario."""
    spec = paper_experiments()["table_2_monte_carlo"]
    return intruder_ring_campaign("paper", runs, radius=float(spec["ring_radius"]), methods=tuple(methods),
                                  seed=seed, name="table2")


def _fig7_sigmas(sigmas):
    spec = paper_experiments()["figure_7_noise_sweep"]
    return [float(s) for s in (sigmas if sigmas is not None else spec["sigma_m"])]


def fig7_single_campaign(repetitions: int = FIG7_REPETITIONS, *, sigmas=None, seed: int = 0) -> Campaign:
    """Fig. 7 as the paper flies it: DGC on the ``paper`` scenario, ``repetitions`` noise draws per sigma, tau by eq. (25)."""
    sigmas = _fig7_sigmas(sigmas)
    c = sweep_campaign("paper", "parameters.sensor.sigma", sigmas, repetitions, column="sigma", methods=("dgc",),
                       seed=seed, name="fig7-single", overrides=["parameters.sensor.tau=null"])
    return Campaign(**{**c.__dict__, "about": f"DGC on the paper scenario, {repetitions} noise draws for each sensor "
                                              f"sigma in {sigmas} m (tau by eq. 25)"})


def fig7_campaign(repetitions: int = FIG7_REPETITIONS, *, sigmas=None, seed: int = 0) -> Campaign:
    """Fig. 7 over the ring: DGC for each sensor sigma, over ``repetitions`` encounters of the intruder ring, tau by eq. (25).

    The paper flies its Fig. 5 scenario 100 times per sigma (`fig7_single_campaign`). This sweep flies,
    beside it, the ring encounters of Table 2 (intruder k of ``repetitions`` starting at 2 pi k /
    repetitions), the same encounters at every sigma (paired), each with its own noise draw: many
    geometries rather than one.
    """
    ring = paper_experiments()["table_2_monte_carlo"]
    sigmas = _fig7_sigmas(sigmas)
    runs = []
    for sig in sigmas:
        c = intruder_ring_campaign("paper", repetitions, radius=float(ring["ring_radius"]), methods=("dgc",),
                                   seed=seed, name="fig7",
                                   overrides=[f"parameters.sensor.sigma={sig}", "parameters.sensor.tau=null"])
        for k, r in enumerate(c.runs):
            runs.append(RunSpec(r.scenario, {**r.params, "sigma": sig, "repetition": k}))
    return Campaign(name="fig7", runs=tuple(runs), methods=("dgc",), seed=seed, kind="sweep",
                    about=f"DGC over {repetitions} intruder-ring encounters for each sensor sigma in {sigmas} m "
                          "(tau by eq. 25)")


def fig9_campaign(sizes=None, repetitions: int = FIG9_REPETITIONS, *, seed: int = 0) -> Campaign:
    """Fig. 9: n UAVs on the paper's ring (n = 1: the ownship alone), all DGC, ``repetitions`` runs each."""
    from uavdaa.scenario.builtin import ring

    sizes = list(sizes if sizes is not None else paper_experiments()["figure_9_fleet"]["vehicles"])
    specs = []
    for n in sizes:
        d = _canonical(ring(int(n)), where=f"ring({n})")
        for r in range(int(repetitions)):
            specs.append(RunSpec(d, {"n_vehicles": int(n), "repetition": r}))
    return Campaign(name="fig9", runs=tuple(specs), methods=("dgc",), seed=seed, kind="fleet",
                    about=f"1 to {max(sizes)} UAVs on the ring, {repetitions} runs each")


def fig5_campaign(*, methods=PAPER_METHODS, seed: int = 0) -> Campaign:
    """Fig. 5: the paper scenario flown once by each method at sensor seed ``seed`` (results kept for the figures).

    The run flies ``seed`` itself (not a seed spawned from it), so it is ``uavdaa run paper --method M
    --seed SEED``: the flight the README's table and `choose_paper_intruder` measure.
    """
    from uavdaa.scenario.io import load_scenario

    d = _canonical(load_scenario("paper").to_dict())
    return Campaign(name="fig5", runs=(RunSpec(d, {}),), methods=tuple(methods), seed=seed, reference=None,
                    kind="single", keep_results=True, fixed_seeds=(int(seed),),
                    about=f"the paper scenario, one run per method at seed {int(seed)}")


def fig8_campaign(*, seed: int = 0) -> Campaign:
    """Fig. 8: the 9-UAV ring flown once with DGC (result kept for the figure)."""
    from uavdaa.scenario.builtin import ring

    return Campaign(name="fig8", runs=(RunSpec(_canonical(ring(9)), {"n_vehicles": 9}),), methods=("dgc",),
                    seed=seed, reference=None, kind="single", keep_results=True, about="ring(9), one DGC run")


# ---------------------------------------------------------------------- analyses
def _ok(df):
    return df[df["status"] == "ok"]


def _safety_rows(df):
    """Rows counted in the safety statistics: flown, and separation not already lost at t = 0."""
    ok = _ok(df)
    return ok[~ok["initial_separation_lost"].fillna(False).astype(bool)]


def table2(df) -> dict:
    """Table 2 from the table2 campaign's rows, shaped like ``paper_table_2`` (uppercase method keys).

    Per method: ``min_distance_m`` and ``flight_time_s`` as [lower adjacent, upper adjacent],
    ``compute_s_per_scenario`` (mean guidance compute time of the ownship per run), and the details:
    ``min_distance`` / ``flight_time`` summaries (true min and max, mean, std, 95% bootstrap interval of
    the mean, quartiles), ``runs``, ``runs_used``, ``left_out_initial_separation_lost`` (run indices),
    ``failed`` (run indices), ``arrived``, ``losses_of_separation``, ``wall_s_per_scenario``.
    """
    from uavdaa.experiments.stats import adjacent_values, describe

    out = {}
    for method in sorted(set(df["method"]), key=lambda m: (PAPER_METHODS + (m,)).index(m)):
        mdf = df[df["method"] == method]
        ok = _ok(mdf)
        safe = _safety_rows(mdf)
        lost0 = ok[ok["initial_separation_lost"].fillna(False).astype(bool)]
        md, ft = safe["min_separation_m"].to_numpy(float), safe["flight_time_s"].to_numpy(float)
        out[method.upper()] = {
            "min_distance_m": _list(adjacent_values(md)),
            "flight_time_s": _list(adjacent_values(ft)),
            "compute_s_per_scenario": _num(ok["compute_time_s"].mean()) if len(ok) else None,
            "min_distance": describe(md),
            "flight_time": describe(ft),
            "runs": int(len(mdf)),
            "runs_used": int(len(safe)),
            "left_out_initial_separation_lost": sorted(int(r) for r in lost0["run"]),
            "failed": sorted(int(r) for r in mdf[mdf["status"] != "ok"]["run"]),
            "arrived": int(safe["arrived"].fillna(False).astype(bool).sum()),
            "losses_of_separation": int(np.sum(md < safe["R0_m"].to_numpy(float))),
            "wall_s_per_scenario": _num(ok["wall_time_s"].mean()) if len(ok) else None,
        }
    out["note"] = ("ranges are box-plot adjacent values (whisker ends, Tukey's 1.5 IQR rule); runs whose separation "
                   "was already lost at t = 0 are left out of the distance and time statistics; compute_s_per_scenario "
                   "is the ownship's guidance compute time per run (Python/Numba on this machine)")
    return out


_num = finite_or_none


def _list(t):
    return [_num(v) for v in t]


def fig7_table(df) -> list:
    """Per sigma: runs, mean and std of min distance and flight time, lower adjacent min distance."""
    from uavdaa.experiments.stats import adjacent_values

    rows = []
    safe = _safety_rows(df)
    for sigma, g in sorted(safe.groupby("sigma"), key=lambda kv: kv[0]):
        md, ft = g["min_separation_m"].to_numpy(float), g["flight_time_s"].to_numpy(float)
        rows.append({"sigma_m": float(sigma), "runs": int(len(g)),
                     "min_distance_mean": _num(md.mean()), "min_distance_std": _num(md.std(ddof=1)) if len(md) > 1 else None,
                     "min_distance_min": _num(md.min()), "min_distance_lower_adjacent": _num(adjacent_values(md)[0]),
                     "flight_time_mean": _num(ft.mean()), "flight_time_std": _num(ft.std(ddof=1)) if len(ft) > 1 else None,
                     "losses_of_separation": int(np.sum(md < g["R0_m"].to_numpy(float))),
                     "left_out": int(len(df[df["sigma"] == sigma]) - len(g))})
    return rows


def fig9_table(df) -> dict:
    """Per fleet size: fleet minimum separation, compute times; and the fitted growth of compute time.

    ``growth`` holds, per compute-time measure, `~uavdaa.experiments.stats.loglog_slope` over every run
    (slope with its standard error and 95% t interval), so "at most linear" can be read against the
    interval rather than two point estimates.
    """
    from uavdaa.experiments.stats import loglog_slope

    ok = _ok(df)
    rows = []
    for n, g in sorted(ok.groupby("n_vehicles"), key=lambda kv: kv[0]):
        per_decision = (g["compute_time_s"] / g["decisions"].where(g["decisions"] > 0)).to_numpy(float)
        fleet_per_step = (g["fleet_compute_time_s"] / g["steps"].where(g["steps"] > 0)).to_numpy(float)
        rows.append({"n_vehicles": int(n), "runs": int(len(g)),
                     "fleet_min_separation_m": _num(g["fleet_min_separation_m"].min()),
                     "fleet_min_separation_vehicles_m": _num(g["fleet_min_separation_vehicles_m"].min()),
                     "fleet_min_separation_obstacles_m": _num(g["fleet_min_separation_obstacles_m"].min()),
                     "fleet_compute_time_s": _num(g["fleet_compute_time_s"].mean()),
                     "ownship_compute_time_s": _num(g["compute_time_s"].mean()),
                     "ownship_compute_per_decision_s": _num(np.nanmean(per_decision)),
                     "fleet_compute_per_step_s": _num(np.nanmean(fleet_per_step)),
                     "fleet_arrived": int(g["fleet_arrived"].fillna(False).astype(bool).sum()),
                     "flight_time_s": _num(g["flight_time_s"].mean())})
    # the fits take every run, not the means per n, so that the repetitions' spread enters the slope's error
    ns = ok["n_vehicles"].to_numpy(float)
    growth = {
        "fleet_compute_time_s": loglog_slope(ns, ok["fleet_compute_time_s"].to_numpy(float)),
        "ownship_compute_per_decision_s": loglog_slope(
            ns, (ok["compute_time_s"] / ok["decisions"].where(ok["decisions"] > 0)).to_numpy(float)),
        "fleet_compute_per_step_s": loglog_slope(
            ns, (ok["fleet_compute_time_s"] / ok["steps"].where(ok["steps"] > 0)).to_numpy(float)),
    }
    return {"rows": rows, "growth": growth}


def initial_turn(result, *, threshold_deg: float = 5.0):
    """'left' or 'right': the ownship's first heading change beyond ``threshold_deg``, or None."""
    h = result.headings[:, 0]
    h = h[np.isfinite(h)]
    if h.size < 2:
        return None
    d = np.degrees(np.unwrap(h) - h[0])
    big = np.flatnonzero(np.abs(d) > threshold_deg)
    if big.size == 0:
        return None
    return "left" if d[big[0]] > 0 else "right"


def fig5_table(results: dict) -> dict:
    out = {}
    for method, res in results.items():
        m = res.metrics()
        out[method.upper()] = {"min_separation_m": _num(m["min_separation_m"]), "flight_time_s": _num(m["flight_time_s"]),
                               "arrived": m["arrived"], "path_length_m": _num(m["path_length_m"]),
                               "initial_turn": initial_turn(res), "compute_time_s": _num(m["compute_time_s"])}
    return out


def fig8_table(result) -> dict:
    P = result.positions
    n = P.shape[1]
    R0 = result.scenario.parameters.R0
    pair_min = []
    for i in range(n):
        for j in range(i + 1, n):
            d = np.hypot(*(P[:, i] - P[:, j]).T)
            pair_min.append(float(np.nanmin(d)) if np.any(np.isfinite(d)) else math.inf)
    m = result.metrics()
    return {"vehicles": n, "pairs": len(pair_min), "pairs_above_R0": int(sum(d >= R0 for d in pair_min)),
            "min_pair_distance_m": _num(min(pair_min)) if pair_min else None,
            "fleet_min_separation_m": _num(m["fleet_min_separation_m"]),
            "fleet_min_separation_obstacles_m": _num(m["fleet_min_separation_obstacles_m"]),
            "fleet_arrived": m["fleet_arrived"], "flight_time_s": _num(m["flight_time_s"])}


# ---------------------------------------------------------------------- the single scenario's intruder
# The clauses of the rule of docs/algorithm.md ("The single scenario"), in their order of priority: the paper's
# description of its Fig. 5 (Section 4.2), read on the Table 2 ring.
PAPER_CLAUSES = (
    ("separated_at_start", "separation is not already lost at t = 0 (Table 2 leaves such runs out)"),
    ("straight_conflict", "flown straight, the ownship comes within R0 of the intruder (the 'inevitable collision')"),
    ("ownship_path_crosses_obstacles", "the ownship's straight path, start to goal, crosses an obstacle"),
    ("intruder_path_crosses_obstacles", "the intruder's straight path crosses an obstacle (it goes through them)"),
    ("dgc_turns_right", "DGC's first turn is to the right"),
    ("pso_turns_left", "PSO's first turn is to the left"),
)


@dataclass(frozen=True)
class EncounterCheck:
    """One ring encounter against `PAPER_CLAUSES`, checked in order up to the first that fails.

    ``passed`` are the clauses met (a prefix of `PAPER_CLAUSES`), ``failed`` the first one not met (None
    when all are), ``figures`` what was measured: ``start_separation_m``, ``straight_min_vehicles_m``,
    ``dgc_first_turn``, ``pso_first_turn`` (as far as the check got).
    """

    k: int
    passed: tuple
    failed: str | None
    figures: dict

    def reason(self) -> str:
        f = self.figures
        bits = [f"k = {self.k}"]
        if "straight_min_vehicles_m" in f:
            bits.append(f"straight closest approach {f['straight_min_vehicles_m']:.1f} m")
        for key in ("dgc_first_turn", "pso_first_turn"):
            if key in f:
                bits.append(f"{key[:3].upper()} first turn {f[key]}")
        tail = "meets every clause" if self.failed is None else f"fails {self.failed}"
        return ", ".join(bits) + f": {tail}"


@dataclass(frozen=True)
class IntruderChoice:
    """The chosen ring encounter (``k`` of ``n``), whether it meets every clause, and every encounter's check."""

    k: int
    n: int
    seed: int
    all_clauses_met: bool
    checks: tuple

    def check(self, k: int) -> EncounterCheck:
        return next(c for c in self.checks if c.k == k)

    def reasons(self) -> list:
        """Why ``k``: one line on the choice, then one line per encounter that got furthest."""
        best = max(len(c.passed) for c in self.checks)
        lines = [f"chosen k = {self.k} of {self.n} (seed {self.seed}): "
                 + ("it meets every clause" if self.all_clauses_met else
                    f"no encounter meets every clause; it meets the first {best} "
                    f"({', '.join(n for n, _ in PAPER_CLAUSES[:best])}) and fails {self.check(self.k).failed}")
                 + "; ties go to the smallest straight closest approach, then the smallest k"]
        lines += [c.reason() for c in self.checks if len(c.passed) == best]
        return lines

    def to_dict(self) -> dict:
        return {"k": self.k, "n": self.n, "seed": self.seed, "all_clauses_met": self.all_clauses_met,
                "clauses": [{"name": n, "text": t} for n, t in PAPER_CLAUSES], "reasons": self.reasons(),
                "checks": [{"k": c.k, "passed": list(c.passed), "failed": c.failed, "figures": c.figures}
                           for c in self.checks]}


def check_encounter(scenario, k: int, *, seed: int = 0, fly=None) -> EncounterCheck:
    """Check ring encounter ``k`` (a scenario dict: ownship first, intruder second) against `PAPER_CLAUSES`.

    ``fly(scenario, method, seed)`` returns a `SimResult` (default `uavdaa.sim.simulate`); the clauses
    are checked in order and the check stops at the first that fails (so PSO is flown only for the
    encounters that pass every earlier clause).
    """
    from uavdaa.geometry.polygon import segment_crosses_polygon
    from uavdaa.scenario.model import scenario_from_dict

    if fly is None:
        from uavdaa.sim import simulate

        def fly(sc, method, s):
            return simulate(sc, method=method, seed=s)

    starts = [v["start"] for v in scenario["vehicles"][:2]] if isinstance(scenario, dict) else \
        [v.start for v in scenario.vehicles[:2]]
    figures = {"start_separation_m": float(np.hypot(*(np.asarray(starts[0], float) - np.asarray(starts[1], float))))}
    R0 = (scenario_from_dict(dict(scenario, vehicles=scenario["vehicles"][:1])).parameters.R0
          if isinstance(scenario, dict) else scenario.parameters.R0)
    if not figures["start_separation_m"] >= R0:  # not flown (a start on the ownship's is not even a valid scenario)
        return EncounterCheck(int(k), (), PAPER_CLAUSES[0][0], figures)
    sc = scenario_from_dict(scenario, where=f"ring encounter {k}") if isinstance(scenario, dict) else scenario
    own, intr = sc.vehicles[0], sc.vehicles[1]
    passed = []

    def crosses(v):
        return any(segment_crosses_polygon(v.start, v.goal, o.vertices) for o in sc.obstacles)

    def straight():
        m = fly(sc, "straight", seed).metrics()
        figures["straight_min_vehicles_m"] = float(m["min_separation_vehicles_m"])
        return figures["straight_min_vehicles_m"] < R0

    def turn(method, want):
        def test():
            t = initial_turn(fly(sc, method, seed))
            figures[f"{method}_first_turn"] = t
            return t == want
        return test

    tests = {"separated_at_start": lambda: figures["start_separation_m"] >= R0,
             "straight_conflict": straight,
             "ownship_path_crosses_obstacles": lambda: crosses(own),
             "intruder_path_crosses_obstacles": lambda: crosses(intr),
             "dgc_turns_right": turn("dgc", "right"),
             "pso_turns_left": turn("pso", "left")}
    for name, _ in PAPER_CLAUSES:
        if not tests[name]():
            return EncounterCheck(int(k), tuple(passed), name, figures)
        passed.append(name)
    return EncounterCheck(int(k), tuple(passed), None, figures)


def choose_paper_intruder(n: int | None = None, *, ks=None, seed: int = 0, fly=None, progress=None) -> IntruderChoice:
    """Choose the single scenario's intruder from the Table 2 ring by the rule of docs/algorithm.md.

    Every encounter k of ``ks`` (default all ``n``; `uavdaa.scenario.builtin.paper_ring_encounter`) is
    checked against `PAPER_CLAUSES` in order (`check_encounter`, at sensor seed ``seed``). The choice is
    the encounter that meets the most clauses in that order (every clause, when one does); ties go to
    the smallest closest approach of the straight flight (the most certain collision), then the
    smallest k.

    Returns
    -------
    IntruderChoice
        ``k``, whether it meets every clause, and each encounter's `EncounterCheck` (the reasons).
    """
    from uavdaa.scenario.builtin import RING_RUNS, paper_ring_encounter

    n = RING_RUNS if n is None else int(n)
    ks = range(n) if ks is None else [int(k) for k in ks]
    checks = []
    for k in ks:
        checks.append(check_encounter(paper_ring_encounter(k, n), k, seed=seed, fly=fly))
        if progress:
            progress(checks[-1])
    if not checks:
        raise ValueError("choose_paper_intruder: no encounters to check")
    best = min(checks, key=lambda c: (-len(c.passed), c.figures.get("straight_min_vehicles_m", math.inf), c.k))
    return IntruderChoice(k=best.k, n=n, seed=int(seed), all_clauses_met=best.failed is None, checks=tuple(checks))


# ---------------------------------------------------------------------- reproduce
def _parse_what(what):
    if isinstance(what, str):
        what = [what]
    out = []
    for w in what:
        w = {"fig6": "table2", "table-2": "table2"}.get(w, w)
        if w == "all":
            out.extend(EXPERIMENTS)
        elif w in EXPERIMENTS:
            out.append(w)
        else:
            raise ValidationError(f"reproduce: unknown experiment {w!r} (known: {', '.join(EXPERIMENTS)}, fig6, all)")
    return [e for e in EXPERIMENTS if e in out]


def reproduce(what="all", out="out", *, executor="local", workers=None, scheduler=None, runs=None, seed: int = 0,
              progress=None, log=None, engine: str = "auto") -> dict:
    """Run the paper's experiments and write results, figures, table2.json, risk_ratios.json and the summary.

    Parameters
    ----------
    what : str or list of str
        ``"table2"`` (with Fig. 6), ``"fig5"``, ``"fig7"``, ``"fig8"``, ``"fig9"`` or ``"all"``.
    out : str or path
        The output folder: ``results/`` (the Parquet dataset), ``figures/``, ``summary.md``,
        ``summary.json``, ``table2.json``, ``risk_ratios.json``.
    executor, workers, scheduler
        As for `run_campaign`.
    runs : int, optional
        Table 2's number of intruders and Fig. 7's repetitions per sigma (default 100 and
        `FIG7_REPETITIONS`).
    seed : int
        Root seed of every campaign.
    engine : {'auto', 'step', 'fleet'}
        The campaigns' engine (`Campaign.engine`): 'auto' flies the runs that keep no decision
        records (DGC, APF and PSO, the figures' single runs aside) on the compiled fleet stepper.

    Returns
    -------
    dict
        The summary (what ``summary.json`` holds).
    """
    from uavdaa.experiments.risk import records, risk_ratios
    from uavdaa.files import atomic_write_text
    from uavdaa.experiments.summary import merge_summary, summary_markdown

    exps = _parse_what(what)
    log = log or (lambda msg: None)
    out = Path(out)
    if runs is not None and int(runs) < 1:
        raise ValidationError(f"--runs: must be at least 1, got {runs}")
    methods = available_methods(PAPER_METHODS)
    missing = [m for m in PAPER_METHODS if m not in methods]
    notes = []
    if missing:
        notes.append(f"not available in this installation, left out: {', '.join(m.upper() for m in missing)}")
        log(f"reproduce: {notes[-1]}")
    n2 = int(runs) if runs is not None else TABLE2_RUNS
    r7 = int(runs) if runs is not None else FIG7_REPETITIONS
    campaigns = []
    if "fig5" in exps:
        campaigns.append(fig5_campaign(methods=methods, seed=seed))
    if "fig8" in exps:
        campaigns.append(fig8_campaign(seed=seed))
    if "table2" in exps:
        campaigns.append(table2_campaign(n2, methods=methods, seed=seed))
    if "fig7" in exps:
        campaigns.append(fig7_single_campaign(r7, seed=seed))
        campaigns.append(fig7_campaign(r7, seed=seed))
    if "fig9" in exps:
        campaigns.append(fig9_campaign(seed=seed))
    from dataclasses import replace

    campaigns = [replace(c, engine=engine) for c in campaigns]
    t0 = time.perf_counter()
    run = run_campaigns(campaigns, out, executor=executor, workers=workers, scheduler=scheduler,
                        progress=progress, log=log, compact=True)
    flight_wall = time.perf_counter() - t0
    from uavdaa.viz import campaign_figures as cf

    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    res, ref = run.results, run.reference
    spec = paper_experiments()
    jobs = []  # the figures, drawn together at the end (in parallel: `_draw_all`)

    def draw(fn, *args, **kwargs):
        jobs.append((fn, args, kwargs))

    sections = {}
    figures = {}
    risk = {}

    def rr(name, by=None):
        sel = res[res["campaign"] == name]
        rsel = ref[ref["campaign"] == name]
        if not len(sel):
            return []
        t = risk_ratios(sel, rsel, by=by)
        return records(t)

    if "fig5" in exps:
        sims = {m: run.sim_results[("fig5", m, 0)] for m in methods if ("fig5", m, 0) in run.sim_results}
        from uavdaa.viz.figures import plot_run

        for m, r in sims.items():
            p = figdir / f"fig5-{m}.png"
            draw(plot_run, r, p, title=f"(a) Trajectories: {m.upper()}", svg=True)
            figures[f"fig5-{m}"] = str(p.relative_to(out))
        if sims:
            p = figdir / "fig5-overlay.png"
            draw(cf.plot_fig5_overlay, sims, p)
            figures["fig5-overlay"] = str(p.relative_to(out))
        sections["fig5"] = {"ours": fig5_table(sims), "paper": {
            "claim": "DGC, APF and PSO all detour the obstacles to avoid the intruder; DGC turns right at first, PSO "
                     "left; PSO has the shortest flight time (it knows the intruder's future), DGC the second; APF "
                     "detours most; DGC keeps R0 = 50 m to every obstacle."}}
    if "fig8" in exps and ("fig8", "dgc", 0) in run.sim_results:
        from uavdaa.viz.figures import plot_run

        r = run.sim_results[("fig8", "dgc", 0)]
        p = figdir / "fig8-ring9.png"
        draw(plot_run, r, p, svg=True)
        figures["fig8"] = str(p.relative_to(out))
        sections["fig8"] = {"ours": fig8_table(r), "paper": {
            "claim": "9 UAVs on the ring all reach their opposite points; all 36 pairwise distances stay above R0."}}
    if "table2" in exps:
        t2df = res[res["campaign"] == "table2"]
        t2 = table2(t2df)
        atomic_write_text(out / "table2.json", json.dumps(t2, indent=2) + "\n")
        p = figdir / "fig6-boxplots.png"
        draw(cf.plot_fig6, t2df, p)
        figures["fig6"] = str(p.relative_to(out))
        dgc = t2.get("DGC", {})
        lo = (dgc.get("min_distance_m") or [None])[0]
        sections["table2"] = {
            "runs": n2, "methods": [m.upper() for m in methods], "ours": t2,
            "paper": {k: v for k, v in spec["paper_table_2"].items()},
            "checks": {"dgc_lower_adjacent_min_distance_at_least_49_m": (lo is not None and lo >= 49.0)},
        }
        risk["table2"] = rr("table2")
    if "fig7" in exps:
        f7df = res[res["campaign"] == "fig7-single"]
        f7ring = res[res["campaign"] == "fig7"]
        p = figdir / "fig7-noise.png"
        draw(cf.plot_fig7, f7df, p, title="the paper scenario")
        figures["fig7"] = str(p.relative_to(out))
        p = figdir / "fig7-noise-ring.png"
        draw(cf.plot_fig7, f7ring, p, title=f"{r7} ring encounters")
        figures["fig7-ring"] = str(p.relative_to(out))
        sections["fig7"] = {
            "repetitions": r7, "paper_repetitions": spec["figure_7_noise_sweep"]["repetitions"],
            "ours": fig7_table(f7df),
            "ring": fig7_table(f7ring),
            "paper": {"claim": "the minimum distance of 50 m is well guaranteed up to sigma of about 80 m, and the "
                               "flight time (the detour) stays nearly constant as the noise grows."},
            "scenario_note": ("'ours' flies the paper scenario itself (the Fig. 5 conflict), as the paper does, with "
                              "fresh noise for every run; 'ring' flies the intruder-ring encounters of Table 2 beside it "
                              "(the same encounters at every sigma)"),
        }
        if r7 < spec["figure_7_noise_sweep"]["repetitions"]:
            sections["fig7"]["note"] = (f"{r7} repetitions per sigma instead of the paper's "
                                        f"{spec['figure_7_noise_sweep']['repetitions']} (the default keeps `make demo` "
                                        "short; `uavdaa reproduce fig7 --runs 100` flies 100 encounters per sigma)")
        from uavdaa.scenario.io import load_scenario

        rrc = load_scenario("paper").parameters.recognition_range_intruder
        dv = _safety_rows(f7df)["min_separation_vehicles_m"].to_numpy(float) if len(f7df) else np.array([])
        if dv.size and np.nanmin(dv) > rrc:
            sections["fig7"]["geometry_note"] = (
                f"on this geometry the DGC ownship's route never brings the intruder within its recognition range "
                f"(closest {np.nanmin(dv):.0f} m > R_RC,i = {rrc:g} m), so the noise on the intruder's position "
                "cannot change the flight: the curves are flat")
        risk["fig7"] = rr("fig7-single", by=["sigma"])
        risk["fig7-ring"] = rr("fig7", by=["sigma"])
    if "fig9" in exps:
        f9df = res[res["campaign"] == "fig9"]
        p = figdir / "fig9-fleet-size.png"
        f9 = fig9_table(f9df)
        draw(cf.plot_fig9, f9, p, R0=float(f9df["R0_m"].dropna().iloc[0]) if f9df["R0_m"].notna().any() else 50.0)
        figures["fig9"] = str(p.relative_to(out))
        sections["fig9"] = {"repetitions": FIG9_REPETITIONS, "ours": f9, "paper": {
            "claim": "the separation stays above R0 for 1 to 9 UAVs, and the computation grows linearly with the number "
                     "of UAVs."}}
        risk["fig9"] = rr("fig9", by=["n_vehicles"])
    _draw_all(jobs, workers if executor == "local" else None)
    if risk:
        old = {}
        rp = out / "risk_ratios.json"
        if rp.exists():
            try:
                old = json.loads(rp.read_text())
            except (OSError, ValueError):
                old = {}
        old.update(risk)
        atomic_write_text(rp, json.dumps(old, indent=2) + "\n")
    total_wall = time.perf_counter() - t0
    summary = {
        "uavdaa": _version(),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(), "python": platform.python_version()},
        "command": {"what": exps, "runs": runs, "seed": seed, "executor": run.executor or str(executor),
                    "workers": workers},
        "timing": {"flight_wall_s": round(flight_wall, 2), "total_wall_s": round(total_wall, 2), "runs_flown": run.flown,
                   "runs_reused": run.skipped, "runs_failed": run.failed},
        "experiments": sections,
        "figures": figures,
        "risk_ratios": risk,
        "notes": notes,
    }
    summary = merge_summary(out / "summary.json", summary)
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    atomic_write_text(out / "summary.md", summary_markdown(summary))
    return summary


def _draw_one(job):
    fn, args, kwargs = job
    fn(*args, **kwargs)


def _draw_all(jobs, workers=None):
    """Draw the figures (each writes its own file), on up to ``workers`` forked processes (all CPUs by
    default; 1 draws here), since matplotlib's rendering takes a large share of `make demo`."""
    n = min(len(jobs), int(workers or os.cpu_count() or 1))
    if n <= 1 or not sys.platform.startswith("linux"):
        for job in jobs:
            _draw_one(job)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(max_workers=n, mp_context=multiprocessing.get_context("fork")) as ex:
        list(ex.map(_draw_one, jobs))


def _version():
    try:
        from uavdaa import __version__

        return __version__
    except ImportError:  # pragma: no cover
        return None
