"""Deflated Sharpe ratio against the published example; PBO on planted truth; SPA."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.equity.overfit import deflated_sharpe_ratio, expected_max_sharpe, pbo_cscv, spa_tests


def test_dsr_reproduces_bailey_lopez_de_prado_numerical_example():
    # BLdP (2014) section "A numerical example": annual SR 2.5 over 1250 daily observations,
    # N = 100 trials with V[annual SR] = 1/2, skew -3, kurtosis 10 -> DSR ~ 0.90.
    sr = 2.5 / np.sqrt(250)
    dsr, sr0 = deflated_sharpe_ratio(sr, 1250, -3.0, 10.0, 100, 0.5 / 250)
    assert sr0 * np.sqrt(250) == pytest.approx(1.7897, abs=1e-3)
    assert dsr == pytest.approx(0.9004, abs=1e-3)


def test_expected_max_sharpe_matches_simulation():
    rng = np.random.default_rng(0)
    draws = rng.normal(0, 0.2, (20000, 50)).max(1)
    assert expected_max_sharpe(50, 0.04) == pytest.approx(draws.mean(), rel=0.02)


def test_pbo_is_one_half_for_pure_noise_and_zero_for_a_dominant_skilled_candidate():
    # One noise sample's PBO is very variable (the splits share data); its mean is 1/2.
    pbos = [pbo_cscv(np.random.default_rng(s).normal(0, 0.02, (80, 40)), 8).pbo
            for s in range(40)]
    assert np.mean(pbos) == pytest.approx(0.5, abs=0.08)
    rng = np.random.default_rng(1)
    noise = rng.normal(0, 0.02, (160, 60))
    skilled = noise.copy()
    skilled[:, 0] += 0.02
    res = pbo_cscv(skilled, 16)
    assert res.pbo < 0.01 and np.all(res.is_best == 0)
    assert len(res.logits) == 12870


def test_pbo_batches_agree_and_blocks_validated():
    rng = np.random.default_rng(2)
    r = rng.normal(size=(64, 10))
    np.testing.assert_allclose(pbo_cscv(r, 8, batch=7).logits, pbo_cscv(r, 8).logits)
    with pytest.raises(ValueError, match="even"):
        pbo_cscv(r, 7)


def test_spa_rejects_for_a_real_edge_and_not_for_noise():
    rng = np.random.default_rng(3)
    T = 240
    bench = rng.normal(0.005, 0.04, T)
    noise = bench[:, None] + rng.normal(0, 0.02, (T, 20))
    good = noise.copy()
    good[:, 3] += 0.015
    p_noise = spa_tests(bench, noise, block_size=6, reps=500, seed=1)
    p_good = spa_tests(bench, good, block_size=6, reps=500, seed=1)
    assert p_good["spa_pvalue"] < 0.01 and p_good["reality_check_pvalue"] < 0.05
    assert p_noise["spa_pvalue"] > 0.1
    assert p_noise["spa_pvalue_lower"] <= p_noise["spa_pvalue"] <= p_noise["spa_pvalue_upper"]
