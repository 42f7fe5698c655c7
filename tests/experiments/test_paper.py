"""What must hold on the reference geometry: DGC keeps its lower adjacent minimum distance >= 49 m."""
import pytest

from uavdaa.experiments.paper import table2, table2_campaign
from uavdaa.experiments.campaign import run_campaigns


def _dgc_table2(tmp_path, n):
    c = table2_campaign(n, methods=("dgc",))
    c = type(c)(**{**c.__dict__, "reference": None})
    r = run_campaigns(c, tmp_path, workers=2)
    return table2(r.results)["DGC"]


def test_dgc_table2_twelve_intruders(tmp_path):
    t = _dgc_table2(tmp_path, 12)
    assert t["min_distance_m"][0] >= 49.0
    assert t["runs"] == 12 and t["runs_used"] + len(t["left_out_initial_separation_lost"]) == 12
    assert t["flight_time_s"][0] > 0


@pytest.mark.slow
def test_dgc_table2_hundred_intruders(tmp_path):
    t = _dgc_table2(tmp_path, 100)
    assert t["min_distance_m"][0] >= 49.0
    assert t["left_out_initial_separation_lost"]  # the intruder starting on the ownship (angle pi)
