"""The public datasets of ``data/sources.yaml``: look-up, checksum-verified fetching, mirrors.

A dataset is one or more ORIGINAL files (byte for byte as published), each with its source URL
and SHA-256.  :func:`fetch` puts them into ``<raw_dir>/<dataset>/`` (``data/raw/`` by default,
git-ignored): it copies a file from a local mirror when the mirror holds it with the right
checksum, and otherwise downloads it with :mod:`pooch` (which verifies the checksum and shows a
progress bar).  Without mirror or network the error names the dataset, its URL and where to put
the file by hand.

Configs may name a dataset instead of a path (``seismic.image: f3_inline362``);
:func:`ipsw9.config.validate_config` turns such names into the path of the dataset's primary
file under ``data.raw_dir``, which the workflow's ``fetch_<dataset>`` rule then produces.

Command line::

    python -m ipsw9.datasets list
    python -m ipsw9.datasets fetch f3_inline362 [--raw-dir data/raw] [--mirror ../shared/data]
"""

from __future__ import annotations

import argparse
import hashlib
import os
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

REPO_ROOT = Path(__file__).resolve().parents[2]
DEFAULT_SOURCES = REPO_ROOT / "data" / "sources.yaml"
DEFAULT_RAW_DIR = "data/raw"


class DatasetError(RuntimeError):
    """A dataset is unknown, or could not be fetched; the message says what to do."""


@dataclass(frozen=True)
class DataFile:
    name: str
    url: str
    sha256: str
    mirror: str | None = None
    primary: bool = False


@dataclass(frozen=True)
class Dataset:
    name: str
    kind: str
    description: str
    licence: str
    citation: str
    origin: str
    files: tuple[DataFile, ...]

    @property
    def primary(self) -> DataFile:
        """The file a config key naming this dataset resolves to."""
        marked = [f for f in self.files if f.primary]
        return marked[0] if marked else self.files[0]


def load_sources(path: str | os.PathLike[str] | None = None) -> dict[str, Dataset]:
    """Parse ``data/sources.yaml`` into :class:`Dataset` records (validated)."""
    path = Path(path) if path is not None else DEFAULT_SOURCES
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise DatasetError(f"{path}: cannot read the dataset list ({e.strerror})") from None
    out: dict[str, Dataset] = {}
    for name, entry in (doc or {}).items():
        try:
            files = tuple(DataFile(name=f["name"], url=f["url"], sha256=f["sha256"].lower(),
                                   mirror=f.get("mirror"), primary=bool(f.get("primary")))
                          for f in entry["files"])
            ds = Dataset(name=name, kind=entry["kind"], description=entry["description"].strip(),
                         licence=entry["licence"].strip(), citation=entry["citation"].strip(),
                         origin=entry["origin"], files=files)
        except (KeyError, TypeError, AttributeError) as e:
            raise DatasetError(f"{path}: dataset '{name}' lacks or mistypes key {e}") from None
        for f in files:
            if len(f.sha256) != 64 or any(c not in "0123456789abcdef" for c in f.sha256):
                raise DatasetError(f"{path}: dataset '{name}', file {f.name}: bad sha256")
            if Path(f.name).name != f.name:
                raise DatasetError(f"{path}: dataset '{name}': file name {f.name!r} has a folder")
        out[name] = ds
    return out


def default_mirror(base: str | os.PathLike[str] | None = None) -> Path | None:
    """``<base>/../shared/data`` when it exists (``base``: the repository), else None."""
    root = Path(base) if base is not None else REPO_ROOT
    candidate = (root / ".." / "shared" / "data").resolve()
    return candidate if candidate.is_dir() else None


def sha256_of(path: str | os.PathLike[str], chunk_bytes: int = 1 << 20) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        while block := fh.read(chunk_bytes):
            h.update(block)
    return h.hexdigest()


def local_path(dataset: Dataset, raw_dir: str | os.PathLike[str] = DEFAULT_RAW_DIR,
               file: DataFile | None = None) -> Path:
    """Where ``file`` (default: the primary file) of ``dataset`` lives once fetched."""
    return Path(raw_dir) / dataset.name / (file or dataset.primary).name


def _copy_verified(src: Path, dst: Path, sha256: str) -> bool:
    """Copy ``src`` to ``dst`` atomically if its SHA-256 matches; False if it does not."""
    if sha256_of(src) != sha256:
        return False
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmp = dst.with_name(f".{dst.name}.tmp{os.getpid()}")
    try:
        shutil.copyfile(src, tmp)
        os.replace(tmp, dst)
    finally:
        tmp.unlink(missing_ok=True)
    return True


def fetch_file(dataset: Dataset, file: DataFile, raw_dir: str | os.PathLike[str] = DEFAULT_RAW_DIR,
               mirror: str | os.PathLike[str] | None = None, progress: bool = True) -> Path:
    """Fetch one file of ``dataset`` into ``raw_dir`` (verified); return its path."""
    dst = local_path(dataset, raw_dir, file)
    if dst.is_file() and sha256_of(dst) == file.sha256:
        return dst
    if dst.is_file():
        print(f"{dst}: checksum differs from data/sources.yaml; fetching it again", file=sys.stderr)
    tried: list[str] = []
    if mirror is not None and file.mirror:
        src = Path(mirror) / file.mirror
        if src.is_file():
            if _copy_verified(src, dst, file.sha256):
                print(f"{dataset.name}: {file.name} copied from mirror {src}", file=sys.stderr)
                return dst
            tried.append(f"mirror copy {src} has the wrong SHA-256")
        else:
            tried.append(f"not in mirror {Path(mirror)}")
    import pooch  # imported here: only downloads need it

    try:
        got = pooch.retrieve(url=file.url, known_hash=f"sha256:{file.sha256}", fname=file.name,
                             path=dst.parent, progressbar=progress)
    except Exception as e:  # network errors come in many types (requests, OSError, ValueError)
        tried.append(f"download failed: {type(e).__name__}: {str(e)[:200]}")
        raise DatasetError(
            f"dataset '{dataset.name}': could not get {file.name} ({'; '.join(tried)}). "
            f"Download {file.url} yourself and put it at {dst} (SHA-256 {file.sha256}), or set "
            f"config key data.mirror to a folder holding {file.mirror or file.name}."
        ) from None
    return Path(got)


def fetch(dataset: Dataset, raw_dir: str | os.PathLike[str] = DEFAULT_RAW_DIR,
          mirror: str | os.PathLike[str] | None = None, progress: bool = True) -> list[Path]:
    """Fetch every file of ``dataset``; return their local paths (primary first)."""
    files = sorted(dataset.files, key=lambda f: f is not dataset.primary)
    return [fetch_file(dataset, f, raw_dir, mirror, progress) for f in files]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ipsw9.datasets", description=__doc__.split("\n")[0])
    ap.add_argument("--sources", type=Path, default=DEFAULT_SOURCES)
    sub = ap.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="the datasets, their licence and whether they are fetched")
    f = sub.add_parser("fetch", help="fetch datasets into --raw-dir (checksums verified)")
    f.add_argument("names", nargs="+", help="dataset names, or 'all'")
    f.add_argument("--raw-dir", default=DEFAULT_RAW_DIR)
    f.add_argument("--mirror", default=None,
                   help="local folder with copies (default: ../shared/data when it exists)")
    f.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    try:
        sources = load_sources(args.sources)
        if args.command == "list":
            for ds in sources.values():
                have = all(local_path(ds, DEFAULT_RAW_DIR, fl).is_file() for fl in ds.files)
                print(f"{ds.name:22s} {'fetched' if have else '-':8s} {ds.kind:26s} {ds.licence[:60]}")
            return 0
        names = list(sources) if args.names == ["all"] else args.names
        unknown = [n for n in names if n not in sources]
        if unknown:
            raise DatasetError(f"unknown dataset {unknown[0]!r} (known: {', '.join(sources)})")
        mirror = args.mirror if args.mirror is not None else default_mirror()
        for n in names:
            for p in fetch(sources[n], args.raw_dir, mirror, progress=not args.no_progress):
                print(p)
    except DatasetError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
