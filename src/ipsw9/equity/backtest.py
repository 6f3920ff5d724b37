"""Ranking scores and trading strategies of proceedings section 4.3.1, vectorised.

Shapes: ``C`` candidate weight vectors (or models), ``M`` forecast months, ``N`` stocks,
``K`` factors.  Every function works on all candidates, months and stocks at once; the only
loop is the month recursion of the client's band rule, whose holdings depend on last month's.

Conventions
-----------
* ``X[m]`` are factors of month ``t_m``; ``R[m]`` the returns of ``t_{m+1}``
  (:class:`ipsw9.equity.panel.Design`), ``valid[m]`` the stocks observed in that month.
* Top quantile: the ``k_m = max(1, round(q * n_m))`` best-scored of the ``n_m`` valid stocks,
  equally weighted; stocks tied with the k-th score are all bought (they share the weight).
* Index: the equal-weighted universe of valid stocks (section 4.2).
* Turnover (one-way) in month ``m``: ``0.5 * sum_i |w_i(m) - w~_i(m-1)|`` where ``w~`` are last
  month's weights after drifting with last month's returns; the first month starts from cash.
  Costs: ``cost_bps * 1e-4 * sum_i |w_i(m) - w~_i(m-1)|`` (both sides traded) are deducted from
  that month's return.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "BacktestResult",
    "band_weights",
    "coordinate_slices",
    "index_returns",
    "rank_positions",
    "run_backtest",
    "scores",
    "spearman_ic",
    "top_quantile_excess",
    "top_quantile_weights",
    "turnover",
]


def scores(X: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Linear ranking scores ``S_i(t; w) = sum_j w_j f_{i,j}(t)`` (section 4.3.1).

    Parameters
    ----------
    X : (M, N, K) standardised factors.
    W : (K,) one weight vector or (C, K) candidates.

    Returns
    -------
    (M, N) for one vector, (C, M, N) for candidates; one BLAS matrix product.
    """
    W = np.asarray(W, dtype=float)
    M, N, K = X.shape
    if W.ndim == 1:
        return (X.reshape(M * N, K) @ W).reshape(M, N)
    # W @ X^T gives the (C, M*N) layout directly (BLAS reads the transposed view in place).
    return (W @ X.reshape(M * N, K).T).reshape(W.shape[0], M, N)


def rank_positions(S: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """0-based position of each stock in the descending order of ``S`` among valid stocks.

    Invalid stocks are placed after every valid one. ``S`` (..., M, N), ``valid`` (M, N).
    """
    keyed = np.where(valid, S, -np.inf)
    order = np.argsort(-keyed, axis=-1, kind="stable")
    pos = np.empty(order.shape, dtype=np.int32)
    np.put_along_axis(pos, order, np.arange(S.shape[-1], dtype=np.int32), axis=-1)
    return pos


def _k(valid: np.ndarray, q: float) -> np.ndarray:
    n = valid.sum(axis=-1)
    return np.maximum(1, np.rint(q * n)).astype(np.int32)


def top_quantile_weights(
    S: np.ndarray, valid: np.ndarray, quantile: float, *, bottom: bool = False
) -> np.ndarray:
    """Equal weights on the top (or bottom) ``quantile`` of valid stocks each month.

    ``S`` (..., M, N) scores, ``valid`` (M, N).  Returns weights of the same shape as ``S``,
    each month summing to 1 (the chapter's simplified strategy: sell everything, buy the top 20%).
    """
    if not 0 < quantile <= 1:
        raise ValueError(f"quantile must lie in (0, 1], got {quantile}")
    # Selection (np.partition, O(N)) of each month's k-th best score, then a threshold test:
    # cheaper than ranking every stock.  k changes only with the universe size, so months are
    # grouped by k (a handful of groups).
    keyed = np.where(valid, -S if bottom else S, -np.inf)
    N = S.shape[-1]
    k = _k(valid, quantile)
    thr = np.empty((*S.shape[:-1], 1))
    for kk in np.unique(k):
        rows = k == kk
        thr[..., rows, :] = np.partition(keyed[..., rows, :], N - kk, axis=-1)[
            ..., N - kk:N - kk + 1]
    sel = (keyed >= thr) & valid
    return sel / np.maximum(sel.sum(axis=-1, keepdims=True), 1)


def index_returns(R: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Equal-weighted universe return per month, (M,) from ``R`` (M, N) and ``valid``."""
    n = valid.sum(axis=1)
    return np.where(valid, R, 0.0).sum(axis=1) / np.maximum(n, 1)


def band_weights(
    S: np.ndarray, valid: np.ndarray, buy_top: float, sell_below: float
) -> np.ndarray:
    """The client's band rule (section 4.2): sell holdings whose rank falls below the
    ``sell_below`` percentile, reinvest the proceeds in the best-ranked unheld stocks of the
    top ``buy_top``; the book holds ``round(buy_top * n)`` stocks, equally weighted.

    "Below the 40th percentile" is the bottom 40% of the ranking, i.e. a descending rank position
    of at least ``(1 - sell_below) * n``.  Holdings that leave the universe are sold.

    ``S`` (C, M, N) or (M, N), ``valid`` (M, N); returns weights shaped like ``S``.
    Loops over months only (holdings are path dependent), vectorised over candidates and stocks.
    """
    squeeze = S.ndim == 2
    S3 = S[None] if squeeze else S
    C, M, N = S3.shape
    pos = rank_positions(S3, valid)
    n = valid.sum(axis=1)
    k = _k(valid, buy_top)
    keep_limit = np.rint((1.0 - sell_below) * n).astype(np.int32)
    held = np.zeros((C, N), dtype=bool)
    out = np.zeros((C, M, N))
    for m in range(M):
        p = pos[:, m]
        ok = valid[m]
        held &= ok & (p < keep_limit[m])
        # Refill to k stocks from the unheld ones in rank order (top-quantile candidates first).
        need = k[m] - held.sum(axis=1)
        cand = ~held & ok
        cand_rank = np.where(cand, p, N + 1)
        order = np.argsort(cand_rank, axis=1, kind="stable")
        cpos = np.empty_like(order)
        np.put_along_axis(cpos, order, np.arange(N)[None, :].repeat(C, 0), axis=1)
        # need <= number of unheld top-k stocks, so every purchase is inside the top quantile.
        buy = cand & (cpos < need[:, None])
        # Too many holdings (universe shrank): keep the best-ranked k.
        held = held | buy
        over = held.sum(axis=1) > k[m]
        if over.any():
            hr = np.where(held, p, N + 1)
            o2 = np.argsort(hr, axis=1, kind="stable")
            hpos = np.empty_like(o2)
            np.put_along_axis(hpos, o2, np.arange(N)[None, :].repeat(C, 0), axis=1)
            held = np.where(over[:, None], held & (hpos < k[m]), held)
        out[:, m] = held / np.maximum(held.sum(axis=1, keepdims=True), 1)
    return out[0] if squeeze else out


def turnover(weights: np.ndarray, R: np.ndarray) -> np.ndarray:
    """One-way turnover per month, ``0.5 * sum_i |w(m) - w~(m-1)|`` (drifted), shape (..., M).

    ``weights`` (..., M, N) target weights, ``R`` (M, N) the returns earned by them.
    """
    grown = weights * (1.0 + R)
    total = grown.sum(axis=-1, keepdims=True)
    drifted = np.where(total > 0, grown / np.where(total > 0, total, 1.0), 0.0)
    prev = np.concatenate([np.zeros_like(drifted[..., :1, :]), drifted[..., :-1, :]], axis=-2)
    return 0.5 * np.abs(weights - prev).sum(axis=-1)


def spearman_ic(S: np.ndarray, R: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Spearman information coefficient per month: corr(rank S(t), rank R(t+1)) over valid stocks.

    ``S`` (..., M, N), ``R`` (M, N), ``valid`` (M, N); returns (..., M).  Ties get average ranks
    (a constant score gives IC = NaN for that month).
    """
    from scipy.stats import rankdata

    big = np.finfo(float).max
    rs = rankdata(np.where(valid, S, big), axis=-1)
    rr = rankdata(np.where(valid, R, big), axis=-1)
    n = valid.sum(axis=-1)
    w = valid.astype(float)
    ms = (rs * w).sum(-1, keepdims=True) / np.maximum(n, 1)[..., None]
    mr = (rr * w).sum(-1, keepdims=True) / np.maximum(n, 1)[..., None]
    ds, dr = (rs - ms) * w, (rr - mr) * w
    num = (ds * dr).sum(-1)
    den = np.sqrt((ds**2).sum(-1) * (dr**2).sum(-1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)


def top_quantile_excess(
    X: np.ndarray, R: np.ndarray, valid: np.ndarray, W: np.ndarray, quantile: float,
    *, block: int = 1 << 20,
) -> np.ndarray:
    """Mean monthly excess return of the top quantile over the index for each candidate.

    The genetic algorithm's fitness (section 4.3.2).  ``W`` (C, K) -> (C,).  Months are taken
    in blocks of about ``block`` (candidate, month, stock) cells: all candidates and stocks of a
    block at once, memory bounded and cache-friendly on large panels.
    """
    W2 = np.atleast_2d(np.asarray(W, dtype=float))
    C, (M, N, _) = W2.shape[0], X.shape
    idx = index_returns(R, valid)
    step = max(1, block // max(C * N, 1))
    total = np.zeros(C)
    for m0 in range(0, M, step):
        sl = slice(m0, m0 + step)
        w = top_quantile_weights(scores(X[sl], W2), valid[sl], quantile)
        total += ((w * R[sl]).sum(-1) - idx[sl]).sum(-1)
    return total / M


def coordinate_slices(
    X: np.ndarray, R: np.ndarray, valid: np.ndarray, w0: np.ndarray, grid: np.ndarray,
    quantile: float,
) -> np.ndarray:
    """The GA objective along each coordinate direction through ``w0`` (Figure 4.2).

    Entry ``[j, p]`` is :func:`top_quantile_excess` of ``w0`` with component ``j`` replaced by
    ``grid[p]``; all ``K * P`` candidates are scored in one vectorised backtest.
    ``X`` (M, N, K), ``R``/``valid`` (M, N), ``w0`` (K,), ``grid`` (P,); returns (K, P).
    """
    w0 = np.asarray(w0, dtype=float)
    grid = np.asarray(grid, dtype=float)
    K, P = w0.size, grid.size
    W = np.tile(w0, (K * P, 1))
    W[np.arange(K * P), np.repeat(np.arange(K), P)] = np.tile(grid, K)
    return top_quantile_excess(X, R, valid, W, quantile).reshape(K, P)


@dataclass(frozen=True)
class BacktestResult:
    """Monthly outcome of a strategy for C candidates over M months (arrays (C, M) or (M,))."""

    portfolio: np.ndarray        # net of costs
    gross: np.ndarray
    index: np.ndarray            # (M,)
    bottom: np.ndarray           # bottom-quantile equal-weighted return
    turnover: np.ndarray
    ic: np.ndarray
    weights: np.ndarray          # (C, M, N)

    @property
    def excess(self) -> np.ndarray:
        return self.portfolio - self.index

    @property
    def spread(self) -> np.ndarray:
        """Top-minus-bottom quantile return (gross)."""
        top = self.gross
        return top - self.bottom


def run_backtest(
    S: np.ndarray,
    R: np.ndarray,
    valid: np.ndarray,
    *,
    strategy: str = "top_quantile",
    quantile: float,
    sell_below: float | None = None,
    cost_bps: float,
) -> BacktestResult:
    """Backtest scores ``S`` (C, M, N) or (M, N) on next-month returns ``R`` (M, N).

    strategy : ``top_quantile`` (rebalance to the top ``quantile`` every month) or ``band``
        (the client's rule: sell below ``sell_below``, buy into the top ``quantile``).
    """
    squeeze = S.ndim == 2
    S3 = S[None] if squeeze else S
    if strategy == "top_quantile":
        w = top_quantile_weights(S3, valid, quantile)
    elif strategy == "band":
        if sell_below is None:
            raise ValueError("the band strategy needs sell_below")
        w = band_weights(S3, valid, quantile, sell_below)
    else:
        raise ValueError(f"unknown strategy {strategy!r} (top_quantile or band)")
    gross = (w * R).sum(-1)
    bottom = (top_quantile_weights(S3, valid, quantile, bottom=True) * R).sum(-1)
    to = turnover(w, R)
    net = gross - cost_bps * 1e-4 * 2.0 * to
    ic = spearman_ic(S3, R, valid)
    res = BacktestResult(net, gross, index_returns(R, valid), bottom, to, ic, w)
    if squeeze:
        res = BacktestResult(net[0], gross[0], res.index, bottom[0], to[0], ic[0], w[0])
    return res
