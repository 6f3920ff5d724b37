"""The chapter's static split (section 4.4): fit every model on the training months, backtest
it on the training and test months, and slice the GA objective through its optimum (Fig. 4.2).
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.equity.backtest import coordinate_slices, run_backtest, top_quantile_excess
from ipsw9.equity.metrics import performance
from ipsw9.equity.models import MODELS, make_model
from ipsw9.equity.panel import Design
from ipsw9.equity.tables import split_rows

__all__ = ["StaticFit", "fit_static", "objective_slices"]


@dataclass
class StaticFit:
    """Outputs of :func:`fit_static`: the tables of ``fit_equity`` (long form, see
    :mod:`ipsw9.equity.tables`), its description ``info`` (deterministic) and the wall-clock
    fit time of each model in ``timing`` (kept apart: it differs run to run)."""

    weights: pd.DataFrame
    returns: pd.DataFrame
    metrics: pd.DataFrame
    band: pd.DataFrame
    slices: pd.DataFrame
    info: dict[str, Any]
    timing: dict[str, float] = field(default_factory=dict)

    def summary_frame(self) -> pd.DataFrame:
        """Test-period metrics, one row per model, one column per metric."""
        m = self.metrics[self.metrics["period"] == "test"]
        return m.pivot(index="model", columns="metric", values="value").reindex(
            [x for x in MODELS if x in set(m["model"])])


def _metric_rows(model: str, period: str, res) -> list[dict]:
    perf = performance(res.portfolio, res.index, spread=res.spread, ic=res.ic,
                       turnover=res.turnover)
    return [{"model": model, "metric": k, "value": v, "period": period} for k, v in perf.items()]


def objective_slices(train: Design, w0: np.ndarray, bounds: tuple[float, float],
                     n_points: int, quantile: float) -> pd.DataFrame:
    """Figure 4.2's table: the training objective (mean monthly top-quantile excess return)
    along each weight, on ``n_points`` values spanning ``bounds``, through ``w0``.

    Columns ``factor``, ``weight`` (the varied component), ``objective``, ``optimum`` (w0's
    component), ``K * n_points`` rows.
    """
    grid = np.linspace(float(bounds[0]), float(bounds[1]), int(n_points))
    obj = coordinate_slices(train.X, train.R, train.valid, w0, grid, quantile)
    K, P = obj.shape
    return pd.DataFrame({"factor": np.repeat(train.factor_names, P), "weight": np.tile(grid, K),
                         "objective": obj.reshape(-1), "optimum": np.repeat(w0, P)})


def fit_static(d: Design, *, split: Mapping[str, Any], strategy: Mapping[str, Any],
               models: Mapping[str, Mapping[str, Any]], slice_points: int) -> StaticFit:
    """Fit each of :data:`MODELS` on the training rows of the static split and backtest it.

    ``split``, ``strategy``, ``models`` and ``slice_points`` are the config sections of the
    same names.  Both the top-quantile rule (the chapter's) and the client's band rule are
    backtested on the training and on the test months.
    """
    tr, te = split_rows(d.n_months, split["train_months"], split["test_months"])
    train = d.slice(tr)
    q, cost = strategy["quantile"], strategy["cost_bps"]
    weights, returns, metrics, band = [], [], [], []
    info: dict[str, Any] = {"models": {}}
    timing: dict[str, float] = {}
    fitted = {}
    for name in MODELS:
        t0 = time.perf_counter()
        model = make_model(name, models[name], quantile=q).fit(train.X, train.R, train.valid)
        timing[name] = time.perf_counter() - t0
        fitted[name] = model
        weights += [{"model": name, "factor": f, "weight": w}
                    for f, w in zip(d.factor_names, model.weights_)]
        for period, rows in (("train", tr), ("test", te)):
            part = d.slice(rows)
            S = model.predict(part.X)
            res = run_backtest(S, part.R, part.valid, strategy="top_quantile", quantile=q,
                               cost_bps=cost)
            metrics += _metric_rows(name, period, res)
            returns.append(pd.DataFrame({
                "model": name, "date": part.dates, "period": period,
                "portfolio": res.portfolio, "index": res.index, "excess": res.excess,
                "turnover": res.turnover, "spread": res.spread, "ic": res.ic}))
            bres = run_backtest(S, part.R, part.valid, strategy="band", quantile=q,
                                sell_below=strategy["sell_below"], cost_bps=cost)
            band += _metric_rows(name, period, bres)
        entry: dict[str, Any] = {}
        if name == "ga":
            entry.update(fitness=model.fitness_, history=model.history_[::10].tolist())
        if name == "nn":
            entry.update(inputs=[d.factor_names[i] for i in model.inputs_],
                         input_correlations=model.input_correlations_.tolist(),
                         final_loss=float(model.loss_history_[-1]))
        if name in ("nnls", "nnls_rank"):
            entry.update(residual_norm=float(model.residual_norm_))
        info["models"][name] = entry

    ga = fitted["ga"]
    slices = objective_slices(train, ga.weights_, models["ga"]["bounds"], slice_points, q)
    info["ga_objective_at_optimum"] = float(
        top_quantile_excess(train.X, train.R, train.valid, ga.weights_[None], q)[0])
    info["slice_max_objective"] = float(slices["objective"].max())
    info["train_dates"] = [str(train.dates[0])[:10], str(train.dates[-1])[:10]]
    info["test_dates"] = [str(d.dates[te][0])[:10], str(d.dates[te][-1])[:10]]
    return StaticFit(pd.DataFrame(weights), pd.concat(returns, ignore_index=True),
                     pd.DataFrame(metrics), pd.DataFrame(band), slices, info, timing)
