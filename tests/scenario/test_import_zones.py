"""Zone files: GeoJSON features, ED-269 forms, vertical limits, zones_at_altitude, the default ownship."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from pyproj import Geod

from uavdaa.scenario.importers import (
    ImportFormatError,
    default_crossing,
    import_file,
    read_ed269,
    read_ed318,
    read_geojson_zones,
    zones_at_altitude,
    zones_to_scenario,
)

DATA = Path(__file__).resolve().parents[1] / "data"
GEOD = Geod(ellps="WGS84")
LON0, LAT0 = 8.54, 47.37


def _square(cx_m, cy_m, half_m):
    """A lon/lat square ring (closed) centred cx, cy metres east/north of (LON0, LAT0)."""
    corners = [(-half_m, -half_m), (half_m, -half_m), (half_m, half_m), (-half_m, half_m)]
    ring = []
    for dx, dy in corners:
        x, y = cx_m + dx, cy_m + dy
        lon, lat, _ = GEOD.fwd(LON0, LAT0, math.degrees(math.atan2(x, y)), math.hypot(x, y))
        ring.append([lon, lat])
    return ring + [ring[0]]


def _write(tmp_path, name, doc):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def _feature(geometry, **props):
    return {"type": "Feature", "properties": props, "geometry": geometry}


def test_geojson_polygon_multipolygon_and_holes(tmp_path):
    outer = _square(0, 0, 500)
    hole = _square(0, 0, 100)
    doc = {"type": "FeatureCollection", "features": [
        _feature({"type": "Polygon", "coordinates": [outer, hole]}, name="with hole", restriction="PROHIBITED",
                 lower_limit_m=0, upper_limit_m=120, vertical_reference="AGL"),
        _feature({"type": "MultiPolygon", "coordinates": [[_square(2000, 0, 200)], [_square(-2000, 0, 200)]]},
                 name="two parts"),
    ]}
    zones = read_geojson_zones(_write(tmp_path, "zones.geojson", doc), origin=(LON0, LAT0))
    names = [o["name"] for o in zones.obstacles]
    assert names == ["with hole", "two parts polygon 1", "two parts polygon 2"]
    first = zones.obstacles[0]
    assert first["restriction"] == "PROHIBITED" and first["upper_limit_m"] == 120.0
    assert first["vertical_reference"] == "AGL"
    assert "1 hole dropped, exterior kept" in first["source"]
    assert any("holes dropped" in note for note in zones.notes)
    assert np.allclose(np.abs(first["vertices"]), 500.0, atol=0.05)  # exterior, closing vertex dropped
    assert len(first["vertices"]) == 4
    assert "feature 2 polygon 1" in zones.obstacles[1]["source"]
    assert np.allclose(np.mean(zones.obstacles[1]["vertices"], axis=0), [2000.0, 0.0], atol=0.5)
    assert "restriction" not in zones.obstacles[1] and "lower_limit_m" not in zones.obstacles[1]


def test_geojson_bare_geometry_and_repeated_vertices(tmp_path):
    ring = _square(0, 0, 300)
    ring.insert(2, list(ring[1]))  # a repeated vertex
    zones = read_geojson_zones(_write(tmp_path, "bare.json", {"type": "Polygon", "coordinates": [ring]}))
    (zone,) = zones.obstacles
    assert len(zone["vertices"]) == 4
    assert "repeated vertex dropped" in zone["source"]
    assert zone["name"] == "zone 1"
    # the centroid of a symmetric square is its centre
    assert zones.origin_lonlat == pytest.approx((LON0, LAT0), abs=1e-6)


def test_centroid_origin_is_area_weighted(tmp_path):
    doc = {"type": "FeatureCollection", "features": [
        _feature({"type": "Polygon", "coordinates": [_square(0, 0, 1000)]}, name="big"),
        _feature({"type": "Polygon", "coordinates": [_square(10000, 0, 100)]}, name="small"),
    ]}
    zones = read_geojson_zones(_write(tmp_path, "two.json", doc))
    x, y = zones.projection.inverse(0.0, 0.0)
    # area ratio 100:1, so the centroid is 10000 / 101 m east of the big square's centre
    _, _, east = GEOD.inv(LON0, LAT0, float(x), float(y))
    assert east == pytest.approx(10000 / 101, abs=1.0)


def test_geojson_self_intersecting_polygon_is_an_error(tmp_path):
    a, b, c, d, _ = _square(0, 0, 400)
    bowtie = [a, c, b, d, a]
    doc = {"type": "FeatureCollection", "features": [
        _feature({"type": "Polygon", "coordinates": [_square(3000, 0, 100)]}, name="fine"),
        _feature({"type": "Polygon", "coordinates": [bowtie]}, name="LSR 15"),
    ]}
    path = _write(tmp_path, "zones.json", doc)
    with pytest.raises(ImportFormatError) as info:
        read_geojson_zones(path)
    assert str(info.value) == "zones.json feature 2 ('LSR 15'): polygon self-intersects"
    assert info.value.feature == 2 and info.value.filename == "zones.json"


@pytest.mark.parametrize("geometry, problem", [
    ({"type": "LineString", "coordinates": [[8.5, 47.3], [8.6, 47.4]]}, "is not an area"),
    ({"type": "Point", "coordinates": [8.5, 47.3]}, "without a Circle extent"),
    ({"type": "Polygon", "coordinates": [[[8.5, 47.3], [8.6, 47.3], [8.5, 47.3]]]}, "fewer than 3"),
    # along one meridian (a geodesic), so collinear in the plane too
    ({"type": "Polygon", "coordinates": [[[8.5, 47.3], [8.5, 47.4], [8.5, 47.5], [8.5, 47.3]]]}, "(self-intersects|no area)"),
    ({"type": "Polygon", "coordinates": [[[47.3, 95.0], [47.4, 95.0], [47.4, 96.0], [47.3, 95.0]]]}, "out of range"),
    ({"type": "Polygon", "coordinates": "nope"}, "not a list of rings"),
    ({"type": "Polygon"}, "no coordinates"),
    (None, "no geometry"),
])
def test_geojson_bad_geometries_name_the_feature(tmp_path, geometry, problem):
    path = _write(tmp_path, "bad.json", {"type": "FeatureCollection", "features": [_feature(geometry, name="Z")]})
    with pytest.raises(ImportFormatError, match=r"^bad\.json feature 1 \('Z'\): .*" + problem):
        read_geojson_zones(path)


def test_geojson_other_crs_is_refused(tmp_path):
    doc = {"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "EPSG:2056"}},
           "features": [_feature({"type": "Polygon", "coordinates": [_square(0, 0, 10)]})]}
    with pytest.raises(ImportFormatError, match="EPSG:2056"):
        read_geojson_zones(_write(tmp_path, "lv95.json", doc))


def test_ed269_schema_form_with_features_and_several_volumes(tmp_path):
    doc = {"title": "schema form", "features": [{
        "identifier": "LSR15", "name": "LSR 15", "restriction": "PROHIBITED", "type": "COMMON",
        "geometry": [
            {"uomDimensions": "FT", "lowerLimit": 0, "lowerVerticalReference": "SFC", "upperLimit": 400,
             "upperVerticalReference": "SFC",
             "horizontalProjection": {"type": "Polygon", "coordinates": [_square(0, 0, 300)]}},
            {"uomDimensions": "M", "lowerLimit": "150", "lowerVerticalReference": "AMSL", "upperLimit": None,
             "upperVerticalReference": "AMSL",
             "horizontalProjection": {"type": "Circle", "center": [LON0, LAT0], "radius": 600}},
        ],
    }]}
    zones = read_ed269(_write(tmp_path, "ed269_schema.json", doc))
    low, high = zones.obstacles
    assert low["name"] == "LSR 15 geometry 1" and high["name"] == "LSR 15 geometry 2"
    assert low["upper_limit_m"] == pytest.approx(121.92) and low["vertical_reference"] == "SFC"
    assert high["lower_limit_m"] == 150.0 and "upper_limit_m" not in high
    assert high["vertical_reference"] == "AMSL"
    assert "feature 1 (LSR15) geometry 2" in high["source"]
    # import_file tells the schema form from the sample's form by content
    assert import_file(tmp_path / "ed269_schema.json")["obstacles"][0]["name"] == "LSR 15 geometry 1"


@pytest.mark.parametrize("volume_edit, problem", [
    ({"uomDimensions": "FL"}, "unknown unit of measure 'FL'"),
    ({"uomDimensions": None}, "without a unit of measure"),
    ({"lowerLimit": "ground"}, "lower limit 'ground' is not a number"),
    ({"lowerLimit": 500, "upperLimit": 100}, "above the upper limit"),
    ({"horizontalProjection": {"type": "Circle", "center": [LON0, LAT0], "radius": -5}}, "not a positive number"),
    ({"horizontalProjection": {"type": "Circle", "radius": 50}}, "is not \\[lon, lat\\]"),
    ({"horizontalProjection": {"type": "Ellipse"}}, "is not Polygon or Circle"),
    ({"horizontalProjection": None}, "no horizontalProjection"),
])
def test_ed269_bad_volumes_name_the_zone(tmp_path, volume_edit, problem):
    volume = {"uomDimensions": "M", "lowerLimit": 0, "upperLimit": 120, "lowerVerticalReference": "AGL",
              "upperVerticalReference": "AGL",
              "horizontalProjection": {"type": "Polygon", "coordinates": [_square(0, 0, 100)]}}
    volume.update(volume_edit)
    doc = {"UASZoneList": [{"identifier": "A", "name": "Alpha", "geometry": [volume]}]}
    with pytest.raises(ImportFormatError, match=r"^e\.json feature 1 \('Alpha'\): .*" + problem):
        read_ed269(_write(tmp_path, "e.json", doc))


def test_ed269_without_a_zone_list(tmp_path):
    with pytest.raises(ImportFormatError, match="no 'UASZoneList'"):
        read_ed269(_write(tmp_path, "e.json", {"formatVersion": "1.0"}))
    with pytest.raises(ImportFormatError, match="no zones"):
        read_ed269(_write(tmp_path, "e.json", {"UASZoneList": []}))


def test_ed318_multilingual_names_and_geometry_collection_layers(tmp_path):
    doc = {"type": "FeatureCollection", "features": [{
        "type": "Feature",
        "properties": {"identifier": "W1", "type": "REQ_AUTHORIZATION",
                       "name": [{"text": "Hochzeitstorte", "lang": "de-CH"}, {"text": "Wedding cake", "lang": "en-GB"}]},
        "geometry": {"type": "GeometryCollection", "geometries": [
            {"type": "Polygon", "coordinates": [_square(0, 0, 200)],
             "layer": {"upper": 100, "upperReference": "AGL", "lower": 0, "lowerReference": "AGL", "uom": "m"}},
            {"type": "Polygon", "coordinates": [_square(0, 0, 600)],
             "layer": {"upper": 300, "upperReference": "AGL", "lower": 100, "lowerReference": "AGL", "uom": "m"}},
        ]},
    }]}
    zones = read_ed318(_write(tmp_path, "cake.json", doc))
    assert [o["name"] for o in zones.obstacles] == ["Wedding cake member 1", "Wedding cake member 2"]
    assert [(o["lower_limit_m"], o["upper_limit_m"]) for o in zones.obstacles] == [(0.0, 100.0), (100.0, 300.0)]
    assert [o["name"] for o in zones_at_altitude(zones, 50.0)] == ["Wedding cake member 1"]
    assert [o["name"] for o in zones_at_altitude(zones, 100.0)] == ["Wedding cake member 1", "Wedding cake member 2"]
    assert zones_at_altitude(zones, 400.0) == []


def test_zones_at_altitude_on_the_ed318_sample():
    zones = read_ed318(DATA / "geozones/cis_source_sample_ed318.json")
    bern, langmatt, bellechasse = zones.obstacles
    assert zones_at_altitude(zones.obstacles, 30.0) == [langmatt, bellechasse]  # Bern starts at 60 m AGL
    assert zones_at_altitude(zones.obstacles, 60.0) == [bern, langmatt, bellechasse]
    assert zones_at_altitude(zones.obstacles, 1e6) == []
    assert zones_at_altitude(zones.obstacles, -1.0) == []


def test_zones_at_altitude_open_limits_are_unbounded():
    zones = [
        {"name": "floor", "vertices": [], "lower_limit_m": 50.0},
        {"name": "ceiling", "vertices": [], "upper_limit_m": 50.0},
        {"name": "both open", "vertices": []},
    ]
    assert [z["name"] for z in zones_at_altitude(zones, -1e9)] == ["ceiling", "both open"]
    assert [z["name"] for z in zones_at_altitude(zones, 50.0)] == ["floor", "ceiling", "both open"]
    assert [z["name"] for z in zones_at_altitude(zones, 1e9)] == ["floor", "both open"]
    with pytest.raises(ValueError):
        zones_at_altitude(zones, float("nan"))


def test_default_ownship_crosses_the_bounding_box_west_to_east(tmp_path):
    doc = {"type": "FeatureCollection", "features": [
        _feature({"type": "Polygon", "coordinates": [_square(0, 0, 500)]}, name="a"),
        _feature({"type": "Polygon", "coordinates": [_square(3000, 1000, 250)]}, name="b"),
    ]}
    zones = read_geojson_zones(_write(tmp_path, "z.json", doc), origin=(LON0, LAT0))
    scenario = zones_to_scenario(zones)
    (own,) = scenario["vehicles"]
    v = np.concatenate([np.array(o["vertices"]) for o in zones.obstacles])
    (xmin, ymin), (xmax, ymax) = v.min(axis=0), v.max(axis=0)
    margin = max(100.0, 0.1 * max(xmax - xmin, ymax - ymin))
    assert own["start"] == pytest.approx([xmin - margin, 0.5 * (ymin + ymax)], abs=1e-3)
    assert own["goal"] == pytest.approx([xmax + margin, 0.5 * (ymin + ymax)], abs=1e-3)
    assert own["speed"] == 14.0 and own["guidance"] == "dgc" and own["sees"] == "all"
    length = own["goal"][0] - own["start"][0]
    assert scenario["parameters"]["time_limit"] >= 1.5 * length / 14.0
    assert scenario["origin_lonlat"] == [LON0, LAT0]
    assert "for you to edit" in scenario["about"]


def test_default_ownship_start_inside_a_zone_moves_north():
    square = {"name": "sq", "vertices": [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]]}
    far = {"name": "far", "vertices": [[300.0, 40.0], [310.0, 40.0], [310.0, 60.0], [300.0, 60.0]]}
    path = default_crossing([square, far], margin=0.0)
    # with no margin the start (0, 50) lies on the square's west edge: moved north until outside
    assert path["start"][0] == 0.0 and path["start"][1] > 100.0
    assert path["shifted"]["start"] > 0
    assert path["goal"][1] > 60.0 and path["shifted"]["goal"] > 0  # (310, 50) on the far box's edge


def test_ed269_bare_list_and_single_zone_forms(tmp_path):
    zone = {"identifier": "B", "name": "Bravo", "restriction": "CONDITIONAL",
            "geometry": [{"uomDimensions": "M", "lowerLimit": 0, "upperLimit": 50, "lowerVerticalReference": "AGL",
                          "upperVerticalReference": "AGL",
                          "horizontalProjection": {"type": "Polygon", "coordinates": [_square(0, 0, 80)]}}]}
    for doc in ([zone], zone):
        zones = read_ed269(_write(tmp_path, "one.json", doc))
        assert [o["name"] for o in zones.obstacles] == ["Bravo"]
        assert zones.obstacles[0]["restriction"] == "CONDITIONAL"
    scenario = import_file(tmp_path / "one.json", origin=(LON0, LAT0), name="bravo", altitude=20.0, speed=10.0,
                           chord_tolerance=0.5)
    assert scenario["name"] == "bravo" and scenario["vehicles"][0]["speed"] == 10.0
    assert scenario["origin_lonlat"] == [LON0, LAT0] and scenario["parameters"]["altitude"] == 20.0
    with pytest.raises(TypeError):
        import_file(tmp_path / "one.json", separation="nmac")  # a tracks option on a zone file
