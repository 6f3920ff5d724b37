"""Ranking models: planted predictive factors found; solvers checked by second methods."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import lsq_linear
from sklearn.base import clone

from ipsw9.equity.backtest import top_quantile_excess
from ipsw9.equity.models import (
    EqualWeightRanker,
    GeneticRanker,
    NeuralRanker,
    NNLSRanker,
    make_model,
)


@pytest.fixture(scope="module")
def train(synthetic):
    d = synthetic[4]
    return synthetic[2], d.slice(slice(0, 113))


def test_nnls_matches_a_bounded_least_squares_solver_and_finds_the_planted_factors(train):
    meta, tr = train
    m = NNLSRanker().fit(tr.X, tr.R, tr.valid)
    ref = lsq_linear(tr.X[tr.valid], tr.R[tr.valid], bounds=(0, np.inf), tol=1e-12).x
    np.testing.assert_allclose(m.weights_, ref, atol=1e-7)
    names = list(tr.factor_names)
    pred = [names.index(f) for f in meta["predictive_factors"]]
    on = names.index(meta["switch_on_factor"])
    # The factors predictive during training carry the largest weights; the new factor (on only
    # for 13 of the 113 training months) and noise factors carry much less.
    strong = [i for i in pred if i != on]
    assert set(np.argsort(-m.weights_)[: len(strong)]) == set(strong)
    assert m.weights_[strong].min() > 1.5 * np.delete(m.weights_, pred).max()
    # The truth: mean planted premium over the training rows (monthly return per unit z).
    truth = synthetic_premia(meta, 113)
    np.testing.assert_allclose(m.weights_[strong], truth[strong], atol=0.003)


def synthetic_premia(meta: dict, rows: int) -> np.ndarray:
    s = np.arange(rows)
    lam = np.zeros(meta["n_factors"])
    lam[:3] = meta["premium"] * np.mean(2.0 ** (-s / meta["half_life"]))
    lam[3] = meta["premium"] * np.mean(s >= meta["switch_on_row"])
    lam[4] = meta["premium"] * np.mean(s < meta["switch_off_row"])
    return lam


def test_ga_fitness_is_its_reported_objective_and_beats_random_search(train):
    _, tr = train
    ga = GeneticRanker(generations=100, seed=3).fit(tr.X, tr.R, tr.valid)
    assert ga.fitness_ == pytest.approx(
        top_quantile_excess(tr.X, tr.R, tr.valid, ga.weights_[None])[0])
    assert np.all(np.diff(ga.history_) >= -1e-15)          # elitism: best never lost
    # Random search with the GA's budget (100 generations x 30 individuals).
    rng = np.random.default_rng(0)
    best_random = top_quantile_excess(tr.X, tr.R, tr.valid,
                                      rng.uniform(-1, 1, (3000, tr.X.shape[-1]))).max()
    assert ga.fitness_ > best_random
    a = GeneticRanker(generations=10, seed=4).fit(tr.X, tr.R, tr.valid)
    b = GeneticRanker(generations=10, seed=4).fit(tr.X, tr.R, tr.valid)
    np.testing.assert_array_equal(a.weights_, b.weights_)


def test_ga_puts_positive_weight_on_the_planted_factors(train):
    meta, tr = train
    ga = GeneticRanker(generations=150, seed=1).fit(tr.X, tr.R, tr.valid)
    names = list(tr.factor_names)
    decaying = [names.index(f) for f, r in meta["roles"].items() if r == "decaying"]
    noise = [names.index(f) for f, r in meta["roles"].items() if r == "noise"]
    assert np.mean(ga.weights_[decaying]) > np.mean(np.abs(ga.weights_[noise]))


def test_nn_gradient_matches_finite_differences():
    rng = np.random.default_rng(5)
    x, y = rng.normal(size=(50, 3)), rng.normal(size=50)
    nn = NeuralRanker(hidden=2)
    params = (rng.normal(size=(3, 2)), rng.normal(size=2), rng.normal(size=2), np.array(0.3))
    _, grads = nn.loss_and_grad(x, y, params)
    eps = 1e-6
    for p_i, (p, g) in enumerate(zip(params, grads)):
        flat = p.reshape(-1)
        for j in range(flat.size):
            up = [q.copy() for q in params]
            dn = [q.copy() for q in params]
            up[p_i].reshape(-1)[j] += eps
            dn[p_i].reshape(-1)[j] -= eps
            num = (nn.loss_and_grad(x, y, tuple(up))[0] - nn.loss_and_grad(x, y, tuple(dn))[0])
            assert g.reshape(-1)[j] == pytest.approx(num / (2 * eps), rel=1e-4, abs=1e-8)


def test_nn_selects_planted_inputs_and_its_training_loss_falls(train):
    meta, tr = train
    nn = NeuralRanker(seed=2).fit(tr.X, tr.R, tr.valid)
    chosen = {tr.factor_names[i] for i in nn.inputs_}
    decaying = {f for f, r in meta["roles"].items() if r == "decaying"}
    assert decaying <= chosen and len(chosen) == 6
    assert nn.loss_history_[-1] < nn.loss_history_[0]
    assert nn.predict(tr.X).shape == tr.R.shape


def test_estimators_follow_the_sklearn_protocol(train):
    _, tr = train
    for name in ("ga", "nn", "nnls", "equal_weight"):
        m = make_model(name, {"generations": 2} if name == "ga" else None)
        c = clone(m)
        assert c.get_params() == m.get_params()
        c.fit(tr.X[:20], tr.R[:20], tr.valid[:20])
        assert c.weights_.shape == (tr.X.shape[-1],)
    np.testing.assert_allclose(EqualWeightRanker().fit(tr.X).weights_, 1 / tr.X.shape[-1])
    with pytest.raises(ValueError, match="unknown model"):
        make_model("svm")
