"""Every method of the chapter under both validation protocols, by name.

Methods are named ``mlr``, ``grnn``, ``rbfn``, ``rbfn_exact``, ``gam``, ``spline``,
``local_layer`` and ``stepwise`` in every output.  ``rbfn`` is the ridge-regularised network,
i.e. Gaussian kernel ridge regression (ridge from the tuning grid); ``rbfn_exact`` is the
chapter's exact interpolation ``Φ w = t`` of (5.7)-(5.8).  Single-attribute multilinear
regressions, the baselines that show how much one attribute carries, are named
``baseline:<attribute>`` (:func:`single_attribute_baselines`).  For each, :func:`evaluate_method` returns the leave-one-well-out
predictions and per-well scores under

- ``nested``: hyperparameters chosen by an inner LOWO on the training wells only (GAM: by
  default pygam's GCV grid search on the training wells, ``inner: lowo`` for an inner LOWO;
  stepwise: its own validation curve over the training wells);
- ``chapter``: hyperparameters chosen on the same outer LOWO score that is reported (what the
  chapter did), so the difference measures the optimism of that protocol.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.reservoir.data import Dataset
from ipsw9.reservoir.models import (
    GAM,
    GRNN,
    LocalLayerEstimator,
    MultilinearRegression,
    RBFNetwork,
    SplineInterpolant,
    StepwiseRegression,
)
from ipsw9.reservoir.tables import (
    BASELINE_PREFIX,
    METHODS,
    PUBLISHED_MEAN_CORRELATION,
    is_method_name,
)
from ipsw9.reservoir.validation import WellSearch, leave_one_well_out, per_well_scores

__all__ = ["BASELINE_PREFIX", "METHODS", "PUBLISHED_MEAN_CORRELATION", "LocalPlane",
           "MethodResult", "design_matrix", "detrended_scores", "evaluate_method",
           "is_method_name", "local_layer_plane", "make_searches", "single_attribute_baselines",
           "training_size_curve"]


def design_matrix(dataset: Dataset, method: str) -> np.ndarray:
    """``X`` for a method: the attributes ``(N, M)``; for ``local_layer`` ``(x_m, y_m, time_ms)``."""
    if method == "local_layer":
        if not dataset.has_coordinates:
            raise ValueError("local_layer needs well coordinates (columns x_m, y_m)")
        return dataset.table[["x_m", "y_m", "time_ms"]].to_numpy(dtype=float)
    return dataset.X


def make_searches(method: str, tuning: Mapping[str, Any], criterion: str
                  ) -> tuple[Any, Any]:
    """``(nested_estimator, chapter_search)`` for a method from its tuning section.

    ``tuning`` is the complete section ``reservoir.tuning.<method>`` (the schema fills its
    defaults; nothing is defaulted here) and ``criterion`` the config's ``criterion``.
    """
    t = tuning
    if method == "mlr":
        search = WellSearch(MultilinearRegression(), {"prewhitening": t["prewhitening"]},
                            criterion=criterion)
        return search, clone_search(search)
    if method == "grnn":
        search = WellSearch(GRNN(), {"sigma": t["sigma"]}, per_feature="sigma",
                            factors=t["factors"], n_sweeps=t["n_sweeps"], criterion=criterion)
        return search, clone_search(search)
    if method == "rbfn":
        search = WellSearch(RBFNetwork(), {"sigma": t["sigma"], "ridge": t["ridge"]},
                            criterion=criterion)
        return search, clone_search(search)
    if method == "rbfn_exact":  # (5.8) solved exactly: no ridge
        search = WellSearch(RBFNetwork(ridge=0.0), {"sigma": t["sigma"]}, criterion=criterion)
        return search, clone_search(search)
    if method == "gam":
        if t["inner"] == "lowo":  # inner LOWO over the λ grid (slower, ~50x fits)
            nested = WellSearch(GAM(n_splines=t["n_splines"]), {"lam": t["lam"]},
                                criterion=criterion)
        else:  # pygam's GCV grid search on the training wells
            nested = GAM(lam=None, n_splines=t["n_splines"], lam_grid=t["lam"])
        chapter = WellSearch(GAM(n_splines=t["n_splines"]), {"lam": t["lam"]},
                             criterion=criterion)
        return nested, chapter
    if method == "spline":
        search = WellSearch(SplineInterpolant(prewhitening=t["prewhitening"]),
                            {"alpha": t["alpha"], "beta": t["beta"]}, criterion=criterion)
        return search, clone_search(search)
    if method == "local_layer":
        search = WellSearch(LocalLayerEstimator(layer_ms=t["layer_ms"], min_wells=t["min_wells"],
                                                plane_min_wells=t["plane_min_wells"]),
                            {"alpha": t["alpha"]}, criterion=criterion)
        return search, clone_search(search)
    if method == "stepwise":
        base = StepwiseRegression(operator_length=t["operator_length"],
                                  prewhitening=t["prewhitening"],
                                  max_attributes=t["max_attributes"])
        return base, base  # chapter: n chosen by the all-wells curve (set in evaluate_method)
    raise ValueError(f"unknown method {method!r}; choose from {list(METHODS)}")


def clone_search(search: WellSearch) -> WellSearch:
    from sklearn.base import clone

    return clone(search)


@dataclass
class MethodResult:
    """Predictions ``(method, protocol, well, time_ms, true, predicted)``, per-well scores
    ``(method, protocol, well, n, correlation, l2_error_sigma, l1_error_sigma)`` and the chosen
    hyperparameters (``nested``: per held-out well; ``chapter``: one set)."""

    predictions: pd.DataFrame
    scores: pd.DataFrame
    params: dict[str, Any]

    def summary_frame(self) -> pd.DataFrame:
        """Mean per-well scores of each (method, protocol), with the number of wells."""
        g = self.scores.groupby(["method", "protocol"], sort=True)
        out = g[["correlation", "l2_error_sigma", "l1_error_sigma"]].mean()
        return out.assign(n_wells=g["well"].nunique())


def _stepwise_curve(est: Any, features: list[str]) -> dict[str, Any]:
    return {"order": [features[i] for i in est.order_],
            "training_error": est.training_error_.tolist(),
            "validation_error": est.validation_error_.tolist()}


def evaluate_method(dataset: Dataset, method: str, tuning: Mapping[str, Any],
                    criterion: str) -> MethodResult:
    """Run ``method`` under the nested and chapter protocols on ``dataset``.

    ``tuning``: the method's complete config section; ``criterion``: the config's.  For
    ``stepwise`` the chosen parameters also hold the all-wells validation curves of the
    configured operator length and of length 1 (Figure: validation-error curve), so the figure
    step draws them without refitting.
    """
    X = design_matrix(dataset, method)
    y = dataset.y
    wells = dataset.wells
    target_std = float(np.std(y, ddof=1))
    nested_est, chapter_est = make_searches(method, tuning, criterion)
    nested = leave_one_well_out(nested_est, X, y, wells, target_std=target_std)
    if method == "stepwise":
        # EMERGE: order and number of attributes from the validation curve over all wells.
        full = chapter_est.fit(X, y, wells=wells)
        n_best = int(full.n_selected_)
        fixed = StepwiseRegression(**{**chapter_est.get_params(), "n_attributes": n_best})
        chapter_pred = leave_one_well_out(fixed, X, y, wells,
                                          target_std=target_std).predictions
        features = list(dataset.features)
        chapter_params: dict[str, Any] = {"n_attributes": n_best, **_stepwise_curve(full, features)}
        L = int(tuning["operator_length"])
        curves = {f"operator length {L}": _stepwise_curve(full, features)}
        if L != 1:
            one = StepwiseRegression(**{**chapter_est.get_params(), "operator_length": 1})
            curves["operator length 1"] = _stepwise_curve(one.fit(X, y, wells=wells), features)
        chapter_params["curves"] = curves
    else:
        chapter_est.fit(X, y, wells)
        chapter_pred = chapter_est.cv_predictions_
        chapter_params = {"best": chapter_est.best_params_,
                          "candidates": chapter_est.cv_results_.to_dict(orient="records")}
    chapter_scores = per_well_scores(y, chapter_pred, wells, target_std)
    preds, scores = [], []
    for protocol, pred, sc in (("nested", nested.predictions, nested.scores),
                               ("chapter", chapter_pred, chapter_scores)):
        preds.append(pd.DataFrame({
            "method": method, "protocol": protocol, "well": wells,
            "time_ms": dataset.table["time_ms"].to_numpy(float), "true": y, "predicted": pred}))
        scores.append(sc.assign(method=method, protocol=protocol))
    score_df = pd.concat(scores, ignore_index=True)[
        ["method", "protocol", "well", "n", "correlation", "l2_error_sigma", "l1_error_sigma"]]
    nested_params = nested.fold_params
    return MethodResult(pd.concat(preds, ignore_index=True), score_df,
                        {"nested": nested_params, "chapter": chapter_params})


def single_attribute_baselines(dataset: Dataset) -> MethodResult:
    """Leave-one-well-out of an ordinary least-squares line on each attribute alone.

    Method ``baseline:<attribute>``.  With no hyperparameter nothing is chosen on the reported
    score, so the ``chapter`` protocol equals ``nested``; both are written so every method has
    both protocols.  On Poseidon ``bg_vel`` (the migration velocity) alone scores almost as
    well as every seismic method, which shows how much of their score is the velocity trend.
    """
    y, wells = dataset.y, dataset.wells
    target_std = float(np.std(y, ddof=1))
    preds, scores = [], []
    for j, name in enumerate(dataset.features):
        res = leave_one_well_out(MultilinearRegression(), dataset.X[:, [j]], y, wells,
                                 target_std=target_std)
        method = f"{BASELINE_PREFIX}{name}"
        for protocol in ("nested", "chapter"):
            preds.append(pd.DataFrame({
                "method": method, "protocol": protocol, "well": wells,
                "time_ms": dataset.table["time_ms"].to_numpy(float), "true": y,
                "predicted": res.predictions}))
            scores.append(res.scores.assign(method=method, protocol=protocol))
    score_df = pd.concat(scores, ignore_index=True)[
        ["method", "protocol", "well", "n", "correlation", "l2_error_sigma", "l1_error_sigma"]]
    return MethodResult(pd.concat(preds, ignore_index=True), score_df, {})


def detrended_scores(predictions: pd.DataFrame) -> pd.DataFrame:
    """Per-well correlation of prediction and truth before and after removing each well's
    linear trend in time from both.

    A log's slow trend with depth (compaction; the migration velocity) is shared by every
    attribute that follows depth, so the raw correlation credits a method for the trend; the
    detrended one scores only what it adds within the well.

    Returns ``method, protocol, well, n, correlation, correlation_detrended``.
    """
    df = predictions
    keys = ["method", "protocol", "well"]
    codes, uniques = pd.factorize(pd.MultiIndex.from_frame(df[keys]))
    k = len(uniques)
    t = df["time_ms"].to_numpy(float)
    n = np.bincount(codes, minlength=k).astype(float)

    def centred(v: np.ndarray) -> np.ndarray:
        return v - (np.bincount(codes, v, k) / n)[codes]

    tc = centred(t)
    stt = np.bincount(codes, tc * tc, k)
    out = {}
    for label, detrend in (("correlation", False), ("correlation_detrended", True)):
        a = centred(df["true"].to_numpy(float))
        b = centred(df["predicted"].to_numpy(float))
        if detrend:  # subtract the within-well least-squares line in time
            with np.errstate(invalid="ignore", divide="ignore"):
                a = a - (np.bincount(codes, a * tc, k) / stt)[codes] * tc
                b = b - (np.bincount(codes, b * tc, k) / stt)[codes] * tc
        sab, saa, sbb = (np.bincount(codes, u * v, k) for u, v in ((a, b), (a, a), (b, b)))
        with np.errstate(invalid="ignore", divide="ignore"):
            r = sab / np.sqrt(saa * sbb)
        out[label] = np.where((saa > 0) & (sbb > 1e-24 * np.maximum(saa, 1e-300)), r, np.nan)
    frame = uniques.to_frame(index=False)
    frame.columns = keys
    return frame.assign(n=n.astype(np.int64), **out).sort_values(keys, ignore_index=True)


def training_size_curve(dataset: Dataset, sizes: list[int], *, grnn_sigma: Any,
                        rbf_sigma: float, seeds: tuple[int, ...]) -> pd.DataFrame:
    """GRNN (5.9) against the exactly interpolating RBFN (5.7)-(5.8) as training points shrink.

    Section 5.3.2: "the two methods give similar results for large numbers of training points,
    but RBFN is superior when the number of points is small".  For every held-out well, size
    ``n`` and seed, ``n`` training samples are drawn without replacement from the other wells
    (sizes are capped at the smallest training set over the folds, so every fold uses the same
    ``n``); both networks are fitted with fixed widths (the chapter-protocol choices) and
    scored on the held-out well.

    Returns ``method, n_train, seed, well, correlation`` (Pearson r within the well).
    """
    X, y, wells = dataset.X, dataset.y, dataset.wells
    rows = []
    names = np.unique(wells)
    cap = int(min((wells != w).sum() for w in names))
    for well in names:
        test = wells == well
        train = np.flatnonzero(~test)
        for n in sorted({min(int(s), cap) for s in sizes}):
            for seed in seeds:
                pick = np.random.default_rng([seed, n]).choice(train, n, replace=False)
                for name, est in (("grnn", GRNN(sigma=grnn_sigma)),
                                  ("rbfn_exact", RBFNetwork(sigma=rbf_sigma, ridge=0.0))):
                    pred = est.fit(X[pick], y[pick]).predict(X[test])
                    sc = per_well_scores(y[test], pred, wells[test])
                    rows.append({"method": name, "n_train": n,
                                 "seed": int(seed), "well": str(well),
                                 "correlation": float(sc["correlation"].iloc[0])})
    return pd.DataFrame(rows)


@dataclass
class LocalPlane:
    """Figures 5.14-5.16 of the local depth-layer estimator for one held-out well.

    ``wells``: ``well, x_m, y_m, role`` (``held_out`` or ``training``); ``grid``: the fitted
    layer spline on a regular grid, long form ``x_m, y_m, value``; ``layer_values``: the
    training wells' mean target in that layer (``well, x_m, y_m, value``); ``held_out``, the
    plane's ``time_ms``, the ``alpha`` used (the nested choice for that well) and the held-out
    well's correlation under the nested protocol.
    """

    wells: pd.DataFrame
    grid: pd.DataFrame
    layer_values: pd.DataFrame
    held_out: str
    time_ms: float
    alpha: float
    correlation: float

    def summary_frame(self) -> pd.DataFrame:
        """One row: the held-out well, plane time, alpha, correlation and grid size."""
        return pd.DataFrame([{"held_out": self.held_out, "time_ms": self.time_ms,
                              "alpha": self.alpha, "correlation": self.correlation,
                              "n_grid": len(self.grid)}])



def local_layer_plane(dataset: Dataset, chosen: Mapping[str, Any], scores: pd.DataFrame,
                      tuning: Mapping[str, Any], n_grid: int = 80) -> LocalPlane:
    """Refit the local depth-layer estimator for the well nearest the field's centre (held
    out, Figure 5.14) with its nested ``alpha`` and evaluate its layer spline at the median
    time of that well on an ``n_grid`` x ``n_grid`` grid spanning the wells plus 5 % (5.15).

    ``chosen``: the method's chosen hyperparameters (``evaluate_method(...).params``);
    ``scores``: its per-well scores; ``tuning``: ``reservoir.tuning.local_layer``.
    """
    t = dataset.table
    wxy = t.groupby("well", sort=True)[["x_m", "y_m"]].first().reset_index()
    xy = wxy[["x_m", "y_m"]].to_numpy()
    held = str(wxy["well"].iloc[int(np.argmin(np.hypot(*(xy - xy.mean(axis=0)).T)))])
    nested = chosen["nested"]
    alpha = float(nested[held]["alpha"] if held in nested else chosen["chapter"]["best"]["alpha"])
    X = design_matrix(dataset, "local_layer")
    train = dataset.wells != held
    est = LocalLayerEstimator(layer_ms=tuning["layer_ms"], alpha=alpha,
                              min_wells=tuning["min_wells"],
                              plane_min_wells=tuning["plane_min_wells"]).fit(X[train],
                                                                             dataset.y[train])
    t_plane = float(np.median(t.loc[~train, "time_ms"]))
    pad = 0.05 * np.ptp(xy, axis=0)
    gx = np.linspace(xy[:, 0].min() - pad[0], xy[:, 0].max() + pad[0], n_grid)
    gy = np.linspace(xy[:, 1].min() - pad[1], xy[:, 1].max() + pad[1], n_grid)
    surf = est.surface(t_plane, gx, gy)
    xx, yy = np.meshgrid(gx, gy)
    layer = tuning["layer_ms"]
    in_layer = np.floor(t["time_ms"] / layer) == np.floor(t_plane / layer)
    vals = (t[in_layer & train].groupby("well")[["x_m", "y_m", "target"]].mean()
            .rename(columns={"target": "value"}).reset_index())
    sc = scores[(scores["method"] == "local_layer") & (scores["protocol"] == "nested")]
    r = float(sc.loc[sc["well"] == held, "correlation"].iloc[0])
    wells = wxy.assign(role=np.where(wxy["well"] == held, "held_out", "training"))
    return LocalPlane(wells, pd.DataFrame({"x_m": xx.ravel(), "y_m": yy.ravel(),
                                           "value": surf.ravel()}),
                      vals, held, t_plane, alpha, r)
