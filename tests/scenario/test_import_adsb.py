"""ADS-B: the traffic library's JSON, OpenSky CSV, and the default crossing ownship."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pytest

from uavdaa.scenario.importers import ImportFormatError, import_file, read_opensky_csv, read_traffic_json, tracks_to_scenario

DATA = Path(__file__).resolve().parents[1] / "data"
KNOT = 1852.0 / 3600.0
FT = 0.3048


def _rega_records():
    return json.loads(gzip.decompress((DATA / "adsb/rega_zh.json.gz").read_bytes()))


def test_traffic_json_first_record_by_hand():
    # first record: timestamp 1558732719000 (ms), latitude 47.3665008545, longitude 8.5006713867,
    # altitude 1950.0 (ft), groundspeed 51.0881149611 (kt), track 93.3664606634 (deg)
    (track,) = read_traffic_json(DATA / "adsb/rega_zh.json.gz")
    assert track.t[0] == 1558732719.0 and track.t[-1] - track.t[0] == 338.0
    assert track.lonlat[0] == pytest.approx([8.5006713867, 47.3665008545])
    assert track.alt[0] == pytest.approx(1950.0 * FT)
    gs = 51.0881149611 * KNOT
    trk = np.radians(93.3664606634)
    assert track.velocity[0] == pytest.approx([gs * np.sin(trk), gs * np.cos(trk)])


@pytest.mark.parametrize("orient", ["records", "split", "columns", "iso-timestamps"])
def test_traffic_json_orients(tmp_path, orient):
    records = _rega_records()[:20]
    if orient == "split":
        columns = list(records[0])
        doc = {"columns": columns, "index": list(range(20)), "data": [[r[c] for c in columns] for r in records]}
    elif orient == "columns":
        doc = {c: {str(i): r[c] for i, r in enumerate(records)} for c in records[0]}
    elif orient == "iso-timestamps":
        from datetime import datetime, timezone
        doc = [{**r, "timestamp": datetime.fromtimestamp(r["timestamp"] / 1000, tz=timezone.utc).isoformat()} for r in records]
    else:
        doc = records
    path = tmp_path / "flight.json"
    path.write_text(json.dumps(doc))
    (track,) = read_traffic_json(path)
    assert track.t.size == 20 and track.t[0] == pytest.approx(1558732719.0)
    assert import_file(path)["vehicles"][1]["id"] == "4b43ac"


def test_traffic_json_skips_missing_positions_and_keeps_several_aircraft(tmp_path):
    records = _rega_records()[:30]
    records[3]["latitude"] = None
    other = [{**r, "icao24": "abcdef", "callsign": "TEST1", "longitude": r["longitude"] + 0.01} for r in records[:10]]
    path = tmp_path / "two.json"
    path.write_text(json.dumps(records + other))
    tracks = read_traffic_json(path)
    assert [tr.id for tr in tracks] == ["4b43ac", "abcdef"]
    assert tracks[0].t.size == 29 and tracks[1].t.size == 9  # record 3 had no latitude, in both
    scenario = tracks_to_scenario(tracks)
    assert [v["id"] for v in scenario["vehicles"]] == ["ownship", "4b43ac", "abcdef"]
    assert "2 records without a position skipped" in scenario["about"]


def test_default_ownship_meets_the_track_at_its_mid_time_from_90_degrees():
    (track,) = read_traffic_json(DATA / "adsb/rega_zh.json.gz")
    scenario = tracks_to_scenario([track])
    own, intruder = scenario["vehicles"]
    speed = float(np.mean(track.ground_speed))
    assert own["speed"] == pytest.approx(speed, abs=1e-6)
    t = np.array(intruder["trajectory"]["t"])
    xy = np.array(intruder["trajectory"]["xy"])
    t_mid = 0.5 * t[-1]
    p_mid = np.array([np.interp(t_mid, t, xy[:, 0]), np.interp(t_mid, t, xy[:, 1])])
    start, goal = np.array(own["start"]), np.array(own["goal"])
    u = (goal - start) / np.linalg.norm(goal - start)
    assert start + u * speed * t_mid == pytest.approx(p_mid, abs=1e-3)  # same place, same time
    assert np.linalg.norm(goal - start) == pytest.approx(speed * t[-1], abs=1e-3)  # flies as long as the track
    # perpendicular to the track's direction around the mid time, the intruder on the ownship's right
    a = np.array([np.interp(t_mid - 10, t, xy[:, k]) for k in range(2)])
    b = np.array([np.interp(t_mid + 10, t, xy[:, k]) for k in range(2)])
    d = (b - a) / np.linalg.norm(b - a)
    assert abs(float(np.dot(u, d))) < 1e-6
    assert u[0] * d[1] - u[1] * d[0] > 0  # the track heads to the ownship's left: it comes from the right
    assert "90 deg clockwise" in scenario["about"] and "collision course" in scenario["about"]
    assert scenario["origin_lonlat"] == pytest.approx(
        [0.5 * (track.lonlat[:, 0].min() + track.lonlat[:, 0].max()), 0.5 * (track.lonlat[:, 1].min() + track.lonlat[:, 1].max())]
    )


def test_opensky_states(tmp_path):
    tracks = read_opensky_csv(DATA / "adsb/opensky_states_synthetic.csv")
    east, north = tracks
    assert east.t.size == 12  # 13 states, one repeat of the previous position dropped
    assert north.t.size == 12  # 13 states, one without a position skipped
    assert np.all(np.diff(east.t) > 0)
    assert north.velocity[0] == pytest.approx([0.0, 60.0], abs=1e-9)
    scenario = tracks_to_scenario(tracks)
    own = scenario["vehicles"][0]
    assert own["id"] == "ownship" and len(scenario["vehicles"]) == 3
    assert own["speed"] == pytest.approx(70.0)  # the longest track is the first (tie on duration, more samples)
    assert "OpenSky" in scenario["about"] and "SWR100" in scenario["about"]


def test_opensky_bad_rows(tmp_path):
    text = (DATA / "adsb/opensky_states_synthetic.csv").read_text().splitlines()
    short = tmp_path / "short.csv"
    short.write_text("\n".join(text[:5] + [text[5].rsplit(",", 3)[0]] + text[6:]) + "\n")
    with pytest.raises(ImportFormatError, match=r"short\.csv line 6: expected 16 columns, got 13"):
        read_opensky_csv(short)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(text[:3] + [text[3].replace("70.00", "fast", 1)] + text[4:]) + "\n")
    with pytest.raises(ImportFormatError, match=r"bad\.csv line 4: column 'velocity': 'fast' is not a number"):
        read_opensky_csv(bad)
    other = tmp_path / "other.csv"
    other.write_text("a,b,c\n1,2,3\n")
    with pytest.raises(ImportFormatError, match=r"other\.csv line 1: header has no time, icao24, lat, lon column"):
        read_opensky_csv(other)
