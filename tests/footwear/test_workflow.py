"""The footwear chapter end to end on a user's path file (slow: runs Snakemake)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ipsw9.footwear.path import heel_toe_path
from ipsw9.footwear.stewart import POSE

ROOT = Path(__file__).resolve().parents[2]


TEST_CONFIG = str(ROOT / "config" / "test.yaml")


def _write_path(f: Path, amplitude: float = 0.8) -> None:
    s = np.linspace(0, 1, 31)
    q = heel_toe_path(s, heel_toe_length=0.2, amplitude=amplitude)
    pd.DataFrame({"t": 0.3 * s, **{k: q[:, j] for j, k in enumerate(POSE)}}).to_csv(f, index=False)


@pytest.mark.slow
def test_chapter_runs_on_a_user_path_and_records_it(tmp_path: Path, smk):
    f = tmp_path / "my_path.csv"
    _write_path(f)
    cfg = tmp_path / "my.yaml"
    cfg.write_text(f"footwear:\n  path_file: {f}\n")
    smk(tmp_path / "wd", "--configfile", TEST_CONFIG, str(cfg), "--cores", "2", "footwear")
    out = tmp_path / "wd" / "results" / "footwear"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["data"] == "real"
    assert str(f) in summary["provenance"]["inputs"]
    assert not (out / "human_path.parquet").exists()        # the generator did not run
    for name in ("elastic_block.json", "stewart_paths.parquet", "force_control.parquet",
                 "figures/fig_2_verdict.html"):
        assert (out / name).stat().st_size > 0


@pytest.mark.slow
def test_bad_user_path_stops_with_file_row_and_column(tmp_path: Path, smk):
    f = tmp_path / "bad.csv"
    _write_path(f)
    df = pd.read_csv(f)
    df["roll"] = df["roll"].astype(object)
    df.loc[4, "roll"] = "left"
    df.to_csv(f, index=False)
    cfg = tmp_path / "my.yaml"
    cfg.write_text(f"footwear:\n  path_file: {f}\n")
    proc = smk(tmp_path / "wd", "--configfile", TEST_CONFIG, str(cfg), "--cores", "1",
               "--keep-going", "results/footwear/stewart_paths.parquet", check=False)
    assert proc.returncode != 0
    log = (tmp_path / "wd" / "results" / "logs" / "footwear"
           / "stewart_paths_footwear.log").read_text()
    assert "bad.csv: column 'roll', row 5" in log
    assert not (tmp_path / "wd" / "results" / "footwear" / "stewart_paths.parquet").exists()
    cfg.write_text("footwear:\n  path_file: /nonexistent/path.csv\n")
    proc = smk(tmp_path / "wd2", "--configfile", TEST_CONFIG, str(cfg), "-n", "footwear",
               check=False)
    assert proc.returncode != 0
    assert "footwear.path_file" in proc.stdout + proc.stderr
