"""Overfitting controls for a search over many candidate weightings (section 4.2's worry that
dropping the out-of-sample test risks over-fitting the data).

* :func:`deflated_sharpe_ratio`: Bailey & Lopez de Prado (2014), J. Portfolio Management 40(5).
* :func:`pbo_cscv`: probability of backtest overfitting by combinatorially symmetric
  cross-validation, Bailey, Borwein, Lopez de Prado & Zhu (2017), J. Computational Finance 20(4).
* :func:`spa_tests`: Hansen's (2005) SPA and White's (2000) reality check via ``arch.bootstrap``.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np
from scipy.stats import norm

__all__ = ["PBOResult", "deflated_sharpe_ratio", "expected_max_sharpe", "pbo_cscv", "spa_tests"]

EULER_GAMMA = 0.5772156649015329


def expected_max_sharpe(n_trials: int, var_sharpe: float) -> float:
    """Expected maximum Sharpe ratio of ``n_trials`` unskilled trials (BLdP 2014, eq. for SR_0).

    ``SR_0 = sqrt(V) ((1 - gamma) Phi^-1(1 - 1/N) + gamma Phi^-1(1 - 1/(N e)))``, in the
    same (per-period) units as ``var_sharpe``, the variance of the trials' Sharpe ratios.
    """
    if n_trials < 2:
        return 0.0
    n = float(n_trials)
    return float(np.sqrt(var_sharpe) * ((1 - EULER_GAMMA) * norm.ppf(1 - 1 / n)
                                        + EULER_GAMMA * norm.ppf(1 - 1 / (n * np.e))))


def deflated_sharpe_ratio(
    sharpe: float, n_obs: int, skew: float, kurtosis: float, n_trials: int,
    var_sharpe: float,
) -> tuple[float, float]:
    """Deflated Sharpe ratio: probability that the selected strategy's true SR exceeds SR_0.

    ``DSR = Phi( (SR - SR_0) sqrt(T - 1) / sqrt(1 - g3 SR + (g4 - 1)/4 SR^2) )``

    Parameters
    ----------
    sharpe : the selected (best) per-period Sharpe ratio (not annualised).
    n_obs : number of return observations T.
    skew, kurtosis : of the selected returns (kurtosis not in excess: 3 for a normal).
    n_trials : number of candidates tried; ``var_sharpe`` the variance of their Sharpe ratios.

    Returns
    -------
    (dsr, sr0) : the probability and the expected maximum SR of unskilled trials.
    """
    sr0 = expected_max_sharpe(n_trials, var_sharpe)
    den = np.sqrt(max(1 - skew * sharpe + (kurtosis - 1) / 4 * sharpe**2, 1e-12))
    return float(norm.cdf((sharpe - sr0) * np.sqrt(n_obs - 1) / den)), sr0


@dataclass(frozen=True)
class PBOResult:
    """CSCV outcome: ``pbo`` = share of splits whose in-sample best is below the out-of-sample
    median; ``logits`` (n_splits,) the relative-rank logits; ``is_best`` (n_splits,) the chosen
    candidates; ``oos_sharpe_of_best`` (n_splits,)."""

    pbo: float
    logits: np.ndarray
    is_best: np.ndarray
    oos_sharpe_of_best: np.ndarray
    n_blocks: int


def pbo_cscv(returns: np.ndarray, n_blocks: int, *, batch: int = 2048) -> PBOResult:
    """Probability of backtest overfitting by combinatorially symmetric cross-validation.

    The T months are cut into ``n_blocks`` contiguous blocks; for each of the
    ``C(n_blocks, n_blocks/2)`` ways to pick half of them as the in-sample set, the candidate
    with the best in-sample Sharpe ratio is located in the out-of-sample ranking
    (relative rank ``omega = rank / (C + 1)``), and ``lambda = log(omega / (1 - omega))``.
    PBO is the share of splits with ``lambda <= 0``.

    ``returns`` (T, C): monthly (excess) returns of C candidates.  Vectorised over candidates and
    over batches of splits, from per-block sums (no per-split pass over the data).
    """
    r = np.asarray(returns, dtype=float)
    T, C = r.shape
    if n_blocks % 2 or n_blocks < 2:
        raise ValueError(f"n_blocks must be even, got {n_blocks}")
    if T < 2 * n_blocks:
        raise ValueError(f"need at least {2 * n_blocks} months for {n_blocks} blocks, got {T}")
    edges = np.linspace(0, T, n_blocks + 1).astype(int)
    block = np.repeat(np.arange(n_blocks), np.diff(edges))
    s1 = np.zeros((n_blocks, C))
    s2 = np.zeros((n_blocks, C))
    np.add.at(s1, block, r)
    np.add.at(s2, block, r**2)
    cnt = np.diff(edges).astype(float)
    combos = np.array(list(combinations(range(n_blocks), n_blocks // 2)), dtype=np.int16)
    member = np.zeros((len(combos), n_blocks))
    member[np.arange(len(combos))[:, None], combos] = 1.0

    def sharpe(mask: np.ndarray) -> np.ndarray:
        n = mask @ cnt
        m = (mask @ s1) / n[:, None]
        v = ((mask @ s2) - n[:, None] * m**2) / (n[:, None] - 1)
        return m / np.sqrt(np.maximum(v, 1e-18))

    logits, best, oos_best = [], [], []
    for b0 in range(0, len(member), batch):
        mk = member[b0:b0 + batch]
        sr_is = sharpe(mk)
        sr_oos = sharpe(1.0 - mk)
        n_star = np.argmax(sr_is, axis=1)
        chosen = sr_oos[np.arange(len(mk)), n_star]
        # Rank 1..C of the chosen candidate among the out-of-sample Sharpe ratios.
        rank = (sr_oos < chosen[:, None]).sum(1) + 0.5 * ((sr_oos == chosen[:, None]).sum(1) + 1)
        omega = rank / (C + 1)
        logits.append(np.log(omega / (1 - omega)))
        best.append(n_star)
        oos_best.append(chosen)
    lg = np.concatenate(logits)
    return PBOResult(pbo=float(np.mean(lg <= 0)), logits=lg, is_best=np.concatenate(best),
                     oos_sharpe_of_best=np.concatenate(oos_best), n_blocks=n_blocks)


def spa_tests(
    benchmark_returns: np.ndarray, candidate_returns: np.ndarray, *, block_size: int,
    reps: int, seed: int,
) -> dict[str, float]:
    """Hansen's SPA and White's reality check: does any candidate beat the benchmark?

    Losses are negative returns.  H0: no candidate has a higher expected return than the
    benchmark.  Stationary bootstrap with mean block length ``block_size`` months.

    Parameters
    ----------
    benchmark_returns : (T,) e.g. the index.
    candidate_returns : (T, C).

    Returns
    -------
    dict with ``spa_pvalue`` (Hansen, studentised, consistent p-value), ``spa_pvalue_lower``,
    ``spa_pvalue_upper`` and ``reality_check_pvalue`` (White: not studentised, upper p-value).
    """
    from arch.bootstrap import SPA, RealityCheck

    bench = -np.asarray(benchmark_returns, dtype=float)
    models = -np.asarray(candidate_returns, dtype=float)
    spa = SPA(bench, models, block_size=block_size, reps=reps, bootstrap="stationary",
              studentize=True, seed=seed)
    spa.compute()
    rc = RealityCheck(bench, models, block_size=block_size, reps=reps, bootstrap="stationary",
                      studentize=False, seed=seed)
    rc.compute()
    return {
        "spa_pvalue": float(spa.pvalues["consistent"]),
        "spa_pvalue_lower": float(spa.pvalues["lower"]),
        "spa_pvalue_upper": float(spa.pvalues["upper"]),
        "reality_check_pvalue": float(rc.pvalues["upper"]),
    }
