"""Turn a zone, encounter or track file into a scenario file that 'uavdaa run' flies as it is."""
from __future__ import annotations

import json
import re
import sys


def add_arguments(p):
    p.add_argument("file", help="GeoJSON / ED-269 / ED-318 zones, DAIDALUS .daa/.xyz, MIT LL encounter, "
                                "traffic JSON (.json/.json.gz) or OpenSky CSV; - reads standard input")
    p.add_argument("--origin", metavar="LON,LAT", help="origin of the local East-North plane (default: the data's centre)")
    p.add_argument("--format", dest="fmt", help="the input format when it cannot be told from the file: "
                                                "geojson, ed269, ed318, daidalus, mitll, traffic_json, opensky_csv")
    p.add_argument("--out", metavar="FILE", help="write the scenario here (default or -: standard output)")
    p.add_argument("--strict", action="store_true",
                   help="a zone file that does not conform to its standard's model (uas-standards) is an error")
    g = p.add_argument_group("ADS-B altitude (traffic JSON, OpenSky CSV; docs/scenario-format.md)")
    g.add_argument("--altitude", metavar="baro|geometric",
                   help="keep the barometric (pressure) or the geometric (GNSS, WGS84 ellipsoid) altitude only; "
                        "default: barometric, geometric where it is missing, unconverted")
    g.add_argument("--altitude-reference", metavar="AMSL|WGS84",
                   help="convert the altitude to this reference (the scenario's parameters.altitude_reference); "
                        "default: the source's own (pressure altitude, or WGS84 for geometric)")
    g.add_argument("--qnh", metavar="HPA|estimate",
                   help="altimeter setting for barometric altitude to AMSL/WGS84 (ISA), or 'estimate' per aircraft "
                        "from its geometric altitude")
    g.add_argument("--geoid-undulation", metavar="M", dest="geoid_undulation",
                   help="geoid height above the WGS84 ellipsoid (m) for the whole file, used when PROJ has no geoid "
                        "grid installed (or instead of it)")


def _origin(text):
    from uavdaa.cli.errors import UserError

    try:
        lon, lat = (float(x) for x in text.split(","))
    except ValueError:
        raise UserError(f"--origin: expected LON,LAT in degrees, got {text!r}") from None
    if not (-180 <= lon <= 180 and -90 <= lat <= 90):
        raise UserError(f"--origin: not a longitude/latitude pair: {text!r}")
    return lon, lat


def _number(option, text):
    from uavdaa.cli.errors import UserError

    try:
        value = float(text)
    except ValueError:
        raise UserError(f"{option}: expected a number, got {text!r}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise UserError(f"{option}: expected a finite number, got {text!r}")
    return value


def altitude_choice(args):
    """The `AltitudeChoice` of the ``--altitude`` options, or None when none is given (the old reading)."""
    from uavdaa.cli.errors import UserError
    from uavdaa.errors import ValidationError
    from uavdaa.scenario.importers.altitude import ALTITUDE_REFERENCES, ALTITUDE_SOURCES, AltitudeChoice

    given = [args.altitude, args.altitude_reference, args.qnh, args.geoid_undulation]
    if all(v is None for v in given):
        return None
    source = (args.altitude or "baro").strip().lower()
    if source not in ALTITUDE_SOURCES:
        raise UserError(f"--altitude: expected one of {', '.join(ALTITUDE_SOURCES)}, got {args.altitude!r}")
    reference = args.altitude_reference
    if reference is not None and reference.strip().upper() not in ALTITUDE_REFERENCES:
        raise UserError(f"--altitude-reference: expected one of {', '.join(ALTITUDE_REFERENCES)}, got {reference!r}"
                        + (" (AGL needs terrain heights, which uavdaa does not have)" if reference.strip().upper() == "AGL" else ""))
    qnh = args.qnh
    if qnh is not None:
        qnh = "estimate" if qnh.strip().lower() == "estimate" else _number("--qnh", qnh)
    undulation = None if args.geoid_undulation is None else _number("--geoid-undulation", args.geoid_undulation)
    try:
        return AltitudeChoice(source=source, reference=reference and reference.strip(), qnh=qnh,
                              geoid_undulation=undulation)
    except ValidationError as exc:
        raise UserError(f"--altitude options: {exc}") from None


def _import(args, origin):
    from uavdaa.scenario.importers import import_file

    choice = altitude_choice(args)
    extra = {} if choice is None else {"altitude_choice": choice}
    if args.file != "-":
        return import_file(args.file, origin=origin, fmt=args.fmt, strict=args.strict, **extra)
    import sys
    import tempfile
    from pathlib import Path

    # the importers read files (and gzip, and sniff the format): hand them standard input as one,
    # named "stdin" so that messages say where the problem is
    with tempfile.TemporaryDirectory(prefix="uavdaa-import-") as tmp:
        f = Path(tmp) / "stdin"
        f.write_bytes(sys.stdin.buffer.read())
        return import_file(f, origin=origin, fmt=args.fmt, strict=args.strict, **extra)


def main(args):
    import warnings

    from uavdaa.scenario.model import scenario_from_dict

    origin = _origin(args.origin) if args.origin else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        d = _import(args, origin)
    for w in caught:  # the file's own problems (a zone file off its standard): one line each
        print(f"uavdaa: warning: {w.message}", file=sys.stderr)
    sc = scenario_from_dict(d, where=str(args.file))  # what is written is flyable as it is
    text = json.dumps(d, indent=2) + "\n"
    if args.out and args.out != "-":
        from uavdaa.files import atomic_write_text, check_writable

        check_writable(args.out)
        atomic_write_text(args.out, text)
        print(f"{args.out}: scenario '{sc.name}' with {len(sc.obstacles)} obstacles and {len(sc.vehicles)} vehicles")
        for line in closest_approach_lines(sc.about):
            print(f"  {line}")
    else:
        print(text, end="")
    return 0


CPA_NOTE = re.compile(r"('[^']*' \d+ m at t = [-\d.]+ s(?: \(vertical separation [^)]*\))?)")


def closest_approach_lines(about: str) -> list:
    """Per intruder, the recorded closest horizontal approach and the vertical separation there, as the
    importer states them in the scenario's ``about`` (empty when it states none)."""
    lead = "Recorded closest horizontal approach to the ownship's recording: "
    i = about.find(lead)
    if i < 0:
        return []
    return [f"closest approach {m}" for m in CPA_NOTE.findall(about[i + len(lead):].split(". ")[0] + ".")]
