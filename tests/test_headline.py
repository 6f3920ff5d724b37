"""workflow/report/headline.yaml against a complete run of config/test.yaml: every headline entry
names a number of that chapter's summary.json and a claim of its claims ledger."""

from __future__ import annotations

import math
from numbers import Real
from pathlib import Path

import pandas as pd
import pytest
import yaml

from ipsw9.io import read_json

ROOT = Path(__file__).resolve().parents[1]
HEADLINE = ROOT / "workflow" / "report" / "headline.yaml"
CHAPTERS = ("dinosaurs", "footwear", "seismic", "equity", "reservoir")
FIELDS = {"label", "key", "unit", "proceedings", "claim"}


def _headline() -> dict:
    return yaml.safe_load(HEADLINE.read_text(encoding="utf-8"))


def _is_number(x) -> bool:
    return isinstance(x, Real) and not isinstance(x, bool) and math.isfinite(x)


def test_every_chapter_has_six_to_twelve_complete_entries():
    head = _headline()
    assert set(head) == set(CHAPTERS)
    for chapter, entries in head.items():
        assert 6 <= len(entries) <= 12, chapter
        keys = [e["key"] for e in entries]
        assert len(set(keys)) == len(keys), f"{chapter}: a key is listed twice"
        for e in entries:
            assert set(e) == FIELDS, (chapter, e)
            for f in ("label", "key", "unit"):
                assert isinstance(e[f], str) and e[f].strip(), (chapter, f, e)
            for f in ("proceedings", "claim"):
                assert e[f] is None or (isinstance(e[f], str) and e[f].strip()), (chapter, f, e)


@pytest.mark.parametrize("chapter", CHAPTERS)
def test_keys_resolve_to_numbers_and_claims_exist(test_run, chapter):
    """Through the renderer itself (ipsw9.overview.headline_table), which raises on a missing
    key or claim; every estimate is a finite number inside its interval."""
    from ipsw9.overview import headline_table

    results = test_run / "results" / chapter
    summary = read_json(results / "summary.json")["headline"]
    claims = pd.read_parquet(results / "claims.parquet")
    table = headline_table(summary, _headline()[chapter], claims)
    assert len(table) == len(_headline()[chapter])
    for row in table.itertuples():
        assert _is_number(row.estimate), (chapter, row.quantity)
        if pd.notna(row.ci_low) and pd.notna(row.ci_high):
            assert row.ci_low <= row.estimate <= row.ci_high, (chapter, row.quantity)
