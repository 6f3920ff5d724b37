"""Report helpers: benchmark collection (wall time from file times) and overview pages."""

from __future__ import annotations

import os

import pytest

from ipsw9.overview import estimate_of, format_estimate, headline_table, overview_html
from ipsw9.timings import collect_benchmarks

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


SUMMARY = {
    "data": "synthetic",
    "headline": {"biped": {"slope": {"estimate": 1.23456, "ci_low": 1.1, "ci_high": 1.4, "n": 12}},
                 "cond": {"value": 23.29, "n": 16}, "r": 0.8, "note": "<b>x</b>",
                 "ir": 0.2, "ir_low": -0.1, "ir_high": 0.5,
                 "well": {"mean": 0.6, "ci95_lower": 0.5, "ci95_upper": 0.7}},
    "provenance": {"git_commit": "abc", "inputs": {"data/raw/x.csv": "0123456789abcdef0123"}},
}
ENTRIES = [
    {"label": "slope <SMA>", "key": "biped.slope", "unit": "log-log slope",
     "proceedings": "about 1 (Fig. 1.4)", "claim": "C1"},
    {"label": "condition number", "key": "cond", "unit": "dimensionless",
     "proceedings": "147.7", "claim": None},
    {"label": "r", "key": "r", "unit": "", "proceedings": None, "claim": "C2"},
]


def _claims():
    import pandas as pd
    return pd.DataFrame({"claim_id": ["C1", "C2"], "verdict": ["reproduced", "contradicted"]})


def test_estimates_are_read_from_numbers_and_estimate_mappings():
    assert estimate_of(0.5) == (0.5, None, None)
    assert estimate_of({"estimate": 1.0, "ci_low": 0.5, "ci_high": 2.0}) == (1.0, 0.5, 2.0)
    assert estimate_of({"value": 3, "n": 4}) == (3.0, None, None)
    assert estimate_of({"lo": 1, "hi": 2}) == (None, 1.0, 2.0)
    assert estimate_of("text") is None and estimate_of(True) is None and estimate_of([1]) is None
    assert format_estimate(1.23456, 1.1, 1.4) == "1.23 [1.1, 1.4]"
    assert format_estimate(0.5) == "0.5" and format_estimate(None, 1, 2) == "[1, 2]"
    assert format_estimate(float("nan"), 0.1, None) == "n/a [0.1, n/a]"


def test_headline_table_takes_numbers_from_the_summary_and_verdicts_from_the_ledger():
    t = headline_table(SUMMARY["headline"], ENTRIES, _claims())
    assert t["estimate"].tolist() == [1.23456, 23.29, 0.8]
    assert t.loc[0, ["ci_low", "ci_high"]].tolist() == [1.1, 1.4]
    assert t["verdict"].tolist() == ["reproduced", "", "contradicted"]
    more = [{**ENTRIES[2], "key": "ir", "claim": None}, {**ENTRIES[2], "key": "well", "claim": None}]
    t2 = headline_table(SUMMARY["headline"], more, _claims())
    assert t2[["estimate", "ci_low", "ci_high"]].values.tolist() == [[0.2, -0.1, 0.5],
                                                                    [0.6, 0.5, 0.7]]
    # on real data a number scored against a planted truth does not exist: its row says so
    real = headline_table(SUMMARY["headline"], [{**ENTRIES[0], "key": "truth.x"}], _claims(),
                          data="real")
    assert real["unit"].tolist() == ["not computed on these data"]
    with pytest.raises(KeyError, match=r"biped\.nope"):
        headline_table(SUMMARY["headline"], [{**ENTRIES[0], "key": "biped.nope.x"}], _claims())
    with pytest.raises(KeyError, match="no claim 'C9'"):
        headline_table(SUMMARY["headline"], [{**ENTRIES[0], "claim": "C9"}], _claims())
    with pytest.raises(ValueError, match="neither a number"):
        headline_table(SUMMARY["headline"], [{**ENTRIES[0], "key": "note"}], _claims())


def test_overview_page_is_a_referees_table_escaped_with_the_summary_downloadable():
    import base64
    import json
    import re

    page = overview_html("T <1>", "intro & more", SUMMARY, _claims().assign(
        section="1", statement="s", evidence="e", value=1.0, ci_low=None, ci_high=None,
        robustness=None, n_trials=1, data="synthetic"), headline=ENTRIES)
    assert "T &lt;1&gt;" in page and "intro &amp; more" in page
    assert "slope &lt;SMA&gt;" in page
    assert '<td class="num">1.23 [1.1, 1.4]</td><td>log-log slope</td><td>about 1 (Fig. 1.4)' in page
    assert '<tr class="verdict-contradicted"><td>r</td>' in page
    # every summary number, an estimate and its interval in one cell, nested keys readable
    assert "<td>biped › slope</td><td>1.235 [1.1, 1.4]</td>" in page
    assert "<td>biped › slope › n</td><td>12</td>" in page
    assert "&lt;b&gt;x&lt;/b&gt;" in page and "<b>x</b>" not in page
    assert "<code>data/raw/x.csv</code>" in page
    blob = re.search(r'href="data:application/json;base64,([^"]+)"', page).group(1)
    assert json.loads(base64.b64decode(blob)) == SUMMARY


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


def test_table_page_is_an_escaped_html_table():
    import pandas as pd

    from ipsw9.overview import table_page

    page = table_page(pd.DataFrame({"method": ["<a>", "b"], "F1": [0.123456, float("nan")]}),
                      "Peak methods & more")
    assert "<th>method</th><th>F1</th>" in page and "Peak methods &amp; more" in page
    assert "<tr><td>&lt;a&gt;</td><td>0.1235</td></tr>" in page
    assert "<tr><td>b</td><td></td></tr>" in page


def test_one_cell_formatter_for_the_claims_and_the_table_pages():
    import numpy as np
    import pandas as pd

    from ipsw9.overview import _cell, claims_html, table_page

    # missing values of every kind are blank; floats (also numpy's) to the given figures
    for missing in (None, pd.NA, float("nan"), np.float32("nan"), float("inf")):
        assert _cell(missing) == ""
    assert _cell(0.123456) == "0.1235" and _cell(np.float32(0.123456), 2) == "0.12"
    assert _cell(12) == "12" and _cell("a<b & c") == "a&lt;b &amp; c"
    # both pages render a cell through it: the same text for the same value
    row = {"claim_id": "x<1>", "section": "1", "statement": "s", "evidence": "e",
           "value": 0.987654, "ci_low": float("nan"), "ci_high": None, "verdict": "open",
           "robustness": None, "n_trials": 3, "data": "real"}
    claims = claims_html(pd.DataFrame([row]))
    table = table_page(pd.DataFrame([row]), "t")
    for v in row.values():
        assert f"<td>{_cell(v)}</td>" in claims and f"<td>{_cell(v)}</td>" in table
