"""Chapter 4's ledger: CUSUM calibration on its own seeds, equal-weight comparisons, verdicts."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from ipsw9.equity.adaptive import factor_monitor
from ipsw9.equity.calibration import calibrate_threshold, monitor_trials
from ipsw9.equity.claims import chapter_claims, excess_over
from ipsw9.equity.panel import design, panel_from_frame, simulate_equity

SMALL = {"n_assets": 30, "n_factors": 8, "n_months": 60, "switch_on": 30, "switch_off": 20}
MONITOR = {"shift": 0.1, "window": 24, "detector": "cusum"}


def test_trials_count_noise_adds_as_the_monitor_does(eq):
    sim = {**eq["simulate"], **SMALL}
    trials = monitor_trials([3], sim, [2.0, 6.0, 30.0], winsor=3.0, **MONITOR)
    frame, _, meta = simulate_equity(**{**sim, "seed": 3})
    d = design(panel_from_frame(frame), winsor=3.0)
    noise = np.array([meta["roles"][n] == "noise" for n in d.factor_names])
    mon = factor_monitor(d.X, d.R, d.valid, threshold=6.0, **MONITOR)
    row = trials.set_index("threshold").loc[6.0]
    assert row["false_alarms"] == mon.added[:, noise].sum()
    # a larger decision interval never raises more alarms on the same draw
    assert trials.sort_values("threshold")["false_alarms"].is_monotonic_decreasing
    assert trials.set_index("threshold").loc[30.0, "false_alarms"] == 0


def test_calibration_picks_the_smallest_h_meeting_the_target():
    t = pd.DataFrame({"threshold": [4, 4, 8, 8, 12, 12], "false_alarms": [3, 2, 1, 0, 0, 0]})
    assert calibrate_threshold(t, 0.5) == 8.0
    assert calibrate_threshold(t, 0.0) == 12.0
    assert calibrate_threshold(t, -1.0) == 12.0  # nothing meets it: the largest


def _returns(gain: float, seed: int = 0, rank_gain: float = 0.0) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    dates = pd.date_range("2000-01-31", periods=36, freq="ME")
    index = rng.normal(0.01, 0.04, 36)
    ew = index + rng.normal(0.002, 0.01, 36)
    rows = []
    nnls = ew - 0.001 + rng.normal(0, 0.005, 36)
    for m, p in (("equal_weight", ew), ("ga", ew + gain + rng.normal(0, 0.005, 36)),
                 ("nn", ew + rng.normal(0, 0.01, 36)), ("nnls", nnls),
                 ("nnls_rank", nnls + rank_gain + rng.normal(0, 0.004, 36))):
        rows.append(pd.DataFrame({"model": m, "date": dates, "period": "test", "portfolio": p,
                                  "index": index, "excess": p - index,
                                  "ic": rng.normal(0.02, 0.1, 36)}))
    return pd.concat(rows, ignore_index=True)


OVERFIT = {"deflated_sharpe_ratio": 0.54, "pbo": 0.03, "train_spa": {"spa_pvalue": 0.0},
           "best_train_information_ratio": 1.9, "best_test_information_ratio": -0.29,
           "n_candidates": 100}
PANEL = {"source": "panel", "n_assets": 60, "n_months": 150, "n_delisted": 0}


def test_equal_weight_verdicts_follow_an_independent_interval():
    ret = _returns(gain=0.0)
    led = chapter_claims(ret, OVERFIT, {}, None, PANEL, data="real",
                         source="panel").set_index("claim_id")
    e = excess_over(ret, "nn", "equal_weight")
    sr = e.mean() / e.std(ddof=1)
    var = (1 - stats.skew(e) * sr + (stats.kurtosis(e, fisher=False) - 1) / 4 * sr**2) / e.size
    lo = (sr - 1.959964 * np.sqrt(var)) * np.sqrt(12)
    row = led.loc["4.5-nn-vs-equal-weight"]
    assert row["ci_low"] == pytest.approx(lo, rel=1e-5)
    assert row["verdict"] == ("reproduced" if lo > 0 else "contradicted")
    # a model with a real gain over equal weights flips the verdict
    led2 = chapter_claims(_returns(gain=0.01), OVERFIT, {}, None, PANEL,
                          data="real", source="panel").set_index("claim_id")
    assert led2.loc["4.5-ga-vs-equal-weight", "verdict"] == "reproduced"
    assert led2.loc["4.5-ga-vs-equal-weight", "ci_low"] > 0
    # DSR below 0.95 with a test IR below the in-sample IR: the controls are reconciled
    assert led.loc["4.2-in-sample-search", "verdict"] == "explained"
    assert led.loc["4.2-cusum-calibrated", "verdict"] == "not_testable"


def test_cusum_rows_compare_the_draw_with_fresh_seeds():
    cal = {"target_false_alarms": 0.5,
           "configured": {"threshold": 8.0, "n_seeds": 60, "false_alarms_per_run": 2.88},
           "calibrated": {"threshold": 14.0, "n_seeds": 60, "false_alarms_per_run": 0.4,
                          "start_detected": 0.9, "stop_detected": 0.7,
                          "median_start_delay": 16.0, "median_stop_delay": 30.0}}
    mon = {"detector": "cusum", "planted": {"cusum": {"noise_false_alarms": 0,
                                                      "out_of_sample_delay_months": 24}}}
    led = chapter_claims(_returns(0.0), OVERFIT, mon, cal, PANEL, data="synthetic",
                         source="synthetic").set_index(
        "claim_id")
    assert led.loc["4.2-cusum-tuned-on-draw", "verdict"] == "explained"
    assert led.loc["4.2-cusum-calibrated", "verdict"] == "conditional"
    assert led.loc["4.2-cusum-calibrated", "robustness"] == 0.9
    slow = {**cal, "calibrated": {**cal["calibrated"], "median_start_delay": 30.0}}
    led2 = chapter_claims(_returns(0.0), OVERFIT, mon, slow, PANEL, data="synthetic",
                          source="synthetic").set_index(
        "claim_id")
    assert led2.loc["4.2-cusum-calibrated", "verdict"] == "contradicted"


def test_rank_objective_verdict_follows_an_independent_interval():
    for gain in (0.0, 0.01, -0.01):
        ret = _returns(0.0, rank_gain=gain)
        row = chapter_claims(ret, OVERFIT, {}, None, PANEL, data="real",
                             source="panel").set_index("claim_id").loc[
            "4.5-alternative-objectives"]
        e = excess_over(ret, "nnls_rank", "nnls")
        sr = e.mean() / e.std(ddof=1)
        var = (1 - stats.skew(e) * sr + (stats.kurtosis(e, fisher=False) - 1) / 4 * sr**2
               ) / e.size
        lo, hi = ((sr + s * 1.959964 * np.sqrt(var)) * np.sqrt(12) for s in (-1, 1))
        assert row["ci_low"] == pytest.approx(lo, rel=1e-5)
        assert row["ci_high"] == pytest.approx(hi, rel=1e-5)
        assert row["verdict"] == ("reproduced" if lo > 0 else "contradicted")
        assert row["n_trials"] == 36
    assert gain < 0 and hi < 0  # the last case is a clearly worse rank objective
    # on synthetic data the verdict cannot be decided
    row = chapter_claims(_returns(0.0, rank_gain=0.01), OVERFIT, {}, None, PANEL,
                         data="synthetic", source="synthetic").set_index("claim_id")
    assert row.loc["4.5-alternative-objectives", "verdict"] == "not_testable"


def test_universe_row_counts_delistings_and_names_the_survivor_panel():
    ret = _returns(0.0)
    sp = {"source": "sp500", "n_assets": 200, "n_months": 383, "n_delisted": 0}
    row = chapter_claims(ret, OVERFIT, {}, None, sp, data="real",
                         source="sp500").set_index("claim_id").loc["4.3-universe"]
    assert row["verdict"] == "conditional" and row["value"] == 0
    assert "survivor" in row["evidence"] and "200 stocks" in row["evidence"]
    listed = {**PANEL, "n_delisted": 3}
    row = chapter_claims(ret, OVERFIT, {}, None, listed, data="real",
                         source="panel").set_index("claim_id").loc["4.3-universe"]
    assert row["value"] == 3 and "held to its last return" in row["evidence"]
    assert "survivor" not in row["evidence"]


def _ir_interval(e):
    """Annualised information ratio and its 95 % interval (Mertens' variance), from scratch."""
    sr = e.mean() / e.std(ddof=1)
    var = (1 - stats.skew(e) * sr + (stats.kurtosis(e, fisher=False) - 1) / 4 * sr**2) / e.size
    return tuple(x * np.sqrt(12) for x in (sr, sr - 1.959964 * np.sqrt(var),
                                           sr + 1.959964 * np.sqrt(var)))


@pytest.mark.parametrize("gain", [0.0, 0.01, -0.02])
def test_each_models_index_and_equal_weight_rows_follow_independent_intervals(gain):
    ret = _returns(gain=gain, seed=2)
    led = chapter_claims(ret, OVERFIT, {}, None, PANEL, data="real",
                         source="panel").set_index("claim_id")
    rows = (("ga", "fig-4.4-ga", "4.5-ga-vs-equal-weight"),
            ("nn", "fig-4.4-nn", "4.5-nn-vs-equal-weight"),
            ("nnls", "fig-4.4-nnls", "4.5-nnls-vs-equal-weight"))
    for m, fig_id, ew_id in rows:
        # Figures 4.4-4.5: the model's monthly excess over the index in the test months
        r = ret[(ret.model == m) & (ret.period == "test")]
        ir, lo, hi = _ir_interval(r["excess"].to_numpy())
        row = led.loc[fig_id]
        assert (row["value"], row["ci_low"], row["ci_high"]) == pytest.approx((ir, lo, hi),
                                                                              rel=1e-5)
        assert row["verdict"] == ("reproduced" if lo > 0 else
                                  "contradicted" if hi < 0 else "open")
        # 4.5: the model minus equal weights of the same factors, month by month
        p = ret.pivot(index="date", columns="model", values="portfolio")
        ir, lo, hi = _ir_interval((p[m] - p["equal_weight"]).to_numpy())
        row = led.loc[ew_id]
        assert row["ci_low"] == pytest.approx(lo, rel=1e-5)
        assert row["verdict"] == ("reproduced" if lo > 0 else "contradicted")
    if gain > 0:   # a planted gain over equal weights shows in the GA's rows
        assert led.loc["4.5-ga-vs-equal-weight", "verdict"] == "reproduced"
    # seeded data decide none of them (an interval containing 0 stays open)
    syn = chapter_claims(ret, OVERFIT, {}, None, PANEL, data="synthetic",
                         source="synthetic").set_index("claim_id")
    for cid in [c for _, *ids in rows for c in ids]:
        assert syn.loc[cid, "verdict"] == ("open" if led.loc[cid, "verdict"] == "open"
                                           else "not_testable")
