"""Tail dynamics of sections 1.3-1.4: block-model modes per taxon, convergence, driven motion."""

from __future__ import annotations

import argparse

import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs import tail as tl
from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.dinosaurs.tables import CONVERGENCE, MODE_SHAPES, SIMULATION, SYNCHRONY, TAIL_MODES
from ipsw9.io import read_table, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--measurements", required=True, help="validated measurements")
    for name in ("modes", "shapes", "convergence", "synchrony", "simulation"):
        parser.add_argument(f"--{name}", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    df = read_table(args.measurements, MEASUREMENTS)
    template = tl.tail_material(p)
    log.info("effective modulus of the column %.3g Pa", template.e_effective)

    modes, shapes = tl.taxon_modes(df, template, n_blocks=p["n_blocks"], n_modes=p["n_modes"])
    write_table(modes, args.modes, TAIL_MODES)
    sync = pd.concat([tl.synchrony_tests(modes, band=p["synchrony_band"]),
                      tl.synchrony_requirements(modes, template)], ignore_index=True)
    write_table(sync, args.synchrony, SYNCHRONY)
    for r in sync.itertuples():
        log.info("%s %s: %.3g (p = %s)", r.group, r.statistic, r.estimate, r.p_value)

    conv = tl.convergence_table(template, p["convergence_blocks"], n_modes=p["n_modes"],
                                fe_elements=p["fe_elements"])
    write_table(conv, args.convergence, CONVERGENCE)
    worst = conv[conv["n_blocks"] == conv["n_blocks"].max()]["relative_error"].abs().max()
    log.info("largest relative error at N = %d: %.2e", conv["n_blocks"].max(), worst)

    reps = tl.representative_taxa(df)
    write_table(tl.mode_shape_table(df, shapes, reps), args.shapes, MODE_SHAPES)
    sim = tl.drive_cases(df, template, reps, sim_blocks=p["sim_blocks"],
                         damping_ratio=p["damping_ratio"], n_strides=p["n_strides"],
                         resonant_periods=p["resonant_periods"],
                         yaw_amplitude_rad=p["yaw_amplitude_rad"],
                         resonant_yaw_amplitude_rad=p["resonant_yaw_amplitude_rad"])
    write_table(sim, args.simulation, SIMULATION)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
