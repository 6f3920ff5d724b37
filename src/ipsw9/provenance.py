"""Provenance recorded with every chapter's ``summary.json``.

A summary says what produced it: the SHA-256 of each input file, the configuration values the
chapter used, the versions of the packages that computed it and the git commit of the code.
No timestamps are written, so two runs with the same inputs and config give identical files.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
from collections.abc import Iterable, Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from ipsw9.io import write_json

PACKAGES = (
    "ipsw9", "numpy", "scipy", "pandas", "statsmodels", "scikit-learn", "pygam", "pyarrow",
    "matplotlib", "snakemake", "segyio", "arch",
)


def sha256_file(path: str | os.PathLike[str], chunk_bytes: int = 1 << 20) -> str:
    """SHA-256 hex digest of a file, read in chunks (bounded memory for large cubes)."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk_bytes):
            h.update(block)
    return h.hexdigest()


def code_digest(paths: Iterable[str | os.PathLike[str]]) -> str:
    """Short SHA-256 over the names and bytes of code files (sorted), for rerun triggers.

    The workflow puts it into every rule's command, so editing a chapter's scripts or its
    ``src/ipsw9/<chapter>/`` package reruns that chapter's rules (Snakemake's own ``code``
    trigger sees only the shell command, not the code it calls).
    """
    h = hashlib.sha256()
    for p in sorted(Path(p) for p in paths):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def package_versions(names: Iterable[str] = PACKAGES) -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for n in names:
        try:
            out[n] = metadata.version(n)
        except metadata.PackageNotFoundError:
            out[n] = None
    return out


def git_commit(cwd: str | os.PathLike[str] | None = None) -> str | None:
    """Commit hash of the code (with ``-dirty`` if the work tree differs), or None outside git."""
    where = Path(cwd) if cwd is not None else Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=where, capture_output=True,
                             text=True, check=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=where, capture_output=True, text=True, check=True,
                               timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return rev + ("-dirty" if dirty else "")


def provenance(
    inputs: Iterable[str | os.PathLike[str]] = (), config: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    return {
        "inputs": {str(p): sha256_file(p) for p in inputs},
        "config": dict(config or {}),
        "packages": package_versions(),
        "git_commit": git_commit(),
    }


def write_summary(
    path: str | os.PathLike[str],
    headline: Mapping[str, Any],
    *,
    chapter: str,
    inputs: Iterable[str | os.PathLike[str]] = (),
    config: Mapping[str, Any] | None = None,
    synthetic: bool,
) -> Path:
    """Write ``results/<chapter>/summary.json``: headline numbers plus provenance.

    Parameters
    ----------
    headline : the chapter's headline numbers (JSON-serialisable; numpy scalars allowed).
    chapter : chapter name (``dinosaurs``, ``footwear``, ...).
    inputs : files whose SHA-256 is recorded.
    config : the chapter's configuration section as used.
    synthetic : whether the data behind the numbers came from a seeded generator.
    """
    doc = {
        "chapter": chapter,
        "data": "synthetic" if synthetic else "real",
        "headline": dict(headline),
        "provenance": provenance(inputs, config),
    }
    return write_json(doc, path)
