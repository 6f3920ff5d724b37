"""The chapter's command-line steps end to end (synthetic and the real Poseidon wells)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ipsw9.config import _validate, load_schema
from ipsw9.io import read_table
from ipsw9.reservoir.tables import PREDICTIONS_SCHEMA, SCORES_SCHEMA

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts" / "reservoir"


RES: dict = {}
_validate(RES, load_schema(SCRIPTS.parents[1] / "workflow" / "schemas" / "reservoir.schema.yaml"),
          "reservoir")  # the schema's defaults
PREP = {k: RES[k] for k in ("input_format", "target", "well_column", "time_column", "features",
                            "coordinates", "min_samples_per_well", "drop_bad_rows", "poseidon")}
_SMALL = {"mlr": {"prewhitening": [0.0, 0.01]}, "grnn": {"sigma": [1.0], "factors": [2.0]},
          "spline": {"alpha": [1.0]}, "stepwise": {"operator_length": 3},
          "gam": {"lam": [10.0, 1000.0], "n_splines": 8},
          "rbfn": {"sigma": [1.0], "ridge": [1.0]},
          "local_layer": {"alpha": [1.0]}}
TUNING = {m: {**RES["tuning"][m], **_SMALL.get(m, {})} for m in RES["tuning"]}


def _run_chain(run_script, tmp, raw, prep, methods, synthetic, truth_table=None):
    meta, dataset = tmp / "dataset.json", tmp / "dataset.parquet"
    argv = ["--params", json.dumps(prep), "--table", str(raw), "--dataset", str(dataset),
            "--meta", str(meta)]
    assert run_script("reservoir/prepare.py", *argv + (["--synthetic"] if synthetic else [])) == 0
    for m in methods:
        assert run_script("reservoir/evaluate.py", *[
            "--params", json.dumps({"tuning": TUNING[m], "criterion": "correlation"}),
            "--method", m, "--dataset", str(dataset), "--meta", str(meta),
            "--predictions", str(tmp / f"{m}_p.parquet"), "--scores", str(tmp / f"{m}_s.parquet"),
            "--chosen", str(tmp / f"{m}_c.json")]) == 0
    assert run_script("reservoir/collect.py", *[
        "--method-predictions", *[str(tmp / f"{m}_p.parquet") for m in methods],
        "--method-scores", *[str(tmp / f"{m}_s.parquet") for m in methods],
        "--predictions", str(tmp / "predictions.parquet"),
        "--scores", str(tmp / "scores.parquet")]) == 0
    figs = ["--scatter", str(tmp / "a.png"), "--logs", str(tmp / "b.png"),
            "--correlation", str(tmp / "c.png")]
    if "stepwise" in methods:
        figs += ["--stepwise-chosen", str(tmp / "stepwise_c.json"), "--curve", str(tmp / "d.png")]
    if "local_layer" in methods:
        plane = {k: tmp / f"plane_{k}.{'json' if k == 'info' else 'parquet'}"
                 for k in ("wells", "grid", "layer_values", "info")}
        assert run_script("reservoir/local_plane.py", *[
            "--params", json.dumps({"tuning": TUNING["local_layer"]}), "--dataset",
            str(dataset), "--meta", str(meta), "--scores", str(tmp / "local_layer_s.parquet"),
            "--chosen", str(tmp / "local_layer_c.json"),
            *[a for k, v in plane.items() for a in (f"--{k.replace('_', '-')}", str(v))]]) == 0
        figs += [*[a for k, v in plane.items() for a in (f"--plane-{k.replace('_', '-')}",
                                                          str(v))],
                 "--plane", str(tmp / "e.png"), "--local-log", str(tmp / "f.png")]
    assert run_script("reservoir/figures.py", *[
        "--dataset", str(dataset),
        "--meta", str(meta), "--predictions", str(tmp / "predictions.parquet"),
        "--scores", str(tmp / "scores.parquet"), *figs]) == 0
    extra = ["--truth-table", str(truth_table)] if truth_table else []
    assert run_script("reservoir/summary.py", *[
        "--params", json.dumps(prep), "--scores", str(tmp / "scores.parquet"),
        "--meta", str(meta), "--dataset", str(dataset),
        "--chosen", *[str(tmp / f"{m}_c.json") for m in methods], *extra,
        "--data", str(raw), "--summary", str(tmp / "summary.json")]) == 0
    return json.loads((tmp / "summary.json").read_text())


def test_synthetic_chain(tmp_path, run_script):
    sim = {**RES["simulate"], "n_wells": 4, "n_samples": 140, "seed": 5}
    assert run_script("reservoir/simulate.py", *["--params", json.dumps(sim), "--table",
                                str(tmp_path / "raw.parquet"),
                                "--truth-table", str(tmp_path / "truth.parquet"),
                                "--truth", str(tmp_path / "truth.json")]) == 0
    methods = ["mlr", "local_layer", "stepwise"]
    summary = _run_chain(run_script, tmp_path, tmp_path / "raw.parquet", PREP, methods, True,
                         tmp_path / "truth.parquet")
    assert summary["data"] == "synthetic"
    assert set(summary["headline"]["methods"]) == set(methods)
    assert 0 < summary["headline"]["truth"]["resolution_ceiling_mean_correlation"] < 1
    preds = read_table(tmp_path / "predictions.parquet", PREDICTIONS_SCHEMA)
    assert len(preds) == 140 * len(methods) * 2
    assert np.isfinite(preds["predicted"]).all()
    for f in "abcdef":
        assert (tmp_path / f"{f}.png").stat().st_size > 10_000
    # the figure step refits nothing: its curves and plane are the upstream outputs
    chosen = json.loads((tmp_path / "stepwise_c.json").read_text())["chapter"]
    assert set(chosen["curves"]) == {"operator length 3", "operator length 1"}
    assert chosen["curves"]["operator length 3"]["order"] == chosen["order"]
    info = json.loads((tmp_path / "plane_info.json").read_text())
    nested = json.loads((tmp_path / "local_layer_c.json").read_text())["nested"]
    assert info["alpha"] == nested[info["held_out"]]["alpha"]
    assert len(read_table(tmp_path / "plane_grid.parquet")) == 80 * 80


def test_bad_input_fails_cleanly_and_leaves_nothing(tmp_path, simulate, run_script):
    raw = simulate(n_wells=4, n_samples=120)[0]
    raw.loc[3, "impedance"] = np.nan
    p = tmp_path / "in.csv"
    raw.to_csv(p, index=False)
    with pytest.raises(ValueError, match=r"in\.csv: column 'impedance', row 4"):
        run_script("reservoir/prepare.py", *["--params", json.dumps(PREP), "--table", str(p),
                            "--dataset", str(tmp_path / "out" / "dataset.parquet"),
                            "--meta", str(tmp_path / "out" / "dataset.json")])
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_poseidon_end_to_end(tmp_path, poseidon_path, run_script):
    prep = {**PREP, "input_format": "poseidon", "coordinates": None}
    methods = ["mlr", "grnn", "rbfn", "gam", "spline", "stepwise"]
    summary = _run_chain(run_script, tmp_path, poseidon_path, prep, methods, False)
    assert summary["data"] == "real"
    head = summary["headline"]
    assert head["data"]["n_wells"] == 6
    assert 1400 < head["data"]["n_samples"] < 1600  # 12,019 rows at 0.5 ms -> 4 ms
    scores = read_table(tmp_path / "scores.parquet", SCORES_SCHEMA)
    assert set(scores["well"]) == {"well_01", "well_11", "well_21", "well_25", "well_27",
                                   "well_33"}
    # The migration velocity alone correlates 0.65-0.84 per well (PROVENANCE.md); MLR on it and
    # the stacks must keep a clearly positive mean held-out correlation.
    assert head["methods"]["mlr"]["nested"]["correlation"]["mean"] > 0.4
    pd.testing.assert_index_equal(
        pd.Index(sorted(head["methods"])), pd.Index(sorted(methods)))
