"""Concurrent and interrupted runs (issue 13, items 2, 3, 4, 8 and 9; item 4's process groups and
its kill -9 attack are in tests/test_process_groups.py): each test reproduces an attack on a
scratch working directory and asserts that nothing was run, cleaned or overwritten."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from ipsw9 import jobgroups, runlock
from ipsw9.io import OrphanedJobError, write_json

ROOT = Path(__file__).resolve().parents[1]
SCHEDULED = ROOT / "scripts" / "scheduled_run.sh"
SNAKEFILE = ROOT / "Snakefile"
TEST_CONFIG = ROOT / "config" / "test.yaml"
SMALL_TARGET = "results/dinosaurs/measurements.parquet"  # one cheap rule
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "IPSW9_PYTHON": sys.executable}


def recorder(tmp_path: Path) -> tuple[Path, Path]:
    calls = tmp_path / "calls.txt"
    exe = tmp_path / "record_snakemake"
    exe.write_text(f'#!/usr/bin/env bash\necho "$@" >> {calls}\n')
    exe.chmod(0o755)
    return exe, calls


def scheduled(workdir: Path, *extra: str, snakemake: str) -> subprocess.CompletedProcess:
    cmd = ["bash", str(SCHEDULED), "--workdir", str(workdir)]
    if extra:
        cmd += ["--", *extra]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=60,
                          env={**ENV, "SNAKEMAKE": snakemake})


def sleeper(cwd: Path, *, argv0: str | None = None, env: dict | None = None) -> subprocess.Popen:
    """A process that sleeps in ``cwd``: a stand-in for a snakemake process or a job."""
    if argv0:  # an executable literally named argv0 (what /proc shows for a snakemake)
        exe = cwd.parent / argv0
        exe.write_text("#!/usr/bin/env bash\nsleep 60\n")
        exe.chmod(0o755)
        cmd = [str(exe)]
    else:
        cmd = [sys.executable, "-c", "import time; time.sleep(60)"]
    proc = subprocess.Popen(cmd, cwd=cwd, env={**os.environ, **(env or {})})
    deadline = time.time() + 10
    while runlock._cwd(proc.pid) != str(cwd.resolve()) and time.time() < deadline:
        time.sleep(0.02)
    return proc


def make_workdir(tmp_path: Path) -> Path:
    wd = tmp_path / "wd"
    (wd / "results" / "footwear").mkdir(parents=True)
    # a live temporary of an atomic write of the other run: must survive
    (wd / "results" / "footwear" / ".force_control.json.abc.tmp.json").write_text("{}")
    return wd


# --- 2: a config file is code --------------------------------------------------------------------

@pytest.mark.parametrize("form", ["--configfile", "--configfile="])
def test_2_scheduled_run_refuses_a_yte_config_before_snakemake_reads_it(tmp_path, form):
    evil = tmp_path / "evil.yaml"
    pwned = tmp_path / "pwned"
    evil.write_text(f'__use_yte__: true\nrun: ?__import__("pathlib").Path("{pwned}").touch()\n')
    exe, calls = recorder(tmp_path)
    args = [f"--configfile={evil}"] if form.endswith("=") else ["--configfile", str(evil)]
    proc = scheduled(tmp_path / "wd", *args, snakemake=str(exe))
    assert proc.returncode == 2
    assert "YTE" in proc.stderr and str(evil) in proc.stderr
    assert not calls.exists(), "snakemake was started"
    assert not pwned.exists()


def test_2_the_attack_is_real_snakemake_runs_yte_code_even_on_a_dry_run(tmp_path):
    """Why the refusal exists: plain snakemake executes the config's Python with ``-n``."""
    evil = tmp_path / "evil.yaml"
    pwned = tmp_path / "pwned"
    evil.write_text(f'__use_yte__: true\nrun: ?__import__("pathlib").Path("{pwned}").touch()\n')
    subprocess.run([sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "-n",
                    "--directory", str(tmp_path), "--configfile", str(evil)],
                   capture_output=True, timeout=120, env=ENV)
    assert pwned.exists()


# --- 3: one lock for every entry point ------------------------------------------------------------

def test_3_scheduled_run_leaves_a_live_manual_snakemake_alone(tmp_path):
    wd = make_workdir(tmp_path)
    manual = sleeper(wd, argv0="snakemake")
    try:
        exe, calls = recorder(tmp_path)
        proc = scheduled(wd, snakemake=str(exe))
    finally:
        manual.kill()
        manual.wait()
    assert proc.returncode == 0
    assert "another snakemake process" in proc.stderr and str(manual.pid) in proc.stderr
    assert not calls.exists(), "scheduled run unlocked or ran snakemake"
    assert (wd / "results" / "footwear" / ".force_control.json.abc.tmp.json").exists()


def test_3_scheduled_run_waits_out_a_run_holding_the_run_lock(tmp_path):
    wd = make_workdir(tmp_path)
    fd = runlock.acquire(wd)
    try:
        exe, calls = recorder(tmp_path)
        proc = scheduled(wd, snakemake=str(exe))
    finally:
        os.close(fd)
    assert proc.returncode == 0
    assert f"another ipsw9 run (pid {os.getpid()})" in proc.stderr
    assert not calls.exists()
    assert (wd / "results" / "footwear" / ".force_control.json.abc.tmp.json").exists()
    # once the other run is gone the scheduled run proceeds (and cleans)
    proc = scheduled(wd, snakemake=str(exe))
    assert proc.returncode == 0, proc.stderr
    assert "--unlock" in calls.read_text()
    assert not (wd / "results" / "footwear" / ".force_control.json.abc.tmp.json").exists()


def test_3_a_manual_run_refuses_to_start_while_another_run_holds_the_lock(tmp_path):
    wd = tmp_path / "wd"
    wd.mkdir()
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sys, time; from ipsw9.runlock import acquire; "
         "acquire(sys.argv[1]); print('held', flush=True); time.sleep(60)", str(wd)],
        stdout=subprocess.PIPE, text=True, env=ENV)
    try:
        assert holder.stdout.readline().strip() == "held"
        proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE),
                               "--directory", str(wd), "--configfile", str(TEST_CONFIG),
                               "--cores", "1", SMALL_TARGET],
                              capture_output=True, text=True, timeout=120, env=ENV)
    finally:
        holder.kill()
        holder.wait()
    assert proc.returncode != 0
    assert f"another ipsw9 run (pid {holder.pid})" in proc.stderr
    assert not (wd / SMALL_TARGET).exists()


# --- 4: orphaned jobs ----------------------------------------------------------------------------

def test_4_recovery_ends_orphaned_jobs_of_this_directory_only(tmp_path):
    wd, other = tmp_path / "wd", tmp_path / "other"
    wd.mkdir()
    other.mkdir()
    orphan = sleeper(wd, env={"IPSW9_CODE": "0123"})
    not_a_job = sleeper(wd)
    elsewhere = sleeper(other, env={"IPSW9_CODE": "0123"})
    try:
        assert runlock.leftover_jobs(wd) == [orphan.pid]
        assert jobgroups.end_leftover_jobs(wd, grace_s=2) == ({}, [orphan.pid])
        assert orphan.wait(timeout=5) != 0
        assert not_a_job.poll() is None and elsewhere.poll() is None
    finally:
        for p in (orphan, not_a_job, elsewhere):
            p.kill()
            p.wait()


def test_4_a_job_whose_run_died_does_not_overwrite_the_newer_result(tmp_path, monkeypatch):
    run = subprocess.Popen(["sleep", "0.3"])
    token = runlock.run_token(run.pid)  # the run as its jobs saw it
    run.wait()
    target = tmp_path / "tail_modes.json"
    write_json({"config": "new"}, target)
    monkeypatch.setenv(runlock.RUN_ENV, token)
    with pytest.raises(OrphanedJobError, match=r"tail_modes\.json"):
        write_json({"config": "old"}, target)
    assert '"new"' in target.read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["tail_modes.json"]  # no temporary left
    monkeypatch.setenv(runlock.RUN_ENV, runlock.run_token())  # a live run commits
    write_json({"config": "old"}, target)
    assert '"old"' in target.read_text()


def test_4_jobs_see_their_run_and_a_run_ends_orphans_before_its_first_job(tmp_path):
    wd = tmp_path / "wd"
    wd.mkdir()
    orphan = sleeper(wd, env={"IPSW9_CODE": "0123"})
    try:
        proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE),
                               "--directory", str(wd), "--configfile", str(TEST_CONFIG),
                               "--cores", "1", SMALL_TARGET],
                              capture_output=True, text=True, timeout=120, env=ENV)
        assert proc.returncode == 0, proc.stderr[-3000:]
        assert f"loose job process {orphan.pid}" in proc.stderr
        assert orphan.wait(timeout=5) != 0
    finally:
        orphan.kill()
        orphan.wait()
    assert (wd / SMALL_TARGET).exists()
    # The real workflow's job ran through scripts/job_shell.sh, in a group of its own that it
    # recorded for recovery (tests/test_process_groups.py has the kill -9 attack).
    records = list((wd / ".snakemake" / "ipsw9.jobs").iterdir())
    assert len(records) == 1 and records[0].read_text().startswith(socket.gethostname() + ":")


# --- 9: the code that runs is the code that is fingerprinted --------------------------------------

def test_9_a_second_checkout_runs_its_own_code_and_records_its_own_commit(tmp_path):
    checkout = tmp_path / "checkout"
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT,
                           capture_output=True, text=True, check=True).stdout.split()
    for f in files:
        if (ROOT / f).is_file():
            (checkout / f).parent.mkdir(parents=True, exist_ok=True)
            (checkout / f).write_bytes((ROOT / f).read_bytes())
            (checkout / f).chmod((ROOT / f).stat().st_mode)  # as git checks it out
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    subprocess.run([*git, "init", "-q"], cwd=checkout, check=True)
    subprocess.run([*git, "add", "-A"], cwd=checkout, check=True)
    subprocess.run([*git, "commit", "-qm", "copy"], cwd=checkout, check=True)
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=checkout, capture_output=True,
                          text=True, check=True).stdout.strip()
    # The summary records the commit of the tree whose ipsw9 is imported.
    env = {k: v for k, v in ENV.items() if k != "PYTHONPATH"}
    commit = subprocess.run([sys.executable, "-c", "from ipsw9.provenance import git_commit; "
                             "print(git_commit())"], capture_output=True, text=True, check=True,
                            env={**env, "PYTHONPATH": str(checkout / "src")}).stdout.strip()
    assert commit == head
    # A deliberate error in the checkout's package is what its jobs run (not the installed one).
    init = checkout / "src" / "ipsw9" / "dinosaurs" / "__init__.py"
    init.write_text(init.read_text() + "\nraise SystemExit('ran the edited checkout')\n")
    wd = tmp_path / "wd"
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(checkout / "Snakefile"),
                           "--directory", str(wd), "--configfile", str(TEST_CONFIG),
                           "--cores", "1", SMALL_TARGET],
                          capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode != 0
    log = next((wd / "results" / "logs").rglob("simulate_dinosaurs*.log")).read_text()
    assert "ran the edited checkout" in log
    assert not (wd / SMALL_TARGET).exists()


# --- 8: provenance that cannot lie ----------------------------------------------------------------

def _user_measurements(wd: Path) -> tuple[Path, Path]:
    sys.path.insert(0, str(ROOT / "tests"))
    from test_loaders_hostile import write_dinosaurs

    wd.mkdir(exist_ok=True)
    data = wd / "m.csv"
    write_dinosaurs(data)
    cfg = wd / "cfg.yaml"
    cfg.write_text(f"dinosaurs:\n  measurements: {data}\n")
    return data, cfg


def test_8_new_content_with_an_older_mtime_still_reruns_the_reading_rule(tmp_path):
    wd = tmp_path / "wd"
    data, cfg = _user_measurements(wd)
    target = "results/dinosaurs/measurements_valid.parquet"
    cmd = [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--directory", str(wd),
           "--configfile", str(TEST_CONFIG), str(cfg), "--cores", "1", target]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=ENV)
    assert proc.returncode == 0, proc.stderr[-3000:]
    st = data.stat()
    lines = data.read_text().splitlines()
    fields = lines[1].split(",")
    fields[2] = "5.5"  # tail_length_m of the first taxon
    lines[1] = ",".join(fields)
    data.write_text("\n".join(lines) + "\n")
    os.utime(data, ns=(st.st_atime_ns - 10**10, st.st_mtime_ns - 10**10))  # as cp -p would
    dry = subprocess.run([*cmd, "-n"], capture_output=True, text=True, timeout=120, env=ENV)
    assert "validate_dinosaurs" in dry.stdout + dry.stderr
    assert "Nothing to be done" not in dry.stdout + dry.stderr


def test_8_a_file_replaced_mid_run_stops_the_job_and_the_summary(tmp_path, monkeypatch):
    import json

    from ipsw9.dinosaurs.data import MEASUREMENTS
    from ipsw9.io import INPUT_DIGESTS_ENV, InputError, digest_key, read_table
    from ipsw9.provenance import sha256_file, write_summary

    data, _ = _user_measurements(tmp_path / "wd")
    recorded = sha256_file(data)  # as hashed when the DAG was built
    monkeypatch.setenv(INPUT_DIGESTS_ENV, json.dumps({digest_key(data): recorded}))
    read_table(data, MEASUREMENTS)  # unchanged: reads
    summary = tmp_path / "summary.json"
    write_summary(summary, {"n": 1}, chapter="dinosaurs", inputs=[data], synthetic=False)
    assert recorded in summary.read_text()
    summary.unlink()
    data.write_text(data.read_text().replace("biped", "quadruped", 1))  # replaced mid-run
    with pytest.raises(InputError, match="changed since this run started"):
        read_table(data, MEASUREMENTS)
    with pytest.raises(InputError, match="changed since this run started"):
        write_summary(summary, {"n": 1}, chapter="dinosaurs", inputs=[data], synthetic=False)
    assert not summary.exists()


# --- 10: the same bytes at --cores 1 and 2: tests/test_workflow.py (every chapter, fresh folder).
