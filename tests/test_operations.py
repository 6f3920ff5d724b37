"""Operations: scheduled reruns with a lock, interrupted runs repaired, cluster execution,
determinism of results, and the report as a person sees it in a browser."""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[1]
TEST_CONFIG = ROOT / "config" / "test.yaml"
SCHEDULED = ROOT / "scripts" / "scheduled_run.sh"
CHAPTERS = ["dinosaurs", "footwear", "seismic", "equity", "reservoir"]
RULE_RE = re.compile(r"^\s*(?:local)?rule (\w+):", re.MULTILINE)


def fake_snakemake(tmp_path: Path, body: str) -> Path:
    exe = tmp_path / "fake_snakemake"
    exe.write_text(f"#!/usr/bin/env bash\n{body}\n")
    exe.chmod(0o755)
    return exe


def scheduled(workdir: Path, *extra: str, env: dict | None = None, **kw) -> subprocess.Popen:
    cmd = ["bash", str(SCHEDULED), "--workdir", str(workdir), "--cores", "2"]
    if extra:
        cmd += ["--", *extra]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, **(env or {})}, **kw)


def test_overlapping_scheduled_runs_second_exits_cleanly(tmp_path):
    calls = tmp_path / "calls.txt"
    exe = fake_snakemake(
        tmp_path, f'echo "$@" >> {calls}\ncase "$*" in *--unlock*) exit 0;; esac\nsleep 3')
    wd = tmp_path / "wd"
    first = scheduled(wd, env={"SNAKEMAKE": str(exe)})
    deadline = time.time() + 20
    while not (calls.exists() and "--cores" in calls.read_text()) and time.time() < deadline:
        time.sleep(0.05)
    logs_before = sorted((wd / "results" / "logs" / "scheduled").glob("*.log"))
    second = scheduled(wd, env={"SNAKEMAKE": str(exe)})
    _, err = second.communicate(timeout=20)
    assert second.returncode == 0
    assert "another run holds" in err
    assert sorted((wd / "results" / "logs" / "scheduled").glob("*.log")) == logs_before
    assert calls.read_text().count("--cores") == 1, "the second invocation ran snakemake"
    first.communicate(timeout=30)
    assert first.returncode == 0
    assert len(logs_before) == 1


def test_failed_run_exits_nonzero_and_says_so(tmp_path):
    exe = fake_snakemake(tmp_path, 'case "$*" in *--unlock*) exit 0;; esac\necho boom; exit 3')
    proc = scheduled(tmp_path / "wd", env={"SNAKEMAKE": str(exe)})
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 3
    assert "FAILED" in err
    (log,) = (tmp_path / "wd" / "results" / "logs" / "scheduled").glob("*.log")
    assert "boom" in log.read_text()


# Since issue 13 item 10 wall-clock values live only in timing files (``*.timing.json``,
# ``*_timing.parquet``), which these checks leave out; every other table and every headline of
# two runs of the same config must agree to the byte.
def _result_tables(workdir: Path, chapter: str) -> list[Path]:
    return [f for f in sorted((workdir / "results" / chapter).rglob("*.parquet"))
            if not f.name.endswith("_timing.parquet")]


def _tables(workdir: Path, chapters=CHAPTERS) -> dict[str, pd.DataFrame]:
    return {str(f.relative_to(workdir)): pd.read_parquet(f)
            for chapter in chapters for f in _result_tables(workdir, chapter)}


def _headlines(workdir: Path, chapters=CHAPTERS) -> dict[str, dict]:
    return {c: json.loads((workdir / "results" / c / "summary.json").read_text())["headline"]
            for c in chapters}


def _assert_same_results(reference: Path, run: Path, chapters=CHAPTERS) -> None:
    """Every Parquet table ``run`` made for ``chapters`` is the same bytes as in ``reference``
    (a run may stop short of a chapter's figures, so its own files are the ones compared), and
    so is every headline number."""
    compared = 0
    for chapter in chapters:
        for fb in _result_tables(run, chapter):
            fa = reference / fb.relative_to(run)
            assert fa.is_file(), f"{fb.relative_to(run)} is not in the reference run"
            assert fa.read_bytes() == fb.read_bytes(), \
                f"{fa.relative_to(reference)} differs in its bytes between the runs"
            compared += 1
    assert compared >= 5 * len(chapters), f"only {compared} tables compared"
    assert _headlines(reference, chapters) == _headlines(run, chapters)


@pytest.mark.slow
def test_scheduled_run_reruns_only_the_changed_chapter(test_run, tmp_path):
    """A user's input file (the dinosaur measurements as CSV) changes between two scheduled runs:
    only the dinosaur rules, the chapter's overview and the report run again."""
    # Work on a copy (times preserved) so the session's reference run stays as it was.
    wd = tmp_path / "scheduled"
    shutil.copytree(test_run, wd, symlinks=True)
    measurements = tmp_path / "measurements.csv"
    table = pd.read_parquet(wd / "results" / "dinosaurs" / "measurements.parquet")
    table.to_csv(measurements, index=False)
    cfg = tmp_path / "user.yaml"
    cfg.write_text(f"dinosaurs:\n  measurements: {measurements}\n")
    args = ("--configfile", str(TEST_CONFIG), str(cfg))

    def run() -> tuple[str, set[str]]:
        proc = scheduled(wd, *args)
        out, err = proc.communicate(timeout=600)
        assert proc.returncode == 0, err
        log = max((wd / "results" / "logs" / "scheduled").glob("*.log")).read_text()
        return out, set(RULE_RE.findall(log))

    run()  # switch the chapter to the user's file
    out, ran = run()
    assert "up to date" in out and not ran
    table.loc[0, "tail_length_m"] *= 1.1
    time.sleep(0.01)
    table.to_csv(measurements, index=False)
    out, ran = run()
    assert "updated" in out
    chapter_rules = set(RULE_RE.findall((ROOT / "workflow" / "rules" / "dinosaurs.smk").read_text()))
    allowed = chapter_rules | {"report", "all", "pipeline_benchmarks", "claims_ledger",
                               "overview_dinosaurs"}
    assert ran & chapter_rules
    assert ran <= allowed, f"reran rules outside dinosaurs: {ran - allowed}"


@pytest.mark.slow
def test_interrupted_run_leaves_nothing_half_written_and_is_repaired(test_run, tmp_path):
    chapter = CHAPTERS[0]
    wd = tmp_path / "interrupted"
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory",
           str(wd), "--configfile", str(TEST_CONFIG), "--cores", "1", chapter]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    # Kill the whole process group (snakemake and its running job) once the second job started.
    logs = wd / "results" / "logs" / chapter
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if logs.exists() and len(list(logs.glob("*.log"))) >= 2:
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the run ended before it could be interrupted"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    # Whatever exists is complete: every Parquet file under results/ reads back.
    for f in (wd / "results").rglob("*.parquet"):
        if not f.name.startswith("."):
            pd.read_parquet(f)
    sched = scheduled(wd, chapter, "--configfile", str(TEST_CONFIG))
    out, err = sched.communicate(timeout=600)
    assert sched.returncode == 0, (out, err)
    assert not [p for p in (wd / "results").rglob(".*.tmp*")], "stale temporary files left"
    tables = {k: v for k, v in _tables(wd).items() if k.startswith(f"results/{chapter}/")}
    reference = {k: v for k, v in _tables(test_run).items() if k.startswith(f"results/{chapter}/")}
    assert tables.keys() == reference.keys()
    for name in tables:
        pd.testing.assert_frame_equal(tables[name], reference[name], check_exact=True, obj=name)


@pytest.mark.slow
def test_cluster_generic_run_equals_local_run(smk, test_run, tmp_path):
    """Every job runs as its own detached process through a batch-style executor; the results
    (all Parquet tables and every headline number) equal those of the local run, which also
    proves two runs with the same config are identical.  The chapters whose jobs scatter and
    gather (seismic tiles, reservoir's per-method leave-one-well-out jobs): each job through the
    executor costs a Snakemake start, so the whole pipeline would cost minutes more."""
    wd = tmp_path / "cluster"
    profile = ROOT / "profiles" / "local-cluster"
    chapters = ["seismic", "reservoir"]
    # Up to the summaries (every table and headline number); the figures add nothing here.
    targets = [f"results/{c}/summary.json" for c in chapters]
    smk(wd, "--configfile", str(TEST_CONFIG), "--executor", "cluster-generic",
        "--cluster-generic-submit-cmd", f"{sys.executable} {profile / 'submit.py'}",
        "--cluster-generic-status-cmd", f"{sys.executable} {profile / 'status.py'}",
        "--jobs", "2", "--latency-wait", "10", "--max-status-checks-per-second", "20",
        "--seconds-between-status-checks", "1", *targets)
    assert (wd / ".snakemake" / "local-cluster").is_dir(), "jobs did not go through the executor"
    _assert_same_results(test_run, wd, chapters)
    for c in chapters:
        a = json.loads((test_run / "results" / c / "summary.json").read_text())["provenance"]
        b = json.loads((wd / "results" / c / "summary.json").read_text())["provenance"]
        assert a["inputs"].values() and list(a["inputs"].values()) == list(b["inputs"].values())


CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]


@pytest.mark.slow
def test_report_renders_in_headless_chromium_with_every_figure_loaded(test_run, tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if not chromium or not driver_path:
        pytest.skip("Debian's chromium and chromium-driver are not installed (.ci/run installs them)")
    webdriver = pytest.importorskip("selenium.webdriver")
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    for flag in [*CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'profile'}",
                 "--window-size=1400,1000"]:
        opts.add_argument(flag)
    browser = webdriver.Chrome(service=Service(driver_path), options=opts)
    try:
        browser.get((test_run / "results" / "report.html").as_uri())
        deadline = time.time() + 30
        while time.time() < deadline and not browser.find_elements("css selector", "#app *"):
            time.sleep(0.2)
        assert browser.find_elements("css selector", "#app *"), "the report did not render"
        browser.save_screenshot(str(test_run / "results" / "report_screenshot.png"))
        # The report keeps each result as an embedded data URI; load every image in the page's
        # own context and count the ones the browser cannot decode.
        result = browser.execute_async_script(
            """
            const done = arguments[arguments.length - 1];
            const uris = [];
            const data = window.results || {};
            for (const [k, r] of Object.entries(data)) {
              if (r.mime_type && r.mime_type.startsWith('image/')) uris.push([k, r.data_uri]);
            }
            let pending = uris.length, broken = [];
            if (!pending) { done({n: 0, broken}); return; }
            for (const [k, uri] of uris) {
              const img = new Image();
              img.onload = () => { if (img.naturalWidth === 0) broken.push(k);
                                   if (--pending === 0) done({n: uris.length, broken}); };
              img.onerror = () => { broken.push(k); if (--pending === 0) done({n: uris.length, broken}); };
              img.src = uri;
            }
            """
        )
    finally:
        browser.quit()
    assert result["n"] > 0, "no figure found in the report"
    assert result["broken"] == [], f"broken images: {result['broken']}"
