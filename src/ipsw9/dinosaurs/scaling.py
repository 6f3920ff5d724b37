"""The scaling laws of section 1.2: the invariant (1.1) and the exponents of (1.2).

Works on the measurement table (``group``, ``tail_length_m``, ``leg_length_m``,
``tail_radius_m``, metres); the line fits it uses are in :mod:`ipsw9.dinosaurs.lines`.

- The beam/pendulum invariant (1.1): ``L_tail^4 / (L_leg R_tail^2)``.
- The variance-minimising exponents of (1.2): minimising the sample variance of
  ``a log L_tail + b log R_tail - log L_leg`` over (a, b) is exactly the ordinary least squares
  multiple regression of log L_leg on log L_tail and log R_tail with an intercept (the variance
  of the residual is the residual sum of squares over n - 1).  So (a, b) and their intervals
  are the OLS coefficients, ``log_const`` is minus the intercept, and the laws (1.1),
  ``(a, b) = (4, -2)``, and the cantilever balance law, ``(2/3, 1/3)``, are linear restrictions
  tested with the F and likelihood-ratio tests of the nested model.
- :func:`verbal_claims`: the chapter's sentences about (1.2) checked against its exponents
  and the data.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats

from ipsw9.dinosaurs.lines import TestResult, fit_groups, line_bands

__all__ = [
    "BEAM_PENDULUM",
    "CANTILEVER",
    "PUBLISHED_EXPONENTS",
    "ExponentFit",
    "ScalingResult",
    "exponent_tests",
    "log_invariant",
    "optimal_exponents",
    "scaling_study",
    "verbal_claims",
]

#: Exponents (a, b) of L_tail^a R_tail^b / L_leg = const implied by each law.
BEAM_PENDULUM = (4.0, -2.0)          # (1.1): L_tail^4 / (L_leg R_tail^2), i.e. the 4th root
CANTILEVER = (2.0 / 3.0, 1.0 / 3.0)  # the tipping balance of Figure 1.6
#: The chapter's variance-minimising exponents (1.2).
PUBLISHED_EXPONENTS = {"biped": (0.45, 0.39), "quadruped": (0.23, 0.69)}

log = logging.getLogger(__name__)


def log_invariant(tail_length: np.ndarray, leg_length: np.ndarray, tail_radius: np.ndarray,
                  a: float = BEAM_PENDULUM[0], b: float = BEAM_PENDULUM[1]) -> np.ndarray:
    """log10 of ``L_tail^a R_tail^b / L_leg`` per taxon, shape (n,).

    The defaults give the beam/pendulum invariant (1.1), ``L_tail^4 / (L_leg R_tail^2)``;
    the exponents of (1.2) give the chapter's "optimal expression".  Lengths in metres.
    """
    lt, ll, rt = (np.log10(np.asarray(v, dtype=float)) for v in
                  (tail_length, leg_length, tail_radius))
    return a * lt + b * rt - ll


@dataclass(frozen=True)
class ExponentFit:
    """Variance-minimising exponents of (1.2) for one group (OLS of log L_leg, see module).

    ``params`` = (a, b, log_const) with ``log_const = log10 C`` (minus the OLS intercept);
    ``cov`` their (3, 3) covariance; ``rss`` the residual sum of squares on ``df_resid``
    degrees of freedom; ``log_sd`` the standard deviation of the optimal log expression.
    """

    params: np.ndarray
    cov: np.ndarray
    rss: float
    df_resid: int
    n: int
    alpha: float
    log_sd: float
    names: tuple[str, ...] = field(default=("a", "b", "log_const"))

    def conf_int(self) -> np.ndarray:
        half = stats.t.ppf(1 - self.alpha / 2, self.df_resid) * np.sqrt(np.diag(self.cov))
        return np.column_stack([self.params - half, self.params + half])

    def summary_frame(self) -> pd.DataFrame:
        ci = self.conf_int()
        return pd.DataFrame({"estimate": self.params, "ci_low": ci[:, 0], "ci_high": ci[:, 1]},
                            index=list(self.names))


def _exponent_design(tail_length: np.ndarray, tail_radius: np.ndarray) -> np.ndarray:
    lt = np.log10(np.asarray(tail_length, dtype=float))
    lr = np.log10(np.asarray(tail_radius, dtype=float))
    return np.column_stack([lt, lr, -np.ones_like(lt)])


def optimal_exponents(tail_length: np.ndarray, leg_length: np.ndarray,
                      tail_radius: np.ndarray, *, alpha: float) -> ExponentFit:
    """The (a, b) minimising the variance of log10(L_tail^a R_tail^b / L_leg), eq. (1.2).

    This is OLS of ``log L_leg = a log L_tail + b log R_tail - log_const`` (the design's
    third column is -1 so the coefficient is ``log_const`` directly).  Inputs (n,) in metres.
    """
    design = _exponent_design(tail_length, tail_radius)
    yv = np.log10(np.asarray(leg_length, dtype=float))
    n = yv.size
    if n < 4:
        raise ValueError(f"need at least 4 taxa to fit (a, b, log_const), got {n}")
    coef, *_ = np.linalg.lstsq(design, yv, rcond=None)
    resid = yv - design @ coef
    rss = float(resid @ resid)
    df = n - 3
    cov = rss / df * np.linalg.inv(design.T @ design)
    return ExponentFit(params=coef, cov=cov, rss=rss, df_resid=df, n=n, alpha=alpha,
                       log_sd=float(np.std(resid, ddof=1)))


def exponent_tests(tail_length: np.ndarray, leg_length: np.ndarray, tail_radius: np.ndarray,
                   laws: Mapping[str, tuple[float, float]] | None = None) -> list[TestResult]:
    """F and likelihood-ratio tests of ``(a, b) = law`` against the free fit of (1.2).

    Restricted model: ``log L_leg - a0 log L_tail - b0 log R_tail = -log_const`` (one free
    constant).  ``F = ((RSS_0 - RSS) / 2) / (RSS / (n - 3)) ~ F(2, n - 3)``;
    ``LR = n log(RSS_0 / RSS) ~ chi2(2)``.  ``laws`` default: (1.1) and the cantilever law.
    """
    laws = dict(laws or {"beam_pendulum_1_1": BEAM_PENDULUM, "cantilever": CANTILEVER})
    free = optimal_exponents(tail_length, leg_length, tail_radius, alpha=0.05)  # no interval used
    n = free.n
    out = []
    for name, (a0, b0) in laws.items():
        z = log_invariant(tail_length, leg_length, tail_radius, a0, b0)
        rss0 = float(np.sum((z - z.mean()) ** 2))
        f = ((rss0 - free.rss) / 2) / (free.rss / free.df_resid)
        lr = n * np.log(rss0 / free.rss)
        out.append(TestResult(f"F_{name}", float(f), float(stats.f.sf(f, 2, free.df_resid)),
                              (2.0, float(free.df_resid)), "F"))
        out.append(TestResult(f"LR_{name}", float(lr), float(stats.chi2.sf(lr, 2)), (2.0,),
                              "chi2"))
    return out


def _radius_factor(a: float, b: float, tail_factor: float = 2.0) -> float:
    """Factor on R_tail when L_tail is multiplied by ``tail_factor`` at fixed L_leg, (1.2)."""
    return float(tail_factor ** (-a / b))


def verbal_claims(table: pd.DataFrame, fits: Mapping[str, ExponentFit], *, alpha: float
                  ) -> pd.DataFrame:
    """Check the chapter's verbal claims of section 1.2 against its own exponents and the data.

    Parameters
    ----------
    table : measurement table (``group``, ``tail_length_m``, ``leg_length_m``,
        ``tail_radius_m``).
    fits : :func:`optimal_exponents` per group.

    Returns
    -------
    one row per claim: ``claim, group, stated, implied_by_published, estimate, ci_low,
    ci_high, published_agrees, data_agrees``.  ``published_agrees``: the chapter's exponents
    (1.2) imply the stated factor within a factor 1.25 (its "halved", "one-eighth" are round
    numbers); ``data_agrees``: the stated value lies inside the data's 95% interval (for the
    thick-tail claim: the biped/quadruped radius ratio is above 1).  NA where not applicable.
    """
    rows = []
    tol = np.log(1.25)
    stated = {"biped": 0.5, "quadruped": 1 / 8}
    for g, target in stated.items():
        a_p, b_p = PUBLISHED_EXPONENTS[g]
        implied = _radius_factor(a_p, b_p)
        row = {"claim": "doubling L_tail at fixed L_leg multiplies R_tail by", "group": g,
               "stated": target, "implied_by_published": implied}
        if g in fits:
            f = fits[g]
            a, b = f.params[:2]
            # delta method on log(factor) = -(a/b) log 2
            grad = np.array([-1 / b, a / b**2]) * np.log(2.0)
            se = float(np.sqrt(grad @ f.cov[:2, :2] @ grad))
            z = stats.norm.ppf(1 - alpha / 2)
            lf = -(a / b) * np.log(2.0)
            row.update(estimate=float(np.exp(lf)), ci_low=float(np.exp(lf - z * se)),
                       ci_high=float(np.exp(lf + z * se)))
        rows.append(row)
    # (1.1): at fixed leg, R ~ L_tail^2, so a longer tail needs a thicker one.
    rows.append({"claim": "under (1.1) doubling L_tail at fixed L_leg multiplies R_tail by",
                 "group": "all", "stated": 4.0,
                 "implied_by_published": _radius_factor(*BEAM_PENDULUM)})
    # tail / leg ratios: "about twice" for bipeds, "an additional 40%" for quadrupeds.
    ratio_stated = {"biped": 2.0, "quadruped": 2.8}
    for g, target in ratio_stated.items():
        sub = table[table["group"] == g]
        if len(sub) < 2:
            continue
        lr = np.log(sub["tail_length_m"].to_numpy() / sub["leg_length_m"].to_numpy())
        se = lr.std(ddof=1) / np.sqrt(lr.size)
        t = stats.t.ppf(1 - alpha / 2, lr.size - 1)
        rows.append({"claim": "geometric-mean L_tail / L_leg", "group": g, "stated": target,
                     "implied_by_published": float("nan"),
                     "estimate": float(np.exp(lr.mean())),
                     "ci_low": float(np.exp(lr.mean() - t * se)),
                     "ci_high": float(np.exp(lr.mean() + t * se))})
    # "bipeds have much thicker tails than correspondingly sized quadrupeds": ANCOVA of
    # log R_tail on log L_leg with a group shift; the claim is a ratio > 1 at equal leg length.
    if {"biped", "quadruped"} <= set(table["group"]):
        lrad = np.log10(table["tail_radius_m"].to_numpy())
        lleg = np.log10(table["leg_length_m"].to_numpy())
        isb = (table["group"] == "biped").to_numpy(dtype=float)
        design = np.column_stack([np.ones_like(lleg), lleg, isb])
        coef, *_ = np.linalg.lstsq(design, lrad, rcond=None)
        resid = lrad - design @ coef
        df = lrad.size - 3
        cov = resid @ resid / df * np.linalg.inv(design.T @ design)
        t = stats.t.ppf(1 - alpha / 2, df)
        se = np.sqrt(cov[2, 2])
        rows.append({"claim": "R_tail(biped) / R_tail(quadruped) at equal L_leg", "group": "all",
                     "stated": float("nan"), "implied_by_published": float("nan"),
                     "estimate": float(10 ** coef[2]), "ci_low": float(10 ** (coef[2] - t * se)),
                     "ci_high": float(10 ** (coef[2] + t * se))})
    out = pd.DataFrame(rows)
    for c in ("estimate", "ci_low", "ci_high"):
        if c not in out:
            out[c] = np.nan
    # nullable booleans: NA where a claim cannot be checked that way
    with np.errstate(invalid="ignore", divide="ignore"):
        published = np.abs(np.log(out["implied_by_published"] / out["stated"])) <= tol
        inside = (out["ci_low"] <= out["stated"]) & (out["stated"] <= out["ci_high"])
    thick = out["claim"].str.startswith("R_tail(biped)").to_numpy()
    out["published_agrees"] = pd.array(published, dtype="boolean")
    out.loc[out["implied_by_published"].isna() | out["stated"].isna(), "published_agrees"] = pd.NA
    out["data_agrees"] = pd.array(np.where(thick, out["ci_low"] > 1.0, inside), dtype="boolean")
    out.loc[out["estimate"].isna(), "data_agrees"] = pd.NA
    return out


@dataclass(frozen=True)
class ScalingResult:
    """The tables of section 1.2 for one measurement table (see :func:`scaling_study`).

    ``scaling``: ``group, fit, parameter, estimate, ci_low, ci_high, n, ci_method`` (the
    tail-on-leg lines and the exponents of (1.2)); ``tests``: ``group, test, statistic,
    p_value``; ``invariants``: per taxon, the log10 of (1.1), of the optimal and published
    (1.2) expressions and of the cantilever law; ``claims``: :func:`verbal_claims`;
    ``bands``: :func:`ipsw9.dinosaurs.lines.line_bands` (what Figure 1.4 draws).
    """

    scaling: pd.DataFrame
    tests: pd.DataFrame
    invariants: pd.DataFrame
    claims: pd.DataFrame
    bands: pd.DataFrame
    exponents: Mapping[str, ExponentFit]

    def summary_frame(self) -> pd.DataFrame:
        """The exponents of (1.2) per group: index ``(group, parameter)``, ``estimate,
        ci_low, ci_high, n``."""
        ex = self.scaling[self.scaling["fit"] == "optimal_exponents"]
        return ex.set_index(["group", "parameter"])[["estimate", "ci_low", "ci_high", "n"]]


def scaling_study(table: pd.DataFrame, *, alpha: float, n_boot: int, boot_seed: int
                  ) -> ScalingResult:
    """Figure 1.4's lines (OLS, SMA with exact and BCa intervals), the invariant (1.1), the
    exponents (1.2) with their tests, and the verbal claims, per group of ``table``."""
    fits, tests = fit_groups(table, "leg_length_m", "tail_length_m", "group", alpha=alpha,
                             n_boot=n_boot, random_state=boot_seed, name="tail_on_leg")
    exp_rows, test_rows, inv = [], [], []
    exps = {}
    for g, sub in table.groupby("group", sort=True):
        lt, ll, rt = (sub[c].to_numpy() for c in ("tail_length_m", "leg_length_m",
                                                   "tail_radius_m"))
        f = optimal_exponents(lt, ll, rt, alpha=alpha)
        exps[g] = f
        ci = f.conf_int()
        exp_rows += [{"group": g, "fit": "optimal_exponents", "parameter": name,
                      "estimate": est, "ci_low": lo, "ci_high": hi, "n": f.n, "ci_method": "t"}
                     for name, est, (lo, hi) in zip(f.names, f.params, ci)]
        test_rows += [{"group": g, "test": t.test, "statistic": t.statistic,
                       "p_value": t.p_value} for t in exponent_tests(lt, ll, rt)]
        a_pub, b_pub = PUBLISHED_EXPONENTS.get(g, (np.nan, np.nan))
        inv.append(pd.DataFrame({
            "taxon": sub["taxon"].to_numpy(), "group": g, "leg_length_m": ll,
            "log10_invariant_1_1": log_invariant(lt, ll, rt),
            "log10_optimal_1_2": log_invariant(lt, ll, rt, *f.params[:2]),
            "log10_published_1_2": log_invariant(lt, ll, rt, a_pub, b_pub),
            "log10_cantilever": log_invariant(lt, ll, rt, *CANTILEVER),
        }))
        log.info("%s: a = %.3f [%.3f, %.3f], b = %.3f [%.3f, %.3f]; SD of log (1.1) %.3f, "
                 "of optimal %.3f", g, f.params[0], *ci[0], f.params[1], *ci[1],
                 np.std(inv[-1]["log10_invariant_1_1"], ddof=1), f.log_sd)
    return ScalingResult(
        scaling=pd.concat([fits, pd.DataFrame(exp_rows)], ignore_index=True),
        tests=pd.concat([tests, pd.DataFrame(test_rows)], ignore_index=True),
        invariants=pd.concat(inv, ignore_index=True),
        claims=verbal_claims(table, exps, alpha=alpha),
        bands=line_bands(table, "leg_length_m", "tail_length_m", "group", alpha=alpha,
                         name="tail_on_leg"),
        exponents=exps)


def planted_truth_check(scaling: pd.DataFrame, truth: Mapping[str, Any]) -> dict:
    """Whether each planted value of the generator's ``truth`` (a, b, log_const of (1.2), the
    population tail-on-leg slopes) lies inside the interval ``scaling`` reports for it."""
    out = {}
    for g, t in truth["groups"].items():
        planted = {("optimal_exponents", "a", "t"): t["a"], ("optimal_exponents", "b", "t"):
                   t["b"], ("optimal_exponents", "log_const", "t"): t["log_const"],
                   ("ols_tail_on_leg", "slope", "t"): t["tail_on_leg"]["ols_slope"],
                   ("sma_tail_on_leg", "slope", "exact"): t["tail_on_leg"]["sma_slope"]}
        for (fit, par, how), value in planted.items():
            row = scaling[(scaling["group"] == g) & (scaling["fit"] == fit)
                          & (scaling["parameter"] == par) & (scaling["ci_method"] == how)]
            if len(row):
                lo, hi = float(row["ci_low"].iloc[0]), float(row["ci_high"].iloc[0])
                out.setdefault(g, {})[f"{fit}.{par}"] = {
                    "planted": value, "ci": [lo, hi], "inside": bool(lo <= value <= hi)}
    return out
