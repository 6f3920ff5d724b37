"""The environment every job of the workflow inherits (set once, when the Snakefile is parsed).

- ``IPSW9_PYTHON``: the interpreter running Snakemake; jobs run ``"$IPSW9_PYTHON" script.py``.
  It travels in the environment, not in the rules' params, because its spelling differs between
  ``snakemake`` and ``python -m snakemake`` and must not make every job look changed.
- ``PYTHONPATH``: the workflow's own ``src/`` first, so the code that the rerun digest
  fingerprints is the code that runs (not some other installed copy of ``ipsw9``).
- ``IPSW9_ROOT``: the workflow's folder; jobs run ``"$IPSW9_ROOT"/scripts/...``, so no rule's
  command holds the checkout's absolute path (moving the checkout does not change the commands,
  and the report shows no local path in them).
- ``IPSW9_DATA_MIRROR``: the local dataset mirror the fetch rules copy from (a machine-specific
  path, so it is not a param either).
"""

from __future__ import annotations

import os
import sys

PYTHON_ENV = "IPSW9_PYTHON"
ROOT_ENV = "IPSW9_ROOT"
MIRROR_ENV = "IPSW9_DATA_MIRROR"


def export_job_environment(src_root: str, mirror: str | os.PathLike[str] | None,
                           root: str | None = None) -> None:
    """Set the variables above in this process (jobs inherit them)."""
    os.environ[PYTHON_ENV] = sys.executable
    if root is not None:
        os.environ[ROOT_ENV] = str(root)
    current = [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    os.environ["PYTHONPATH"] = os.pathsep.join([src_root, *(p for p in current if p != src_root)])
    if mirror is not None:
        os.environ[MIRROR_ENV] = str(mirror)
