"""DAIDALUS and MIT LL encounter files: units by hand, sigmas, the ownship rule, tracks to scenario."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pyproj import Geod

from uavdaa.scenario.importers import ImportFormatError, read_daidalus, read_mitll, tracks_to_scenario
from uavdaa.scenario.importers.units import lookup_unit

DATA = Path(__file__).resolve().parents[1] / "data"
GEOD = Geod(ellps="WGS84")
KNOT = 1852.0 / 3600.0
FT = 0.3048
NMI = 1852.0


def test_daidalus_lat_lon_knots_by_hand():
    # H1.daa line 2: "unitless, [deg], [deg], [ft], [knot], [knot], [fpm], [s]"
    # line 3: "Ownship, 33.814939600000000, -117.000000000000000, 17000.0, 0.0, 200.0, 0.0, 0.000000"
    # line 5: "Ownship, 33.815867180459080, -117.000000000000000, 17000.0, 0.0, 200.0, 0.0, 1.000000"
    # line 4: "Intruder, 34.557536610000000, -117.002841250000000, 17000.0, 0.000000000000073, -600.0, 0.0, 0.0"
    own, intruder = read_daidalus(DATA / "daidalus/H1.daa")
    assert own.id == "Ownship" and own.role == "ownship" and intruder.id == "Intruder"
    assert own.lonlat[0] == pytest.approx([-117.0, 33.8149396], abs=1e-12)
    assert own.alt[0] == pytest.approx(17000 * 0.3048)  # 5181.6 m
    assert own.velocity[0] == pytest.approx([0.0, 200 * 1852 / 3600])  # 102.888... m/s north
    assert intruder.velocity[0] == pytest.approx([0.0, -600 * 1852 / 3600], abs=1e-9)
    assert own.t[:2].tolist() == [0.0, 1.0]
    # one second at 200 knot north: the projected step is the geodesic one (102.9 m), due north
    scenario = tracks_to_scenario([own, intruder])
    _, _, dist = GEOD.inv(-117.0, 33.8149396, -117.0, 33.81586718045908)
    start = np.array(scenario["vehicles"][0]["start"])
    assert dist == pytest.approx(102.89, abs=0.05)
    assert scenario["vehicles"][0]["speed"] == pytest.approx(200 * KNOT, abs=1e-6)
    traj = scenario["vehicles"][1]["trajectory"]
    assert np.hypot(*(np.array(traj["xy"][1]) - traj["xy"][0])) == pytest.approx(
        GEOD.inv(-117.00284125, 34.55753661, -117.00284125, 34.55475411854633)[2], abs=2e-3)
    assert start.shape == (2,)


def test_daidalus_xyz_nautical_miles_by_hand():
    # H0_0_120.xyz line 3: "[none] [nmi] [nmi] [ft] [deg] [knot] [fpm] ... [s] ..."
    # line 4: "Ownship, -3.333333, 0.0, 15000.0, 90.0, 120.0, 0.0, 90.0, 120.0, 0.0, 1, 0.0, ..."
    # line 5: "Intruder, 5.0, 0.5, 15000.0, 270.0, 180.0, 0.0, 270.0, 180.0, 0.0, 1, 0.0, ..."
    own, intruder = read_daidalus(DATA / "daidalus/H0_0_120.xyz")
    assert own.xy[0] == pytest.approx([-3.333333 * 1852.0, 0.0])  # -6173.332716 m
    assert intruder.xy[0] == pytest.approx([5.0 * 1852.0, 0.5 * 1852.0])  # (9260, 926) m
    assert own.velocity[0] == pytest.approx([120 * KNOT, 0.0], abs=1e-9)  # trk 90 deg = east
    assert intruder.velocity[0] == pytest.approx([-180 * KNOT, 0.0], abs=1e-9)
    assert own.alt[0] == pytest.approx(15000 * FT)
    assert own.sigma_xy is None  # the sigma columns are all zero: no information
    scenario = tracks_to_scenario([own, intruder])
    assert scenario["vehicles"][0]["start"] == pytest.approx([-6173.3327, 0.0])
    assert scenario["vehicles"][1]["trajectory"]["xy"][0] == pytest.approx([9260.0, 926.0])


def test_mitll_feet_radians_and_ftps_by_hand():
    # 1.txt line 2: "unitless, [ft], [ft], [ft], [rad], [ftps], [ftps], [s]"
    # line 4: "OWNSHIP, 0.000, 15.621, 2759.320, 0.00, 156.23, 0.00, 0.1"
    own, intruder = read_mitll(DATA / "mitll-encounters/1.txt")
    assert own.id == "OWNSHIP" and own.role == "ownship" and intruder.id == "INTRUDER"
    assert own.t.size == 1800 and intruder.t.size == 1800
    assert own.xy[1] == pytest.approx([0.0, 15.621 * FT])  # 4.7612808 m
    assert own.alt[1] == pytest.approx(2759.320 * FT)
    assert own.velocity[1] == pytest.approx([0.0, 156.23 * FT])  # trk 0 rad = north, 47.619 m/s
    # last line: "INTRUDER, -3242.980, 25160.979, 2391.567, 5.22, 127.72, 0.00, 179.9"
    assert intruder.xy[-1] == pytest.approx([-3242.980 * FT, 25160.979 * FT])
    assert intruder.velocity[-1] == pytest.approx(127.72 * FT * np.array([np.sin(5.22), np.cos(5.22)]))
    assert intruder.t[-1] == pytest.approx(179.9)


def test_h1_sum_sigmas_come_through():
    # H1_SUM.daa line 2 units: s_EW_std, s_NS_std [nmi] ... v_EW_std, v_NS_std [nmi/s]
    # line 3 (ownship, t = 0): s_EW_std = s_NS_std = 0.020248380129590 nmi (37.5 m), v_EW_std 0.000674946004320 nmi/s
    # line 31 (Intruder_1, t = 27): s_EW_std = s_NS_std = 0.040766738660907 nmi (75.5 m)
    own, intruder = read_daidalus(DATA / "daidalus/H1_SUM.daa")
    assert own.sigma_xy[0] == pytest.approx([0.020248380129590 * NMI] * 2)
    assert own.sigma_xy[0] == pytest.approx([37.5, 37.5])
    assert own.sigma_velocity[0] == pytest.approx([0.000674946004320 * NMI] * 2)  # 1.25 m/s
    assert intruder.t[0] == 27.0
    assert intruder.sigma_xy[0] == pytest.approx([75.5, 75.5])
    scenario = tracks_to_scenario([own, intruder])
    traj = scenario["vehicles"][1]["trajectory"]
    assert traj["t"][0] == 27.0  # the common clock starts with the ownship at 0
    assert np.array(traj["sigma_xy"]) == pytest.approx(intruder.sigma_xy, abs=1e-4)
    assert scenario["parameters"]["sensor"]["sigma"] == 0.0
    assert "sigma_xy" in scenario["about"] and "s_EW_std" in scenario["about"]


def test_h1_sum_ownship_is_first_at_every_time():
    own, intruder = read_daidalus(DATA / "daidalus/H1_SUM.daa")
    assert own.id == "Ownship" and own.t.size == 230 and intruder.t.size == 203


@pytest.mark.parametrize("unit, dimension, factor", [
    ("deg", "angle", np.pi / 180), ("rad", "angle", 1.0), ("ft", "length", 0.3048), ("m", "length", 1.0),
    ("nmi", "length", 1852.0), ("NM", "length", 1852.0), ("km", "length", 1000.0), ("knot", "speed", KNOT),
    ("kn", "speed", KNOT), ("kts", "speed", KNOT), ("m/s", "speed", 1.0), ("fpm", "speed", 0.00508),
    ("ft/min", "speed", 0.00508), ("ft/s", "speed", 0.3048), ("ftps", "speed", 0.3048), ("nmi/s", "speed", 1852.0),
    ("s", "time", 1.0), ("min", "time", 60.0), ("none", "dimensionless", 1.0), ("unitless", "dimensionless", 1.0),
    ("Knot", "speed", KNOT), ("FT", "length", 0.3048),
])
def test_unit_table(unit, dimension, factor):
    assert lookup_unit(unit) == (dimension, pytest.approx(factor))


def _edit(tmp_path, source: str, name: str, edit) -> Path:
    lines = (DATA / source).read_text().splitlines()
    edit(lines)
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def test_units_other_than_the_samples(tmp_path):
    # the same H1 states written in metres, m/s and a [none] name column
    def to_metric(lines):
        lines[1] = "[none], [deg], [deg], [m], [m/s], [m/s], [m/s], [s]"
    path = _edit(tmp_path, "daidalus/H1.daa", "metric.daa", to_metric)
    own, _ = read_daidalus(path)
    assert own.alt[0] == 17000.0 and own.velocity[0] == pytest.approx([0.0, 200.0])


def test_no_units_row_takes_daidalus_defaults(tmp_path):
    path = _edit(tmp_path, "daidalus/H1.daa", "nounits.daa", lambda lines: lines.pop(1))
    own, _ = read_daidalus(path)
    assert own.alt[0] == pytest.approx(17000 * FT) and own.velocity[0] == pytest.approx([0.0, 200 * KNOT])
    assert any("no units row" in note for note in own.notes)


def test_ownship_must_be_first_at_each_time(tmp_path):
    def swap(lines):
        lines[6], lines[7] = lines[7], lines[6]  # t = 2 s: Intruder before Ownship
    path = _edit(tmp_path, "daidalus/H1.daa", "swapped.daa", swap)
    with pytest.raises(ImportFormatError, match=r"swapped\.daa line 7: first aircraft at time 2 s is 'Intruder'"):
        read_daidalus(path)


def test_repeated_name_quote_comments_parameters_and_aircraft_grouping(tmp_path):
    path = tmp_path / "hand.xyz"
    path.write_text(
        "# hand-made, grouped by aircraft as StateReader allows\n"
        "filetype = history\n"
        "NAME sx sy sz trk gs vs time   # trailing comment\n"
        "[none] [m] [m] [m] [deg] [m/s] [m/s] [s]\n"
        "own 0 0 100 90 10 0 0\n"
        '"   10 0 100 90 10 0 1\n'
        "\n"
        "intr 100 50 100 270 10 0 0\n"
        '"    90 50 100 270 10 0 1\n'
    )
    own, intr = read_daidalus(path)
    assert (own.id, intr.id) == ("own", "intr")
    assert own.xy.tolist() == [[0.0, 0.0], [10.0, 0.0]] and intr.xy.tolist() == [[100.0, 50.0], [90.0, 50.0]]
    assert intr.velocity[0] == pytest.approx([-10.0, 0.0], abs=1e-12)


def test_a_quote_name_that_repeats_into_a_time_clash(tmp_path):
    def quote(lines):
        lines[3] = lines[3].replace("Intruder", '"', 1)  # the t = 0 intruder row now repeats the ownship
    path = _edit(tmp_path, "daidalus/H1.daa", "quoted.daa", quote)
    with pytest.raises(ImportFormatError, match=r"quoted\.daa line 4: time 0 s of 'Ownship' is not after"):
        read_daidalus(path)


def test_mitll_needs_its_units_row(tmp_path):
    path = _edit(tmp_path, "mitll-encounters/1.txt", "nounits.txt", lambda lines: lines.pop(1))
    with pytest.raises(ImportFormatError, match=r"nounits\.txt line 1: no units row"):
        read_mitll(path)


def test_tracks_to_scenario_options():
    tracks = read_mitll(DATA / "mitll-encounters/2.txt")
    scenario = tracks_to_scenario(tracks, separation="nmac", name="mit2", origin=(-71.0, 42.0))
    assert scenario["name"] == "mit2" and scenario["parameters"]["separation"] == "nmac"
    assert scenario["origin_lonlat"] == [-71.0, 42.0]
    assert "does not say where its frame is" in scenario["about"]
    with pytest.raises(ValueError, match="separation"):
        tracks_to_scenario(tracks, separation="close")
    with pytest.raises(ValueError, match="ownship"):
        tracks_to_scenario(tracks + [tracks[0]])
