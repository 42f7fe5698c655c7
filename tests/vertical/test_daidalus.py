"""uavdaa's 3-D conflict detection and blocked headings against DAIDALUS, when its sources are present.

The comparison is benchmarks/daidalus_compare.py (which builds DAIDALUS into a cache folder once);
users without ../shared/vendor/daidalus skip it.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.insert(0, str(BENCH))
import daidalus_compare as dc  # noqa: E402

SOURCES = dc.find_sources()
pytestmark = pytest.mark.skipif(SOURCES is None, reason="DAIDALUS sources not found (../shared/vendor/daidalus or "
                                                         "UAVDAA_DAIDALUS_SRC): the comparison with DAIDALUS is skipped")


@pytest.fixture(scope="module")
def exe():
    return dc.build(SOURCES)


@pytest.mark.parametrize("name", sorted(p.name for p in (BENCH.parent / "tests/data/daidalus").glob("*.daa")))
def test_encounter_files_agree_with_daidalus(exe, name, tmp_path):
    cases = dc.file_cases(BENCH.parent / "tests/data/daidalus" / name)
    r = dc.compare(exe, SOURCES, cases, 4000 * dc.FT, 450 * dc.FT, 180.0, tmp_path)
    assert r["conflict_agree"] == r["conflict_decisions"] > 0
    assert r["band_headings_agree"] == r["band_headings"]


def test_generated_encounters_agree_with_daidalus(exe, tmp_path):
    R0, h0 = 2000 * dc.FT, 450 * dc.FT
    encs = dc.generated_encounters(40, np.random.default_rng(2026), R0, h0)
    cases = [c for e in encs for c in dc.step_cases(e, np.arange(0.0, 60.1, 5.0))]
    r = dc.compare(exe, SOURCES, cases, R0, h0, 60.0, tmp_path)
    assert r["conflict_agree"] == r["conflict_decisions"]
    assert 0 < sum(1 for _ in cases) and r["band_cases"] > 0.9 * len(cases)
    assert r["band_headings_agree"] == r["band_headings"]
