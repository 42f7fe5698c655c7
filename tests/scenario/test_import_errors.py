"""Malformed inputs raise ImportFormatError naming the file (and the line or feature), never a raw error."""

from __future__ import annotations

import copy
import gzip
import json
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.scenario.importers import (
    ImportFormatError,
    import_file,
    read_daidalus,
    read_ed269,
    read_ed318,
    read_geojson_zones,
    read_mitll,
    read_opensky_csv,
    read_traffic_json,
)

DATA = Path(__file__).resolve().parents[1] / "data"


def _copy_with(tmp_path, source: str, name: str, transform) -> Path:
    path = tmp_path / name
    path.write_text(transform((DATA / source).read_text()))
    return path


def test_wrong_column_count_names_the_line(tmp_path):
    def cut(text):
        lines = text.splitlines()
        lines[6] = ", ".join(lines[6].split(",")[:5])  # line 7 keeps 5 of its 8 columns
        return "\n".join(lines) + "\n"
    path = _copy_with(tmp_path, "daidalus/H1.daa", "H1.daa", cut)
    with pytest.raises(ImportFormatError) as info:
        read_daidalus(path)
    assert str(info.value) == "H1.daa line 7: expected 8 columns, got 5"
    assert info.value.line == 7


def test_unknown_unit_names_the_file_and_line(tmp_path):
    path = _copy_with(tmp_path, "daidalus/H1_SUM.daa", "odd_units.daa", lambda t: t.replace("[nmi/s]", "[furlong/fortnight]", 1))
    with pytest.raises(ImportFormatError, match=r"^odd_units\.daa line 2: unknown unit \[furlong/fortnight\] for column 'v_EW_std'$"):
        read_daidalus(path)
    path = _copy_with(tmp_path, "mitll-encounters/2.txt", "2.txt", lambda t: t.replace("[ftps]", "[fps2]", 1))
    with pytest.raises(ImportFormatError, match=r"^2\.txt line 2: unknown unit \[fps2\]"):
        read_mitll(path)


def test_unit_of_the_wrong_kind(tmp_path):
    path = _copy_with(tmp_path, "daidalus/H1.daa", "H1.daa", lambda t: t.replace("[deg]", "[ft]", 1))
    with pytest.raises(ImportFormatError, match=r"H1\.daa line 2: column 'lat' has unit \[ft\], expected an angle"):
        read_daidalus(path)


def test_value_that_is_not_a_number(tmp_path):
    path = _copy_with(tmp_path, "daidalus/C1_0_120.daa", "C1.daa", lambda t: t.replace("15000.0", "FL150", 1))
    with pytest.raises(ImportFormatError, match=r"C1\.daa line 4: column 'alt': 'FL150' is not a number"):
        read_daidalus(path)


def test_missing_columns(tmp_path):
    path = tmp_path / "nopos.daa"
    path.write_text("NAME alt time\n[none] [ft] [s]\nA 100 0\n")
    with pytest.raises(ImportFormatError, match=r"nopos\.daa line 1: header has no sx\|east / sy\|north column"):
        read_daidalus(path)
    path.write_text("NAME lat lon alt\n[none] [deg] [deg] [ft]\nA 1 2 100\n")
    with pytest.raises(ImportFormatError, match=r"header has no time\|tm\|st column"):
        read_daidalus(path)


def test_header_only(tmp_path):
    path = tmp_path / "header.daa"
    path.write_text("NAME lat lon alt trk gs vs time\n[none] [deg] [deg] [ft] [deg] [knot] [fpm] [s]\n")
    with pytest.raises(ImportFormatError, match=r"header\.daa line 1: no data rows"):
        read_daidalus(path)


def test_truncated_json(tmp_path):
    text = (DATA / "geozones/cis_source_sample_ed318.json").read_text()
    path = tmp_path / "zones.json"
    path.write_text(text[: len(text) // 2])
    with pytest.raises(ImportFormatError, match=r"^zones\.json line \d+: invalid JSON"):
        read_ed318(path)
    with pytest.raises(ImportFormatError, match=r"^zones\.json line \d+: invalid JSON"):
        import_file(path)


def test_truncated_gzip(tmp_path):
    raw = (DATA / "adsb/rega_zh.json.gz").read_bytes()
    path = tmp_path / "rega.json.gz"
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(ImportFormatError, match=r"^rega\.json\.gz: not a readable gzip file"):
        read_traffic_json(path)
    with pytest.raises(ImportFormatError, match=r"^rega\.json\.gz"):
        import_file(path)
    # a complete gzip of truncated JSON
    path.write_bytes(gzip.compress(gzip.decompress(raw)[:5000]))
    with pytest.raises(ImportFormatError, match=r"^rega\.json\.gz line 1: invalid JSON"):
        import_file(path)


def test_self_intersecting_geojson_through_import_file(tmp_path):
    doc = {"type": "FeatureCollection", "features": [{
        "type": "Feature", "properties": {"name": "bowtie"},
        "geometry": {"type": "Polygon", "coordinates": [[[8.0, 47.0], [8.1, 47.1], [8.1, 47.0], [8.0, 47.1], [8.0, 47.0]]]},
    }]}
    path = tmp_path / "bow.geojson"
    path.write_text(json.dumps(doc))
    with pytest.raises(ImportFormatError, match=r"^bow\.geojson feature 1 \('bowtie'\): polygon self-intersects$"):
        import_file(path)


@pytest.mark.parametrize("name, reader", [
    ("empty.daa", read_daidalus), ("empty.xyz", read_daidalus), ("empty.txt", read_mitll),
    ("empty.json", read_geojson_zones), ("empty.json", read_ed269), ("empty.json", read_ed318),
    ("empty.json", read_traffic_json), ("empty.csv", read_opensky_csv), ("empty.geojson", import_file),
    ("empty.daa", import_file), ("empty.csv", import_file), ("empty.txt", import_file),
])
@pytest.mark.parametrize("content", [b"", b"  \n\n\t\n"])
def test_empty_files(tmp_path, name, reader, content):
    path = tmp_path / name
    path.write_bytes(content)
    with pytest.raises(ImportFormatError, match=rf"^{name.replace('.', chr(92) + '.')}: file is empty$"):
        reader(path)


def test_empty_gzip(tmp_path):
    path = tmp_path / "empty.json.gz"
    path.write_bytes(gzip.compress(b""))
    with pytest.raises(ImportFormatError, match=r"^empty\.json\.gz: file is empty$"):
        import_file(path)


def test_not_utf8(tmp_path):
    path = tmp_path / "latin1.daa"
    path.write_bytes("NAME lat lon alt trk gs vs time\n# Zürich\n".encode("latin-1"))
    with pytest.raises(ImportFormatError, match=r"^latin1\.daa: not UTF-8 text"):
        read_daidalus(path)


@pytest.mark.parametrize("doc", [[], 42, "x", {}, None, [1, 2], {"type": "FeatureCollection"},
                                 {"type": "FeatureCollection", "features": [1]}, {"UASZoneList": "nope"},
                                 {"UASZoneList": [{"geometry": [{"horizontalProjection": {"type": "Polygon"}}]}]}])
@pytest.mark.parametrize("reader", [read_geojson_zones, read_ed269, read_ed318, read_traffic_json, import_file])
def test_wrong_json_shapes(tmp_path, doc, reader):
    path = tmp_path / "shape.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(ImportFormatError, match=r"^shape\.json"):
        reader(path)


# ---------------------------------------------------------------------- fuzzing: no raw exception escapes

json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-10, 10) | st.floats(-200, 200, allow_nan=False) | st.sampled_from(
        ["", "0", "M", "FT", "Polygon", "Circle", "AGL", "x"]
    ),
    lambda children: st.lists(children, max_size=4) | st.dictionaries(
        st.sampled_from(["type", "coordinates", "geometry", "properties", "name", "layer", "radius", "center", "uom",
                         "lower", "upper", "icao24", "timestamp", "latitude", "longitude", "features"]),
        children, max_size=4),
    max_leaves=12,
)


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _replace(doc, path, value):
    if not path:
        return value
    out = copy.deepcopy(doc)
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return out


ZONE_SAMPLES = {
    "ed269": (json.loads((DATA / "geozones/cis_source_sample_ed269.json").read_text()), read_ed269),
    "ed318": (json.loads((DATA / "geozones/cis_source_sample_ed318.json").read_text()), read_ed318),
    "geojson": (json.loads((DATA / "geozones/cis_source_sample_ed318.json").read_text()), read_geojson_zones),
}
TRAFFIC_SAMPLE = json.loads(gzip.decompress((DATA / "adsb/rega_zh.json.gz").read_bytes()))[:5]


@settings(max_examples=150)
@given(which=st.sampled_from(sorted(ZONE_SAMPLES)), pick=st.integers(0, 10_000), value=json_values)
def test_mutated_zone_files_raise_only_import_format_error(which, pick, value):
    doc, reader = ZONE_SAMPLES[which]
    paths = list(_paths(doc))
    mutated = _replace(doc, paths[pick % len(paths)], value)
    try:
        reader("fuzz.json", _doc=mutated)
    except ImportFormatError as exc:
        assert str(exc).startswith("fuzz.json")


@settings(max_examples=100)
@given(pick=st.integers(0, 10_000), value=json_values)
def test_mutated_traffic_json_raises_only_import_format_error(pick, value):
    paths = list(_paths(TRAFFIC_SAMPLE))
    mutated = _replace(TRAFFIC_SAMPLE, paths[pick % len(paths)], value)
    try:
        read_traffic_json("fuzz.json", _doc=mutated)
    except ImportFormatError as exc:
        assert str(exc).startswith("fuzz.json")


DAA_LINES = (DATA / "daidalus/H1_SUM.daa").read_text().splitlines()[:40]


@settings(max_examples=150)
@given(
    edits=st.lists(
        st.tuples(st.integers(0, 39), st.integers(0, 30),
                  st.sampled_from(["", "x", '"', "-", "[m]", "[zz]", "nan", "1e999", "#", "=", ",", "  ", "Intruder_1", "0"])),
        min_size=1, max_size=4,
    )
)
def test_mutated_daidalus_files_raise_only_import_format_error(tmp_path_factory, edits):
    lines = list(DAA_LINES)
    for line_index, token_index, replacement in edits:
        tokens = lines[line_index].split(",")
        tokens[token_index % len(tokens)] = replacement
        lines[line_index] = ",".join(tokens)
    path = tmp_path_factory.mktemp("fuzz") / "fuzz.daa"
    path.write_text("\n".join(lines) + "\n")
    try:
        read_daidalus(path)
    except ImportFormatError as exc:
        assert str(exc).startswith("fuzz.daa")
