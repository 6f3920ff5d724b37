"""Per-well logs page: the data it embeds (time-ordered samples of each well, method and
protocol) and, in Chromium, the selectors drawing the chosen well with its correlation."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ipsw9.interactive import embedded_data, pack_page, unpack_page
from ipsw9.reservoir.interactive import logs_page


def _tables(seed: int = 0):
    rng = np.random.default_rng(seed)
    rows, scores = [], []
    for method in ("mlr", "grnn"):
        for protocol in ("nested", "chapter"):
            for w, n in (("W01", 30), ("W02", 45), ("W03", 25)):
                t = rng.permutation(1000.0 + 2 * np.arange(n))  # stored out of time order
                true = 3000 + 200 * np.sin(t / 15) + rng.normal(0, 50, n)
                pred = true + rng.normal(0, 120 if method == "mlr" else 60, n)
                rows.append(pd.DataFrame({"method": method, "protocol": protocol, "well": w,
                                          "time_ms": t, "true": true, "predicted": pred}))
                scores.append({"method": method, "protocol": protocol, "well": w, "n": n,
                               "correlation": np.corrcoef(true, pred)[0, 1],
                               "l2_error_sigma": 0.5, "l1_error_sigma": 0.4})
    return pd.concat(rows, ignore_index=True), pd.DataFrame(scores)


def test_page_embeds_each_wells_samples_in_time_order():
    pred, scores = _tables()
    d = embedded_data(logs_page(pred, scores))
    assert d["wells"] == ["W01", "W02", "W03"] and d["protocols"] == ["nested", "chapter"]
    for key, s in d["series"].items():
        m, p, w = key.split("|")
        g = pred[(pred.method == m) & (pred.protocol == p) & (pred.well == w)]
        g = g.sort_values("time_ms")
        np.testing.assert_array_equal(s["t"], g["time_ms"])
        np.testing.assert_array_equal(s["true"], g["true"])
        np.testing.assert_array_equal(s["pred"], g["predicted"])
    assert len(d["series"]) == 12 and d["target_label"] == "velocity (m/s)"


def test_logs_page_in_chromium_selectors_draw_the_chosen_well(open_page, tmp_path):
    from selenium.webdriver.support.ui import Select

    pred, scores = _tables(1)
    path = tmp_path / "logs.html"
    path.write_text(pack_page(logs_page(pred, scores, synthetic=True)))  # as the script does
    browser = open_page(path.as_uri())
    state = "return [ipsw9.reservoir.current, ipsw9.model('log-source').data];"
    first, _ = browser.execute_script(state)
    assert first["key"] == "grnn|nested|W01"
    Select(browser.find_element("id", "well")).select_by_value("W02")
    Select(browser.find_element("id", "method")).select_by_value("mlr")
    Select(browser.find_element("id", "protocol")).select_by_value("chapter")
    cur, data = browser.execute_script(state)
    assert cur["key"] == "mlr|chapter|W02"
    g = pred[(pred.method == "mlr") & (pred.protocol == "chapter") & (pred.well == "W02")]
    g = g.sort_values("time_ms")
    np.testing.assert_array_equal(data["t"], g["time_ms"])
    np.testing.assert_array_equal(data["pred"], g["predicted"])
    r = np.corrcoef(g["true"], g["predicted"])[0, 1]
    assert cur["n"] == len(g) and abs(cur["r"] - r) < 1e-12
    summary = browser.find_element("id", "log-summary").text
    assert summary.startswith(f"{len(g)} samples; correlation r = {r:.3f}")
    assert f"scores.parquet: {r:.3f}" in summary
    browser.save_screenshot(str(tmp_path / "logs.png"))
    assert [e for e in browser.get_log("browser") if e["level"] == "SEVERE"] == []


def test_logs_page_script(tmp_path):
    import importlib.util
    import json
    from pathlib import Path

    from ipsw9.io import write_table
    from ipsw9.reservoir.tables import PREDICTIONS_SCHEMA, SCORES_SCHEMA

    pred, scores = _tables(2)
    write_table(pred, tmp_path / "p.parquet", PREDICTIONS_SCHEMA)
    write_table(scores, tmp_path / "s.parquet", SCORES_SCHEMA)
    (tmp_path / "dataset.json").write_text(json.dumps({"target": "porosity", "synthetic": False}))
    path = Path(__file__).resolve().parents[2] / "scripts" / "reservoir" / "interactive.py"
    spec = importlib.util.spec_from_file_location("reservoir_interactive", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "logs.html"
    assert mod.main(["--predictions", str(tmp_path / "p.parquet"), "--scores",
                     str(tmp_path / "s.parquet"), "--meta", str(tmp_path / "dataset.json"),
                     "--html", str(out)]) == 0
    page = unpack_page(out.read_text())
    assert embedded_data(page)["target_label"].startswith("porosity")
    assert "on the input wells" in page and str(tmp_path) not in page
