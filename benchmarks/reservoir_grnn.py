"""GRNN (eq. 5.9) prediction in bounded memory: 100,000 training by 100,000 query samples.

    python benchmarks/reservoir_grnn.py [--n-train 100000] [--n-query 100000] [--memory-mb 256]

Measured side by side in one run:
1. at a size where the whole kernel fits, chunked against unchunked prediction (time ratio,
   largest difference);
2. the requested size, chunked within ``--memory-mb``: wall time, rate (kernel entries per
   second) and the peak of traced numpy allocations (tracemalloc), against the ``N x Q x 8``
   bytes an unchunked kernel would need; float32 blocks beside float64.
On a 2-core shared machine 10^5 x 10^5 (10^10 kernel entries) takes minutes; ``--n-query``
smaller runs a slice of the queries and extrapolates the time linearly (chunks are independent),
which it says.
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np
from threadpoolctl import threadpool_limits

from ipsw9.reservoir.models import GRNN


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n-train", type=int, default=100_000)
    ap.add_argument("--n-query", type=int, default=10_000,
                    help="queries actually run (100000 for the full case)")
    ap.add_argument("--n-query-target", type=int, default=100_000)
    ap.add_argument("--memory-mb", type=float, default=256.0)
    ap.add_argument("--attributes", type=int, default=6)
    ap.add_argument("--threads", type=int, default=1, help="BLAS threads")
    args = ap.parse_args(argv)
    threadpool_limits(args.threads)
    rng = np.random.default_rng(0)
    m = args.attributes

    # 1. Chunked vs one block, where one block fits (20k x 2k = 320 MB in float64).
    Xs, ys, Qs = rng.normal(size=(20_000, m)), rng.normal(size=20_000), rng.normal(size=(2_000, m))
    one = GRNN(sigma=0.7, memory_mb=1e6).fit(Xs, ys)
    chunked = GRNN(sigma=0.7, memory_mb=args.memory_mb / 8).fit(Xs, ys)
    t0 = time.perf_counter()
    a = one.predict(Qs)
    t_one = time.perf_counter() - t0
    t0 = time.perf_counter()
    b = chunked.predict(Qs)
    t_chunk = time.perf_counter() - t0
    print(f"20,000 x 2,000: one block {t_one:.2f} s, chunks of {args.memory_mb / 8:.0f} MB "
          f"{t_chunk:.2f} s, ratio chunked/one {t_chunk / t_one:.2f}, "
          f"max |diff| {np.abs(a - b).max():.1e}")

    # 1b. float32 kernel blocks against float64 (half the memory per row of the chunk).
    f32 = GRNN(sigma=0.7, memory_mb=args.memory_mb / 8, dtype="float32").fit(Xs, ys)
    t0 = time.perf_counter()
    c = f32.predict(Qs)
    t_32 = time.perf_counter() - t0
    print(f"20,000 x 2,000: float32 {t_32:.2f} s vs float64 chunked {t_chunk:.2f} s, "
          f"ratio {t_chunk / t_32:.2f}x, max |diff| {np.abs(c - b).max():.1e} "
          f"(target std {ys.std():.2f})")

    # 2. The large case in a fixed budget.
    X = rng.normal(size=(args.n_train, m))
    y = rng.normal(size=args.n_train)
    Q = rng.normal(size=(args.n_query, m))
    est = GRNN(sigma=0.7, memory_mb=args.memory_mb).fit(X, y)
    tracemalloc.start()
    t0 = time.perf_counter()
    pred = est.predict(Q)
    dt = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert np.isfinite(pred).all()
    entries = args.n_train * args.n_query
    full_gb = args.n_train * args.n_query_target * 8 / 2**30
    print(f"{args.n_train:,} train x {args.n_query:,} query: {dt:.1f} s, "
          f"{entries / dt / 1e6:.0f} M kernel entries/s, peak traced memory "
          f"{peak / 2**20:.0f} MB (budget {args.memory_mb:.0f} MB; an unchunked "
          f"{args.n_train:,} x {args.n_query_target:,} kernel needs {full_gb:.0f} GB)")
    if args.n_query < args.n_query_target:
        print(f"extrapolated to {args.n_query_target:,} queries (linear in queries): "
              f"{dt * args.n_query_target / args.n_query:.0f} s -- run with --n-query "
              f"{args.n_query_target} to measure it")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
