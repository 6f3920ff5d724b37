"""Rolling-selection page: the candidates' trailing measures it shows (against a pandas rolling
mean and against the selection's own choice), its embedded data, and the page in Chromium."""

from __future__ import annotations

import time

import numpy as np
import pandas as pd

from ipsw9.equity.adaptive import rolling_selection
from ipsw9.equity.interactive import candidate_measures, selection_page
from ipsw9.interactive import embedded_data, pack_page

LOOKBACK = 6


def _tables(measure: str, seed: int = 0):
    """Walk-forward and rolling-selection tables of three candidates made the way
    scripts/equity/adaptive.py makes them (one candidate starts late)."""
    rng = np.random.default_rng(seed)
    m = 40
    dates = pd.date_range("2001-01-31", periods=m, freq="ME")
    index = rng.normal(0.005, 0.04, m)
    drift = np.array([[0.004], [0.0], [0.006]]) * np.sin(np.arange(m) / 5 + np.arange(3)[:, None])
    cand = index + drift + rng.normal(0, 0.02, (3, m))
    cand[2, :9] = np.nan
    names = ["alpha", "beta", "gamma"]
    choice, sel, tm = rolling_selection(cand, index, lookback=LOOKBACK, measure=measure)
    ok = choice >= 0
    streams = {**dict(zip(names, cand)), "rolling_selection": sel}
    wf = pd.concat([pd.DataFrame({"strategy": n, "date": dates[np.isfinite(r)],
                                  "portfolio": r[np.isfinite(r)], "index": index[np.isfinite(r)],
                                  "excess": (r - index)[np.isfinite(r)]})
                    for n, r in streams.items()], ignore_index=True)
    selection = pd.DataFrame({
        "date": dates[ok], "chosen": np.array(names, dtype=object)[choice[ok]],
        "portfolio": sel[ok], "index": index[ok], "excess": sel[ok] - index[ok],
        "trailing_measure": tm[choice[ok], np.flatnonzero(ok)],
        "period": np.where(np.arange(m)[ok] >= 30, "test", "train")})
    return wf, selection


def test_candidate_measures_equal_a_trailing_rolling_mean_and_pick_the_chosen_model():
    wf, selection = _tables("mean_excess")
    months, names, tm = candidate_measures(wf, LOOKBACK, "mean_excess")
    assert names == ["alpha", "beta", "gamma"]
    ex = wf.pivot(index="date", columns="strategy", values="excess")[names]
    # entry m uses months [m - L, m): pandas' rolling mean shifted by one month
    ref = ex.rolling(LOOKBACK, min_periods=LOOKBACK).mean().shift(1).to_numpy().T
    np.testing.assert_allclose(tm, ref, rtol=1e-12, atol=1e-15, equal_nan=True)
    pos = months.get_indexer(pd.DatetimeIndex(selection["date"]))
    col = [names.index(c) for c in selection["chosen"]]
    np.testing.assert_allclose(tm[col, pos], selection["trailing_measure"], rtol=1e-12)
    best = np.argmax(np.where(np.isfinite(tm[:, pos]), tm[:, pos], -np.inf), axis=0)
    assert list(best) == col


def test_page_embeds_the_selection_table():
    wf, selection = _tables("information_ratio")
    d = embedded_data(selection_page(selection, wf, LOOKBACK, "information_ratio"))
    assert d["selection"]["chosen"] == selection["chosen"].tolist()
    np.testing.assert_allclose(d["selection"]["trailing"], selection["trailing_measure"])
    assert d["selection"]["dates"] == [t.strftime("%Y-%m-%d") for t in selection["date"]]
    assert pd.to_datetime(d["months"][0], unit="ms") == wf["date"].min()
    cum = np.array(d["cumulative_excess"]["beta"], dtype=float)
    beta = wf[wf.strategy == "beta"].sort_values("date")["excess"].cumsum().to_numpy()
    np.testing.assert_allclose(cum, beta)


def test_selection_page_in_chromium_model_choice_and_month_click(open_page, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.support.ui import Select

    wf, selection = _tables("information_ratio", seed=4)
    path = tmp_path / "selection.html"
    # packed, as scripts/equity/interactive.py writes it
    path.write_text(pack_page(selection_page(selection, wf, LOOKBACK, "information_ratio")))
    browser = open_page(path.as_uri())
    counts = selection["chosen"].value_counts()
    name = counts.index[0]
    Select(browser.find_element("id", "model")).select_by_value(name)
    summary = browser.find_element("id", "model-summary").text
    assert f"{name}: chosen in {counts[name]} of {len(selection)} months" in summary
    assert browser.execute_script("return ipsw9.model('line-' + arguments[0]).glyph.line_width",
                                  name) == {"value": 3.5}
    before = browser.find_element("id", "selected-month").text
    plot = browser.find_element("id", "selection")
    ActionChains(browser).move_to_element_with_offset(plot, -200, -plot.size["height"] // 2 + 150
                                                      ).click().perform()
    deadline = time.time() + 10
    while time.time() < deadline and browser.find_element("id", "selected-month").text == before:
        time.sleep(0.05)
    text = browser.find_element("id", "selected-month").text
    assert text != before
    date, chosen = text.split(": ")[0], text.split(": ")[1].split(" (")[0]
    row = selection[selection["date"] == pd.Timestamp(date)]
    assert len(row) == 1 and row["chosen"].iloc[0] == chosen
    browser.save_screenshot(str(tmp_path / "selection.png"))
    assert [e for e in browser.get_log("browser") if e["level"] == "SEVERE"] == []


def test_selection_page_script(tmp_path):
    import importlib.util
    import json
    from pathlib import Path

    from ipsw9.equity.tables import ROLLING_SELECTION, WALK_FORWARD
    from ipsw9.io import write_table

    wf, selection = _tables("mean_excess")
    write_table(wf, tmp_path / "wf.parquet", WALK_FORWARD)
    write_table(selection, tmp_path / "sel.parquet", ROLLING_SELECTION)
    (tmp_path / "info.json").write_text(json.dumps({"selection_lookback": LOOKBACK,
                                                    "selection_measure": "mean_excess"}))
    path = Path(__file__).resolve().parents[2] / "scripts" / "equity" / "interactive.py"
    spec = importlib.util.spec_from_file_location("equity_interactive", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "selection.html"
    assert mod.main(["--selection", str(tmp_path / "sel.parquet"), "--walk-forward",
                     str(tmp_path / "wf.parquet"), "--info", str(tmp_path / "info.json"),
                     "--html", str(out)]) == 0
    d = embedded_data(out.read_text())
    assert d["measure"] == "mean_excess" and d["lookback"] == LOOKBACK
    assert str(tmp_path) not in out.read_text()
