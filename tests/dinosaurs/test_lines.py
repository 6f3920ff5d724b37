"""Generic line fits (ipsw9.dinosaurs.lines): OLS/SMA against statsmodels, scipy and smatr;
interval coverage; the scikit-learn estimator."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import statsmodels.api as sm
import statsmodels.formula.api as smf
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats
from sklearn.utils.estimator_checks import parametrize_with_checks

from ipsw9.dinosaurs import lines as ln
from ipsw9.dinosaurs.data import simulate_measurements

DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "dinosaurs"


def bivariate(n: int, slope: float, seed: int, intercept: float = 0.3, r: float = 0.8):
    """Bivariate normal sample whose SMA slope (sd_y / sd_x) is ``slope``, correlation r."""
    rng = np.random.default_rng(seed)
    z = rng.multivariate_normal([0, 0], [[1, r], [r, 1]], size=n)
    return 1.0 + z[:, 0], intercept + slope * (1.0 + z[:, 1])


def test_sma_slope_is_geometric_mean_of_the_two_ols_slopes():
    x, y = bivariate(40, 1.7, 0)
    b_yx = ln.fit_line(x, y, "ols").slope
    b_xy = ln.fit_line(y, x, "ols").slope
    assert ln.fit_line(x, y, "sma").slope == pytest.approx(np.sqrt(b_yx / b_xy), rel=1e-12)


def test_ols_line_matches_statsmodels():
    x, y = bivariate(25, 0.6, 1)
    ours = ln.fit_line(x, y, "ols", alpha=0.1)
    ref = sm.OLS(y, sm.add_constant(x)).fit()
    np.testing.assert_allclose(ours.params, ref.params, rtol=1e-10)
    np.testing.assert_allclose(ours.conf_int(), ref.conf_int(alpha=0.1), rtol=1e-10)


def test_exact_sma_interval_is_the_inversion_of_the_slope_test():
    # Pitman's interval: its end points are exactly where the r_rf test has p = alpha.
    x, y = bivariate(18, 2.3, 2)
    fit = ln.fit_line(x, y, "sma", alpha=0.05)
    for end in fit.slope_ci:
        assert ln.slope_test(x, y, end, "sma").p_value == pytest.approx(0.05, abs=1e-9)
    assert ln.slope_test(x, y, fit.slope, "sma").p_value == pytest.approx(1.0)


def test_sma_intervals_cover_at_the_nominal_rate():
    cis = np.array([ln.fit_line(*bivariate(15, 1.5, s, r=0.7), "sma").slope_ci
                    for s in range(600)])
    hits = (cis[:, 0] <= 1.5) & (1.5 <= cis[:, 1])
    # binomial(600, 0.95): 99.9% of outcomes lie in [0.925, 0.972]
    assert 0.92 <= hits.mean() <= 0.975


def test_sma_elevation_interval_covers_at_the_nominal_rate():
    hits = []
    for s in range(500):
        x, y = bivariate(20, 1.5, 1000 + s, intercept=0.3, r=0.8)
        lo, hi = ln.fit_line(x, y, "sma").intercept_ci
        hits.append(lo <= 0.3 <= hi)
    assert 0.92 <= np.mean(hits) <= 0.98


@pytest.mark.parametrize("method", ["sma", "ols"])
def test_bca_bootstrap_matches_scipy(method):
    x, y = bivariate(30, 0.8, 3)
    ours = ln.bootstrap_line(x, y, method, n_boot=20000, random_state=1)

    def slope(xx, yy, axis=-1):
        return ln._line(xx, yy, method)[0]

    ref = stats.bootstrap((x, y), slope, paired=True, vectorized=True, n_resamples=20000,
                          method="BCa", random_state=2).confidence_interval
    width = ref.high - ref.low
    assert ours.slope_ci[0] == pytest.approx(ref.low, abs=0.03 * width)
    assert ours.slope_ci[1] == pytest.approx(ref.high, abs=0.03 * width)


def smatr_common_slope(groups):
    """The iterative common-slope estimator of smatr's b.com.est (Warton & Weber 2002)."""
    z = np.array([[np.var(y, ddof=1), np.var(x, ddof=1), np.cov(x, y)[0, 1]] for x, y in groups])
    n = np.array([len(x) for x, _ in groups], dtype=float)
    zcom = z.T @ (n - 1)
    b = 0.0
    for _ in range(200):
        b_new = np.sign(zcom[2]) * np.sqrt(zcom[0] / zcom[1])
        l1 = (b_new**2 * z[:, 1] + 2 * b_new * z[:, 2] + z[:, 0]) / 2 / abs(b_new)
        l2 = (b_new**2 * z[:, 1] - 2 * b_new * z[:, 2] + z[:, 0]) / 2 / abs(b_new)
        zcom = z.T @ (n * (1 / l2 + 1 / l1))
        if abs(b_new - b) < 1e-12:
            break
        b = b_new
    return b


def test_common_sma_slope_matches_the_smatr_iteration():
    # the iteration is a fixed point of the likelihood with n weights; ours uses n - 1, so
    # agreement is to O(1/n) -- use large groups to make the comparison sharp.
    parts = [bivariate(400, 1.2, 10), bivariate(500, 1.35, 11), bivariate(450, 1.25, 12)]
    x = np.concatenate([p[0] for p in parts])
    y = np.concatenate([p[1] for p in parts])
    g = np.repeat(["a", "b", "c"], [400, 500, 450])
    ours = ln.common_slope_test(x, y, g, "sma").estimate
    assert ours == pytest.approx(smatr_common_slope(parts), rel=2e-3)


@pytest.mark.parametrize("which", ["slope", "elevation"])
def test_sma_group_tests_hold_their_size_and_have_power(which):
    fn = ln.common_slope_test if which == "slope" else ln.common_elevation_test
    p_null, p_alt = [], []
    for s in range(300):
        x1, y1 = bivariate(20, 1.0, 2 * s)
        x2, y2 = bivariate(20, 1.0, 2 * s + 1)
        g = np.repeat(["a", "b"], 20)
        p_null.append(fn(np.r_[x1, x2], np.r_[y1, y2], g, "sma").p_value)
        # alternative: steeper second slope, or a shifted second elevation
        y2a = (1 + 1.0 * (y2 - y2.mean())) * 1.8 + y2.mean() if which == "slope" else y2 + 0.8
        p_alt.append(fn(np.r_[x1, x2], np.r_[y1, y2a], g, "sma").p_value)
    assert 0.02 <= np.mean(np.array(p_null) < 0.05) <= 0.09
    assert np.mean(np.array(p_alt) < 0.05) > 0.8


def test_ols_group_tests_match_statsmodels_anova():
    parts = [bivariate(15, 1.0, 20), bivariate(17, 1.4, 21)]
    df = pd.DataFrame({"x": np.r_[parts[0][0], parts[1][0]],
                       "y": np.r_[parts[0][1], parts[1][1] + 0.2],
                       "g": np.repeat(["a", "b"], [15, 17])})
    common = smf.ols("y ~ g + x", df).fit()
    inter = smf.ols("y ~ g * x", df).fit()
    single = smf.ols("y ~ x", df).fit()
    f_slope = sm.stats.anova_lm(common, inter)["F"].iloc[1]
    f_elev = sm.stats.anova_lm(single, common)["F"].iloc[1]
    assert ln.common_slope_test(df.x, df.y, df.g, "ols").statistic == pytest.approx(f_slope)
    assert ln.common_elevation_test(df.x, df.y, df.g, "ols").statistic == pytest.approx(f_elev)


@pytest.mark.parametrize("seed", [2005, 0, 1, 2, 3])
def test_planted_tail_on_leg_slopes_inside_intervals(seed):
    table, truth = simulate_measurements({"biped": 20, "quadruped": 20}, seed=seed)
    fits, _ = ln.fit_groups(table, "leg_length_m", "tail_length_m", "group", n_boot=0,
                            alpha=0.05, random_state=None, name="tail_on_leg")
    misses = 0
    for g in ("biped", "quadruped"):
        planted = truth["groups"][g]["tail_on_leg"]
        for method in ("ols", "sma"):
            row = fits[(fits.group == g) & (fits.fit == f"{method}_tail_on_leg")
                       & (fits.parameter == "slope")].iloc[0]
            misses += not (row.ci_low <= planted[f"{method}_slope"] <= row.ci_high)
    # four 95% intervals per seed: more than one miss happens with probability < 2%
    assert misses <= 1


def test_line_fitter_is_a_scikit_learn_estimator():
    from sklearn.base import clone

    x, y = bivariate(30, 1.3, 5)
    est = ln.LineFitter(method="sma", n_boot=200, random_state=0).fit(x[:, None], y)
    assert est.get_params()["method"] == "sma"
    assert clone(est).get_params() == est.get_params()
    np.testing.assert_allclose(est.predict(x[:3, None]), est.intercept_ + est.slope_ * x[:3])
    assert est.result_.ci_method == "bca200"


def test_bad_line_inputs_raise():
    with pytest.raises(ValueError, match="at least 3"):
        ln.fit_line([1.0, 2.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="finite"):
        ln.fit_line([1.0, np.nan, 2.0], [1.0, 2.0, 3.0])


@pytest.fixture(scope="module")
def masstimate():
    path = DATA / "masstimate_dino_comparisons.csv"
    if not path.exists():
        pytest.skip(f"real data not found at {path}")
    raw = pd.read_csv(path)
    # one row per taxon (median over published reconstructions), as PROVENANCE.md advises
    return raw.groupby(["Taxon", "Gait"], as_index=False).agg(
        FC=("FC", "median"), mass=("Recon.BM", "median"))


def test_real_limb_data_mass_exponent_near_published(masstimate):
    """Campione & Evans (2012): body mass scales with limb circumference as C^2.749."""
    fits, tests = ln.fit_groups(masstimate, "FC", "mass", "Gait", n_boot=500, isometry=3.0,
                                alpha=0.05, random_state=0, name="mass_on_fc")
    ols = fits[(fits.fit == "ols_mass_on_fc") & (fits.parameter == "slope")
               & (fits.ci_method == "t")].set_index("group")
    assert set(ols.index) == {"bip", "quad"}
    for g in ("bip", "quad"):
        assert 2.5 < ols.loc[g, "estimate"] < 3.0
        assert ols.loc[g, "ci_low"] <= 2.749 <= ols.loc[g, "ci_high"]
        assert ols.loc[g, "n"] > 50
    # one scaling law for both gaits: no evidence of different slopes between the gaits
    t = tests.set_index("test")
    assert t.loc["ols_common_slope", "p_value"] > 0.05
    assert t.loc["sma_common_slope", "p_value"] > 0.05


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(5, 60), scale=st.floats(0.1, 10.0),
       shift=st.floats(-5.0, 5.0))
def test_sma_is_symmetric_and_equivariant(seed, n, scale, shift):
    """SMA treats x and y alike (W06): swapping them inverts slope and interval; rescaling
    y rescales both; the exact interval always contains the estimate."""
    x, y = bivariate(n, 1.3, seed, r=0.6)
    fwd, back = ln.fit_line(x, y, "sma"), ln.fit_line(y, x, "sma")
    assert back.slope == pytest.approx(1 / fwd.slope, rel=1e-10)
    np.testing.assert_allclose(sorted(1 / np.array(back.slope_ci)), fwd.slope_ci, rtol=1e-8)
    moved = ln.fit_line(x, scale * y + shift, "sma")
    assert moved.slope == pytest.approx(scale * fwd.slope, rel=1e-10)
    np.testing.assert_allclose(moved.slope_ci, scale * np.array(fwd.slope_ci), rtol=1e-8)
    assert fwd.slope_ci[0] < fwd.slope < fwd.slope_ci[1]


@parametrize_with_checks([ln.LineFitter(), ln.LineFitter(method="ols")])
def test_line_fitter_passes_the_scikit_learn_estimator_checks(estimator, check):
    check(estimator)


def test_line_fitter_is_a_regressor_and_fits_as_fit_line():
    from sklearn.base import is_regressor

    x, y = bivariate(25, 0.8, 3)
    assert is_regressor(ln.LineFitter())
    for method in ("ols", "sma"):
        est = ln.LineFitter(method=method).fit(x[:, None], y)
        ref = ln.fit_line(x, y, method)
        assert (est.slope_, est.intercept_) == (ref.slope, ref.intercept)
        assert est.n_features_in_ == 1
    two = np.column_stack([np.ones_like(x), x])
    np.testing.assert_allclose(ln.LineFitter(feature=1).fit(two, y).predict(two),
                               ln.LineFitter().fit(x[:, None], y).predict(x[:, None]))
    with pytest.raises(ValueError, match="not a column"):
        ln.LineFitter(feature=2).fit(two, y)


def test_results_objects_have_summary_frames():
    x, y = bivariate(20, 1.1, 7)
    f = ln.fit_line(x, y, "sma")
    sf = f.summary_frame()
    np.testing.assert_allclose(sf[["ci_low", "ci_high"]].to_numpy(), f.conf_int())
    assert sf.loc["slope", "estimate"] == f.slope
    t = ln.slope_test(x, y, 1.0, "sma")
    row = t.summary_frame().loc[t.test]
    assert (row["statistic"], row["p_value"]) == (t.statistic, t.p_value)
