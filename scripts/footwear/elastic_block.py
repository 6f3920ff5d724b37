"""Section 2.4: force-response matrix A of the elastic block, its verification, the comparison
with the chapter's printed A and cond(A) = 147.7, and the incompressible limit (B-bar)."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear.elastic_block import elastic_block_study
from ipsw9.io import write_json


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--json", required=True, help="elastic_block.json (deterministic)")
    ap.add_argument("--timing", required=True, help="wall-clock seconds (.json)")
    args = ap.parse_args(argv)
    log = configure_logging()
    doc, timing = elastic_block_study(**args.params)
    write_json(doc, args.json)
    write_json(timing, args.timing)
    gc, inc = doc["grid_convergence"], doc["incompressible"]
    log.info("A(n=%d) cond %.2f; Richardson cond %.2f; chapter 147.7; grids %s took %s s",
             doc["standard"]["n"], doc["standard"]["cond"], gc["richardson_cond"], gc["n"],
             [round(t, 2) for t in timing["grid_convergence"]["seconds"]])
    log.info("nu -> 0.5: cond Q1 %s, B-bar %s", [round(c, 2) for c in inc["cond_q1"]],
             [round(c, 2) for c in inc["cond_bbar"]])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
