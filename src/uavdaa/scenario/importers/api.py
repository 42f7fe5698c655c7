"""``import_file``: any supported file to a scenario dict, the format told from the name and content."""

from __future__ import annotations

import os
from pathlib import Path

from uavdaa.errors import ValidationError

from ._io import NO_DOC, inner_name, load_json, read_text
from .adsb import read_opensky_csv, read_traffic_json
from .encounters import read_daidalus, read_mitll
from .errors import ImportFormatError
from .tracks import tracks_to_scenario
from .zones import read_ed269, read_ed318, read_geojson_zones, zones_to_scenario

__all__ = ["FORMATS", "detect_format", "import_file"]

FORMATS = ("geojson", "ed269", "ed318", "daidalus", "mitll", "traffic_json", "opensky_csv")
_ALIASES = {
    "geojson": "geojson", "ed269": "ed269", "ed-269": "ed269", "ed318": "ed318", "ed-318": "ed318",
    "daidalus": "daidalus", "daa": "daidalus", "xyz": "daidalus", "mitll": "mitll", "mit-ll": "mitll",
    "traffic": "traffic_json", "traffic_json": "traffic_json", "opensky": "opensky_csv", "opensky_csv": "opensky_csv",
}
_LABELS = {"daidalus": "DAIDALUS", "mitll": "MIT LL encounter model", "traffic_json": "traffic JSON", "opensky_csv": "OpenSky CSV"}


def _sniff_json(doc) -> str | None:
    def is_ed269_zone(item) -> bool:
        return isinstance(item, dict) and isinstance(item.get("geometry"), list)

    if isinstance(doc, list):
        first = next((x for x in doc if isinstance(x, dict)), None)
        if first is None:
            return None
        if is_ed269_zone(first):
            return "ed269"
        if "icao24" in first and ("latitude" in first or "longitude" in first):
            return "traffic_json"
        return None
    if not isinstance(doc, dict):
        return None
    if "UASZoneList" in doc:
        return "ed269"
    features = doc.get("features")
    if isinstance(features, list):
        if any(is_ed269_zone(f) for f in features):
            return "ed269"
        for feature in features:
            if not isinstance(feature, dict):
                continue
            geometry = feature.get("geometry")
            props = feature.get("properties") if isinstance(feature.get("properties"), dict) else {}
            if isinstance(geometry, dict) and ("layer" in geometry or "extent" in geometry or "geometries" in geometry and any(isinstance(g, dict) and "layer" in g for g in geometry["geometries"])):
                return "ed318"
            if isinstance(props.get("name"), list):
                return "ed318"
        if doc.get("type") == "FeatureCollection":
            return "geojson"
    if doc.get("type") in ("Feature", "Polygon", "MultiPolygon", "GeometryCollection", "Point"):
        return "ed318" if isinstance(doc.get("layer"), dict) else "geojson"
    if is_ed269_zone(doc):
        return "ed269"
    columns = doc.get("columns")
    if "icao24" in doc or (isinstance(columns, list) and "icao24" in columns):
        return "traffic_json"
    if isinstance(doc.get("schema"), dict) and isinstance(doc.get("data"), list):
        return "traffic_json"
    return None


def _sniff_table(text: str) -> str | None:
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if not line or "=" in line:
            continue
        fields = {f.strip().lower() for f in line.replace(";", ",").replace("\t", ",").replace(" ", ",").split(",") if f.strip()}
        if "icao24" in fields and "lat" in fields:
            return "opensky_csv"
        if "east" in fields and "north" in fields:
            return "mitll"
        if ("lat" in fields and "lon" in fields) or ("sx" in fields and "sy" in fields):
            return "daidalus"
        return None
    return None


def detect_format(path: str | os.PathLike) -> tuple[str, object]:
    """``(format name, parsed JSON)`` for a file, from its extension and content.

    The parsed JSON is returned so that it is not read twice; for a text table it is a placeholder.

    ``.daa`` / ``.xyz`` are DAIDALUS, ``.csv`` OpenSky; JSON (``.json``, ``.geojson``, optionally ``.gz``) is
    told apart by content: ``UASZoneList`` or zones whose ``geometry`` is a list -> ED-269; a
    FeatureCollection with geometry ``layer`` / ``extent`` or multilingual names -> ED-318; other GeoJSON ->
    GeoJSON; records with ``icao24`` -> traffic JSON. Other text files are told by their header line:
    ``east`` + ``north`` -> MIT LL, ``lat`` + ``lon`` or ``sx`` + ``sy`` -> DAIDALUS, ``icao24`` -> OpenSky.
    """
    name = inner_name(path).lower()
    ext = Path(name).suffix
    if ext in (".daa", ".xyz"):
        return "daidalus", NO_DOC
    if ext == ".csv":
        return "opensky_csv", NO_DOC
    if ext in (".json", ".geojson"):
        doc = load_json(path)
        fmt = _sniff_json(doc)
        if fmt is None:
            raise ImportFormatError(path, "JSON is not GeoJSON, ED-269, ED-318 or traffic data (pass fmt= to say which)")
        return fmt, doc
    text = read_text(path)
    if text.lstrip()[:1] in ("{", "["):
        doc = load_json(path)
        fmt = _sniff_json(doc)
        if fmt is not None:
            return fmt, doc
    else:
        fmt = _sniff_table(text)
        if fmt is not None:
            return fmt, NO_DOC
    raise ImportFormatError(path, f"cannot tell the format of this {ext or 'extensionless'} file (pass fmt= one of {', '.join(FORMATS)})")


def import_file(path: str | os.PathLike, *, origin=None, fmt: str | None = None, **options) -> dict:
    """Import a zone, encounter or ADS-B file as a scenario dict (``uavdaa-scenario/1``).

    Parameters
    ----------
    path : str or os.PathLike
        The file (gzipped JSON is read as it is).
    origin : (float, float), optional
        ``(lon, lat)`` in degrees of the local plane's origin; default the zones' centroid, or the centre of
        the recorded positions.
    fmt : str, optional
        One of ``"geojson"``, ``"ed269"``, ``"ed318"``, ``"daidalus"``, ``"mitll"``, ``"traffic_json"``,
        ``"opensky_csv"``; default told from the extension and content (:func:`detect_format`).
    **options
        Passed on: ``chord_tolerance`` and ``strict`` (zone readers: a file off its standard's model
        is an error rather than a `ZoneConformanceWarning`; other formats ignore ``strict``); ``altitude_choice``
        (an `~.altitude.AltitudeChoice`, ADS-B files only: which altitude and its reference); ``name``, ``altitude``, ``speed``, ``margin``
        (:func:`zones_to_scenario`); ``name``, ``separation``, ``recognition_range``
        (:func:`tracks_to_scenario`). An option the chosen path does not take is a TypeError.

    Returns
    -------
    dict
        A scenario in the format of ``docs/scenario-format.md``, its choices stated in ``about``.

    Raises
    ------
    ImportFormatError
        An unrecognised, malformed or unsupported file; the message names the file, the line or feature,
        and the problem.

    Examples
    --------
    >>> import_file("H1_SUM.daa")["parameters"]["separation"]  # doctest: +SKIP
    'well_clear'
    """
    doc = NO_DOC
    if fmt is None:
        fmt, doc = detect_format(path)
    else:
        key = str(fmt).lower()
        if key not in _ALIASES:
            raise ValidationError(f"unknown format {fmt!r}; expected one of {', '.join(FORMATS)}")
        fmt = _ALIASES[key]
    zone_readers = {"geojson": read_geojson_zones, "ed269": read_ed269, "ed318": read_ed318}
    strict = options.pop("strict", False)
    choice = options.pop("altitude_choice", None)
    if choice is not None and fmt not in ("traffic_json", "opensky_csv"):
        raise ValidationError(f"the altitude choice applies to ADS-B files (traffic JSON, OpenSky CSV), not to "
                              f"this {_LABELS.get(fmt, fmt)} file")
    if fmt in zone_readers:
        reader_options = {k: options.pop(k) for k in ("chord_tolerance",) if k in options}
        reader_options["strict"] = strict
        zones = zone_readers[fmt](path, origin=origin, _doc=doc, **reader_options)
        return zones_to_scenario(zones, **options)
    if fmt == "daidalus":
        tracks = read_daidalus(path)
    elif fmt == "mitll":
        tracks = read_mitll(path)
    elif fmt == "traffic_json":
        tracks = read_traffic_json(path, altitude=choice, _doc=doc)
    else:
        tracks = read_opensky_csv(path, altitude=choice)
    return tracks_to_scenario(tracks, origin=origin, fmt_label=_LABELS[fmt], **options)
