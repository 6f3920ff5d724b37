# One run at a time per working directory (src/ipsw9/runlock.py): an executing run takes the
# directory's run lock before its first job, ends the jobs a killed earlier run left, and names
# itself to its jobs so that a job whose run has died never commits an output.

import signal as _signal  # noqa: E402

from snakemake.exceptions import WorkflowError  # noqa: E402

from ipsw9 import jobgroups as _jobgroups  # noqa: E402
from ipsw9 import runlock as _runlock  # noqa: E402

# Every job runs in a process group of its own, recorded under .snakemake/ipsw9.jobs/
# (scripts/job_shell.sh, src/ipsw9/jobgroups.py), so that recovery finds a killed run's jobs and
# all they started.  It is neither a param nor part of any rule's command: changing it reruns
# nothing.  Snakemake gives its strict-mode prefix only to a shell named `bash`, so it is set here.
_JOB_SHELL = os.path.join(IPSW9_ROOT, "scripts", "job_shell.sh")
if not os.access(_JOB_SHELL, os.X_OK):
    raise WorkflowError(f"{_JOB_SHELL} is not executable (copied without its mode?): chmod +x it")
shell.executable(_JOB_SHELL)
shell.prefix("set -euo pipefail; ")

_RUN_LOCK = {}


def _forward_to_jobs(signum, frame):
    """Ctrl-C or hang-up: the jobs left the terminal's process group, so pass it on to them,
    then let Snakemake's own handling (KeyboardInterrupt, or the default action) follow."""
    _jobgroups.signal_run_jobs(_RUN_LOCK["here"], _RUN_LOCK["token"], signum)
    previous = _RUN_LOCK["previous"][signum]
    if callable(previous):
        previous(signum, frame)
    else:
        _signal.signal(signum, _signal.SIG_DFL)
        os.kill(os.getpid(), signum)


onstart:
    _here = str(Path.cwd().resolve())
    if os.environ.get(_runlock.HELD_ENV) != _here:  # scheduled_run.sh already holds it for us
        try:
            _RUN_LOCK["fd"] = _runlock.acquire(_here)
        except _runlock.RunLockHeld as _e:
            raise WorkflowError(f"{_e}. Nothing was run.")
    _groups, _loose = _jobgroups.end_leftover_jobs(_here)
    if _groups or _loose:
        print(f"ipsw9: {_jobgroups.recovery_line(_here, _groups, _loose)}", file=sys.stderr)
    os.environ[_runlock.RUN_ENV] = _RUN_LOCK["token"] = _runlock.run_token()
    _RUN_LOCK["here"] = _here
    _RUN_LOCK["previous"] = {}
    for _sig in (_signal.SIGINT, _signal.SIGHUP):
        _previous = _signal.getsignal(_sig)
        if _previous not in (_signal.SIG_IGN, None):  # nohup: the jobs ignore it too
            _RUN_LOCK["previous"][_sig] = _previous
            try:
                _signal.signal(_sig, _forward_to_jobs)
            except ValueError:  # not the main thread (Snakemake's API in a thread)
                pass
    # results/benchmarks.parquet counts only the jobs of this run (rule pipeline_benchmarks).
    os.environ[_runlock.STARTED_ENV] = repr(__import__("time").time())
