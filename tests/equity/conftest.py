"""Shared fixtures: one small synthetic panel (planted truth) and the real data (fetched)."""

from __future__ import annotations

from pathlib import Path

import pytest

from ipsw9.equity.panel import design, panel_from_frame, simulate_equity


@pytest.fixture(scope="session")
def synthetic():
    frame, truth, meta = simulate_equity(seed=11)
    panel = panel_from_frame(frame)
    return frame, truth, meta, panel, design(panel)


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
