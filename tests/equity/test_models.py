"""Ranking models: planted predictive factors found; solvers checked by second methods."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import lsq_linear
from sklearn.base import clone

from ipsw9.equity.backtest import top_quantile_excess
from ipsw9.equity.models import (
    MODELS,
    EqualWeightRanker,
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


def test_ga_fitness_is_its_reported_objective_and_beats_random_search(train, ranker):
    _, tr = train
    ga = ranker("ga", generations=100, seed=3).fit(tr.X, tr.R, tr.valid)
    assert ga.fitness_ == pytest.approx(
        top_quantile_excess(tr.X, tr.R, tr.valid, ga.weights_[None], 0.2)[0])
    assert np.all(np.diff(ga.history_) >= -1e-15)          # elitism: best never lost
    # Random search with the GA's budget (100 generations x 30 individuals).
    rng = np.random.default_rng(0)
    best_random = top_quantile_excess(tr.X, tr.R, tr.valid,
                                      rng.uniform(-1, 1, (3000, tr.X.shape[-1])), 0.2).max()
    assert ga.fitness_ > best_random
    a = ranker("ga", generations=10, seed=4).fit(tr.X, tr.R, tr.valid)
    b = ranker("ga", generations=10, seed=4).fit(tr.X, tr.R, tr.valid)
    np.testing.assert_array_equal(a.weights_, b.weights_)


def test_ga_puts_positive_weight_on_the_planted_factors(train, ranker):
    meta, tr = train
    ga = ranker("ga", generations=150, seed=1).fit(tr.X, tr.R, tr.valid)
    names = list(tr.factor_names)
    decaying = [names.index(f) for f, r in meta["roles"].items() if r == "decaying"]
    noise = [names.index(f) for f, r in meta["roles"].items() if r == "noise"]
    assert np.mean(ga.weights_[decaying]) > np.mean(np.abs(ga.weights_[noise]))


def test_nn_gradient_matches_finite_differences(ranker):
    rng = np.random.default_rng(5)
    x, y = rng.normal(size=(50, 3)), rng.normal(size=50)
    nn = ranker("nn", hidden=2)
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


def test_nn_selects_planted_inputs_and_its_training_loss_falls(train, ranker):
    meta, tr = train
    nn = ranker("nn", seed=2).fit(tr.X, tr.R, tr.valid)
    chosen = {tr.factor_names[i] for i in nn.inputs_}
    decaying = {f for f, r in meta["roles"].items() if r == "decaying"}
    assert decaying <= chosen and len(chosen) == 6
    assert nn.loss_history_[-1] < nn.loss_history_[0]
    assert nn.predict(tr.X).shape == tr.R.shape


def test_estimators_follow_the_sklearn_protocol(train, ranker):
    _, tr = train
    for name in MODELS:
        m = ranker(name, **({"generations": 2} if name == "ga" else {}))
        c = clone(m)
        assert c.get_params() == m.get_params()
        c.fit(tr.X[:20], tr.R[:20], tr.valid[:20])
        assert c.weights_.shape == (tr.X.shape[-1],)
    np.testing.assert_allclose(EqualWeightRanker().fit(tr.X).weights_, 1 / tr.X.shape[-1])
    with pytest.raises(ValueError, match="unknown model"):
        make_model("svm", {}, quantile=0.2)


def test_rank_nnls_is_bounded_least_squares_on_each_months_return_ranks(train):
    """Second method: scipy's rankdata month by month and a bounded least-squares solver."""
    from scipy.stats import rankdata

    from ipsw9.equity.models import RankNNLSRanker

    meta, tr = train
    m = RankNNLSRanker().fit(tr.X, tr.R, tr.valid)
    rho = np.zeros_like(tr.R)
    for t in range(tr.R.shape[0]):
        v = tr.valid[t]
        n = v.sum()
        rho[t, v] = (rankdata(tr.R[t, v]) - (n + 1) / 2) / np.sqrt((n**2 - 1) / 12)
    ref = lsq_linear(tr.X[tr.valid], rho[tr.valid], bounds=(0, np.inf), tol=1e-12).x
    np.testing.assert_allclose(m.weights_, ref, atol=1e-7)
    assert (m.weights_ >= 0).all()
    # ranks ignore the size of a return: one huge outlier moves CLS but barely the rank fit
    R2 = tr.R.copy()
    i, j = np.argwhere(tr.valid)[0]
    R2[i, j] = 9.0
    cls = np.abs(NNLSRanker().fit(tr.X, R2, tr.valid).weights_
                 - NNLSRanker().fit(tr.X, tr.R, tr.valid).weights_).max()
    rank = np.abs(RankNNLSRanker().fit(tr.X, R2, tr.valid).weights_ - m.weights_).max()
    assert rank < cls / 10
    # the planted decaying factors carry weight
    names = list(train[1].factor_names)
    decaying = [names.index(f) for f, r in meta["roles"].items() if r == "decaying"]
    assert (m.weights_[decaying] > 0).all()
