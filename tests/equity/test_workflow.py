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
    """Every file the figure and claims steps read or write reaches the script under its rule
    key's flag (the scripts' flags equal the keys), and no fit refits in the figure step."""
    proc = smk(tmp_path, "--configfile", str(TEST_CONFIG), "-n", "-p", "--cores", "1",
               "--", "equity")
    out = proc.stdout
    fig = next(line for line in out.splitlines() if "scripts/equity/figures.py" in line)
    for key in ("weights", "returns", "metrics", "slices", "fit-info", "monitor",
                "monitor-info", "walk-forward", "pbo", "overfit-info", "panel-info", "truth",
                *(f"fig-4-{i}" for i in range(1, 9))):
        assert re.search(rf"--{key} \S+", fig), key
    claims = next(line for line in out.splitlines() if "scripts/equity/claims.py" in line)
    assert "--calibration " in claims and "--panel-info " in claims
    fit = next(line for line in out.splitlines() if "scripts/equity/fit.py" in line)
    assert "--timing results/equity/timing/fit_equity.json" in fit
    for rule in re.findall(r"rule (\w+):", out):
        assert rule.endswith("_equity") or rule == "equity", rule


@pytest.mark.slow
def test_chapter_on_test_config(test_run):
    # The session's run of config/test.yaml (tests/conftest.py).
    res = test_run / "results" / "equity"
    for i in range(1, 9):
        assert (res / "figures" / f"fig_4_{i}.png").stat().st_size > 1000
    fit_info = (res / "fit_info.json").read_text()
    assert "_seconds" not in fit_info
    timing = json.loads((res / "timing" / "fit_equity.json").read_text())["fit_seconds"]
    assert set(timing) == {"ga", "nn", "nnls", "nnls_rank", "equal_weight"}
    claims = pd.read_parquet(res / "claims.parquet").set_index("claim_id")
    assert claims.loc["4.5-alternative-objectives", "verdict"] == "not_testable"
    assert claims.loc["4.3-universe", "value"] == 0
    assert json.loads((res / "panel_info.json").read_text())["n_delisted"] == 0
    summary = json.loads((res / "summary.json").read_text())
    assert "nnls_rank" in summary["headline"]["test_metrics"]
