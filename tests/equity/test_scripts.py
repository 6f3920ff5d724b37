"""The thin CLI steps: outputs validated, bad inputs stop with a clear error and leave nothing."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pandas as pd
import pytest

from ipsw9.equity.tables import FACTOR_MONITOR, TRUTH
from ipsw9.io import read_table

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts" / "equity"


def script(name: str):
    spec = importlib.util.spec_from_file_location(f"equity_{name}", SCRIPTS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_simulate_prepare_monitor_chain(tmp_path):
    sim = {"n_assets": 30, "n_factors": 8, "n_months": 60, "switch_on": 30, "switch_off": 20}
    out = tmp_path / "sim"
    assert script("simulate").main(["--params", json.dumps(sim), "--panel", str(out / "p.parquet"),
                                    "--truth", str(out / "t.parquet"),
                                    "--meta", str(out / "m.json")]) == 0
    truth = read_table(out / "t.parquet", TRUTH)
    assert len(truth) == 60 * 8
    assert script("prepare").main(["--source", "panel", "--input", str(out / "p.parquet"),
                                   "--synthetic", "--out", str(tmp_path / "panel.parquet"),
                                   "--info", str(tmp_path / "info.json")]) == 0
    info = json.loads((tmp_path / "info.json").read_text())
    assert (info["n_months"], info["n_assets"], info["n_factors"]) == (61, 30, 8)
    params = {"winsor": 3.0, "monitor": {"detector": "cusum", "shift": 0.1, "threshold": 8.0,
                                         "window": 12, "t_crit": 2.0, "oos_delay": 24}}
    assert script("monitor").main(["--params", json.dumps(params), "--panel",
                                   str(tmp_path / "panel.parquet"), "--truth-meta",
                                   str(out / "m.json"), "--out", str(tmp_path / "fm.parquet"),
                                   "--info", str(tmp_path / "mi.json")]) == 0
    fm = read_table(tmp_path / "fm.parquet", FACTOR_MONITOR)
    assert len(fm) == 60 * 8
    planted = json.loads((tmp_path / "mi.json").read_text())["planted"]["cusum"]
    assert planted["out_of_sample_delay_months"] == 24


def test_bad_input_names_the_cell_and_writes_nothing(tmp_path):
    bad = tmp_path / "bad.csv"
    pd.DataFrame({"date": ["2000-01-31", "2000-02-29"], "asset": ["A", "A"],
                  "return": [0.01, "oops"], "f1": [1.0, 2.0]}).to_csv(bad, index=False)
    out = tmp_path / "results" / "panel.parquet"
    with pytest.raises(ValueError, match=r"bad.csv: column 'return', row 2"):
        script("prepare").main(["--source", "panel", "--input", str(bad), "--out", str(out),
                                "--info", str(tmp_path / "results" / "info.json")])
    assert not out.exists() and not (tmp_path / "results" / "info.json").exists()


def test_overfit_candidates_exclude_models_fitted_on_the_training_months(tmp_path):
    """CSCV/DSR need candidates whose returns do not depend on the data being split: a model
    fitted on all training months would be "out of sample" on none of the CSCV halves."""
    import numpy as np

    from ipsw9.equity.models import MODELS, NNLSRanker
    from ipsw9.equity.panel import design, load_panel
    from ipsw9.equity.tables import WEIGHTS, split_rows
    from ipsw9.io import write_table

    sim = {"n_assets": 30, "n_factors": 8, "n_months": 60, "switch_on": 30, "switch_off": 20}
    out = tmp_path / "sim"
    script("simulate").main(["--params", json.dumps(sim), "--panel", str(out / "p.parquet"),
                             "--truth", str(out / "t.parquet"), "--meta", str(out / "m.json")])
    d = design(load_panel(out / "p.parquet"))
    tr, _ = split_rows(d.n_months, 40, 12)
    w_fit = NNLSRanker().fit(d.X[tr], d.R[tr], d.valid[tr]).weights_ * 1e3  # in-sample optimum
    write_table(pd.DataFrame([{"model": m, "factor": f, "weight": float(w)}
                              for m in MODELS for f, w in zip(d.factor_names, w_fit)]),
                tmp_path / "w.parquet", WEIGHTS)
    params = {"winsor": 3.0, "split": {"train_months": 40, "test_months": 12},
              "strategy": {"quantile": 0.2},
              "overfit": {"seed": 3, "n_candidates": 30, "pbo_blocks": 4, "spa_reps": 50,
                          "block_size": 3}}
    assert script("overfit").main(["--params", json.dumps(params), "--panel",
                                   str(out / "p.parquet"), "--weights", str(tmp_path / "w.parquet"),
                                   "--pbo", str(tmp_path / "pbo.parquet"),
                                   "--info", str(tmp_path / "oi.json")]) == 0
    info = json.loads((tmp_path / "oi.json").read_text())
    assert info["n_candidates"] == 30 and info["best_candidate"].startswith("grid_")
    # the network enters the overfit table as its linearised weights, named so
    assert sorted(info["fitted_models_information_ratio"]) == sorted(
        "nn_linearised" if m == "nn" else m for m in MODELS)
    assert np.isfinite(info["fitted_models_information_ratio"]["nnls"]["train"])
