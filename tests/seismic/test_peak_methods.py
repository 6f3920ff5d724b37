"""Section 3.4's comparison: the failed methods, the scoring and the table on planted spectra."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.io import validate_table
from ipsw9.seismic.peak_methods import (
    PEAK_METHODS_SCHEMA,
    PEAK_TIMING_SCHEMA,
    compare_methods,
    derivative_2d,
    kmeans_peaks,
    planted_spectra,
    score_peaks,
    slices_1d,
    wilson_interval,
)
from ipsw9.seismic.peaks import PeakSet

KY = np.linspace(-0.25, 0.25, 51)
KX = np.linspace(0.0, 0.12, 13)


def _gauss(k0y, k0x, amp, sig):
    gy, gx = np.meshgrid(KY, KX, indexing="ij")
    return amp * np.exp(-((gy - k0y) ** 2 + (gx - k0x) ** 2) / (2 * sig**2))


def test_local_maxima_methods_find_isolated_peaks():
    spec = _gauss(0.1, 0.04, 1.0, 0.015) + _gauss(-0.15, 0.08, 0.5, 0.015)
    for fn in (derivative_2d, slices_1d):
        ps = fn(spec[None], KY, KX, 2)
        assert ps.ky[0, 0] == pytest.approx(0.1, abs=0.006)
    km = kmeans_peaks(spec[None], KY, KX, 2)
    np.testing.assert_allclose(np.sort(km.ky[0]), [-0.15, 0.1], atol=0.01)


def test_slices_duplicate_a_single_2d_peak():
    # One wide 2D peak is a 1D maximum in several kx columns: the chapter's objection.
    spec = _gauss(0.1, 0.06, 1.0, 0.03)
    ps = slices_1d(spec[None], KY, KX, 3)
    assert np.all(np.abs(ps.ky[0] - 0.1) < 0.006)  # three "peaks", all the same ky


def test_score_peaks_perfect_and_wrong():
    _, kt, at = planted_spectra(20, KY, KX, seed=2)
    z = np.zeros((20, 3))
    perfect = PeakSet(kt[:, :, 0], kt[:, :, 1], at, z, z)
    sc = score_peaks(perfect, kt, at)
    assert sc["dominant_found"] == sc["secondary_found"] == sc["third_found"] == 1.0
    assert sc["false_peaks_per_spectrum"] == 0.0
    wrong = PeakSet(kt[:, :, 0] + 0.2, kt[:, :, 1], at, z, z)
    assert score_peaks(wrong, kt, at)["dominant_found"] < 0.2


def test_comparison_subtraction_beats_the_failed_methods():
    ky, kx = np.linspace(-0.25, 0.25, 41), np.linspace(0, 0.12, 11)
    both = compare_methods(150, ky, kx, n_peaks=4, gamma=1.0, seed=3, noise=0.02, n_lsq=8)
    df = validate_table(both[PEAK_METHODS_SCHEMA.names], PEAK_METHODS_SCHEMA,
                        "methods").set_index("method")
    df = df.join(validate_table(both[PEAK_TIMING_SCHEMA.names], PEAK_TIMING_SCHEMA,
                                "timing").set_index("method"))
    sub = df.loc["gaussian_subtraction"]
    assert sub["dominant_found"] >= 0.9
    for m in ("slices_1d", "derivative_2d"):
        assert sub["secondary_recall"] > df.loc[m, "secondary_recall"]
    assert df.loc["lsq_gaussians", "us_per_pixel"] > 10 * sub["us_per_pixel"]


def test_wilson_interval_contains_perfect_and_zero_rates():
    """20/20 gave an upper bound of 0.9999999999999999 < 1.0 and a negative error bar (issue 11)."""
    from statsmodels.stats.proportion import proportion_confint

    for k, n in ((20, 20), (0, 20), (7, 20), (1, 1), (399, 400)):
        lo, hi = wilson_interval(k / n, n)
        ref_lo, ref_hi = proportion_confint(k, n, method="wilson")
        assert 0.0 <= lo <= k / n <= hi <= 1.0
        assert lo == pytest.approx(ref_lo, abs=1e-12) and hi == pytest.approx(ref_hi, abs=1e-12)


def test_wilson_interval_is_statsmodels_bit_for_bit():
    """The closed form does statsmodels' operations in their order: its bounds, clipped to
    [0, 1] and to the rate, are the same floats for every count of every n up to 60 and 400,
    at four levels."""
    from statsmodels.stats.proportion import proportion_confint

    for n in [*range(1, 61), 400]:
        for k in range(n + 1):
            for alpha in (0.05, 0.1, 0.01, 0.32):
                lo, hi = wilson_interval(k / n, n, alpha=alpha)
                ref_lo, ref_hi = proportion_confint(k, n, alpha=alpha, method="wilson")
                assert (lo, hi) == (min(max(ref_lo, 0.0), k / n), max(min(ref_hi, 1.0), k / n))
    with pytest.raises(ValueError, match="at least one trial, got n = 0"):
        wilson_interval(0.0, 0)
