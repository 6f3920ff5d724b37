"""Allometric line fits: OLS and standardised major axis (SMA) lines, their intervals and tests.

Generic: any positive ``x``, ``y`` on log10 axes, by group (the chapter's tail length on leg
length by gait in :mod:`ipsw9.dinosaurs.scaling`; the real-data body mass on femur
circumference in :mod:`ipsw9.dinosaurs.limbs`).  Warton, Wright, Falster & Westoby 2006,
*Biol. Rev.* 81:259 ("W06" below):

- OLS of y on x with t intervals.
- Standardised major axis (SMA), slope ``sign(r) s_y / s_x``, with the exact interval of
  Pitman (1939) as given in W06 Table 3 (the inversion of the residual/fitted correlation
  test, so its end points are exactly the slopes that :func:`slope_test` rejects at level
  alpha) and the elevation interval of W06 (var = s_res^2 / n + xbar^2 var(b)).
- A paired BCa bootstrap (Efron 1987) of either line, vectorised over replicates.
- Tests of slope = value (isometry: 1), of a common slope among groups (SMA: the likelihood
  ratio of Warton & Weber 2002 with smatr's weights; OLS: the ANCOVA F of the interaction) and,
  given the common slope, of a common elevation (SMA: Wald test of W06; OLS: ANCOVA F of the
  group term).
- :class:`LineFitter`, the same fits as a scikit-learn regressor.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import optimize, stats
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_is_fitted, validate_data

__all__ = [
    "LineFit",
    "LineFitter",
    "TestResult",
    "bootstrap_line",
    "common_elevation_test",
    "common_slope_test",
    "fit_groups",
    "fit_line",
    "line_bands",
    "slope_test",
]

# smatr's slope.com weights each group's log-likelihood ratio by n_i - 2.5 (not n_i - 1).
SMATR_LR_OFFSET = 2.5

Method = str  # "ols" | "sma"


@dataclass(frozen=True)
class TestResult:
    """One hypothesis test: statistic, p-value, degrees of freedom and what was tested."""

    test: str
    statistic: float
    p_value: float
    df: tuple[float, ...]
    distribution: str
    estimate: float = float("nan")

    def summary_frame(self) -> pd.DataFrame:
        """One row (index ``test``): ``statistic, p_value, distribution, df, estimate``."""
        return pd.DataFrame({"statistic": [self.statistic], "p_value": [self.p_value],
                             "distribution": [self.distribution], "df": [self.df],
                             "estimate": [self.estimate]}, index=pd.Index([self.test],
                                                                           name="test"))


@dataclass(frozen=True)
class LineFit:
    """Result of a line fit ``y = intercept + slope x`` (statsmodels-style).

    ``conf_int()`` gives the (2, 2) array of [low, high] for (intercept, slope); ``ci_method``
    says whether they are the exact/t intervals or the BCa bootstrap.
    """

    method: Method
    intercept: float
    slope: float
    intercept_ci: tuple[float, float]
    slope_ci: tuple[float, float]
    n: int
    r: float
    alpha: float
    ci_method: str
    x_mean: float
    y_mean: float
    resid_var: float = float("nan")
    slope_var: float = float("nan")

    @property
    def params(self) -> np.ndarray:
        return np.array([self.intercept, self.slope])

    def conf_int(self) -> np.ndarray:
        return np.array([self.intercept_ci, self.slope_ci])

    def predict(self, x: np.ndarray) -> np.ndarray:
        return self.intercept + self.slope * np.asarray(x, dtype=float)

    def confidence_band(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pointwise ``1 - alpha`` t band of the fitted line at ``x (m,)``: (low, high).

        Half-width ``t_{1-alpha/2, n-2} sqrt(s_res^2 / n + (x - xbar)^2 var(b))`` (W06).
        """
        x = np.asarray(x, dtype=float)
        t = stats.t.ppf(1 - self.alpha / 2, self.n - 2)
        half = t * np.sqrt(self.resid_var / self.n + (x - self.x_mean) ** 2 * self.slope_var)
        fit = self.predict(x)
        return fit - half, fit + half

    def summary_frame(self) -> pd.DataFrame:
        """Rows ``intercept, slope``: ``estimate, ci_low, ci_high``."""
        return pd.DataFrame({"estimate": self.params, "ci_low": self.conf_int()[:, 0],
                             "ci_high": self.conf_int()[:, 1]}, index=["intercept", "slope"])


def _as_xy(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x and y must be 1-d of equal length, got {x.shape} and {y.shape}")
    if x.size < 3:
        raise ValueError(f"a line needs at least 3 points, got {x.size}")
    if not (np.isfinite(x).all() and np.isfinite(y).all()):
        raise ValueError("x and y must be finite (take logs of positive values only)")
    return x, y


def _moments(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
    """Means and (n-1)-normalised (co)variances along the last axis: works for (..., n)."""
    n = x.shape[-1]
    mx, my = x.mean(-1), y.mean(-1)
    dx, dy = x - mx[..., None], y - my[..., None]
    vx = (dx * dx).sum(-1) / (n - 1)
    vy = (dy * dy).sum(-1) / (n - 1)
    cxy = (dx * dy).sum(-1) / (n - 1)
    return mx, my, vx, vy, cxy


def _line(x: np.ndarray, y: np.ndarray, method: Method) -> tuple[np.ndarray, np.ndarray]:
    """(slope, intercept) of OLS or SMA along the last axis; shapes (...,)."""
    mx, my, vx, vy, cxy = _moments(x, y)
    with np.errstate(divide="ignore", invalid="ignore"):
        if method == "ols":
            slope = cxy / vx
        elif method == "sma":
            slope = np.sign(cxy) * np.sqrt(vy / vx)
        else:
            raise ValueError(f"method must be 'ols' or 'sma', got {method!r}")
    return slope, my - slope * mx


def fit_line(x: np.ndarray, y: np.ndarray, method: Method = "sma", alpha: float = 0.05
             ) -> LineFit:
    """Fit ``y = intercept + slope x`` by OLS or SMA with the exact intervals of W06.

    Parameters
    ----------
    x, y : (n,) arrays, already on the scale of the line (log10 of measurements).
    method : ``"ols"`` or ``"sma"``.
    alpha : 1 - confidence level.

    SMA slope interval (Pitman 1939; W06 Table 3): with
    ``B = F_{1-alpha; 1, n-2} (1 - r^2) / (n - 2)``, ``b (sqrt(B + 1) -/+ sqrt(B))``.
    """
    x, y = _as_xy(x, y)
    n = x.size
    mx, my, vx, vy, cxy = _moments(x, y)
    if vx <= 0 or vy <= 0:
        raise ValueError("x and y must both vary to fit a line")
    r = float(cxy / np.sqrt(vx * vy))
    slope, intercept = (float(v) for v in _line(x, y, method))
    sxx = vx * (n - 1)
    resid_var = float((vy - 2 * slope * cxy + slope**2 * vx) * (n - 1) / (n - 2))
    t = stats.t.ppf(1 - alpha / 2, n - 2)
    if method == "ols":
        slope_var = resid_var / sxx
        half = t * np.sqrt(slope_var)
        slope_ci = (slope - half, slope + half)
    else:
        slope_var = float((vy - cxy**2 / vx) / vx / (n - 2))  # = b^2 (1 - r^2) / (n - 2)
        big_b = stats.f.ppf(1 - alpha, 1, n - 2) * (1 - r**2) / (n - 2)
        lo, hi = slope * (np.sqrt(big_b + 1) - np.sqrt(big_b)), slope * (
            np.sqrt(big_b + 1) + np.sqrt(big_b))
        slope_ci = (min(lo, hi), max(lo, hi))
    int_half = t * np.sqrt(resid_var / n + mx**2 * slope_var)
    return LineFit(method=method, intercept=intercept, slope=slope,
                   intercept_ci=(intercept - int_half, intercept + int_half),
                   slope_ci=(float(slope_ci[0]), float(slope_ci[1])), n=n, r=r, alpha=alpha,
                   ci_method="exact" if method == "sma" else "t", x_mean=float(mx),
                   y_mean=float(my), resid_var=resid_var, slope_var=float(slope_var))


def _bca_interval(theta: float, boot: np.ndarray, jack: np.ndarray, alpha: float
                  ) -> tuple[float, float]:
    """BCa interval (Efron 1987) from replicates ``boot`` (B,) and jackknife values (n,)."""
    boot = boot[np.isfinite(boot)]
    prop = (np.sum(boot < theta) + 0.5 * np.sum(boot == theta)) / boot.size
    z0 = stats.norm.ppf(np.clip(prop, 1 / (boot.size + 1), boot.size / (boot.size + 1)))
    d = jack.mean() - jack
    denom = 6.0 * np.sum(d**2) ** 1.5
    acc = np.sum(d**3) / denom if denom > 0 else 0.0
    z = stats.norm.ppf([alpha / 2, 1 - alpha / 2])
    q = stats.norm.cdf(z0 + (z0 + z) / (1 - acc * (z0 + z)))
    lo, hi = np.quantile(boot, q)
    return float(lo), float(hi)


def bootstrap_line(
    x: np.ndarray, y: np.ndarray, method: Method = "sma", *, n_boot: int = 2000,
    alpha: float = 0.05, random_state: int | np.random.Generator | None = None,
) -> LineFit:
    """The line of :func:`fit_line` with paired (case-resampling) BCa bootstrap intervals.

    Pairs (x_i, y_i) are resampled together; all ``n_boot`` replicates are computed at once
    as an (n_boot, n) array, and the acceleration comes from the (n, n-1) jackknife.
    """
    x, y = _as_xy(x, y)
    base = fit_line(x, y, method, alpha)
    rng = np.random.default_rng(random_state)
    n = x.size
    idx = rng.integers(0, n, size=(n_boot, n))
    b_slope, b_int = _line(x[idx], y[idx], method)
    keep = ~np.eye(n, dtype=bool)
    j_slope, j_int = _line(np.broadcast_to(x, (n, n))[keep].reshape(n, n - 1),
                           np.broadcast_to(y, (n, n))[keep].reshape(n, n - 1), method)
    return LineFit(
        method=method, intercept=base.intercept, slope=base.slope,
        intercept_ci=_bca_interval(base.intercept, b_int, j_int, alpha),
        slope_ci=_bca_interval(base.slope, b_slope, j_slope, alpha),
        n=n, r=base.r, alpha=alpha, ci_method=f"bca{n_boot}", x_mean=base.x_mean,
        y_mean=base.y_mean, resid_var=base.resid_var, slope_var=base.slope_var)


class LineFitter(RegressorMixin, BaseEstimator):
    """scikit-learn regressor of an allometric line (OLS or SMA) on already-logged data.

    Parameters
    ----------
    method : ``"sma"`` or ``"ols"``.
    alpha : 1 - confidence level of ``result_``'s intervals.
    n_boot : if > 0 the intervals are paired BCa bootstrap ones, else exact/t.
    random_state : seed of the bootstrap.
    feature : the column of ``X`` that is the line's predictor (a line has one; the other
        columns are not used, so the estimator can sit in a pipeline that carries more).

    ``X`` is ``(n, k)`` with ``feature < k``, ``y`` ``(n,)``; ``fit`` needs at least 3 samples
    and both the predictor and ``y`` varying.  Attributes after ``fit``: ``slope_``,
    ``intercept_``, ``result_`` (:class:`LineFit`), ``n_features_in_``.  ``score`` is the R^2 of
    :class:`~sklearn.base.RegressorMixin` (for SMA that of the SMA line, below the OLS one).
    """

    def __init__(self, method: Method = "sma", alpha: float = 0.05, n_boot: int = 0,
                 random_state: int | None = None, feature: int = 0) -> None:
        self.method = method
        self.alpha = alpha
        self.n_boot = n_boot
        self.random_state = random_state
        self.feature = feature

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        # one predictor: scikit-learn's multi-feature test problems are not fitted well by a
        # line on one of their columns (its score check does not apply)
        tags.regressor_tags.poor_score = True
        return tags

    def fit(self, X: np.ndarray, y: np.ndarray) -> LineFitter:
        if self.method not in ("ols", "sma"):
            raise ValueError(f"method must be 'ols' or 'sma', got {self.method!r}")
        X, y = validate_data(self, X, y, y_numeric=True, ensure_min_samples=3)
        if not 0 <= self.feature < X.shape[1]:
            raise ValueError(f"feature {self.feature} is not a column of X "
                             f"({X.shape[1]} features)")
        x = X[:, self.feature].astype(float)
        y = np.asarray(y, dtype=float)
        if self.n_boot > 0:
            self.result_ = bootstrap_line(x, y, self.method, n_boot=self.n_boot,
                                          alpha=self.alpha, random_state=self.random_state)
        else:
            self.result_ = fit_line(x, y, self.method, self.alpha)
        self.slope_ = self.result_.slope
        self.intercept_ = self.result_.intercept
        return self

    def predict(self, X: np.ndarray) -> np.ndarray:
        check_is_fitted(self)
        X = validate_data(self, X, reset=False)
        return self.intercept_ + self.slope_ * X[:, self.feature].astype(float)


def slope_test(x: np.ndarray, y: np.ndarray, value: float = 1.0, method: Method = "sma"
               ) -> TestResult:
    """Test H0: slope = ``value`` (``value = 1`` is isometry on log-log axes).

    SMA (W06 section on one-sample tests): the correlation r_rf between residuals
    ``y - value x`` and fitted axis ``y + value x`` is zero under H0;
    ``F = (n - 2) r_rf^2 / (1 - r_rf^2) ~ F(1, n - 2)``.  OLS: ``F = t^2`` of the slope.
    """
    x, y = _as_xy(x, y)
    n = x.size
    if method == "sma":
        res, fit = y - value * x, y + value * x
        r_rf = np.corrcoef(res, fit)[0, 1]
        f = (n - 2) * r_rf**2 / (1 - r_rf**2)
        est = fit_line(x, y, "sma").slope
    else:
        line = fit_line(x, y, "ols")
        f = (line.slope - value) ** 2 / line.slope_var
        est = line.slope
    return TestResult(f"{method}_slope_eq_{value:g}", float(f),
                      float(stats.f.sf(f, 1, n - 2)), (1.0, float(n - 2)), "F", float(est))


def _group_arrays(x: np.ndarray, y: np.ndarray, groups: np.ndarray
                  ) -> tuple[np.ndarray, list[np.ndarray]]:
    x, y = np.asarray(x, float), np.asarray(y, float)
    labels, inv = np.unique(np.asarray(groups), return_inverse=True)
    if labels.size < 2:
        raise ValueError("need at least two groups to compare lines")
    return labels, [np.flatnonzero(inv == k) for k in range(labels.size)]


def _sma_l12(b: float | np.ndarray, vx: np.ndarray, vy: np.ndarray, cxy: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
    """Variances of fitted axis (y + b x) and residual (y - b x), over 2|b| (Warton & Weber)."""
    b = np.asarray(b, dtype=float)
    l1 = (b**2 * vx + 2 * b * cxy + vy) / (2 * np.abs(b))
    l2 = (b**2 * vx - 2 * b * cxy + vy) / (2 * np.abs(b))
    return l1, l2


def common_slope_test(x: np.ndarray, y: np.ndarray, groups: np.ndarray,
                      method: Method = "sma") -> TestResult:
    """Test H0: all groups share one slope (elevations free).

    SMA: Warton & Weber (2002) likelihood ratio
    ``T = sum_i w_i log[l1_i(b) l2_i(b) / (l1_i(b_i) l2_i(b_i))]`` at the common slope b that
    minimises it with weights ``n_i - 1`` (the maximum-likelihood estimate, returned as
    ``estimate``), with ``w_i = n_i - 2.5`` in the statistic as smatr's ``slope.com`` does (a
    Bartlett-type small-sample correction: with ``n_i - 1`` the test rejects 8.4 % at nominal
    5 % for two groups of 8); ``T ~ chi2(g-1)``.
    OLS: ANCOVA F test of the group-by-x interaction, ``F(g - 1, n - 2g)``.
    """
    labels, members = _group_arrays(x, y, groups)
    x, y = np.asarray(x, float), np.asarray(y, float)
    g = labels.size
    if method == "ols":
        full = _ancova_rss(x, y, members, separate_slopes=True)
        red = _ancova_rss(x, y, members, separate_slopes=False)
        n = x.size
        df2 = n - 2 * g
        f = ((red[0] - full[0]) / (g - 1)) / (full[0] / df2)
        return TestResult("ols_common_slope", float(f), float(stats.f.sf(f, g - 1, df2)),
                          (float(g - 1), float(df2)), "F", float(red[1]))
    mom = [_moments(x[m], y[m]) for m in members]
    n_i = np.array([m.size for m in members], dtype=float)
    vx, vy, cxy = (np.array([mm[k] for mm in mom]) for k in (2, 3, 4))
    b_i = np.sign(cxy) * np.sqrt(vy / vx)
    l1_0, l2_0 = _sma_l12(b_i, vx, vy, cxy)
    sign = np.sign(np.sum((n_i - 1) * cxy))

    def lr(logb: float, weights: np.ndarray = n_i - 1) -> float:
        l1, l2 = _sma_l12(sign * np.exp(logb), vx, vy, cxy)
        return float(np.sum(weights * np.log(l1 * l2 / (l1_0 * l2_0))))

    lo, hi = np.log(np.abs(b_i)).min(), np.log(np.abs(b_i)).max()
    res = optimize.minimize_scalar(lr, bounds=(lo - 1e-9, hi + 1e-9), method="bounded",
                                   options={"xatol": 1e-10})
    stat = max(lr(float(res.x), n_i - SMATR_LR_OFFSET), 0.0)
    return TestResult("sma_common_slope", stat, float(stats.chi2.sf(stat, g - 1)),
                      (float(g - 1),), "chi2", float(sign * np.exp(res.x)))


def _ancova_rss(x: np.ndarray, y: np.ndarray, members: Sequence[np.ndarray], *,
                separate_slopes: bool, common_intercept: bool = False) -> tuple[float, float]:
    """Residual sum of squares of an ANCOVA design (and the common slope when there is one)."""
    n, g = x.size, len(members)
    ind = np.zeros((n, g))
    for k, m in enumerate(members):
        ind[m, k] = 1.0
    if separate_slopes:
        design = np.hstack([ind, ind * x[:, None]])
    elif common_intercept:
        design = np.column_stack([np.ones(n), x])
    else:
        design = np.column_stack([ind, x])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    rss = float(np.sum((y - design @ coef) ** 2))
    return rss, float(coef[-1]) if not separate_slopes else float("nan")


def common_elevation_test(x: np.ndarray, y: np.ndarray, groups: np.ndarray,
                          method: Method = "sma") -> TestResult:
    """Test H0: the groups share one elevation, given a common slope.

    SMA (W06, "testing for a common elevation"): with the common slope b from
    :func:`common_slope_test`, elevations ``a_i = ybar_i - b xbar_i`` have covariance
    ``V = diag(s_res,i^2 / n_i) + xbar xbar' var(b)``, ``var(b) = 1 / sum_i 1/var(b_i)``;
    the Wald statistic of equal elevations (GLS about their weighted mean) ~ chi2(g - 1).
    OLS: ANCOVA F test of the group term given a common slope, ``F(g - 1, n - g - 1)``.
    """
    labels, members = _group_arrays(x, y, groups)
    x, y = np.asarray(x, float), np.asarray(y, float)
    g, n = labels.size, x.size
    if method == "ols":
        full = _ancova_rss(x, y, members, separate_slopes=False)
        red = _ancova_rss(x, y, members, separate_slopes=False, common_intercept=True)
        df2 = n - g - 1
        f = ((red[0] - full[0]) / (g - 1)) / (full[0] / df2)
        return TestResult("ols_common_elevation", float(f), float(stats.f.sf(f, g - 1, df2)),
                          (float(g - 1), float(df2)), "F")
    b = common_slope_test(x, y, groups, "sma").estimate
    mom = [_moments(x[m], y[m]) for m in members]
    n_i = np.array([m.size for m in members], dtype=float)
    mx, my, vx, vy, cxy = (np.array([mm[k] for mm in mom]) for k in range(5))
    elev = my - b * mx
    resid_var = (vy - 2 * b * cxy + b**2 * vx) * (n_i - 1) / (n_i - 2)
    r2 = cxy**2 / (vx * vy)
    var_b = 1.0 / np.sum((n_i - 2) / (b**2 * (1 - r2)))
    cov = np.diag(resid_var / n_i) + np.outer(mx, mx) * var_b
    w = np.linalg.solve(cov, np.ones(g))
    pooled = float(w @ elev / w.sum())
    d = elev - pooled
    stat = float(d @ np.linalg.solve(cov, d))
    return TestResult("sma_common_elevation", stat, float(stats.chi2.sf(stat, g - 1)),
                      (float(g - 1),), "chi2", pooled)


# ------------------------------------------------------------------------------ group table


def fit_groups(df: pd.DataFrame, x: str, y: str, group: str, *, alpha: float,
               n_boot: int, random_state: int | None,
               isometry: float = 1.0, name: str | None = None
               ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """OLS and SMA lines of log10(y) on log10(x) per group, and the tests between them.

    Parameters
    ----------
    df : table with positive ``x`` and ``y`` columns and a ``group`` column.
    x, y, group : column names.
    n_boot : BCa bootstrap replicates for the ``*_bca`` rows (0 skips them).
    isometry : slope value tested per group (1 for lengths on lengths).
    name : suffix of the ``fit`` labels (``"<method>_<name>"``; default ``"<y>_on_<x>"``).

    Returns
    -------
    (fits: ``group, fit, parameter, estimate, ci_low, ci_high, n, ci_method``;
     tests: ``group, test, statistic, p_value``; groups ``all`` for the between-group tests)
    """
    lx = np.log10(df[x].to_numpy(dtype=float))
    ly = np.log10(df[y].to_numpy(dtype=float))
    grp = df[group].astype(str).to_numpy()
    fit_rows, test_rows = [], []
    name = name or f"{y}_on_{x}"
    seeds = np.random.SeedSequence(random_state).spawn(len(np.unique(grp)))
    for k, g in enumerate(np.unique(grp)):
        m = grp == g
        for method in ("ols", "sma"):
            fits = [fit_line(lx[m], ly[m], method, alpha)]
            if n_boot > 0:
                fits.append(bootstrap_line(lx[m], ly[m], method, n_boot=n_boot, alpha=alpha,
                                           random_state=np.random.default_rng(seeds[k])))
            for f in fits:
                for p, est, ci in (("slope", f.slope, f.slope_ci),
                                   ("intercept", f.intercept, f.intercept_ci)):
                    fit_rows.append({"group": g, "fit": f"{method}_{name}", "parameter": p,
                                     "estimate": est, "ci_low": ci[0], "ci_high": ci[1],
                                     "n": f.n, "ci_method": f.ci_method})
            t = slope_test(lx[m], ly[m], isometry, method)
            test_rows.append({"group": g, "test": f"{method}_isometry_slope_eq_{isometry:g}",
                              "statistic": t.statistic, "p_value": t.p_value})
    if np.unique(grp).size > 1:
        test_rows += [{"group": "all", "test": t.test, "statistic": t.statistic,
                       "p_value": t.p_value}
                      for method in ("ols", "sma")
                      for t in (common_slope_test(lx, ly, grp, method),
                                common_elevation_test(lx, ly, grp, method))]
    return pd.DataFrame(fit_rows), pd.DataFrame(test_rows)


def line_bands(df: pd.DataFrame, x: str, y: str, group: str, *, alpha: float,
               name: str | None = None, points: int = 50) -> pd.DataFrame:
    """The fitted OLS and SMA lines of :func:`fit_groups` with their t bands, for drawing.

    Per group, ``points`` values of log10(x) spanning the group's range; returns
    ``group, fit, log10_x, log10_y, log10_y_low, log10_y_high`` (``fit`` labelled as in
    :func:`fit_groups`), so a figure draws the lines without refitting them.
    """
    name = name or f"{y}_on_{x}"
    frames = []
    for g, sub in df.groupby(group, sort=True):
        lx = np.log10(sub[x].to_numpy(dtype=float))
        ly = np.log10(sub[y].to_numpy(dtype=float))
        grid = np.linspace(lx.min(), lx.max(), points)
        for method in ("ols", "sma"):
            f = fit_line(lx, ly, method, alpha)
            lo, hi = f.confidence_band(grid)
            frames.append(pd.DataFrame({"group": str(g), "fit": f"{method}_{name}",
                                        "log10_x": grid, "log10_y": f.predict(grid),
                                        "log10_y_low": lo, "log10_y_high": hi}))
    return pd.concat(frames, ignore_index=True)
