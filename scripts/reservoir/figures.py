"""Figures of the reservoir chapter: attribute scatter, best/worst logs, per-well correlation,
and, when those methods ran, the stepwise validation-error curve and the local depth-layer
estimator."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_table
from ipsw9.plotting import save_figure
from ipsw9.reservoir import figures
from ipsw9.reservoir.evaluation import DEFAULT_TUNING, design_matrix
from ipsw9.reservoir.models import LocalLayerEstimator, StepwiseRegression
from ipsw9.reservoir.tables import PREDICTIONS_SCHEMA, SCORES_SCHEMA, read_dataset


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--predictions", required=True)
    ap.add_argument("--scores", required=True)
    ap.add_argument("--scatter", required=True, help="Figure 5.9 (.png)")
    ap.add_argument("--logs", required=True, help="best/worst logs (.png)")
    ap.add_argument("--correlation", required=True, help="per-well correlation (.png)")
    ap.add_argument("--stepwise-chosen", help="stepwise hyperparameters (.json)")
    ap.add_argument("--curve", help="validation-error curve (.png)")
    ap.add_argument("--local-chosen", help="local_layer hyperparameters (.json)")
    ap.add_argument("--plane", help="Figures 5.14-5.15 (.png)")
    ap.add_argument("--local-log", help="Figure 5.16 (.png)")
    args = ap.parse_args(argv)
    configure_logging()
    with open(args.meta) as fh:
        meta = json.load(fh)
    ds = read_dataset(args.dataset, meta)
    syn = bool(meta["synthetic"])
    target = meta["target"]
    preds = read_table(args.predictions, PREDICTIONS_SCHEMA)
    scores = read_table(args.scores, SCORES_SCHEMA)
    save_figure(figures.attribute_scatter(ds.table, ds.features, target, syn), args.scatter)
    save_figure(figures.best_worst_logs(preds, scores, target, syn), args.logs)
    save_figure(figures.correlation_by_well(scores, syn), args.correlation)
    tuning = args.params.get("tuning", {})
    if args.curve:
        with open(args.stepwise_chosen) as fh:
            chosen = json.load(fh)
        save_figure(_stepwise_curve(ds, meta, chosen, {**DEFAULT_TUNING["stepwise"],
                                                       **tuning.get("stepwise", {})}, syn),
                    args.curve)
    if args.plane:
        with open(args.local_chosen) as fh:
            chosen = json.load(fh)
        t = {**DEFAULT_TUNING["local_layer"], **tuning.get("local_layer", {})}
        plane, log_fig = _local_figures(ds, preds, scores, chosen, t, target, syn)
        save_figure(plane, args.plane)
        save_figure(log_fig, args.local_log)
    return 0


def _stepwise_curve(ds, meta, chosen, tuning, syn):
    L = int(tuning["operator_length"])
    curves = {f"operator length {L}": chosen["chapter"]}
    if L != 1:
        one = StepwiseRegression(operator_length=1, prewhitening=tuning["prewhitening"],
                                 max_attributes=tuning["max_attributes"]).fit(
            ds.X, ds.y, wells=ds.wells)
        curves["operator length 1"] = {
            "order": [ds.features[i] for i in one.order_],
            "training_error": one.training_error_.tolist(),
            "validation_error": one.validation_error_.tolist()}
    return figures.validation_curve(curves, ds.features, meta["target_std"], syn)


def _local_figures(ds, preds, scores, chosen, tuning, target, syn):
    # Predict the well nearest the centre of the field from the others (Figure 5.14).
    wxy = ds.table.groupby("well", sort=True)[["x_m", "y_m"]].first().reset_index()
    xy = wxy[["x_m", "y_m"]].to_numpy()
    held = str(wxy["well"].iloc[int(np.argmin(np.hypot(*(xy - xy.mean(axis=0)).T)))])
    alpha = chosen["nested"].get(held, {}).get("alpha", chosen["chapter"]["best"]["alpha"])
    X = design_matrix(ds, "local_layer")
    train = ds.wells != held
    est = LocalLayerEstimator(layer_ms=tuning["layer_ms"], alpha=alpha,
                              min_wells=tuning["min_wells"],
                              plane_min_wells=tuning["plane_min_wells"]).fit(X[train],
                                                                             ds.y[train])
    t_plane = float(np.median(ds.table.loc[~train, "time_ms"]))
    pad = 0.05 * np.ptp(xy, axis=0)
    gx = np.linspace(xy[:, 0].min() - pad[0], xy[:, 0].max() + pad[0], 80)
    gy = np.linspace(xy[:, 1].min() - pad[1], xy[:, 1].max() + pad[1], 80)
    surf = est.surface(t_plane, gx, gy)
    in_layer = (np.floor(ds.table["time_ms"] / tuning["layer_ms"])
                == np.floor(t_plane / tuning["layer_ms"]))
    vals = (ds.table[in_layer & train].groupby("well")[["x_m", "y_m", "target"]].mean()
            .rename(columns={"target": "value"}).reset_index())
    plane = figures.local_layer_figure(wxy, held, gx, gy, surf, vals, t_plane, target, syn)
    sc = scores[(scores["method"] == "local_layer") & (scores["protocol"] == "nested")]
    r = float(sc.loc[sc["well"] == held, "correlation"].iloc[0])
    lp = preds[(preds["method"] == "local_layer") & (preds["protocol"] == "nested")]
    return plane, figures.local_layer_log(lp, held, r, target, syn)


if __name__ == "__main__":
    raise SystemExit(main())
