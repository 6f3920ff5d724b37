"""Figures of the reservoir chapter: attribute scatter, best/worst logs, per-well correlation,
and, when those methods ran, the stepwise validation-error curve and the local depth-layer
estimator (drawn from upstream outputs; nothing is refitted here)."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging
from ipsw9.io import read_json, read_table
from ipsw9.plotting import save_figure
from ipsw9.reservoir import figures
from ipsw9.reservoir.tables import PREDICTIONS_SCHEMA, SCORES_SCHEMA, read_dataset


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--predictions", required=True)
    ap.add_argument("--scores", required=True)
    ap.add_argument("--scatter", required=True, help="Figure 5.9 (.png)")
    ap.add_argument("--logs", required=True, help="best/worst logs (.png)")
    ap.add_argument("--correlation", required=True, help="per-well correlation (.png)")
    ap.add_argument("--stepwise-chosen", help="stepwise hyperparameters and curves (.json)")
    ap.add_argument("--curve", help="validation-error curve (.png)")
    for key in ("plane-wells", "plane-grid", "plane-layer-values", "plane-info"):
        ap.add_argument(f"--{key}", help="local_plane_reservoir's output")
    ap.add_argument("--plane", help="Figures 5.14-5.15 (.png)")
    ap.add_argument("--local-log", help="Figure 5.16 (.png)")
    args = ap.parse_args(argv)
    configure_logging()
    meta = read_json(args.meta)
    ds = read_dataset(args.dataset, meta)
    syn = bool(meta["synthetic"])
    target = meta["target"]
    preds = read_table(args.predictions, PREDICTIONS_SCHEMA)
    scores = read_table(args.scores, SCORES_SCHEMA)
    save_figure(figures.attribute_scatter(ds.table, ds.features, target, syn), args.scatter)
    save_figure(figures.best_worst_logs(preds, scores, target, syn), args.logs)
    save_figure(figures.correlation_by_well(scores, syn), args.correlation)
    if args.curve:
        curves = read_json(args.stepwise_chosen)["chapter"]["curves"]
        save_figure(figures.validation_curve(curves, ds.features, meta["target_std"], syn),
                    args.curve)
    if args.plane:
        info = read_json(args.plane_info)
        wells = read_table(args.plane_wells)
        grid = read_table(args.plane_grid)
        save_figure(figures.local_layer_figure_from_tables(
            wells, grid, read_table(args.plane_layer_values), str(info["held_out"]),
            float(info["time_ms"]), target, syn), args.plane)
        lp = preds[(preds["method"] == "local_layer") & (preds["protocol"] == "nested")]
        save_figure(figures.local_layer_log(lp, str(info["held_out"]),
                                            float(info["correlation"]), target, syn),
                    args.local_log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
