"""Issue 13, item 4: every job runs in a process group of its own (scripts/job_shell.sh), and
recovery ends the groups a killed run left before any new job starts (ipsw9.jobgroups).

The attack of the issue is reproduced on a tiny workflow that includes the real
``workflow/rules/runlock.smk`` (its one job sleeps, starts a grandchild and writes its config
value through ``ipsw9.io``), so it costs seconds, not a pipeline run."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from ipsw9 import jobgroups, runlock

ROOT = Path(__file__).resolve().parents[1]
JOB_SHELL = ROOT / "scripts" / "job_shell.sh"
SCHEDULED = ROOT / "scripts" / "scheduled_run.sh"
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "IPSW9_PYTHON": sys.executable}

# The job: note that it started, start a grandchild (what a per-process kill would miss), sleep,
# then write its config value atomically (ipsw9.io.write_json, with the commit guard).
JOB = """\
import pathlib, subprocess, sys, time
from ipsw9.io import write_json
out, value, delay = sys.argv[1], sys.argv[2], float(sys.argv[3])
child = subprocess.Popen(["sleep", "60"])
pathlib.Path("started").write_text(f"{value} {child.pid}")
time.sleep(delay)
write_json({"config": value}, out)
child.kill()
"""

SNAKEFILE = """\
import os, sys
from pathlib import Path

IPSW9_ROOT = {root!r}
sys.path.insert(0, os.path.join(IPSW9_ROOT, "src"))


include: os.path.join(IPSW9_ROOT, "workflow", "rules", "runlock.smk")


rule tail_modes:
    output:
        "results/tail_modes.json",
    params:
        value=config["value"],
        delay=config["delay"],
    shell:
        "{python} job.py {{output}} {{params.value}} {{params.delay}}"
"""


def tiny_workflow(tmp_path: Path) -> tuple[Path, Path]:
    wd = tmp_path / "wd"
    wd.mkdir()
    (wd / "job.py").write_text(JOB)
    snakefile = tmp_path / "Snakefile"
    snakefile.write_text(SNAKEFILE.format(root=str(ROOT), python=sys.executable))
    return wd, snakefile


def snakemake(snakefile: Path, wd: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "snakemake", "-s", str(snakefile), "--directory", str(wd),
            "--cores", "1", *args]


def wait_for(predicate, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def group_members(pgid: int) -> list[int]:
    return jobgroups._process_groups().get(pgid, [])


def recorded_groups(wd: Path) -> list[int]:
    return sorted(jobgroups._records(wd))


def start_job(wd: Path, command: str, run: str = "") -> subprocess.Popen:
    """Start ``command`` the way Snakemake starts a job (``Popen(shell=True)`` with the
    workflow's shell executable); return the job's shell."""
    env = {**ENV, runlock.RUN_ENV: run}
    (wd / ".snakemake").mkdir(parents=True, exist_ok=True)
    return subprocess.Popen(command, shell=True, executable=str(JOB_SHELL), cwd=wd, env=env)


def dead_run_token() -> str:
    run = subprocess.Popen(["sleep", "0"])
    token = runlock.run_token(run.pid)
    run.wait()
    return token


def test_4_a_job_gets_its_own_recorded_process_group_and_recovery_ends_all_of_it(tmp_path):
    wd = tmp_path / "wd"
    wd.mkdir()
    token = dead_run_token()
    job = start_job(wd, "sleep 60 & echo $! > child; wait", run=token)
    try:
        wait_for(lambda: (wd / "child").exists() and (wd / "child").read_text().strip())
        child = int((wd / "child").read_text())
        # its own group and session, led by the job's shell, not ours
        assert os.getpgid(job.pid) == job.pid == os.getsid(job.pid) != os.getpgrp()
        assert os.getpgid(child) == job.pid
        record = wd / ".snakemake" / "ipsw9.jobs" / f"{socket.gethostname()}.{job.pid}"
        run, mark = record.read_text().splitlines()
        assert run == token and mark.startswith(f"{job.pid}:")
        assert f"IPSW9_JOB_GROUP={mark}".encode() in Path(f"/proc/{child}/environ").read_bytes()
        assert jobgroups.job_groups(wd) == {job.pid: sorted([job.pid, child])}
        groups, loose = jobgroups.end_leftover_jobs(wd, grace_s=2)
        assert groups == {job.pid: sorted([job.pid, child])} and loose == []
        assert job.wait(timeout=5) != 0
        assert group_members(job.pid) == []  # the grandchild too
        assert not record.exists()
        line = jobgroups.recovery_line(wd, groups, loose)
        assert f"process group {job.pid} (2 processes)" in line and str(wd.resolve()) in line
    finally:
        with_kill(job)


@contextmanager
def reaped(run: subprocess.Popen, wd: Path) -> Iterator[subprocess.Popen]:
    """Yield ``run`` (a Snakemake of the tiny workflow in ``wd``); afterwards, whatever happened,
    kill it and every job group it recorded that still has members."""
    try:
        yield run
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
        for pgid in recorded_groups(wd):
            if group_members(pgid):
                os.killpg(pgid, signal.SIGKILL)


def with_kill(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def test_4_a_record_never_names_an_unrelated_group(tmp_path):
    """A stale record whose id now belongs to a group that job_shell.sh did not start (no
    IPSW9_JOB_GROUP mark), or our own group, is dropped and that group left alone; so is a live
    job of another workdir, even when its record was copied here (cp -a of a workdir)."""
    wd, other = tmp_path / "wd", tmp_path / "other"
    wd.mkdir()
    other.mkdir()
    stranger = subprocess.Popen(["sleep", "60"], start_new_session=True)
    elsewhere = start_job(other, "sleep 60")
    records = wd / ".snakemake" / "ipsw9.jobs"
    records.mkdir(parents=True)
    host = socket.gethostname()
    for pgid in (stranger.pid, os.getpgrp()):
        (records / f"{host}.{pgid}").write_text("\n")
    try:
        wait_for(lambda: elsewhere.pid in recorded_groups(other))
        copied = other / ".snakemake" / "ipsw9.jobs" / f"{host}.{elsewhere.pid}"
        (records / copied.name).write_text(copied.read_text())
        assert jobgroups.end_leftover_jobs(wd, grace_s=1) == ({}, [])
        assert list(records.iterdir()) == []
        assert stranger.poll() is None and elsewhere.poll() is None
    finally:
        stranger.kill()
        stranger.wait()
        with_kill(elsewhere)


def test_4_an_orphan_of_a_killed_run_is_ended_and_cannot_overwrite_the_newer_result(tmp_path):
    """The attack: kill -9 Snakemake while a long job runs, change the config, recover."""
    wd, snakefile = tiny_workflow(tmp_path)
    out = wd / "results" / "tail_modes.json"
    old = subprocess.Popen(snakemake(snakefile, wd, "--config", "value=old", "delay=60"),
                           env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with reaped(old, wd):
        wait_for(lambda: (wd / "started").exists() and " " in (wd / "started").read_text())
        [pgid] = recorded_groups(wd)
        grandchild = int((wd / "started").read_text().split()[1])
        os.kill(old.pid, signal.SIGKILL)
        old.wait()
        time.sleep(0.2)
        assert grandchild in group_members(pgid), "the orphan should outlive its Snakemake"

        subprocess.run(snakemake(snakefile, wd, "--unlock", "--config", "value=new", "delay=0"),
                       env=ENV, check=True,
                       capture_output=True, timeout=120)
        new = subprocess.run(snakemake(snakefile, wd, "--config", "value=new", "delay=0",
                                       "--rerun-incomplete"),
                             env=ENV, capture_output=True, text=True, timeout=120)
        assert new.returncode == 0, new.stderr[-3000:]
        lines = [ln for ln in new.stderr.splitlines() if "ended jobs left running" in ln]
        assert len(lines) == 1 and f"process group {pgid} (" in lines[0]
        # said before any job of the new run started
        assert new.stderr.index(lines[0]) < new.stderr.index("rule tail_modes")
        assert group_members(pgid) == []  # nothing of the old job is left to write
        assert json.loads(out.read_text()) == {"config": "new"}
        assert (wd / "started").read_text().startswith("new")


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGHUP])
def test_4_ctrl_c_or_a_hang_up_still_reaches_the_jobs_of_the_run(tmp_path, sig):
    """The jobs left the terminal's process group; Snakemake passes a Ctrl-C (SIGINT) or a
    hang-up (SIGHUP, the terminal closed) on to them, so none is left running.

    Snakemake starts with both signals at their defaults, as from a terminal, whatever this
    test inherited: under ``nohup`` (SIGHUP ignored) or as a background job of a shell without
    job control (SIGINT ignored) the signals would otherwise never reach it."""
    wd, snakefile = tiny_workflow(tmp_path)

    def as_from_a_terminal() -> None:
        for s in (signal.SIGINT, signal.SIGHUP):
            signal.signal(s, signal.SIG_DFL)

    run = subprocess.Popen(snakemake(snakefile, wd, "--config", "value=old", "delay=60"),
                           env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                           preexec_fn=as_from_a_terminal)
    with reaped(run, wd):
        wait_for(lambda: (wd / "started").exists() and " " in (wd / "started").read_text())
        [pgid] = recorded_groups(wd)
        run.send_signal(sig)
        run.communicate(timeout=30)
        assert run.returncode != 0
        wait_for(lambda: not group_members(pgid), timeout=10)
        assert not (wd / "results" / "tail_modes.json").exists()


def test_4_scheduled_run_ends_leftover_groups_before_snakemake_and_logs_one_line(tmp_path):
    wd = tmp_path / "wd"
    wd.mkdir()
    orphan = start_job(wd, "sleep 60", run=dead_run_token())
    fake = tmp_path / "fake_snakemake"
    calls = tmp_path / "calls.txt"
    # records, for each call, whether the orphan's group still had a member at that moment
    alive = (f"import sys; from ipsw9.jobgroups import _process_groups; "
             f"sys.exit(0 if _process_groups().get({orphan.pid}) else 1)")
    fake.write_text(f"#!/usr/bin/env bash\n"
                    f"if {sys.executable} -c '{alive}'; then s=alive; else s=gone; fi\n"
                    f'echo "$s $*" >> {calls}\n')
    fake.chmod(0o755)
    try:
        wait_for(lambda: orphan.pid in recorded_groups(wd))
        proc = subprocess.run(["bash", str(SCHEDULED), "--workdir", str(wd)], capture_output=True,
                              text=True, timeout=60, env={**ENV, "SNAKEMAKE": str(fake)})
        assert proc.returncode == 0, proc.stderr
        assert orphan.wait(timeout=5) != 0
        [log] = (wd / "results" / "logs" / "scheduled").glob("*.log")
        lines = [ln for ln in log.read_text().splitlines() if ln.startswith("recovery:")]
        assert len(lines) == 1 and f"process group {orphan.pid} (" in lines[0]
        assert all(c.startswith("gone") for c in calls.read_text().splitlines())
    finally:
        with_kill(orphan)
