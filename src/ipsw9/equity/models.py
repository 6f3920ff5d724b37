"""The chapter's three ranking models and a naive baseline, scikit-learn style.

Every model is fitted on aligned training arrays (:class:`ipsw9.equity.panel.Design`):
``fit(X, R, valid)`` with ``X`` (M, N, K) standardised factors of month t, ``R`` (M, N) returns of
month t+1 and ``valid`` (M, N); ``predict(X)`` returns (M, N) ranking scores.  Names used in
every output: ``ga``, ``nn``, ``nnls``, ``nnls_rank``, ``equal_weight``.

Hyperparameters that the config schema (``workflow/schemas/equity.schema.yaml``) sets have no
default here: the schema is the one place a default is written.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls
from sklearn.base import BaseEstimator
from threadpoolctl import threadpool_limits

from ipsw9.equity.backtest import scores, top_quantile_excess
from ipsw9.equity.tables import MODELS

__all__ = ["MODELS", "EqualWeightRanker", "GeneticRanker", "NNLSRanker", "NeuralRanker",
           "RankNNLSRanker", "cross_sectional_ranks", "make_model"]


class _LinearRanker(BaseEstimator):
    """Shared predict for linear models ``S_i(t; w) = sum_j w_j f_{i,j}(t)`` (section 4.3.1)."""

    weights_: np.ndarray

    def predict(self, X: np.ndarray) -> np.ndarray:
        return scores(X, self.weights_)


class EqualWeightRanker(_LinearRanker):
    """Every factor weighted alike, ``w_j = 1 / K``: the naive baseline."""

    def fit(self, X: np.ndarray, R: np.ndarray | None = None,
            valid: np.ndarray | None = None) -> EqualWeightRanker:
        K = X.shape[-1]
        self.weights_ = np.full(K, 1.0 / K)
        return self


class NNLSRanker(_LinearRanker):
    """Non-negative least squares of returns on scores (section 4.3.4, Figure 4.3).

    Minimises ``sum_t sum_i (S_i(t; w) - R_i(t+1))^2`` subject to ``w >= 0`` over the valid
    (stock, month) pairs of the training window (the chapter used MATLAB's quadprog; the
    Lawson-Hanson active-set algorithm of :func:`scipy.optimize.nnls` solves the same problem).
    With per-month standardised factors every column is orthogonal to month-constant terms, so
    the market's monthly level does not bias the weights.
    """

    def fit(self, X: np.ndarray, R: np.ndarray, valid: np.ndarray) -> NNLSRanker:
        A = X[valid]
        b = R[valid]
        self.weights_, self.residual_norm_ = nnls(A, b, maxiter=50 * A.shape[1])
        return self


def cross_sectional_ranks(R: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Each month's returns as centred, unit-variance ranks across the valid stocks, (M, N).

    ``(rank - (n + 1) / 2) / sqrt((n^2 - 1) / 12)`` with average ranks for ties, ``n`` the
    month's number of valid stocks; 0 where not valid (or ``n < 2``).  Every month then weighs
    alike whatever its dispersion, and one extreme return counts as one rank.
    """
    from scipy.stats import rankdata

    big = np.finfo(float).max
    r = rankdata(np.where(valid, R, big), axis=-1)  # invalid stocks rank last, ignored below
    n = valid.sum(axis=-1, keepdims=True).astype(float)
    sd = np.sqrt(np.maximum(n**2 - 1.0, 0.0) / 12.0)
    z = (r - (n + 1.0) / 2.0) / np.where(sd > 0, sd, 1.0)
    return np.where(valid & (n >= 2), z, 0.0)


class RankNNLSRanker(_LinearRanker):
    """Constrained least squares on cross-sectional ranks: the chapter's suggested alternative
    objective (footnote 1 of section 4.3.4, "the ranking of the stock returns could be used").

    Minimises ``sum_t sum_i (S_i(t; w) - rho_i(t+1))^2`` subject to ``w >= 0``, where
    ``rho(t+1)`` are next month's returns as centred unit-variance cross-sectional ranks
    (:func:`cross_sectional_ranks`).  With per-month standardised factors this is, up to a
    scale, maximising the pooled Spearman-type covariance of the score with the return ranks
    under the same sign constraints as :class:`NNLSRanker`; outliers and volatile months no
    longer dominate the fit.
    """

    def fit(self, X: np.ndarray, R: np.ndarray, valid: np.ndarray) -> RankNNLSRanker:
        rho = cross_sectional_ranks(R, valid)
        A = X[valid]
        self.weights_, self.residual_norm_ = nnls(A, rho[valid], maxiter=50 * A.shape[1])
        return self


class GeneticRanker(_LinearRanker):
    """Genetic optimisation of linear weights (section 4.3.2, Figures 4.1-4.2).

    Fitness of ``w`` = mean monthly excess return over the index of the top ``quantile``
    portfolio ranked by ``S(t; w)`` on the training months.  Each generation: fitness-proportional
    (roulette) selection of parents, uniform crossover of each pair into two offspring, each gene
    mutated independently with probability ``mutation_prob`` to a uniform value in ``bounds``;
    the best ``elite`` individuals are carried over unchanged.  The whole population is scored
    in one vectorised backtest.

    Parameters (keyword only; the schema's ``models.ga`` and ``strategy.quantile`` set them)
    ----------
    population, generations, mutation_prob : 30, 1000, 0.01 in the chapter.
    bounds : (low, high) range of each weight.
    quantile : share of stocks bought.
    elite : number of best individuals copied into the next generation.
    init : optional (K,) start (walk-forward warm start); the initial population is this
        vector plus uniform noise of a tenth of the bounds' width.
    seed : random seed.

    Attributes
    ----------
    weights_ : (K,) best weights found; fitness_ : its fitness;
    history_ : (generations,) best fitness per generation.
    """

    def __init__(self, *, population: int, generations: int, mutation_prob: float,
                 bounds: tuple[float, float], quantile: float, seed: int, elite: int = 1,
                 init: np.ndarray | None = None) -> None:
        self.population = population
        self.generations = generations
        self.mutation_prob = mutation_prob
        self.bounds = bounds
        self.quantile = quantile
        self.elite = elite
        self.init = init
        self.seed = seed

    def fit(self, X: np.ndarray, R: np.ndarray, valid: np.ndarray) -> GeneticRanker:
        # Thousands of small matrix products: BLAS threads only add synchronisation (6x slower
        # measured on a loaded 2-core machine), so run them single-threaded.
        with threadpool_limits(limits=1, user_api="blas"):
            return self._fit(X, R, valid)

    def _fit(self, X: np.ndarray, R: np.ndarray, valid: np.ndarray) -> GeneticRanker:
        rng = np.random.default_rng(self.seed)
        lo, hi = map(float, self.bounds)
        P, K = int(self.population), X.shape[-1]
        if P < 2 or P % 2:
            raise ValueError(f"population must be an even number >= 2, got {P}")
        if self.init is None:
            pop = rng.uniform(lo, hi, (P, K))
        else:
            w0 = np.asarray(self.init, dtype=float)
            pop = np.clip(w0 + rng.uniform(-0.1, 0.1, (P, K)) * (hi - lo), lo, hi)
            pop[0] = np.clip(w0, lo, hi)
        fit = top_quantile_excess(X, R, valid, pop, self.quantile)
        history = np.empty(int(self.generations))
        for g in range(int(self.generations)):
            order = np.argsort(-fit, kind="stable")
            elite = pop[order[: self.elite]].copy()
            elite_fit = fit[order[: self.elite]]
            # Roulette selection on fitness shifted to be positive.
            f = fit - fit.min() + 1e-12
            parents = pop[rng.choice(P, size=P, p=f / f.sum())]
            a, b = parents[0::2], parents[1::2]
            mask = rng.random(a.shape) < 0.5
            children = np.concatenate([np.where(mask, a, b), np.where(mask, b, a)])
            mutate = rng.random(children.shape) < self.mutation_prob
            children = np.where(mutate, rng.uniform(lo, hi, children.shape), children)
            child_fit = top_quantile_excess(X, R, valid, children, self.quantile)
            # Elites replace the worst children.
            worst = np.argsort(child_fit, kind="stable")[: self.elite]
            children[worst], child_fit[worst] = elite, elite_fit
            pop, fit = children, child_fit
            history[g] = fit.max()
        best = int(np.argmax(fit))
        self.weights_ = pop[best]
        self.fitness_ = float(fit[best])
        self.history_ = history
        return self

    @property
    def warm_state_(self) -> np.ndarray:
        """What a warm-started refit starts from (``init``)."""
        return self.weights_


class NeuralRanker(BaseEstimator):
    """Feed-forward network of section 4.3.3: six inputs, one hidden layer of two logistic nodes.

    The inputs are the ``n_inputs`` factors whose pooled correlation with next month's return is
    largest in absolute value on the training window.  The network
    ``y = c + sum_h v_h psi(a_h + x . U_h)``, ``psi(s) = 1 / (1 + e^-s)``, is trained by
    back-propagation (full-batch gradient descent on the mean squared error) for ``iterations``
    steps of size ``learning_rate``.  The target is next month's return demeaned per month and
    scaled to unit variance (``init = (inputs, params)`` continues from an earlier fit with the
    same inputs, for walk-forward warm starts): the output layer is linear, so an affine change of the target maps
    optima onto optima and leaves the ranking unchanged, while the unit scale makes the chapter's
    learning rate 0.1 meaningful.  The hyperparameters are keyword only, set by the schema's
    ``models.nn`` (6 inputs, 2 hidden nodes, 1000 iterations, rate 0.1 in the chapter).
    """

    def __init__(self, *, n_inputs: int, hidden: int, iterations: int, learning_rate: float,
                 seed: int, init: tuple | None = None) -> None:
        self.init = init
        self.n_inputs = n_inputs
        self.hidden = hidden
        self.iterations = iterations
        self.learning_rate = learning_rate
        self.seed = seed

    @staticmethod
    def _target(R: np.ndarray, valid: np.ndarray) -> np.ndarray:
        n = np.maximum(valid.sum(1, keepdims=True), 1)
        dm = np.where(valid, R - (np.where(valid, R, 0).sum(1, keepdims=True) / n), 0.0)
        sd = np.sqrt((dm**2).sum() / max(valid.sum() - 1, 1))
        return dm / (sd if sd > 0 else 1.0)

    def _forward(self, x: np.ndarray, params: tuple[np.ndarray, ...]
                 ) -> tuple[np.ndarray, np.ndarray]:
        U, a, v, c = params
        h = 1.0 / (1.0 + np.exp(-(x @ U + a)))
        return h @ v + c, h

    def loss_and_grad(self, x: np.ndarray, y: np.ndarray, params: tuple[np.ndarray, ...]
                      ) -> tuple[float, tuple[np.ndarray, ...]]:
        """Mean squared error ``0.5 * mean((yhat - y)^2)`` and its back-propagated gradient."""
        _U, _a, v, _c = params
        yhat, h = self._forward(x, params)
        err = yhat - y
        n = len(y)
        g_out = err / n
        dv = h.T @ g_out
        dc = np.array(g_out.sum())
        dh = np.outer(g_out, v) * h * (1.0 - h)
        dU = x.T @ dh
        da = dh.sum(0)
        return 0.5 * float(np.mean(err**2)), (dU, da, dv, dc)

    def fit(self, X: np.ndarray, R: np.ndarray, valid: np.ndarray) -> NeuralRanker:
        with threadpool_limits(limits=1, user_api="blas"):  # small products, as for the GA
            return self._fit(X, R, valid)

    def _fit(self, X: np.ndarray, R: np.ndarray, valid: np.ndarray) -> NeuralRanker:
        rng = np.random.default_rng(self.seed)
        y_all = self._target(R, valid)
        x_all = X[valid]
        y = y_all[valid]
        xc = x_all - x_all.mean(0)
        yc = y - y.mean()
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = (xc * yc[:, None]).sum(0) / np.sqrt((xc**2).sum(0) * (yc**2).sum())
        corr = np.nan_to_num(corr)
        k = min(int(self.n_inputs), X.shape[-1])
        self.inputs_ = np.sort(np.argsort(-np.abs(corr), kind="stable")[:k])
        self.input_correlations_ = corr[self.inputs_]
        x = x_all[:, self.inputs_]
        H = int(self.hidden)
        params = [rng.normal(0, 0.5, (k, H)), np.zeros(H), rng.normal(0, 0.5, H), np.zeros(())]
        if self.init is not None and np.array_equal(self.init[0], self.inputs_):
            # Warm start (walk-forward): same inputs as last month, continue from its weights.
            params = [np.array(q, dtype=float) for q in self.init[1]]
        losses = np.empty(int(self.iterations))
        for it in range(int(self.iterations)):
            losses[it], grads = self.loss_and_grad(x, y, tuple(params))
            params = [p - self.learning_rate * g for p, g in zip(params, grads)]
        self.params_ = tuple(params)
        self.n_factors_ = X.shape[-1]
        self.loss_history_ = losses
        return self

    @property
    def warm_state_(self) -> tuple:
        """What a warm-started refit starts from (``init``): inputs and network weights."""
        return (self.inputs_, self.params_)

    def predict(self, X: np.ndarray) -> np.ndarray:
        M, N, _ = X.shape
        x = X[..., self.inputs_].reshape(M * N, -1)
        return self._forward(x, self.params_)[0].reshape(M, N)

    @property
    def weights_(self) -> np.ndarray:
        """Linearised factor weights: d yhat / d x at x = 0, zero for unused factors, (K,)."""
        U, a, v, _ = self.params_
        s = 1.0 / (1.0 + np.exp(-a))
        g = U @ (v * s * (1 - s))
        w = np.zeros(self.n_factors_)
        w[self.inputs_] = g
        return w


_CLASSES = {"ga": GeneticRanker, "nn": NeuralRanker, "nnls": NNLSRanker,
            "nnls_rank": RankNNLSRanker, "equal_weight": EqualWeightRanker}


def make_model(name: str, params: dict, *, quantile: float) -> BaseEstimator:
    """Model by its output name from its config section ``models.<name>`` (``params``) and the
    strategy's ``quantile`` (the share bought, which the GA's fitness uses)."""
    if name not in _CLASSES:
        raise ValueError(f"unknown model {name!r} (one of {MODELS})")
    params = dict(params)
    if name == "ga":
        params["quantile"] = quantile
    return _CLASSES[name](**params)
