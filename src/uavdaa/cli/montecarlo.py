"""Run a Monte-Carlo campaign on a scenario (intruder ring, noise repetitions, or a folder of encounters).

One row per (method, run) goes to the Parquet dataset DIR/results/; the unequipped reference runs
(``straight``) for the risk ratios go to DIR/.reference/, the summaries to DIR/_summary/, so that
``pyarrow.dataset.dataset(DIR)`` reads exactly the result rows. Rerunning the same command with the
same --out skips the finished runs.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path


def add_arguments(p):
    p.add_argument("scenario", help="built-in name, ring:N, a .json/.yaml file, or a folder of encounter files")
    kind = p.add_mutually_exclusive_group()
    kind.add_argument("--intruder-ring", type=int, metavar="N",
                      help="N runs: run k replaces the other vehicles by one intruder starting at angle 2 pi k / N "
                           "on a ring about the origin and flying to the opposite point (the paper's Table 2)")
    kind.add_argument("--runs", type=int, metavar="N", help="fly the scenario N times with fresh noise (default 10)")
    p.add_argument("--ring-radius", type=float, metavar="R", help="ring radius in m (default: the ownship's distance "
                                                                  "from the origin)")
    from uavdaa.cli.options import add_law_arguments, law_choices_help

    p.add_argument("--methods", default=None, help=f"comma-separated guidance laws of the ownship (default dgc; "
                                                    f"known: {law_choices_help()}; packages add more)")
    p.add_argument("--fleet", metavar="LAW", help="every guided vehicle of the scenario flies LAW (cooperative for "
                                                  "dgc-coop); the ownship's methods default to LAW")
    p.add_argument("--seed", type=int, default=0, help="root seed; run k's seed is spawned from it (default 0)")
    p.add_argument("--out", default="montecarlo-out", metavar="DIR", help="results folder (default montecarlo-out)")
    p.add_argument("--campaign", default="montecarlo", metavar="NAME", help="campaign name (default montecarlo)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a field of the scenario, e.g. parameters.sensor.sigma=20 (repeatable)")
    p.add_argument("--filter", choices=["lowpass", "lowpass-predict", "kalman", "none"], help="override the sensor filter")
    p.add_argument("--no-reference", action="store_true",
                   help="do not fly the unequipped reference (straight) for the risk ratios")
    add_executor_arguments(p)
    add_law_arguments(p)
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    from uavdaa.cli.progress import add_quiet

    add_quiet(p)


def add_executor_arguments(p):
    p.add_argument("--executor", choices=["local", "dask"], default="local",
                   help="local processes (default) or Dask (pip install 'uavdaa[dask]')")
    p.add_argument("--workers", type=int, metavar="N", help="worker processes (default: the number of CPUs; 1 runs "
                                                            "in this process)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="with --executor dask: an existing cluster (tcp://host:8786); "
                                                          "default a local cluster")


def check_executor_arguments(args):
    from uavdaa.cli.main import UserError

    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers: must be at least 1, got {args.workers}")
    if args.scheduler and args.executor != "dask":
        raise UserError("--scheduler: only with --executor dask")
    if args.executor == "dask":
        try:
            import uavdaa.experiments.dask_executor  # noqa: F401
        except ImportError as e:
            raise UserError(f"--executor dask: {e}") from None


def _log(msg):
    print(msg, file=sys.stderr)


def main(args):
    from uavdaa.cli.main import UserError
    from uavdaa.experiments import campaign as C
    from uavdaa.experiments.executors import ExecutorError
    from uavdaa.experiments.store import SUMMARY_DIR, StoreError
    from uavdaa.files import atomic_write_text
    from uavdaa.experiments.summary import campaign_markdown, campaign_summary

    check_executor_arguments(args)
    if args.seed < 0:
        raise UserError(f"--seed: must be non-negative, got {args.seed}")
    overrides = list(args.overrides)
    if args.fleet:
        from uavdaa.cli.run import fleet_override_list

        if Path(args.scenario).is_dir():
            raise UserError(f"--fleet: {args.scenario} is a folder of encounters; give one scenario")
        overrides = fleet_override_list(args.scenario, args.fleet) + overrides
    method_text = args.methods if args.methods is not None else (args.fleet or "dgc")
    methods = tuple(m.strip() for m in method_text.split(",") if m.strip())
    if not methods:
        raise UserError("--methods: give at least one method, e.g. --methods dgc,apf")
    from uavdaa.errors import as_validation_error
    from uavdaa.guidance.registry import law_class

    for m in methods:
        with as_validation_error():  # an unknown name is the user's: one line, exit 2
            law_class(m)
    if args.ring_radius is not None and args.intruder_ring is None:
        raise UserError("--ring-radius: only with --intruder-ring")
    common = dict(methods=methods, seed=args.seed, name=args.campaign, overrides=overrides, filter=args.filter,
                  reference=None if args.no_reference else C.REFERENCE_METHOD)
    if Path(args.scenario).is_dir():
        if args.intruder_ring is not None or args.runs is not None:
            raise UserError(f"{args.scenario}: a folder is an encounter set (one run per file); "
                            "--intruder-ring and --runs do not apply")
        camp = C.encounter_set_campaign(args.scenario, **common)
    elif args.intruder_ring is not None:
        camp = C.intruder_ring_campaign(args.scenario, args.intruder_ring, radius=args.ring_radius, **common)
    else:
        camp = C.repeat_campaign(args.scenario, args.runs if args.runs is not None else 10, **common)
    from dataclasses import replace

    from uavdaa.cli.options import check_law_params, parse_law_params
    from uavdaa.scenario.model import scenario_from_dict

    law_params = parse_law_params(args.law_params)
    check_law_params(law_params, scenario_from_dict(camp.runs[0].scenario).parameters)
    camp = replace(camp, engine=args.engine, law_params=law_params)
    if args.engine == "fleet":
        from uavdaa.sim.fleet import fleet_unsupported

        sc0 = scenario_from_dict(camp.runs[0].scenario)
        for m in methods:
            why = fleet_unsupported(sc0, method=m, filter=args.filter, fleet_law_overrides=law_params or None)
            if why is not None:
                raise UserError(f"--engine fleet: cannot fly {why}; use --engine step or auto")
    try:
        run = C.run_campaigns(camp, args.out, executor=args.executor, workers=args.workers, scheduler=args.scheduler,
                              log=None if args.quiet else _log, progress=False if args.quiet else None)
    except (StoreError, ExecutorError) as e:
        raise UserError(str(e)) from None
    s = campaign_summary(run.results, run.reference, campaign=camp.name)
    s.update(kind=camp.kind, about=camp.about, runs=camp.n_runs, config_hash=camp.config_hash(), seed=args.seed,
             flown=run.flown, reused=run.skipped, failed=run.failed, wall_time_s=round(run.wall_time_s, 2))
    sdir = Path(args.out) / SUMMARY_DIR
    try:
        atomic_write_text(sdir / "summary.json", json.dumps(s, indent=2) + "\n")
        atomic_write_text(sdir / "risk_ratios.json", json.dumps(s["risk_ratios"], indent=2) + "\n")
        atomic_write_text(sdir / "summary.md", campaign_markdown(s, title=f"Campaign {camp.name}", about=camp.about))
    except OSError as e:
        raise UserError(f"{sdir}: cannot write the summary: {e.strerror or e}") from None
    if args.json:
        print(json.dumps(s))
        return 0
    print(f"{camp.name}: {camp.about}; methods {', '.join(methods)}")
    print(f"  {run.flown} runs flown, {run.skipped} reused, {run.failed} failed, {run.wall_time_s:.1f} s")
    for m, d in s["methods"].items():
        md, ft = d["min_distance_m"], d["flight_time_s"]
        adj = md["adjacent"]
        fadj = ft["adjacent"]
        print(f"  {m.upper():8s} min distance {_r(adj)} m (min {_n(md['min'])}), flight time {_r(fadj, 1)} s, "
              f"LoS {d['losses_of_separation']}, NMAC {d['nmacs']}, left out {len(d['left_out_initial_separation_lost'])}, "
              f"failed {d['failed']}")
    for r in s["risk_ratios"]:
        if r["event"] in ("loss_of_separation", "nmac"):
            print(f"  risk ratio {r['method'].upper()} {r['event']}: {_n(r['risk_ratio'], 3)} "
                  f"[{_n(r['ci_low'], 3)}, {_n(r['ci_high'], 3) if r['ci_high'] is not None or r['ci_low'] is None else 'inf'}] "
                  f"{r.get('interval') or ''} (induced {r['induced']}, resolved {r['resolved']})")
    print(f"  results: {Path(args.out) / 'results'}; summary: {sdir / 'summary.md'}; "
          f"the HTML report: uavdaa report {args.out}")
    return 0


def _n(v, nd=2):
    return "-" if v is None else f"{v:.{nd}f}"


def _r(pair, nd=2):
    return f"{_n(pair[0], nd)} to {_n(pair[1], nd)}"
