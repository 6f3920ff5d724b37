"""Chapter 3's ledger: the pseudosection's ARI against planted units, and verdicts that follow
the peak-method, layer and band-limited numbers."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.metrics import adjusted_rand_score

from ipsw9.seismic.claims import chapter_claims, pseudosection_agreement


def _units():
    y = np.arange(40)[:, None] * np.ones((1, 30))
    return (y // 10).astype(int)


def test_agreement_is_the_adjusted_rand_index():
    units = _units()
    rng = np.random.default_rng(0)
    image = np.sin(2 * np.pi * (0.05 + 0.05 * units) * np.arange(40)[:, None]) \
        + 0.1 * rng.normal(size=units.shape)
    perfect = pseudosection_agreement((units + 2) % 4, units, image, seeds=[0])
    assert perfect["ari_spectral"] == pytest.approx(1.0)
    noisy = rng.integers(0, 4, units.shape)
    out = pseudosection_agreement(noisy, units, image, seeds=[0, 1])
    assert out["ari_spectral"] == pytest.approx(adjusted_rand_score(units.ravel(),
                                                                    noisy.ravel()))
    assert abs(out["ari_spectral"]) < 0.05 and len(out["ari_trace"]) == 2
    assert out["n_classes"] == 4


def _methods(sub_dom=0.9, lit_sec=0.1):
    base = {"n_spectra": 100, "dominant_found_ci_low": 0.0, "dominant_found_ci_high": 0.0,
            "secondary_recall_ci_low": 0.0, "secondary_recall_ci_high": 0.2,
            "false_peaks_per_spectrum": 1.0, "us_per_pixel": 10.0, "secondary_recall": 0.3}
    rows = [{**base, "method": "gaussian_subtraction", "dominant_found": sub_dom,
             "dominant_found_ci_low": sub_dom - 0.05, "dominant_found_ci_high": sub_dom + 0.05},
            {**base, "method": "pick_gaus1", "dominant_found": 0.6,
             "dominant_found_ci_low": 0.55, "dominant_found_ci_high": 0.65},
            {**base, "method": "pick_gaus1_literal", "dominant_found": 0.6,
             "secondary_recall": lit_sec},
            {**base, "method": "lsq_gaussians", "dominant_found": 0.7, "us_per_pixel": 5000.0,
             "dominant_found_ci_low": 0.6, "dominant_found_ci_high": 0.8},
            {**base, "method": "slices_1d", "dominant_found": 0.5,
             "false_peaks_per_spectrum": 3.0, "dominant_found_ci_low": 0.4,
             "dominant_found_ci_high": 0.6}]
    return pd.DataFrame(rows)


LAYERS = {"scores_by_features": {"spectral": {"f1": 0.537, "n_true": 400},
                                 "trace": {"f1": 0.597, "n_true": 400},
                                 "combined": {"f1": 0.775, "n_true": 400}},
          "scores": {}, "n_surrogates": 6, "correlation_pvalue": [[0.143, 0.5]]}
SPARSE = {"max_relative_amplitude_difference": 0.042, "redundancy_ratio": 12.0,
          "speedup_with_interpolation": 0.9, "dominant_agreement_within_half_step": 0.99}


def test_verdicts_follow_the_numbers():
    agree = {"ari_spectral": 0.3, "ari_trace": [0.2, 0.25], "n_classes": 6}
    led = chapter_claims(_methods(), LAYERS, SPARSE, agree, data="synthetic").set_index(
        "claim_id")
    assert led.loc["3.4-subtraction", "verdict"] == "reproduced"
    # a 500x cost ratio: reproduced, recorded as "more than 10x" (timings stay out of the ledger)
    assert led.loc["3.4-lsq-cost", "verdict"] == "reproduced"
    assert np.isnan(led.loc["3.4-lsq-cost", "value"])
    assert "more than 10x" in led.loc["3.4-lsq-cost", "evidence"]
    assert led.loc["3.9-appendix-pick", "verdict"] == "explained"
    # the spectral detector alone (the chapter's idea) loses to the trace baseline
    assert led.loc["3.5-spectral-edges", "verdict"] == "contradicted"
    assert led.loc["3.5-spectral-edges", "value"] == 0.537
    # 6 surrogates: the smallest p is 1/7 = 0.143 > 0.05, the test cannot reject
    assert led.loc["3.5-continuity", "verdict"] == "not_testable"
    assert led.loc["3.6-band-limited", "value"] == 0.042
    assert led.loc["3.2-pseudosection", "verdict"] == "reproduced"
    # flip each number and the verdict flips
    layers = {**LAYERS, "n_surrogates": 19, "correlation_pvalue": [[0.05]],
              "scores_by_features": {**LAYERS["scores_by_features"],
                                     "spectral": {"f1": 0.7, "n_true": 400}}}
    led = chapter_claims(_methods(sub_dom=0.5, lit_sec=0.5), layers, SPARSE,
                         {**agree, "ari_spectral": 0.1}, data="synthetic").set_index("claim_id")
    assert led.loc["3.4-subtraction", "verdict"] == "contradicted"
    assert led.loc["3.9-appendix-pick", "verdict"] == "reproduced"
    assert led.loc["3.5-spectral-edges", "verdict"] == "reproduced"
    assert led.loc["3.5-continuity", "verdict"] == "reproduced"
    assert led.loc["3.2-pseudosection", "verdict"] == "contradicted"
    real = chapter_claims(_methods(), {"n_surrogates": 19, "correlation_pvalue": [[0.5]]},
                          SPARSE, None, data="real").set_index("claim_id")
    assert real.loc["3.2-pseudosection", "verdict"] == "not_testable"


def _denoise(diffs):
    """denoise.parquet rows of st_peaks at 0/5/10 dB with the given (diff, ci_low, ci_high)."""
    return pd.DataFrame([{"method": "st_peaks", "snr_in_db": snr, "n_seeds": 12,
                          "gain_db": 8.0, "gain_db_ci_low": 7.5, "gain_db_ci_high": 8.5,
                          "diff_vs_best_baseline_db": d, "diff_vs_best_baseline_ci_low": lo,
                          "diff_vs_best_baseline_ci_high": hi}
                         for snr, (d, lo, hi) in zip((0.0, 5.0, 10.0), diffs)])


def _transforms(gabor=(1.0, 0.65, 0.44), dost_agreement=0.18):
    cols = ["transform", "n_spectra", "dominant_found", "secondary_recall",
            "secondary_recall_ci_low", "secondary_recall_ci_high", "boundary_f1",
            "storage_ratio", "dominant_agreement"]
    return pd.DataFrame([["stransform", 200, 1.0, 0.52, 0.45, 0.59, 0.54, 1.0, 1.0],
                         ["gabor", 200, gabor[0], gabor[1], 0.58, 0.71, gabor[2], 1.0, 0.8],
                         ["dost", 200, 0.37, 0.09, 0.05, 0.13, 0.34, 0.0027, dost_agreement]],
                        columns=cols)


def test_open_goal_verdicts_follow_the_denoising_and_transform_tables():
    from ipsw9.seismic.claims import open_goal_claims

    def verdicts(denoise, transforms):
        return {c.claim_id: c for c in open_goal_claims(denoise, transforms)}

    ahead = [(1.5, 1.1, 1.9), (1.2, 1.0, 1.4), (0.5, 0.1, 0.9)]
    v = verdicts(_denoise(ahead), _transforms())
    assert v["3.2-snr-goal"].verdict == "reproduced" and v["3.2-snr-goal"].robustness == 1.0
    assert v["3.5-directional"].verdict == "conditional"  # better peaks, worse layers
    assert v["3.6-dost"].verdict == "conditional"  # non-redundant, but disagrees
    tie = [(1.5, 1.1, 1.9), (1.2, 1.0, 1.4), (-0.1, -0.4, 0.3)]
    v = verdicts(_denoise(tie), _transforms(gabor=(1.0, 0.65, 0.6), dost_agreement=0.95))
    assert v["3.2-snr-goal"].verdict == "conditional"
    assert v["3.2-snr-goal"].robustness == pytest.approx(2 / 3)
    assert v["3.5-directional"].verdict == "conditional"  # ties on the dominant peak
    assert v["3.6-dost"].verdict == "reproduced"
    behind = [(-1.0, -1.5, -0.5)] * 3
    v = verdicts(_denoise(behind), _transforms(gabor=(0.9, 0.4, 0.3)))
    assert v["3.2-snr-goal"].verdict == "contradicted"
    assert v["3.5-directional"].verdict == "contradicted"
