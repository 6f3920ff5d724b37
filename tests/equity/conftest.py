"""Shared fixtures: one small synthetic panel (planted truth) and the real data (fetched)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ipsw9.config import _validate, load_schema
from ipsw9.equity.panel import design, panel_from_frame, simulate_equity

SCHEMA = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "equity.schema.yaml"


def equity_defaults() -> dict:
    """The chapter's config section as the schema fills it (the one place defaults live)."""
    cfg: dict = {}
    _validate(cfg, load_schema(SCHEMA), "equity")
    return cfg


@pytest.fixture(scope="session")
def eq() -> dict:
    """``equity_defaults()``, once per session (treat as read-only)."""
    return equity_defaults()


@pytest.fixture(scope="session")
def synthetic(eq):
    frame, truth, meta = simulate_equity(**{**eq["simulate"], "seed": 11})
    panel = panel_from_frame(frame)
    return frame, truth, meta, panel, design(panel, winsor=eq["winsor"])


EQUITY_FILES = {
    "49_Industry_Portfolios.CSV": "french_49_industries",
    "30_Industry_Portfolios.CSV": "french_30_industries",
    "F-F_Research_Data_Factors.CSV": "ff_research_factors",
    "sp500_rets.rda": "sp500_200_stocks",
}


class _Fetched:
    """``data_dir / "<original file name>"``: that file, fetched from data/sources.yaml."""

    def __init__(self, fetch):
        self._fetch = fetch

    def __truediv__(self, name: str) -> Path:
        return self._fetch(EQUITY_FILES[name])


@pytest.fixture(scope="session")
def data_dir(real_dataset) -> _Fetched:
    return _Fetched(real_dataset)


@pytest.fixture(scope="session")
def ranker(eq):
    """``ranker(name, **overrides)``: model ``name`` with the schema's settings."""
    from ipsw9.equity.models import make_model

    def make(name: str, **overrides):
        return make_model(name, {**eq["models"][name], **overrides},
                          quantile=eq["strategy"]["quantile"])

    return make
