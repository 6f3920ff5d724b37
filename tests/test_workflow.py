"""The Snakemake workflow end to end on config/test.yaml, reruns, and config validation at parse.

One session-scoped run of the whole test configuration in a temporary working directory; the
other tests reuse it with dry runs (``-n``), which list the jobs Snakemake would run.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from ipsw9.config import validate_config

ROOT = Path(__file__).resolve().parents[1]
TEST_CONFIG = ROOT / "config" / "test.yaml"
CHAPTERS = ["dinosaurs", "footwear", "seismic", "equity", "reservoir"]
LANDED = [c for c in CHAPTERS if (ROOT / "workflow" / "rules" / f"{c}.smk").exists()]
PIPELINE_RULES = {"report", "all", "pipeline_benchmarks", "claims_ledger"}
RULE_RE = re.compile(r"^\s*(?:local)?rule (\w+):", re.MULTILINE)


def chapter_rules(chapter: str) -> set[str]:
    return set(RULE_RE.findall((ROOT / "workflow" / "rules" / f"{chapter}.smk").read_text()))


def planned_jobs(proc: subprocess.CompletedProcess) -> list[str]:
    """Rule names of the jobs a dry run plans (one 'rule X:' block per job)."""
    return RULE_RE.findall(proc.stdout + proc.stderr)


@pytest.mark.slow
def test_pipeline_completes_and_every_summary_parses(test_run):
    assert LANDED, "no chapter has landed"
    for chapter in LANDED:
        summary = json.loads((test_run / "results" / chapter / "summary.json").read_text())
        assert summary["chapter"] == chapter
        assert summary["headline"], f"{chapter}: empty headline"
        assert summary["data"] in ("synthetic", "real")
        prov = summary["provenance"]
        assert set(prov) >= {"inputs", "config", "packages", "git_commit"}
        assert all(re.fullmatch(r"[0-9a-f]{64}", h) for h in prov["inputs"].values())
    report = (test_run / "results" / "report.html").read_text()
    assert report.lstrip().lower().startswith("<!doctype html") or "<html" in report[:2000].lower()
    # Every step logs and benchmarks under results/.
    assert any((test_run / "results" / "logs").rglob("*.log"))
    assert any((test_run / "results" / "benchmarks").rglob("*.tsv"))


@pytest.mark.slow
def test_second_run_does_nothing(smk, test_run):
    start = time.perf_counter()
    proc = smk(test_run, "--configfile", str(TEST_CONFIG), "--cores", "2")
    elapsed = time.perf_counter() - start
    assert "Nothing to be done" in proc.stdout + proc.stderr
    # The rerun-speed goal (< 5 s) is measured in benchmarks/workflow_rerun.py; this only guards
    # against a DAG that rebuilds on every call.
    assert elapsed < 60


@pytest.mark.slow
@pytest.mark.parametrize("chapter", LANDED)
def test_changed_input_reruns_only_that_chapter(smk, test_run, chapter):
    summary = smk(test_run, "--configfile", str(TEST_CONFIG), "--summary").stdout
    rows = [line.split("\t") for line in summary.splitlines()[1:] if "\t" in line]
    generators = {r for r in chapter_rules(chapter) if r.startswith("simulate_")}
    generated = [r[0] for r in rows if len(r) > 2 and r[2] in generators]
    assert generated, f"{chapter} has no generator rule (simulate_*) with outputs"
    # Snakemake skips inputs that are newer but byte-identical (it keeps checksums), so change
    # the content, not only the time; restore bytes and times afterwards.
    saved = {f: ((test_run / f).read_bytes(), (test_run / f).stat()) for f in generated}
    future = time.time() + 60
    try:
        for f in generated:
            (test_run / f).write_bytes(saved[f][0] + b"\0")
            os.utime(test_run / f, (future, future))
        jobs = planned_jobs(smk(test_run, "--configfile", str(TEST_CONFIG), "-n"))
    finally:
        for f, (data, st) in saved.items():
            (test_run / f).write_bytes(data)
            os.utime(test_run / f, ns=(st.st_atime_ns, st.st_mtime_ns))
    allowed = chapter_rules(chapter) | PIPELINE_RULES | {f"overview_{chapter}"}
    assert jobs, "changing an input planned no job"
    assert set(jobs) <= allowed, f"jobs outside {chapter}: {set(jobs) - allowed}"
    assert set(jobs) & chapter_rules(chapter)


def _deep_merge(base: dict, override: dict) -> dict:
    """Snakemake's merge of config files: nested mappings are merged key by key."""
    out = dict(base)
    for k, v in (override or {}).items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _first_seed_path(section: dict, prefix: tuple[str, ...] = ()) -> tuple[str, ...] | None:
    """Dotted path of the first integer ``seed`` key in a config section (depth first)."""
    for key, value in section.items():
        if key == "seed" and isinstance(value, int) and not isinstance(value, bool):
            return (*prefix, key)
        if isinstance(value, dict) and (found := _first_seed_path(value, (*prefix, key))):
            return found
    return None


@pytest.mark.slow
@pytest.mark.parametrize("chapter", LANDED)
def test_changed_config_value_reruns_only_that_chapter(smk, test_run, chapter, tmp_path):
    merged = _deep_merge(yaml.safe_load((ROOT / "config" / "config.yaml").read_text()),
                         yaml.safe_load(TEST_CONFIG.read_text()))
    validate_config(merged, ROOT / "workflow" / "schemas")  # fills the schema defaults
    cfg = yaml.safe_load(TEST_CONFIG.read_text())
    path = _first_seed_path(merged[chapter])
    assert path is not None, f"{chapter} config has no seed to change"
    node_src = merged[chapter]
    for p in path[:-1]:
        node_src = node_src[p]
    node = cfg.setdefault(chapter, {})
    for p in path[:-1]:
        node = node.setdefault(p, {})
    node[path[-1]] = node_src[path[-1]] + 1
    changed = tmp_path / "changed.yaml"
    changed.write_text(yaml.safe_dump(cfg))
    jobs = planned_jobs(smk(test_run, "--configfile", str(changed), "-n"))
    allowed = chapter_rules(chapter) | PIPELINE_RULES | {f"overview_{chapter}"}
    assert set(jobs) & chapter_rules(chapter), f"changing {path} reran nothing"
    assert set(jobs) <= allowed, f"jobs outside {chapter}: {set(jobs) - allowed}"


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ({"dinosuars": {}}, r"config key 'dinosuars': unknown key"),
        ({"dinosaurs": {"measurements": "/no/such/file.csv"}},
         r"config key 'dinosaurs.measurements': input file '/no/such/file.csv' does not exist"),
    ],
)
def test_bad_config_stops_before_any_job(smk, tmp_path, override, expected):
    if "dinosaurs" not in LANDED and "dinosaurs" in override:
        pytest.skip("dinosaurs chapter has not landed")
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(override))
    proc = smk(tmp_path / "wd", "--configfile", str(bad), "-n", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert re.search(expected, out), out[-3000:]
    assert "Building DAG" not in out
    assert not (tmp_path / "wd" / "results").exists()
