"""The chapter's Snakemake rules: commands built from the rules' keys (fast dry run) and the
whole chapter on config/test.yaml (slow)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
TEST_CONFIG = ROOT / "config" / "test.yaml"


def test_dry_run_commands_pass_one_flag_per_rule_key(smk, tmp_path):
    """The figure step gets the upstream stepwise curves and local plane (it refits nothing);
    every rule of the chapter is named <step>_reservoir."""
    out = smk(tmp_path, "--configfile", str(TEST_CONFIG), "-n", "-p", "--cores", "1",
              "--", "reservoir").stdout
    fig = next(line for line in out.splitlines() if "scripts/reservoir/figures.py" in line)
    for key in ("dataset", "meta", "predictions", "scores", "stepwise-chosen", "plane-wells",
                "plane-grid", "plane-layer-values", "plane-info", "scatter", "logs",
                "correlation", "curve", "plane", "local-log"):
        assert re.search(rf"--{key} \S+", fig), key
    assert "--params" not in fig  # no tuning reaches the figure step: nothing to refit
    collect = next(line for line in out.splitlines() if "scripts/reservoir/collect.py" in line)
    assert "--method-predictions " in collect and "--predictions results/" in collect
    for rule in re.findall(r"rule (\w+):", out):
        assert rule.endswith("_reservoir") or rule == "reservoir", rule


@pytest.mark.slow
def test_chapter_on_test_config(test_run):
    # The session's run of config/test.yaml (tests/conftest.py).
    res = test_run / "results" / "reservoir"
    for png in ("fig_5_9_attribute_scatter", "fig_5_5_best_worst_logs", "fig_correlation_by_well",
                "fig_validation_curve", "fig_5_14_local_layer_plane", "fig_5_16_local_layer_log"):
        assert (res / "figures" / f"{png}.png").stat().st_size > 10_000
    info = json.loads((res / "local_plane" / "info.json").read_text())
    scores = pd.read_parquet(res / "scores.parquet")
    nested = scores[(scores["method"] == "local_layer") & (scores["protocol"] == "nested")]
    assert info["correlation"] == float(
        nested.loc[nested["well"] == info["held_out"], "correlation"].iloc[0])
    summary = json.loads((res / "summary.json").read_text())
    assert summary["chapter"] == "reservoir" and summary["data"] == "synthetic"
    assert (res / "claims.parquet").exists() and (res / "logs.html").exists()
