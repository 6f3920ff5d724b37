"""Portfolio performance measures of proceedings section 4.2 and Figure 4.5, vectorised.

All functions take monthly series on the last axis, shape (..., T), so a stack of candidate
weight vectors (C, T) is measured in one call.
"""

from __future__ import annotations

import numpy as np

__all__ = ["METRICS", "information_ratio_ci", "max_drawdown", "performance"]

#: Names returned by :func:`performance` (the ``metric`` column of ``metrics.parquet``).
METRICS = (
    "hit_ratio", "information_ratio", "annual_excess_return", "annual_return", "return_ratio",
    "max_drawdown", "quintile_spread", "information_coefficient", "turnover",
    "information_ratio_low", "information_ratio_high",
)


def max_drawdown(returns: np.ndarray) -> np.ndarray:
    """Largest peak-to-trough loss of wealth ``W_t = prod_{s<=t} (1 + r_s)``, ``W_0 = 1``.

    ``max_t (1 - W_t / max_{s<=t} W_s)``, a fraction in [0, 1); shape (...,) from (..., T).
    """
    r = np.asarray(returns, dtype=float)
    wealth = np.cumprod(1.0 + r, axis=-1)
    ones = np.ones((*wealth.shape[:-1], 1))
    peak = np.maximum.accumulate(np.concatenate([ones, wealth], axis=-1), axis=-1)[..., 1:]
    return np.max(1.0 - wealth / peak, axis=-1, initial=0.0)


def information_ratio_ci(
    excess: np.ndarray, alpha: float = 0.05, periods_per_year: int = 12
) -> tuple[np.ndarray, np.ndarray]:
    """Confidence interval of the annualised information ratio, shape (...,) each.

    Uses the asymptotic variance of a Sharpe-type ratio of serially independent returns with
    skewness ``g3`` and kurtosis ``g4`` (Mertens 2002; Lo 2002 for normal returns):
    ``Var(SR) = (1 - g3 SR + (g4 - 1)/4 SR^2) / T`` for the per-period ``SR = mean / sd``;
    the interval ``SR +- z_{1-alpha/2} sqrt(Var)`` is then annualised by ``sqrt(12)``.
    """
    from scipy.stats import kurtosis, norm, skew

    e = np.asarray(excess, dtype=float)
    T = e.shape[-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        sr = e.mean(-1) / e.std(-1, ddof=1)
        g3 = skew(e, axis=-1)
        g4 = kurtosis(e, axis=-1, fisher=False)
        var = np.maximum(1 - g3 * sr + (g4 - 1) / 4 * sr**2, 1e-12) / T
    half = norm.ppf(1 - alpha / 2) * np.sqrt(var)
    ann = np.sqrt(periods_per_year)
    return (sr - half) * ann, (sr + half) * ann


def performance(
    portfolio_returns: np.ndarray,
    index_returns: np.ndarray,
    *,
    spread: np.ndarray | None = None,
    ic: np.ndarray | None = None,
    turnover: np.ndarray | None = None,
    periods_per_year: int = 12,
) -> dict[str, np.ndarray | float]:
    """Performance of monthly portfolio returns against the index (section 4.2, Figure 4.5).

    With ``e_t = p_t - b_t`` the monthly excess return over ``T`` months:

    * ``hit_ratio`` = share of months with ``p_t > b_t``;
    * ``information_ratio`` = ``mean(e) / std(e, ddof=1) * sqrt(12)``;
    * ``annual_excess_return`` = ``12 * mean(e)``;
    * ``annual_return`` = ``prod(1 + p_t) ** (12 / T) - 1`` (geometric, annualised);
    * ``return_ratio`` = ``mean(p) / std(p, ddof=1) * sqrt(12)`` (Figure 4.5's ratio of raw returns);
    * ``max_drawdown`` of the portfolio's wealth (:func:`max_drawdown`);
    * ``quintile_spread`` = mean monthly top-minus-bottom quantile return (if ``spread`` given);
    * ``information_coefficient`` = mean monthly Spearman IC (if ``ic`` given; NaN months skipped);
    * ``turnover`` = mean monthly one-way turnover (if ``turnover`` given);
    * ``information_ratio_low`` / ``_high``: its 95% confidence interval
      (:func:`information_ratio_ci`).

    Parameters
    ----------
    portfolio_returns : (..., T) simple monthly returns (fractions).
    index_returns : (T,) or broadcastable, the benchmark's monthly returns.
    spread, ic, turnover : optional (..., T) monthly series from the backtest.

    Returns
    -------
    dict of metric name -> float (1-D input) or array of shape ``(...)``; measures whose input
    is not given are NaN.
    """
    p = np.asarray(portfolio_returns, dtype=float)
    b = np.broadcast_to(np.asarray(index_returns, dtype=float), p.shape)
    T = p.shape[-1]
    if T < 2:
        raise ValueError(f"performance needs at least 2 months, got {T}")
    ann = float(periods_per_year)
    e = p - b
    with np.errstate(invalid="ignore", divide="ignore"):
        sd_e = e.std(axis=-1, ddof=1)
        sd_p = p.std(axis=-1, ddof=1)
        out: dict[str, np.ndarray] = {
            "hit_ratio": (p > b).mean(axis=-1),
            "information_ratio": np.where(sd_e > 0, e.mean(-1) / sd_e, np.nan) * np.sqrt(ann),
            "annual_excess_return": ann * e.mean(axis=-1),
            "annual_return": np.prod(1.0 + p, axis=-1) ** (ann / T) - 1.0,
            "return_ratio": np.where(sd_p > 0, p.mean(-1) / sd_p, np.nan) * np.sqrt(ann),
            "max_drawdown": max_drawdown(p),
        }
        nan = np.full(p.shape[:-1], np.nan)
        out["quintile_spread"] = (np.asarray(spread, float).mean(-1) if spread is not None
                                  else nan)
        out["information_coefficient"] = (np.nanmean(np.asarray(ic, float), axis=-1)
                                          if ic is not None else nan)
        out["turnover"] = (np.asarray(turnover, float).mean(-1) if turnover is not None
                           else nan)
        out["information_ratio_low"], out["information_ratio_high"] = information_ratio_ci(e)
    if p.ndim == 1:
        return {k: float(v) for k, v in out.items()}
    return out
