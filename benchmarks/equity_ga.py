"""Chapter 4 GA (population 30, 1000 generations) on the default 60 x 34 x 149 panel.

Prints, measured side by side in this run:
* the vectorised GA's wall time for the chapter's 30 x 1000 search;
* fitness evaluation, vectorised over the population, months and stocks, against a
  straightforward per-individual, per-month loop (same numbers, checked);
* the two measured optimisations: a partition-threshold top quintile vs ranking every stock, and
  single-threaded vs default-threaded BLAS for the GA's small products.

    python benchmarks/equity_ga.py [--generations 1000]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from threadpoolctl import threadpool_limits

from ipsw9.equity.backtest import index_returns, rank_positions, scores, top_quantile_excess
from ipsw9.equity.models import GeneticRanker
from ipsw9.equity.panel import design, panel_from_frame, simulate_equity


def loop_fitness(X, R, valid, W, q=0.2):
    """Reference: one individual and one month at a time."""
    out = np.empty(len(W))
    for c, w in enumerate(W):
        ex = []
        for m in range(X.shape[0]):
            idx = np.flatnonzero(valid[m])
            s = X[m, idx] @ w
            k = max(1, round(q * len(idx)))
            top = idx[np.argsort(-s)[:k]]
            ex.append(R[m, top].mean() - R[m, idx].mean())
        out[c] = np.mean(ex)
    return out


def rank_fitness(X, R, valid, W, q=0.2):
    """The first vectorised version: rank every stock (argsort + scatter), then select."""
    S = scores(X, W)
    pos = rank_positions(S, valid)
    k = np.maximum(1, np.rint(q * valid.sum(1))).astype(int)[:, None]
    sel = (pos < k) & valid
    port = (sel * R).sum(-1) / k[:, 0]
    return (port - index_returns(R, valid)).mean(-1)


def clock(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--generations", type=int, default=1000)
    args = ap.parse_args(argv)
    frame, _, _ = simulate_equity()
    d = design(panel_from_frame(frame)).slice(slice(0, 113))
    X, R, v = d.X, d.R, d.valid
    W = np.random.default_rng(0).uniform(-1, 1, (30, X.shape[-1]))

    np.testing.assert_allclose(top_quantile_excess(X, R, v, W), loop_fitness(X, R, v, W))
    with threadpool_limits(1, "blas"):
        t_vec = clock(lambda: top_quantile_excess(X, R, v, W), 20)
        t_rank = clock(lambda: rank_fitness(X, R, v, W), 20)
    t_loop = clock(lambda: loop_fitness(X, R, v, W), 2)
    t_multi = clock(lambda: top_quantile_excess(X, R, v, W), 20)
    print(f"panel: {X.shape[1]} stocks x {X.shape[2]} factors x {X.shape[0]} training months")
    print(f"fitness of 30 weight vectors: vectorised {1e3 * t_vec:.2f} ms, per-month loop "
          f"{1e3 * t_loop:.1f} ms  -> loop / vectorised = {t_loop / t_vec:.0f}x")
    print(f"top quintile by partition threshold vs full ranking: {1e3 * t_vec:.2f} vs "
          f"{1e3 * t_rank:.2f} ms  -> {t_rank / t_vec:.2f}x")
    print(f"BLAS single-threaded vs default threads: {1e3 * t_vec:.2f} vs {1e3 * t_multi:.2f} ms"
          f"  -> {t_multi / t_vec:.2f}x")
    t0 = time.perf_counter()
    ga = GeneticRanker(generations=args.generations, seed=1).fit(X, R, v)
    t_ga = time.perf_counter() - t0
    print(f"GA 30 x {args.generations} generations: {t_ga:.2f} s "
          f"(best training excess {1200 * ga.fitness_:.1f}% a year); the same search with the "
          f"per-month loop fitness would take about {t_loop * (args.generations + 1):.0f} s "
          f"({t_loop * (args.generations + 1) / t_ga:.0f}x)")


if __name__ == "__main__":
    main()
