"""Adaptive evaluation: the client's challenge of section 4.2 that the workshop did not reach.

* :func:`walk_forward` re-estimates a model every month on a rolling or expanding window of the
  months whose returns are already known and trades the next month only.
* :func:`rolling_selection` chooses each month among candidate strategies by a trailing
  evaluation measure and trades the choice in the next month.
* :func:`factor_monitor` follows each factor's monthly information coefficient (IC) with a
  rolling t-statistic and a sequential change detector (CUSUM or Page-Hinkley) that adds a
  factor when it starts working and drops it when it stops, instead of waiting for a two-year
  out-of-sample test.

Timing: row ``s`` of a :class:`~ipsw9.equity.panel.Design` pairs factors of month ``t_s`` with
returns of ``t_{s+1}``; that pair's outcome is known at the end of ``t_{s+1}``.  A decision taken
at the end of month ``t_m`` (for row ``m``) may therefore use rows ``s < m`` only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from sklearn.base import BaseEstimator, clone

from ipsw9.equity.backtest import spearman_ic
from ipsw9.progress import progress

__all__ = [
    "MonitorResult",
    "detection_delays",
    "factor_monitor",
    "monitor_scores",
    "rolling_ic_tstat",
    "rolling_selection",
    "trailing_measure",
    "walk_forward",
]


def walk_forward(
    model: BaseEstimator,
    X: np.ndarray,
    R: np.ndarray,
    valid: np.ndarray,
    *,
    window: int,
    expanding: bool = False,
    start: int | None = None,
    refit_every: int,
    warm_start: dict | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Scores of a model refitted at each month on the preceding ``window`` rows.

    At row ``m`` (trading month ``t_{m+1}``) the model is fitted on rows ``[m - window, m)``
    (``[0, m)`` if ``expanding``) and scores ``X[m]``; rows before ``start`` (default ``window``)
    get NaN.  ``refit_every`` > 1 refits every that many months and keeps the model in between.
    ``warm_start`` (e.g. ``{"generations": 50}`` for the GA, ``{"iterations": 100}`` for the
    network) is applied from the second fit on, with the previous fit's ``warm_state_`` as
    ``init``: the model then refines last month's optimum instead of starting from scratch.

    Returns
    -------
    scores : (M, N) out-of-sample scores, NaN before ``start``.
    weights : (M, K) the weights (or linearised weights) used in each month, NaN before ``start``.
    """
    M, N, K = X.shape
    start = window if start is None else max(int(start), 1)
    out = np.full((M, N), np.nan)
    wts = np.full((M, K), np.nan)
    fitted = None
    for m in progress(range(start, M), label=f"walk-forward {type(model).__name__} months"):
        if fitted is None or (m - start) % refit_every == 0:
            lo = 0 if expanding else max(0, m - window)
            est = clone(model)
            if fitted is not None and warm_start is not None:
                est.set_params(**warm_start, init=fitted.warm_state_)
            fitted = est.fit(X[lo:m], R[lo:m], valid[lo:m])
        out[m] = fitted.predict(X[m:m + 1])[0]
        wts[m] = fitted.weights_
    return out, wts


def trailing_measure(excess: np.ndarray, lookback: int, measure: str = "information_ratio"
                     ) -> np.ndarray:
    """Trailing evaluation of each candidate known at the end of each month.

    ``excess`` (C, M) monthly excess returns (NaN where a candidate has not started).  Entry
    ``[c, m]`` uses rows ``[m - lookback, m)`` only (strictly before ``m``), so it can choose the
    strategy for row ``m``.  ``measure``: ``mean_excess`` or ``information_ratio``
    (mean / std, not annualised).  NaN where the window is incomplete.
    """
    C, M = excess.shape
    e = np.nan_to_num(excess)
    ok = np.isfinite(excess).astype(float)
    pad = lambda a: np.concatenate([np.zeros((C, 1)), np.cumsum(a, axis=1)], axis=1)  # noqa: E731
    s1, s2, n = pad(e), pad(e**2), pad(ok)
    out = np.full((C, M), np.nan)
    if M <= lookback:
        return out
    hi = np.arange(lookback, M)
    lo = hi - lookback
    cnt = n[:, hi] - n[:, lo]
    mean = (s1[:, hi] - s1[:, lo]) / lookback
    full = cnt == lookback
    if measure == "mean_excess":
        val = mean
    elif measure == "information_ratio":
        var = ((s2[:, hi] - s2[:, lo]) - lookback * mean**2) / (lookback - 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            val = mean / np.sqrt(np.maximum(var, 1e-18))
    else:
        raise ValueError(f"unknown measure {measure!r} (mean_excess or information_ratio)")
    out[:, hi] = np.where(full, val, np.nan)
    return out


def rolling_selection(
    candidate_returns: np.ndarray, index_returns: np.ndarray, *, lookback: int,
    measure: str,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each month trade the candidate with the best trailing measure (section 4.2, challenge 2).

    Parameters
    ----------
    candidate_returns : (C, M) monthly portfolio returns of the candidates (NaN = not available).
    index_returns : (M,) the index.

    Returns
    -------
    choice : (M,) int index of the candidate traded in each row (-1 where no full window yet).
    returns : (M,) the selected strategy's return (NaN where ``choice`` is -1).
    measure_values : (C, M) the trailing measure used.
    """
    excess = candidate_returns - index_returns
    tm = trailing_measure(excess, lookback, measure)
    has = np.isfinite(tm).any(axis=0) & np.isfinite(candidate_returns).any(axis=0)
    choice = np.where(has, np.argmax(np.where(np.isfinite(tm), tm, -np.inf), axis=0), -1)
    ret = np.where(has, candidate_returns[np.maximum(choice, 0), np.arange(excess.shape[1])],
                   np.nan)
    return choice, ret, tm


def rolling_ic_tstat(ic: np.ndarray, window: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """Trailing mean IC and its t-statistic ``mean / (sd / sqrt(n))`` over ``window`` months.

    ``ic`` (M, K) monthly ICs; entry ``m`` uses rows ``(m - window, m]`` (inclusive of ``m``:
    the IC of row ``m`` is known at the end of its return month).  NaN until a full window.
    """
    M, K = ic.shape
    x = np.nan_to_num(ic)
    c1 = np.vstack([np.zeros((1, K)), np.cumsum(x, 0)])
    c2 = np.vstack([np.zeros((1, K)), np.cumsum(x**2, 0)])
    mean = np.full((M, K), np.nan)
    t = np.full((M, K), np.nan)
    if M < window:
        return mean, t
    hi = np.arange(window, M + 1)
    mu = (c1[hi] - c1[hi - window]) / window
    var = ((c2[hi] - c2[hi - window]) - window * mu**2) / (window - 1)
    mean[window - 1:] = mu
    with np.errstate(invalid="ignore", divide="ignore"):
        t[window - 1:] = mu / np.sqrt(np.maximum(var, 1e-18) / window)
    return mean, t


@dataclass(frozen=True)
class MonitorResult:
    """Factor monitoring output; arrays are (M, K) over rows and factors.

    ic : monthly Spearman IC of each factor with next month's returns.
    ic_mean, ic_t : trailing mean IC and t-statistic (:func:`rolling_ic_tstat`).
    stat : the detector statistic in force (up-statistic while inactive, down while active).
    active : whether the factor is in the model *after* row ``m``'s IC is known, i.e. for
        trading row ``m + 1``.
    added, dropped : bool alarms (the factor enters / leaves at row ``m``).
    """

    ic: np.ndarray
    ic_mean: np.ndarray
    ic_t: np.ndarray
    stat: np.ndarray
    active: np.ndarray
    added: np.ndarray
    dropped: np.ndarray
    sign: np.ndarray


def factor_monitor(
    X: np.ndarray, R: np.ndarray, valid: np.ndarray, *, detector: str,
    shift: float, threshold: float, window: int,
    initially_active: np.ndarray | None = None,
) -> MonitorResult:
    """Sequential detection of factors starting or stopping to predict returns.

    Each factor's monthly Spearman IC is put in null-sd units, ``z_m = IC_m sqrt(n_m - 1)``
    (``n_m`` valid stocks; an uninformative factor has ``z ~ N(0, 1)``), and the IC to detect,
    ``shift``, becomes ``delta_m = shift sqrt(n_m - 1)``.  With reference value ``k = delta/2``
    and decision interval ``h = threshold`` (Page 1954; Montgomery's tabular CUSUM):

    * an inactive factor runs two one-sided CUSUMs for a start in either direction,
      ``U+_m = max(0, U+_{m-1} + z_m - k)`` and ``U-_m = max(0, U-_{m-1} - z_m - k)``; an alarm
      ``max(U+, U-) > h`` *adds* the factor with the alarm's sign ``s_j``;
    * an active factor runs ``D_m = max(0, D_{m-1} + k - s_j z_m)``; ``D_m > h`` *drops* it
      (its IC fell from about ``shift`` towards 0).

    ``detector="page_hinkley"`` (Hinkley 1971) replaces the known reference 0 (inactive) or
    ``delta`` (active) by the running mean since the last alarm: increments
    ``z_m - zbar_m - k`` (and mirror terms), statistic = cumulative sum minus its running minimum.
    Statistics restart at 0 after every alarm and only the one relevant to the factor's state runs.

    Parameters
    ----------
    X, R, valid : a :class:`~ipsw9.equity.panel.Design`'s arrays (M, N, K), (M, N), (M, N).
    shift : the IC the detector is tuned to find (0.1 by default).
    threshold : decision interval ``h`` in null-sd units.
    window : the rolling IC t-statistic window (months).
    initially_active : (K,) bool, factors in the model at the start (default none).

    Loops over months (the statistics are recursive), vectorised over factors.
    """
    M, _N, K = X.shape
    ic = spearman_ic(np.moveaxis(X, -1, 0), R, valid).T  # (M, K)
    n = valid.sum(axis=1)
    z = np.nan_to_num(ic) * np.sqrt(np.maximum(n - 1, 1))[:, None]
    delta = shift * np.sqrt(np.maximum(n - 1, 1))
    ic_mean, ic_t = rolling_ic_tstat(ic, window)
    if detector not in ("cusum", "page_hinkley"):
        raise ValueError(f"unknown detector {detector!r} (cusum or page_hinkley)")
    active = (np.zeros(K, bool) if initially_active is None
              else np.asarray(initially_active, bool).copy())
    sign = np.ones(K)
    # cum_*: cumulative increments since the last alarm; min_*: their running minima
    # (CUSUM's max(0, .) recursion equals cum - min(0, running min of cum)).
    cum_p, cum_m, cum_d = np.zeros(K), np.zeros(K), np.zeros(K)
    min_p, min_m, min_d = np.zeros(K), np.zeros(K), np.zeros(K)
    run_sum, run_n = np.zeros(K), np.zeros(K)
    out = {k: np.zeros((M, K)) for k in ("stat", "active", "added", "dropped", "sign")}
    for m in range(M):
        zm, k = z[m], delta[m] / 2.0
        if detector == "cusum":
            ref_up, ref_dn = 0.0, 2.0 * k
        else:
            run_sum += sign * zm
            run_n += 1
            ref_up = run_sum / run_n * sign
            ref_dn = run_sum / run_n
        cum_p += zm - ref_up - k
        cum_m += -(zm - ref_up) - k
        cum_d += (ref_dn - sign * zm) - k
        min_p, min_m, min_d = (np.minimum(min_p, cum_p), np.minimum(min_m, cum_m),
                               np.minimum(min_d, cum_d))
        s_p, s_m, s_dn = cum_p - min_p, cum_m - min_m, cum_d - min_d
        s_up = np.maximum(s_p, s_m)
        add = ~active & (s_up > threshold)
        drop = active & (s_dn > threshold)
        out["stat"][m] = np.where(active, s_dn, s_up)
        sign = np.where(add, np.where(s_p >= s_m, 1.0, -1.0), sign)
        active = (active | add) & ~drop
        # Restart after an alarm; the statistic of the other state stays at 0.
        for arr in (cum_p, cum_m, min_p, min_m):
            arr[active | add | drop] = 0.0
        for arr in (cum_d, min_d):
            arr[~active | add | drop] = 0.0
        for arr in (run_sum, run_n):
            arr[add | drop] = 0.0
        out["active"][m] = active
        out["added"][m] = add
        out["dropped"][m] = drop
        out["sign"][m] = sign
    return MonitorResult(ic=ic, ic_mean=ic_mean, ic_t=ic_t, stat=out["stat"],
                         active=out["active"].astype(bool), added=out["added"].astype(bool),
                         dropped=out["dropped"].astype(bool), sign=out["sign"])


def monitor_scores(X: np.ndarray, mon: MonitorResult) -> np.ndarray:
    """Scores of the monitored model: equal weights (with sign) on the active factors.

    Row ``m`` uses the factors active after row ``m - 1`` (known at the end of ``t_m``);
    row 0 has no active factor and scores 0.  Returns (M, N).
    """
    M, _, K = X.shape
    w = np.zeros((M, K))
    w[1:] = mon.active[:-1] * mon.sign[:-1]
    cnt = np.maximum(np.abs(w).sum(1, keepdims=True), 1)
    return np.einsum("mnk,mk->mn", X, w / cnt)


def detection_delays(
    mon: MonitorResult, factor_index: int, change_row: int, kind: str
) -> int | None:
    """Months from a planted change to its alarm, counting the first affected month as 1.

    ``kind``: ``"start"`` (first add alarm at or after ``change_row``) or ``"stop"`` (first drop).
    Returns None if never detected.
    """
    flags = mon.added if kind == "start" else mon.dropped
    hits = np.flatnonzero(flags[change_row:, factor_index])
    return int(hits[0]) + 1 if hits.size else None
