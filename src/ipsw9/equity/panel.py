"""Factor panels for equity ranking (proceedings chapter 4): loading, validation, alignment.

A *panel* is a long table with one row per (month, stock): ``date`` (month end), ``asset``,
``return`` (the simple return of that month, a fraction) and factor columns
``f_{i,j}(t)``.  Timing convention, used everywhere in :mod:`ipsw9.equity`:

* factor values dated month ``t`` are known at the end of month ``t``;
* they may only be used to rank stocks for the returns ``R_i(t+1)`` of the next month.

:func:`design` builds the aligned arrays once (``X[s] = f(t_s)``, ``R[s] = R(t_{s+1})``), so no
later step can pair a factor with a contemporaneous or earlier return by mistake.

Holdable stocks and delistings
    * a stock is holdable for month ``t+1`` only if its return of ``t+1`` is observed (a missing
      ``return`` drops the stock from that month, portfolio and index alike) -- with one
      exception, so that the backtest does not know in advance which stocks will vanish:
    * a stock *delists* when the panel has no row for it (neither a return nor a factor value)
      after its last return, before the panel ends.  In the month after its last return it is
      held to that last return: it stays holdable (it was listed when the portfolio was
      formed) and earns 0 that month (the position is worth its last price, the proceeds sit
      in cash); afterwards it is gone.  A panel of survivors (the S&P 500 file) has none.

Missing values
    * a missing factor value is set to the cross-sectional mean of that factor in that month
      (0 after the per-month standardisation), i.e. the stock is neutral on that factor.  This
      uses only month-``t`` information, so it cannot leak the future.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ipsw9.io import Column, InputError, TableSchema, read_table, validate_table

__all__ = [
    "Design",
    "Panel",
    "delisting_months",
    "design",
    "load_panel",
    "panel_from_frame",
    "panel_to_frame",
    "restrict",
    "simulate_equity",
    "standardize_cross_section",
]

KEY_COLUMNS = ("date", "asset", "return")
#: Largest plausible simple monthly return (a fraction: 10 = +1000 %); above is a unit error.
MAX_MONTHLY_RETURN = 10.0
#: Fewest months and assets a panel needs: two training and two test months (the schema minima
#: of split.train_months and split.test_months), and a cross-section to rank.
MIN_MONTHS, MIN_ASSETS = 4, 2


def check_panel(panel: Panel, source: str) -> Panel:
    """Refuse a panel the chapter cannot honestly analyse; return it unchanged.

    An all-missing or single-asset panel would still yield a complete-looking summary (an
    annual return of 0.0); so would one too short to split.  Raises InputError naming
    ``source``.
    """
    have = np.isfinite(panel.returns)
    n_assets = int(have.any(axis=0).sum())
    if not have.any():
        raise InputError(f"{source}: column 'return': every return is missing")
    if n_assets < MIN_ASSETS:
        raise InputError(f"{source}: {n_assets} asset(s) with returns; a cross-sectional model "
                         f"needs at least {MIN_ASSETS}")
    n_months = int((have.sum(axis=1) >= MIN_ASSETS).sum())
    if n_months < MIN_MONTHS:
        raise InputError(f"{source}: {n_months} month(s) with returns of at least {MIN_ASSETS} "
                         f"assets; the chapter needs at least {MIN_MONTHS}")
    if panel.factors.size and not np.isfinite(panel.factors).any():
        raise InputError(f"{source}: every factor value is missing")
    return panel


@dataclass(frozen=True)
class Panel:
    """A balanced array view of a long panel.

    Attributes
    ----------
    dates : (T,) ``datetime64[ns]`` month ends, consecutive months.
    assets : (N,) asset identifiers (str).
    factor_names : K factor names.
    returns : (T, N) simple monthly return of month ``t`` (fraction); NaN = missing.
    factors : (T, N, K) factor values known at the end of month ``t``; NaN = missing.
    """

    dates: np.ndarray
    assets: np.ndarray
    factor_names: tuple[str, ...]
    returns: np.ndarray
    factors: np.ndarray

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.factors.shape  # type: ignore[return-value]


@dataclass(frozen=True)
class Design:
    """Aligned arrays for forecasting: row ``s`` pairs factors of ``t_s`` with returns of ``t_{s+1}``.

    Attributes
    ----------
    X : (M, N, K) cross-sectionally standardised factors of month ``t_s`` (missing -> 0).
    R : (M, N) returns of month ``t_{s+1}`` (missing -> 0; see ``valid``).
    valid : (M, N) bool, True where ``R`` is observed (the stock is in the month-``s+1`` universe).
    dates : (M,) the *return* months ``t_{s+1}`` (the month each row is traded in).
    factor_dates : (M,) the months ``t_s`` whose factors are used.
    assets, factor_names : as in :class:`Panel`.
    """

    X: np.ndarray
    R: np.ndarray
    valid: np.ndarray
    dates: np.ndarray
    factor_dates: np.ndarray
    assets: np.ndarray
    factor_names: tuple[str, ...]

    def slice(self, rows: slice | np.ndarray) -> Design:
        """The design restricted to forecast rows ``rows`` (e.g. a training window)."""
        return Design(self.X[rows], self.R[rows], self.valid[rows], self.dates[rows],
                      self.factor_dates[rows], self.assets, self.factor_names)

    @property
    def n_months(self) -> int:
        return self.X.shape[0]


def standardize_cross_section(factors: np.ndarray, winsor: float | None) -> np.ndarray:
    """Per-month z-scores of each factor across stocks, missing values set to 0 (neutral).

    Parameters
    ----------
    factors : (T, N, K) raw factor values, NaN = missing.
    winsor : clip the z-scores to ``[-winsor, winsor]`` (None: no clipping); tames outliers
        such as the +300% month of Ken French's Paper industry.

    Returns
    -------
    (T, N, K) float array; a factor that is constant (or absent) in a month is 0 for all stocks.
    """
    f = np.asarray(factors, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        count = np.sum(np.isfinite(f), axis=1, keepdims=True)
        mean = np.nansum(f, axis=1, keepdims=True) / np.maximum(count, 1)
        dev = np.where(np.isfinite(f), f - mean, 0.0)
        sd = np.sqrt(np.sum(dev**2, axis=1, keepdims=True) / np.maximum(count - 1, 1))
        z = np.where(sd > 0, dev / np.where(sd > 0, sd, 1.0), 0.0)
    if winsor is not None:
        np.clip(z, -winsor, winsor, out=z)
    return z


def delisting_months(returns: np.ndarray, factors: np.ndarray) -> np.ndarray:
    """(T, N) bool: True in the month after a delisted stock's last return.

    A stock delists when, after its last observed return in month ``L < T - 1``, the panel
    holds nothing for it (no return, no factor value) in any later month.  ``returns`` (T, N),
    ``factors`` (T, N, K), NaN = missing.
    """
    T, N = returns.shape
    seen_ret = np.isfinite(returns)
    seen_any = seen_ret | (np.isfinite(factors).any(axis=-1) if factors.size else False)
    rows = np.arange(T)[:, None]
    last_ret = np.where(seen_ret, rows, -1).max(axis=0)        # (N,), -1 = never
    last_any = np.where(seen_any, rows, -1).max(axis=0)
    gone = (last_ret >= 0) & (last_ret < T - 1) & (last_any == last_ret)
    out = np.zeros((T, N), dtype=bool)
    out[last_ret[gone] + 1, np.flatnonzero(gone)] = True
    return out


def design(panel: Panel, *, winsor: float | None) -> Design:
    """Align factors of month ``t`` with returns of month ``t+1`` (the chapter's ranking set-up).

    ``S_i(t; w) = sum_j w_j f_{i,j}(t)`` (section 4.3.1) is formed from ``X[s]`` and judged by
    ``R[s]``, the next month's returns, so every consumer of a :class:`Design` is free of
    look-ahead by construction.

    A stock is holdable (``valid``) where its next return is observed, and in the month after
    a delisting (:func:`delisting_months`), where it is held at its last price (``R = 0``);
    see the module docstring.

    Returns
    -------
    Design with M = T - 1 rows.
    """
    if panel.returns.shape[0] < 2:
        raise ValueError("a panel needs at least two months to pair factors with next returns")
    z = standardize_cross_section(panel.factors, winsor)
    r_next = panel.returns[1:]
    observed = np.isfinite(r_next)
    valid = observed | delisting_months(panel.returns, panel.factors)[1:]
    return Design(
        X=z[:-1],
        R=np.where(observed, r_next, 0.0),
        valid=valid,
        dates=panel.dates[1:],
        factor_dates=panel.dates[:-1],
        assets=panel.assets,
        factor_names=panel.factor_names,
    )


def _has_numbers(col: pd.Series) -> bool:
    """True for a numeric (or all-missing) column, or a text column with a numeric value."""
    if pd.api.types.is_bool_dtype(col) or pd.api.types.is_datetime64_any_dtype(col):
        return False
    if pd.api.types.is_numeric_dtype(col) or col.isna().all():
        return True
    return bool(pd.to_numeric(col, errors="coerce").notna().any())


def panel_from_frame(
    df: pd.DataFrame,
    factors: Sequence[str] | None = None,
    source: str = "<panel>",
) -> Panel:
    """Validate a long panel and pivot it to arrays.

    Parameters
    ----------
    df : long table with ``date``, ``asset``, ``return`` and factor columns.
    factors : factor columns to use; default every other column holding numbers (a column
        with no numeric value, e.g. a sector name, is ignored).
    source : name used in error messages (the file).

    Raises
    ------
    ValueError naming ``source``, column and 1-based data row for: a missing key column, a
    non-numeric factor or return, a duplicated (date, asset), an unparseable date, or a gap in
    the monthly calendar (factors of ``t`` could then be paired with returns of ``t+2``).
    """
    if len(df) == 0:
        raise InputError(f"{source}: no data rows")
    if factors is None:
        # "Every other numeric column": a column none of whose values reads as a number (a
        # sector or company name) is not a factor.  A column with some numbers is one, so a
        # stray non-numeric cell in it is still an error naming its row.
        factors = [c for c in df.columns if c not in KEY_COLUMNS and _has_numbers(df[c])]
    factors = list(factors)
    if not factors:
        raise InputError(f"{source}: no factor columns (have {list(df.columns)})")
    missing = [c for c in factors if c not in df.columns]
    if missing:
        raise InputError(f"{source}: column '{missing[0]}', header: factor column missing")
    schema = TableSchema(
        columns=(
            Column("date", "datetime"),
            Column("asset", "str"),
            Column("return", "float", nullable=True,
                   check=lambda v: (v > -1.0) & (v <= MAX_MONTHLY_RETURN),
                   check_doc=f"in (-1, {MAX_MONTHLY_RETURN:g}] (a simple monthly return, as a "
                             "fraction)"),
            *(Column(f, "float", nullable=True) for f in factors),
        ),
        allow_extra=True,
    )
    df = df.copy()
    if "asset" in df.columns:
        # Numeric tickers/permnos are identifiers, not numbers.
        isna = df["asset"].isna()
        df["asset"] = df["asset"].astype(object).where(isna, df["asset"].astype(str))
    df = validate_table(df, schema, source=source)
    # Keys are calendar months: two rows dated in the same month are the same observation.
    month = (df["date"].dt.year.to_numpy() * 12 + df["date"].dt.month.to_numpy() - 1)
    dup = pd.DataFrame({"m": month, "a": df["asset"].to_numpy()}).duplicated().to_numpy()
    if dup.any():
        pos = int(np.flatnonzero(dup)[0])
        raise InputError(f"{source}: column 'date,asset', row {pos + 1}: duplicated key "
                         f"(date={df['date'].iloc[pos].date()}, asset={df['asset'].iloc[pos]!r})")
    ordinal = np.unique(month)
    gaps = np.flatnonzero(np.diff(ordinal) != 1)
    if gaps.size:
        before, after = (f"{o // 12}-{o % 12 + 1:02d}" for o in ordinal[gaps[0]:gaps[0] + 2])
        row = int(np.flatnonzero(month == ordinal[gaps[0] + 1])[0]) + 1
        raise InputError(f"{source}: column 'date', row {row}: months are not consecutive "
                         f"(nothing between {before} and {after})")
    t_idx = (month - ordinal[0]).astype(np.int64)
    assets, a_idx = np.unique(df["asset"].to_numpy(dtype=str), return_inverse=True)
    T, N, K = len(ordinal), len(assets), len(factors)
    returns = np.full((T, N), np.nan)
    returns[t_idx, a_idx] = df["return"].to_numpy(dtype=float)
    fac = np.full((T, N, K), np.nan)
    fac[t_idx, a_idx, :] = df[factors].to_numpy(dtype=float)
    dates = pd.date_range(pd.Timestamp(year=int(ordinal[0] // 12), month=int(ordinal[0] % 12 + 1),
                                       day=1), periods=T, freq="ME").to_numpy()
    return Panel(dates=dates, assets=assets.astype(object), factor_names=tuple(factors),
                 returns=returns, factors=fac)


def load_panel(path: str | Path, factors: Sequence[str] | None = None) -> Panel:
    """Read a long panel from Parquet or CSV and validate it (see :func:`panel_from_frame`)."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such file")
    df = read_table(p)  # one-line errors for empty, corrupt, mis-named or ragged files
    return check_panel(panel_from_frame(df, factors, source=str(p)), str(p))


def panel_to_frame(panel: Panel) -> pd.DataFrame:
    """The long table of a :class:`Panel` (rows where the return or any factor is present)."""
    T, N, K = panel.factors.shape
    out = pd.DataFrame({
        "date": np.repeat(panel.dates, N),
        "asset": np.tile(panel.assets.astype(str), T),
        "return": panel.returns.reshape(-1),
    })
    flat = panel.factors.reshape(T * N, K)
    for j, name in enumerate(panel.factor_names):
        out[name] = flat[:, j]
    keep = np.isfinite(out["return"].to_numpy()) | np.isfinite(flat).any(axis=1)
    return out.loc[keep].reset_index(drop=True)


# --------------------------------------------------------------------------------------------
# Seeded generator with planted truth
# --------------------------------------------------------------------------------------------

def simulate_equity(
    *,
    n_assets: int,
    n_factors: int,
    n_months: int,
    seed: int,
    n_decaying: int,
    premium: float,
    half_life: float,
    switch_on: int,
    switch_off: int,
    idio_vol: float,
    n_industries: int = 6,
    market_mean: float = 0.008,
    market_vol: float = 0.045,
    industry_vol: float = 0.03,
    missing_factor: float = 0.01,
    missing_return: float = 0.002,
    start: str = "1992-12-31",
) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """A synthetic Genus-like universe with known factor premia.

    The parameters without a default are the config section ``equity.simulate`` (the schema
    holds their defaults: 60 stocks, 34 factors, 149 forecast months like Genus' sample).

    Model (forecast row ``s = 0..n_months-1`` pairs factors of month ``t_s`` with returns of
    ``t_{s+1}``; the panel therefore has ``n_months + 1`` month ends)::

        R_i(t_{s+1}) = beta_i m(s) + g_{ind(i)}(s) + sum_j lambda_j(s) z_{i,j}(t_s) + eps_i(s)

    * ``m ~ N(market_mean, market_vol^2)`` market, ``beta_i ~ U(0.6, 1.4)``;
      ``g_k ~ N(0, industry_vol^2)`` industry shocks; ``eps ~ N(0, idio_vol^2)``.
    * ``z_{i,j}`` are cross-sectionally standard AR(1) scores (persistence ``rho_j ~ U(0.5,
      0.95)``); the noise factors are correlated within groups of four (corr 0.3), the
      predictive ones are independent of everything; all are reported as raw values
      ``a_j + b_j z`` with arbitrary location and scale (so users must standardise).
    * premia (monthly return per unit z): factors ``0..n_decaying-1`` decay,
      ``lambda = premium * 2^(-s / half_life)``; factor ``n_decaying`` ("new factor") is 0 before
      row ``switch_on`` and ``premium`` from it on; factor ``n_decaying + 1`` is ``premium``
      before row ``switch_off`` and 0 after; the rest are noise (lambda = 0).
    * a share ``missing_factor`` of factor cells and ``missing_return`` of returns are missing.

    Returns
    -------
    panel : long DataFrame (date, asset, return, f01..fK).
    truth : long DataFrame (date = return month, factor, role, premium) of the planted premia.
    meta : dict of the generator's parameters, roles and change months.
    """
    if n_factors < n_decaying + 2:
        raise ValueError("n_factors must leave room for the decaying, new and dying factors")
    if not 0 < switch_on < n_months or not 0 < switch_off < n_months:
        raise ValueError("switch_on and switch_off must be rows inside the sample")
    rng = np.random.default_rng(seed)
    T, N, K = n_months + 1, n_assets, n_factors
    names = [f"f{j + 1:02d}" for j in range(K)]
    roles = np.array(["noise"] * K, dtype=object)
    roles[:n_decaying] = "decaying"
    roles[n_decaying] = "switch_on"
    roles[n_decaying + 1] = "switch_off"

    s = np.arange(n_months)
    lam = np.zeros((n_months, K))
    lam[:, :n_decaying] = premium * 2.0 ** (-s / half_life)[:, None]
    lam[:, n_decaying] = np.where(s >= switch_on, premium, 0.0)
    lam[:, n_decaying + 1] = np.where(s < switch_off, premium, 0.0)

    # Noise factors come in correlated groups of four (like several value ratios); the planted
    # predictive factors are independent, so a noise factor's IC is truly zero.
    n_pred = n_decaying + 2
    group = np.arange(K - n_pred) // 4
    rho_c = np.r_[np.zeros(n_pred), np.full(K - n_pred, 0.3)]
    common = np.zeros((T, N, K))
    common[:, :, n_pred:] = rng.standard_normal((T, N, group.max() + 1))[:, :, group]
    innov = np.sqrt(rho_c) * common + np.sqrt(1 - rho_c) * rng.standard_normal((T, N, K))
    rho = rng.uniform(0.5, 0.95, K)
    z = np.empty((T, N, K))
    z[0] = innov[0]
    scale = np.sqrt(1 - rho**2)
    for t in range(1, T):  # AR(1) recursion in time, vectorised over stocks and factors
        z[t] = rho * z[t - 1] + scale * innov[t]
    z = (z - z.mean(axis=1, keepdims=True)) / z.std(axis=1, ddof=1, keepdims=True)

    beta = rng.uniform(0.6, 1.4, N)
    industry = rng.integers(0, n_industries, N)
    market = rng.normal(market_mean, market_vol, n_months)
    ind_shock = rng.normal(0.0, industry_vol, (n_months, n_industries))[:, industry]
    eps = rng.normal(0.0, idio_vol, (n_months, N))
    signal = np.einsum("snk,sk->sn", z[:-1], lam)
    r = beta * market[:, None] + ind_shock + signal + eps
    r = np.maximum(r, -0.95)
    returns = np.vstack([rng.normal(market_mean, market_vol, (1, N)).clip(-0.95), r])

    loc = rng.normal(0.0, 5.0, K)
    sc = rng.uniform(0.1, 10.0, K)
    raw = loc + sc * z
    raw[rng.random(raw.shape) < missing_factor] = np.nan
    returns[rng.random(returns.shape) < missing_return] = np.nan

    dates = pd.date_range(pd.Timestamp(start), periods=T, freq="ME").to_numpy()
    assets = np.array([f"S{i + 1:03d}" for i in range(N)], dtype=object)
    panel = Panel(dates=dates, assets=assets, factor_names=tuple(names), returns=returns,
                  factors=raw)
    frame = panel_to_frame(panel)
    truth = pd.DataFrame({
        "date": np.repeat(dates[1:], K),
        "factor": np.tile(names, n_months),
        "role": np.tile(roles.astype(str), n_months),
        "premium": lam.reshape(-1),
    })
    meta = {
        "model": "R_i(t+1) = beta_i m + g_ind(i) + sum_j lambda_j(t) z_ij(t) + eps",
        "n_assets": N, "n_factors": K, "n_months": n_months, "seed": seed,
        "premium": premium, "half_life": half_life, "idio_vol": idio_vol,
        "market_mean": market_mean, "market_vol": market_vol, "industry_vol": industry_vol,
        "n_industries": n_industries,
        "roles": dict(zip(names, roles.astype(str).tolist())),
        "switch_on_factor": names[n_decaying],
        "switch_on_row": switch_on,
        "switch_on_date": str(pd.Timestamp(dates[1 + switch_on]).date()),
        "switch_off_factor": names[n_decaying + 1],
        "switch_off_row": switch_off,
        "switch_off_date": str(pd.Timestamp(dates[1 + switch_off]).date()),
        "predictive_factors": [names[j] for j in range(n_decaying + 2)],
        "ar1_rho": dict(zip(names, rho.round(4).tolist())),
    }
    return frame, truth, meta


def restrict(panel: Panel, start: str | None = None, end: str | None = None) -> Panel:
    """The months ``start`` .. ``end`` (``YYYY-MM``, inclusive; None = open) of a panel."""
    d = pd.DatetimeIndex(panel.dates)
    keep = np.ones(len(d), bool)
    if start:
        keep &= d >= pd.Timestamp(start) + pd.offsets.MonthEnd(0)
    if end:
        keep &= d <= pd.Timestamp(end) + pd.offsets.MonthEnd(0)
    if keep.sum() < 2:
        raise ValueError(f"fewer than two months between start={start} and end={end}")
    return Panel(panel.dates[keep], panel.assets, panel.factor_names, panel.returns[keep],
                 panel.factors[keep])
