"""performance(...) against hand-computed examples and independent formulas."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from ipsw9.equity.metrics import max_drawdown, performance


def test_hand_computed_four_months():
    p = np.array([0.02, -0.01, 0.03, 0.00])
    b = np.array([0.01, 0.00, 0.01, 0.01])
    # excess = [0.01, -0.01, 0.02, -0.01]: mean 0.0025, sample sd sqrt(0.000225) = 0.015
    out = performance(p, b)
    assert out["hit_ratio"] == pytest.approx(0.5)
    assert out["annual_excess_return"] == pytest.approx(0.03)
    assert out["information_ratio"] == pytest.approx(0.0025 / 0.015 * np.sqrt(12))
    growth = 1.02 * 0.99 * 1.03 * 1.00
    assert out["annual_return"] == pytest.approx(growth**3 - 1)
    # wealth 1.02, 1.0098, 1.040094, 1.040094: the only fall is 1.02 -> 1.0098
    assert out["max_drawdown"] == pytest.approx(0.01)


def test_optional_measures_are_means_and_nan_when_absent():
    p = np.array([0.01, 0.02, 0.03])
    b = np.zeros(3)
    out = performance(p, b, spread=np.array([0.1, 0.2, 0.3]), ic=np.array([0.1, np.nan, 0.3]),
                      turnover=np.array([1.0, 0.5, 0.0]))
    assert out["quintile_spread"] == pytest.approx(0.2)
    assert out["information_coefficient"] == pytest.approx(0.2)
    assert out["turnover"] == pytest.approx(0.5)
    assert np.isnan(performance(p, b)["quintile_spread"])


def test_vectorised_over_candidates_matches_one_at_a_time():
    rng = np.random.default_rng(0)
    P = rng.normal(0.01, 0.05, (7, 40))
    b = rng.normal(0.008, 0.04, 40)
    stacked = performance(P, b)
    for c in range(7):
        single = performance(P[c], b)
        for k, v in single.items():
            np.testing.assert_allclose(stacked[k][c], v, equal_nan=True)


@settings(max_examples=50, deadline=None)
@given(arrays(float, st.integers(2, 30), elements=st.floats(-0.5, 0.5)))
def test_max_drawdown_matches_a_direct_scan(r):
    wealth = np.cumprod(1 + r)
    best, peak = 0.0, 1.0
    for w in wealth:
        peak = max(peak, w)
        best = max(best, 1 - w / peak)
    assert max_drawdown(r) == pytest.approx(best, abs=1e-12)


def test_too_short_series_is_an_error():
    with pytest.raises(ValueError, match="at least 2 months"):
        performance(np.array([0.1]), np.array([0.0]))


def test_information_ratio_interval_covers_the_truth_95_percent_of_the_time():
    from ipsw9.equity.metrics import information_ratio_ci

    rng = np.random.default_rng(7)
    true_sr = 0.2                                    # per month
    e = rng.normal(true_sr * 0.03, 0.03, (4000, 120))
    lo, hi = information_ratio_ci(e)
    covered = (lo <= true_sr * np.sqrt(12)) & (true_sr * np.sqrt(12) <= hi)
    assert covered.mean() == pytest.approx(0.95, abs=0.015)
    one = performance(e[0] + 0.01, np.full(120, 0.01))
    assert one["information_ratio_low"] < one["information_ratio"] < one["information_ratio_high"]
