"""Part file names round-trip for campaign and method names that hold '-' (``fig7-single``, ``dgc-coop``)."""
import pytest

from uavdaa.experiments.store import _parse_part, _part_name


@pytest.mark.parametrize("campaign, method", [("montecarlo", "dgc-coop"), ("fig7-single", "dgc"),
                                              ("a-b-c", "my-law-2"), ("table2", "straight")])
def test_part_names_round_trip(campaign, method):
    name = _part_name(campaign, "c50ca3d3df4b", method, 17)
    assert _parse_part(name) == (campaign, "c50ca3d3df4b", method, 17)
