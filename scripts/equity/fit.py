"""Static 113/36 split of chapter 4: fit ga, nn, nnls, nnls_rank, equal_weight; backtest; slices
of the GA objective (Figure 4.2).  Fit times go to their own file (--timing): every other
output is the same run to run."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.static import fit_static
from ipsw9.equity.tables import METRICS_TABLE, RETURNS, SLICES, WEIGHTS
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--panel", required=True)
    for flag in ("weights", "returns", "metrics", "band-metrics", "slices", "fit-info",
                 "timing"):
        parser.add_argument(f"--{flag}", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    fit = fit_static(design(load_panel(args.panel), winsor=p["winsor"]), split=p["split"],
                     strategy=p["strategy"], models=p["models"], slice_points=p["slice_points"])
    for name, secs in fit.timing.items():
        log.info("%s fitted in %.2f s", name, secs)
    write_table(fit.weights, args.weights, WEIGHTS)
    write_table(fit.returns, args.returns, RETURNS)
    write_table(fit.metrics, args.metrics, METRICS_TABLE)
    write_table(fit.band, args.band_metrics, METRICS_TABLE)
    write_table(fit.slices, args.slices, SLICES)
    write_json(fit.info, args.fit_info)
    write_json({"fit_seconds": fit.timing}, args.timing)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
