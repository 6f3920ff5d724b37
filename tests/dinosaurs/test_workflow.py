"""Chapter 1 through Snakemake: the chapter's target on a user's CSV (slow: runs Snakemake)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import yaml

from ipsw9.dinosaurs.data import simulate_measurements

SMALL_TAIL = {"n_blocks": 12, "convergence_blocks": [10, 80], "fe_elements": 40,
              "sim_blocks": 4, "n_strides": 2, "resonant_periods": 2}


@pytest.mark.slow
def test_snakemake_target_on_a_users_csv_with_bad_rows(tmp_path, smk):
    df, _ = simulate_measurements({"biped": 10, "quadruped": 10}, seed=3)
    df = df.drop(columns=["source"])
    df.loc[2, "group"] = "unknown"
    csv = tmp_path / "mine.csv"
    df.to_csv(csv, index=False)
    cfg = {"dinosaurs": {"measurements": str(csv), "drop_bad_rows": True,
                         "scaling": {"n_boot": 100}, "tail": SMALL_TAIL}}
    (tmp_path / "my.yaml").write_text(yaml.safe_dump(cfg))
    wd = tmp_path / "wd"
    smk(wd, "--configfile", str(tmp_path / "my.yaml"), "--cores", "2", "dinosaurs")
    doc = json.loads((wd / "results" / "dinosaurs" / "summary.json").read_text())
    assert doc["data"] == "real"
    assert str(csv) in doc["provenance"]["inputs"]
    assert not (wd / "results" / "dinosaurs" / "measurements.parquet").exists()
    log = (wd / "results" / "logs" / "dinosaurs" / "validate_dinosaurs.log").read_text()
    assert "dropped row 3" in log
    modes = pd.read_parquet(wd / "results" / "dinosaurs" / "tail_modes.parquet")
    assert modes.taxon.nunique() == len(df) - 1
    assert np.isfinite(modes.ratio).all()
