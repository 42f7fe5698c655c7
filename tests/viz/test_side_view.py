"""3-D runs get a side view (figures, trajectory SVG, replay player) and 2-D output stays as it was."""
from __future__ import annotations

import hashlib
import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

NS = "{http://www.w3.org/2000/svg}"


def scenario(h0=30.0):
    d = {
        "format": "uavdaa-scenario/1", "name": "side-view",
        "parameters": {"R0": 50.0, "time_limit": 60.0, "altitude_reference": "AGL",
                       "sensor": {"sigma": 0.0, "filter": "none"}},
        "obstacles": [
            {"name": "low", "vertices": [[300, -80], [450, -80], [450, 80], [300, 80]], "lower_limit_m": 0.0,
             "upper_limit_m": 60.0, "vertical_reference": "AGL"},
            {"name": "high", "vertices": [[650, 60], [800, 60], [800, 200], [650, 200]], "lower_limit_m": 80.0,
             "upper_limit_m": 200.0, "vertical_reference": "AGL"},
            {"name": "far", "vertices": [[900, -400], [950, -400], [950, -320], [900, -320]], "lower_limit_m": 0.0},
            {"name": "amsl", "vertices": [[1000, -60], [1050, -60], [1050, 60], [1000, 60]], "lower_limit_m": 400.0,
             "vertical_reference": "AMSL"},
        ],
        "vehicles": [
            {"id": "own", "start": [0, 0], "goal": [1200, 0], "speed": 20.0, "guidance": "dgc",
             "altitude_m": 100.0, "goal_altitude_m": 130.0},
            {"id": "b", "guidance": "scripted", "sees": "none",
             "trajectory": {"t": [0, 60], "xy": [[1200, 20], [0, 20]], "z": [160, 100]}},
        ],
    }
    if h0 is not None:
        d["parameters"]["h0"] = h0
    return d


@pytest.fixture(scope="module")
def runs():
    from uavdaa.scenario.model import scenario_from_dict
    from uavdaa.sim.engine import simulate

    return {dim: simulate(scenario_from_dict(scenario(h0)), seed=1) for dim, h0 in (("3d", 30.0), ("2d", None))}


def test_the_3d_replay_carries_altitudes_and_limits_the_2d_one_does_not(runs):
    r3, r2 = runs["3d"].replay_data(), runs["2d"].replay_data()
    assert r3["h0"] == 30.0 and r3["altitude_reference"] == "AGL"
    k = len(r3["frames"]) // 2
    step = round(r3["frames"][k]["t"] / runs["3d"].dt)
    assert r3["frames"][k]["alt"] == [round(float(z), 1) for z in runs["3d"].altitudes[step]]
    assert r3["frames"][0]["alt"][0] == 100.0 and r3["frames"][0]["alt"][1] == 160.0
    assert {o["name"]: (o["lower"], o["upper"], o["ref"]) for o in r3["obstacles"]}["high"] == (80.0, 200.0, "AGL")
    assert "h0" not in r2 and all("alt" not in f for f in r2["frames"])
    assert all(set(o) == {"name", "vertices"} for o in r2["obstacles"])
    assert all(set(f["dgc"]) == {"status", "side", "edge", "target", "theta_way", "by", "arcs", "Rp", "theorems"}
               for f in r2["frames"] if "dgc" in f)


def test_side_view_geometry_by_hand(runs):
    from uavdaa.viz.replay import side_view_geometry

    g = side_view_geometry(runs["3d"].replay_data())
    boxes = {b[5]: b for b in g["boxes"]}
    # route along +x from (0, 0): a zone's extent along it is its x extent; 'far' is 320 m off the route
    assert set(boxes) == {"low", "high", "amsl (AMSL: all altitudes)"}
    assert boxes["low"][:5] == (300.0, 450.0, 0.0, 60.0, False)
    assert boxes["high"][:5] == (650.0, 800.0, 80.0, 200.0, False)
    assert boxes["amsl (AMSL: all altitudes)"][2:5] == (None, None, True)
    own = [q for seg in g["paths"][0] for q in seg]
    assert own[0] == (0.0, 100.0) and own[-1][1] == pytest.approx(130.0, abs=0.1)
    b = [q for seg in g["paths"][1] for q in seg]
    assert b[0] == (1200.0, 160.0)


def test_the_trajectory_svg_puts_a_side_view_beside_the_plan_view(runs):
    from uavdaa.viz.replay import replay_svg

    root = ET.fromstring(replay_svg(runs["3d"].replay_data(), title="3-D"))
    side = root.find(f".//{NS}g[@class='side-view']")
    assert side is not None
    assert int(root.get("width")) > 720  # beside the 720-px plan view
    assert len(side.findall(f".//{NS}polyline[@class='side-path']")) == 2
    assert len(side.findall(f".//{NS}polygon[@class='side-h0-band']")) == 1
    assert len(side.findall(f".//{NS}rect[@class='side-zone']")) == 3
    texts = [t.text for t in side.iter(f"{NS}text")]
    assert "Altitude (m, AGL)" in texts and "Distance along the ownship's route (m)" in texts
    flat = ET.fromstring(replay_svg(runs["2d"].replay_data()))
    assert flat.find(f".//{NS}g[@class='side-view']") is None and flat.get("width") == "720"


def _handmade_2d():
    frames = []
    for k in range(40):
        t = k * 2.5
        own = [0.0 + 10 * t, 5 * math.sin(t / 10)]
        intr = [500.0 - 8 * t, 30.0] if k < 35 else [None, None]
        frames.append({"t": t, "pos": [own, intr], "est": [[None, None], [intr[0] and intr[0] + 3, intr[1] and intr[1] - 2]],
                       "sig": [None, 5.0], "hdg": [0.0, 3.1]})
    return {"scenario": "golden", "method": "dgc", "seed": 0, "R0": 50.0,
            "vehicles": [{"id": "own", "guidance": "dgc", "start": [0.0, 0.0], "goal": [1000.0, 0.0]},
                         {"id": "intr", "guidance": "scripted", "start": [500.0, 30.0], "goal": [0.0, 30.0]}],
            "obstacles": [{"name": "z1", "vertices": [[300.0, -100.0], [400.0, -100.0], [400.0, -40.0], [300.0, -40.0]]}],
            "frames": frames}


def test_2d_trajectory_svg_is_byte_for_byte_what_it_was():
    # sha256 of replay_svg's output for this replay, from the code before the side view (commit 5118a24)
    from uavdaa.viz.replay import replay_svg

    assert hashlib.sha256(replay_svg(_handmade_2d()).encode()).hexdigest() == \
        "88662bf3c312ecfee1492bba27451b6b04118168cb3a7e0c7d95ee2cc90a1bb0"
    assert hashlib.sha256(replay_svg(_handmade_2d(), title="T").encode()).hexdigest() == \
        "f0c71f0d1838745319ff45a01ec689b79fdc1ee6ee494394c35deb01cac24bb3"


def test_plot_run_adds_the_side_view_in_3d_only(runs):
    import matplotlib.pyplot as plt

    from uavdaa.viz.figures import plot_run

    fig3, fig2 = plot_run(runs["3d"]), plot_run(runs["2d"])
    try:
        assert len(fig3.axes) == 4 and len(fig2.axes) == 3
        side = fig3.axes[1]
        assert side.get_xlabel() == "Distance along the ownship's route (m)" and side.get_ylabel() == "Altitude (m, AGL)"
        zones = [p for p in side.patches if p.get_gid() == "side-zone"]
        assert sorted((p.get_x(), p.get_x() + p.get_width()) for p in zones)[:2] == [(300.0, 450.0), (650.0, 800.0)]
        assert [a.get_title() for a in fig2.axes] == ["(a) Trajectories", "(b) Heading angle",
                                                      "(c) Distance to obstacles and intruders"]
    finally:
        plt.close(fig3)
        plt.close(fig2)


# ------------------------------------------------------------------------------------ the player
CHROMIUM = "/usr/bin/chromium"


@pytest.mark.browser
def test_the_player_shows_altitudes_and_a_side_view_for_3d_only(runs, tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} is not installed (apt-get install chromium)")
    from uavdaa.experiments.store import replay_bytes
    from uavdaa.viz.report import ReportInputs, build_report

    cols = [{"name": n, "type": t} for n, t in (("campaign", "string"), ("method", "string"), ("run", "int"))]
    r3, r2 = runs["3d"].replay_data(), runs["2d"].replay_data()
    inputs = ReportInputs(folder=str(tmp_path), columns=cols, rows=[["c", "dgc", 0], ["c", "dgc", 1]], n_results=2,
                          replays=[("c/dgc/0", replay_bytes(r3)), ("c/dgc/1", replay_bytes(r2))])
    page_path = tmp_path / "report.html"
    page_path.write_text(build_report(inputs), encoding="utf-8")
    with sync_api.sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(tmp_path / "profile"), executable_path=CHROMIUM, headless=True,
            args=["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run"], viewport={"width": 1300, "height": 950})
        try:
            page = ctx.new_page()
            page.set_default_timeout(15000)
            errors = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            k = len(r3["frames"]) // 2
            page.goto(page_path.as_uri() + f"#replay=c/dgc/0&t={r3['frames'][k]['t']}")
            page.wait_for_selector("#player:not([hidden])")
            assert page.locator("#side-svg").count() == 1
            assert page.locator("#side-svg .side-zone").count() == 3
            assert page.locator("#side-svg .side-marker").count() == 2
            alt = r3["frames"][k]["alt"]
            labels = page.eval_on_selector_all("#replay-svg > text[font-weight='600']", "(ts) => ts.map(t => t.textContent)")
            assert f"own {alt[0]:.0f} m" in labels and f"b {alt[1]:.0f} m" in labels
            cy = float(page.get_attribute("#side-svg circle[data-vehicle='0']", "cy"))
            cy_b = float(page.get_attribute("#side-svg circle[data-vehicle='1']", "cy"))
            assert (cy < cy_b) == (alt[0] > alt[1])  # higher is up
            if any(f.get("dgc") for f in r3["frames"][: k + 1]):
                assert page.inner_text("#decision-altitude") == f"{alt[0]:.1f} m"
            page.goto(page_path.as_uri() + "#replay=c/dgc/1&t=10")
            page.wait_for_selector("#viewer-title:has-text('run 1')")
            assert page.locator("#side-svg").count() == 0
            labels = page.eval_on_selector_all("#replay-svg > text[font-weight='600']", "(ts) => ts.map(t => t.textContent)")
            assert sorted(labels) == ["b", "own"]
            assert errors == []
        finally:
            ctx.close()
