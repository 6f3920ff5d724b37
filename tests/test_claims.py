"""The claims-ledger schema, its row builder and its HTML table in the overview pages."""

from __future__ import annotations

import ast
import math
from pathlib import Path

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


# ---- every ledger row has its own verdict test

CHAPTERS = ("dinosaurs", "footwear", "seismic", "equity", "reservoir")
TESTS = Path(__file__).resolve().parent
SRC = TESTS.parent / "src" / "ipsw9"


def _mentions_verdict(node) -> bool:
    return any((isinstance(n, ast.Constant) and n.value == "verdict")
               or (isinstance(n, ast.Attribute) and n.attr == "verdict")
               for n in ast.walk(node))


def _strings(node) -> set[str]:
    return {n.value for n in ast.walk(node)
            if isinstance(n, ast.Constant) and isinstance(n.value, str)}


def _names(node) -> set[str]:
    return {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}


def verdict_tested_ids(chapter: str) -> set[str]:
    """Claim ids whose verdict a test under ``tests/<chapter>/`` checks.

    An id counts when, inside a ``test_*`` function, it is a string constant of an ``assert``
    that mentions the verdict (``"verdict"`` or ``.verdict``), or of the value bound to a name
    (by ``=`` or as a ``for`` target, also through other names) that such an assert uses --
    ``row = led.loc["x"]`` then ``assert row["verdict"] == ...``.  An id asserted on other columns only, named in a
    helper, or sitting in the same test as another row's verdict check does not count.
    """
    ids: set[str] = set()
    for f in sorted((TESTS / chapter).glob("test_*.py")):
        for fn in ast.walk(ast.parse(f.read_text())):
            if not (isinstance(fn, ast.FunctionDef) and fn.name.startswith("test_")):
                continue
            bound: dict[str, set[str]] = {}
            uses: dict[str, set[str]] = {}
            for n in ast.walk(fn):
                pairs = ([(t, n.value) for t in n.targets] if isinstance(n, ast.Assign) else
                         [(n.target, n.iter)] if isinstance(n, ast.For) else [])
                for target, value in pairs:
                    for name in _names(target):
                        bound.setdefault(name, set()).update(_strings(value))
                        uses.setdefault(name, set()).update(_names(value))
            for _ in range(3):  # names bound from names: ``for m, cid in rows``
                for name, used in uses.items():
                    for u in used - {name}:
                        bound[name] |= bound.get(u, set())
            for a in ast.walk(fn):
                if isinstance(a, ast.Assert) and _mentions_verdict(a):
                    ids |= _strings(a)
                    for name in _names(a):
                        ids |= bound.get(name, set())
    return ids


def literal_claim_ids(chapter: str) -> set[str]:
    """Claim ids written as plain string literals as the first argument of ``Claim(...)`` in
    ``src/ipsw9/<chapter>/claims.py`` (ids built by f-strings are checked on the run's ledgers
    by :func:`test_every_ledger_row_of_the_test_run_has_a_verdict_test`)."""
    tree = ast.parse((SRC / chapter / "claims.py").read_text())
    return {c.args[0].value for c in ast.walk(tree)
            if isinstance(c, ast.Call) and getattr(c.func, "id", None) == "Claim" and c.args
            and isinstance(c.args[0], ast.Constant) and isinstance(c.args[0].value, str)}


def test_the_verdict_test_finder_sees_only_tests_that_check_a_verdict(tmp_path, monkeypatch):
    d = tmp_path / "ch"
    d.mkdir()
    (d / "test_x.py").write_text(
        "def test_a(led):\n    assert led.loc['c-1', 'verdict'] == 'reproduced'\n"
        "def test_b(led):\n    row = led['c-2']\n    assert row.verdict == 'open'\n"
        "def test_c(led):\n    assert led.loc['c-3', 'value'] == 1\n"
        "    assert led.loc['c-6', 'verdict'] == 'open'\n"
        "def test_d(led):\n    ids = ('c-5',)\n    for cid in ids:\n"
        "        assert led.loc[cid].verdict\n"
        "def helper(led):\n    assert led.loc['c-4', 'verdict'] == 'open'\n")
    monkeypatch.setitem(globals(), "TESTS", tmp_path)
    found = verdict_tested_ids("ch")
    assert {"c-1", "c-2", "c-5", "c-6"} <= found and not {"c-3", "c-4"} & found


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_every_literal_claim_id_has_a_verdict_test(chapter):
    missing = literal_claim_ids(chapter) - verdict_tested_ids(chapter)
    assert not missing, f"{chapter}: claims with no verdict test: {sorted(missing)}"


@pytest.mark.slow
@pytest.mark.parametrize("chapter", CHAPTERS)
def test_every_ledger_row_of_the_test_run_has_a_verdict_test(test_run, chapter):
    ids = set(read_table(test_run / "results" / chapter / "claims.parquet")["claim_id"])
    missing = ids - verdict_tested_ids(chapter)
    assert not missing, f"{chapter}: claims with no verdict test: {sorted(missing)}"
