"""Measure speed and memory: Pc, DGC decisions, fleet steps, the 100-scenario campaign, and BlueSky.

Each group of benchmarks runs in a subprocess of its own (its peak memory is its own); the table
goes to stdout, progress to stderr. See benchmarks/README.md and docs/performance.md.
"""
from __future__ import annotations


def add_arguments(p):
    p.add_argument("--json", metavar="FILE", help="write the full report as JSON to FILE ('-' for stdout)")
    p.add_argument("--quick", action="store_true",
                   help="fewer repetitions, no 10 000-UAV fleet, BlueSky at N = 9 only (a smoke run)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--bluesky", dest="bluesky", action="store_true", default=None,
                   help="require the BlueSky comparison (default: run it when bluesky-simulator is installed)")
    g.add_argument("--no-bluesky", dest="bluesky", action="store_false", help="skip the BlueSky comparison")
    p.add_argument("--only", metavar="GROUPS",
                   help="comma-separated groups: pc, decision, intruders, fleet-10, fleet-100, fleet-1000, "
                        "fleet-10000, fleet-congested, campaign, campaign-engine, bluesky, jsbsim")
    from uavdaa.cli.progress import add_quiet

    add_quiet(p)


def main(args):
    from uavdaa.bench import GROUPS, bluesky_version, run_all
    from uavdaa.cli.main import UserError

    groups = None
    if args.only:
        groups = [g.strip() for g in args.only.split(",") if g.strip()]
        bad = [g for g in groups if g not in GROUPS]
        if bad:
            raise UserError(f"--only: unknown group(s) {', '.join(bad)} (known: {', '.join(GROUPS)})")
    if args.bluesky and bluesky_version() is None:
        raise UserError("--bluesky: bluesky-simulator is not installed (pip install bluesky-simulator)")
    if args.json and args.json != "-":
        from uavdaa.files import check_writable

        check_writable(args.json)
    from uavdaa.cli.progress import wanted

    run_all(groups, quick=args.quick, bluesky=args.bluesky, json_path=args.json, progress=wanted(args))
    return 0
