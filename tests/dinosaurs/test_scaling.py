"""The scaling laws of section 1.2 (ipsw9.dinosaurs.scaling): exponents (1.2) against OLS and
statsmodels, planted-truth coverage, the verbal claims."""

from __future__ import annotations

import numpy as np
import pytest
import statsmodels.api as sm
from scipy import optimize

from ipsw9.dinosaurs import lines as ln
from ipsw9.dinosaurs import scaling as sc
from ipsw9.dinosaurs.data import DEFAULT_MODELS, simulate_measurements


def test_optimal_exponents_minimise_the_variance_and_equal_ols():
    table, _ = simulate_measurements({"biped": 25, "quadruped": 4}, seed=3)
    b = table[table.group == "biped"]
    lt, ll, rt = (b[c].to_numpy() for c in ("tail_length_m", "leg_length_m", "tail_radius_m"))
    fit = sc.optimal_exponents(lt, ll, rt, alpha=0.05)
    # second method: minimise the variance of the log expression numerically
    res = optimize.minimize(lambda ab: np.var(sc.log_invariant(lt, ll, rt, *ab)), x0=[1.0, 0.0],
                            method="Nelder-Mead", options={"xatol": 1e-10, "fatol": 1e-14})
    np.testing.assert_allclose(fit.params[:2], res.x, atol=1e-5)
    ref = sm.OLS(np.log10(ll), sm.add_constant(np.column_stack([np.log10(lt), np.log10(rt)]))).fit()
    np.testing.assert_allclose(fit.params, [ref.params[1], ref.params[2], -ref.params[0]])
    np.testing.assert_allclose(fit.conf_int()[:2], ref.conf_int()[1:], rtol=1e-10)
    # the log expression's mean is log_const
    assert np.mean(sc.log_invariant(lt, ll, rt, *fit.params[:2])) == pytest.approx(fit.params[2])


def test_exponent_f_test_matches_statsmodels_linear_restriction():
    table, _ = simulate_measurements({"biped": 22, "quadruped": 4}, seed=4)
    b = table[table.group == "biped"]
    lt, ll, rt = (np.log10(b[c]) for c in ("tail_length_m", "leg_length_m", "tail_radius_m"))
    ref = sm.OLS(ll.to_numpy(), sm.add_constant(np.column_stack([lt, rt]))).fit()
    ours = {t.test: t for t in sc.exponent_tests(b.tail_length_m, b.leg_length_m,
                                                 b.tail_radius_m)}
    for law, (a0, b0) in (("cantilever", sc.CANTILEVER), ("beam_pendulum_1_1", sc.BEAM_PENDULUM)):
        f = ref.f_test((np.array([[0, 1, 0], [0, 0, 1]]), np.array([a0, b0])))
        assert ours[f"F_{law}"].statistic == pytest.approx(float(f.fvalue))
        assert ours[f"F_{law}"].p_value == pytest.approx(float(f.pvalue), rel=1e-6, abs=1e-300)


def test_planted_exponents_are_covered_over_many_seeds():
    """Done-when of issue 3: the planted (a, b) lie inside the 95% intervals (coverage)."""
    inside = {("biped", "a"): [], ("biped", "b"): [], ("quadruped", "a"): [],
              ("quadruped", "b"): []}
    for seed in range(150):
        table, truth = simulate_measurements({"biped": 20, "quadruped": 20}, seed=seed)
        for g, sub in table.groupby("group"):
            ci = sc.optimal_exponents(sub.tail_length_m, sub.leg_length_m,
                                      sub.tail_radius_m, alpha=0.05).conf_int()
            for k, name in enumerate("ab"):
                inside[(g, name)].append(ci[k, 0] <= truth["groups"][g][name] <= ci[k, 1])
    for key, hits in inside.items():
        assert 0.89 <= np.mean(hits) <= 0.99, (key, np.mean(hits))


def test_default_data_cover_every_planted_exponent():
    """config.yaml's default (seed 2005, 20 + 20 taxa): the planted (a, b) are inside."""
    table, truth = simulate_measurements({"biped": 20, "quadruped": 20}, seed=2005)
    for g, sub in table.groupby("group"):
        fit = sc.optimal_exponents(sub.tail_length_m, sub.leg_length_m, sub.tail_radius_m, alpha=0.05)
        planted = [truth["groups"][g][k] for k in ("a", "b", "log_const")]
        ci = fit.conf_int()
        assert np.all((ci[:, 0] <= planted) & (planted <= ci[:, 1])), g


def test_population_moments_of_the_generator_are_right():
    table, truth = simulate_measurements({"biped": 60000, "quadruped": 60000}, seed=9)
    for g, sub in table.groupby("group"):
        lx, ly = np.log10(sub.leg_length_m), np.log10(sub.tail_length_m)
        assert ln.fit_line(lx, ly, "ols").slope == pytest.approx(
            truth["groups"][g]["tail_on_leg"]["ols_slope"], abs=0.01)
        assert ln.fit_line(lx, ly, "sma").slope == pytest.approx(
            truth["groups"][g]["tail_on_leg"]["sma_slope"], abs=0.01)
        ratio = np.exp(np.median(np.log(sub.tail_length_m / sub.leg_length_m)))
        assert ratio == pytest.approx(DEFAULT_MODELS[g].tail_to_leg, rel=0.03)


def test_verbal_claims_against_the_chapters_exponents():
    table, _ = simulate_measurements({"biped": 20, "quadruped": 20}, seed=2005)
    fits = {g: sc.optimal_exponents(s.tail_length_m, s.leg_length_m, s.tail_radius_m, alpha=0.05)
            for g, s in table.groupby("group")}
    claims = sc.verbal_claims(table, fits, alpha=0.05).set_index(["claim", "group"])
    dbl = "doubling L_tail at fixed L_leg multiplies R_tail by"
    # (1.2) bipeds: R ~ L_tail^(-0.45/0.39): 2^-1.154 = 0.449, "halved" holds
    assert claims.loc[(dbl, "biped"), "implied_by_published"] == pytest.approx(2 ** (-0.45 / 0.39))
    assert claims.loc[(dbl, "biped"), "published_agrees"]
    # quadrupeds: 2^(-0.23/0.69) = 2^(-1/3) = 0.79, not one-eighth (that would be 2^-3)
    assert claims.loc[(dbl, "quadruped"), "implied_by_published"] == pytest.approx(
        2 ** (-1 / 3), rel=1e-3)
    assert not claims.loc[(dbl, "quadruped"), "published_agrees"]
    # (1.1): at fixed leg R ~ L_tail^2, so doubling the tail quadruples the radius
    assert claims.loc[("under (1.1) " + dbl, "all"), "implied_by_published"] == pytest.approx(4)


def test_scaling_study_summary_frame_is_its_exponent_rows():
    table, _ = simulate_measurements({"biped": 12, "quadruped": 12}, seed=4)
    res = sc.scaling_study(table, alpha=0.05, n_boot=0, boot_seed=0)
    sf = res.summary_frame()
    for g in ("biped", "quadruped"):
        f = res.exponents[g]
        np.testing.assert_allclose(sf.loc[g].loc[list(f.names), "estimate"], f.params)
        np.testing.assert_allclose(sf.loc[g].loc[list(f.names), ["ci_low", "ci_high"]],
                                   f.conf_int())
