"""Every sample in tests/data imports into a scenario dict of the documented format.

The format check below follows docs/scenario-format.md key by key; when the library's own validator
(``uavdaa.scenario.model.scenario_from_dict``) can be imported it is run as well.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from uavdaa.scenario.importers import (
    ImportFormatError,
    detect_format,
    import_file,
    read_daidalus,
    read_ed269,
    read_ed318,
    read_mitll,
    read_opensky_csv,
    read_traffic_json,
    tracks_to_scenario,
    zones_to_scenario,
)

try:  # the lead's validator, when the package around the importers is importable
    from uavdaa.scenario.model import scenario_from_dict
except Exception:  # pragma: no cover - depends on the rest of the package
    scenario_from_dict = None

DATA = Path(__file__).resolve().parents[1] / "data"

SAMPLES = {
    "geozones/cis_source_sample_ed269.json": "ed269",
    "geozones/cis_source_sample_ed318.json": "ed318",
    "daidalus/C1_0_120.daa": "daidalus",
    "daidalus/H0_0_120.daa": "daidalus",
    "daidalus/H0_0_120.xyz": "daidalus",
    "daidalus/H1.daa": "daidalus",
    "daidalus/H1_SUM.daa": "daidalus",
    "mitll-encounters/1.txt": "mitll",
    "mitll-encounters/2.txt": "mitll",
    "mitll-encounters/3.txt": "mitll",
    "adsb/rega_zh.json.gz": "traffic_json",
    "adsb/opensky_states_synthetic.csv": "opensky_csv",
}

TOP_KEYS = {"format", "name", "about", "origin_lonlat", "start_time", "zones_policy", "parameters", "obstacles", "vehicles"}
PARAMETER_KEYS = {
    "R0", "separation", "nmac_radius", "dt", "K", "recognition_range_intruder",
    "recognition_range_obstacle_factor", "capture_radius", "time_limit", "turn_rate_limit", "side_rule",
    "altitude", "sensor",
}
SENSOR_KEYS = {"sigma", "velocity_sigma", "filter", "tau"}
OBSTACLE_KEYS = {"name", "vertices", "restriction", "lower_limit_m", "upper_limit_m", "vertical_reference", "source", "identifier", "applicability"}
VEHICLE_KEYS = {"id", "start", "goal", "speed", "heading_deg", "guidance", "sees", "trajectory", "altitude_m",
                "goal_altitude_m"}  # altitudes kept since issue 13


def _is_xy(p) -> bool:
    return isinstance(p, list) and len(p) == 2 and all(isinstance(v, float) and math.isfinite(v) for v in p)


def check_scenario_format(d: dict) -> None:
    """Assert that ``d`` follows docs/scenario-format.md (uavdaa-scenario/1)."""
    assert set(d) <= TOP_KEYS, set(d) - TOP_KEYS
    assert d["format"] == "uavdaa-scenario/1"
    assert isinstance(d["name"], str) and d["name"]
    assert isinstance(d.get("about", ""), str)
    if "origin_lonlat" in d:
        lon, lat = d["origin_lonlat"]
        assert -180 <= lon <= 180 and -90 <= lat <= 90
    params = d.get("parameters", {})
    assert set(params) <= PARAMETER_KEYS, set(params) - PARAMETER_KEYS
    assert set(params.get("sensor", {})) <= SENSOR_KEYS
    if "separation" in params:
        assert params["separation"] in (None, "paper", "nmac", "well_clear")
    for key in ("dt", "time_limit", "capture_radius", "recognition_range_intruder", "nmac_radius"):
        if key in params:
            assert params[key] > 0
    for obstacle in d.get("obstacles", []):
        assert set(obstacle) <= OBSTACLE_KEYS and {"name", "vertices"} <= set(obstacle)
        assert isinstance(obstacle["name"], str) and obstacle["name"]
        vertices = obstacle["vertices"]
        assert len(vertices) >= 3 and all(_is_xy(v) for v in vertices)
        assert vertices[0] != vertices[-1], "closing vertex not dropped"
        assert len({tuple(v) for v in vertices}) == len(vertices)
        for key in ("lower_limit_m", "upper_limit_m"):
            if key in obstacle:
                assert isinstance(obstacle[key], float)
        for key in ("restriction", "vertical_reference", "source"):
            if key in obstacle:
                assert isinstance(obstacle[key], str)
    vehicles = d["vehicles"]
    assert vehicles, "no vehicles"
    ids = [v["id"] for v in vehicles]
    assert len(set(ids)) == len(ids)
    for i, v in enumerate(vehicles):
        assert set(v) <= VEHICLE_KEYS, set(v) - VEHICLE_KEYS
        assert v["sees"] in ("all", "obstacles", "none")
        if v["guidance"] == "scripted":
            assert i > 0, "the ownship cannot be scripted"
            traj = v["trajectory"]
            assert set(traj) <= {"t", "xy", "sigma_xy", "z"}
            t = np.asarray(traj["t"])
            assert t.ndim == 1 and t.size >= 2 and np.all(np.diff(t) > 0) and t[0] >= 0
            assert len(traj["xy"]) == t.size and all(_is_xy(p) for p in traj["xy"])
            if "sigma_xy" in traj:
                sig = np.asarray(traj["sigma_xy"])
                assert sig.shape == (t.size, 2) and np.all(sig >= 0)
        else:
            assert "trajectory" not in v
            assert _is_xy(v["start"]) and _is_xy(v["goal"]) and v["speed"] > 0
    assert vehicles[0]["guidance"] == "dgc" and vehicles[0]["sees"] == "all"
    json.dumps(d, allow_nan=False)  # plain JSON types only, no NaN


@pytest.mark.parametrize("relpath", sorted(SAMPLES))
def test_every_sample_imports_into_a_valid_scenario(relpath):
    path = DATA / relpath
    fmt, _ = detect_format(path)
    assert fmt == SAMPLES[relpath]
    scenario = import_file(path)
    check_scenario_format(scenario)
    if scenario_from_dict is not None:
        scenario_from_dict(scenario, where=path.name)


def test_every_file_in_tests_data_is_a_listed_sample():
    folders = {Path(rel).parts[0] for rel in SAMPLES}
    found = {str(p.relative_to(DATA)) for f in folders for p in (DATA / f).rglob("*") if p.is_file()}
    assert found == set(SAMPLES)
    readme = (DATA / "README.md").read_text()
    for relpath in SAMPLES:
        assert Path(relpath).name in readme, f"{relpath} has no source line in tests/data/README.md"


def test_zone_samples_give_the_expected_zones():
    ed269 = read_ed269(DATA / "geozones/cis_source_sample_ed269.json")
    assert [o["name"] for o in ed269.obstacles] == ["LSXX City Sample"]
    (zone,) = ed269.obstacles
    assert zone["restriction"] == "REQ_AUTHORISATION"
    assert zone["lower_limit_m"] == 0.0 and "upper_limit_m" not in zone  # "0" string, null upper = open
    assert zone["vertical_reference"] == "AGL"
    assert len(zone["vertices"]) == 4  # 5 positions, the closing one dropped
    assert ed269.origin_from == "centroid"

    ed318 = read_ed318(DATA / "geozones/cis_source_sample_ed318.json")
    names = [o["name"] for o in ed318.obstacles]
    assert names == ["LSZB Bern-Belp 2", "Protected natural object Langmatt", "LSTB Bellechasse (Airport perimeter)"]
    assert [o["lower_limit_m"] for o in ed318.obstacles] == [60.0, 0.0, 0.0]
    assert all(o["upper_limit_m"] == 99999.0 and o["vertical_reference"] == "AGL" for o in ed318.obstacles)
    assert all(o["restriction"] == "REQ_AUTHORIZATION" for o in ed318.obstacles)
    assert [len(o["vertices"]) for o in ed318.obstacles] == [27, 17, 8]
    assert "LSZB003" in ed318.obstacles[0]["source"] and "feature 1" in ed318.obstacles[0]["source"]


def test_encounter_samples_give_the_expected_vehicles():
    expected = {  # file: (vehicles, recorded duration s, sigma_xy present)
        "daidalus/C1_0_120.daa": (2, 120.0, False),
        "daidalus/H0_0_120.daa": (2, 120.0, False),
        "daidalus/H0_0_120.xyz": (2, 120.0, False),
        "daidalus/H1.daa": (2, 229.0, False),
        "daidalus/H1_SUM.daa": (2, 229.0, True),
        "mitll-encounters/1.txt": (2, 179.9, False),
        "mitll-encounters/2.txt": (2, 179.9, False),
        "mitll-encounters/3.txt": (2, 179.9, False),
    }
    for relpath, (n, duration, has_sigma) in expected.items():
        reader = read_mitll if relpath.startswith("mitll") else read_daidalus
        tracks = reader(DATA / relpath)
        assert tracks[0].role == "ownship" and all(tr.role == "intruder" for tr in tracks[1:])
        scenario = tracks_to_scenario(tracks)
        assert len(scenario["vehicles"]) == n
        end = max(v["trajectory"]["t"][-1] for v in scenario["vehicles"][1:])
        assert end == pytest.approx(duration)
        assert ("sigma_xy" in scenario["vehicles"][1]["trajectory"]) == has_sigma
        # one clock: t = 0 at the first recorded time of the encounter (H1_SUM's intruder appears at 27 s)
        assert scenario["vehicles"][1]["trajectory"]["t"][0] == (27.0 if "SUM" in relpath else 0.0)
        params = scenario["parameters"]
        assert params["separation"] == "well_clear" and params["nmac_radius"] == pytest.approx(152.4)
        assert params["recognition_range_intruder"] == pytest.approx(9260.0)
        assert params["time_limit"] >= 1.5 * duration
        assert params["sensor"] == {"sigma": 0.0, "velocity_sigma": 0.0, "filter": "none"}
        assert "well_clear" in scenario["about"] and "609.6" in scenario["about"]
        if relpath.endswith(".daa"):
            assert "origin_lonlat" in scenario
        else:
            assert "origin_lonlat" not in scenario


def test_adsb_samples():
    (rega,) = read_traffic_json(DATA / "adsb/rega_zh.json.gz")
    assert rega.id == "4b43ac" and rega.t.size == 339 and rega.duration == 338.0
    assert rega.alt[0] == pytest.approx(1950.0 * 0.3048)
    scenario = tracks_to_scenario([rega])
    assert [v["id"] for v in scenario["vehicles"]] == ["ownship", "4b43ac"]
    assert "REGA1" in scenario["about"]

    tracks = read_opensky_csv(DATA / "adsb/opensky_states_synthetic.csv")
    assert [tr.id for tr in tracks] == ["4b1814", "3c6444"]
    assert [tr.t.size for tr in tracks] == [12, 12]  # one stale repeat, one state without a position
    assert tracks[0].t[0] == pytest.approx(1699999999.6)  # lastposupdate, not time
    assert tracks[0].velocity[0] == pytest.approx([70.0, 0.0], abs=1e-9)
    assert tracks[1].alt[0] == pytest.approx(1219.2)


def test_zone_scenarios_state_the_default_ownship():
    zones = read_ed318(DATA / "geozones/cis_source_sample_ed318.json")
    scenario = zones_to_scenario(zones, altitude=30.0)
    assert scenario["parameters"]["altitude"] == 30.0
    assert "Default ownship" in scenario["about"] and "14 m/s" in scenario["about"]
    assert "2 of the zones" in scenario["about"]
    check_scenario_format(scenario)


def test_import_file_rejects_an_unknown_format_name(tmp_path):
    with pytest.raises(ValueError, match="unknown format"):
        import_file(DATA / "daidalus/H1.daa", fmt="kml")
    odd = tmp_path / "notes.txt"
    odd.write_text("hello world\n")
    with pytest.raises(ImportFormatError, match=r"notes\.txt: cannot tell the format"):
        import_file(odd)
