"""benchmarks/seismic_chapter.py's issue-15 arithmetic (what 12x leaves each surrogate)."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location(
        "seismic_chapter_bench", ROOT / "benchmarks" / "seismic_chapter.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _table(transform: float, null: float, other: float) -> dict[str, dict[str, float]]:
    return {"transform_tile_seismic": {"cpu": transform},
            "layers_null_seismic": {"cpu": null}, "peaks_tile_seismic": {"cpu": other}}


def test_budget_against_the_runs_own_cost_and_the_parts_shares(bench, tmp_path, monkeypatch):
    (tmp_path / "results" / "seismic").mkdir(parents=True)
    (tmp_path / "results" / "seismic" / "layers.json").write_text(json.dumps({"n_surrogates": 4}))
    parts = {"field": 0.1, "voices": 0.4, "rows": 0.5, "pick": 1.0, "total": 2.0}
    monkeypatch.setattr(bench, "surrogate_cost", lambda workdir: dict(parts))
    # transform 5 s: 12x = 60 s; the other rules 40 s leave 20 s, 5 s for each of 4
    # surrogates; the jobs spent 40 / 4 = 10 s a surrogate: 2 times; half of it the pick.
    line = bench.twelve_x_budget(tmp_path, _table(5.0, 40.0, 35.0), core=80.0)
    assert "12x the transform is 60.0 CPU s" in line
    assert "take 40.0 s (8.0x)" in line
    assert "leaves 5.00 CPU s for each of the 4 surrogates" in line
    assert "spent 10.00 s a surrogate" in line and "2.0 times cheaper" in line
    assert "pick 50%" in line and "rows 25%" in line
    assert "without its pick would still take 5.00 s" in line


def test_budget_without_a_layer_test_or_a_budget_left(bench, tmp_path, monkeypatch):
    def never(workdir):
        raise AssertionError("no surrogate to measure")

    monkeypatch.setattr(bench, "surrogate_cost", never)
    assert "no layer test" in bench.twelve_x_budget(tmp_path, _table(5.0, 40.0, 35.0), 80.0)
    (tmp_path / "results" / "seismic").mkdir(parents=True)
    (tmp_path / "results" / "seismic" / "layers.json").write_text(json.dumps({"n_surrogates": 4}))
    table = {"transform_tile_seismic": {"cpu": 5.0}}
    assert "no layer test" in bench.twelve_x_budget(tmp_path, table, 80.0)
    # The other rules alone 70 s > 60 s: nothing left for the surrogates, nothing measured.
    line = bench.twelve_x_budget(tmp_path, _table(5.0, 10.0, 65.0), core=80.0)
    assert line.endswith("already over 12x without the surrogates")


def test_kernel_compiles_names_the_jobs_that_compiled(bench, tmp_path):
    res = tmp_path / "results" / "seismic"
    assert bench.kernel_compiles(tmp_path) == "no kernels_seismic in this run"
    for d in ("peaks", "layers_null"):
        (res / d).mkdir(parents=True)
    (res / "kernels.timing.json").write_text(json.dumps({
        "kernels": {"a": {"compiled": 3, "loaded": 0}, "b": {"compiled": 1, "loaded": 1}},
        "cpu_seconds": 12.34, "peak_rss_mb": 276.4}))
    (res / "peaks" / "tile_0.timing.json").write_text(json.dumps({"numba_compiled": []}))
    (res / "layers_null" / "tile_1.timing.json").write_text(
        json.dumps({"numba_compiled": ["sparse._rows_compiled (int64)"]}))
    line = bench.kernel_compiles(tmp_path)
    assert "compiled 4 and loaded 1 kernel signatures in 12.3 CPU s (peak RSS 276 MB)" in line
    assert line.endswith("['layers_null/tile_1.timing.json']")
