"""Write a chapter's overview page for the report: short text and its headline-number table."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ipsw9.claims import CLAIMS_SCHEMA
from ipsw9.io import atomic_path, read_json, read_table
from ipsw9.overview import overview_html


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--summary", required=True, type=Path)
    ap.add_argument("--meta", required=True, type=json.loads,
                    help="the chapter's title and intro (JSON, from workflow/report/chapters.yaml)")
    ap.add_argument("--headline", type=json.loads, required=True,
                    help="the chapter's entries of workflow/report/headline.yaml (JSON list)")
    ap.add_argument("--claims", type=Path, default=None,
                    help="the chapter's claims.parquet (ipsw9.claims.CLAIMS_SCHEMA), if any")
    ap.add_argument("--out", required=True, type=Path)
    args = ap.parse_args(argv)
    meta = args.meta
    summary = read_json(args.summary)
    claims = read_table(args.claims, CLAIMS_SCHEMA) if args.claims else None
    with atomic_path(args.out) as tmp:
        tmp.write_text(overview_html(meta["title"], meta["intro"], summary, claims,
                                     headline=args.headline))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
