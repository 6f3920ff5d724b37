"""Provenance recorded with every chapter's ``summary.json``.

A summary says what produced it: the SHA-256 of each input file, the configuration values the
chapter used, the versions of the packages that computed it and the git commit of the code.
No timestamps are written, so two runs with the same inputs and config give identical files.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import subprocess
from collections.abc import Iterable, Mapping
from importlib import metadata
from pathlib import Path
from typing import Any

from ipsw9.io import check_input_digest, write_json

PACKAGES = (
    "ipsw9", "numpy", "scipy", "pandas", "statsmodels", "scikit-learn", "pygam", "pyarrow",
    "matplotlib", "snakemake", "segyio", "arch",
)


def input_digest(path: str | os.PathLike[str], cache: str | os.PathLike[str]) -> str:
    """SHA-256 of ``path``, cached in the JSON file ``cache`` by (device, inode, size, mtime,
    ctime): an unchanged file is not re-read at every DAG build, and any change of content
    (even one that restores an older mtime, as ``cp -p`` and ``tar x`` do) changes the ctime,
    which no user can set, so it is hashed again.
    """
    import json

    st = os.stat(path)
    key = str(Path(path).resolve())
    stamp = [st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns]
    cache = Path(cache)
    try:
        known = json.loads(cache.read_text())
    except (OSError, ValueError):
        known = {}
    hit = known.get(key)
    if isinstance(hit, dict) and hit.get("stat") == stamp:
        return str(hit["sha256"])
    digest = sha256_file(path)
    known[key] = {"stat": stamp, "sha256": digest}
    with contextlib.suppress(OSError):
        cache.parent.mkdir(parents=True, exist_ok=True)
        tmp = cache.with_name(f".{cache.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps(known, indent=1, sort_keys=True))
        os.replace(tmp, cache)
    return digest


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


def import_closure(script: str | os.PathLike[str], src: str | os.PathLike[str]) -> list[Path]:
    """The files of package ``ipsw9`` under ``src`` that ``script`` imports, transitively.

    Parsed statically (``ast``): every ``import ipsw9.x`` / ``from ipsw9.x import y`` /
    relative import anywhere in a module (imports inside functions count too), plus the
    ``__init__.py`` of every package on the way, which Python runs on import.  Imports built
    at run time (``importlib``) are not seen; the package does not use them.

    Returns the sorted paths, ``script`` itself first.
    """
    root = Path(src)

    def module_file(name: str) -> Path | None:
        base = root.joinpath(*name.split("."))
        if base.with_suffix(".py").is_file():
            return base.with_suffix(".py")
        if (base / "__init__.py").is_file():
            return base / "__init__.py"
        return None

    def package_of(path: Path) -> str | None:
        try:
            rel = path.resolve().relative_to(root.resolve())
        except ValueError:
            return None
        parts = list(rel.with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
            return ".".join(parts)
        return ".".join(parts[:-1])

    def imported(path: Path) -> set[str]:
        st = path.stat()
        return _ipsw9_imports(str(path), package_of(path), st.st_mtime_ns, st.st_size)

    seen: dict[Path, None] = {}
    todo = [Path(script)]
    while todo:
        path = todo.pop()
        if path in seen:
            continue
        seen[path] = None
        for name in imported(path):
            parts = name.split(".")
            # a package's __init__ runs before any of its modules
            for k in range(1, len(parts) + 1):
                f = module_file(".".join(parts[:k]))
                if f is not None and f not in seen:
                    todo.append(f)
    first, *rest = seen
    return [first, *sorted(rest)]



@functools.lru_cache(maxsize=4096)
def _ipsw9_imports(path: str, package: str | None, mtime_ns: int, size: int) -> frozenset[str]:
    """Names of the ``ipsw9`` modules one file imports (static parse), cached per file version.

    The workflow computes the import closure of every script when it parses the Snakefile; the
    scripts share most modules, so parsing each file once (not once per script) makes that
    about ten times cheaper.  ``mtime_ns`` and ``size`` are part of the key so an edited file
    is parsed again.
    """
    import ast

    names: set[str] = set()
    tree = ast.parse(Path(path).read_bytes(), filename=path)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                if package is None:
                    continue
                parts = package.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            names.add(base)
            # ``from ipsw9.seismic import peaks`` imports the submodule peaks
            names.update(f"{base}.{a.name}" for a in node.names)
    return frozenset(n for n in names if n == "ipsw9" or n.startswith("ipsw9."))


def data_kind(synthetic: bool, noun: str = "") -> str:
    """The one data-kind label of every summary, claim, title and caption: ``"synthetic"`` (the
    pipeline's seeded generators, planted truth known) or ``"real"``, followed by ``noun`` when
    given (``data_kind(True, "section")`` is ``"synthetic section"``)."""
    kind = "synthetic" if synthetic else "real"
    return f"{kind} {noun}" if noun else kind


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
    # check_input_digest: the SHA-256 the run recorded when it started, which every job that
    # read the file verified against the bytes it parsed; a file replaced since is an error,
    # never a new hash over numbers computed from the old content.
    return {
        "inputs": {str(p): check_input_digest(p) for p in inputs},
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
        "data": data_kind(synthetic),
        "headline": dict(headline),
        "provenance": provenance(inputs, config),
    }
    return write_json(doc, path)
