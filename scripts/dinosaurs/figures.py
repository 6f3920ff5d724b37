"""Figures of chapter 1 (drawing code in ipsw9.dinosaurs.figures): Figures 1.4 and 1.5, tail
mode shapes, frequency ratios, the driven tail and, with real limb data, the limb scaling."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs import figures as fg
from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.dinosaurs.limbs import read_masstimate
from ipsw9.dinosaurs.tables import (
    BANDS,
    INVARIANTS,
    MODE_SHAPES,
    SCALING,
    SIMULATION,
    TAIL_MODES,
)
from ipsw9.io import read_table
from ipsw9.plotting import save_figure

FIGURES = ("fig_1_4", "fig_1_5", "fig_tail_modes", "fig_frequency_ratio", "fig_tail_simulation")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    for name in ("measurements", "scaling", "bands", "invariants", "modes", "shapes",
                 "simulation"):
        parser.add_argument(f"--{name}", required=True)
    parser.add_argument("--limbs", default=None, help="MASSTIMATE table (with --limb-fits)")
    parser.add_argument("--limb-fits", default=None, help="limb_scaling.parquet")
    for name in FIGURES:
        parser.add_argument(f"--{name.replace('_', '-')}", required=True, help=f"{name}.png")
    parser.add_argument("--fig-limb-scaling", default=None, help="fig_limb_scaling.png")
    args = parser.parse_args(argv)
    log = configure_logging()
    label = args.params["data"]
    modes = read_table(args.modes, TAIL_MODES)
    figs = {
        "fig_1_4": lambda: fg.fig_1_4(read_table(args.measurements, MEASUREMENTS),
                                      read_table(args.scaling, SCALING),
                                      read_table(args.bands, BANDS), label),
        "fig_1_5": lambda: fg.fig_1_5(read_table(args.invariants, INVARIANTS), label),
        "fig_tail_modes": lambda: fg.fig_modes(read_table(args.shapes, MODE_SHAPES), modes,
                                               label),
        "fig_frequency_ratio": lambda: fg.fig_ratio(modes, label),
        "fig_tail_simulation": lambda: fg.fig_simulation(
            read_table(args.simulation, SIMULATION), label),
    }
    if args.fig_limb_scaling:
        if not (args.limbs and args.limb_fits):
            parser.error("--fig-limb-scaling needs --limbs and --limb-fits")
        figs["fig_limb_scaling"] = lambda: fg.fig_limb_scaling(
            read_masstimate(args.limbs), read_table(args.limb_fits, SCALING))
    for name, draw in figs.items():
        out = getattr(args, name)
        save_figure(draw(), out)
        log.info("wrote %s", out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
