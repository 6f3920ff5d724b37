"""Panel validation at the door, alignment of factors(t) with returns(t+1), the generator."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ipsw9.equity.backtest import run_backtest
from ipsw9.equity.models import NNLSRanker
from ipsw9.equity.panel import (
    design,
    load_panel,
    panel_from_frame,
    panel_to_frame,
    restrict,
    simulate_equity,
    standardize_cross_section,
)


def small_frame() -> pd.DataFrame:
    dates = pd.date_range("2000-01-31", periods=4, freq="ME")
    return pd.DataFrame({
        "date": np.repeat(dates, 3), "asset": ["A", "B", "C"] * 4,
        "return": np.arange(12) / 100.0, "value": np.arange(12, dtype=float)})


def test_design_pairs_factors_of_t_with_returns_of_t_plus_1():
    p = panel_from_frame(small_frame())
    d = design(p, winsor=None)
    assert d.X.shape == (3, 3, 1)
    np.testing.assert_array_equal(d.R, p.returns[1:])
    np.testing.assert_array_equal(d.factor_dates, p.dates[:-1])
    np.testing.assert_array_equal(d.dates, p.dates[1:])


def test_a_contemporaneous_peek_factor_earns_nothing_but_a_next_month_one_does():
    """Would catch look-ahead: a factor equal to the same month's return is useless for the
    next month (iid returns); the same information shifted one month is perfect."""
    rng = np.random.default_rng(0)
    T, N = 80, 40
    r = rng.normal(0.01, 0.05, (T, N))
    peek = r.copy()                       # known at the end of t: legitimate, no power
    oracle = np.vstack([r[1:], np.zeros((1, N))])  # the *next* return: only look-ahead has it
    dates = pd.date_range("2001-01-31", periods=T, freq="ME")
    frame = pd.DataFrame({"date": np.repeat(dates, N), "asset": np.tile([f"s{i}" for i in range(N)], T),
                          "return": r.reshape(-1), "peek": peek.reshape(-1),
                          "oracle": oracle.reshape(-1)})
    d = design(panel_from_frame(frame), winsor=None)
    res_peek = run_backtest(d.X[..., 0], d.R, d.valid, quantile=0.2, cost_bps=0.0)
    res_oracle = run_backtest(d.X[..., 1], d.R, d.valid, quantile=0.2, cost_bps=0.0)
    assert abs(np.nanmean(res_peek.ic)) < 0.05
    assert np.nanmean(res_oracle.ic) > 0.99
    # A model fitted through the design also cannot exploit the peek factor.
    w = NNLSRanker().fit(d.X[..., :1], d.R, d.valid).weights_
    assert abs(w[0]) < 0.01


def test_truncating_the_future_leaves_the_past_design_unchanged(synthetic):
    frame, _, _, panel, full = synthetic
    cut = frame[frame["date"] <= panel.dates[80]]
    part = design(panel_from_frame(cut), winsor=3.0)
    np.testing.assert_array_equal(part.X, full.X[: part.n_months])
    np.testing.assert_array_equal(part.R, full.R[: part.n_months])


def test_standardisation_is_per_month_and_missing_is_neutral():
    f = np.array([[[1.0], [2.0], [np.nan], [5.0]], [[10.0], [10.0], [10.0], [10.0]]])
    z = standardize_cross_section(f, winsor=None)
    vals = np.array([1.0, 2.0, 5.0])
    np.testing.assert_allclose(z[0, [0, 1, 3], 0], (vals - vals.mean()) / vals.std(ddof=1))
    assert z[0, 2, 0] == 0.0 and np.all(z[1] == 0.0)


@pytest.mark.parametrize("mutate, message", [
    (lambda df: df.assign(value=df["value"].astype(object).where(df.index != 4, "1.2.3")),
     r"column 'value', row 5: expected a number"),
    (lambda df: pd.concat([df, df.iloc[[2]]], ignore_index=True),
     r"column 'date,asset', row 13: duplicated key"),
    (lambda df: df[df["date"] != df["date"].iloc[3]], r"column 'date', row 4: months are not"),
    (lambda df: df.drop(columns="return"), r"column 'return', header: required column missing"),
    (lambda df: df.assign(**{"return": df["return"].where(df.index != 7, -3.0)}),
     r"column 'return', row 8: value .*-3.0.* fails the check"),
])
def test_bad_panels_are_rejected_naming_file_row_and_column(tmp_path, mutate, message):
    path = tmp_path / "bad.csv"
    mutate(small_frame()).to_csv(path, index=False)
    with pytest.raises(ValueError, match=message) as err:
        load_panel(path)
    assert str(path) in str(err.value)


def test_missing_returns_drop_the_stock_for_that_month(tmp_path):
    df = small_frame()
    df.loc[4, "return"] = np.nan     # asset B, month 2
    path = tmp_path / "p.parquet"
    df.to_parquet(path)
    d = design(load_panel(path), winsor=3.0)
    assert not d.valid[0, 1] and d.valid[0].sum() == 2 and d.R[0, 1] == 0.0


def test_round_trip_and_restrict(synthetic):
    _frame, _, _, panel, _ = synthetic
    again = panel_from_frame(panel_to_frame(panel))
    np.testing.assert_array_equal(again.factors, panel.factors)
    sub = restrict(panel, "1995-01", "1996-12")
    assert sub.shape[0] == 24 and str(sub.dates[0])[:7] == "1995-01"


def test_generator_plants_what_it_says(synthetic, eq):
    frame, truth, meta, panel, d = synthetic
    assert panel.shape == (150, 60, 34) and d.n_months == 149
    lam = truth.pivot(index="date", columns="factor", values="premium").to_numpy()
    on = int(meta["switch_on_factor"][1:]) - 1
    assert lam[: meta["switch_on_row"], on].max() == 0 and lam[meta["switch_on_row"]:, on].min() > 0
    # Cross-sectional regression slopes of next returns on z recover the planted premia.
    z = d.X
    slopes = np.einsum("mnk,mn->mk", z, d.R - d.R.mean(1, keepdims=True)) / np.einsum(
        "mnk,mnk->mk", z, z)
    pred = meta["predictive_factors"]
    mean_slope = pd.Series(slopes[:60].mean(0), index=panel.factor_names)
    sd = slopes[:60].std(0, ddof=1) / np.sqrt(60)
    assert (mean_slope[pred[:3]] / sd[:3] > 2).all()        # decaying factors, early months
    noise = [f for f, r in meta["roles"].items() if r == "noise"]
    assert np.mean(np.abs(mean_slope[noise] / pd.Series(sd, index=panel.factor_names)[noise]) < 2.5) > 0.9
    # Same seed, same data.
    again, _, _ = simulate_equity(**{**eq["simulate"], "seed": 11})
    pd.testing.assert_frame_equal(frame, again)


def test_text_columns_are_not_factors_but_a_bad_cell_in_a_factor_is_an_error(tmp_path):
    df = small_frame().assign(sector=["tech", "energy", "retail"] * 4)
    path = tmp_path / "p.csv"
    df.to_csv(path, index=False)
    assert load_panel(path).factor_names == ("value",)
    df["value"] = df["value"].astype(object).where(df.index != 4, "n/a?")
    df.to_csv(path, index=False)
    with pytest.raises(ValueError, match=r"column 'value', row 5: expected a number"):
        load_panel(path)
    with pytest.raises(ValueError, match=r"column 'sector', row 1: expected a number"):
        load_panel(path, factors=["sector"])


def _delisting_frame() -> pd.DataFrame:
    """Five stocks over four months; D leaves the file after month 1 (its last return), G's
    month-2 return is missing but it stays listed (a gap, not a delisting)."""
    dates = pd.date_range("2001-01-31", periods=4, freq="ME")
    rows = []
    ret = {"A": [0.01, 0.02, 0.03, 0.04], "B": [0.0, -0.01, 0.02, 0.01],
           "C": [0.02, 0.0, -0.02, 0.03], "D": [-0.05, -0.30, None, None],
           "G": [0.01, 0.01, None, 0.02]}
    score = {"A": [1, 2, 3, 3], "B": [2, 1, 1, 1], "C": [3, 0, 2, 2], "D": [4, 9, None, None],
             "G": [0, 8, 0, 0]}
    for a in ret:
        for t, d in enumerate(dates):
            if ret[a][t] is None and score[a][t] is None:
                continue  # no row at all: the stock is not in the file that month
            rows.append({"date": d, "asset": a, "return": ret[a][t], "value": score[a][t]})
    return pd.DataFrame(rows)


def test_a_delisted_stock_is_held_to_its_last_return_and_a_gap_is_not(tmp_path):
    from ipsw9.equity.backtest import index_returns
    from ipsw9.equity.panel import delisting_months

    p = panel_from_frame(_delisting_frame())
    names = list(p.assets)
    D, G = names.index("D"), names.index("G")
    gone = delisting_months(p.returns, p.factors)
    assert gone.sum() == 1 and gone[2, D]           # the month after D's last return only
    d = design(p, winsor=None)
    # formed at the end of month 1, D (listed then, the best score) is holdable for month 2
    # and earns 0 (held at its last price); G's missing month-2 return drops it that month
    assert d.valid[1, D] and d.R[1, D] == 0.0
    assert not d.valid[1, G]
    assert not d.valid[2, D]                         # afterwards D is gone
    res = run_backtest(d.X[..., 0], d.R, d.valid, quantile=0.2, cost_bps=0.0)
    # top fifth of 4 holdable stocks in month 2 = the single best, D: the portfolio earns 0
    assert res.portfolio[1] == 0.0
    assert res.index[1] == pytest.approx((0.03 + 0.02 - 0.02 + 0.0) / 4)
    np.testing.assert_allclose(res.index, index_returns(d.R, d.valid))
    # a look-ahead rule (holdable only if the return is later observed) would have bought A
    looked = run_backtest(d.X[..., 0], d.R, d.valid & ~gone[1:], quantile=0.2, cost_bps=0.0)
    assert looked.portfolio[1] == pytest.approx(0.03)


def test_survivor_panels_have_no_delistings(synthetic):
    from ipsw9.equity.panel import delisting_months

    panel = synthetic[3]
    assert not delisting_months(panel.returns, panel.factors).any()
