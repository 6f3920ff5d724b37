"""The chapter's predictors of a well log from seismic attributes, with the scikit-learn API.

Every estimator standardises the attributes with the statistics of the samples it is fitted on
(the training wells only) and exposes ``fit(X, y)``, ``predict(X)``, ``get_params()``.
``X`` is ``(N, M)``: ``N`` samples of ``M`` attributes (the chapter's ``A = X^T``, eq. 5.2);
``y`` is ``(N,)``, the target log ``t`` (velocity, m/s).

- :class:`MultilinearRegression`: eqs. (5.3)-(5.4), prewhitening ``λ``.
- :class:`GRNN`: the Nadaraya-Watson estimator, eqs. (5.5)-(5.6) and (5.9), one σ per attribute,
  predicted in chunks so memory stays within a budget for any number of samples.
- :class:`RBFNetwork`: eqs. (5.7)-(5.8), one global σ, weights by a regularised Cholesky solve.
- :class:`GAM`: eq. (5.11), pygam ``LinearGAM`` with one penalised spline per attribute.
- :class:`SplineInterpolant`: eqs. (5.13)-(5.16), ``φ(z) = z^α + β`` after removing the
  multilinear trend (§5.5.2), stable when training points nearly coincide.
- :class:`LocalLayerEstimator`: §5.6, a spline in the horizontal plane of each depth layer.
- :class:`StepwiseRegression`: EMERGE-style forward attribute selection with a convolutional
  operator and the validation-error curve (Hampson, Schuelke & Quirein 2001).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
import scipy.linalg as sla
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree
from scipy.spatial.distance import cdist
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.utils.validation import check_array, check_is_fitted, validate_data

__all__ = [
    "GAM",
    "GRNN",
    "LocalLayerEstimator",
    "MultilinearRegression",
    "RBFNetwork",
    "SplineInterpolant",
    "StepwiseRegression",
    "chunk_rows",
    "lagged_attributes",
]


def _fit_data(est: BaseEstimator, X: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(X, y)`` checked by scikit-learn (2-D finite float ``X``, numeric ``y`` of the same
    length); records ``n_features_in_`` (and ``feature_names_in_`` for a DataFrame)."""
    return validate_data(est, X, y, dtype=np.float64, y_numeric=True)


def _query_data(est: BaseEstimator, X: Any) -> np.ndarray:
    """``X`` checked against the fitted attributes (count and names)."""
    return validate_data(est, X, dtype=np.float64, reset=False)


def chunk_rows(n_train: int, memory_mb: float, itemsize: int = 8, buffers: int = 2) -> int:
    """Query rows per chunk so ``buffers`` arrays ``(rows, n_train)`` fit in ``memory_mb``."""
    rows = int(memory_mb * 2**20 // max(1, buffers * itemsize * n_train))
    return max(1, rows)


class _Standardised(RegressorMixin, BaseEstimator):
    """Attribute standardisation with the fitted samples' mean and standard deviation."""

    standardize: bool = True

    def _fit_scale(self, X: np.ndarray) -> np.ndarray:
        """Standardise the (already validated) training attributes, remembering the scale."""
        if self.standardize:
            self.x_mean_ = X.mean(axis=0)
            sd = X.std(axis=0)
            self.x_scale_ = np.where(sd > 0, sd, 1.0)
        else:
            self.x_mean_ = np.zeros(X.shape[1])
            self.x_scale_ = np.ones(X.shape[1])
        return (X - self.x_mean_) / self.x_scale_

    def _scale(self, X: Any) -> np.ndarray:
        check_is_fitted(self, "x_mean_")
        return (_query_data(self, X) - self.x_mean_) / self.x_scale_


class MultilinearRegression(_Standardised):
    """Multilinear regression with prewhitening, eqs. (5.3)-(5.4).

    ``w = (Â^T Â + λ I)^{-1} Â^T t`` with ``Â = [1, a_1, ..., a_M]`` ``(N, M+1)``.

    Parameters
    ----------
    prewhitening : ``λ`` as a fraction of the mean diagonal of ``Â^T Â`` (the geophysical
        convention of prewhitening as a share of the zero-lag energy), so it is scale-free.
    penalize_intercept : ``True`` applies ``λ I`` to ``w_0`` too, exactly as (5.4) is printed;
        ``False`` (default) leaves the intercept unpenalised, which avoids shrinking the mean.
    standardize : standardise attributes with the training statistics first.

    Attributes
    ----------
    coef_ : ``(M,)`` weights in the units of the original attributes; ``intercept_``.
    lambda_ : the absolute ``λ`` used.  ``cov_`` : ``(M+1, M+1)`` covariance of
        ``[intercept_, coef_]`` (sandwich form for ``λ > 0``).
    """

    def __init__(self, prewhitening: float = 0.0, penalize_intercept: bool = False,
                 standardize: bool = True):
        self.prewhitening = prewhitening
        self.penalize_intercept = penalize_intercept
        self.standardize = standardize

    def fit(self, X: Any, y: Any) -> MultilinearRegression:
        X, y = _fit_data(self, X, y)
        Xs = self._fit_scale(X)
        n, m = Xs.shape
        A = np.column_stack([np.ones(n), Xs])
        G = A.T @ A
        lam = float(self.prewhitening) * float(np.trace(G)) / (m + 1)
        P = np.eye(m + 1) * lam
        if not self.penalize_intercept:
            P[0, 0] = 0.0
        H = G + P
        rhs = A.T @ y
        try:
            w = sla.solve(H, rhs, assume_a="pos")
            H_inv = sla.inv(H)
        except (sla.LinAlgError, ValueError):
            H_inv = np.linalg.pinv(H)
            w = H_inv @ rhs
        self.lambda_ = lam
        resid = y - A @ w
        edf = float(np.trace(H_inv @ G))
        self.df_resid_ = max(n - edf, 1.0)
        s2 = float(resid @ resid) / self.df_resid_
        cov_s = s2 * H_inv @ G @ H_inv
        # Map standardised weights to original units: w_m / s_m, w_0 - Σ w_m μ_m / s_m.
        T = np.zeros((m + 1, m + 1))
        T[0, 0] = 1.0
        T[0, 1:] = -self.x_mean_ / self.x_scale_
        T[1:, 1:] = np.diag(1.0 / self.x_scale_)
        w_orig = T @ w
        self.w_ = w
        self.intercept_ = float(w_orig[0])
        self.coef_ = w_orig[1:]
        self.cov_ = T @ cov_s @ T.T
        return self

    def predict(self, X: Any) -> np.ndarray:
        check_is_fitted(self, "w_")
        Xs = self._scale(X)
        return self.w_[0] + Xs @ self.w_[1:]

    def conf_int(self, alpha: float = 0.05, names: Sequence[str] | None = None) -> pd.DataFrame:
        """Estimates with standard errors and ``1 - alpha`` t-intervals (statsmodels-style)."""
        from scipy.stats import t as student_t

        check_is_fitted(self, "w_")
        est = np.concatenate([[self.intercept_], self.coef_])
        se = np.sqrt(np.clip(np.diag(self.cov_), 0.0, None))
        q = student_t.ppf(1 - alpha / 2, self.df_resid_)
        labels = ["intercept", *(names or [f"x{i}" for i in range(len(self.coef_))])]
        return pd.DataFrame({"estimate": est, "std_error": se, "lower": est - q * se,
                             "upper": est + q * se}, index=labels)


class GRNN(_Standardised):
    """Generalized regression neural network (Nadaraya-Watson), eqs. (5.6) and (5.9).

    ``y(x) = Σ_i t_i exp(-Σ_m (x_m - x_im)^2 / σ_m^2) / Σ_i exp(-Σ_m (x_m - x_im)^2 / σ_m^2)``.

    Parameters
    ----------
    sigma : scalar or ``(M,)`` smoothness per attribute, in standard deviations of the training
        attributes when ``standardize`` (eq. 5.9's ``σ_1 ... σ_M``).
    memory_mb : budget for the ``(chunk, N)`` kernel block; prediction is done in query chunks
        of :func:`chunk_rows` rows, so 10^5 x 10^5 runs in bounded memory.
    dtype : ``"float64"`` or ``"float32"`` for the kernel block.

    Each query's squared distances are shifted by their minimum before ``exp``; the common factor
    cancels in (5.9) and far-away queries no longer underflow to 0/0.
    """

    def __init__(self, sigma: float | Sequence[float] = 1.0, standardize: bool = True,
                 memory_mb: float = 256.0, dtype: str = "float64"):
        self.sigma = sigma
        self.standardize = standardize
        self.memory_mb = memory_mb
        self.dtype = dtype

    def fit(self, X: Any, y: Any) -> GRNN:
        X, self.y_ = _fit_data(self, X, y)
        Xs = self._fit_scale(X)
        sigma = np.broadcast_to(np.asarray(self.sigma, dtype=float), (X.shape[1],)).copy()
        if not (sigma > 0).all():
            raise ValueError(f"sigma must be > 0, got {sigma}")
        self.sigma_ = sigma
        dt = np.dtype(self.dtype)
        self.train_ = (Xs / sigma).astype(dt)
        self.train_sq_ = np.einsum("ij,ij->i", self.train_, self.train_)
        return self

    def predict(self, X: Any) -> np.ndarray:
        check_is_fitted(self, "train_")
        Q = (self._scale(X) / self.sigma_).astype(self.train_.dtype)
        n_train = self.train_.shape[0]
        rows = chunk_rows(n_train, self.memory_mb, self.train_.dtype.itemsize, buffers=1)
        out = np.empty(Q.shape[0])
        y = self.y_.astype(self.train_.dtype)
        # One (rows, N) buffer reused by every chunk: the memory stays at the budget.
        buf = np.empty((min(rows, Q.shape[0]), n_train), dtype=self.train_.dtype)
        train_t = np.ascontiguousarray(self.train_.T)
        for start in range(0, Q.shape[0], rows):  # loop over chunks, not samples
            q = Q[start:start + rows]
            d2 = buf[: q.shape[0]]
            np.matmul(q, train_t, out=d2)
            d2 *= -2.0
            d2 += self.train_sq_[None, :]
            d2 += np.einsum("ij,ij->i", q, q)[:, None]
            d2 -= d2.min(axis=1, keepdims=True)
            np.negative(d2, out=d2)  # in place: no second (chunk, N) temporary
            np.exp(d2, out=d2)
            out[start:start + rows] = (d2 @ y) / d2.sum(axis=1)
        return out


def _sqdist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared distances ``(len(a), len(b))`` by the BLAS expansion, clipped at 0."""
    d2 = a @ b.T
    d2 *= -2.0
    d2 += np.einsum("ij,ij->i", a, a)[:, None]
    d2 += np.einsum("ij,ij->i", b, b)[None, :]
    return np.maximum(d2, 0.0, out=d2)


def _gaussian(d2: np.ndarray, sigma: float) -> np.ndarray:
    """Basis function (5.5): ``exp(-d^2 / σ^2)`` of squared distances."""
    return np.exp(-d2 / sigma**2)


class RBFNetwork(_Standardised):
    """Radial basis function network, eqs. (5.7)-(5.8), one global σ; with ``ridge > 0`` it is
    Gaussian kernel ridge regression (method ``rbfn``), with ``ridge = 0`` the chapter's exact
    interpolation ``Φ w = t`` (method ``rbfn_exact``).

    Weights solve ``(Φ + ρ I) w = t - t̄`` with ``Φ_kj = exp(-|x_k - x_j|^2 / σ^2)`` (5.5);
    ``ρ = ridge`` (relative to ``Φ_jj = 1``) keeps the Cholesky solve stable when σ is large or
    samples nearly coincide; ``ρ → 0`` is the exact interpolation (5.8).  The training mean is
    removed first and added back (a Gaussian expansion decays to 0 away from the data).
    """

    def __init__(self, sigma: float = 1.0, ridge: float = 1e-6, standardize: bool = True,
                 memory_mb: float = 256.0):
        self.sigma = sigma
        self.ridge = ridge
        self.standardize = standardize
        self.memory_mb = memory_mb

    def fit(self, X: Any, y: Any) -> RBFNetwork:
        X, y = _fit_data(self, X, y)
        if not self.sigma > 0:
            raise ValueError(f"sigma must be > 0, got {self.sigma}")
        Xs = self._fit_scale(X)
        self.centres_ = Xs
        self.y_mean_ = float(y.mean())
        phi = _gaussian(_sqdist(Xs, Xs), self.sigma)
        phi[np.diag_indices_from(phi)] += self.ridge
        rhs = y - self.y_mean_
        try:
            self.weights_ = sla.cho_solve(sla.cho_factor(phi, lower=True, overwrite_a=True,
                                                         check_finite=False), rhs)
        except sla.LinAlgError:
            self.weights_ = _sym_pinv_solve(phi, rhs, 1e-12)
        return self

    def predict(self, X: Any) -> np.ndarray:
        check_is_fitted(self, "weights_")
        Q = self._scale(X)
        rows = chunk_rows(self.centres_.shape[0], self.memory_mb)
        out = np.empty(Q.shape[0])
        for start in range(0, Q.shape[0], rows):
            phi = _gaussian(_sqdist(Q[start:start + rows], self.centres_), self.sigma)
            out[start:start + rows] = phi @ self.weights_
        return out + self.y_mean_


def _sym_pinv_solve(A: np.ndarray, b: np.ndarray, rcond: float) -> np.ndarray:
    """Minimum-norm solution of a symmetric system via eigenvalues above ``rcond·max|λ|``."""
    lam, V = np.linalg.eigh(A)
    keep = np.abs(lam) > rcond * np.abs(lam).max()
    return V[:, keep] @ ((V[:, keep].T @ b) / lam[keep])


def _merge_close(X: np.ndarray, y: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray,
                                                                      np.ndarray]:
    """Merge training points closer than ``tol`` (connected components) into their mean.

    Returns centres ``(K, M)``, mean targets ``(K,)`` and the component of each point ``(N,)``.
    """
    n = X.shape[0]
    if tol <= 0:
        return X, y, np.arange(n)
    pairs = cKDTree(X).query_pairs(tol, output_type="ndarray")
    if len(pairs) == 0:
        return X, y, np.arange(n)
    g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    k, label = connected_components(g, directed=False)
    count = np.bincount(label, minlength=k)
    centres = np.stack([np.bincount(label, X[:, j], k) for j in range(X.shape[1])], 1)
    return centres / count[:, None], np.bincount(label, y, k) / count, label


class SplineInterpolant(_Standardised):
    """Radial spline interpolant, eqs. (5.13)-(5.16), with the trend removal of §5.5.2.

    ``f(x) = L(x) + Σ_i w_i φ(|x - x_i|)`` with ``φ(z) = z^α + β`` (5.16: ``α = 0.15``,
    ``β = 0``), ``L`` the multilinear regression (5.4) and ``w`` solving ``M w = t - L`` with the
    matrix ``M`` of (5.15).  For distinct points and ``0 < α < 2`` ``M`` is non-singular
    (Micchelli 1986), so ``f`` reproduces every training target exactly.

    Stability when points nearly coincide: points closer than ``merge_tol`` (in standardised
    units) are merged into one centre with their mean target, and if the LU factor's reciprocal
    condition number is below ``rcond`` the system is solved by a truncated eigen-decomposition
    (minimum-norm least squares) instead of blowing up.
    """

    def __init__(self, alpha: float = 0.15, beta: float = 0.0, detrend: bool = True,
                 prewhitening: float = 0.0, standardize: bool = True, merge_tol: float = 1e-6,
                 rcond: float = 1e-13, memory_mb: float = 256.0):
        self.alpha = alpha
        self.beta = beta
        self.detrend = detrend
        self.prewhitening = prewhitening
        self.standardize = standardize
        self.merge_tol = merge_tol
        self.rcond = rcond
        self.memory_mb = memory_mb

    def _phi(self, d: np.ndarray) -> np.ndarray:
        return d**self.alpha + self.beta

    def fit(self, X: Any, y: Any) -> SplineInterpolant:
        X, y = _fit_data(self, X, y)
        if not self.alpha > 0:
            raise ValueError(f"alpha must be > 0, got {self.alpha}")
        Xs = self._fit_scale(X)
        if self.detrend:
            self.trend_ = MultilinearRegression(self.prewhitening, standardize=False).fit(Xs, y)
            r = y - self.trend_.predict(Xs)
        else:
            self.trend_ = None
            r = y
        self.centres_, r_c, _ = _merge_close(Xs, r, self.merge_tol)
        M = self._phi(cdist(self.centres_, self.centres_))
        lu, piv, info = sla.lapack.dgetrf(M)
        rc = 0.0
        if info == 0:
            rc, _ = sla.lapack.dgecon(lu, np.abs(M).sum(axis=0).max(), norm="1")
        if rc >= self.rcond:
            self.weights_ = sla.lu_solve((lu, piv), r_c)
            self.solver_ = "lu"
        else:
            self.weights_ = _sym_pinv_solve(M, r_c, 1e-12)
            self.solver_ = "eigh"
        self.rcond_ = float(rc)
        return self

    def predict(self, X: Any) -> np.ndarray:
        check_is_fitted(self, "weights_")
        Q = self._scale(X)
        rows = chunk_rows(self.centres_.shape[0], self.memory_mb)
        out = np.empty(Q.shape[0])
        for start in range(0, Q.shape[0], rows):
            out[start:start + rows] = self._phi(cdist(Q[start:start + rows],
                                                      self.centres_)) @ self.weights_
        if self.trend_ is not None:
            out += self.trend_.predict(Q)
        return out


class LocalLayerEstimator(RegressorMixin, BaseEstimator):
    """Local depth-layer estimator of §5.6 (Figures 5.14-5.16).

    ``X`` is ``(N, 3)``: well easting and northing (m) and two-way time (ms).  Samples are
    binned into layers ``floor(time / layer_ms)``; in each layer the training wells' mean target
    is interpolated in the horizontal plane by the spline (5.13)-(5.16), ``φ = r^α`` with ``r`` in
    km, after removing the least-squares plane ``c_0 + c_1 x + c_2 y`` of that layer when
    ``detrend`` (§5.5.2 in two dimensions) and at least ``plane_min_wells`` wells hold the layer
    (a plane through 3-4 wells extrapolates wildly outside their hull), else the layer mean.  A query in a layer seen in fewer than ``min_wells``
    training wells uses the nearest layer that has enough.  Only the logs of the other wells in
    that layer are used: no seismic attribute enters.

    All layers are solved at once: the wells absent from a layer get a unit diagonal and zero
    right-hand side in that layer's padded ``(W, W)`` system, so they decouple exactly and one
    batched ``numpy.linalg.solve`` over ``(L, W, W)`` replaces a loop over layers.
    """

    def __init__(self, layer_ms: float = 4.0, alpha: float = 1.0, detrend: bool = True,
                 min_wells: int = 3, plane_min_wells: int = 5):
        self.layer_ms = layer_ms
        self.alpha = alpha
        self.detrend = detrend
        self.min_wells = min_wells
        self.plane_min_wells = plane_min_wells

    def fit(self, X: Any, y: Any) -> LocalLayerEstimator:
        X, y = _fit_data(self, X, y)
        if X.shape[1] != 3:
            raise ValueError("LocalLayerEstimator needs X = (x_m, y_m, time_ms)")
        if not self.alpha > 0:
            raise ValueError(f"alpha must be > 0, got {self.alpha}")
        layer = np.floor(X[:, 2] / self.layer_ms).astype(np.int64)
        xy = X[:, :2] / 1000.0
        well_xy, well = np.unique(xy, axis=0, return_inverse=True)
        lay_ids, lay = np.unique(layer, return_inverse=True)
        n_w, n_l = well_xy.shape[0], lay_ids.size
        # Mean target of each (layer, well) and which wells are present in each layer.
        flat = lay * n_w + well.ravel()
        cnt = np.bincount(flat, minlength=n_l * n_w).reshape(n_l, n_w)
        tot = np.bincount(flat, y, n_l * n_w).reshape(n_l, n_w)
        present = cnt > 0
        value = np.where(present, tot / np.maximum(cnt, 1), 0.0)
        # With few training wells (inner folds of small data) ask for no more than there are.
        ok = present.sum(axis=1) >= min(self.min_wells, n_w)
        present, value = present[ok], value[ok]
        P = present.astype(float)
        n_present = P.sum(axis=1)
        trend = np.zeros((P.shape[0], 3))
        if self.detrend:
            # Plane c0 + c1 x + c2 y by weighted least squares where >= 3 wells, else the mean.
            A = np.column_stack([np.ones(n_w), well_xy])  # (W, 3)
            G = np.einsum("lw,wi,wj->lij", P, A, A)
            G += 1e-10 * np.einsum("lii->l", G)[:, None, None] * np.eye(3)
            plane = np.linalg.solve(G, np.einsum("lw,wi,lw->li", P, A, value)[..., None])[..., 0]
            has_plane = n_present >= self.plane_min_wells
            trend = np.where(has_plane[:, None], plane, 0.0)
            trend[:, 0] = np.where(has_plane, plane[:, 0], (P * value).sum(axis=1) / n_present)
        resid = (value - trend @ np.column_stack([np.ones(n_w), well_xy]).T) * P
        K = cdist(well_xy, well_xy) ** self.alpha
        M = P[:, :, None] * P[:, None, :] * K[None] + (1.0 - P)[:, :, None] * np.eye(n_w)
        self.weights_ = np.linalg.solve(M, resid[..., None])[..., 0] * P
        self.trend_ = trend
        self.layers_ = lay_ids[ok]
        self.well_xy_ = well_xy
        self.present_ = present
        return self

    def _nearest_layer(self, layer: np.ndarray) -> np.ndarray:
        """Index into ``layers_`` of the nearest fitted layer."""
        if self.layers_.size == 1:
            return np.zeros(layer.shape, dtype=int)
        pos = np.clip(np.searchsorted(self.layers_, layer), 1, self.layers_.size - 1)
        lo, hi = self.layers_[pos - 1], self.layers_[pos]
        return np.where(np.abs(layer - lo) <= np.abs(hi - layer), pos - 1, pos)

    def _predict_xy(self, xy_km: np.ndarray, idx: np.ndarray) -> np.ndarray:
        phi = cdist(xy_km, self.well_xy_) ** self.alpha  # (Q, W)
        t = self.trend_[idx]
        return (np.einsum("qw,qw->q", phi, self.weights_[idx])
                + t[:, 0] + t[:, 1] * xy_km[:, 0] + t[:, 2] * xy_km[:, 1])

    def predict(self, X: Any) -> np.ndarray:
        check_is_fitted(self, "weights_")
        X = _query_data(self, X)
        idx = self._nearest_layer(np.floor(X[:, 2] / self.layer_ms).astype(np.int64))
        return self._predict_xy(X[:, :2] / 1000.0, idx)

    def surface(self, time_ms: float, x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
        """The fitted spline of the layer holding ``time_ms`` on a grid (Figure 5.15)."""
        check_is_fitted(self, "weights_")
        i = int(self._nearest_layer(np.array([np.floor(time_ms / self.layer_ms)]))[0])
        xx, yy = np.meshgrid(x_m, y_m)
        pts = np.column_stack([xx.ravel(), yy.ravel()]) / 1000.0
        return self._predict_xy(pts, np.full(pts.shape[0], i)).reshape(xx.shape)


class GAM(_Standardised):
    """Generalized additive model (5.11) with identity link: pygam ``LinearGAM``.

    One penalised B-spline smooth ``f_j`` per attribute (``n_splines`` basis functions).
    ``lam=None`` chooses the common smoothing ``λ`` by pygam's grid search (GCV on the fitted
    samples only) over ``lam_grid``; a number fixes it.
    """

    def __init__(self, lam: float | None = None, n_splines: int = 10,
                 lam_grid: Sequence[float] = (1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0, 1000.0),
                 standardize: bool = True):
        self.lam = lam
        self.n_splines = n_splines
        self.lam_grid = lam_grid
        self.standardize = standardize

    def fit(self, X: Any, y: Any) -> GAM:
        from pygam import LinearGAM, s

        X, y = _fit_data(self, X, y)
        Xs = self._fit_scale(X)
        terms = s(0, n_splines=self.n_splines)
        for j in range(1, Xs.shape[1]):
            terms = terms + s(j, n_splines=self.n_splines)
        grid = np.atleast_1d(np.asarray(self.lam_grid, float))
        if self.lam is None and grid.size == 1:  # pygam's grid search needs two values
            gam = LinearGAM(terms, lam=float(grid[0])).fit(Xs, y)
        elif self.lam is None:
            gam = LinearGAM(terms).gridsearch(Xs, y, lam=grid, progress=False)
        else:
            gam = LinearGAM(terms, lam=float(self.lam)).fit(Xs, y)
        self.gam_ = gam
        self.lam_ = float(np.ravel(gam.lam[0])[0])
        return self

    def predict(self, X: Any) -> np.ndarray:
        check_is_fitted(self, "gam_")
        return self.gam_.predict(self._scale(X))

    def partial_dependence(self, j: int, x: np.ndarray) -> np.ndarray:
        """``f_j(x)`` of attribute ``j`` at values ``x`` (original units), centred by pygam."""
        check_is_fitted(self, "gam_")
        grid = np.zeros((len(x), self.n_features_in_))
        grid[:, j] = (np.asarray(x, float) - self.x_mean_[j]) / self.x_scale_[j]
        return self.gam_.partial_dependence(term=j, X=grid)


def lagged_attributes(X: np.ndarray, wells: np.ndarray | None, operator_length: int
                      ) -> np.ndarray:
    """Convolutional operator input: each attribute at the ``L`` neighbouring samples.

    ``X`` ``(N, M)`` with each well's rows contiguous and in time order; returns
    ``(N, M, L)`` with lags ``-(L//2) ... L//2``, the edge sample repeated at each well's ends
    (lags never reach into another well).
    """
    X = check_array(X, dtype=np.float64)
    n = X.shape[0]
    L = int(operator_length)
    if L < 1 or L % 2 == 0:
        raise ValueError(f"operator_length must be odd and >= 1, got {L}")
    if wells is None:
        first = np.zeros(n, dtype=int)
        last = np.full(n, n - 1)
    else:
        codes, uniq = pd.factorize(np.asarray(wells), sort=False)
        change = np.flatnonzero(np.diff(codes) != 0) + 1
        if len(change) + 1 != len(uniq):
            raise ValueError("each well's rows must be contiguous (sort by well, time)")
        starts = np.concatenate([[0], change])
        ends = np.concatenate([change - 1, [n - 1]])
        seg = np.repeat(np.arange(len(starts)), np.diff(np.concatenate([starts, [n]])))
        first, last = starts[seg], ends[seg]
    lags = np.arange(L) - L // 2
    idx = np.clip(np.arange(n)[:, None] + lags[None, :], first[:, None], last[:, None])
    return np.transpose(X[idx], (0, 2, 1))


class StepwiseRegression(_Standardised):
    """EMERGE-style stepwise multi-attribute regression (Hampson, Schuelke & Quirein 2001).

    Forward selection: at step ``k`` add the attribute whose convolutional operator (the attribute
    at ``operator_length`` neighbouring samples, see :func:`lagged_attributes`) most reduces the
    training rms error of the multilinear fit (5.4) given the attributes already chosen.  The
    validation error of the first ``k`` attributes is the rms of leave-one-well-out predictions
    over the fitted wells; the number of attributes is the minimiser of that curve unless
    ``n_attributes`` is given (without ``wells``, and so without a curve: all ``max_attributes``).  ``fit``/``predict`` take ``wells`` so lags stay inside wells.

    Attributes
    ----------
    order_ : attribute indices in the order chosen.  ``training_error_``, ``validation_error_`` :
        ``(K,)`` rms errors for ``k = 1..K`` attributes.  ``n_selected_`` : the number used.
    """

    def __init__(self, operator_length: int = 1, max_attributes: int | None = None,
                 n_attributes: int | None = None, prewhitening: float = 0.0,
                 standardize: bool = True):
        self.operator_length = operator_length
        self.max_attributes = max_attributes
        self.n_attributes = n_attributes
        self.prewhitening = prewhitening
        self.standardize = standardize

    def _design(self, Z: np.ndarray, cols: Sequence[int]) -> np.ndarray:
        return Z[:, list(cols), :].reshape(Z.shape[0], -1)

    def _mlr(self) -> MultilinearRegression:
        return MultilinearRegression(self.prewhitening, standardize=False)

    def fit(self, X: Any, y: Any, wells: Any = None) -> StepwiseRegression:
        X, y = _fit_data(self, X, y)
        Xs = self._fit_scale(X)
        Z = lagged_attributes(Xs, wells, self.operator_length)
        m = Xs.shape[1]
        k_max = min(m, self.max_attributes or m)
        order: list[int] = []
        train_err = []
        for _ in range(k_max):  # loop over selection steps and candidate attributes (<= M^2)
            best = None
            for c in (c for c in range(m) if c not in order):
                A = self._design(Z, [*order, c])
                r = y - self._mlr().fit(A, y).predict(A)
                e = float(np.sqrt(np.mean(r**2)))
                if best is None or e < best[0]:
                    best = (e, c)
            order.append(best[1])
            train_err.append(best[0])
        self.order_ = np.array(order)
        self.training_error_ = np.array(train_err)
        if wells is not None and len(np.unique(np.asarray(wells))) >= 2:
            w = np.asarray(wells)
            val = np.empty(k_max)
            for k in range(1, k_max + 1):
                A = self._design(Z, order[:k])
                pred = np.empty_like(y)
                for well in np.unique(w):  # loop over wells
                    te = w == well
                    pred[te] = self._mlr().fit(A[~te], y[~te]).predict(A[te])
                val[k - 1] = np.sqrt(np.mean((y - pred) ** 2))
            self.validation_error_ = val
        else:
            self.validation_error_ = None
        if self.n_attributes is not None:
            self.n_selected_ = int(min(self.n_attributes, k_max))
        elif self.validation_error_ is not None:
            self.n_selected_ = int(np.argmin(self.validation_error_)) + 1
        else:  # no wells, no validation curve: every attribute selected
            self.n_selected_ = k_max
        self.model_ = self._mlr().fit(self._design(Z, order[: self.n_selected_]), y)
        return self

    def predict(self, X: Any, wells: Any = None) -> np.ndarray:
        check_is_fitted(self, "model_")
        Z = lagged_attributes(self._scale(X), wells, self.operator_length)
        return self.model_.predict(self._design(Z, self.order_[: self.n_selected_]))
