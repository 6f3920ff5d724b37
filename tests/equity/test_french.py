"""Kenneth French and S&P 500 loaders on the original files (fetched via data/sources.yaml)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ipsw9.equity.adaptive import factor_monitor
from ipsw9.equity.backtest import run_backtest
from ipsw9.equity.french import (
    industry_panel,
    read_french_tables,
    return_characteristics,
    sp500_panel,
)
from ipsw9.equity.metrics import performance
from ipsw9.equity.models import NNLSRanker
from ipsw9.equity.panel import design

ROOT = Path(__file__).resolve().parents[2]


def test_tables_units_and_missing_codes(data_dir):
    t = read_french_tables(data_dir / "49_Industry_Portfolios.CSV")
    assert len(t) == 8
    vw = t["Average Value Weighted Returns -- Monthly"]
    assert vw.shape == (1182, 49) and "Food" in vw.columns      # names stripped
    assert vw.index[0] == pd.Timestamp("1926-07-31")
    assert vw.loc["1926-07-31", "Agric"] == pytest.approx(2.37)  # percent, as in the file
    assert np.isnan(vw.loc["1926-07-31", "Soda"])                 # -99.99 -> missing
    assert (vw.loc["1969-07-31":].notna().all()).all()            # all 49 present from 196907
    assert vw.loc["1932-08-31", "Paper"] == pytest.approx(300.0)
    ff = read_french_tables(data_dir / "F-F_Research_Data_Factors.CSV")
    assert list(ff["Monthly"].columns) == ["Mkt-RF", "SMB", "HML", "RF"]
    assert ff["Monthly"].shape == (1159, 4)


def test_malformed_table_row_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.CSV"
    bad.write_text("title\n\n  Average Value Weighted Returns -- Monthly\n,A,B\n"
                   "200001, 1.0, 2.0\n200002, 1.0, x\n")
    with pytest.raises(ValueError, match=r"bad.CSV: line 6, column 'B': not a number"):
        read_french_tables(bad)


def test_characteristics_are_point_in_time():
    rng = np.random.default_rng(0)
    r = rng.normal(0.01, 0.05, (60, 5))
    full = return_characteristics(r)
    cut = return_characteristics(r[:40])
    for k in full:
        np.testing.assert_array_equal(full[k][:40], cut[k])       # the future never matters
    t = 45
    np.testing.assert_allclose(full["mom_12_1"][t], np.prod(1 + r[t - 11:t], 0) - 1)
    np.testing.assert_allclose(full["low_vol_12"][t], -r[t - 11:t + 1].std(0, ddof=1))
    mkt = r.mean(1)
    x, y = mkt[t - 35:t + 1], r[t - 35:t + 1, 2]
    assert -full["low_beta_36"][t, 2] == pytest.approx(np.polyfit(x, y, 1)[0])


def test_industry_panel_lags_book_to_market_to_july(data_dir):
    path = data_dir / "30_Industry_Portfolios.CSV"
    p = industry_panel(path, weighting="value", start="2000-01", end="2001-12")
    t = read_french_tables(path)
    bm = t["Sum of BE / Sum of ME"]
    k = p.factor_names.index("value_bm")
    d = pd.DatetimeIndex(p.dates)
    june, july = d.get_loc(pd.Timestamp("2001-06-30")), d.get_loc(pd.Timestamp("2001-07-31"))
    np.testing.assert_allclose(p.factors[june, :, k], np.log(bm.loc[2000].to_numpy()))
    np.testing.assert_allclose(p.factors[july, :, k], np.log(bm.loc[2001].to_numpy()))
    s = p.factor_names.index("small_size")
    size = t["Average Firm Size"]
    np.testing.assert_allclose(p.factors[july, :, s], -np.log(size.loc["2001-07-31"].to_numpy()))
    assert p.returns[july, 0] == pytest.approx(
        t["Average Value Weighted Returns -- Monthly"].loc["2001-07-31"].iloc[0] / 100)


def test_real_industry_panel_end_to_end(data_dir, ranker):
    p = industry_panel(data_dir / "49_Industry_Portfolios.CSV", weighting="value",
                       start="1990-01", end="2004-12")
    assert p.shape == (180, 49, 6)
    d = design(p, winsor=3.0)
    tr, te = d.slice(slice(0, 143)), d.slice(slice(143, None))
    for model in (NNLSRanker(), ranker("ga", generations=50), ranker("nn", iterations=200)):
        model.fit(tr.X, tr.R, tr.valid)
        res = run_backtest(model.predict(te.X), te.R, te.valid, quantile=0.2, cost_bps=10)
        perf = performance(res.portfolio, res.index, spread=res.spread, ic=res.ic,
                           turnover=res.turnover)
        assert all(np.isfinite(v) for v in perf.values())
        assert 0 <= perf["hit_ratio"] <= 1 and abs(perf["annual_return"]) < 1
    mon = factor_monitor(d.X, d.R, d.valid, detector="cusum", shift=0.1, threshold=8.0,
                         window=24)
    assert mon.ic.shape == (179, 6) and np.isfinite(mon.ic[40:]).all()


def test_sp500_panel(data_dir):
    p = sp500_panel(data_dir / "sp500_rets.rda")  # the original R data file
    assert p.shape == (383, 200, 4)
    assert np.isfinite(p.returns).all() and np.nanmax(p.returns) == pytest.approx(2.45, abs=0.01)
    assert np.isnan(p.factors[:11, :, 0]).all() and np.isfinite(p.factors[12:, :, 0]).all()


@pytest.mark.slow
def test_chapter_pipeline_on_the_real_industry_file(data_dir, tmp_path):
    cfg = tmp_path / "real.yaml"
    cfg.write_text(json.dumps({"equity": {
        "french_industries": str((data_dir / "49_Industry_Portfolios.CSV").resolve()),
        "start": "1995-01", "end": "2004-12",
        "models": {"ga": {"generations": 50}, "nn": {"iterations": 200}},
        "slice_points": 11,
        "adaptive": {"window": 48, "ga_generations": 5, "nn_iterations": 20,
                     "refit_every": 3},
        "overfit": {"n_candidates": 100, "pbo_blocks": 8, "spa_reps": 100}}}))
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory",
         str(tmp_path), "--configfile", str(ROOT / "config" / "test.yaml"), str(cfg),
         "--cores", "2", "results/equity/summary.json"],  # figures: the README's real run
        capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads((tmp_path / "results" / "equity" / "summary.json").read_text())
    assert summary["data"] == "real"
    assert summary["headline"]["panel"]["n_assets"] == 49
    assert "planted" not in summary["headline"]
