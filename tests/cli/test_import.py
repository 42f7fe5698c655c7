"""Real inputs through the command line: every sample imports and flies end to end."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parents[1] / "data"
SAMPLES = sorted(
    str(p.relative_to(DATA)) for folder in ("geozones", "daidalus", "mitll-encounters", "adsb")
    for p in (DATA / folder).iterdir() if p.is_file()
)


def uavdaa(*args):
    return subprocess.run([sys.executable, "-m", "uavdaa", *args], capture_output=True, text=True, env=os.environ.copy())


@pytest.mark.parametrize("rel", SAMPLES)
def test_sample_imports_and_runs(rel, tmp_path):
    out = tmp_path / "s.json"
    p = uavdaa("import", str(DATA / rel), "--out", str(out))
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert d["format"] == "uavdaa-scenario/1" and d["about"]
    r = uavdaa("run", str(out), "--json")
    assert r.returncode == 0, r.stderr
    m = json.loads(r.stdout)
    assert m["arrived"], (rel, m)
    assert m["steps"] > 0


def test_zones_and_traffic_added_to_a_scenario(tmp_path):
    # the ED-269 sample zone and the MIT LL encounter, placed about the paper scenario's origin
    base = tmp_path / "base.json"
    d = json.loads(uavdaa("scenarios", "--show", "paper").stdout)
    d["origin_lonlat"] = [6.1432, 46.2044]  # Geneva, where the ED-269 sample zone lies
    base.write_text(json.dumps(d))
    p = uavdaa("run", str(base), "--zones", str(DATA / "geozones/cis_source_sample_ed269.json"), "--json")
    assert p.returncode == 0, p.stderr
    p = uavdaa("run", "head-on", "--traffic", str(DATA / "mitll-encounters/1.txt"))
    assert p.returncode == 2 and "no origin_lonlat" in p.stderr
    p = uavdaa("run", str(base), "--traffic", str(DATA / "adsb/rega_zh.json.gz"), "--json")
    assert p.returncode == 0, p.stderr


@pytest.mark.parametrize("content,pattern", [
    ("", "bad.json"),
    ('{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"name": "bow"}, "geometry": '
     '{"type": "Polygon", "coordinates": [[[6.0, 46.0], [6.01, 46.01], [6.01, 46.0], [6.0, 46.01], [6.0, 46.0]]]}}]}',
     "bad.json"),
    ("{not json", "bad.json"),
])
def test_malformed_files_are_one_line_exit_2(tmp_path, content, pattern):
    f = tmp_path / "bad.json"
    f.write_text(content)
    p = uavdaa("import", str(f))
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and pattern in lines[0] and "Traceback" not in p.stderr


def test_import_origin_is_checked():
    p = uavdaa("import", str(DATA / "geozones/cis_source_sample_ed269.json"), "--origin", "east")
    assert p.returncode == 2 and "--origin" in p.stderr
