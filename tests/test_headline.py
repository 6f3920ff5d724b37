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


def _resolve(node, key: str):
    """The node at dot path ``key``, or KeyError naming the first missing segment."""
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise KeyError(f"{key}: no {part!r}")
        node = node[part]
    return node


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
    results = test_run / "results" / chapter
    summary = read_json(results / "summary.json")["headline"]
    claim_ids = set(pd.read_parquet(results / "claims.parquet")["claim_id"])
    for e in _headline()[chapter]:
        node = _resolve(summary, e["key"])
        if isinstance(node, dict):
            assert {"estimate", "ci_low", "ci_high"} <= set(node), (chapter, e["key"], node)
            assert _is_number(node["estimate"]), (chapter, e["key"], node)
            lo, hi = node["ci_low"], node["ci_high"]
            if lo is not None and hi is not None:  # a reported interval holds its estimate
                assert lo <= node["estimate"] <= hi, (chapter, e["key"], node)
        else:
            assert _is_number(node), (chapter, e["key"], node)
        if e["claim"] is not None:
            assert e["claim"] in claim_ids, (chapter, e["claim"])
