"""The local projection (round trips to 1 mm) and circles as polygons (chord error within tolerance)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyproj import Geod

from uavdaa.scenario.importers import (
    LocalProjection,
    chord_error,
    chord_vertex_count,
    read_ed269,
    read_ed318,
    read_geojson_zones,
)

GEOD = Geod(ellps="WGS84")
lons = st.floats(-179.0, 179.0)
lats = st.floats(-80.0, 80.0)
azimuths = st.floats(0.0, 360.0, exclude_max=True)
distances = st.floats(0.0, 200_000.0)


@settings(max_examples=60)
@given(lon0=lons, lat0=lats, az=azimuths, dist=distances)
def test_lonlat_local_lonlat_round_trip_within_a_millimetre(lon0, lat0, az, dist):
    lon, lat, _ = GEOD.fwd(lon0, lat0, az, dist)
    projection = LocalProjection(lon0, lat0)
    x, y = projection.forward(lon, lat)
    # azimuthal equidistant: the distance and azimuth from the origin are the geodesic ones
    assert math.hypot(x, y) == pytest.approx(dist, abs=1e-3)
    lon_back, lat_back = projection.inverse(x, y)
    _, _, miss = GEOD.inv(lon, lat, float(lon_back), float(lat_back))
    assert miss < 1e-3


@settings(max_examples=40)
@given(
    lon0=lons, lat0=lats,
    corners=st.lists(st.tuples(azimuths, st.floats(50.0, 20_000.0)), min_size=3, max_size=3),
)
def test_a_zone_imported_from_lonlat_projects_back_onto_its_input(tmp_path_factory, lon0, lat0, corners):
    # a triangle around (lon0, lat0), its corners in increasing azimuth so that it is simple
    corners = sorted(corners)
    if min(b[0] - a[0] for a, b in zip(corners, corners[1:] + [(corners[0][0] + 360, 0)])) < 5.0:
        return  # nearly collinear corners make slivers, not what this test is about
    ring = [list(GEOD.fwd(lon0, lat0, az, d)[:2]) for az, d in corners]
    doc = {"type": "FeatureCollection", "features": [{
        "type": "Feature", "properties": {"name": "t"},
        "geometry": {"type": "Polygon", "coordinates": [ring + [ring[0]]]},
    }]}
    path = tmp_path_factory.mktemp("zones") / "triangle.geojson"
    path.write_text(json.dumps(doc))
    zones = read_geojson_zones(path)
    (zone,) = zones.obstacles
    lon_back, lat_back = zones.projection.inverse_points(zone["vertices"]).T
    _, _, miss = GEOD.inv(np.array(ring)[:, 0], np.array(ring)[:, 1], lon_back, lat_back)
    assert np.max(miss) < 1e-3


def test_projection_is_vectorised_and_keeps_shapes():
    projection = LocalProjection(8.5, 47.4)
    lon = np.full((3, 4), 8.51)
    lat = np.linspace(47.3, 47.5, 4)
    x, y = projection.forward(lon, lat)
    assert x.shape == y.shape == (3, 4)
    pts = projection.forward_points(np.stack([lon, np.broadcast_to(lat, lon.shape)], axis=-1))
    assert pts.shape == (3, 4, 2)
    back = projection.inverse_points(pts)
    assert np.allclose(back[..., 0], 8.51, atol=1e-10)
    x0, y0 = projection.forward(8.5, 47.4)
    assert x0.shape == () and float(x0) == 0.0 and float(y0) == 0.0


def test_projection_axes_point_east_and_north():
    projection = LocalProjection(8.5, 47.4)
    lon, lat, _ = GEOD.fwd(8.5, 47.4, 90.0, 1000.0)
    assert np.allclose(projection.forward(lon, lat), (1000.0, 0.0), atol=1e-6)
    lon, lat, _ = GEOD.fwd(8.5, 47.4, 0.0, 1000.0)
    assert np.allclose(projection.forward(lon, lat), (0.0, 1000.0), atol=1e-6)
    with pytest.raises(ValueError):
        LocalProjection(float("nan"), 47.0)


@pytest.mark.parametrize("radius, tolerance", [(10.0, 1.0), (500.0, 1.0), (5000.0, 1.0), (5000.0, 0.1), (250.0, 0.01)])
def test_chord_vertex_count_is_the_fewest_within_tolerance(radius, tolerance):
    n = chord_vertex_count(radius, tolerance)
    assert chord_error(radius, n) <= tolerance
    if n > 8:
        assert chord_error(radius, n - 1) > tolerance
    assert n >= 8


def _circle_file(tmp_path, radius, uom="M", center=(6.15, 46.2)):
    doc = {"UASZoneList": [{
        "identifier": "CIRC", "name": "circle zone", "restriction": "PROHIBITED",
        "geometry": [{
            "uomDimensions": uom, "lowerLimit": 0, "lowerVerticalReference": "AGL",
            "upperLimit": 400, "upperVerticalReference": "AMSL",
            "horizontalProjection": {"type": "Circle", "center": list(center), "radius": radius},
        }],
    }]}
    path = tmp_path / "circle.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("radius, tolerance", [(500.0, 1.0), (3000.0, 1.0), (3000.0, 0.05), (40.0, 1.0)])
def test_circles_become_polygons_within_the_chord_tolerance(tmp_path, radius, tolerance):
    path = _circle_file(tmp_path, radius)
    zones = read_ed269(path, origin=(6.15, 46.2), chord_tolerance=tolerance)
    (zone,) = zones.obstacles
    v = np.array(zone["vertices"])
    n = chord_vertex_count(radius, tolerance)
    assert len(v) == n
    # vertices on the circle (the origin is the centre, where aeqd keeps distances exactly)
    assert np.allclose(np.hypot(v[:, 0], v[:, 1]), radius, atol=1e-3)
    # the largest radial gap is at the edge midpoints: R (1 - cos(pi / n)), within the tolerance
    mid = 0.5 * (v + np.roll(v, -1, axis=0))
    gap = radius - np.hypot(mid[:, 0], mid[:, 1])
    assert np.max(gap) <= tolerance + 1e-3
    assert np.max(gap) == pytest.approx(chord_error(radius, n), abs=1e-3)
    assert f"{n}-gon" in zone["source"] and "chord error" in zone["source"]
    assert any("circle" in note for note in zones.notes)


def test_circle_far_from_the_origin_keeps_its_tolerance(tmp_path):
    path = _circle_file(tmp_path, 800.0, center=(6.15, 46.2))
    zones = read_ed269(path, origin=(6.35, 46.3))  # about 19 km away
    v = np.array(zones.obstacles[0]["vertices"])
    centre = np.array(zones.projection.forward(6.15, 46.2))
    mid = 0.5 * (v + np.roll(v, -1, axis=0))
    gap = 800.0 - np.hypot(*(mid - centre).T)
    assert np.max(gap) <= 1.0 + 0.01  # projection scale error at 19 km: ~1e-6 of 800 m


def test_circle_radius_and_limits_in_feet(tmp_path):
    path = _circle_file(tmp_path, 1000.0, uom="FT")
    (zone,) = read_ed269(path, origin=(6.15, 46.2)).obstacles
    assert np.allclose(np.hypot(*np.array(zone["vertices"]).T), 304.8, atol=1e-3)
    assert zone["upper_limit_m"] == pytest.approx(400 * 0.3048)
    assert zone["lower_limit_m"] == 0.0
    assert zone["vertical_reference"] == "AGL/AMSL"  # lower/upper references differ


def test_ed318_point_with_circle_extent(tmp_path):
    doc = {"type": "FeatureCollection", "features": [{
        "type": "Feature",
        "properties": {"identifier": "X1", "name": [{"text": "Kreis", "lang": "de-CH"}, {"text": "Circle", "lang": "en-GB"}],
                       "type": "PROHIBITED"},
        "geometry": {"type": "Point", "coordinates": [7.44, 46.95],
                     "layer": {"upper": 500, "upperReference": "AMSL", "lower": 0, "lowerReference": "AGL", "uom": "ft"},
                     "extent": {"subType": "Circle", "radius": 250.0}},
    }]}
    path = tmp_path / "ed318_circle.json"
    path.write_text(json.dumps(doc))
    zones = read_ed318(path)
    (zone,) = zones.obstacles
    assert zone["name"] == "Circle" and zone["restriction"] == "PROHIBITED"
    assert zone["upper_limit_m"] == pytest.approx(152.4)
    centre = np.array(zones.projection.forward(7.44, 46.95))
    assert np.allclose(np.hypot(*(np.array(zone["vertices"]) - centre).T), 250.0, atol=1e-3)
