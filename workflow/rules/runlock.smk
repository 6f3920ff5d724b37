# One run at a time per working directory (src/ipsw9/runlock.py): an executing run takes the
# directory's run lock before its first job, ends jobs orphaned by a killed earlier run, and names
# itself to its jobs so that a job whose run has died never commits an output.

from snakemake.exceptions import WorkflowError  # noqa: E402

from ipsw9 import runlock as _runlock  # noqa: E402

_RUN_LOCK = {}


onstart:
    _here = str(Path.cwd().resolve())
    if os.environ.get(_runlock.HELD_ENV) != _here:  # scheduled_run.sh already holds it for us
        try:
            _RUN_LOCK["fd"] = _runlock.acquire(_here)
        except _runlock.RunLockHeld as _e:
            raise WorkflowError(f"{_e}. Nothing was run.")
    for _pid in _runlock.kill_leftover_jobs(_here):
        print(
            f"ipsw9: ended job process {_pid} orphaned by an earlier, killed run",
            file=sys.stderr,
        )
    os.environ[_runlock.RUN_ENV] = _runlock.run_token()
    # results/benchmarks.parquet counts only the jobs of this run (rule pipeline_benchmarks).
    os.environ[_runlock.STARTED_ENV] = repr(__import__("time").time())
