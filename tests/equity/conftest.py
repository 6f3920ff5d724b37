"""Shared fixtures: one small synthetic panel (planted truth) and the real-data folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from ipsw9.equity.panel import design, panel_from_frame, simulate_equity

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "equity"


@pytest.fixture(scope="session")
def synthetic():
    frame, truth, meta = simulate_equity(seed=11)
    panel = panel_from_frame(frame)
    return frame, truth, meta, panel, design(panel)


@pytest.fixture(scope="session")
def data_dir() -> Path:
    if not DATA.is_dir():
        pytest.skip(f"real equity data not found at {DATA}")
    return DATA
