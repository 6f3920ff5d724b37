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
PIPELINE_RULES = {"report", "all", "pipeline_benchmarks", "claims_ledger"}
RULE_RE = re.compile(r"^\s*(?:local)?rule (\w+):", re.MULTILINE)


def chapter_rules(chapter: str) -> set[str]:
    return set(RULE_RE.findall((ROOT / "workflow" / "rules" / f"{chapter}.smk").read_text()))


def planned_jobs(proc: subprocess.CompletedProcess) -> list[str]:
    """Rule names of the jobs a dry run plans (one 'rule X:' block per job)."""
    return RULE_RE.findall(proc.stdout + proc.stderr)


@pytest.mark.slow
def test_pipeline_completes_and_every_summary_parses(test_run):
    for chapter in CHAPTERS:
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


def _report_texts(text: str, depth: int = 0):
    """The report's text and, recursively, every text page embedded in it as a data: URL."""
    import base64

    yield text
    if depth < 3:
        for m in re.finditer(r"data:(?:text/[a-z]+|application/json|image/svg\+xml)[^,\"]*?"
                             r";base64,([A-Za-z0-9+/=]+)", text):
            yield from _report_texts(base64.b64decode(m.group(1)).decode("utf-8", "replace"),
                                     depth + 1)


def test_report_holds_no_local_absolute_path(test_run):
    """No path of this machine (working directory, checkout, home, temp folders) in any page of
    the report, embedded pages included: commands name "$IPSW9_ROOT", inputs are relative to the
    working directory."""
    import tempfile

    texts = list(_report_texts((test_run / "results" / "report.html").read_text()))
    assert len(texts) > 10  # the overview pages, the ledger, the explorers
    local = {str(test_run), str(test_run.resolve()), str(ROOT), str(Path.home()) + "/",
             tempfile.gettempdir() + "/"}
    pattern = re.compile(r"(?<![A-Za-z0-9+])/(?:home|root|tmp|work|Users)/[^\s\"'<]*")
    for text in texts:
        assert not [p for p in local if p in text], [p for p in local if p in text]
        assert not pattern.findall(text), pattern.findall(text)[:5]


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
def test_console_script_and_python_m_plan_the_same_jobs(test_run):
    """The interpreter's spelling is not part of any rule's params (issue 11): after a run
    made with ``python -m snakemake``, the ``snakemake`` console script has nothing to do."""
    import sys

    script = Path(sys.executable).parent / "snakemake"
    proc = subprocess.run([str(script), "-s", str(ROOT / "Snakefile"), "--directory",
                           str(test_run), "--configfile", str(TEST_CONFIG), "-n"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr, planned_jobs(proc)


def _checkout_copy(dest: Path) -> Path:
    """The tracked files of this checkout (as they are now) copied to ``dest``."""
    import shutil

    listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                            check=True).stdout.decode().split("\0")
    for rel in filter(None, listed):
        if (ROOT / rel).is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, dest / rel)
    return dest


@pytest.mark.slow
def test_editing_code_reruns_exactly_the_rules_whose_scripts_import_it(test_run, tmp_path):
    """Rule 5 of CONTRIBUTING: the rerun digest is a script's import closure.  In a copy of the
    checkout, editing the reservoir's drawing code reruns its figures (and the report), not the
    leave-one-well-out evaluations; editing nothing reruns nothing."""
    import sys

    copy = _checkout_copy(tmp_path / "checkout")

    def planned() -> list[str]:
        proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "-s",
                               str(copy / "Snakefile"), "--directory", str(test_run),
                               "--configfile", str(TEST_CONFIG)],
                              capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, proc.stderr[-3000:]
        return planned_jobs(proc)

    assert planned() == []  # the moved checkout runs the same code: nothing to do
    figures = copy / "src" / "ipsw9" / "reservoir" / "figures.py"
    figures.write_text(figures.read_text() + "\n# a comment changes the digest\n")
    jobs = set(planned())
    assert "figures_reservoir" in jobs, jobs
    assert not [j for j in jobs if "evaluate" in j or "simulate" in j], jobs
    assert not [j for j in jobs if j.endswith(("_dinosaurs", "_footwear", "_seismic",
                                               "_equity"))], jobs


@pytest.mark.slow
def test_every_table_is_byte_identical_on_one_core(smk, test_run, tmp_path):
    """#13.10: every chapter's computations up to its claims ledger, run one job at a time in a
    fresh folder, give the same bytes as the session's two-core run, where scattered jobs
    (transform, peak and surrogate tiles, reservoir's per-method evaluations, equity's
    walk-forward models) ran side by side: every Parquet table, array and JSON result, timing
    files aside.  This is also the run-to-run determinism check (two fresh runs, same bytes)."""
    wd = tmp_path / "one_core"
    smk(wd, "--configfile", str(TEST_CONFIG), "--cores", "1",
        *[f"results/{c}/claims.parquet" for c in CHAPTERS])
    made = [f for f in (wd / "results").rglob("*")
            if f.suffix in {".parquet", ".npy", ".json"}
            and "timing" not in str(f.relative_to(wd / "results"))
            and not {"logs", "benchmarks"} & set(f.relative_to(wd / "results").parts)]
    assert {f.relative_to(wd / "results").parts[0] for f in made} == set(CHAPTERS)
    assert len(made) > 100
    differ = [str(f.relative_to(wd)) for f in made
              if f.read_bytes() != (test_run / f.relative_to(wd)).read_bytes()]
    assert differ == []


def test_workflow_usable_as_a_module(tmp_path):
    """Another Snakefile imports ipsw9 as a Snakemake module: schemas, datasets and scripts are
    found relative to this workflow, not the importer."""
    import sys

    (tmp_path / "Snakefile").write_text(
        f'configfile: "{TEST_CONFIG}"\n\n'
        f'module ipsw9:\n    snakefile: "{ROOT / "Snakefile"}"\n    config: config\n\n'
        "use rule * from ipsw9 as ipsw9_*\n")
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--directory", str(tmp_path),
                           "-s", str(tmp_path / "Snakefile"), "ipsw9_dinosaurs"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = planned_jobs(proc)
    assert "ipsw9_simulate_dinosaurs" in jobs and "ipsw9_summary_dinosaurs" in jobs


def test_named_run_writes_under_its_own_folder(smk, tmp_path):
    proc = smk(tmp_path, "-n", "dinosaurs", "--configfile", str(TEST_CONFIG), "--config",
               "run=mine")
    outputs = re.findall(r"output: (\S+)", proc.stdout + proc.stderr)
    assert outputs and all(o.rstrip(",").startswith("results/mine/") for o in outputs), outputs


@pytest.mark.slow
@pytest.mark.parametrize("chapter", CHAPTERS)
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
@pytest.mark.parametrize("chapter", CHAPTERS)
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
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(override))
    proc = smk(tmp_path / "wd", "--configfile", str(bad), "-n", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert re.search(expected, out), out[-3000:]
    assert "Building DAG" not in out
    assert not (tmp_path / "wd" / "results").exists()


def test_reservoir_table_without_coordinates_skips_local_layer_before_any_job(smk, tmp_path):
    """Issue 11, item 8: the documented columns only (no x_m, y_m) must not crash late."""
    table = tmp_path / "wells.csv"
    table.write_text("well,time_ms,velocity,a1\n" + "".join(
        f"w{w},{t},{2000 + t},{0.1 * t}\n" for w in range(3) for t in range(12)))
    cfg = tmp_path / "user.yaml"
    cfg.write_text(yaml.safe_dump({"run": "user", "reservoir": {
        "attributes": str(table), "target": "velocity"}}))
    proc = smk(tmp_path, "-n", "reservoir", "--configfile", str(cfg))
    out = proc.stdout + proc.stderr
    assert "local_layer skipped: wells.csv lacks the well coordinate column(s) x_m, y_m" in out
    assert "local_layer_predictions" not in out
    assert "mlr_predictions" in out
