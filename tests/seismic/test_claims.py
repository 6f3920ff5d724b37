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


# ---- Figures 3.2 and 3.3


class _Cube:
    """The STCube surface spectrum_smoothness reads: shape, meta['gamma'], voices, pixel()."""

    def __init__(self, amps, ky, kx, gamma=1.0):
        self.amps, self.ky_cps, self.kx_cps = amps, np.asarray(ky), np.asarray(kx)
        self.meta = {"gamma": gamma}
        self.shape = amps.shape

    def pixel(self, y, x):
        return self.amps[:, :, y, x]


def _noise_cube(ny=40, nx=48, seed=3):
    from ipsw9.seismic.stransform import stransform2d, voice_grid

    kyi, kxi = voice_grid((ny, nx), 0.25, 17, 0.1, 5)
    image = np.random.default_rng(seed).standard_normal((ny, nx))
    return _Cube(np.abs(stransform2d(image, kyi, kxi, 1.0)), kyi / ny, kxi / nx)


def test_one_gaussian_pair_fits_with_r2_one_and_rough_spectra_do_not():
    from ipsw9.seismic.claims import gaussian_r2

    ky, kx = np.linspace(-0.25, 0.25, 33), np.linspace(0, 0.125, 9)
    k0 = (0.125, 0.03125)  # on the grid; width = 1.0 x |k0| / (2 pi), one of the widths tried
    sig = np.hypot(*k0) / (2 * np.pi)
    gy, gx = (np.exp(-0.5 * ((k[:, None] - s * c) / sig) ** 2)
              for k, c, s in ((ky, k0[0], 1), (kx, k0[1], 1)))
    my, mx = (np.exp(-0.5 * ((k[:, None] + c) / sig) ** 2) for k, c in ((ky, k0[0]),
                                                                        (kx, k0[1])))
    pair = (gy * gx.T + my * mx.T)[None]
    r2, picks = gaussian_r2(pair, ky, kx, 1, gamma=1.0)
    assert r2[0] > 0.999 and picks.ky[0, 0] == pytest.approx(0.125, abs=1e-9)
    # independent: R^2 of two planted pairs against a model with one of them only
    two = pair + 0.5 * np.roll(pair, 8, axis=1)
    r2, _ = gaussian_r2(two, ky, kx, 1, gamma=1.0)
    one = two - pair
    assert r2[0] == pytest.approx(1 - (one**2).sum() / ((two - two.mean()) ** 2).sum(), abs=0.02)
    rough = np.random.default_rng(0).uniform(size=(50, 33, 9))
    r2, _ = gaussian_r2(rough, ky, kx, 4, gamma=1.0)
    assert np.median(r2) < 0


def test_repick_share_counts_later_picks_within_an_earlier_width():
    from ipsw9.seismic.claims import repick_share
    from ipsw9.seismic.peaks import PeakSet

    ky = np.array([[0.1, 0.2], [0.1, 0.105], [0.1, -0.102]])  # distinct, repick, mirror repick
    kx = np.array([[0.0, 0.0], [0.0, 0.0], [0.01, -0.01]])
    sig = np.full_like(ky, 0.01)
    assert repick_share(PeakSet(ky, kx, np.ones_like(ky), sig, np.ones_like(ky))) == \
        pytest.approx(2 / 3)


def test_white_noise_spectra_are_smoothed_by_the_transform_but_not_gaussian_like():
    from ipsw9.seismic.claims import GAUSSIAN_LIKE, spectrum_smoothness

    out = spectrum_smoothness(_noise_cube(), 4, n_pixels=64)
    assert out["n_pixels"] == 64 and out["noise_shape"] == [40, 48]
    # both images are white noise (different draws): the same R^2, from the windows alone
    d, z = np.median(out["data_r2"]), np.median(out["noise_r2"])
    assert abs(d - z) < 0.15 and z < GAUSSIAN_LIKE
    # spectra with no window at all (independent voices) fit worse still
    rough = _noise_cube()
    rough.amps = np.random.default_rng(1).uniform(size=rough.amps.shape)
    assert np.median(spectrum_smoothness(rough, 4, n_pixels=64)["data_r2"]) < min(d, 0)


def _wilson(p, n, z=1.959964):
    centre = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z * np.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    return centre - half, centre + half


def _fig_methods(sub, loc, n=60):
    rows = []
    for method, rec in (("gaussian_subtraction", sub), ("derivative_2d", loc)):
        lo, hi = _wilson(rec, n)
        rows.append({"method": method, "n_spectra": n, "secondary_recall": rec,
                     "secondary_recall_ci_low": lo, "secondary_recall_ci_high": hi})
    return pd.DataFrame(rows)


EXAMPLE = {"residuals": [np.ones((3, 2)).tolist(), np.full((3, 2), 0.5).tolist(),
                         np.zeros((3, 2)).tolist()]}


@pytest.mark.parametrize("data_med, noise_med", [(0.98, 0.97), (0.98, 0.6), (0.7, 0.97)])
def test_figure_3_2_verdict_follows_both_shares(data_med, noise_med):
    from ipsw9.seismic.claims import GAUSSIAN_LIKE, figure_claims

    smooth = {"data_r2": [data_med - 0.01, data_med, data_med + 0.01],
              "noise_r2": [noise_med] * 4, "repick_share": 0.05, "n_pixels": 3,
              "n_peaks": 4, "noise_shape": [8, 8]}
    for data in ("synthetic", "real"):
        row = {c.claim_id: c for c in figure_claims(smooth, EXAMPLE, _fig_methods(0.2, 0.02),
                                                    data=data)}["fig-3.2"]
        transform_made = data_med >= GAUSSIAN_LIKE and noise_med >= GAUSSIAN_LIKE
        expected = ("reproduced" if transform_made else
                    "not_testable" if data_med < GAUSSIAN_LIKE and data == "synthetic"
                    else "contradicted")
        assert row.verdict == expected
        assert row.value == pytest.approx(data_med) and row.n_trials == 3
        if noise_med < GAUSSIAN_LIKE <= data_med:
            assert "the data's, not the transform's" in row.evidence


@pytest.mark.parametrize("sub, loc", [(0.22, 0.017), (0.22, 0.15), (0.1, 0.15)])
def test_figure_3_3_verdict_follows_the_secondary_recall_intervals(sub, loc):
    from ipsw9.seismic.claims import figure_claims

    smooth = {"data_r2": [0.99], "noise_r2": [0.99], "repick_share": 0.066,
              "n_pixels": 1, "n_peaks": 2, "noise_shape": [8, 8]}
    row = {c.claim_id: c for c in figure_claims(smooth, EXAMPLE, _fig_methods(sub, loc),
                                                data="synthetic")}["fig-3.3"]
    # independently: Wilson intervals of the two recalls over 60 planted spectra
    (s_lo, _), (_, l_hi) = _wilson(sub, 60), _wilson(loc, 60)
    expected = "reproduced" if s_lo > l_hi else ("conditional" if sub > loc else "contradicted")
    assert row.verdict == expected
    assert (row.value, row.ci_low) == pytest.approx((sub, s_lo))
    assert "keeps 25.0%, 0.0% of its energy" in row.evidence  # (1/2)^2 and "6.6%" in row.evidence


@pytest.mark.parametrize("slices_false, err, red", [(3.0, 0.042, 12.0), (0.5, 0.08, 12.0),
                                                    (3.0, 0.01, 0.9)])
def test_slices_band_limited_and_open_rows_follow_their_numbers(slices_false, err, red):
    methods = _methods()
    methods.loc[methods.method == "slices_1d", "false_peaks_per_spectrum"] = slices_false
    sparse = {**SPARSE, "max_relative_amplitude_difference": err, "redundancy_ratio": red}
    led = chapter_claims(methods, LAYERS, sparse, None, data="synthetic").set_index("claim_id")
    # 1-D slices find the same peak several times: more false peaks than subtraction's 1.0
    sub_false = methods.set_index("method").loc["gaussian_subtraction",
                                                "false_peaks_per_spectrum"]
    assert led.loc["3.4-slices-duplicate", "verdict"] == (
        "reproduced" if slices_false > sub_false else "contradicted")
    assert led.loc["3.4-slices-duplicate", "value"] == slices_false
    # fewer samples and at most 5 % amplitude error after interpolation back
    assert led.loc["3.6-band-limited", "verdict"] == (
        "reproduced" if red > 1 and err < 0.05 else "contradicted")
    row = led.loc["3.7-back-to-seismic"]
    assert row["verdict"] == "open" and row["n_trials"] == 0


def test_headline_recovery_rates_carry_their_wilson_intervals_to_the_overview():
    from ipsw9.overview import headline_table
    from ipsw9.seismic.claims import chapter_headline

    methods = _methods()
    head = chapter_headline({"shape": [40, 30], "source": "x"},
                            {"shape": [17, 5], "tiles": [0], "gamma": 1.0}, methods,
                            {"boundary_fraction": 0.1, "correlation_z": [[1.0]], "lags": [1]},
                            {"redundancy_ratio": 12.0,
                             "sparse_dominant_agreement_within_one_step": 0.99,
                             "dominant_agreement_within_one_step": 0.99})
    # The summary job passes the table's rows (read_records, no pandas): the same headline.
    assert chapter_headline({"shape": [40, 30], "source": "x"},
                            {"shape": [17, 5], "tiles": [0], "gamma": 1.0},
                            methods.to_dict("records"),
                            {"boundary_fraction": 0.1, "correlation_z": [[1.0]], "lags": [1]},
                            {"redundancy_ratio": 12.0,
                             "sparse_dominant_agreement_within_one_step": 0.99,
                             "dominant_agreement_within_one_step": 0.99}) == head
    sub = methods.set_index("method").loc["gaussian_subtraction"]
    got = head["peak_methods"]["gaussian_subtraction"]
    assert (got["dominant_found"], got["dominant_found_ci_low"], got["dominant_found_ci_high"]) \
        == (sub["dominant_found"], sub["dominant_found_ci_low"], sub["dominant_found_ci_high"])
    row = headline_table(head, [{"label": "dominant", "unit": "share", "proceedings": None,
                                 "key": "peak_methods.gaussian_subtraction.dominant_found",
                                 "claim": None}]).iloc[0]
    assert (row["estimate"], row["ci_low"], row["ci_high"]) == pytest.approx((0.9, 0.85, 0.95))
