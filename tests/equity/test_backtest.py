"""Strategies against hand-built cases and straightforward loops."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import spearmanr

from ipsw9.equity.backtest import (
    band_weights,
    index_returns,
    run_backtest,
    scores,
    spearman_ic,
    top_quantile_excess,
    top_quantile_weights,
    turnover,
)


def test_top_quintile_of_ten_is_the_two_best_and_skips_missing():
    S = np.array([[5.0, 4, 3, 2, 1, 0, -1, -2, -3, 9]])
    valid = np.ones((1, 10), bool)
    valid[0, 9] = False  # the best score has no return this month: not buyable
    w = top_quantile_weights(S, valid, 0.2)
    np.testing.assert_allclose(w[0], [0.5, 0.5] + [0] * 8)
    wb = top_quantile_weights(S, valid, 0.2, bottom=True)
    np.testing.assert_allclose(wb[0, [7, 8]], [0.5, 0.5])
    assert wb[0].sum() == pytest.approx(1)


def test_index_is_the_equal_weighted_valid_universe():
    R = np.array([[0.1, 0.2, 0.3], [0.0, -0.1, 0.5]])
    valid = np.array([[True, True, True], [True, True, False]])
    np.testing.assert_allclose(index_returns(np.where(valid, R, 0), valid), [0.2, -0.05])


def test_vectorised_fitness_equals_a_per_month_loop():
    rng = np.random.default_rng(1)
    M, N, K, C = 12, 25, 4, 6
    X = rng.normal(size=(M, N, K))
    R = rng.normal(0, 0.05, (M, N))
    valid = rng.random((M, N)) > 0.1
    W = rng.normal(size=(C, K))
    fast = top_quantile_excess(X, np.where(valid, R, 0), valid, W, 0.2)
    slow = np.zeros(C)
    for c in range(C):
        ex = []
        for m in range(M):
            idx = np.flatnonzero(valid[m])
            s = X[m, idx] @ W[c]
            k = max(1, round(0.2 * len(idx)))
            top = idx[np.argsort(-s)[:k]]
            ex.append(R[m, top].mean() - R[m, idx].mean())
        slow[c] = np.mean(ex)
    np.testing.assert_allclose(fast, slow, rtol=1e-12)


def test_scores_are_the_linear_combination_of_section_4_3_1():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(3, 5, 4))
    w = rng.normal(size=4)
    np.testing.assert_allclose(scores(X, w), np.einsum("mnk,k->mn", X, w))
    np.testing.assert_allclose(scores(X, np.vstack([w, 2 * w]))[1], 2 * scores(X, w))


def test_spearman_ic_matches_scipy_with_missing_stocks():
    rng = np.random.default_rng(3)
    S = rng.normal(size=(4, 30))
    R = rng.normal(size=(4, 30))
    valid = rng.random((4, 30)) > 0.2
    ic = spearman_ic(S, R, valid)
    for m in range(4):
        v = valid[m]
        assert ic[m] == pytest.approx(spearmanr(S[m, v], R[m, v])[0])


def test_turnover_counts_drift_and_initial_purchase():
    w = np.array([[0.5, 0.5, 0.0], [0.5, 0.5, 0.0], [0.0, 0.0, 1.0]])
    R = np.array([[0.1, -0.1, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    to = turnover(w, R)
    # month 0 from cash: 0.5; month 1: drifted (0.55, 0.45) -> (0.5, 0.5): 0.05; month 2: 1.
    np.testing.assert_allclose(to, [0.5, 0.05, 1.0])
    res = run_backtest(np.array([[3.0, 2.0, 1.0]] * 3), R, np.ones((3, 3), bool),
                       quantile=0.34, cost_bps=50)
    np.testing.assert_allclose(res.gross - res.portfolio, 50e-4 * 2 * res.turnover)


def test_band_rule_keeps_holdings_until_they_fall_below_the_40th_percentile():
    N = 10
    valid = np.ones((3, N), bool)
    s0 = np.arange(N, 0, -1.0)            # stock 0 best
    s1 = s0.copy()
    s1[[0, 1]] = [6.5, 0.5]               # stock 0 slips to rank 4 (kept), stock 1 to the bottom
    s2 = s1.copy()
    S = np.stack([s0, s1, s2])
    w = band_weights(S, valid, buy_top=0.2, sell_below=0.4)
    assert set(np.flatnonzero(w[0])) == {0, 1}
    # stock 0 (rank 5 of 10, above the 40th percentile) is kept; stock 1 sold for the best unheld
    assert set(np.flatnonzero(w[1])) == {0, 2}
    np.testing.assert_allclose(w.sum(-1), 1.0)
    # The band rule trades less than monthly rebalancing on a slowly changing ranking.
    rng = np.random.default_rng(4)
    S = np.cumsum(rng.normal(size=(60, 50)), axis=0)
    R = rng.normal(0, 0.05, (60, 50))
    v = np.ones((60, 50), bool)
    band = run_backtest(S, R, v, strategy="band", quantile=0.2, sell_below=0.4, cost_bps=0.0)
    top = run_backtest(S, R, v, strategy="top_quantile", quantile=0.2, cost_bps=0.0)
    assert band.turnover[1:].mean() < top.turnover[1:].mean()
