"""One lock per working directory, honoured by every entry point, and recovery of orphaned jobs.

* **The run lock** is an exclusive ``flock`` on ``<workdir>/.snakemake/ipsw9.run.lock``.  Every
  executing ``snakemake`` of this workflow takes it in its ``onstart`` handler
  (``workflow/rules/runlock.smk``), and ``scripts/scheduled_run.sh`` takes it before it unlocks
  or cleans anything, so a manual, cluster or scheduled run never works in a directory while
  another does.  The kernel drops the lock when its holder dies (even by ``kill -9``), so it is
  never stale.
* **Other Snakemake processes** in the directory (a run still building its DAG, a run of older
  code, a ``--nolock`` run) are found from ``/proc`` (command line names snakemake, working
  directory is the workdir); the scheduled run refuses to unlock or clean while one lives.
* **Orphaned jobs**: every job command starts with ``IPSW9_CODE=<digest>`` (``step()`` in
  ``common.smk``), so a job process is recognised by that variable and its working directory.
  After its Snakemake died (``kill -9``) such a process keeps running; recovery
  (:func:`ipsw9.jobgroups.end_leftover_jobs`) ends it, with every job's own process group,
  before any job of the new run starts.  Independently, a job never
  commits an output once its run is gone (:func:`run_alive`, checked by
  :func:`ipsw9.io.atomic_path`), so a late orphan cannot overwrite a newer result.

Linux only (``/proc``); elsewhere the process scans find nothing and the lock still works.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import fcntl
import os
import socket
import sys
from collections.abc import Iterable
from pathlib import Path

LOCK_RELATIVE = Path(".snakemake") / "ipsw9.run.lock"
#: ``host:pid:starttime`` of the executing Snakemake, set in ``onstart`` for its jobs.
RUN_ENV = "IPSW9_RUN"
#: the run's start (seconds since the epoch), set in ``onstart``: benchmarks since count.
STARTED_ENV = "IPSW9_RUN_STARTED"
#: set by ``scheduled_run.sh`` to the workdir whose run lock it already holds for its child.
HELD_ENV = "IPSW9_RUN_LOCK_HELD"
JOB_MARK = b"IPSW9_CODE="


class RunLockHeld(RuntimeError):
    """Another run holds this working directory's run lock."""


def lock_path(workdir: str | os.PathLike[str]) -> Path:
    return Path(workdir).resolve() / LOCK_RELATIVE


def acquire(workdir: str | os.PathLike[str]) -> int:
    """Take the run lock of ``workdir``; return the open descriptor (keep it open to hold it).

    Raises :class:`RunLockHeld` naming the holder's pid when another process holds it.
    """
    path = lock_path(workdir)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as e:
        holder = os.pread(fd, 64, 0).decode(errors="replace").strip() or "?"
        os.close(fd)
        if e.errno in (errno.EWOULDBLOCK, errno.EACCES):
            raise RunLockHeld(f"another ipsw9 run (pid {holder}) works in {Path(workdir).resolve()}"
                              "; wait for it to finish or stop it") from None
        raise
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return fd


def _start_time(pid: int) -> str | None:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    # Field 22 (starttime) counted after the parenthesised command name, which may hold spaces.
    return stat.rsplit(")", 1)[1].split()[19]


def run_token(pid: int | None = None) -> str:
    """``host:pid:starttime`` naming one live process unambiguously (pids are reused)."""
    pid = os.getpid() if pid is None else pid
    return f"{socket.gethostname()}:{pid}:{_start_time(pid) or ''}"


def run_alive(token: str | None = None) -> bool:
    """Whether the Snakemake run named by ``$IPSW9_RUN`` (or ``token``) still lives.

    True when no run is named (a script run by hand) or the run is on another host (a cluster
    job cannot see its scheduler's process).
    """
    token = os.environ.get(RUN_ENV) if token is None else token
    if not token:
        return True
    host, _, rest = token.partition(":")
    pid, _, start = rest.partition(":")
    if host != socket.gethostname() or not pid.isdigit():
        return True
    return _start_time(int(pid)) == start


def _procs() -> Iterable[int]:
    with contextlib.suppress(OSError):
        for entry in os.scandir("/proc"):
            if entry.name.isdigit():
                yield int(entry.name)


def _cwd(pid: int) -> str | None:
    try:
        return os.readlink(f"/proc/{pid}/cwd")
    except OSError:
        return None


def _read(pid: int, what: str) -> bytes:
    try:
        return Path(f"/proc/{pid}/{what}").read_bytes()
    except OSError:
        return b""


def _ancestors(pid: int) -> set[int]:
    out = set()
    while pid > 1 and pid not in out:
        out.add(pid)
        stat = _read(pid, "stat").decode(errors="replace")
        if not stat:
            break
        pid = int(stat.rsplit(")", 1)[1].split()[1])
    return out


def snakemake_processes(workdir: str | os.PathLike[str]) -> list[int]:
    """Pids of Snakemake processes (not ours, nor our ancestors) working in ``workdir``."""
    where = str(Path(workdir).resolve())
    mine = _ancestors(os.getpid())
    out = []
    for pid in _procs():
        if pid in mine or _cwd(pid) != where:
            continue
        argv = _read(pid, "cmdline").split(b"\0")
        if any(b"snakemake" in a.rsplit(b"/", 1)[-1] for a in argv[:3]):
            out.append(pid)
    return sorted(out)


def leftover_jobs(workdir: str | os.PathLike[str]) -> list[int]:
    """Pids of job processes of this workflow (``IPSW9_CODE`` in their environment) in ``workdir``.

    Call it while holding the run lock: then no live run owns them, they are orphans.
    """
    where = str(Path(workdir).resolve())
    mine = _ancestors(os.getpid())
    out = []
    for pid in _procs():
        if pid in mine or _cwd(pid) != where:
            continue
        env = _read(pid, "environ")
        if env.startswith(JOB_MARK) or b"\0" + JOB_MARK in env:
            out.append(pid)
    return sorted(out)


def _alive(pid: int) -> bool:
    stat = _read(pid, "stat").decode(errors="replace")
    return bool(stat) and stat.rsplit(")", 1)[1].split()[0] != "Z"


def main(argv: list[str] | None = None) -> int:
    """``python -m ipsw9.runlock busy WORKDIR`` for ``scripts/scheduled_run.sh``: prints the
    pids of other Snakemake processes in WORKDIR and exits 1 if there are any.  (Recovery of
    orphaned jobs is ``python -m ipsw9.jobgroups recover WORKDIR``.)"""
    ap = argparse.ArgumentParser(description=main.__doc__)
    ap.add_argument("action", choices=["busy"])
    ap.add_argument("workdir", type=Path)
    args = ap.parse_args(argv)
    pids = snakemake_processes(args.workdir)
    if pids:
        print(" ".join(map(str, pids)))
        return 1
    return 0

if __name__ == "__main__":
    sys.exit(main())
