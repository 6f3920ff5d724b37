"""Figures 4.1-4.5 of the proceedings and the adaptive-evaluation figures 4.6-4.8 (drawing in
ipsw9.equity.figures; this step reads the tables and saves the PNGs)."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging
from ipsw9.equity import figures as F
from ipsw9.io import read_json, read_table
from ipsw9.plotting import save_figure
from ipsw9.provenance import data_kind

INPUTS = ("weights", "returns", "metrics", "slices", "fit_info", "monitor", "monitor_info",
          "walk_forward", "pbo", "overfit_info", "panel_info")
OUTPUTS = tuple(f"fig_4_{i}" for i in range(1, 9))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    for key in INPUTS + OUTPUTS:
        parser.add_argument(f"--{key.replace('_', '-')}", required=True)
    parser.add_argument("--truth", default=None, help="generator truth (JSON), if synthetic")
    args = parser.parse_args(argv)
    configure_logging()
    tag = data_kind(read_json(args.panel_info)["synthetic"])
    meta = read_json(args.truth) if args.truth else None
    w = read_table(args.weights)
    ret = read_table(args.returns)
    figs = {
        "fig_4_1": F.weights_figure(w, "ga", "Figure 4.1: factor weights from the genetic "
                                    "algorithm", tag),
        "fig_4_2": F.slices_figure(read_table(args.slices), read_json(args.fit_info), tag),
        "fig_4_3": F.weights_figure(w, "nnls", "Figure 4.3: factor weights from non-negative "
                                    "least squares", tag),
        "fig_4_4": F.returns_figure(ret, tag),
        "fig_4_5": F.metrics_figure(read_table(args.metrics), tag),
        "fig_4_6": F.monitor_figure(read_table(args.monitor), read_json(args.monitor_info), meta,
                                    tag),
        "fig_4_7": F.adaptive_figure(read_table(args.walk_forward), ret, tag),
        "fig_4_8": F.pbo_figure(read_table(args.pbo), read_json(args.overfit_info), tag),
    }
    for key, fig in figs.items():
        save_figure(fig, getattr(args, key))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
