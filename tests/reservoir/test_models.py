"""Each estimator against an independent computation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.linear_model import Ridge
from sklearn.utils.estimator_checks import parametrize_with_checks

from ipsw9.reservoir.models import (
    GAM,
    GRNN,
    LocalLayerEstimator,
    MultilinearRegression,
    RBFNetwork,
    SplineInterpolant,
    StepwiseRegression,
    lagged_attributes,
)


def _grnn_double_loop(Xtr, ytr, Xq, sigma):
    """Equation (5.9) written as the double loop it is printed as."""
    out = np.empty(len(Xq))
    for k in range(len(Xq)):
        num = den = 0.0
        for i in range(len(Xtr)):
            e = 0.0
            for m in range(Xtr.shape[1]):
                e += (Xq[k, m] - Xtr[i, m]) ** 2 / sigma[m] ** 2
            num += ytr[i] * np.exp(-e)
            den += np.exp(-e)
        out[k] = num / den
    return out


def test_grnn_matches_double_loop_per_attribute_sigma():
    rng = np.random.default_rng(0)
    X = rng.normal(size=(25, 3))
    y = rng.normal(size=25)
    Q = rng.normal(size=(9, 3))
    sigma = np.array([0.4, 1.3, 2.0])
    est = GRNN(sigma=sigma, standardize=False).fit(X, y)
    np.testing.assert_allclose(est.predict(Q), _grnn_double_loop(X, y, Q, sigma), rtol=1e-10)


def test_grnn_chunking_and_far_queries():
    rng = np.random.default_rng(1)
    X = rng.normal(size=(300, 2))
    y = rng.normal(size=300)
    Q = rng.normal(size=(50, 2))
    big = GRNN(sigma=0.5, memory_mb=64).fit(X, y).predict(Q)
    tiny = GRNN(sigma=0.5, memory_mb=300 * 8 * 3 / 2**20).fit(X, y).predict(Q)  # 3-row chunks
    np.testing.assert_allclose(big, tiny, rtol=1e-12)
    # Far from every training point the raw weights underflow to 0/0; the shifted form returns
    # the target of the nearest training sample (the limit of (5.9) as the query runs away).
    far = GRNN(sigma=0.05, standardize=False).fit(X, y).predict(np.array([[40.0, 40.0]]))
    nearest = np.argmin(np.sum((X - 40.0) ** 2, axis=1))
    assert np.isfinite(far).all()
    np.testing.assert_allclose(far, y[nearest], rtol=1e-6)


@pytest.mark.parametrize("prewhitening", [0.0, 0.05, 1.0])
def test_mlr_matches_sklearn_ridge(prewhitening):
    rng = np.random.default_rng(2)
    X = rng.normal(size=(80, 4)) * [1, 10, 0.1, 3] + [5, -2, 0, 1]
    y = X @ [1.0, 0.2, -3.0, 0.5] + rng.normal(size=80)
    est = MultilinearRegression(prewhitening=prewhitening).fit(X, y)
    Xs = (X - X.mean(0)) / X.std(0)
    lam = prewhitening * 80.0  # mean diagonal of Â^T Â is N for standardised attributes
    assert est.lambda_ == pytest.approx(lam)
    ref = Ridge(alpha=lam, fit_intercept=True, solver="cholesky").fit(Xs, y)
    np.testing.assert_allclose(est.predict(X), ref.predict(Xs), rtol=1e-9, atol=1e-9)
    # (5.4) as printed penalises w_0 too: Ridge without intercept on Â = [1, A].
    lit = MultilinearRegression(prewhitening=prewhitening, penalize_intercept=True).fit(X, y)
    A = np.column_stack([np.ones(80), Xs])
    ref2 = Ridge(alpha=lam, fit_intercept=False, solver="cholesky").fit(A, y)
    np.testing.assert_allclose(lit.predict(X), ref2.predict(A), rtol=1e-9, atol=1e-9)


def test_mlr_confidence_intervals_match_ols():
    import statsmodels.api as sm

    rng = np.random.default_rng(3)
    X = rng.normal(size=(60, 2)) * [2.0, 0.5] + [1.0, 3.0]
    y = 1.5 + X @ [0.7, -2.0] + rng.normal(size=60)
    ci = MultilinearRegression(0.0).fit(X, y).conf_int(0.05, names=["a", "b"])
    ols = sm.OLS(y, sm.add_constant(X)).fit()
    np.testing.assert_allclose(ci["estimate"], ols.params, rtol=1e-9)
    np.testing.assert_allclose(ci["std_error"], ols.bse, rtol=1e-7)
    np.testing.assert_allclose(ci[["lower", "upper"]].to_numpy(), ols.conf_int(0.05), rtol=1e-7)


@pytest.mark.parametrize("detrend", [True, False])
@pytest.mark.parametrize("alpha", [0.15, 1.0, 1.7])
def test_spline_reproduces_training_points(alpha, detrend):
    rng = np.random.default_rng(4)
    X = rng.normal(size=(60, 4))
    y = np.sin(X[:, 0]) + X[:, 1] ** 2 + rng.normal(size=60)
    est = SplineInterpolant(alpha=alpha, detrend=detrend).fit(X, y)
    assert est.solver_ == "lu"
    np.testing.assert_allclose(est.predict(X), y, atol=1e-8 * np.abs(y).max())


def test_spline_detrend_is_exact_for_a_linear_target():
    # A purely linear target is taken out by L(x) (§5.5.2): the spline part is zero.
    rng = np.random.default_rng(5)
    X = rng.normal(size=(40, 3))
    y = 3.0 + X @ [1.0, -2.0, 0.5]
    est = SplineInterpolant(alpha=0.15).fit(X, y)
    Q = rng.normal(size=(10, 3))
    np.testing.assert_allclose(est.predict(Q), 3.0 + Q @ [1.0, -2.0, 0.5], atol=1e-8)


def test_spline_stable_for_near_coincident_points():
    rng = np.random.default_rng(6)
    X = rng.normal(size=(50, 3))
    y = rng.normal(size=50)
    X2 = np.vstack([X, X[:5] + 1e-12])  # five near-duplicates with different targets
    y2 = np.concatenate([y, y[:5] + 1.0])
    est = SplineInterpolant(alpha=0.15, standardize=False).fit(X2, y2)
    pred = est.predict(rng.normal(size=(20, 3)))
    assert np.isfinite(pred).all()
    assert np.abs(est.weights_).max() < 1e6
    # Merged points become one centre with the mean target; the others are still reproduced
    # exactly.  (phi = z^0.15 is so steep at 0 that 1e-12 away already differs by ~2%: compare at
    # the merged centres, which are the points the interpolant actually passes through.)
    assert est.centres_.shape[0] == 50
    centres = est.centres_
    order = np.argsort(np.linalg.norm(centres[:, None, :] - X[None, :, :], axis=2), axis=0)[0]
    fit = est.predict(centres[order])
    np.testing.assert_allclose(fit[:5], y[:5] + 0.5, atol=1e-7)
    np.testing.assert_allclose(fit[5:], y[5:], atol=1e-7)
    # Without merging and with a smooth phi (alpha = 1.5: phi(1e-12) = 1e-18) the system is
    # singular to working precision: the rcond check switches to the truncated eigen-solve.
    raw = SplineInterpolant(alpha=1.5, merge_tol=0.0).fit(X2, y2)
    assert raw.solver_ == "eigh"
    q = raw.predict(rng.normal(size=(5, 3)))
    assert np.isfinite(q).all() and np.abs(q).max() < 10 * np.abs(y2).max()


def test_rbfn_interpolates_with_vanishing_ridge_and_matches_direct_solve():
    rng = np.random.default_rng(8)
    X = rng.normal(size=(40, 2))
    y = rng.normal(size=40)
    est = RBFNetwork(sigma=0.5, ridge=1e-12, standardize=False).fit(X, y)
    np.testing.assert_allclose(est.predict(X), y, atol=1e-6)
    # Independent: build Φ (5.5) with explicit loops-free broadcasting and solve (5.8).
    d2 = ((X[:, None, :] - X[None, :, :]) ** 2).sum(-1)
    w = np.linalg.solve(np.exp(-d2 / 0.25) + 1e-12 * np.eye(40), y - y.mean())
    Q = rng.normal(size=(7, 2))
    dq = ((Q[:, None, :] - X[None, :, :]) ** 2).sum(-1)
    np.testing.assert_allclose(est.predict(Q), np.exp(-dq / 0.25) @ w + y.mean(), rtol=1e-6)


def test_gam_recovers_known_additive_function():
    rng = np.random.default_rng(9)
    n = 600
    X = rng.uniform(-2, 2, size=(n, 3))
    f0 = np.sin(1.5 * X[:, 0])
    f1 = 0.5 * X[:, 1] ** 2
    y = 1.0 + f0 + f1 + 0.0 * X[:, 2] + 0.2 * rng.normal(size=n)
    est = GAM(n_splines=12).fit(X, y)
    grid = np.linspace(-1.8, 1.8, 50)
    for j, truth in ((0, np.sin(1.5 * grid)), (1, 0.5 * grid**2), (2, 0.0 * grid)):
        pd_j = est.partial_dependence(j, grid)
        err = (pd_j - pd_j.mean()) - (truth - truth.mean())
        assert np.sqrt(np.mean(err**2)) < 0.08, j
    resid = est.predict(X) - y
    assert np.std(resid) < 0.23  # close to the noise level 0.2


def test_local_layer_matches_one_spline_per_layer():
    rng = np.random.default_rng(10)
    xy = rng.uniform(0, 5000, size=(8, 2))
    t = np.arange(1000.0, 1040.0, 2.0)
    X = np.column_stack([np.repeat(xy, t.size, axis=0), np.tile(t, 8)])
    y = rng.normal(3000, 200, size=len(X))
    keep = rng.random(len(X)) > 0.15  # some wells miss some samples
    X, y = X[keep], y[keep]
    est = LocalLayerEstimator(layer_ms=4.0, alpha=1.2, min_wells=3, plane_min_wells=3).fit(X, y)
    Q = np.column_stack([rng.uniform(0, 5000, 30), rng.uniform(0, 5000, 30),
                         rng.choice(t, 30)])
    got = est.predict(Q)
    layer = np.floor(X[:, 2] / 4.0)
    for k, q in enumerate(Q):
        sel = layer == np.floor(q[2] / 4.0)
        pts = X[sel, :2] / 1000.0
        uniq, inv = np.unique(pts, axis=0, return_inverse=True)
        vals = np.bincount(inv.ravel(), y[sel]) / np.bincount(inv.ravel())
        A = np.column_stack([np.ones(len(uniq)), uniq])
        c = np.linalg.lstsq(A, vals, rcond=None)[0]
        ref = SplineInterpolant(alpha=1.2, detrend=False, standardize=False).fit(
            uniq, vals - A @ c)
        expect = ref.predict(q[None, :2] / 1000.0)[0] + c @ [1.0, *(q[:2] / 1000.0)]
        assert got[k] == pytest.approx(expect, rel=1e-6)


def test_local_layer_recovers_a_planar_field():
    rng = np.random.default_rng(11)
    xy = rng.uniform(0, 4000, size=(6, 2))
    t = np.arange(0.0, 20.0, 4.0)
    X = np.column_stack([np.repeat(xy, t.size, axis=0), np.tile(t, 6)])
    y = 3000 + 0.05 * X[:, 0] - 0.02 * X[:, 1] + 10 * X[:, 2]
    est = LocalLayerEstimator(layer_ms=4.0, plane_min_wells=3).fit(X, y)
    Q = np.column_stack([rng.uniform(0, 4000, (10, 2)), rng.choice(t, 10)])
    np.testing.assert_allclose(est.predict(Q), 3000 + 0.05 * Q[:, 0] - 0.02 * Q[:, 1]
                               + 10 * Q[:, 2], rtol=1e-9)


def test_lagged_attributes_stay_inside_wells():
    X = np.arange(10.0)[:, None]
    wells = np.array(list("aaaabbbbbb"), dtype=object)
    Z = lagged_attributes(X, wells, 3)[:, 0, :]
    np.testing.assert_array_equal(Z[3], [2.0, 3.0, 3.0])  # last of well a: no look into b
    np.testing.assert_array_equal(Z[4], [4.0, 4.0, 5.0])  # first of well b
    with pytest.raises(ValueError, match="contiguous"):
        lagged_attributes(X, np.array(list("aabbaabbaa"), dtype=object), 3)


def test_stepwise_finds_planted_attributes_and_operator():
    rng = np.random.default_rng(12)
    n_w, n = 6, 60
    wells = np.repeat(np.arange(n_w).astype(str).astype(object), n)
    X = rng.normal(size=(n_w * n, 5))
    lagged = lagged_attributes(X, wells, 3)
    # Target: attribute 2 through a 3-point operator plus attribute 4, plus noise.
    y = lagged[:, 2, :] @ [0.5, 1.0, -0.7] + 0.6 * X[:, 4] + 0.3 * rng.normal(size=len(X))
    est = StepwiseRegression(operator_length=3).fit(X, y, wells=wells)
    assert list(est.order_[:2]) == [2, 4]
    assert est.n_selected_ in (2, 3)
    assert est.validation_error_[1] < est.validation_error_[0]
    assert np.all(np.diff(est.training_error_) <= 1e-12)  # nested models: training error falls
    plain = StepwiseRegression(operator_length=1).fit(X, y, wells=wells)
    assert est.validation_error_.min() < plain.validation_error_.min()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), log_sigma=st.floats(-2.0, 2.0),
       n=st.integers(2, 40), m=st.integers(1, 4))
def test_grnn_is_a_convex_combination_of_training_targets(seed, log_sigma, n, m):
    """(5.9) is a weighted mean with positive weights: predictions stay in [min t, max t]."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, m))
    y = rng.normal(size=n)
    p = GRNN(sigma=10.0**log_sigma).fit(X, y).predict(rng.normal(size=(15, m)) * 5)
    assert np.all(p >= y.min() - 1e-12) and np.all(p <= y.max() + 1e-12)


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), alpha=st.floats(0.05, 1.9), n=st.integers(5, 40))
def test_spline_interpolates_for_any_alpha_in_0_2(seed, alpha, n):
    """Micchelli: for 0 < α < 2 the matrix (5.15) of distinct points is non-singular."""
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(n, 3))
    y = rng.normal(size=n)
    est = SplineInterpolant(alpha=alpha).fit(X, y)
    np.testing.assert_allclose(est.predict(X), y, atol=1e-6 * max(1.0, np.abs(y).max()))


# The local depth-layer estimator reads X as (x_m, y_m, time_ms): checks that fit it on
# generic data of another width cannot apply to it (its own tests below cover fit/predict).
_LOCAL_LAYER_NEEDS_3_COLUMNS = "X must be (x_m, y_m, time_ms): 3 columns"
_LOCAL_LAYER_CHECKS = (
    "check_estimators_overwrite_params", "check_estimators_fit_returns_self",
    "check_readonly_memmap_input", "check_n_features_in_after_fitting",
    "check_positive_only_tag_during_fit", "check_estimators_dtypes", "check_dtype_object",
    "check_regressors_train", "check_regressor_data_not_an_array",
    "check_regressors_no_decision_function", "check_regressors_int", "check_fit2d_1sample",
    "check_fit2d_1feature", "check_fit_idempotent", "check_fit_check_is_fitted",
    "check_n_features_in",
)


def _expected_failures(est):
    if isinstance(est, LocalLayerEstimator):
        return dict.fromkeys(_LOCAL_LAYER_CHECKS, _LOCAL_LAYER_NEEDS_3_COLUMNS)
    return {}


@parametrize_with_checks(
    [MultilinearRegression(), GRNN(), RBFNetwork(), SplineInterpolant(),
     StepwiseRegression(), GAM(lam=1.0, n_splines=5), LocalLayerEstimator()],
    expected_failed_checks=_expected_failures,
)
def test_scikit_learn_estimator_checks(estimator, check):
    """Every estimator of the catalogue is a scikit-learn regressor (is_regressor, clone,
    input validation, n_features_in_, pickling, ...)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        check(estimator)
