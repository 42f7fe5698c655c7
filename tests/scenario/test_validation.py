"""Scenario validation: each bad input names its field and the problem."""
import copy
import json

import pytest

from uavdaa.scenario import ScenarioError, load_scenario, scenario_from_dict
from uavdaa.scenario.builtin import builtin_dict, builtin_names


def paper():
    return builtin_dict("paper")


def mutate(fn):
    d = copy.deepcopy(paper())
    fn(d)
    return d


CASES = [
    ("unknown top-level key", lambda d: d.update(vehicels=[]), r"vehicels: unknown key"),
    ("typo in parameters", lambda d: d["parameters"].update(R_0=3), r"parameters\.R_0: unknown key"),
    ("typo in sensor", lambda d: d["parameters"]["sensor"].update(sigmaa=3), r"parameters\.sensor\.sigmaa: unknown key"),
    ("wrong format", lambda d: d.update(format="other/2"), r"format: must be"),
    ("missing vehicles", lambda d: d.pop("vehicles"), r"vehicles: missing"),
    ("negative speed", lambda d: d["vehicles"][0].update(speed=-3), r"vehicles\[0\]\.speed: must be positive"),
    ("zero speed", lambda d: d["vehicles"][1].update(speed=0), r"vehicles\[1\]\.speed: must be positive"),
    ("NaN coordinate", lambda d: d["vehicles"][0].update(start=[float("nan"), 0]), r"vehicles\[0\]\.start\[0\]: must be finite"),
    ("infinite R0", lambda d: d["parameters"].update(R0=float("inf")), r"parameters\.R0: must be finite"),
    ("string number", lambda d: d["parameters"].update(dt="0.1"), r"parameters\.dt: expected a number"),
    ("self-intersecting polygon", lambda d: d["obstacles"][0].update(vertices=[[0, 0], [10, 10], [10, 0], [0, 10]]),
     r"obstacles\[0\]\.vertices: polygon 'nfz_west' is self-intersecting"),
    ("two distinct vertices", lambda d: d["obstacles"][1].update(vertices=[[0, 0], [10, 0], [0, 0], [10, 0]]),
     r"obstacles\[1\]\.vertices: needs at least 3 distinct vertices"),
    ("too few vertices", lambda d: d["obstacles"][1].update(vertices=[[0, 0], [10, 0]]), r"obstacles\[1\]\.vertices: needs at least 3"),
    ("start inside obstacle", lambda d: d["vehicles"][0].update(start=[0, 0]), r"vehicles\[0\]\.start: .* inside obstacle 'hangars'"),
    ("goal inside obstacle", lambda d: d["vehicles"][1].update(goal=[300, 100]), r"vehicles\[1\]\.goal: .* inside obstacle 'nfz_east'"),
    ("duplicate id", lambda d: d["vehicles"][1].update(id="ownship"), r"vehicles\[1\]\.id: duplicate id"),
    ("vehicles on top of each other", lambda d: d["vehicles"][1].update(start=[-693.0, 0.0]), r"vehicles\[1\]\.start: same start"),
    ("bad guidance", lambda d: d["vehicles"][0].update(guidance="magic"), r"vehicles\[0\]\.guidance: must be one of"),
    ("bad sees", lambda d: d["vehicles"][0].update(sees="everything"), r"vehicles\[0\]\.sees: must be one of"),
    ("bad filter", lambda d: d["parameters"]["sensor"].update(filter="median"), r"parameters\.sensor\.filter: must be one of"),
    ("negative sigma", lambda d: d["parameters"]["sensor"].update(sigma=-1), r"parameters\.sensor\.sigma: must be non-negative"),
    ("vertices not a list", lambda d: d["obstacles"][0].update(vertices="square"), r"obstacles\[0\]\.vertices: expected a list"),
    ("point of three", lambda d: d["vehicles"][0].update(goal=[1, 2, 3]), r"vehicles\[0\]\.goal: expected \[x, y\]"),
    ("scripted ownship", lambda d: d["vehicles"][0].update(guidance="scripted", trajectory={"t": [0, 1], "xy": [[0, 0], [1, 1]]}),
     r"vehicles\[0\]"),
    ("non-increasing times", lambda d: d["vehicles"][1].update(guidance="scripted", trajectory={"t": [0, 1, 1], "xy": [[0, 0], [1, 1], [2, 2]]}),
     r"vehicles\[1\]\.trajectory\.t\[2\]: times must increase"),
    ("top level is a list", lambda d: d.clear(), r"vehicles: missing|format: missing"),
]


@pytest.mark.parametrize("label,fn,pattern", CASES, ids=[c[0] for c in CASES])
def test_each_bad_input_names_its_field(label, fn, pattern):
    with pytest.raises(ScenarioError, match=pattern) as e:
        scenario_from_dict(mutate(fn))
    assert "\n" not in str(e.value)


def test_builtins_are_valid_and_listed():
    names = [n for n, _ in builtin_names()]
    for n in names:
        if n == "ring:N":
            n = "ring:4"
        if n == "utm:DENSITY":
            n = "utm:1,size=2,window=30"
        sc = load_scenario(n)
        assert sc.vehicles
    assert "paper" in names and "fleet9" in names


def test_orientation_is_normalised():
    cw = mutate(lambda d: d["obstacles"][0].update(vertices=d["obstacles"][0]["vertices"][::-1]))
    a = scenario_from_dict(cw).obstacles[0].vertices
    b = scenario_from_dict(paper()).obstacles[0].vertices
    assert sorted(map(tuple, a.tolist())) == sorted(map(tuple, b.tolist()))


def test_yaml_and_json_carry_the_same_content(tmp_path):
    import yaml

    (tmp_path / "s.json").write_text(json.dumps(paper()))
    (tmp_path / "s.yaml").write_text(yaml.safe_dump(paper()))
    a, b = load_scenario(tmp_path / "s.json"), load_scenario(tmp_path / "s.yaml")
    assert a.to_dict() == b.to_dict()


def test_file_errors_name_the_file_and_line(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text('{"format": "uavdaa-scenario/1",\n "name": 3,\n}')
    with pytest.raises(ScenarioError, match=r"bad.json line 3: invalid JSON"):
        load_scenario(p)
    p.write_text(json.dumps(mutate(lambda d: d["vehicles"][0].update(speed=-1))))
    with pytest.raises(ScenarioError, match=r"bad.json: vehicles\[0\]\.speed"):
        load_scenario(p)
    y = tmp_path / "bad.yaml"
    y.write_text("format: [unclosed\n")
    with pytest.raises(ScenarioError, match=r"bad.yaml line \d+: invalid YAML"):
        load_scenario(y)
    with pytest.raises(ScenarioError, match="no such file or built-in"):
        load_scenario(tmp_path / "missing.json")


def test_yaml_is_loaded_safely(tmp_path):
    y = tmp_path / "evil.yaml"
    y.write_text("!!python/object/apply:os.system ['echo hacked']\n")
    with pytest.raises(ScenarioError, match="invalid YAML"):
        load_scenario(y)


def test_overrides_by_path():
    sc = load_scenario("paper", overrides=["parameters.sensor.sigma=20", "vehicles.1.speed=20"])
    assert sc.parameters.sensor.sigma == 20 and sc.vehicles[1].speed == 20
    with pytest.raises(ScenarioError, match="expected key=value"):
        load_scenario("paper", overrides=["sigma"])
    with pytest.raises(ScenarioError, match=r"parameters\.sensor\.sigmaa: unknown key"):
        load_scenario("paper", overrides=["parameters.sensor.sigmaa=3"])
    with pytest.raises(ScenarioError, match="no item"):
        load_scenario("paper", overrides=["vehicles.7.speed=3"])


def test_separation_presets():
    d = mutate(lambda d: (d["parameters"].pop("R0"), d["parameters"].update(separation="well_clear")))
    assert scenario_from_dict(d).parameters.R0 == pytest.approx(609.6)
    d = mutate(lambda d: (d["parameters"].pop("R0"), d["parameters"].update(separation="nmac")))
    assert scenario_from_dict(d).parameters.R0 == pytest.approx(152.4)


def test_referenced_files_stay_in_the_scenario_folder(tmp_path):
    import shutil
    from pathlib import Path

    data = Path(__file__).resolve().parents[1] / "data"
    (tmp_path / "sc").mkdir()
    shutil.copy(data / "geozones/cis_source_sample_ed269.json", tmp_path / "sc" / "zone.json")
    shutil.copy(data / "geozones/cis_source_sample_ed269.json", tmp_path / "outside.json")
    d = paper()
    d["origin_lonlat"] = [6.1432, 46.2044]
    d["zones_files"] = ["zone.json"]
    f = tmp_path / "sc" / "s.json"
    f.write_text(json.dumps(d))
    sc = load_scenario(f)
    assert len(sc.obstacles) == 4
    d["zones_files"] = ["../outside.json"]
    f.write_text(json.dumps(d))
    with pytest.raises(ScenarioError, match=r"zones_files\[0\]: '../outside.json' is outside the scenario's folder"):
        load_scenario(f)
    d["zones_files"] = [str(tmp_path / "outside.json")]
    f.write_text(json.dumps(d))
    with pytest.raises(ScenarioError, match="outside the scenario's folder"):
        load_scenario(f)
    d["zones_files"] = ["missing.json"]
    f.write_text(json.dumps(d))
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario(f)
