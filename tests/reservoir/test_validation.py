"""Leave-one-well-out scoring, nested tuning and the absence of leakage across wells."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from sklearn.base import BaseEstimator, RegressorMixin

from ipsw9.config import default_config
from ipsw9.reservoir.data import prepare_dataset
from ipsw9.reservoir.evaluation import METHODS, evaluate_method
from ipsw9.reservoir.models import MultilinearRegression
from ipsw9.reservoir.validation import WellSearch, leave_one_well_out, per_well_scores


def test_per_well_scores_match_direct_formulas():
    rng = np.random.default_rng(0)
    wells = np.array(list("aaabbbbcc" * 5), dtype=object)
    y = rng.normal(size=wells.size)
    p = y + rng.normal(size=wells.size)
    got = per_well_scores(y, p, wells).set_index("well")
    sd = np.std(y, ddof=1)
    for w in "abc":
        s = wells == w
        assert got.loc[w, "n"] == s.sum()
        assert got.loc[w, "correlation"] == pytest.approx(np.corrcoef(y[s], p[s])[0, 1])
        assert got.loc[w, "l2_error_sigma"] == pytest.approx(
            np.sqrt(np.mean((p[s] - y[s]) ** 2)) / sd)
        assert got.loc[w, "l1_error_sigma"] == pytest.approx(np.mean(np.abs(p[s] - y[s])) / sd)


class Memoriser(RegressorMixin, BaseEstimator):
    """Predicts the training target of an identical row; the mean elsewhere.  With leakage of the
    held-out well into ``fit`` it would be perfect; without, it predicts a constant."""

    def fit(self, X, y):
        self.table_ = {tuple(r): t for r, t in zip(np.asarray(X), y)}
        self.mean_ = float(np.mean(y))
        return self

    def predict(self, X):
        return np.array([self.table_.get(tuple(r), self.mean_) for r in np.asarray(X)])


class Spy(RegressorMixin, BaseEstimator):
    """Records the wells of every fit (via the well code stored in column 0)."""

    seen: list = []  # noqa: RUF012 - shared on purpose across clones

    def __init__(self, c=0.0):
        self.c = c

    def fit(self, X, y):
        Spy.seen.append(set(np.unique(X[:, 0])))
        self.m_ = float(np.mean(y))
        return self

    def predict(self, X):
        return np.full(len(X), self.m_ + self.c)


def test_lowo_never_fits_on_the_held_out_well():
    rng = np.random.default_rng(1)
    wells = np.repeat(np.array(list("abcde"), dtype=object), 20)
    X = rng.normal(size=(100, 2))
    y = rng.normal(size=100)
    res = leave_one_well_out(Memoriser(), X, y, wells)
    for w in "abcde":
        s = wells == w
        assert np.allclose(res.predictions[s], y[~s].mean())  # nothing memorised
    # Nested: the spy sees well codes; no fit for held-out well k may contain k.
    codes = pd.factorize(wells)[0].astype(float)
    Xc = np.column_stack([codes, X])
    Spy.seen = []
    leave_one_well_out(WellSearch(Spy(), {"c": [0.0, 1.0]}), Xc, y, wells)
    # 5 outer folds x (2 candidates x 4 inner folds + 1 refit) = 45 fits
    assert len(Spy.seen) == 45
    per_outer = np.array_split(np.arange(45), 5)
    for k, idx in enumerate(per_outer):
        assert all(float(k) not in Spy.seen[i] for i in idx)


@pytest.fixture(scope="module")
def tiny_dataset(simulate):
    data, _, _ = simulate(seed=3, n_wells=4, n_samples=120)
    return _prepare(data, source="sim", target="velocity")


SMALL = {
    "mlr": {"prewhitening": [0.0, 0.1]},
    "grnn": {"sigma": [0.5, 1.0], "factors": [2.0]},
    "rbfn": {"sigma": [1.0, 2.0], "ridge": [1.0]},
    "rbfn_exact": {"sigma": [1.0, 2.0]},
    "gam": {"lam": [1.0, 100.0], "n_splines": 6},
    "spline": {"alpha": [0.15, 1.0]},
    "local_layer": {"alpha": [1.0, 1.5]},
    "stepwise": {"operator_length": 3},
}


@pytest.mark.parametrize("method", METHODS)
def test_no_leakage_of_held_out_target(tiny_dataset, method, res):
    """Changing the held-out well's log must not change its nested-LOWO prediction."""
    ds = tiny_dataset
    tuning = {**res["tuning"][method], **SMALL[method]}
    base = evaluate_method(ds, method, tuning, "correlation").predictions
    target_well = ds.table["well"].iloc[0]
    sel = (ds.table["well"] == target_well).to_numpy()
    table = ds.table.copy()
    table.loc[sel, "target"] = table.loc[sel, "target"].to_numpy()[::-1] * 1.7 - 500.0
    ds2 = type(ds)(table, ds.features, ds.target_name)
    pert = evaluate_method(ds2, method, tuning, "correlation").predictions
    b = base[(base["protocol"] == "nested") & (base["well"] == target_well)]["predicted"]
    p = pert[(pert["protocol"] == "nested") & (pert["well"] == target_well)]["predicted"]
    np.testing.assert_allclose(p.to_numpy(), b.to_numpy(), rtol=1e-9, atol=1e-9)


def test_well_search_picks_planted_prewhitening_and_nested_is_not_optimistic():
    rng = np.random.default_rng(4)
    wells = np.repeat(np.arange(6).astype(str).astype(object), 25)
    X = rng.normal(size=(150, 8))
    y = X[:, 0] + rng.normal(size=150) * 2.0  # 7 pure-noise attributes: shrinkage helps
    search = WellSearch(MultilinearRegression(), {"prewhitening": [0.0, 0.3, 3.0]}).fit(
        X, y, wells)
    assert search.best_params_["prewhitening"] > 0
    ref = leave_one_well_out(MultilinearRegression(search.best_params_["prewhitening"]),
                             X, y, wells)
    np.testing.assert_allclose(search.cv_predictions_, ref.predictions)
    nested = leave_one_well_out(search, X, y, wells)
    # The chapter's score is the max over candidates of the same LOWO score: never below any.
    assert search.best_score_ >= search.cv_results_["score"].max() - 1e-12
    assert set(nested.fold_params) == set(np.unique(wells))


def test_grnn_per_attribute_sigma_down_weights_noise_attribute():
    from ipsw9.reservoir.models import GRNN

    rng = np.random.default_rng(5)
    wells = np.repeat(np.arange(5).astype(str).astype(object), 40)
    X = rng.normal(size=(200, 2))
    y = np.sin(2 * X[:, 0]) + 0.1 * rng.normal(size=200)  # attribute 1 is pure noise
    s = WellSearch(GRNN(), {"sigma": [0.5]}, per_feature="sigma", factors=[0.5, 4.0, 16.0],
                   n_sweeps=2).fit(X, y, wells)
    sig = np.asarray(s.best_params_["sigma"])
    assert sig[1] > 4 * sig[0]


def test_the_perturbation_check_catches_a_leaky_protocol(small_wells):
    """The leakage test above has teeth: a protocol that fits on every well fails it."""
    X, y, wells = small_wells
    held = wells == "A"

    def leaky(yy):  # fits on all rows, held-out well included
        return MultilinearRegression().fit(X, yy).predict(X[held])

    def honest(yy):
        return leave_one_well_out(MultilinearRegression(), X, yy, wells).predictions[held]

    y2 = y.copy()
    y2[held] = y2[held][::-1] * 1.7 - 5.0
    assert not np.allclose(leaky(y), leaky(y2))
    np.testing.assert_allclose(honest(y), honest(y2))


def test_lowo_standardises_and_scores_with_training_wells_only(small_wells):
    """Independent LOWO (sklearn StandardScaler + Ridge fitted on the training wells only, the
    errors in σ of the target over all wells) equals ours; standardising on all wells first
    (transductive leakage of the held-out attributes) would not."""
    from sklearn.linear_model import Ridge
    from sklearn.preprocessing import StandardScaler

    X, y, wells = small_wells
    X = X * np.array([1.0, 50.0, 0.01]) + np.array([0.0, 3.0, -2.0])
    X[wells == "A"] += 4.0  # the held-out well's attributes are shifted: leakage would show
    pw = 0.5
    res = leave_one_well_out(MultilinearRegression(prewhitening=pw), X, y, wells)
    sigma = np.std(y, ddof=1)
    leaky_scaler = StandardScaler().fit(X)
    for w in np.unique(wells):
        te = wells == w
        sc = StandardScaler().fit(X[~te])
        # λ = prewhitening x mean diagonal of Â^T Â = prewhitening x n_train (standardised).
        ref = Ridge(alpha=pw * (~te).sum()).fit(sc.transform(X[~te]), y[~te])
        p = ref.predict(sc.transform(X[te]))
        np.testing.assert_allclose(res.predictions[te], p, rtol=1e-10)
        row = res.scores.set_index("well").loc[w]
        np.testing.assert_allclose(row["correlation"], np.corrcoef(p, y[te])[0, 1])
        np.testing.assert_allclose(row["l2_error_sigma"],
                                   np.sqrt(np.mean((p - y[te]) ** 2)) / sigma)
        np.testing.assert_allclose(row["l1_error_sigma"], np.mean(np.abs(p - y[te])) / sigma)
        if w == "A":
            leaky = Ridge(alpha=pw * (~te).sum()).fit(leaky_scaler.transform(X[~te]), y[~te])
            assert not np.allclose(leaky.predict(leaky_scaler.transform(X[te])), p, rtol=1e-6)


def _prepare(raw, **kw):
    """prepare_dataset with the schema's settings for every keyword not given."""
    keys = ("well_column", "time_column", "features", "coordinates", "min_samples_per_well",
            "drop_bad_rows")
    return prepare_dataset(raw, **{**{k: _DEFAULTS[k] for k in keys}, **kw})


_DEFAULTS = default_config()["reservoir"]  # the schema's settings


def test_method_result_summary_frame_is_the_mean_over_wells(tiny_dataset, res):
    r = evaluate_method(tiny_dataset, "mlr", {**res["tuning"]["mlr"], **SMALL["mlr"]},
                        "correlation")
    s = r.summary_frame()
    for protocol in ("nested", "chapter"):
        sc = r.scores[r.scores["protocol"] == protocol]
        assert s.loc[("mlr", protocol), "correlation"] == pytest.approx(
            np.mean(sc["correlation"].to_numpy()))
        assert s.loc[("mlr", protocol), "n_wells"] == 4
