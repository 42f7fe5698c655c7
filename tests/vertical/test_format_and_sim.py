"""The vertical dimension (issue 13): scenario keys, kinematics, zones by band and cylinder separation."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavdaa.kinematics import altitude_capture_rate, vertical_step
from uavdaa.scenario.io import load_scenario
from uavdaa.scenario.model import FT, ScenarioError, scenario_from_dict
from uavdaa.sim.engine import simulate
from uavdaa.sim.fleet import fleet_unsupported
from uavdaa.sim.setup import zones_in_band


def base(**params):
    return {
        "format": "uavdaa-scenario/1", "name": "v",
        "parameters": dict({"R0": 50.0, "time_limit": 60.0, "sensor": {"sigma": 0.0, "filter": "none"}}, **params),
        "vehicles": [
            {"id": "own", "start": [0, 0], "goal": [1000, 0], "speed": 20.0, "guidance": "straight"},
            {"id": "b", "start": [1000, 0], "goal": [0, 0], "speed": 20.0, "guidance": "straight", "sees": "none"},
        ],
    }


def test_2d_dict_unchanged_by_the_new_keys():
    d = load_scenario("paper").to_dict()
    assert "h0" not in d["parameters"] and "sigma_z" not in d["parameters"]["sensor"]
    assert all("altitude_m" not in v for v in d["vehicles"])


def test_round_trip_of_3d_keys():
    d = base(h0=30.0)
    d["parameters"]["sensor"]["sigma_z"] = 4.0
    d["vehicles"][0].update(altitude_m=100.0, goal_altitude_m=150.0, vertical_speed={"climb": 3.0, "descent": 1.0})
    d["vehicles"][1] = {"id": "b", "guidance": "scripted",
                        "trajectory": {"t": [0, 60], "xy": [[1000, 0], [0, 0]], "z": [90, 130], "sigma_z": [1, 2]}}
    sc = scenario_from_dict(d)
    again = scenario_from_dict(sc.to_dict())
    assert again.parameters.h0 == 30.0 and again.parameters.sensor.sigma_z == 4.0
    v0 = again.vehicles[0]
    assert (v0.altitude, v0.goal_altitude, v0.climb_rate, v0.descent_rate) == (100.0, 150.0, 3.0, 1.0)
    tr = again.vehicles[1].trajectory
    assert tr.at_z(30.0) == (110.0, 40 / 60, 1.5)
    assert again.vehicles[1].start_altitude == 90.0


@pytest.mark.parametrize("patch, where", [
    (lambda d: d["parameters"].update(h0=-1), "parameters.h0: must be positive"),
    (lambda d: d["parameters"]["sensor"].update(sigma_z=-2), "parameters.sensor.sigma_z: must be non-negative"),
    (lambda d: d["vehicles"][0].update(vertical_speed={"climb": -1}), "vehicles[0].vertical_speed.climb"),
    (lambda d: d["vehicles"][0].update(vertical_speed={"up": 1}), "vehicles[0].vertical_speed.up: unknown key"),
    (lambda d: d["vehicles"][0].update(altitude_m="high"), "vehicles[0].altitude_m: expected a number"),
    (lambda d: d["vehicles"].__setitem__(1, {"id": "b", "guidance": "scripted", "trajectory": {
        "t": [0, 1], "xy": [[0, 1], [1, 1]], "z": [1]}}), "vehicles[1].trajectory.z: has 1 values for 2 times"),
    (lambda d: d["vehicles"].__setitem__(1, {"id": "b", "guidance": "scripted", "trajectory": {
        "t": [0, 1], "xy": [[0, 1], [1, 1]], "sigma_z": [1, 1]}}), "vehicles[1].trajectory.sigma_z: given without z"),
    (lambda d: d["vehicles"].__setitem__(1, {"id": "b", "guidance": "scripted", "goal_altitude_m": 3, "trajectory": {
        "t": [0, 1], "xy": [[0, 1], [1, 1]]}}), "vehicles[1].goal_altitude_m: a 'scripted' vehicle"),
])
def test_bad_vertical_keys_are_one_line_errors(patch, where):
    d = base()
    patch(d)
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(d)
    assert where in str(e.value) and "\n" not in str(e.value)


def test_do365_presets_are_cylinders():
    p = scenario_from_dict(base(separation="do365", R0=None)).parameters
    assert (p.R0, p.h0) == (4000 * FT, 450 * FT)
    p = scenario_from_dict(base(separation="do365-noncoop", R0=None)).parameters
    assert (p.R0, p.h0) == (2200 * FT, 450 * FT)
    assert scenario_from_dict(base(separation="well_clear", R0=None)).parameters.h0 is None


@settings(max_examples=200, deadline=None)
@given(z=st.floats(-1e3, 1e3), cmd=st.floats(-50, 50), climb=st.floats(0, 10), descent=st.floats(0, 10),
       dt=st.floats(0.01, 2))
def test_vertical_step_is_bounded_and_exact(z, cmd, climb, descent, dt):
    z1, w = vertical_step(z, cmd, climb, descent, dt)
    assert -descent <= w <= climb
    assert w == (cmd if -descent <= cmd <= climb else (climb if cmd > climb else -descent))
    assert z1 == pytest.approx(z + w * dt, abs=1e-9)


@settings(max_examples=200, deadline=None)
@given(z=st.floats(-1e3, 1e3), target=st.floats(-1e3, 1e3), gain=st.floats(0.01, 5), dt=st.floats(0.01, 2))
def test_altitude_capture_never_overshoots(z, target, gain, dt):
    w = float(altitude_capture_rate(z, target, gain, 3.0, 2.0, dt))
    z1 = z + w * dt
    assert min(z, target) - 1e-9 <= z1 <= max(z, target) + 1e-9


def _zone(lo, hi, ref=None):
    from uavdaa.scenario.model import Obstacle

    return Obstacle(name="z", vertices=np.zeros((3, 2)), lower_limit_m=lo, upper_limit_m=hi, vertical_reference=ref)


def test_zones_in_band_overfly_low_avoid_high():
    zones = [_zone(0, 60), _zone(100, 300), _zone(None, None), _zone(0, 60, "AMSL")]
    assert zones_in_band(zones, 120.0, 30.0, "AGL").tolist() == [False, True, True, True]
    assert zones_in_band(zones, 90.0, 30.0).tolist() == [True, True, True, True]  # band [60, 120] touches both
    assert zones_in_band(zones, 40.0, 30.0).tolist() == [True, False, True, True]


def test_fleet_refuses_3d_by_name():
    why = fleet_unsupported(scenario_from_dict(base(h0=30.0)))
    assert "3-D" in why
    r = simulate(scenario_from_dict(base(h0=30.0)), engine="auto", record_decisions=False)
    assert r.engine == "step" and r.altitudes is not None


@pytest.mark.parametrize("dz, lost", [(0.0, True), (29.0, True), (31.0, False), (200.0, False)])
def test_cylinder_loss_of_separation_head_on(dz, lost):
    d = base(h0=30.0)
    d["vehicles"][0]["altitude_m"] = 100.0
    d["vehicles"][1]["altitude_m"] = 100.0 + dz
    m = simulate(scenario_from_dict(d)).metrics()
    assert m["loss_of_separation"] is lost
    assert m["closest_3d_vertical_m"] == pytest.approx(dz)
    # straight head-on at 40 m/s closing: within R0 = 50 m for 100 / 40 = 2.5 s (one step either side)
    assert (m["time_separation_lost_s"] > 2.3) is lost and m["time_separation_lost_s"] < 2.7
    assert m["min_separation_vehicles_m"] < 50.0  # the horizontal metric stays horizontal


def test_goal_altitude_climb_at_the_limit():
    d = base(h0=30.0)
    d["vehicles"][0].update(altitude_m=100.0, goal_altitude_m=150.0, vertical_speed={"climb": 2.0, "descent": 1.0})
    r = simulate(scenario_from_dict(d))
    t = r.times
    expect = 100.0 + 2.0 * t
    ok = ~np.isnan(r.altitudes[:, 0]) & (expect <= 148.0)  # at the limit until K |error| < 2 m/s
    np.testing.assert_allclose(r.altitudes[ok, 0], expect[ok], atol=1e-9)
    z = r.altitudes[~np.isnan(r.altitudes[:, 0]), 0]
    assert np.all(np.diff(z) >= 0) and z.max() <= 150.0 and z[-1] == pytest.approx(150.0, abs=1e-3)
    assert r.metrics()["max_altitude_deviation_m"] == pytest.approx(0.0, abs=1e-9)


def test_scripted_track_flies_its_z():
    d = base(h0=30.0)
    d["vehicles"][1] = {"id": "b", "guidance": "scripted",
                        "trajectory": {"t": [0, 50], "xy": [[1000, 100], [0, 100]], "z": [0, 500]}}
    r = simulate(scenario_from_dict(d))
    k = 100  # t = 10 s
    assert r.altitudes[k, 1] == pytest.approx(100.0)


def test_without_h0_the_altitudes_change_nothing():
    d = base()
    r2 = simulate(scenario_from_dict(d))
    d["vehicles"][0]["altitude_m"] = 100.0
    d["vehicles"][1]["altitude_m"] = 900.0
    r = simulate(scenario_from_dict(d))
    assert r.altitudes is None
    np.testing.assert_array_equal(r.positions, r2.positions)
    drop = ("compute_time_s", "fleet_compute_time_s")
    assert {k: v for k, v in r.metrics().items() if k not in drop} == {k: v for k, v in r2.metrics().items() if k not in drop}


def test_imported_encounter_keeps_altitude_and_flies_3d():
    from pathlib import Path

    from uavdaa.cli.import_ import closest_approach_lines
    from uavdaa.scenario.importers import import_file

    d = import_file(Path(__file__).resolve().parents[1] / "data" / "daidalus" / "H1_SUM.daa")
    assert "altitude_m" in d["vehicles"][0] and "z" in d["vehicles"][1]["trajectory"]
    assert scenario_from_dict(d).parameters.h0 is None  # 2-D until h0 is set
    d["parameters"]["h0"] = 137.16
    sc = scenario_from_dict(d)
    assert sc.parameters.is_3d and sc.vehicles[1].trajectory.z is not None
    lines = closest_approach_lines(sc.about)
    assert len(lines) == len(sc.vehicles) - 1 and all("vertical separation" in s for s in lines)


def test_the_2d_loop_refuses_a_3d_scenario_by_name():
    from uavdaa.sim.engine import Simulation

    with pytest.raises(ValueError, match="is 3-D"):
        Simulation(scenario_from_dict(base(h0=30.0)))
