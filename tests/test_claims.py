"""The claims-ledger schema, its row builder and its HTML table in the overview pages."""

from __future__ import annotations

import math

import pytest

from ipsw9.claims import CLAIMS_SCHEMA, Claim, ledger, seeded_verdict
from ipsw9.io import read_table, validate_table, write_table
from ipsw9.overview import overview_html


def _rows():
    return [
        Claim("c1", "1.2", "a <claim>", "we computed & found", "reproduced", "real",
              value=0.5, ci_low=0.4, ci_high=0.6, robustness=0.9, n_trials=10),
        Claim("c2", "1.5", "an open question", "nothing computed", "open", "synthetic",
              n_trials=0),
    ]


def test_ledger_round_trips_through_the_schema(tmp_path):
    df = ledger(_rows())
    assert list(df.columns) == CLAIMS_SCHEMA.names
    write_table(df, tmp_path / "claims.parquet", CLAIMS_SCHEMA)
    back = read_table(tmp_path / "claims.parquet", CLAIMS_SCHEMA)
    assert back["verdict"].tolist() == ["reproduced", "open"]
    assert math.isnan(back.loc[1, "value"]) and back.loc[0, "ci_high"] == 0.6


@pytest.mark.parametrize("column, bad", [("verdict", "maybe"), ("data", "made-up"),
                                         ("robustness", 1.5), ("n_trials", -1)])
def test_schema_rejects_bad_values(column, bad):
    df = ledger(_rows())
    df.loc[0, column] = bad
    with pytest.raises(ValueError, match=column):
        validate_table(df, CLAIMS_SCHEMA)


def test_duplicate_claim_ids_and_bad_verdicts_are_errors():
    with pytest.raises(ValueError, match="duplicated"):
        validate_table(ledger(_rows() + _rows()[:1]), CLAIMS_SCHEMA)
    with pytest.raises(ValueError, match="verdict"):
        Claim("x", "1", "s", "e", "maybe", "real")  # type: ignore[arg-type]


def test_seeded_data_cannot_reproduce_its_own_numbers():
    assert seeded_verdict("reproduced", "synthetic") == "not_testable"
    assert seeded_verdict("contradicted", "synthetic") == "not_testable"
    assert seeded_verdict("reproduced", "real") == "reproduced"
    assert seeded_verdict("explained", "synthetic") == "explained"


def test_overview_shows_the_claims_escaped():
    page = overview_html("T", "i", {"headline": {}}, ledger(_rows()))
    assert "Claims ledger" in page
    assert "a &lt;claim&gt;" in page and "we computed &amp; found" in page
    assert '<tr class="verdict-open">' in page
    # a missing value is a blank cell, not "nan"
    assert "nan" not in page.split("Claims ledger")[1].split("</table>")[0]


def test_ledger_page_gathers_every_chapter_and_overview_shows_its_rows(tmp_path, run_script):
    import json

    from ipsw9.overview import ledger_html

    paths = []
    for chapter in ("dinosaurs", "seismic"):
        p = tmp_path / chapter / "claims.parquet"
        p.parent.mkdir()
        write_table(ledger(_rows()), p, CLAIMS_SCHEMA)
        paths.append(str(p))
    table, page = tmp_path / "ledger.parquet", tmp_path / "ledger.html"
    assert run_script("report/claims_ledger.py", "--claims", *paths, "--table", table,
                      "--html", page) == 0
    led = read_table(table)
    assert sorted(set(led["chapter"])) == ["dinosaurs", "seismic"] and len(led) == 4
    text = page.read_text()
    assert "dinosaurs/c1" in text and "a &lt;claim&gt;" in text and 'id="f-verdict"' in text
    assert ledger_html(led).count('<tr class="verdict-') == 4
    # the chapter overview script takes the ledger as an option
    summary, out = tmp_path / "s.json", tmp_path / "o.html"
    summary.write_text(json.dumps({"headline": {"x": 1.0}, "data": "synthetic"}))
    headline = json.dumps([{"label": "x", "key": "x", "unit": "", "proceedings": None,
                            "claim": "c1"}])
    assert run_script("report/chapter_overview.py", "--meta", '{"title": "T", "intro": "I"}',
                      "--summary", summary, "--headline", headline, "--claims", paths[0],
                      "--out", out) == 0
    assert "Claims ledger" in out.read_text()
