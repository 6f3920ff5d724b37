"""End-to-end: the chapter's Snakemake rules on the test config and on a crop of F3 (slow)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]


def _run(workdir: Path, *configfiles: Path, target: str = "seismic") -> None:
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory",
           str(workdir), "--cores", "2", target]
    for c in configfiles:
        cmd += ["--configfile", str(c)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]


@pytest.mark.slow
def test_chapter_on_test_config(test_run):
    # The session's run of config/test.yaml (tests/conftest.py); run-to-run and one-core
    # byte-identity of every table: tests/test_workflow.py.
    res = test_run / "results" / "seismic"
    summary = json.loads((res / "summary.json").read_text())
    assert summary["data"] == "synthetic" and summary["chapter"] == "seismic"
    head = summary["headline"]
    assert head["n_tiles"] == 2 and head["boundary_scores"]["n_true"] > 0
    cube = json.loads((res / "cube" / "cube.json").read_text())
    assert cube["shape"][2:] == [64, 96] and all(k >= 0 for k in cube["kx_index"])
    assert np.load(res / "classes.npy").shape == (64, 96)
    for fig in ("fig_3_2_local_spectrum", "fig_3_3_subtraction", "fig_peak_methods",
                "fig_pseudosection", "fig_layers", "fig_sparse"):
        assert (res / "figures" / f"{fig}.png").stat().st_size > 1000
    assert not list(res.rglob(".*.tmp*"))  # atomic writes left nothing half-written


@pytest.mark.slow
def test_chapter_on_f3_crop(tmp_path):
    # The dataset by name: the workflow fetches the original ASCII export (fetch rule).
    test_cfg = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())["seismic"]
    cfg = {"seismic": {**test_cfg, "image": "f3_inline362", "crop": [300, 396, 400, 528],
                       "sample_interval": 0.004, "trace_spacing": 25.0}}
    (tmp_path / "f3.yaml").write_text(yaml.safe_dump(cfg))
    # Up to the summary, which is what is checked; the README's F3 run in CI draws the figures.
    _run(tmp_path, ROOT / "config" / "test.yaml", tmp_path / "f3.yaml",
         target="results/seismic/summary.json")
    summary = json.loads((tmp_path / "results" / "seismic" / "summary.json").read_text())
    assert summary["data"] == "real"
    assert summary["headline"]["image_shape"] == [96, 128]
    assert summary["headline"]["boundary_scores"] is None
    assert "data/raw/f3_inline362/export_inline362.ascii" in summary["provenance"]["inputs"]


def test_surrogates_scatter_over_their_own_tiles(smk, tmp_path):
    """``layers.n_tiles`` surrogate jobs, whatever the transform's tiles, and the layer test
    gathers every one of them (surrogate i in job i mod n_tiles: tests/seismic/test_scripts.py
    checks which went where)."""
    import re

    cfg = {"seismic": {"transform": {"n_tiles": 2}, "layers": {"n_surrogates": 5, "n_tiles": 3}}}
    (tmp_path / "tiles.yaml").write_text(yaml.safe_dump(cfg))
    proc = smk(tmp_path, "--configfile", str(ROOT / "config" / "test.yaml"),
               str(tmp_path / "tiles.yaml"), "-n", "results/seismic/layers.json")
    jobs = re.findall(r"^\s*rule (\w+):", proc.stdout + proc.stderr, re.MULTILINE)
    assert jobs.count("transform_tile_seismic") == 2
    assert jobs.count("layers_null_seismic") == 3
    assert jobs.count("layers_seismic") == 1
    nulls = re.findall(r"layers_null/tile_(\d+)\.npy", proc.stdout)
    assert set(nulls) == {"0", "1", "2"}
