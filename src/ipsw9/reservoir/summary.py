"""Headline numbers of the reservoir chapter for ``summary.json``."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from ipsw9.reservoir.tables import METHODS


def _mean_ci(v: np.ndarray, alpha: float = 0.05) -> dict[str, float]:
    v = v[np.isfinite(v)]
    m = float(v.mean())
    half = float(stats.t.ppf(1 - alpha / 2, v.size - 1) * v.std(ddof=1) / np.sqrt(v.size)) \
        if v.size > 1 else float("nan")
    return {"mean": m, "ci95_lower": m - half, "ci95_upper": m + half}


def resolution_ceiling(dataset: pd.DataFrame, truth_table: pd.DataFrame) -> dict[str, Any]:
    """Mean per-well correlation of the target with the velocity a noise-free band-limited
    inversion recovers (synthetic data only): what no seismic method can much exceed."""
    m = dataset.merge(truth_table, on=["well", "time_ms"], how="inner")
    r = m.groupby("well").apply(
        lambda g: np.corrcoef(g["target"], g["velocity_bandlimited"])[0, 1],
        include_groups=False)
    return {"resolution_ceiling_mean_correlation": float(r.mean()),
            "note": "per-well correlation of the target with the velocity a noise-free "
                    "band-limited inversion recovers: no method using the seismic can "
                    "expect much more"}


def headline(scores: pd.DataFrame, meta: Mapping[str, Any], chosen: Mapping[str, Any],
             truth: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Per method and protocol: mean per-well correlation (95% t-interval over wells), mean l2
    and l1 errors in σ, best and worst well; the optimism ``chapter - nested``; the best method
    under the nested protocol."""
    out: dict[str, Any] = {
        "data": {k: meta[k] for k in ("source", "target", "features", "n_wells", "n_samples",
                                      "target_std", "dropped")},
        "methods": {},
    }
    best = None
    for m in (m for m in METHODS if m in set(scores["method"])):
        entry: dict[str, Any] = {}
        for protocol in ("nested", "chapter"):
            s = scores[(scores["method"] == m) & (scores["protocol"] == protocol)]
            s = s.sort_values("correlation")
            entry[protocol] = {
                "correlation": _mean_ci(s["correlation"].to_numpy(float)),
                "l2_error_sigma": float(s["l2_error_sigma"].mean()),
                "l1_error_sigma": float(s["l1_error_sigma"].mean()),
                "best_well": {"well": s["well"].iloc[-1],
                              "correlation": float(s["correlation"].iloc[-1])},
                "worst_well": {"well": s["well"].iloc[0],
                               "correlation": float(s["correlation"].iloc[0])},
            }
        entry["optimism_correlation"] = (entry["chapter"]["correlation"]["mean"]
                                         - entry["nested"]["correlation"]["mean"])
        c = chosen.get(m, {}).get("chapter", {})
        entry["chapter_hyperparameters"] = c.get("best", {"n_attributes": c.get("n_attributes"),
                                                          "order": c.get("order")})
        out["methods"][m] = entry
        r = entry["nested"]["correlation"]["mean"]
        if best is None or r > best[1]:
            best = (m, r)
    out["best_method_nested"] = {"method": best[0], "mean_correlation": best[1]}
    out["stochastic"] = ("none of the seven methods is random (deterministic grids, coordinate "
                         "search and solves), so no median over seeds is needed; the generator "
                         "is seeded (simulate.seed)")
    if truth is not None:
        out["truth"] = dict(truth)
    return out
