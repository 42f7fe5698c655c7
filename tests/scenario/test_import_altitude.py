"""ADS-B altitudes: the ISA against its published table, QNH and geoid conversions, the real files."""
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.cli.main import main
from uavdaa.errors import ValidationError
from uavdaa.scenario.importers import import_file, read_opensky_csv, read_traffic_json
from uavdaa.scenario.importers.altitude import (
    AltitudeChoice,
    estimate_qnh,
    geoid_undulation,
    isa_pressure,
    isa_pressure_altitude,
    pressure_altitude_to_amsl,
)

DATA = Path(__file__).resolve().parents[1] / "data" / "adsb"
REGA = DATA / "rega_zh.json.gz"
OPENSKY = DATA / "opensky_states_synthetic.csv"
FT = 0.3048

# ICAO Doc 7488 / U.S. Standard Atmosphere 1976 at geopotential height (m): pressure (Pa), as printed
ISA_TABLE = [(0, 101325.0), (1000, 89874.6), (2000, 79495.2), (3000, 70108.5), (5000, 54019.9), (8000, 35599.8),
             (11000, 22632.1), (15000, 12044.6), (20000, 5474.89), (32000, 868.019), (47000, 110.906)]
# flight levels (pressure altitude, hundreds of ft) and their standard pressures (hPa), as in altimetry tables
FL_TABLE = [(100, 696.8), (180, 506.0), (300, 300.9), (390, 196.8)]


@pytest.mark.parametrize("h, p", ISA_TABLE)
def test_isa_pressure_matches_the_published_table(h, p):
    assert isa_pressure(h) == pytest.approx(p, rel=1e-5)
    assert isa_pressure_altitude(p) == pytest.approx(h, abs=0.5)  # the table's digits: under a metre


@pytest.mark.parametrize("fl, hpa", FL_TABLE)
def test_flight_levels(fl, hpa):
    assert isa_pressure(fl * 100 * FT) / 100 == pytest.approx(hpa, abs=0.05)


@settings(max_examples=200, deadline=None)
@given(st.floats(-500.0, 50000.0))
def test_pressure_altitude_inverts_the_isa(h):
    assert isa_pressure_altitude(isa_pressure(h)) == pytest.approx(h, abs=1e-6)


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 10000.0), st.floats(950.0, 1050.0))
def test_qnh_correction_is_the_altimeter_setting_formula(hp, qnh):
    # NWS: altimeter setting A = (p^n + K H)^(1/n), K = P0^n L / T0, n = R L / g0, solved for H
    n, L, T0, P0 = 287.05287 * 0.0065 / 9.80665, 0.0065, 288.15, 1013.25
    p = isa_pressure(hp) / 100
    if hp > 11000:
        return
    h = (qnh ** n - p ** n) / (P0 ** n * L / T0)
    assert pressure_altitude_to_amsl(hp, qnh) == pytest.approx(h, abs=1e-6)


def test_standard_setting_changes_nothing_and_one_hpa_is_about_8_m():
    assert pressure_altitude_to_amsl(1234.5, 1013.25) == pytest.approx(1234.5, abs=1e-9)
    # the altimetry rule of thumb: 1 hPa is about 27-30 ft (8.2-9 m) near sea level
    assert 8.2 < pressure_altitude_to_amsl(0.0, 1014.25) < 9.0


def test_estimate_qnh_recovers_a_known_setting():
    rng = np.random.default_rng(3)
    amsl = rng.uniform(300, 3000, 200)
    hp = amsl + isa_pressure_altitude(100 * 1021.4)  # what an aircraft's encoder reports at QNH 1021.4
    qnh, spread, used = estimate_qnh(hp, amsl + rng.normal(0, 3, 200))
    assert qnh == pytest.approx(1021.4, abs=0.2) and used == 200 and spread < 6
    assert estimate_qnh([np.nan], [1.0]) == (None, None, 0)


def test_choice_validation():
    with pytest.raises(ValidationError, match="needs the altimeter setting"):
        AltitudeChoice("baro", "AMSL")
    with pytest.raises(ValidationError, match="AGL needs terrain"):
        AltitudeChoice("geometric", "AGL")
    with pytest.raises(ValidationError, match="outside 870-1085"):
        AltitudeChoice("baro", "AMSL", qnh=500)
    with pytest.raises(ValidationError, match="applies only"):
        AltitudeChoice("geometric", "AMSL", qnh=1013)
    with pytest.raises(ValidationError, match="altitude source"):
        AltitudeChoice("radar")
    with pytest.raises(ValidationError, match="geoid undulation is used only"):
        AltitudeChoice("geometric", geoid_undulation=48.0)
    assert AltitudeChoice("geometric").scenario_reference == "WGS84"
    assert AltitudeChoice("baro").scenario_reference is None


# ---------------------------------------------------------------------------------------- real files
def _alt(tracks, icao):
    return next(t for t in tracks if t.id == icao).alt


def test_opensky_choices_by_hand():
    # the synthetic file: geoaltitude = baroaltitude + 45 m in every state
    baro = _alt(read_opensky_csv(OPENSKY, altitude=AltitudeChoice("baro")), "4b1814")
    geo = _alt(read_opensky_csv(OPENSKY, altitude=AltitudeChoice("geometric")), "4b1814")
    np.testing.assert_allclose(baro, 914.40)
    np.testing.assert_allclose(geo, 959.40)
    amsl = _alt(read_opensky_csv(OPENSKY, altitude=AltitudeChoice("geometric", "AMSL", geoid_undulation=47.5)), "4b1814")
    np.testing.assert_allclose(amsl, 959.40 - 47.5)
    # N = 45 m makes GNSS AMSL equal the pressure altitude: the estimated QNH is the standard one
    tracks = read_opensky_csv(OPENSKY, altitude=AltitudeChoice("baro", "AMSL", qnh="estimate", geoid_undulation=45.0))
    np.testing.assert_allclose(_alt(tracks, "3c6444"), 1219.20, atol=1e-6)
    assert any("QNH 1013.2 hPa estimated" in n for n in tracks[0].notes)
    wgs = _alt(read_opensky_csv(OPENSKY, altitude=AltitudeChoice("baro", "WGS84", qnh=1013.25, geoid_undulation=45.0)),
               "4b1814")
    np.testing.assert_allclose(wgs, 959.40, atol=1e-6)


def test_rega_track_estimated_qnh_agrees_with_its_gnss_altitude():
    """The real REGA1 track: pressure altitude through the estimated QNH lands on the GNSS AMSL altitude."""
    raw = json.loads(__import__("gzip").open(REGA).read())
    baro = np.array([r["altitude"] for r in raw]) * FT
    geo = np.array([r["geoaltitude"] for r in raw]) * FT
    N = 48.6  # user-given (no geoid grid installed); roughly EGM2008 near Zurich
    tr = read_traffic_json(REGA, altitude=AltitudeChoice("baro", "AMSL", qnh="estimate", geoid_undulation=N))[0]
    assert tr.alt_reference == "AMSL"
    note = next(n for n in tr.notes if "QNH" in n)
    qnh = float(note.split("QNH ")[1].split(" hPa")[0])
    assert 990 < qnh < 1040  # a sea-level pressure
    err = tr.alt - (geo[: tr.alt.size] - N)
    assert abs(np.median(err)) < 2.0  # median by construction, to the rounding of QNH
    assert np.percentile(np.abs(err), 90) < 25.0  # the file's geo-baro difference moves by 125 ft (38 m)
    # pressure altitude unconverted is the old reading of the file
    tr0 = read_traffic_json(REGA)[0]
    np.testing.assert_array_equal(read_traffic_json(REGA, altitude=AltitudeChoice("baro"))[0].alt, tr0.alt)
    np.testing.assert_allclose(tr0.alt, baro[: tr0.alt.size])


def test_scenario_states_the_reference_and_old_import_is_unchanged():
    old = import_file(OPENSKY)
    assert "altitude_reference" not in old["parameters"]
    new = import_file(OPENSKY, altitude_choice=AltitudeChoice("geometric"))
    assert new["parameters"]["altitude_reference"] == "WGS84"
    assert new["vehicles"][1]["trajectory"]["z"][0] == pytest.approx(959.40)
    with pytest.raises(ValidationError, match="applies to ADS-B files"):
        import_file(DATA.parent / "daidalus" / "H1.daa", altitude_choice=AltitudeChoice("geometric"))


def test_geoid_grid_absent_or_present():
    n, label = geoid_undulation([8.5], [47.4])
    if n is None:  # no grid installed: the user must give N
        with pytest.raises(ValidationError, match="--geoid-undulation"):
            read_opensky_csv(OPENSKY, altitude=AltitudeChoice("geometric", "AMSL"))
    else:  # a grid: Switzerland's geoid is 46-52 m above the ellipsoid
        assert 44 < float(n[0]) < 54 and label in ("EGM2008", "EGM96")


@pytest.mark.parametrize("args, message", [
    (["--altitude", "radar"], "--altitude: expected one of baro, geometric, got 'radar'"),
    (["--altitude-reference", "QFE"], "--altitude-reference: expected one of AMSL, WGS84"),
    (["--qnh", "high", "--altitude-reference", "AMSL"], "--qnh: expected a number"),
    (["--altitude-reference", "AMSL"], "needs the altimeter setting"),
])
def test_cli_bad_options_one_line_exit_2(args, message, capsys):
    assert main(["import", str(OPENSKY), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and err.startswith("uavdaa: error:")


def test_cli_missing_column_one_line_exit_2(tmp_path, capsys):
    lines = OPENSKY.read_text().splitlines()
    header = [i for i, line in enumerate(lines) if line.startswith("time,")][0]
    cut = [",".join(f for k, f in enumerate(line.split(",")) if k != 13) if i >= header else line
           for i, line in enumerate(lines)]
    path = tmp_path / "nogeo.csv"
    path.write_text("\n".join(cut) + "\n")
    assert main(["import", str(path), "--altitude", "geometric"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "nogeo.csv line 3: no 'geoaltitude' column" in err


def test_cli_converts_and_writes_the_reference(tmp_path, capsys):
    out = tmp_path / "s.json"
    assert main(["import", str(REGA), "--altitude", "baro", "--altitude-reference", "AMSL", "--qnh", "1020",
                 "--out", str(out)]) == 0
    d = json.loads(out.read_text())
    assert d["parameters"]["altitude_reference"] == "AMSL"
    z0 = json.loads(__import__("gzip").open(REGA).read())[0]["altitude"] * FT
    assert d["vehicles"][1]["trajectory"]["z"][0] == pytest.approx(z0 - isa_pressure_altitude(102000.0), abs=1e-3)
