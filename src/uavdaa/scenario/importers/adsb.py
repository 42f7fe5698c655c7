"""ADS-B tracks: the ``traffic`` library's JSON and OpenSky ``states`` CSV.

traffic JSON (``pandas.DataFrame.to_json`` of a ``traffic`` Flight/Traffic, often gzipped): records
(``orient="records"``, as in the library's samples), or the ``"split"``, ``"columns"`` and ``"table"``
orients. Columns used: ``timestamp``, ``icao24``, ``latitude``, ``longitude`` (deg), ``altitude`` (ft,
barometric) and ``geoaltitude`` (ft, geometric), ``groundspeed`` (kt), ``track`` (deg), ``callsign``; the
units are the traffic library's fixed conventions (its data have no units row). A numeric timestamp is
seconds, milliseconds, microseconds or nanoseconds since the Unix epoch, told apart by magnitude as
``pandas.read_json`` does (1e9 s is 2001; the sample's are milliseconds); a string timestamp is ISO 8601
(UTC unless it says otherwise).

OpenSky CSV (the ``states`` columns ``time, icao24, lat, lon, velocity, heading, vertrate, callsign,
onground, alert, spi, squawk, baroaltitude, geoaltitude, lastposupdate, lastcontact``; SI units and Unix
seconds, per OpenSky's documentation). A state's position is as of ``lastposupdate``, which is taken as
the sample time when given (else ``time``); repeated positions (same aircraft, same sample time) are kept
once; states without a position are skipped. Lines starting with ``#`` before the header are comments.

Both give one :class:`~.tracks.Track` per ``icao24`` (``role="intruder"``), sorted by time.

Altitude: without a choice (``altitude=None``), as before: the barometric altitude, the geometric one in a
state that has no barometric one, not converted. With an `~.altitude.AltitudeChoice` (``uavdaa import
--altitude baro|geometric``), the chosen altitude only, converted to the chosen reference
(`~.altitude.convert_altitudes`: ISA with a QNH, the geoid undulation); a state without it takes the
value interpolated in time between the aircraft's states that have it (held at the ends), and the
track's ``alt_reference`` says the reference. A file without the chosen column is an error.
"""

from __future__ import annotations

import csv
import io
import math
import os
from datetime import datetime, timezone

import numpy as np

from uavdaa.errors import ValidationError

from ._io import NO_DOC, inner_name, load_json, read_text
from .altitude import AltitudeChoice, convert_altitudes
from .errors import ImportFormatError
from .tracks import Track

__all__ = ["read_traffic_json", "read_opensky_csv"]

_FT = 0.3048
_KT = 1852.0 / 3600.0
_EPOCH_UNITS = ((1e11, 1.0, "s"), (1e14, 1e-3, "ms"), (1e17, 1e-6, "us"), (math.inf, 1e-9, "ns"))


def _count(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def _number_or_nan(value) -> float:
    if value is None or isinstance(value, bool):
        return math.nan
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        text = value.strip()
        if not text:
            return math.nan
        try:
            return float(text)
        except ValueError:
            return math.nan
    return math.nan


def _epoch_seconds(value, path, where: str) -> tuple[float, str]:
    """(seconds since the Unix epoch, the unit it was written in)."""
    if isinstance(value, str) and value.strip():
        text = value.strip()
        try:
            number = float(text)
        except ValueError:
            try:
                stamp = datetime.fromisoformat(text.replace("Z", "+00:00"))
            except ValueError:
                raise ImportFormatError(path, f"timestamp {value!r} is neither a number nor ISO 8601", where=where) from None
            if stamp.tzinfo is None:
                stamp = stamp.replace(tzinfo=timezone.utc)
            return stamp.timestamp(), "ISO 8601"
        value = number
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise ImportFormatError(path, f"timestamp {value!r} is not a time", where=where)
    for bound, factor, unit in _EPOCH_UNITS:
        if abs(float(value)) < bound:
            return float(value) * factor, unit
    raise AssertionError("unreachable")


def _traffic_records(doc, path) -> list:
    if isinstance(doc, list):
        return doc
    if isinstance(doc, dict):
        if isinstance(doc.get("columns"), list) and isinstance(doc.get("data"), list):  # orient="split"
            columns = doc["columns"]
            records = []
            for k, row in enumerate(doc["data"], start=1):
                if not isinstance(row, list) or len(row) != len(columns):
                    raise ImportFormatError(path, f"row has {len(row) if isinstance(row, list) else 'no'} values for {len(columns)} columns", where=f"data row {k}")
                records.append(dict(zip(columns, row)))
            return records
        if isinstance(doc.get("schema"), dict) and isinstance(doc.get("data"), list):  # orient="table"
            return doc["data"]
        if "icao24" in doc and all(isinstance(v, dict) for v in doc.values()):  # orient="columns"
            index = list(doc["icao24"].keys())
            return [{col: values.get(i) for col, values in doc.items()} for i in index]
        if "icao24" in doc and all(isinstance(v, list) for v in doc.values()):  # a dict of lists
            lengths = {len(v) for v in doc.values()}
            if len(lengths) != 1:
                raise ImportFormatError(path, "columns have different lengths")
            columns = list(doc)
            return [dict(zip(columns, row)) for row in zip(*doc.values())]
    raise ImportFormatError(path, "not traffic JSON (expected records with icao24, timestamp, latitude, longitude)")


def _chosen_altitude(choice: AltitudeChoice, kept: list, t: np.ndarray, lonlat: np.ndarray, icao: str, path) -> tuple:
    """(altitude per state in the chosen reference, notes) for one aircraft (gaps interpolated in time)."""
    baro = np.array([r["baro"] for r in kept])
    geo = np.array([r["geo"] for r in kept])
    try:
        alt, note = convert_altitudes(choice, baro, geo, lonlat[:, 0], lonlat[:, 1], who=f"aircraft {icao}")
    except ValidationError as exc:
        raise ImportFormatError(path, str(exc)) from None
    notes = [note]
    ok = np.isfinite(alt)
    if not np.all(ok):
        alt = np.interp(t, t[ok], alt[ok])
        notes.append(f"aircraft {icao}: {_count(int((~ok).sum()), 'state')} without the chosen altitude take it "
                     "interpolated in time")
    return alt, notes


def _group(samples: dict, filename: str, notes: list, choice: AltitudeChoice | None = None, path=None) -> list[Track]:
    """One Track per aircraft from ``{icao24: [sample dicts]}``, sorted by time, repeated times dropped."""
    kept_by_icao = {}
    duplicates = 0
    for icao, rows in samples.items():
        kept = []
        for row in sorted(rows, key=lambda r: r["t"]):
            if kept and row["t"] <= kept[-1]["t"]:
                duplicates += 1
                continue
            kept.append(row)
        kept_by_icao[icao] = kept
    if duplicates:
        notes = [*notes, f"{filename}: {_count(duplicates, 'repeated sample time')} dropped"]
    tracks = []
    for icao, kept in kept_by_icao.items():
        t = np.array([r["t"] for r in kept])
        lonlat = np.array([[r["lon"], r["lat"]] for r in kept])
        track_notes = list(notes)
        if choice is None:
            alt = np.array([r["alt"] for r in kept])
        else:
            alt, more = _chosen_altitude(choice, kept, t, lonlat, icao, path if path is not None else filename)
            track_notes += more
        gs = np.array([r["gs"] for r in kept])
        trk = np.radians(np.array([r["trk"] for r in kept]))
        velocity = np.column_stack([gs * np.sin(trk), gs * np.cos(trk)])
        if not np.any(np.isfinite(velocity)):
            velocity = None
        callsigns = sorted({r["callsign"] for r in kept if r["callsign"]})
        if callsigns:
            track_notes.append(f"{icao} is callsign {', '.join(callsigns)}")
        tracks.append(Track(
            id=icao, t=t, lonlat=lonlat, alt=alt if np.any(np.isfinite(alt)) else None, velocity=velocity,
            role="intruder", source=filename, notes=tuple(track_notes),
            alt_reference=None if choice is None else choice.scenario_reference,
        ))
    return tracks


def _check_altitude_columns(choice, has, names, path, **where) -> None:
    """A file without the column of the altitude asked for (or, to estimate the QNH, the geometric one)."""
    if choice is None:
        return
    needed = [names[0] if choice.source == "baro" else names[1]]
    if choice.source == "baro" and choice.qnh == "estimate":
        needed.append(names[1])
    missing = [c for c in needed if not has(c)]
    if missing:
        raise ImportFormatError(path, f"no {' or '.join(map(repr, missing))} column, needed for the {choice.source} "
                                "altitude" + (" with QNH 'estimate'" if len(needed) > 1 else ""), **where)


def read_traffic_json(path: str | os.PathLike, *, altitude: AltitudeChoice | None = None, _doc=NO_DOC) -> list[Track]:
    """Read ADS-B data saved by the ``traffic`` library as JSON (gzipped or not).

    Parameters
    ----------
    path : str or os.PathLike
        E.g. the library's sample ``rega_zh.json.gz``.
    altitude : AltitudeChoice, optional
        Which altitude to keep and its conversion (see the module notes); default the barometric
        ``altitude`` (``geoaltitude`` in a record without it), unconverted.

    Returns
    -------
    list of Track
        One per ``icao24``, ``lonlat`` in degrees, ``alt`` in metres, ``velocity`` from groundspeed (kt) and
        track (deg), ``t`` in seconds since the Unix epoch.

    Raises
    ------
    ImportFormatError
        Invalid or truncated (gzip) JSON, a record without icao24/timestamp, no positions at all.
    """
    doc = load_json(path) if _doc is NO_DOC else _doc
    filename = inner_name(path)
    records = _traffic_records(doc, path)
    samples: dict[str, list] = {}
    skipped = 0
    units = set()
    for k, record in enumerate(records, start=1):
        where = f"record {k}"
        if not isinstance(record, dict):
            raise ImportFormatError(path, "record is not an object", where=where)
        for key in ("icao24", "timestamp", "latitude", "longitude"):
            if key not in record:
                raise ImportFormatError(path, f"record has no {key!r}", where=where)
        icao = record["icao24"]
        if not isinstance(icao, str) or not icao.strip():
            raise ImportFormatError(path, f"icao24 {icao!r} is not an address", where=where)
        lat = _number_or_nan(record["latitude"])
        lon = _number_or_nan(record["longitude"])
        if not (math.isfinite(lat) and math.isfinite(lon)):
            skipped += 1
            continue
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            raise ImportFormatError(path, f"position lat {lat:g}, lon {lon:g} is out of range", where=where)
        t, unit = _epoch_seconds(record["timestamp"], path, where)
        units.add(unit)
        baro = _number_or_nan(record.get("altitude")) * _FT
        geo = _number_or_nan(record.get("geoaltitude")) * _FT
        samples.setdefault(icao.strip(), []).append({
            "t": t, "lon": lon, "lat": lat, "alt": baro if math.isfinite(baro) else geo, "baro": baro, "geo": geo,
            "gs": _number_or_nan(record.get("groundspeed")) * _KT,
            "trk": _number_or_nan(record.get("track")),
            "callsign": str(record.get("callsign") or "").strip(),
        })
    if not samples:
        raise ImportFormatError(path, "no records with a position")
    keys = set().union(*(r.keys() for r in records if isinstance(r, dict)))
    _check_altitude_columns(altitude, keys.__contains__, ("altitude", "geoaltitude"), path)
    notes = [
        f"{filename}: traffic-library JSON, {len(records)} records (units by the library's conventions: altitude ft, "
        f"groundspeed kt, track deg; timestamps {'/'.join(sorted(units))} since the Unix epoch)"
    ]
    if skipped:
        notes.append(f"{filename}: {_count(skipped, 'record')} without a position skipped")
    return _group(samples, filename, notes, altitude, path)


_OPENSKY_REQUIRED = ("time", "icao24", "lat", "lon")


def _bool(text: str) -> bool:
    return text.strip().lower() in ("true", "1", "t", "yes")


def read_opensky_csv(path: str | os.PathLike, *, altitude: AltitudeChoice | None = None) -> list[Track]:
    """Read OpenSky Network state vectors saved as CSV.

    Parameters
    ----------
    path : str or os.PathLike
        A CSV with OpenSky's ``states`` header (at least ``time, icao24, lat, lon``; ``velocity`` m/s and
        ``heading`` deg give the velocity, ``baroaltitude`` / ``geoaltitude`` m the altitude).
    altitude : AltitudeChoice, optional
        Which altitude to keep and its conversion (see the module notes); default ``baroaltitude``
        (``geoaltitude`` in a state without it), unconverted.

    Returns
    -------
    list of Track
        One per ``icao24``, ``t`` in Unix seconds (``lastposupdate`` when given).

    Raises
    ------
    ImportFormatError
        Empty file, missing columns, a row with the wrong number of fields, a value that is not a number.
    """
    text = read_text(path)
    filename = inner_name(path)
    lines = text.splitlines(keepends=True)
    start = 0
    while start < len(lines) and (not lines[start].strip() or lines[start].lstrip().startswith("#")):
        start += 1
    if start >= len(lines):
        raise ImportFormatError(path, "no header line")
    reader = csv.reader(io.StringIO("".join(lines[start:])))
    try:
        header = [h.strip().lower() for h in next(reader)]
    except (StopIteration, csv.Error) as exc:
        raise ImportFormatError(path, f"unreadable CSV header ({exc})", line=start + 1) from None
    missing = [c for c in _OPENSKY_REQUIRED if c not in header]
    if missing:
        raise ImportFormatError(path, f"header has no {', '.join(missing)} column (OpenSky states CSV expected)", line=start + 1)
    col = {name: i for i, name in enumerate(header)}
    _check_altitude_columns(altitude, col.__contains__, ("baroaltitude", "geoaltitude"), path, line=start + 1)
    samples: dict[str, list] = {}
    skipped = 0
    on_ground = 0
    rows = 0
    while True:
        try:
            row = next(reader)
        except StopIteration:
            break
        except csv.Error as exc:
            raise ImportFormatError(path, f"unreadable CSV ({exc})", line=start + reader.line_num) from None
        lineno = start + reader.line_num
        if not row or all(not f.strip() for f in row):
            continue
        if len(row) != len(header):
            raise ImportFormatError(path, f"expected {len(header)} columns, got {len(row)}", line=lineno)
        rows += 1

        def number(name: str, required: bool = False) -> float:
            if name not in col:
                return math.nan
            field = row[col[name]].strip()
            if not field:
                if required:
                    raise ImportFormatError(path, f"column {name!r} is empty", line=lineno)
                return math.nan
            try:
                value = float(field)
            except ValueError:
                raise ImportFormatError(path, f"column {name!r}: {field!r} is not a number", line=lineno) from None
            if not math.isfinite(value) and required:
                raise ImportFormatError(path, f"column {name!r}: {field!r} is not finite", line=lineno)
            return value

        icao = row[col["icao24"]].strip()
        if not icao:
            raise ImportFormatError(path, "column 'icao24' is empty", line=lineno)
        lat = number("lat")
        lon = number("lon")
        if not (math.isfinite(lat) and math.isfinite(lon)):
            skipped += 1
            continue
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            raise ImportFormatError(path, f"position lat {lat:g}, lon {lon:g} is out of range", line=lineno)
        t = number("time", required=True)
        t_pos = number("lastposupdate")
        baro = number("baroaltitude")
        geo = number("geoaltitude")
        if "onground" in col and _bool(row[col["onground"]]):
            on_ground += 1
        samples.setdefault(icao, []).append({
            "t": t_pos if math.isfinite(t_pos) else t, "lon": lon, "lat": lat,
            "alt": baro if math.isfinite(baro) else geo, "baro": baro, "geo": geo,
            "gs": number("velocity"), "trk": number("heading"),
            "callsign": row[col["callsign"]].strip() if "callsign" in col else "",
        })
    if not samples:
        raise ImportFormatError(path, "no states with a position")
    notes = [
        f"{filename}: OpenSky state vectors, {rows} rows (OpenSky units: m, m/s, deg, Unix s; sample time = "
        "lastposupdate when given)"
    ]
    if skipped:
        notes.append(f"{filename}: {_count(skipped, 'state')} without a position skipped")
    if on_ground:
        notes.append(f"{filename}: {_count(on_ground, 'state')} on the ground (kept)")
    return _group(samples, filename, notes, altitude, path)
