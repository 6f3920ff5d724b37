"""Validate the chapter's input panel and write it in the canonical long form.

Sources: a long panel (Parquet/CSV: date, asset, return, factor columns), a Kenneth French
industry portfolio file, or the 200-stock S&P 500 return panel.
"""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.french import industry_panel, sp500_panel
from ipsw9.equity.panel import delisting_months, load_panel, panel_to_frame, restrict
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--source", choices=("panel", "french", "sp500"), required=True)
    parser.add_argument("--data", required=True, help="the input file")
    parser.add_argument("--synthetic", action="store_true", help="input is the generator's")
    parser.add_argument("--panel", required=True, help="output long panel (Parquet)")
    parser.add_argument("--info", required=True, help="output description (JSON)")
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    if args.source == "panel":
        panel = restrict(load_panel(args.data, p["factors"]), p["start"], p["end"])
    elif args.source == "french":
        panel = industry_panel(args.data, weighting=p["french_weighting"], start=p["start"],
                               end=p["end"])
    else:
        panel = sp500_panel(args.data, start=p["start"], end=p["end"])
    write_table(panel_to_frame(panel), args.panel)
    T, N, K = panel.shape
    info = {"source": args.source, "input": args.data, "synthetic": bool(args.synthetic),
            "n_months": T, "n_assets": N, "n_factors": K,
            "factors": list(panel.factor_names),
            "first_month": str(panel.dates[0])[:10], "last_month": str(panel.dates[-1])[:10],
            "missing_returns": float(np.isnan(panel.returns).mean()),
            "missing_factor_values": float(np.isnan(panel.factors).mean()),
            # Stocks that leave the panel before it ends (held to their last return); 0 for
            # a survivor universe such as the S&P 500 file.
            "n_delisted": int(delisting_months(panel.returns, panel.factors).sum())}
    write_json(info, args.info)
    log.info("panel %s: %d months x %d assets x %d factors", args.source, T, N, K)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
