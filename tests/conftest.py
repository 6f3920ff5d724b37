"""Shared fixtures: one run of the whole pipeline on config/test.yaml, reused by the tests."""

from __future__ import annotations

import json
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


def pytest_configure(config):
    """``pytest`` alone (from the repository's root) runs the fast suite, the house's 10-minute
    goal; ``pytest -m slow`` runs the end-to-end workflow tests, and CI runs both.  Tests
    chosen by a path (a folder, a file, a node id) run whatever their marks, and ``-m``
    chooses as usual."""
    if not config.option.markexpr and config.args_source == pytest.Config.ArgsSource.TESTPATHS:
        config.option.markexpr = "not slow"


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    # A test that needs the session's pipeline run (``test_run``, ~2 minutes) is end to end.
    for item in items:
        if "test_run" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def test_run(tmp_path_factory) -> Path:
    """Working directory of a complete run of ``config/test.yaml`` (made once per session)."""
    workdir = tmp_path_factory.mktemp("pipeline")
    snakemake(workdir, "--configfile", str(TEST_CONFIG), "--cores", "2")
    return workdir


def script_main(script: str):
    """``main`` of ``scripts/<script>`` (e.g. ``"seismic/peaks.py"``), imported from its file."""
    import importlib.util

    path = ROOT / "scripts" / script
    spec = importlib.util.spec_from_file_location("script_" + script.replace("/", "_")[:-3], path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main


@pytest.fixture(scope="session")
def run_script():
    """``run_script("seismic/peaks.py", *argv)``: run a script's ``main(argv)`` in this
    process (argv items may be paths) and return its exit code."""
    def run(script: str, *argv) -> int:
        return script_main(script)([str(a) for a in argv])
    return run


_IMPORTS_PROBE = """\
import contextlib, io, json, runpy, sys
sys.argv = sys.argv[1:]
with contextlib.redirect_stdout(io.StringIO()):  # a script's own output (--help's text)
    try:
        runpy.run_path(sys.argv[0], run_name="__main__")
    except SystemExit as e:
        assert not e.code, e.code
print(json.dumps(sorted(sys.modules)))
"""


@pytest.fixture(scope="session")
def script_imports():
    """``script_imports("seismic/peaks_tile.py", *argv) -> set``: run ``scripts/<script>``
    with ``argv`` (``"--help"``: its imports only) in a fresh process, as a job runs, and
    return the modules it loaded.  A failing script fails the test with its stderr."""
    import os

    def run(script: str, *argv) -> set[str]:
        proc = subprocess.run(
            [sys.executable, "-c", _IMPORTS_PROBE, str(ROOT / "scripts" / script),
             *map(str, argv)], capture_output=True, text=True, timeout=300,
            env={**os.environ, "PYTHONPATH": str(ROOT / "src")})
        assert proc.returncode == 0, proc.stderr[-2000:]
        return set(json.loads(proc.stdout.splitlines()[-1]))

    return run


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


@pytest.fixture(scope="session")
def chromium_browser(tmp_path_factory):
    """A headless Debian Chromium driven by Selenium (one per session), or skip if missing."""
    import shutil

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if not chromium or not driver_path:
        pytest.skip("Debian's chromium and chromium-driver are not installed (.ci/run installs them)")
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    profile = tmp_path_factory.mktemp("chromium-profile")
    for flag in ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", f"--user-data-dir={profile}",
                 "--window-size=1600,1000"]:
        opts.add_argument(flag)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    browser = webdriver.Chrome(service=Service(driver_path), options=opts)
    try:
        yield browser
    finally:
        browser.quit()


@pytest.fixture
def open_page(chromium_browser):
    """``open_page(url)``: load a page of ipsw9.interactive in the session's Chromium and wait
    until its script has set ``body[data-ready]``; returns the browser."""

    def load(url: str, timeout: float = 30.0):
        return _open_interactive_page(chromium_browser, url, timeout)

    return load


def _open_interactive_page(browser, url: str, timeout: float = 30.0):
    import time

    browser.get_log("browser")  # drop the previous page's messages
    browser.get(url)
    deadline = time.time() + timeout
    while time.time() < deadline:
        if browser.execute_script("return document.body && document.body.dataset.ready") == "1":
            return browser
        time.sleep(0.05)
    errors = [e["message"] for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    raise AssertionError(f"{url} did not become ready in {timeout} s; console errors: {errors}")
