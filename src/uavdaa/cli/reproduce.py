"""Run the paper's experiments (Table 2, Figs. 5-9) on the reference geometry and compare with the paper.

Writes in DIR: results/ (the Parquet dataset, one row per run), figures/, table2.json, risk_ratios.json,
summary.md and summary.json. Rerunning with the same --out reuses the finished runs.
"""
from __future__ import annotations

import sys


def add_arguments(p):
    from uavdaa.cli.montecarlo import add_executor_arguments

    p.add_argument("what", choices=["table2", "fig5", "fig6", "fig7", "fig8", "fig9", "all", "dense"],
                   help="the experiment (fig6 is table2's box plots), or all (the paper's); dense: the dense-traffic "
                        "benchmark of whole fleets (docs/algorithm.md, cooperative DGC)")
    p.add_argument("--out", default="out", metavar="DIR", help="output folder (default out/)")
    p.add_argument("--runs", type=int, metavar="N",
                   help="Table 2's number of intruders and Fig. 7's repetitions per sigma (default 100 and 12)")
    p.add_argument("--seed", type=int, default=0, help="root seed of every campaign (default 0)")
    p.add_argument("--engine", choices=["auto", "step"], default="auto",
                   help="'auto' (default) flies the runs that keep no decision records on the compiled fleet "
                        "stepper, 'step' flies every run in the readable loop (the same results, slower)")
    add_executor_arguments(p)
    g = p.add_argument_group("dense")
    g.add_argument("--quick", action="store_true", help="dense: the small fleets of the experiments file (for CI)")
    g.add_argument("--ring", metavar="N,N,...", help="dense: ring:N fleet sizes (default 10,50,100,200,500,1000)")
    g.add_argument("--density", metavar="D,D,...", help="dense: utm densities per km^2 (default 1,5,20,50)")
    g.add_argument("--utm-options", metavar="OPTS", help="dense: options of utm:DENSITY, e.g. size=2,window=60")
    g.add_argument("--laws", metavar="LAW,LAW,...", help="dense: the laws (default dgc,dgc-coop,orca,mvp,vo)")
    g.add_argument("--no-degraded", action="store_true",
                   help="dense: leave out the dgc-coop runs under degraded intent (20%% loss, 1 s latency)")
    g.add_argument("--ring-time-limit", type=float, metavar="S",
                   help="dense: cap the ring flights at S seconds (partial runs, for compute per step)")
    g.add_argument("--resume", action="store_true",
                   help="dense: keep the rows already in OUT/dense.json and fly only the missing runs; "
                        "invocations resuming into the same folder merge their rows")
    from uavdaa.cli.progress import add_quiet

    add_quiet(p)


def main(args):
    import time

    from uavdaa.cli.main import UserError
    from uavdaa.cli.montecarlo import check_executor_arguments
    from uavdaa.experiments.executors import ExecutorError
    from uavdaa.experiments.paper import reproduce
    from uavdaa.experiments.store import StoreError

    check_executor_arguments(args)
    if args.runs is not None and args.runs < 1:
        raise UserError(f"--runs: must be at least 1, got {args.runs}")
    if args.seed < 0:
        raise UserError(f"--seed: must be non-negative, got {args.seed}")
    t0 = time.perf_counter()
    if args.what == "dense":
        return _dense(args)
    try:
        s = reproduce(args.what, args.out, executor=args.executor, workers=args.workers, scheduler=args.scheduler,
                      runs=args.runs, seed=args.seed, progress=False if args.quiet else None,
                      log=None if args.quiet else (lambda m: print(m, file=sys.stderr)), engine=args.engine)
    except (StoreError, ExecutorError) as e:
        raise UserError(str(e)) from None
    ex = s["experiments"]
    t = s["timing"]
    print(f"reproduce {args.what}: {t['runs_flown']} runs flown, {t['runs_reused']} reused, {t['runs_failed']} failed, "
          f"{time.perf_counter() - t0:.1f} s")
    if "table2" in ex and "table2" in s["command"]["what"]:
        for m, d in ex["table2"]["ours"].items():
            if m == "note":
                continue
            p = ex["table2"]["paper"].get(m, {})
            print(f"  {m:4s} min distance {_r(d['min_distance_m'])} m (paper {_r(p.get('min_distance_m'))}), "
                  f"flight time {_r(d['flight_time_s'], 1)} s (paper {_r(p.get('flight_time_s'), 1)}), "
                  f"compute {_n(d['compute_s_per_scenario'], 3)} s (paper {_n(p.get('compute_s_per_scenario'), 1)})")
    if "fig9" in ex and "fig9" in s["command"]["what"]:
        g = ex["fig9"]["ours"]["growth"]
        print(f"  Fig. 9 compute growth (log-log slope ± standard error): fleet per step "
              f"{_slope(g['fleet_compute_per_step_s'])}, ownship per decision {_slope(g['ownship_compute_per_decision_s'])}")
    for n in s.get("notes", []):
        print(f"  note: {n}")
    from uavdaa.experiments.results import write_report

    report = write_report(args.out, progress=False if args.quiet else None)
    print(f"  summary: {args.out.rstrip('/')}/summary.md; report: {report}")
    return 0


def _list(text, kind, flag):
    from uavdaa.cli.main import UserError

    if text is None:
        return None
    try:
        return [kind(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UserError(f"{flag}: expected a comma-separated list, got {text!r}") from None


def _dense(args):
    from uavdaa.errors import as_validation_error
    from uavdaa.experiments.dense import check_lists, dense_benchmark

    rings = _list(args.ring, int, "--ring")
    densities = _list(args.density, float, "--density")
    laws = _list(args.laws, str, "--laws")
    with as_validation_error():
        check_lists(rings or (), densities or ())
        if laws:
            from uavdaa.guidance.registry import law_class

            for law in laws:
                law_class(law)
        s = dense_benchmark(args.out, rings=rings, densities=densities, laws=laws, seed=args.seed, quick=args.quick,
                            utm_options=args.utm_options, ring_time_limit=args.ring_time_limit,
                            degraded=not args.no_degraded, engine=args.engine, resume=args.resume,
                            log=None if args.quiet else (lambda m: print(m, file=sys.stderr)))
    from uavdaa.experiments.dense import dense_markdown

    print(dense_markdown(s), end="")
    print(f"  results: {args.out.rstrip('/')}/dense.json, dense.md")
    return 0


def _n(v, nd=2):
    return "-" if v is None else f"{v:.{nd}f}"


def _r(pair, nd=2):
    if not pair:
        return "-"
    return f"{_n(pair[0], nd)} to {_n(pair[1], nd)}"


def _slope(fit):
    se = fit.get("slope_se")
    return _n(fit.get("slope")) + ("" if se is None else f" ± {_n(se)}")
