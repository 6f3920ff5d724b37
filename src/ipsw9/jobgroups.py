"""Jobs in process groups of their own, and how recovery ends those a killed run left.

Snakemake starts every job of this workflow through ``scripts/job_shell.sh`` (its shell
executable, set in ``workflow/rules/runlock.smk``).  That launcher gives the job a session and
process group of its own, exports ``IPSW9_JOB_GROUP=<pgid>:<start time>`` (every process of
the group inherits it) and records the group as ``<workdir>/.snakemake/ipsw9.jobs/<host>.<pgid>``,
the file holding the run's ``$IPSW9_RUN`` and that mark; then it becomes the job's bash under the
same pid.

After a ``kill -9`` of Snakemake a job and everything it started keep running in that group.
:func:`end_leftover_jobs` ends them: it is called, while holding the working directory's run lock
(:mod:`ipsw9.runlock`, so no live run owns the groups), by every run's ``onstart`` before its
first job and by ``scripts/scheduled_run.sh`` before it repairs anything, and each says so in
one line (:func:`recovery_line`).  It also ends loose job processes that no recorded group holds
(:func:`ipsw9.runlock.leftover_jobs`: a job started by older code).  Independently a job never
commits an output once its run is gone (:func:`ipsw9.runlock.run_alive`, checked by
:func:`ipsw9.io.atomic_path`), so an orphan cannot overwrite a newer result even before the next
run ends it.

Because the jobs leave the terminal's process group, a Ctrl-C or hang-up reaches only Snakemake;
``runlock.smk`` passes it on to the run's groups (:func:`signal_run_jobs`).

Kept apart from :mod:`ipsw9.runlock`, which every job imports (through :mod:`ipsw9.io`): this
module is in no script's import closure, so changing it reruns no rule.  Linux only (``/proc``);
elsewhere no group is found.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import socket
import sys
import time
from pathlib import Path

from ipsw9.runlock import _alive, _ancestors, _cwd, _procs, _read, leftover_jobs

#: ``<pgid>:<start time>`` of the job's own process group, exported by ``scripts/job_shell.sh``.
GROUP_ENV = "IPSW9_JOB_GROUP"
#: where ``scripts/job_shell.sh`` records each job's group, relative to the workdir.
JOBS_RELATIVE = Path(".snakemake") / "ipsw9.jobs"


def jobs_dir(workdir: str | os.PathLike[str]) -> Path:
    """Where ``scripts/job_shell.sh`` records the process groups of the jobs run in ``workdir``."""
    return Path(workdir).resolve() / JOBS_RELATIVE


def _process_groups() -> dict[int, list[int]]:
    """Live (not zombie) processes by process-group id, from one pass over ``/proc``."""
    groups: dict[int, list[int]] = {}
    for pid in _procs():
        stat = _read(pid, "stat").decode(errors="replace")
        if not stat:
            continue
        fields = stat.rsplit(")", 1)[1].split()  # state, ppid, pgrp, ...
        if fields[0] != "Z":
            groups.setdefault(int(fields[2]), []).append(pid)
    return groups


def _records(workdir: str | os.PathLike[str]) -> dict[int, Path]:
    """This host's job-group records in ``workdir``: ``{pgid: record file}``."""
    host = socket.gethostname()
    out = {}
    with contextlib.suppress(OSError):
        for rec in jobs_dir(workdir).iterdir():
            name, _, pgid = rec.name.rpartition(".")
            if name == host and pgid.isdigit():
                out[int(pgid)] = rec
    return out


def _read_record(rec: Path) -> tuple[str, str]:
    """``(run token, group mark)`` of a record: its first two lines (see job_shell.sh)."""
    lines = [*rec.read_text(errors="replace").splitlines(), "", ""]
    return lines[0].strip(), lines[1].strip()


def _is_job_group(pgid: int, mark: str, members: list[int], workdir: Path) -> bool:
    """Whether group ``pgid`` is the job recorded with ``mark``: a member working in
    ``workdir`` carries ``IPSW9_JOB_GROUP=<mark>`` (``<pgid>:<start time>``, unique to the job,
    so a stale or copied record never names a group that later took the same id)."""
    if not mark.startswith(f"{pgid}:") or pgid == os.getpgrp():
        return False
    env = f"\0{GROUP_ENV}={mark}\0".encode()
    where = str(workdir)
    return any(env in b"\0" + _read(m, "environ") and _cwd(m) == where for m in members)


def job_groups(workdir: str | os.PathLike[str]) -> dict[int, list[int]]:
    """Recorded job process groups of ``workdir`` on this host that still have members.

    ``{pgid: member pids}``.  A group counts only if it is the recorded job
    (:func:`_is_job_group`), and never when it holds this process or one of its ancestors.
    Records of groups that are gone are deleted.  Call it while holding the run lock: then no
    live run owns these groups, they are orphans.
    """
    where = Path(workdir).resolve()
    groups = _process_groups()
    mine = _ancestors(os.getpid()) | {os.getpid()}
    out = {}
    for pgid, rec in _records(where).items():
        members = sorted(groups.get(pgid, []))
        with contextlib.suppress(OSError):
            _, mark = _read_record(rec)
            if _is_job_group(pgid, mark, members, where) and not mine.intersection(members):
                out[pgid] = members
                continue
        with contextlib.suppress(OSError):
            rec.unlink()
    return out


def _group_alive(pgid: int) -> bool:
    return bool(_process_groups().get(pgid))


def end_leftover_jobs(workdir: str | os.PathLike[str],
                      grace_s: float = 5.0) -> tuple[dict[int, list[int]], list[int]]:
    """End what jobs of a killed earlier run left in ``workdir``; return what was ended.

    Every recorded job group (:func:`job_groups`) gets SIGTERM, then SIGKILL after ``grace_s``
    (the whole group: the job's shell, its script and anything they started), and so does every
    loose job process (:func:`leftover_jobs`) outside those groups.  Returns
    ``({pgid: member pids}, loose pids)``; the ended groups' records are deleted.
    """
    groups = job_groups(workdir)
    in_groups = {pid for members in groups.values() for pid in members}
    loose = [pid for pid in leftover_jobs(workdir) if pid not in in_groups]
    for sig in (signal.SIGTERM, signal.SIGKILL):
        for pgid in groups:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.killpg(pgid, sig)
        for pid in loose:
            with contextlib.suppress(ProcessLookupError, PermissionError):
                os.kill(pid, sig)

        def busy() -> bool:
            return any(map(_group_alive, groups)) or any(map(_alive, loose))

        deadline = time.monotonic() + grace_s
        while busy() and time.monotonic() < deadline:
            time.sleep(0.05)
        if not busy():
            break
    records = _records(workdir)
    for pgid in groups:
        with contextlib.suppress(OSError, KeyError):
            records[pgid].unlink()
    return groups, loose


def recovery_line(workdir: str | os.PathLike[str], groups: dict[int, list[int]],
                  loose: list[int]) -> str:
    """The one log line that says what :func:`end_leftover_jobs` ended."""
    where = Path(workdir).resolve()
    if not groups and not loose:
        return f"no jobs of an earlier run left in {where}"
    what = [f"process group {pgid} ({len(m)} process{'es' * (len(m) != 1)})"
            for pgid, m in sorted(groups.items())]
    what += [f"loose job process {pid}" for pid in loose]
    return (f"ended jobs left running in {where} by an earlier, killed run, before any job "
            f"started: {', '.join(what)}")


def signal_run_jobs(workdir: str | os.PathLike[str], token: str, sig: int) -> list[int]:
    """Send ``sig`` to the job groups of the run named ``token`` (its ``$IPSW9_RUN``).

    The jobs are out of Snakemake's process group, so the terminal's Ctrl-C or hang-up reaches
    only Snakemake; ``runlock.smk`` forwards them with this.  Returns the groups signalled.
    """
    where = Path(workdir).resolve()
    groups = _process_groups()
    sent = []
    for pgid, rec in _records(where).items():
        with contextlib.suppress(OSError):
            run, mark = _read_record(rec)
            if run == token and _is_job_group(pgid, mark, groups.get(pgid, []), where):
                os.killpg(pgid, sig)
                sent.append(pgid)
    return sent


def main(argv: list[str] | None = None) -> int:
    """``python -m ipsw9.jobgroups recover WORKDIR`` for ``scripts/scheduled_run.sh``: end the
    jobs a killed run left in WORKDIR (:func:`end_leftover_jobs`) and print one line saying so.
    Run it holding WORKDIR's run lock."""
    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("action", choices=["recover"])
    ap.add_argument("workdir", type=Path)
    args = ap.parse_args(argv)
    print(f"recovery: {recovery_line(args.workdir, *end_leftover_jobs(args.workdir))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
