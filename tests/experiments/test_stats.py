"""Statistics: box-plot adjacent values against a hand-computed box plot, bootstrap, growth fits."""
import math

import numpy as np
import pytest

from uavdaa.experiments.stats import adjacent_values, bootstrap_ci, describe, loglog_slope, quartiles


def test_adjacent_values_hand_computed_box_plot():
    # x sorted: 1 2 3 4 5 6 7 8 9 30 ; n = 10, linear quartiles:
    # Q1 at position 0.25 * 9 = 2.25 -> 3 + 0.25 * (4 - 3) = 3.25 ; Q3 at 6.75 -> 7 + 0.75 * (8 - 7) = 7.75
    # IQR = 4.5 ; fences 3.25 - 6.75 = -3.5 and 7.75 + 6.75 = 14.5
    # lower adjacent = smallest datum >= -3.5 = 1 ; upper adjacent = largest datum <= 14.5 = 9 (30 is an outlier)
    x = [5, 30, 1, 9, 2, 8, 3, 7, 4, 6]
    assert quartiles(x) == (3.25, 5.5, 7.75)
    assert adjacent_values(x) == (1.0, 9.0)


def test_adjacent_values_low_outliers_and_negative_distances():
    # -40 (inside a polygon, far below) and 53 are outliers; n = 8, quartile positions 1.75 and 5.25
    x = [-40.0, 49.0, 49.5, 50.0, 50.0, 50.5, 51.0, 53.0]
    q1, _, q3 = quartiles(x)
    assert (q1, q3) == (49.375, 50.625)  # positions 1.75 and 5.25
    lo, hi = adjacent_values(x)
    # IQR 1.25; fences 49.375 - 1.875 = 47.5 and 50.625 + 1.875 = 52.5
    assert (lo, hi) == (49.0, 51.0)


def test_adjacent_values_agree_with_matplotlib_whiskers():
    from matplotlib import cbook

    rng = np.random.default_rng(1)
    for _ in range(20):
        x = np.concatenate([rng.normal(50, 1, 40), rng.normal(0, 30, 3)])
        st = cbook.boxplot_stats(x, whis=1.5)[0]
        assert adjacent_values(x) == pytest.approx((st["whislo"], st["whishi"]))


def test_degenerate_inputs():
    assert all(math.isnan(v) for v in adjacent_values([]))
    assert all(math.isnan(v) for v in adjacent_values([np.nan]))
    assert adjacent_values([7.0]) == (7.0, 7.0)
    assert adjacent_values([1.0, np.nan, 2.0]) == (1.0, 2.0)
    assert describe([])["n"] == 0


def test_bootstrap_interval_is_deterministic_and_covers_the_mean():
    x = np.random.default_rng(0).normal(10, 2, 200)
    a = bootstrap_ci(x, seed=3)
    assert a == bootstrap_ci(x, seed=3)
    assert a[0] < x.mean() < a[1]
    assert a[1] - a[0] == pytest.approx(2 * 1.96 * 2 / math.sqrt(200), rel=0.25)
    assert bootstrap_ci([4.0]) == (4.0, 4.0)


def test_describe_reports_true_extremes_and_adjacent_values():
    d = describe([5, 30, 1, 9, 2, 8, 3, 7, 4, 6])
    assert d["min"] == 1 and d["max"] == 30 and d["adjacent"] == [1.0, 9.0] and d["outliers"] == 1
    assert d["n"] == 10 and d["mean"] == 7.5 and d["mean_ci95"][0] < 7.5 < d["mean_ci95"][1]


def test_loglog_slope_of_power_laws():
    n = np.arange(1, 10)
    assert loglog_slope(n, 3e-3 * n)["slope"] == pytest.approx(1.0)
    assert loglog_slope(n, 2.0 * n ** 2)["slope"] == pytest.approx(2.0)
    assert loglog_slope([1], [1])["slope"] is None
