"""Scaling of the chapter-4 backtest to 3,000 assets x 600 months x 50 factors.

For each size the ranking of one weight vector and of a GA population of 30 (scores
S_i(t; w), top-quintile portfolio, index, excess return) is timed, with its peak traced memory,
and compared with a straightforward per-month loop measured in the same run.  Time and memory
per asset-month should stay flat if cost grows linearly in assets x months.

    python benchmarks/equity_scaling.py [--scale 1.0] [--factors 50]

``--scale`` < 1 shrinks the largest size (the table says which sizes ran).
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np
from threadpoolctl import threadpool_limits

from ipsw9.equity.backtest import top_quantile_excess


def vectorised(X, R, valid, W):
    return top_quantile_excess(X, R, valid, W, 0.2)


def loop(X, R, valid, W):
    out = np.zeros(len(W))
    for m in range(X.shape[0]):
        s = X[m] @ W.T                         # (N, C) for this month
        k = max(1, round(0.2 * X.shape[1]))
        top = np.argsort(-s, axis=0)[:k]       # (k, C)
        out += R[m][top].mean(0) - R[m].mean()
    return out / X.shape[0]


def measure(fn, *a, repeat=3):
    """Best-of-``repeat`` wall time, and the peak traced memory of one call."""
    res = fn(*a)                               # warm-up (first-touch, BLAS start-up)
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn(*a)
        times.append(time.perf_counter() - t0)
    tracemalloc.start()
    fn(*a)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return res, min(times), peak


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--factors", type=int, default=50)
    args = ap.parse_args(argv)
    K = args.factors
    sizes = [(375, 75), (750, 150), (1500, 300), (3000, 600)]
    sizes = [(max(10, int(n * args.scale)), max(12, int(m * args.scale))) if (n, m) == sizes[-1]
             else (n, m) for n, m in sizes]
    rng = np.random.default_rng(0)
    print(f"{'assets':>6} {'months':>6} {'C':>3} {'vector s':>9} {'loop s':>8} {'loop/vec':>8} "
          f"{'ns/asset-month':>14} {'peak MB':>8} {'B/asset-month':>13}")
    for N, M in sizes:
        X = rng.standard_normal((M, N, K))
        R = rng.normal(0.01, 0.08, (M, N))
        valid = np.ones((M, N), bool)
        for C in (1, 30):
            W = rng.uniform(-1, 1, (C, K))
            with threadpool_limits(1, "blas"):
                a, t_vec, peak = measure(vectorised, X, R, valid, W)
                b, t_loop, _ = measure(loop, X, R, valid, W)
            np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)
            print(f"{N:6d} {M:6d} {C:3d} {t_vec:9.3f} {t_loop:8.3f} {t_loop / t_vec:8.2f} "
                  f"{1e9 * t_vec / (N * M * C):14.1f} {peak / 2**20:8.0f} "
                  f"{peak / (N * M * C):13.0f}")
        del X
    print("(input panel X itself: 8 * K bytes per asset-month, not counted in the peak)")


if __name__ == "__main__":
    main()
