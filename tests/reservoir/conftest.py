from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest


@pytest.fixture
def poseidon_path(real_dataset) -> Path:
    """The original Poseidon well CSV, fetched via data/sources.yaml (poseidon_wells)."""
    return real_dataset("poseidon_wells")


@pytest.fixture
def small_wells():
    """Four wells of a planted linear + noise problem: X (120, 3), y, wells."""
    rng = np.random.default_rng(7)
    wells = np.repeat(np.array(["A", "B", "C", "D"], dtype=object), 30)
    X = rng.normal(size=(120, 3))
    y = 2.0 * X[:, 0] - X[:, 1] + 0.3 * rng.normal(size=120)
    return X, y, wells


@pytest.fixture(autouse=True)
def _one_blas_thread():
    # Oversubscribed OpenBLAS threads on the shared 2-core machine are ~20x slower.
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):
        yield


def reservoir_defaults() -> dict:
    """The chapter's config section as the schema fills it (the one place defaults live)."""
    from ipsw9.config import _validate, load_schema

    cfg: dict = {}
    _validate(cfg, load_schema(Path(__file__).resolve().parents[2] / "workflow" / "schemas"
                               / "reservoir.schema.yaml"), "reservoir")
    return cfg


@pytest.fixture(scope="session")
def res() -> dict:
    """``reservoir_defaults()`` once per session (treat as read-only)."""
    return reservoir_defaults()


@pytest.fixture(scope="session")
def simulate(res):
    """``simulate(**overrides)``: the seeded generator with the schema's settings."""
    from ipsw9.reservoir.data import simulate_reservoir

    return lambda **kw: simulate_reservoir(**{**res["simulate"], **kw})
