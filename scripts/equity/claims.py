"""results/equity/claims.parquet: chapter 4's claims ledger."""

from __future__ import annotations

import argparse

from ipsw9.claims import write_ledger
from ipsw9.cli import configure_logging
from ipsw9.equity.claims import chapter_claims
from ipsw9.equity.tables import RETURNS
from ipsw9.io import read_json, read_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--returns", required=True)
    ap.add_argument("--overfit", required=True)
    ap.add_argument("--monitor", required=True)
    ap.add_argument("--panel-info", required=True, help="prepare_equity's panel_info.json")
    ap.add_argument("--calibration", nargs="*", default=[],
                    help="cusum_calibration.json (synthetic data only)")
    ap.add_argument("--data", required=True, choices=["synthetic", "real"])
    ap.add_argument("--source", required=True)
    ap.add_argument("--claims", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    claims = chapter_claims(read_table(args.returns, RETURNS), read_json(args.overfit),
                            read_json(args.monitor),
                            read_json(args.calibration[0]) if args.calibration else None,
                            read_json(args.panel_info), data=args.data, source=args.source)
    write_ledger(claims, args.claims, log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
