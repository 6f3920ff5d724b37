"""The thin CLI steps: outputs validated, bad inputs stop with a clear error and leave nothing."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from ipsw9.equity.tables import FACTOR_MONITOR, TRUTH
from ipsw9.io import read_table

SIM = {"n_assets": 30, "n_factors": 8, "n_months": 60, "switch_on": 30, "switch_off": 20}


def simulated(tmp_path: Path, eq: dict, run_script) -> Path:
    """A small generator panel under ``tmp_path/sim`` (p.parquet, t.parquet, m.json)."""
    out = tmp_path / "sim"
    assert run_script("equity/simulate.py", *[
        "--params", json.dumps({**eq["simulate"], **SIM}), "--panel", str(out / "p.parquet"),
        "--truth", str(out / "t.parquet"), "--meta", str(out / "m.json")]) == 0
    return out


def prep_params(eq: dict) -> str:
    return json.dumps({k: eq[k] for k in ("factors", "french_weighting", "start", "end")})


def test_simulate_prepare_monitor_chain(tmp_path, eq, run_script):
    sim = {**eq["simulate"], **SIM}
    out = tmp_path / "sim"
    assert run_script("equity/simulate.py", *["--params", json.dumps(sim), "--panel", str(out / "p.parquet"),
                                    "--truth", str(out / "t.parquet"),
                                    "--meta", str(out / "m.json")]) == 0
    truth = read_table(out / "t.parquet", TRUTH)
    assert len(truth) == 60 * 8
    assert run_script("equity/prepare.py", *["--params", prep_params(eq), "--source", "panel",
                                   "--data", str(out / "p.parquet"),
                                   "--synthetic", "--panel", str(tmp_path / "panel.parquet"),
                                   "--info", str(tmp_path / "info.json")]) == 0
    info = json.loads((tmp_path / "info.json").read_text())
    assert (info["n_months"], info["n_assets"], info["n_factors"]) == (61, 30, 8)
    assert info["n_delisted"] == 0
    params = {"winsor": 3.0, "monitor": {**eq["monitor"], "window": 12}}
    assert run_script("equity/monitor.py", *["--params", json.dumps(params), "--panel",
                                   str(tmp_path / "panel.parquet"), "--truth",
                                   str(out / "m.json"), "--monitor", str(tmp_path / "fm.parquet"),
                                   "--info", str(tmp_path / "mi.json")]) == 0
    fm = read_table(tmp_path / "fm.parquet", FACTOR_MONITOR)
    assert len(fm) == 60 * 8
    planted = json.loads((tmp_path / "mi.json").read_text())["planted"]["cusum"]
    assert planted["out_of_sample_delay_months"] == 24


def test_bad_input_names_the_cell_and_writes_nothing(tmp_path, eq, run_script):
    bad = tmp_path / "bad.csv"
    pd.DataFrame({"date": ["2000-01-31", "2000-02-29"], "asset": ["A", "A"],
                  "return": [0.01, "oops"], "f1": [1.0, 2.0]}).to_csv(bad, index=False)
    out = tmp_path / "results" / "panel.parquet"
    with pytest.raises(ValueError, match=r"bad.csv: column 'return', row 2"):
        run_script("equity/prepare.py", *["--params", prep_params(eq), "--source", "panel", "--data",
                                str(bad), "--panel", str(out),
                                "--info", str(tmp_path / "results" / "info.json")])
    assert not out.exists() and not (tmp_path / "results" / "info.json").exists()


def test_overfit_candidates_exclude_models_fitted_on_the_training_months(tmp_path, eq, run_script):
    """CSCV/DSR need candidates whose returns do not depend on the data being split: a model
    fitted on all training months would be "out of sample" on none of the CSCV halves."""
    import numpy as np

    from ipsw9.equity.models import MODELS, NNLSRanker
    from ipsw9.equity.panel import design, load_panel
    from ipsw9.equity.tables import WEIGHTS, split_rows
    from ipsw9.io import write_table

    out = simulated(tmp_path, eq, run_script)
    d = design(load_panel(out / "p.parquet"), winsor=3.0)
    tr, _ = split_rows(d.n_months, 40, 12)
    w_fit = NNLSRanker().fit(d.X[tr], d.R[tr], d.valid[tr]).weights_ * 1e3  # in-sample optimum
    write_table(pd.DataFrame([{"model": m, "factor": f, "weight": float(w)}
                              for m in MODELS for f, w in zip(d.factor_names, w_fit)]),
                tmp_path / "w.parquet", WEIGHTS)
    params = {"winsor": 3.0, "split": {"train_months": 40, "test_months": 12},
              "strategy": eq["strategy"],
              "overfit": {"seed": 3, "n_candidates": 30, "pbo_blocks": 4, "spa_reps": 50,
                          "block_size": 3}}
    assert run_script("equity/overfit.py", *["--params", json.dumps(params), "--panel",
                                   str(out / "p.parquet"), "--weights", str(tmp_path / "w.parquet"),
                                   "--pbo", str(tmp_path / "pbo.parquet"),
                                   "--info", str(tmp_path / "oi.json")]) == 0
    info = json.loads((tmp_path / "oi.json").read_text())
    assert info["n_candidates"] == 30 and info["best_candidate"].startswith("grid_")
    # the network enters the overfit table as its linearised weights, named so
    assert sorted(info["fitted_models_information_ratio"]) == sorted(
        "nn_linearised" if m == "nn" else m for m in MODELS)
    assert np.isfinite(info["fitted_models_information_ratio"]["nnls"]["train"])


def _fit(eq: dict, panel: Path, out: Path, run_script) -> dict[str, Path]:
    paths = {k: out / f"{k}.{'json' if k in ('fit_info', 'timing') else 'parquet'}"
             for k in ("weights", "returns", "metrics", "band_metrics", "slices", "fit_info",
                       "timing")}
    params = {**{k: eq[k] for k in ("winsor", "strategy", "slice_points")},
              "split": {"train_months": 40, "test_months": 12},
              "models": {**eq["models"], "ga": {**eq["models"]["ga"], "generations": 15},
                         "nn": {**eq["models"]["nn"], "iterations": 40}}}
    argv = ["--params", json.dumps(params), "--panel", str(panel)]
    for k, v in paths.items():
        argv += [f"--{k.replace('_', '-')}", str(v)]
    assert run_script("equity/fit.py", *argv) == 0
    return paths


def test_fit_keeps_wall_clock_times_out_of_its_outputs(tmp_path, eq, run_script):
    """Issue 13 item 10: every fit output but the timing file is byte-identical run to run."""
    import re

    import numpy as np

    from ipsw9.equity.models import MODELS
    from ipsw9.equity.tables import SLICES, WEIGHTS

    out = simulated(tmp_path, eq, run_script)
    a = _fit(eq, out / "p.parquet", tmp_path / "a", run_script)
    b = _fit(eq, out / "p.parquet", tmp_path / "b", run_script)
    for k in a:
        if k != "timing":
            assert a[k].read_bytes() == b[k].read_bytes(), k
    timing = json.loads(a["timing"].read_text())["fit_seconds"]
    assert sorted(timing) == sorted(MODELS) and all(t >= 0 for t in timing.values())
    assert not re.search(r"_seconds|perf_counter", a["fit_info"].read_text())
    # the rank-based constrained least squares is fitted and backtested beside the others
    w = read_table(a["weights"], WEIGHTS)
    assert set(w["model"]) == set(MODELS) and (w.loc[w["model"] == "nnls_rank", "weight"] >= 0).all()
    # Figure 4.2's slices cross the GA optimum at its reported objective
    sl = read_table(a["slices"], SLICES)
    assert len(sl) == 8 * eq["slice_points"]
    lo, hi = eq["models"]["ga"]["bounds"]
    np.testing.assert_allclose(sorted(set(sl["weight"])), np.linspace(lo, hi, eq["slice_points"]))


def test_claims_script_rows_from_the_panel_description(tmp_path, eq, run_script):
    out = simulated(tmp_path, eq, run_script)
    run_script("equity/prepare.py", *["--params", prep_params(eq), "--source", "panel", "--data",
                            str(out / "p.parquet"), "--synthetic",
                            "--panel", str(tmp_path / "panel.parquet"),
                            "--info", str(tmp_path / "info.json")])
    f = _fit(eq, tmp_path / "panel.parquet", tmp_path / "fit", run_script)
    overfit = {"deflated_sharpe_ratio": 0.5, "pbo": 0.2, "train_spa": {"spa_pvalue": 0.1},
               "best_train_information_ratio": 1.0, "best_test_information_ratio": 0.1,
               "n_candidates": 10}
    (tmp_path / "o.json").write_text(json.dumps(overfit))
    (tmp_path / "m.json").write_text(json.dumps({"detector": "cusum"}))
    assert run_script("equity/claims.py", *[
        "--returns", str(f["returns"]), "--overfit", str(tmp_path / "o.json"),
        "--monitor", str(tmp_path / "m.json"), "--panel-info", str(tmp_path / "info.json"),
        "--data", "synthetic", "--source", "synthetic",
        "--claims", str(tmp_path / "claims.parquet")]) == 0
    led = read_table(tmp_path / "claims.parquet").set_index("claim_id")
    assert led.loc["4.3-universe", "value"] == 0
    assert led.loc["4.5-alternative-objectives", "verdict"] in ("not_testable", "open")
    assert led.loc["4.5-alternative-objectives", "n_trials"] == 12


def test_static_fit_summary_frame_matches_the_metrics_table(eq, synthetic):
    from ipsw9.equity.models import MODELS
    from ipsw9.equity.static import fit_static

    d = synthetic[4].slice(slice(0, 70))
    models = {**eq["models"], "ga": {**eq["models"]["ga"], "generations": 5},
              "nn": {**eq["models"]["nn"], "iterations": 20}}
    fit = fit_static(d, split={"train_months": 50, "test_months": 20}, strategy=eq["strategy"],
                     models=models, slice_points=5)
    s = fit.summary_frame()
    assert list(s.index) == list(MODELS)
    m = fit.metrics
    for model in MODELS:
        row = m[(m["model"] == model) & (m["period"] == "test") & (m["metric"] == "hit_ratio")]
        assert s.loc[model, "hit_ratio"] == row["value"].iloc[0]
        # hit ratio: share of the 20 test months the portfolio beat the index
        r = fit.returns[(fit.returns["model"] == model) & (fit.returns["period"] == "test")]
        assert s.loc[model, "hit_ratio"] == pytest.approx((r["excess"] > 0).mean())
