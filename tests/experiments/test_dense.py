"""The dense-traffic benchmark flies DGC and DGC-coop on the fleet stepper with the step loop's figures."""
import pytest

from uavdaa.experiments.dense import dense_markdown, fly_dense

TIMING = ("compute_per_step_ms", "wall_per_step_ms", "cpu_per_step_ms", "engine")


@pytest.mark.parametrize("law, overrides", [
    ("dgc-coop", ("parameters.intent.loss=0.2", "parameters.intent.latency_s=1.0")),
    ("dgc", ()),
])
def test_dense_rows_are_the_same_on_both_engines(law, overrides):
    # utm: flights departing over time (ground holds included), cooperative with lossy, late intent
    spec = "utm:8,size=1,window=15"
    fleet = fly_dense(spec, law, seed=1, overrides=overrides, time_limit=30.0)
    step = fly_dense(spec, law, seed=1, overrides=overrides, time_limit=30.0, engine="step")
    assert fleet["engine"] == "fleet" and step["engine"] == "step"
    assert fleet["vehicles"] > 5 and fleet["steps"] > 100
    assert {k: v for k, v in fleet.items() if k not in TIMING} == {k: v for k, v in step.items() if k not in TIMING}
    md = dense_markdown({"rows": [fleet, step], "command": {"seed": 1, "utm_options": "size=1,window=20",
                                                            "ring_time_limit": None}, "notes": [], "wall_time_s": 1.0})
    assert "| fleet |" in md and "| step |" in md
