"""Encounter files: DAIDALUS ``.daa`` / ``.xyz`` and MIT Lincoln Laboratory encounter tables.

Both are the same kind of table (NASA's ``StateReader`` layout): comma/space/semicolon separated, ``#``
starts a comment, optional ``key = value`` parameter lines first, then a header line naming the columns
(case-insensitive), then a units row (``[deg] [nmi] [knot] [fpm]...``; ``unitless`` or ``-`` for none),
then one state per line. A name of ``"`` repeats the previous line's aircraft.

Columns used (aliases as in DAIDALUS): ``name|aircraft|id``; position ``lat|latitude`` + ``lon|long|longitude``
or local ``sx`` + ``sy`` (MIT LL: ``east`` + ``north``); ``alt|altitude|sz``; velocity ``trk|track`` +
``gs|groundspeed|groundspd``, or ``vx`` + ``vy`` (east, north), or ``ve`` + ``vn``; ``time|tm|st`` (or ``clock``
as HH:MM:SS); per-state standard deviations ``s_EW_std`` + ``s_NS_std`` (also ``sd_ew``/``sd_ns``,
``sd_x``/``sd_y``...) and ``v_EW_std`` + ``v_NS_std``. Other columns are carried but not used.

Units are read from the units row, with their dimension checked (an angle for ``lat``, a length for
``sx``...). An unknown unit is an error naming the file and line. A DAIDALUS file without a units row takes
DAIDALUS's documented defaults (deg, nmi, ft, deg, knot, fpm, s), and says so; standard-deviation columns
and MIT LL files need a units row.

The ownship: DAIDALUS takes the first aircraft listed at each time; the reader takes the aircraft of the
first state and, when the file is grouped by time, checks that it comes first at every time. MIT LL files
name it ``OWNSHIP``.
"""

from __future__ import annotations

import math
import os
import re

import numpy as np

from ._io import inner_name, read_text
from .errors import ImportFormatError
from .tracks import Track
from .units import ANGLE, LENGTH, SPEED, TIME, UNSPECIFIED, clean_unit, lookup_unit

__all__ = ["read_daidalus", "read_mitll"]

_SPLIT = re.compile(r"[,;\s]+")

_ALIASES = {
    "name": ("name", "aircraft", "id"),
    "lat": ("lat", "latitude"),
    "lon": ("lon", "long", "longitude"),
    "sx": ("sx", "east"),
    "sy": ("sy", "north"),
    "alt": ("sz", "alt", "altitude"),
    "trk": ("trk", "track"),
    "gs": ("gs", "groundspeed", "groundspd"),
    "vx": ("vx",),
    "vy": ("vy",),
    "ve": ("ve",),
    "vn": ("vn",),
    "time": ("time", "tm", "st"),
    "clock": ("clock",),
    "sig_e": ("s_ew_std", "sd_ew", "sd_east", "sd_e", "sd_x"),
    "sig_n": ("s_ns_std", "sd_ns", "sd_north", "sd_n", "sd_y"),
    "sig_en": ("s_en_std", "sd_en"),
    "vsig_e": ("v_ew_std", "sd_v_ew", "sd_vx"),
    "vsig_n": ("v_ns_std", "sd_v_ns", "sd_vy"),
}
_DIMENSION = {
    "lat": ANGLE, "lon": ANGLE, "sx": LENGTH, "sy": LENGTH, "alt": LENGTH, "trk": ANGLE, "gs": SPEED,
    "vx": SPEED, "vy": SPEED, "ve": SPEED, "vn": SPEED, "time": TIME, "sig_e": LENGTH, "sig_n": LENGTH,
    "sig_en": LENGTH, "vsig_e": SPEED, "vsig_n": SPEED,
}
# gov.nasa.larcfm.IO.StateReader's defaults when a file has no units row.
_DAIDALUS_DEFAULTS = {
    "lat": "deg", "lon": "deg", "sx": "nmi", "sy": "nmi", "alt": "ft", "trk": "deg", "gs": "knot",
    "vx": "knot", "vy": "knot", "ve": "knot", "vn": "knot", "time": "s",
}
_DIMENSION_WORD = {ANGLE: "an angle", LENGTH: "a length", SPEED: "a speed", TIME: "a time"}


class _Table:
    def __init__(self) -> None:
        self.header: list[str] | None = None
        self.header_line: int | None = None
        self.units: list[str] | None = None
        self.units_line: int | None = None
        self.rows: list[tuple[int, list[str]]] = []
        self.parameters: dict[str, str] = {}


def _tokens(line: str) -> list[str]:
    return [tok for tok in _SPLIT.split(line.strip()) if tok]


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def _looks_like_units(tokens: list[str]) -> bool:
    """DAIDALUS's rule: a units row if at least half its fields read as units."""
    hits = sum(
        1 for tok in tokens
        if not _is_number(tok) and (tok.startswith("[") or tok == "-" or lookup_unit(clean_unit(tok)) is not None)
    )
    return 2 * hits >= len(tokens)


def _read_table(path, text: str) -> _Table:
    table = _Table()
    units_checked = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if table.header is None:
            if "=" in line:
                key, _, value = line.partition("=")
                table.parameters[key.strip().lower()] = value.strip()
                continue
            table.header = _tokens(line)
            table.header_line = lineno
            continue
        tokens = _tokens(line)
        if not units_checked:
            units_checked = True
            if _looks_like_units(tokens):
                if len(tokens) != len(table.header):
                    raise ImportFormatError(path, f"units row has {len(tokens)} fields for {len(table.header)} columns", line=lineno)
                table.units = [clean_unit(tok) for tok in tokens]
                table.units_line = lineno
                continue
        if len(tokens) != len(table.header):
            raise ImportFormatError(path, f"expected {len(table.header)} columns, got {len(tokens)}", line=lineno)
        table.rows.append((lineno, tokens))
    if table.header is None:
        raise ImportFormatError(path, "no header line naming the columns")
    if not table.rows:
        raise ImportFormatError(path, "no data rows after the header", line=table.header_line)
    return table


def _find_columns(table: _Table) -> dict[str, int]:
    lower = [h.lower() for h in table.header]
    found: dict[str, int] = {}
    for key, aliases in _ALIASES.items():
        for alias in aliases:
            if alias in lower:
                found[key] = lower.index(alias)
                break
    return found


def _parse_clock(token: str) -> float:
    parts = token.split(":")
    if not 1 <= len(parts) <= 3:
        raise ValueError(token)
    value = 0.0
    for part in parts:
        value = 60.0 * value + float(part)
    return value


def _read_states(path, *, kind: str) -> list[Track]:
    text = read_text(path)
    filename = inner_name(path)
    table = _read_table(path, text)
    cols = _find_columns(table)
    header = table.header
    header_line = table.header_line

    def need(*keys: str) -> None:
        missing = [k for k in keys if k not in cols]
        if missing:
            names = " / ".join("|".join(_ALIASES[k]) for k in missing)
            raise ImportFormatError(path, f"header has no {names} column", line=header_line)

    need("name")
    latlon = "lat" in cols and "lon" in cols
    if not latlon:
        if "lat" in cols or "lon" in cols:
            need("lat", "lon")
        need("sx", "sy")
    if "time" not in cols and "clock" not in cols:
        need("time")
    time_key = "time" if "time" in cols else "clock"
    pos_keys = ("lat", "lon") if latlon else ("sx", "sy")
    if "trk" in cols and "gs" in cols:
        vel_keys = ("trk", "gs")
    elif "vx" in cols and "vy" in cols:
        vel_keys = ("vx", "vy")
    elif "ve" in cols and "vn" in cols:
        vel_keys = ("ve", "vn")
    else:
        vel_keys = ()
    sig_keys = ("sig_e", "sig_n") if "sig_e" in cols and "sig_n" in cols else ()
    vsig_keys = ("vsig_e", "vsig_n") if "vsig_e" in cols and "vsig_n" in cols else ()
    used = [*pos_keys, *(["alt"] if "alt" in cols else []), *vel_keys, *sig_keys,
            *(["sig_en"] if sig_keys and "sig_en" in cols else []), *vsig_keys]
    if time_key == "time":
        used.append("time")

    # ---- units: every name in the units row must be known; used columns must have the right dimension
    factors: dict[str, float] = {}
    notes: list[str] = []
    if table.units is not None:
        for i, unit in enumerate(table.units):
            if lookup_unit(unit) is None:
                raise ImportFormatError(path, f"unknown unit [{unit}] for column {header[i]!r}", line=table.units_line)
        defaulted = []
        for key in used:
            unit = table.units[cols[key]]
            dimension, factor = lookup_unit(unit)
            if dimension == UNSPECIFIED and kind == "daidalus" and key in _DAIDALUS_DEFAULTS:
                dimension, factor = lookup_unit(_DAIDALUS_DEFAULTS[key])
                defaulted.append(f"{header[cols[key]]} [{_DAIDALUS_DEFAULTS[key]}]")
            if dimension != _DIMENSION[key]:
                raise ImportFormatError(
                    path,
                    f"column {header[cols[key]]!r} has unit [{unit}], expected {_DIMENSION_WORD[_DIMENSION[key]]}",
                    line=table.units_line,
                )
            factors[key] = factor
        shown = ", ".join(f"{header[cols[k]]} [{table.units[cols[k]]}]" for k in used)
        notes.append(f"Units of {filename} from its units row (line {table.units_line}): {shown}")
        if defaulted:
            notes.append(f"{filename}: unspecified units took DAIDALUS defaults: {', '.join(defaulted)}")
    else:
        if kind != "daidalus":
            raise ImportFormatError(path, "no units row after the header (units are read from the file, never guessed)", line=header_line)
        if sig_keys or vsig_keys:
            raise ImportFormatError(path, "standard-deviation columns need a units row", line=header_line)
        for key in used:
            factors[key] = lookup_unit(_DAIDALUS_DEFAULTS[key])[1]
        shown = ", ".join(f"{header[cols[k]]} [{_DAIDALUS_DEFAULTS[k]}]" for k in used)
        notes.append(f"{filename} has no units row: DAIDALUS default units taken ({shown})")

    # ---- rows
    per_aircraft: dict[str, dict[str, list]] = {}
    order: list[str] = []
    previous_name = None
    first_at_time: list[tuple[float, str, int]] = []
    last_time = -math.inf
    time_sorted = True
    for lineno, tokens in table.rows:
        name = tokens[cols["name"]]
        if name == '"':
            if previous_name is None:
                raise ImportFormatError(path, 'the first state names its aircraft "', line=lineno)
            name = previous_name
        previous_name = name
        values: dict[str, float] = {}
        for key in used:
            token = tokens[cols[key]]
            try:
                value = float(token) * factors[key]
            except ValueError:
                raise ImportFormatError(path, f"column {header[cols[key]]!r}: {token!r} is not a number", line=lineno) from None
            if not math.isfinite(value):
                raise ImportFormatError(path, f"column {header[cols[key]]!r}: {token!r} is not finite", line=lineno)
            values[key] = value
        if time_key == "clock":
            token = tokens[cols["clock"]]
            try:
                values["time"] = _parse_clock(token)
            except ValueError:
                raise ImportFormatError(path, f"clock {token!r} is not HH:MM:SS", line=lineno) from None
        t = values["time"]
        if latlon:
            lat, lon = math.degrees(values["lat"]), math.degrees(values["lon"])
            if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 360.0):
                raise ImportFormatError(path, f"position lat {lat:g}, lon {lon:g} is out of range", line=lineno)
            values["lat"], values["lon"] = lat, (lon + 180.0) % 360.0 - 180.0  # 0-360 east -> -180..180
        if t < last_time:
            time_sorted = False
        elif t > last_time:
            first_at_time.append((t, name, lineno))
        last_time = max(last_time, t)
        record = per_aircraft.get(name)
        if record is None:
            record = per_aircraft[name] = {"lines": [], **{k: [] for k in [*used, "time"]}}
            order.append(name)
        if record["time"] and t <= record["time"][-1]:
            raise ImportFormatError(
                path, f"time {t:g} s of {name!r} is not after its previous time {record['time'][-1]:g} s", line=lineno
            )
        record["lines"].append(lineno)
        for key in used:
            record[key].append(values[key])
        if time_key == "clock":
            record["time"].append(t)

    # ---- the ownship
    if kind == "mitll":
        named = [n for n in order if n.lower() == "ownship"]
        ownship = named[0] if named else order[0]
    else:
        ownship = order[0]
        if time_sorted:
            for t, name, lineno in first_at_time:
                if name != ownship:
                    raise ImportFormatError(
                        path,
                        f"first aircraft at time {t:g} s is {name!r}, not the ownship {ownship!r} "
                        "(DAIDALUS takes the first aircraft at each time as the ownship)",
                        line=lineno,
                    )

    tracks = []
    for name in [ownship] + [n for n in order if n != ownship]:
        record = per_aircraft[name]
        track_notes = list(notes)
        t = np.array(record["time"])
        if latlon:
            position = {"lonlat": np.column_stack([record["lon"], record["lat"]])}
        else:
            position = {"xy": np.column_stack([record["sx"], record["sy"]])}
        alt = np.array(record["alt"]) if "alt" in record else None
        velocity = None
        if vel_keys == ("trk", "gs"):
            trk = np.array(record["trk"])
            gs = np.array(record["gs"])
            velocity = np.column_stack([gs * np.sin(trk), gs * np.cos(trk)])
        elif vel_keys:
            velocity = np.column_stack([record[vel_keys[0]], record[vel_keys[1]]])
        sigma_xy = None
        if sig_keys:
            sigma_xy = np.column_stack([record["sig_e"], record["sig_n"]])
            if np.any(sigma_xy < 0):
                raise ImportFormatError(path, f"negative position standard deviation for {name!r}", line=record["lines"][int(np.argmin(sigma_xy.min(axis=1)))])
            if not np.any(sigma_xy > 0):
                sigma_xy = None
            else:
                track_notes.append(
                    f"{filename}: per-state position standard deviations {header[cols['sig_e']]} / "
                    f"{header[cols['sig_n']]} converted to metres as sigma_xy"
                )
                if "sig_en" in record and np.any(np.array(record["sig_en"]) != 0):
                    track_notes.append(
                        f"{filename}: the east-north covariance term {header[cols['sig_en']]} is dropped "
                        "(sigma_xy is per axis)"
                    )
        sigma_velocity = None
        if vsig_keys:
            sigma_velocity = np.column_stack([record["vsig_e"], record["vsig_n"]])
            if not np.any(sigma_velocity > 0):
                sigma_velocity = None
        tracks.append(Track(
            id=name, t=t, alt=alt, velocity=velocity, sigma_xy=sigma_xy, sigma_velocity=sigma_velocity,
            role="ownship" if name == ownship else "intruder", source=filename, notes=tuple(track_notes),
            **position,
        ))
    return tracks


def read_daidalus(path: str | os.PathLike) -> list[Track]:
    """Read a DAIDALUS encounter file (``.daa`` lat/lon or ``.xyz`` local Cartesian).

    Parameters
    ----------
    path : str or os.PathLike
        The file. Its first line names the columns, the second gives their units, e.g.
        ``NAME lat lon alt trk gs vs time`` / ``[none] [deg] [deg] [ft] [deg] [knot] [fpm] [s]``.

    Returns
    -------
    list of Track
        The ownship first (``role="ownship"``), then the intruders in order of first appearance. Geodetic
        files give ``lonlat``, ``.xyz`` files ``xy`` in metres; ``velocity`` from trk/gs or vx/vy; ``sigma_xy``
        from ``s_EW_std`` / ``s_NS_std`` when they are not all zero.

    Raises
    ------
    ImportFormatError
        Empty file, wrong column count, unknown unit or a unit of the wrong kind, a value that is not a
        number, times not increasing for an aircraft, an ownship that is not first at some time.

    Examples
    --------
    The first rows of NASA's ``H1.daa`` (units ``[deg] [deg] [ft] [knot] [knot] [fpm] [s]``) put the
    ownship at 33.8149396 N, 117 W with vy = 200 knot: its velocity is (0, 102.89) m/s.
    """
    return _read_states(path, kind="daidalus")


def read_mitll(path: str | os.PathLike) -> list[Track]:
    """Read an MIT Lincoln Laboratory encounter file (``em-pairing-uncor-importancesampling`` outputs).

    Parameters
    ----------
    path : str or os.PathLike
        Header ``NAME, east, north, alt, trk, gs, vs, time`` and units row
        ``unitless, [ft], [ft], [ft], [rad], [ftps], [ftps], [s]``; OWNSHIP and INTRUDER rows at 10 Hz,
        one aircraft after the other. ``trk`` is clockwise from north.

    Returns
    -------
    list of Track
        OWNSHIP first (``role="ownship"``), positions ``xy`` in metres (east, north).

    Raises
    ------
    ImportFormatError
        As :func:`read_daidalus`; a missing units row is an error too.
    """
    return _read_states(path, kind="mitll")
