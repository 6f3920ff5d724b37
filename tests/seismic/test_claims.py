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
