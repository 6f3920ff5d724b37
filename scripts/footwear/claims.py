"""results/footwear/claims.parquet: chapter 2's claims ledger, with the Gauss-Seidel reading."""

from __future__ import annotations

import argparse

from ipsw9.claims import write_ledger
from ipsw9.cli import configure_logging
from ipsw9.footwear.claims import chapter_claims, gauss_seidel_force_response
from ipsw9.footwear.tables import FORCE_SCHEMA
from ipsw9.io import read_json, read_table, write_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--elastic", required=True)
    ap.add_argument("--stewart", required=True)
    ap.add_argument("--force", required=True)
    ap.add_argument("--force-table", required=True)
    ap.add_argument("--data", required=True, choices=["synthetic", "real"])
    ap.add_argument("--gauss-seidel", required=True, help="A against sweeps (Parquet)")
    ap.add_argument("--claims", required=True, help="claims.parquet")
    args = ap.parse_args(argv)
    log = configure_logging()
    elastic = read_json(args.elastic)
    p = elastic["parameters"]
    gs = gauss_seidel_force_response(lam=p["lam"], mu=p["mu"], a=p["a"], b=p["b"], c=p["c"])
    write_table(gs, args.gauss_seidel)
    best = gs.loc[gs["rel_distance"].idxmin()]
    log.info("Gauss-Seidel: closest to the printed A at %d sweeps (%.1f%%, cond %.1f)",
             best["sweeps"], 100 * best["rel_distance"], best["cond"])
    claims = chapter_claims(elastic, read_json(args.stewart), read_json(args.force),
                            read_table(args.force_table, FORCE_SCHEMA), gs, data=args.data)
    write_ledger(claims, args.claims, log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
