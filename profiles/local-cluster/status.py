"""Report a local-cluster job's state to Snakemake: running, success or failed."""

from __future__ import annotations

import os
import sys
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    job_id = (sys.argv[1:] if argv is None else argv)[0]
    rc_file = Path(".snakemake", "local-cluster", f"{job_id}.rc")
    if rc_file.exists():
        print("success" if rc_file.read_text().strip() == "0" else "failed")
        return 0
    try:
        os.kill(int(job_id), 0)
    except ProcessLookupError:
        # It may have written its exit code just now; if not, it was killed.
        if rc_file.exists():
            print("success" if rc_file.read_text().strip() == "0" else "failed")
        else:
            print("failed")
        return 0
    except PermissionError:
        pass
    print("running")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
