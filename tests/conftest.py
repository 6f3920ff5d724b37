"""Shared fixtures: one run of the whole pipeline on config/test.yaml, reused by the tests."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAKEFILE = ROOT / "Snakefile"
TEST_CONFIG = ROOT / "config" / "test.yaml"


def snakemake(workdir: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--directory", str(workdir),
           *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-6000:]}")
    return proc



@pytest.fixture(scope="session")
def test_run(tmp_path_factory) -> Path:
    """Working directory of a complete run of ``config/test.yaml`` (made once per session)."""
    workdir = tmp_path_factory.mktemp("pipeline")
    snakemake(workdir, "--configfile", str(TEST_CONFIG), "--cores", "2")
    return workdir


@pytest.fixture(scope="session")
def smk():
    """``smk(workdir, *args, check=True)``: run snakemake on this repository's Snakefile."""
    return snakemake


@pytest.fixture(scope="session")
def real_dataset():
    """``real_dataset(name)``: local path of a dataset of data/sources.yaml, fetched if needed.

    Fetched into the repository's ``data/raw/`` (what the workflow uses) from the mirror
    (``../shared/data``) or the network.  When neither can supply it the test is skipped with
    the fetch error, unless ``IPSW9_REQUIRE_REAL_DATA=1`` (set by CI), which makes it fail.
    """
    import os

    from ipsw9.datasets import DatasetError, default_mirror, fetch, load_sources

    sources = load_sources(ROOT / "data" / "sources.yaml")
    cache: dict[str, Path] = {}

    def get(name: str) -> Path:
        if name not in cache:
            try:
                cache[name] = fetch(sources[name], ROOT / "data" / "raw", default_mirror(ROOT),
                                    progress=False)[0]
            except DatasetError as e:
                if os.environ.get("IPSW9_REQUIRE_REAL_DATA") == "1":
                    raise
                pytest.skip(f"real data unavailable: {e}")
        return cache[name]

    return get
