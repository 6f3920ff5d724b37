"""Chapter 5's claims ledger (see :mod:`ipsw9.claims`), built from the chapter's outputs.

The chapter's numbers come from 12 wells that are not public, so its published correlations
are ``not_testable`` on any data here; its comparative statements (GRNN best of the first
three, GAM no better than MLR, the spline best, results dominated by one attribute) are
tested on the wells at hand by paired differences of per-well leave-one-well-out correlation
(nested protocol) with a t interval over wells.  On synthetic data those verdicts become
``not_testable`` as well: the generator was written from the chapter's description.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from ipsw9.claims import Claim, ledger, seeded_verdict
from ipsw9.reservoir.tables import BASELINE_PREFIX, METHODS, PUBLISHED_MEAN_CORRELATION

__all__ = ["chapter_claims", "paired_difference"]


def _nested(scores: pd.DataFrame, method: str, column: str = "correlation") -> pd.Series:
    s = scores[(scores["method"] == method) & (scores["protocol"] == "nested")]
    return s.set_index("well")[column]


def paired_difference(scores: pd.DataFrame, a: str, b: str, alpha: float = 0.05,
                      column: str = "correlation") -> tuple[float, float, float, int]:
    """Mean over wells of ``r_a - r_b`` (nested per-well scores) with a t interval.

    Returns ``(mean, ci_low, ci_high, n_wells)``; wells where either score is missing drop out.
    """
    d = (_nested(scores, a, column) - _nested(scores, b, column)).dropna()
    n = int(d.size)
    if n < 2:
        return float(d.mean()) if n else float("nan"), float("nan"), float("nan"), n
    half = stats.t.ppf(1 - alpha / 2, n - 1) * d.std(ddof=1) / np.sqrt(n)
    return float(d.mean()), float(d.mean() - half), float(d.mean() + half), n


def _mean_ci(values: pd.Series, alpha: float = 0.05) -> tuple[float, float, float]:
    v = values.dropna()
    half = stats.t.ppf(1 - alpha / 2, v.size - 1) * v.std(ddof=1) / np.sqrt(v.size)
    return float(v.mean()), float(v.mean() - half), float(v.mean() + half)


def _compare(diff: tuple[float, float, float, int], *, equal: bool = False) -> str:
    """Verdict of "a beats b" (or, with ``equal``, "a is no better than b") from a paired CI."""
    mean, lo, hi, _ = diff
    if equal:
        return "reproduced" if lo <= 0 <= hi else "contradicted"
    if lo > 0:
        return "reproduced"
    return "contradicted" if mean <= 0 else "open"


def chapter_claims(scores: pd.DataFrame, detrended: pd.DataFrame,
                   chosen: Mapping[str, Mapping[str, Any]], *, data: str,
                   alpha: float = 0.05, size_curve: pd.DataFrame | None = None
                   ) -> pd.DataFrame:
    """The ledger rows of chapter 5 (sections 5.3-5.6, Figures 5.5-5.16, open questions).

    Parameters
    ----------
    scores : per-well scores of every method and ``baseline:<attribute>`` (scores.parquet).
    detrended : :func:`ipsw9.reservoir.evaluation.detrended_scores` of the predictions.
    chosen : each method's chosen-hyperparameter JSON, by method.
    data : ``synthetic`` or ``real``.
    size_curve : :func:`ipsw9.reservoir.evaluation.training_size_curve` (optional).
    """
    present = [m for m in METHODS if m in set(scores["method"])]
    means = {m: float(_nested(scores, m).mean()) for m in present}
    rows: list[Claim] = []

    def sv(v: str) -> str:
        return seeded_verdict(v, data)  # type: ignore[arg-type]

    # ---- published averages: the chapter's 12 wells are not public
    for m, pub in PUBLISHED_MEAN_CORRELATION.items():
        if m not in means:
            continue
        mean, lo, hi = _mean_ci(_nested(scores, m), alpha)
        rows.append(Claim(
            f"5-published-{m}", {"mlr": "5.3.3", "grnn": "5.3.3", "gam": "5.4.4",
                                  "spline": "5.5.3"}[m],
            f"{m.upper()} averages r = {pub:g} over the chapter's 12 wells.",
            "Our nested leave-one-well-out mean per-well r on these wells; the chapter's "
            "wells are not public, so its number cannot be checked.",
            "not_testable", data, value=mean, ci_low=lo, ci_high=hi,
            n_trials=int(_nested(scores, m).notna().sum())))

    # ---- 5.3.3: GRNN best of MLR, GRNN, RBFN (the chapter's RBFN is the exact interpolant)
    rbf = "rbfn_exact" if "rbfn_exact" in means else "rbfn"
    if {"grnn", "mlr", rbf} <= set(means):
        d_mlr = paired_difference(scores, "grnn", "mlr", alpha)
        d_rbf = paired_difference(scores, "grnn", rbf, alpha)
        v = _compare(d_mlr) if _compare(d_rbf) == "reproduced" else (
            "contradicted" if d_rbf[0] <= 0 else "open")
        rows.append(Claim(
            "5.3.3-grnn-best", "5.3.3",
            "Of MLR, GRNN and RBFN, GRNN gives the highest average correlation.",
            f"Paired per-well r: GRNN - MLR {d_mlr[0]:+.3f} [{d_mlr[1]:+.3f}, {d_mlr[2]:+.3f}], "
            f"GRNN - {rbf} {d_rbf[0]:+.3f} [{d_rbf[1]:+.3f}, {d_rbf[2]:+.3f}]; value and "
            "interval: GRNN - MLR.",
            sv(v), data, value=d_mlr[0], ci_low=d_mlr[1], ci_high=d_mlr[2], n_trials=d_mlr[3]))

    # ---- (5.7)-(5.8): the exact interpolation against the ridge (kernel ridge) variant
    if {"rbfn_exact", "rbfn"} <= set(means):
        d = paired_difference(scores, "rbfn", "rbfn_exact", alpha)
        rows.append(Claim(
            "eq-5.8-rbfn-exact", "5.3.2",
            "RBFN weights solve the interpolation equations (5.8), Φ w = t, exactly.",
            f"Scored as rbfn_exact (mean r {means['rbfn_exact']:.3f}); the ridge variant is "
            f"kernel ridge regression (mean r {means['rbfn']:.3f}); value: ridge - exact, "
            "paired over wells.",
            "reproduced" if np.isfinite(means["rbfn_exact"]) else "open", data,
            value=d[0], ci_low=d[1], ci_high=d[2], n_trials=d[3]))

    # ---- 5.4.4: GAM no obvious improvement over MLR
    if {"gam", "mlr"} <= set(means):
        d = paired_difference(scores, "gam", "mlr", alpha)
        rows.append(Claim(
            "5.4.4-gam-vs-mlr", "5.4.4",
            "GAM gives no obvious improvement over multilinear regression (0.5860 vs 0.5857).",
            f"Paired per-well r, GAM - MLR: {d[0]:+.3f}; the 95 % interval "
            f"{'contains' if d[1] <= 0 <= d[2] else 'excludes'} 0.",
            sv(_compare(d, equal=True)), data, value=d[0], ci_low=d[1], ci_high=d[2],
            n_trials=d[3]))

    # ---- 5.5.3: phi(z) = z^0.15 is the best exponent
    spline = chosen.get("spline", {})
    best_alpha = spline.get("chapter", {}).get("best", {}).get("alpha")
    if best_alpha is not None:
        nested_alphas = [p.get("alpha") for p in spline.get("nested", {}).values()]
        share = float(np.mean(np.isclose(nested_alphas, 0.15))) if nested_alphas else None
        rows.append(Claim(
            "eq-5.16-alpha", "5.5.3",
            "The best spline basis is phi(z) = z^0.15 (5.16).",
            f"Exponent chosen on the reported score: {best_alpha:g}; robustness is the share "
            "of nested folds (training wells only) that choose 0.15.",
            sv("reproduced" if np.isclose(best_alpha, 0.15) else "contradicted"), data,
            value=float(best_alpha), robustness=share, n_trials=len(nested_alphas)))

    # ---- 5.6: the spline method seemed to offer the best results
    if "spline" in means:
        others = [m for m in present if m != "spline" and np.isfinite(means[m])]
        best_other = max(others, key=means.get) if others else None
        if best_other:
            d = paired_difference(scores, "spline", best_other, alpha)
            rows.append(Claim(
                "5.6-spline-best", "5.6",
                "The spline method seemed to offer the best results (tentatively).",
                f"Paired per-well r, spline - the best other method ({best_other}): "
                f"{d[0]:+.3f}.",
                sv("reproduced" if d[0] >= 0 else ("open" if d[2] > 0 else "contradicted")),
                data, value=d[0], ci_low=d[1], ci_high=d[2], n_trials=d[3]))

    # ---- 5.6 open question: to what degree are the results dominated by one attribute?
    base = sorted(m for m in set(scores["method"]) if m.startswith(BASELINE_PREFIX))
    finite = {m: v for m, v in means.items() if np.isfinite(v)}
    if base and finite:
        b_means = {m: float(_nested(scores, m).mean()) for m in base}
        b_best = max(b_means, key=b_means.get)
        m_best = max(finite, key=finite.get)
        share = b_means[b_best] / finite[m_best]
        d = paired_difference(scores, m_best, b_best, alpha)
        nest = detrended[detrended["protocol"] == "nested"]
        det_mean = nest.groupby("method")["correlation_detrended"].mean()
        detr = (f" Detrended within wells: {b_best[len(BASELINE_PREFIX):]} "
                f"{det_mean[b_best]:.3f}, {m_best} {det_mean[m_best]:.3f}."
                if {b_best, m_best} <= set(det_mean.index) else "")
        rows.append(Claim(
            "5.6-one-attribute", "5.6",
            "Open question: to what degree are the results dominated by the first attribute?",
            f"Best single attribute {b_best[len(BASELINE_PREFIX):]} alone: mean r "
            f"{b_means[b_best]:.3f}; best method {m_best}: {finite[m_best]:.3f}; value is the "
            f"share ({share:.0%}); interval: paired gain of {m_best} over it." + detr,
            sv("reproduced" if share >= 0.9 else "contradicted"), data, value=share,
            ci_low=d[1], ci_high=d[2], n_trials=d[3]))

    # ---- within-well skill: scores with each well's linear time trend removed
    det = detrended[(detrended["protocol"] == "nested")
                    & detrended["method"].isin(list(finite))]
    if len(det) and finite:
        m_best = max(finite, key=finite.get)
        r = det[det["method"] == m_best].set_index("well")["correlation_detrended"]
        mean, lo, hi = _mean_ci(r, alpha)
        rows.append(Claim(
            "5.6-detrended", "5.6",
            "The seismic attributes predict the velocity log within each well.",
            f"Best method {m_best}: mean per-well r {finite[m_best]:.3f} raw, {mean:.3f} after "
            "removing each well's linear trend in time from truth and prediction.",
            sv("reproduced" if lo > 0 else "contradicted"), data, value=mean, ci_low=lo,
            ci_high=hi, n_trials=int(r.notna().sum())))

    # ---- figures of best and worst wells: the chapter's wells, not ours
    for fig, sec, m, best, worst in (("5.5-5.6", "5.3.3", "grnn", 0.74, 0.47),
                                     ("5.7-5.8", "5.4.4", "gam", 0.722, 0.364),
                                     ("5.11-5.12", "5.5.3", "spline", 0.773, 0.489)):
        if m not in means:
            continue
        r = _nested(scores, m).dropna()
        rows.append(Claim(
            f"fig-{fig}", sec,
            f"Figures {fig}: {m.upper()} best well r = {best:g}, worst r = {worst:g}.",
            f"Our best and worst well under {m} (nested): r = {r.max():.3f} and {r.min():.3f} "
            "(value: best); the chapter's wells are not public.",
            "not_testable", data, value=float(r.max()), n_trials=int(r.size)))

    # ---- what the chapter states but the ledger does not yet compute
    statement = ("GRNN and RBFN give similar results for many training points; RBFN is "
                 "superior for few.")
    if size_curve is not None and len(size_curve):
        c = size_curve.pivot_table(index=["n_train", "seed", "well"], columns="method",
                                   values="correlation")
        d = (c["rbfn_exact"] - c["grnn"]).groupby(level="n_train").mean()
        small, large = float(d.iloc[0]), float(d.iloc[-1])
        ok = small > 0 and abs(large) < 0.05
        rows.append(Claim(
            "5.3.2-grnn-rbfn-size", "5.3.2", statement,
            "Mean per-well r, RBFN (exact) - GRNN, by training points: "
            + ", ".join(f"{int(n)}: {v:+.3f}" for n, v in d.items())
            + " (value: at the fewest points).",
            sv("reproduced" if ok else "contradicted"), data, value=small,
            n_trials=len(c)))
    else:
        rows.append(Claim("5.3.2-grnn-rbfn-size", "5.3.2", statement,
                          "Not computed in this run (no GRNN / exact RBFN choices).", "open",
                          data, n_trials=0))
    betas = [p.get("beta") for p in spline.get("nested", {}).values() if "beta" in p]
    best_beta = spline.get("chapter", {}).get("best", {}).get("beta")
    if best_beta is not None:
        share = float(np.mean(np.isclose(betas, 0.0))) if betas else None
        grid = sorted({c.get("beta") for c in spline.get("chapter", {}).get("candidates", [])
                       if c.get("beta") is not None})
        rows.append(Claim(
            "5.5.3-beta", "5.5.3",
            "Of phi(z) = z^alpha + beta, the best has beta = 0 (5.16: phi = z^0.15).",
            f"beta tuned with alpha over {grid}: chosen {best_beta:g} on the reported score; "
            "robustness is the share of nested folds choosing beta = 0.",
            sv("reproduced" if np.isclose(best_beta, 0.0) else "contradicted"), data,
            value=float(best_beta), robustness=share, n_trials=len(betas)))
    else:
        rows.append(Claim(
            "5.5.3-beta", "5.5.3",
            "Of phi(z) = z^alpha + beta, the best has beta = 0 (5.16: phi = z^0.15).",
            "beta was not tuned in this run.", "open", data, n_trials=0))
    return ledger(rows)
