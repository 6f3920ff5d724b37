"""Submit a Snakemake jobscript as a detached background process; print its job id.

The job id is the process id; when the job ends its exit code is written to
``.snakemake/local-cluster/<id>.rc`` for ``status.py``.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    jobscript = Path(args[-1]).resolve()
    state = Path(".snakemake", "local-cluster").resolve()
    state.mkdir(parents=True, exist_ok=True)
    log = open(state / f"{jobscript.stem}.out", "w")
    # The wrapper records the exit code under its own pid, which is the id we report.
    wrapper = f'bash "{jobscript}"; echo $? > "{state}/$$.rc.tmp" && mv "{state}/$$.rc.tmp" "{state}/$$.rc"'
    proc = subprocess.Popen(["bash", "-c", wrapper], stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True, env=os.environ)
    print(proc.pid)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
