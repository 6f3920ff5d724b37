"""The report's opening page: every chapter's claims ledger in one filterable table."""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from ipsw9.claims import CLAIMS_SCHEMA
from ipsw9.io import Column, TableSchema, atomic_path, read_table, write_table
from ipsw9.overview import ledger_html

LEDGER_SCHEMA = TableSchema(columns=(Column("chapter", "str"), *CLAIMS_SCHEMA.columns),
                            allow_extra=False, unique=("chapter", "claim_id"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--claims", nargs="+", required=True, type=Path,
                    help="<chapter>/claims.parquet files (the chapter is the folder name)")
    ap.add_argument("--table", required=True, type=Path)
    ap.add_argument("--html", required=True, type=Path)
    args = ap.parse_args(argv)
    parts = [read_table(p, CLAIMS_SCHEMA).assign(chapter=p.parent.name) for p in args.claims]
    ledger = pd.concat(parts, ignore_index=True)
    ledger = ledger[LEDGER_SCHEMA.names]
    write_table(ledger, args.table, LEDGER_SCHEMA)
    with atomic_path(args.html) as tmp:
        tmp.write_text(ledger_html(ledger))
    print(ledger.groupby(["chapter", "verdict"]).size().to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
