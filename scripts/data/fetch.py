"""Fetch one dataset of data/sources.yaml into the raw-data folder (checksums verified).

The mirror is taken from ``$IPSW9_DATA_MIRROR`` (set by the workflow from config key
``data.mirror``, default ``../shared/data`` when it exists), so that a machine-specific path
does not count as a change of the rule.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ipsw9.datasets import DatasetError, fetch, load_sources
from ipsw9.jobenv import MIRROR_ENV


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sources", type=Path, required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--raw-dir", type=Path, required=True)
    ap.add_argument("--mirror", default=os.environ.get(MIRROR_ENV) or None)
    args = ap.parse_args(argv)
    try:
        sources = load_sources(args.sources)
        if args.dataset not in sources:
            raise DatasetError(f"unknown dataset {args.dataset!r} in {args.sources}")
        for path in fetch(sources[args.dataset], args.raw_dir, args.mirror, progress=True):
            print(f"{args.dataset}: {path} (SHA-256 verified)", file=sys.stderr)
    except DatasetError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
