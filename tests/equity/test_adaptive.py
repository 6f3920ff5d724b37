"""Walk-forward without look-ahead, rolling selection, and detection of the planted changes."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.equity.adaptive import (
    detection_delays,
    factor_monitor,
    monitor_scores,
    rolling_ic_tstat,
    rolling_selection,
    trailing_measure,
    walk_forward,
)
from ipsw9.equity.models import NNLSRanker


def test_walk_forward_decisions_ignore_the_future(synthetic, ranker):
    """Changing every return and factor after row m must not change any score up to row m."""
    d = synthetic[4].slice(slice(0, 96))
    m = 90
    X2, R2 = d.X.copy(), d.R.copy()
    rng = np.random.default_rng(0)
    X2[m + 1:] = rng.normal(size=X2[m + 1:].shape)
    R2[m:] = rng.normal(size=R2[m:].shape)     # returns of row m are realised after decision m
    for model, warm in ((NNLSRanker(), None), (ranker("ga", generations=3), {"generations": 2}),
                        (ranker("nn", iterations=20), {"iterations": 5})):
        a, _ = walk_forward(model, d.X, d.R, d.valid, window=40, start=86, warm_start=warm,
                            refit_every=1)
        b, _ = walk_forward(model, X2, R2, d.valid, window=40, start=86, warm_start=warm,
                            refit_every=1)
        np.testing.assert_array_equal(a[: m + 1], b[: m + 1])
        assert not np.allclose(a[m + 2:], b[m + 2:])


def test_walk_forward_rolling_window_equals_a_direct_fit(synthetic):
    d = synthetic[4]
    S, W = walk_forward(NNLSRanker(), d.X, d.R, d.valid, window=48, start=100, refit_every=1)
    direct = NNLSRanker().fit(d.X[52:100], d.R[52:100], d.valid[52:100])
    np.testing.assert_allclose(W[100], direct.weights_)
    np.testing.assert_allclose(S[100], direct.predict(d.X[100:101])[0])
    assert np.isnan(S[:100]).all()
    Se, _ = walk_forward(NNLSRanker(), d.X, d.R, d.valid, window=48, expanding=True, start=100,
                         refit_every=1)
    full = NNLSRanker().fit(d.X[:100], d.R[:100], d.valid[:100])
    np.testing.assert_allclose(Se[100], full.predict(d.X[100:101])[0])


def test_trailing_measure_uses_only_past_months():
    rng = np.random.default_rng(1)
    e = rng.normal(size=(3, 30))
    tm = trailing_measure(e, 5, "information_ratio")
    for m in range(5, 30):
        w = e[:, m - 5:m]
        np.testing.assert_allclose(tm[:, m], w.mean(1) / w.std(1, ddof=1))
    assert np.isnan(tm[:, :5]).all()
    np.testing.assert_allclose(trailing_measure(e, 5, "mean_excess")[:, 7], e[:, 2:7].mean(1))


def test_rolling_selection_follows_the_candidate_that_was_best_lately():
    M = 40
    idx = np.zeros(M)
    a = np.where(np.arange(M) < 20, 0.02, -0.02) + 0.001 * np.sin(np.arange(M))
    b = -a
    choice, ret, _ = rolling_selection(np.vstack([a, b]), idx, lookback=4, measure="mean_excess")
    assert (choice[:4] == -1).all() and np.isnan(ret[:4]).all()
    assert (choice[4:20] == 0).all()
    assert (choice[24:] == 1).all()                 # switched once the trailing window turned
    np.testing.assert_allclose(ret[24:], b[24:])


def test_rolling_ic_tstat_matches_direct_computation():
    rng = np.random.default_rng(2)
    ic = rng.normal(0.05, 0.1, (50, 3))
    mean, t = rolling_ic_tstat(ic, 12)
    w = ic[20 - 11:21]
    np.testing.assert_allclose(mean[20], w.mean(0))
    np.testing.assert_allclose(t[20], w.mean(0) / (w.std(0, ddof=1) / np.sqrt(12)))


def test_cusum_detects_the_planted_start_and_stop_well_inside_24_months(synthetic):
    _, _, meta, panel, d = synthetic
    names = list(panel.factor_names)
    mon = factor_monitor(d.X, d.R, d.valid, detector="cusum", shift=0.1, threshold=8.0,
                         window=24)
    on, off = names.index(meta["switch_on_factor"]), names.index(meta["switch_off_factor"])
    start = detection_delays(mon, on, meta["switch_on_row"], "start")
    stop = detection_delays(mon, off, meta["switch_off_row"], "stop")
    assert start is not None and start < 24
    assert stop is not None and stop < 24
    assert not mon.active[meta["switch_on_row"] - 1, on]    # not in the model before it worked
    noise = [names.index(f) for f, r in meta["roles"].items() if r == "noise"]
    # False alarms on noise: Siegmund's ARL0 of each one-sided CUSUM (k = 0.1 sqrt(59) / 2,
    # h = 8) is ~3800 months, so ~2.2 alarms are expected in 29 x 149 factor-months.
    k = 0.1 * np.sqrt(59) / 2
    b = 8.0 + 1.166
    arl = (np.exp(2 * k * b) - 2 * k * b - 1) / (2 * k**2) / 2
    expected = len(noise) * d.n_months / arl
    assert 1 < expected < 4
    assert mon.added[:, noise].sum() <= 8                   # P(Poisson(2.3) > 8) < 0.001
    # every planted predictive factor enters the model at some point
    assert all(mon.added[:, names.index(f)].any() for f in meta["predictive_factors"])


def test_cusum_false_alarm_rate_on_pure_noise_matches_its_design():
    """With h = 5, k = 0.5 (null-sd units) the two-sided tabular CUSUM's in-control ARL is about
    930 / 2 months; the monitor's false-alarm count over 300 months x 40 factors must agree."""
    rng = np.random.default_rng(3)
    M, N, K = 300, 101, 40
    X = rng.normal(size=(M, N, K))
    R = rng.normal(size=(M, N))
    valid = np.ones((M, N), bool)
    mon = factor_monitor(X, R, valid, shift=1.0 / np.sqrt(N - 1), threshold=5.0,
                         detector="cusum", window=24)
    rate = mon.added.sum() / (M * K)
    assert 1 / 1500 < rate < 1 / 200


def test_page_hinkley_detects_a_clean_start_and_monitor_scores_use_last_month(synthetic):
    rng = np.random.default_rng(4)
    M, N = 120, 60
    X = rng.normal(size=(M, N, 2))
    R = rng.normal(size=(M, N))
    R[60:] += 0.5 * X[60:, :, 0]                  # factor 0 starts working at row 60
    mon = factor_monitor(X, R, np.ones((M, N), bool), detector="page_hinkley", threshold=8.0,
                         shift=0.1, window=24)
    delay = detection_delays(mon, 0, 60, "start")
    assert delay is not None and delay <= 6
    S = monitor_scores(X, mon)
    first = 60 + delay - 1
    np.testing.assert_allclose(S[first + 1], X[first + 1, :, 0] * mon.sign[first, 0])
    assert np.all(S[first] == 0) or mon.active[first - 1].any()
    with pytest.raises(ValueError, match="unknown detector"):
        factor_monitor(X, R, np.ones((M, N), bool), detector="ewma", shift=0.1, threshold=8.0,
                       window=24)
