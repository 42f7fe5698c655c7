"""Fly one scenario (a built-in name or a file) and print its metrics."""
from __future__ import annotations

import json


LARGE_FLEET = 50  # vehicles; above it the run shows a progress bar (on a terminal, without --quiet)


def add_arguments(p):
    p.add_argument("scenario", help="built-in name (see 'uavdaa scenarios'), ring:N, or a .json/.yaml file")
    from uavdaa.cli.options import add_law_arguments, law_choices_help

    p.add_argument("--method", help=f"guidance law of the ownship ({law_choices_help()}; packages add more)")
    p.add_argument("--fleet", metavar="LAW", help="every guided vehicle flies LAW (a law that shares intent, "
                                                  "dgc-coop, also makes them cooperative)")
    p.add_argument("--seed", type=int, default=0, help="seed of the sensor noise (default 0)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a field by its path, e.g. parameters.sensor.sigma=20 (repeatable)")
    p.add_argument("--filter", choices=["lowpass", "lowpass-predict", "kalman", "none"], help="override the sensor filter")
    p.add_argument("--zones", help="add the zones of a GeoJSON / ED-269 / ED-318 file as obstacles")
    p.add_argument("--traffic", help="add the traffic of an encounter or track file as scripted intruders")
    p.add_argument("--plot", metavar="FILE", help="draw Fig. 5 (or Fig. 8 for a fleet) to FILE (.png, .svg, .pdf)")
    p.add_argument("--decisions", metavar="FILE", help="write the ownship's decision records as JSON lines")
    p.add_argument("--json", action="store_true", help="print one JSON object of metrics")
    add_law_arguments(p)
    from uavdaa.cli.progress import add_quiet

    add_quiet(p)


def fleet_override_list(spec, law) -> list:
    """The overrides of ``--fleet LAW`` for scenario ``spec`` (an unknown law: one line, exit 2)."""
    from uavdaa.scenario.io import fleet_override_list as overrides

    return overrides(spec, law)


def _fmt(x, unit=""):
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.2f}{unit}"
    return f"{x}{unit}"


def main(args):
    from uavdaa.cli.errors import UserError
    from uavdaa.files import check_writable
    from uavdaa.scenario.io import load_scenario
    from uavdaa.sim import simulate

    if args.seed < 0:
        raise UserError(f"--seed: must be non-negative, got {args.seed}")
    overrides = list(args.overrides)
    if args.fleet:
        overrides = fleet_override_list(args.scenario, args.fleet) + overrides
    sc = load_scenario(args.scenario, overrides=overrides)
    if args.zones or args.traffic:
        from uavdaa.scenario.combine import add_traffic, add_zones

        if args.zones:
            sc = add_zones(sc, args.zones)
        if args.traffic:
            sc = add_traffic(sc, args.traffic)
    from uavdaa.cli.options import check_law_params, parse_law_params

    if args.method:
        from uavdaa.errors import as_validation_error
        from uavdaa.guidance.registry import law_class

        with as_validation_error():
            law_class(args.method)
    law_params = parse_law_params(args.law_params)
    check_law_params(law_params, sc.parameters)
    for path in (args.plot, args.decisions):
        if path:
            check_writable(path)
    from uavdaa.cli.progress import step_bar
    from uavdaa.sim.fleet import DENSE_MAX, fleet_unsupported, simulate_fleet

    why = fleet_unsupported(sc, method=args.method, filter=args.filter, fleet_law_overrides=law_params)
    engine = args.engine
    if engine == "fleet" and why is not None:
        raise UserError(f"--engine fleet: cannot fly {why}; use --engine step")
    if engine == "fleet" and args.decisions:
        raise UserError("--decisions: the fleet engine keeps no decision records; use --engine step")
    if engine == "auto":
        # the step loop where decision records are wanted: --decisions, and the Fig. 5 plot of a small scenario
        wants_records = bool(args.decisions) or (bool(args.plot) and len(sc.vehicles) <= DENSE_MAX)
        engine = "fleet" if why is None and not wants_records else "step"
    large = len(sc.vehicles) > LARGE_FLEET
    bar, progress = step_bar(args, f"{sc.name} ({len(sc.vehicles)} vehicles)") if large else (None, None)
    if engine == "fleet":
        res = simulate_fleet(sc, seed=args.seed, method=args.method, filter=args.filter, fleet_law_overrides=law_params,
                             record=bool(args.plot), record_every=max(1, len(sc.vehicles) // 100), progress=progress)
    else:
        res = simulate(sc, method=args.method, seed=args.seed, filter=args.filter, fleet_law_overrides=law_params,
                       progress=progress)
    if bar is not None:
        bar.close()
    m = res.metrics()
    if args.plot:
        from uavdaa.viz.figures import plot_run

        plot_run(res, args.plot)
    if args.decisions:
        from uavdaa.files import atomic_write_text

        lines = [json.dumps(r.to_dict()) for r in res.records if hasattr(r, "to_dict")]
        atomic_write_text(args.decisions, "\n".join(lines) + ("\n" if lines else ""))
    if args.json:
        print(json.dumps(m))
    else:
        us = 1e6 * m["compute_time_s"] / max(1, m["decisions"])
        print(f"{sc.name}: {m['method']} seed {m['seed']}")
        print(f"  arrived {m['arrived']}, flight time {_fmt(m['flight_time_s'], ' s')}, path {_fmt(m['path_length_m'], ' m')} "
              f"(detour ratio {_fmt(m['detour_ratio'])})")
        print(f"  min separation {_fmt(m['min_separation_m'], ' m')} (obstacles {_fmt(m['min_separation_obstacles_m'], ' m')}, "
              f"vehicles {_fmt(m['min_separation_vehicles_m'], ' m')}); fleet {_fmt(m['fleet_min_separation_m'], ' m')}; "
              f"R0 {sc.parameters.R0:g} m")
        print(f"  separation lost for {m['time_separation_lost_s']:.1f} s; side switches {m['side_switches']}; "
              f"resolution episodes {m['resolution_episodes']}")
        print(f"  guidance {m['decisions']} decisions, {us:.1f} us each; {m['steps']} steps; engine {m['engine']}")
    return 0

