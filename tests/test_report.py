"""Report helpers: benchmark collection (wall time from file times) and overview pages."""

from __future__ import annotations

import os

import pytest

from ipsw9.report import collect_benchmarks, overview_html

HEADER = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"


def _bench(path, seconds, end, rss=100.0):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(HEADER + f"{seconds}\t0:00:0{int(seconds)}\t{rss}\t1\t1\t1\t0\t0\t0\t{seconds}\n")
    os.utime(path, (end, end))


def test_wall_time_is_span_from_first_start_to_last_end(tmp_path):
    # Two jobs run in parallel from t=100 (ends 103 and 105), a third from 105 to 106.
    _bench(tmp_path / "dinosaurs" / "a.tsv", 3.0, 103.0)
    _bench(tmp_path / "dinosaurs" / "b.tsv", 5.0, 105.0)
    _bench(tmp_path / "seismic" / "c.tsv", 1.0, 106.0, rss=50.0)
    table, wall = collect_benchmarks(tmp_path)
    assert wall == pytest.approx(6.0)
    assert table["start_offset_s"].tolist() == pytest.approx([0.0, 0.0, 5.0])
    assert table.groupby("chapter")["wall_s"].sum().to_dict() == {"dinosaurs": 8.0, "seismic": 1.0}
    assert table.loc[table["rule"] == "c", "max_rss_mb"].item() == 50.0


def test_empty_benchmark_dir(tmp_path):
    table, wall = collect_benchmarks(tmp_path)
    assert table.empty and wall == 0.0


def test_overview_escapes_and_flattens_headline():
    page = overview_html("T <1>", "intro & more", {
        "data": "synthetic",
        "headline": {"biped": {"slope": 1.23456, "ci": [1.1, 1.4]}, "note": "<b>x</b>"},
        "provenance": {"git_commit": "abc"},
    })
    assert "T &lt;1&gt;" in page and "intro &amp; more" in page
    assert "<code>biped.slope</code></td><td>1.235" in page
    assert "[1.1, 1.4]" in page
    assert "&lt;b&gt;x&lt;/b&gt;" in page
    assert "synthetic" in page


def test_10_benchmarks_hold_only_this_runs_jobs(tmp_path):
    """A partial rerun at t=1000 reran one 23 s job: earlier runs' files (a full 343 s run, a
    tile that no longer exists) must not be counted."""
    _bench(tmp_path / "seismic" / "transform_tile_7.tsv", 300.0, 400.0)  # stale tile, old run
    _bench(tmp_path / "seismic" / "gather.tsv", 43.0, 443.0)             # old run
    _bench(tmp_path / "dinosaurs" / "scaling.tsv", 23.0, 1023.0)          # this run
    table, wall = collect_benchmarks(tmp_path, since=1000.0)
    assert table["rule"].tolist() == ["scaling"]
    assert wall == pytest.approx(23.0)
    assert collect_benchmarks(tmp_path)[1] == pytest.approx(923.0)  # without: the misleading span
