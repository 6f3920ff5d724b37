"""Real public panels standing in for Genus' proprietary 60 stocks x 34 factors.

* Kenneth French industry portfolio files (``49_Industry_Portfolios.CSV`` and the like): several
  tables in one CSV, returns in **percent**, missing values coded **-99.99 / -999**.
* The 200-stock S&P 500 monthly return panel (the original ``sp500_rets.rda`` or its CSV;
  ``sp500_dates`` = YYYY-MM and
  one column of simple returns, as fractions, per company).

Characteristics are computed *point in time*: the value dated month ``t`` uses only data
published by the end of month ``t`` (:func:`return_characteristics`, :func:`industry_panel`).
Each is oriented so that the premium documented in the literature is positive.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

import numpy as np
import pandas as pd

from ipsw9.equity.panel import MAX_MONTHLY_RETURN, Panel, check_panel
from ipsw9.io import (
    InputError,
    binary_format,
    check_input_digest,
    date_order_problem,
    expected_digest,
    read_csv_checked,
)

__all__ = ["industry_panel", "read_french_tables", "return_characteristics", "sp500_panel"]

MISSING_CODES = (-99.99, -999.0)
_MONTH = re.compile(r"^\s*(\d{6})\s*,")
_YEAR = re.compile(r"^\s*(\d{4})\s*,")


def read_french_tables(path: str | Path) -> dict[str, pd.DataFrame]:
    """All tables of a Kenneth French CSV, keyed by their title (stripped).

    A table is a title line, a header line starting with a comma, and data rows whose first field
    is ``YYYYMM`` (monthly; index = month-end Timestamp) or ``YYYY`` (annual; index = int year).
    A header without a title (the factor file's monthly table) gets the title ``"Monthly"``.
    Column names are stripped; -99.99 and -999 become NaN; values stay in the file's units.

    Raises InputError naming the file and line for a data row with the wrong number of fields,
    a non-numeric or non-finite value, or dates that are not consecutive and increasing
    (swapped, repeated or missing months/years would silently break point-in-time order).
    """
    p = Path(path)
    raw = p.read_bytes()
    if expected_digest(p) is not None:
        check_input_digest(p, raw)
    if not raw.strip():
        raise InputError(f"{p}: empty file")
    if b"\0" in raw[:65536] or binary_format(raw[:8]):
        raise InputError(f"{p}: not a Kenneth French CSV text file "
                         f"({binary_format(raw[:8]) or 'binary data'})")
    lines = raw.decode("latin-1").splitlines()
    tables: dict[str, pd.DataFrame] = {}
    i = 0
    while i < len(lines):
        if not lines[i].startswith(","):
            i += 1
            continue
        # The title is the line right above the header; the factor file's monthly table has none.
        above = lines[i - 1].strip() if i > 0 else ""
        name = above if above and not _MONTH.match(above) else "Monthly"
        header = [c.strip() for c in lines[i].split(",")[1:]]
        j = i + 1
        while j < len(lines) and (_MONTH.match(lines[j]) or _YEAR.match(lines[j])):
            j += 1
        if j > i + 1:
            tables[name] = _parse_block(lines[i + 1:j], header, p, i + 2)
        i = j
    if not tables:
        raise InputError(f"{p}: no Kenneth French tables found (header lines start with ',')")
    return tables


def _parse_block(body: list[str], header: list[str], path: Path, first_line: int
                 ) -> pd.DataFrame:
    ncol = len(header) + 1
    dup = [h for i, h in enumerate(header) if h in header[:i]]
    if dup:
        raise InputError(f"{path}: line {first_line - 1}: column name '{dup[0]}' appears twice")
    for k, row in enumerate(body):
        if row.count(",") + 1 != ncol:
            raise InputError(f"{path}: line {first_line + k}: expected {ncol} fields, "
                             f"got {row.count(',') + 1}")
    try:
        df = pd.read_csv(io.StringIO("\n".join(body)), header=None, names=["key", *header],
                         skipinitialspace=True, dtype=str)
    except (pd.errors.ParserError, ValueError) as e:
        raise InputError(f"{path}: line {first_line}: table not readable "
                         f"({str(e).splitlines()[0][:120]})") from None
    vals = df[header].apply(pd.to_numeric, errors="coerce")
    bad = vals.isna().to_numpy() & df[header].notna().to_numpy()
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise InputError(f"{path}: line {first_line + r}, column '{header[c]}': "
                         f"not a number: {df[header[c]].iloc[r]!r}")
    arr = vals.to_numpy(dtype=float, copy=True)
    nonfinite = ~np.isfinite(arr) & ~np.isnan(arr)
    if nonfinite.any():
        r, c = np.argwhere(nonfinite)[0]
        raise InputError(f"{path}: line {first_line + r}, column '{header[c]}': non-finite "
                         f"value {arr[r, c]}")
    arr[np.isin(arr, MISSING_CODES)] = np.nan
    key = df["key"].astype(str).str.strip()
    monthly = key.str.len().iloc[0] == 6
    if monthly:
        idx = pd.to_datetime(key, format="%Y%m", errors="coerce")
        if idx.isna().any():
            r = int(np.flatnonzero(idx.isna().to_numpy())[0])
            raise InputError(f"{path}: line {first_line + r}: {key.iloc[r]!r} is not a month "
                             "YYYYMM")
        idx = idx + pd.offsets.MonthEnd(0)
        ordinal = (idx.dt.year * 12 + idx.dt.month - 1).to_numpy()
    else:
        idx = key.astype(int)
        ordinal = idx.to_numpy()
    problem = date_order_problem(ordinal, "month" if monthly else "year")
    if problem:
        r, what = problem
        raise InputError(f"{path}: line {first_line + r}: date {key.iloc[r]} {what}; dates must "
                         "be consecutive and increasing")
    out = pd.DataFrame(arr, index=pd.Index(idx, name="date"), columns=header)
    out.attrs["first_line"] = first_line
    return out


def return_characteristics(returns: np.ndarray, market: np.ndarray | None = None,
                           beta_window: int = 36) -> dict[str, np.ndarray]:
    """Return-based characteristics known at the end of each month, each (T, N).

    * ``mom_12_1``: compound return of months t-11 .. t-1 (skipping month t), Jegadeesh-Titman;
    * ``rev_1``: minus the return of month t (short-term reversal);
    * ``low_vol_12``: minus the standard deviation of months t-11 .. t;
    * ``low_beta_36``: minus the OLS beta on ``market`` over months t-35 .. t (at least 24
      observed); ``market`` defaults to the equal-weighted mean of ``returns``.

    Missing inputs give missing characteristics (NaN), never values borrowed from later months.
    """
    r = np.asarray(returns, dtype=float)
    T, N = r.shape
    mkt = np.nanmean(r, axis=1) if market is None else np.asarray(market, float)

    def rolling_sum(a: np.ndarray, w: int) -> tuple[np.ndarray, np.ndarray]:
        ok = np.isfinite(a)
        c = np.concatenate([np.zeros((1, *a.shape[1:])), np.cumsum(np.where(ok, a, 0), 0)])
        n = np.concatenate([np.zeros((1, *a.shape[1:])), np.cumsum(ok, 0)])
        s = np.full(a.shape, np.nan)
        cnt = np.zeros(a.shape)
        s[w - 1:] = c[w:] - c[:-w]
        cnt[w - 1:] = n[w:] - n[:-w]
        return s, cnt

    logr = np.log1p(r)
    s11, n11 = rolling_sum(logr, 11)
    mom = np.full((T, N), np.nan)
    mom[1:] = np.where(n11[:-1] == 11, np.expm1(s11[:-1]), np.nan)  # months t-11..t-1
    s1, c12 = rolling_sum(r, 12)
    s2, _ = rolling_sum(r**2, 12)
    with np.errstate(invalid="ignore"):
        vol = np.sqrt(np.maximum(s2 - s1**2 / 12, 0) / 11)
    vol = np.where(c12 == 12, vol, np.nan)
    w = beta_window
    m2 = np.broadcast_to(mkt[:, None], r.shape)
    both = np.isfinite(r) & np.isfinite(m2)
    rx, mx = np.where(both, r, np.nan), np.where(both, m2, np.nan)
    sx, cnt = rolling_sum(mx, w)
    sy, _ = rolling_sum(rx, w)
    sxy, _ = rolling_sum(rx * mx, w)
    sxx, _ = rolling_sum(mx * mx, w)
    with np.errstate(invalid="ignore", divide="ignore"):
        cov = sxy - sx * sy / cnt
        var = sxx - sx**2 / cnt
        beta = np.where((cnt >= 24) & (var > 0), cov / var, np.nan)
    return {"mom_12_1": mom, "rev_1": -r, "low_vol_12": -vol, "low_beta_36": -beta}


def _to_panel(dates: pd.DatetimeIndex, assets: list[str], returns: np.ndarray,
              chars: dict[str, np.ndarray]) -> Panel:
    names = tuple(chars)
    return Panel(dates=dates.to_numpy(dtype="datetime64[ns]"),
                 assets=np.array(assets, dtype=object), factor_names=names,
                 returns=returns, factors=np.stack([chars[k] for k in names], axis=-1))


def industry_panel(path: str | Path, *, weighting: str, start: str | None = None,
                   end: str | None = None) -> Panel:
    """Industry portfolios as a stock panel with point-in-time characteristics.

    Returns are the value- (or equal-) weighted monthly returns divided by 100; an industry with
    no firms (Number of Firms 0, or a -99.99 code) is missing that month.  Characteristics: the
    return-based ones of :func:`return_characteristics` (market = equal-weighted universe), and

    * ``small_size``: minus log Average Firm Size.  The file's month-``t`` value is believed to
      be market equity at the end of ``t-1`` (PROVENANCE.md), so it is used as is at ``t``: one
      month stale, never the end-of-``t`` value that the month-``t+1`` row reports;
    * ``value_bm``: log of "Sum of BE / Sum of ME" for year ``y``, used from July of ``y`` to June
      of ``y+1`` (the Fama-French July lag; book equity of fiscal year ``y-1``).

    ``start``/``end`` (``YYYY-MM``) cut the sample *after* the characteristics are computed, so
    the first months keep their history.
    """
    p = Path(path)
    tables = read_french_tables(p)
    key = ("Average Value Weighted Returns -- Monthly" if weighting == "value"
           else "Average Equal Weighted Returns -- Monthly")
    needed = [key, "Number of Firms in Portfolios", "Average Firm Size", "Sum of BE / Sum of ME"]
    for k in needed:
        if k not in tables:
            raise InputError(f"{p}: table '{k}' not found (have {sorted(tables)})")
    ret = tables[key]
    assets = list(ret.columns)
    for k in needed[1:]:
        missing = [a for a in assets if a not in tables[k].columns]
        if missing:
            raise InputError(f"{p}: table '{k}' has no column '{missing[0]}' of the returns table"
                             f" (line {tables[k].attrs['first_line'] - 1})")
    nfirm = tables["Number of Firms in Portfolios"].reindex(ret.index)[assets]
    size = tables["Average Firm Size"].reindex(ret.index)[assets]
    r = ret.to_numpy(dtype=float, copy=True) / 100.0
    _check_returns(r, list(ret.columns), p, lambda i: f"line {ret.attrs['first_line'] + i}",
                   "%")
    r[~(nfirm.to_numpy() > 0)] = np.nan
    chars = return_characteristics(r)
    with np.errstate(divide="ignore", invalid="ignore"):
        chars["small_size"] = -np.log(np.where(size.to_numpy() > 0, size.to_numpy(), np.nan))
        bm = tables["Sum of BE / Sum of ME"][assets]
        bm_year = np.where(ret.index.month >= 7, ret.index.year, ret.index.year - 1)
        bm_vals = bm.reindex(bm_year).to_numpy()
        chars["value_bm"] = np.log(np.where(bm_vals > 0, bm_vals, np.nan))
    sel = np.ones(len(ret.index), bool)
    if start:
        sel &= ret.index >= pd.Timestamp(start) + pd.offsets.MonthEnd(0)
    if end:
        sel &= ret.index <= pd.Timestamp(end) + pd.offsets.MonthEnd(0)
    if sel.sum() < 2:
        raise InputError(f"{p}: fewer than two months between start={start} and end={end}")
    return check_panel(_to_panel(ret.index[sel], assets, r[sel],
                                 {k: v[sel] for k, v in chars.items()}), str(p))


def _check_returns(r: np.ndarray, assets: list[str], path: Path, where, unit: str) -> None:
    """Simple returns must lie in (-100 %, MAX_MONTHLY_RETURN]: below -100 % is impossible, far
    above is a unit or typing error.  Raises InputError naming the line/row and column."""
    scale = 100.0 if unit == "%" else 1.0
    bad = ~np.isnan(r) & ~((r > -1.0) & (r <= MAX_MONTHLY_RETURN))
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise InputError(f"{path}: {where(i)}, column '{assets[j]}': return {r[i, j] * scale:g}"
                         f"{unit} outside the plausible (-100 %, {MAX_MONTHLY_RETURN * 100:g} %] "
                         "of a monthly simple return")


def read_return_frame(path: Path) -> pd.DataFrame:
    """The wide return table: CSV, or the original R data file (``.rda``/``.RData``).

    The R file (``sp500_rets.rda`` of the auxPort package) is read with the pure-Python
    ``rdata`` package; it must hold exactly one data frame.  Its ``sp500_dates`` factor becomes
    text, as in the CSV made from it.
    """
    if path.suffix.lower() not in (".rda", ".rdata"):
        return read_csv_checked(path)
    import rdata

    try:
        objects = rdata.read_rda(str(path))
    except Exception as e:  # rdata raises plain Exceptions/ValueErrors for malformed files
        raise InputError(f"{path}: not a readable R data file ({type(e).__name__}: "
                         f"{str(e)[:200]})") from None
    frames = [v for v in objects.values() if isinstance(v, pd.DataFrame)]
    if len(frames) != 1:
        raise InputError(f"{path}: expected one data frame in the R data file, found "
                         f"{len(frames)} (objects: {', '.join(objects)[:200]})")
    df = frames[0].reset_index(drop=True)
    for c in df.columns:
        if isinstance(df[c].dtype, pd.CategoricalDtype):
            df[c] = df[c].astype(str)
    return df


def sp500_panel(path: str | Path, *, start: str | None = None, end: str | None = None) -> Panel:
    """The 200-stock S&P 500 return panel with return-based characteristics.

    Returns are price-only fractions (dividends excluded; see PROVENANCE.md), so only
    return-based factors are computed.  Raises ValueError naming file, row and column for a
    non-numeric value.
    """
    p = Path(path)
    df = read_return_frame(p)
    if "sp500_dates" not in df.columns:
        raise InputError(f"{p}: column 'sp500_dates', header: required column missing")
    dates = pd.to_datetime(df["sp500_dates"].astype(str), format="%Y-%m", errors="coerce")
    if dates.isna().any():
        row = int(np.flatnonzero(dates.isna().to_numpy())[0]) + 1
        raise InputError(f"{p}: column 'sp500_dates', row {row}: expected YYYY-MM, got "
                         f"{df['sp500_dates'].iloc[row - 1]!r}")
    dates = pd.DatetimeIndex(dates) + pd.offsets.MonthEnd(0)
    problem = date_order_problem((dates.year * 12 + dates.month).to_numpy())
    if problem:
        row, what = problem[0] + 1, problem[1]
        raise InputError(f"{p}: column 'sp500_dates', row {row}: "
                         f"{df['sp500_dates'].iloc[row - 1]} {what}; months must be consecutive "
                         "and increasing")
    assets = [c for c in df.columns if c != "sp500_dates"]
    vals = df[assets].apply(pd.to_numeric, errors="coerce")
    bad = vals.isna().to_numpy() & df[assets].notna().to_numpy()
    if bad.any():
        r0, c0 = np.argwhere(bad)[0]
        raise InputError(f"{p}: column '{assets[c0]}', row {r0 + 1}: not a number: "
                         f"{df[assets[c0]].iloc[r0]!r}")
    r = vals.to_numpy(dtype=float, copy=True)
    _check_returns(r, assets, p, lambda i: f"row {i + 1}", "")
    chars = return_characteristics(r)
    sel = np.ones(len(dates), bool)
    if start:
        sel &= dates >= pd.Timestamp(start) + pd.offsets.MonthEnd(0)
    if end:
        sel &= dates <= pd.Timestamp(end) + pd.offsets.MonthEnd(0)
    return check_panel(_to_panel(dates[sel], assets, r[sel],
                                 {k: v[sel] for k, v in chars.items()}), str(p))
