"""Leave-one-well-out validation (§5.2) and hyperparameter tuning inside the training wells.

The chapter judges each method by leaving each of the ``K`` wells out in turn, predicting it from
the other ``K - 1`` and reporting per-well correlation (and, for the spline, l2 and l1 errors in
units of the target's standard deviation, §5.5.3).  Its hyperparameters (σ, α, λ) were tuned on
that same LOWO score, which makes the reported numbers optimistic.  Here:

- :func:`leave_one_well_out` runs the outer loop for any estimator and scores each well;
- :class:`WellSearch` is a meta-estimator that picks hyperparameters by an inner LOWO on the wells
  it is fitted on; wrapped in :func:`leave_one_well_out` it gives the *nested* protocol, while
  ``WellSearch.fit`` on all wells and its ``cv_predictions_`` give the *chapter* protocol.
"""

from __future__ import annotations

import inspect
import itertools
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats
from sklearn.base import BaseEstimator, RegressorMixin, clone
from sklearn.utils.validation import check_is_fitted

from ipsw9.progress import progress

__all__ = [
    "LOWOResult",
    "WellSearch",
    "leave_one_well_out",
    "per_well_scores",
]


def _takes_wells(method: Any) -> bool:
    try:
        return "wells" in inspect.signature(method).parameters
    except (TypeError, ValueError):
        return False


def _fit(est: Any, X: np.ndarray, y: np.ndarray, wells: np.ndarray) -> Any:
    return est.fit(X, y, wells=wells) if _takes_wells(est.fit) else est.fit(X, y)


def _predict(est: Any, X: np.ndarray, wells: np.ndarray) -> np.ndarray:
    return est.predict(X, wells=wells) if _takes_wells(est.predict) else est.predict(X)


def per_well_scores(
    y: np.ndarray, pred: np.ndarray, wells: np.ndarray, target_std: float | None = None
) -> pd.DataFrame:
    """Per-well ``n, correlation, l2_error_sigma, l1_error_sigma`` (vectorised by bincount).

    ``l2_error_sigma = sqrt(mean((p - t)^2)) / σ`` and ``l1_error_sigma = mean|p - t| / σ`` with
    ``σ = target_std`` the sample standard deviation of the true target over all wells
    (§5.5.3; computed from ``y`` when None); the correlation is Pearson's r within the well
    (NaN if either series is constant).
    """
    y = np.asarray(y, float)
    pred = np.asarray(pred, float)
    codes, names = pd.factorize(np.asarray(wells), sort=True)
    k = len(names)
    target_std = float(np.std(y, ddof=1)) if target_std is None else float(target_std)
    n = np.bincount(codes, minlength=k).astype(float)
    my = np.bincount(codes, y, k) / n
    mp = np.bincount(codes, pred, k) / n
    dy = y - my[codes]
    dp = pred - mp[codes]
    sxy = np.bincount(codes, dy * dp, k)
    sxx = np.bincount(codes, dy * dy, k)
    syy = np.bincount(codes, dp * dp, k)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = sxy / np.sqrt(sxx * syy)
    r = np.where((sxx > 0) & (syy > 1e-24 * np.maximum(sxx, 1e-300)), r, np.nan)
    err = pred - y
    return pd.DataFrame({
        "well": names.astype(object), "n": n.astype(np.int64), "correlation": r,
        "l2_error_sigma": np.sqrt(np.bincount(codes, err**2, k) / n) / target_std,
        "l1_error_sigma": np.bincount(codes, np.abs(err), k) / n / target_std,
    })


@dataclass
class LOWOResult:
    """Outcome of a leave-one-well-out run.

    ``scores``: one row per well (see :func:`per_well_scores`); ``predictions`` ``(N,)`` in the
    input order; ``fold_params``: the hyperparameters each fold's estimator ended with
    (``best_params_`` of a :class:`WellSearch`), keyed by the held-out well.
    """

    scores: pd.DataFrame
    predictions: np.ndarray
    fold_params: dict[str, dict[str, Any]] = field(default_factory=dict)

    def summary_frame(self, alpha: float = 0.05) -> pd.DataFrame:
        """Mean over wells of each score with a t-interval across wells (wells = replicates)."""
        rows = {}
        for col in ("correlation", "l2_error_sigma", "l1_error_sigma"):
            v = self.scores[col].to_numpy(float)
            v = v[np.isfinite(v)]
            m = float(v.mean()) if v.size else np.nan
            half = (float(stats.t.ppf(1 - alpha / 2, v.size - 1) * v.std(ddof=1) / np.sqrt(v.size))
                    if v.size > 1 else np.nan)
            rows[col] = {"mean": m, "lower": m - half, "upper": m + half, "n_wells": v.size}
        return pd.DataFrame(rows).T


def leave_one_well_out(
    estimator: Any, X: Any, y: Any, wells: Any, *, target_std: float | None = None
) -> LOWOResult:
    """Leave each well out in turn, fit a clone on the others, predict the held-out well.

    ``X`` ``(N, M)``, ``y`` ``(N,)``, ``wells`` ``(N,)``.  The held-out well's rows are never
    passed to ``fit``; estimators whose ``fit``/``predict`` accept ``wells`` (stepwise selection,
    :class:`WellSearch`) get the training/held-out well labels.  ``target_std`` for the error
    scores defaults to the standard deviation of ``y`` over all wells, as in the chapter.
    """
    X = np.asarray(X, float)
    y = np.asarray(y, float)
    wells = np.asarray(wells, dtype=object)
    names = np.unique(wells)
    if names.size < 2:
        raise ValueError("leave-one-well-out needs at least 2 wells")
    pred = np.full(y.shape, np.nan)
    fold_params: dict[str, dict[str, Any]] = {}
    for well in progress(names, label="leave-one-well-out folds"):  # each fold is a full fit
        test = wells == well
        est = _fit(clone(estimator), X[~test], y[~test], wells[~test])
        pred[test] = _predict(est, X[test], wells[test])
        if hasattr(est, "best_params_"):
            fold_params[str(well)] = dict(est.best_params_)
        elif hasattr(est, "lam_"):
            fold_params[str(well)] = {"lam": float(est.lam_)}
        elif hasattr(est, "n_selected_"):
            fold_params[str(well)] = {"n_attributes": int(est.n_selected_),
                                      "order": est.order_[: est.n_selected_].tolist()}
    return LOWOResult(per_well_scores(y, pred, wells, target_std), pred, fold_params)


def _score(scores: pd.DataFrame, criterion: str) -> float:
    """Higher is better: mean per-well correlation, or minus the mean l2/l1 error."""
    if criterion == "correlation":
        r = scores["correlation"].to_numpy(float)
        return float(np.nanmean(np.where(np.isfinite(r), r, -1.0)))
    if criterion in ("l2_error_sigma", "l1_error_sigma"):
        return -float(scores[criterion].mean())
    raise ValueError(f"unknown tuning criterion {criterion!r}")


class WellSearch(RegressorMixin, BaseEstimator):
    """Hyperparameter search by leave-one-well-out over the wells it is fitted on.

    Parameters
    ----------
    estimator : the base estimator.
    param_grid : ``{name: [values]}`` (or a list of such dicts): every combination is tried.
    per_feature : name of a parameter that takes one value per attribute (GRNN's σ of eq. 5.9);
        after the grid, it is refined attribute by attribute (coordinate search) by multiplying
        each entry by ``factors`` for ``n_sweeps`` sweeps, keeping any change that improves the
        score, as the chapter's per-attribute σ optimisation does.
    criterion : ``"correlation"`` (mean per-well r, the chapter's headline) or
        ``"l2_error_sigma"``/``"l1_error_sigma"``.

    Attributes
    ----------
    best_params_, best_score_, best_estimator_ (refitted on all the wells given),
    cv_predictions_ (the LOWO predictions of the best candidate), cv_results_ (a table of every
    candidate tried with its mean correlation and l2 error).
    """

    def __init__(self, estimator: Any, param_grid: Mapping[str, Sequence[Any]] | Sequence[
                 Mapping[str, Sequence[Any]]] | None = None, per_feature: str | None = None,
                 factors: Sequence[float] = (0.5, 0.7, 1.4, 2.0, 4.0), n_sweeps: int = 1,
                 criterion: str = "correlation"):
        self.estimator = estimator
        self.param_grid = param_grid
        self.per_feature = per_feature
        self.factors = factors
        self.n_sweeps = n_sweeps
        self.criterion = criterion

    def _candidates(self) -> Iterable[dict[str, Any]]:
        grids = self.param_grid or {}
        if isinstance(grids, Mapping):
            grids = [grids]
        for g in grids:
            keys = sorted(g)
            for combo in itertools.product(*(g[k] for k in keys)):
                yield dict(zip(keys, combo))

    def fit(self, X: Any, y: Any, wells: Any) -> WellSearch:
        X = np.asarray(X, float)
        y = np.asarray(y, float)
        wells = np.asarray(wells, dtype=object)
        target_std = float(np.std(y, ddof=1))
        rows: list[dict[str, Any]] = []
        best: tuple[float, dict[str, Any], np.ndarray] | None = None

        def evaluate(params: dict[str, Any]) -> float:
            nonlocal best
            est = clone(self.estimator).set_params(**params)
            res = leave_one_well_out(est, X, y, wells, target_std=target_std)
            s = _score(res.scores, self.criterion)
            rows.append({**{k: _plain(v) for k, v in params.items()}, "score": s,
                         "correlation": float(res.scores["correlation"].mean()),
                         "l2_error_sigma": float(res.scores["l2_error_sigma"].mean())})
            if best is None or s > best[0] + 1e-12:
                best = (s, dict(params), res.predictions)
            return s

        for params in self._candidates() or [{}]:
            evaluate(params)
        if best is None:
            evaluate({})
        if self.per_feature is not None:
            m = X.shape[1]
            for _ in range(self.n_sweeps):
                for j in range(m):  # coordinate search over attributes
                    base = best[1]
                    vec = np.broadcast_to(np.asarray(
                        base.get(self.per_feature, self.estimator.get_params()[self.per_feature]),
                        float), (m,)).copy()
                    for f in self.factors:
                        trial = vec.copy()
                        trial[j] *= f
                        evaluate({**base, self.per_feature: trial})
        self.best_score_, self.best_params_, self.cv_predictions_ = best
        self.best_params_ = {k: _plain(v) for k, v in self.best_params_.items()}
        self.cv_results_ = pd.DataFrame(rows)
        self.best_estimator_ = _fit(clone(self.estimator).set_params(**best[1]), X, y, wells)
        return self

    def predict(self, X: Any, wells: Any = None) -> np.ndarray:
        check_is_fitted(self, "best_estimator_")
        return _predict(self.best_estimator_, np.asarray(X, float),
                        None if wells is None else np.asarray(wells, dtype=object))


def _plain(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return [float(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    return v
