"""Figures 5.14-5.16's data: the local depth-layer estimator refitted without the well nearest
the field's centre (its nested alpha), its layer spline on a grid, the training wells' values."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, read_table, write_json, write_table
from ipsw9.reservoir.evaluation import local_layer_plane
from ipsw9.reservoir.tables import SCORES_SCHEMA, read_dataset


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--scores", required=True, help="local_layer_scores.parquet")
    ap.add_argument("--chosen", required=True, help="local_layer_chosen.json")
    ap.add_argument("--wells", required=True, help="well positions and roles (.parquet)")
    ap.add_argument("--grid", required=True, help="layer spline on a grid (.parquet)")
    ap.add_argument("--layer-values", required=True, help="wells' layer means (.parquet)")
    ap.add_argument("--info", required=True, help="held-out well, time, alpha, r (.json)")
    args = ap.parse_args(argv)
    log = configure_logging()
    plane = local_layer_plane(read_dataset(args.dataset, read_json(args.meta)),
                              read_json(args.chosen), read_table(args.scores, SCORES_SCHEMA),
                              args.params["tuning"])
    write_table(plane.wells, args.wells)
    write_table(plane.grid, args.grid)
    write_table(plane.layer_values, args.layer_values)
    write_json(plane.summary_frame().iloc[0].to_dict(), args.info)
    log.info("local plane: held-out well %s at %.0f ms (alpha %g, r %.3f)", plane.held_out,
             plane.time_ms, plane.alpha, plane.correlation)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
