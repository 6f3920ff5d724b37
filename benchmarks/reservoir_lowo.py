"""Time of every reservoir method under nested and chapter leave-one-well-out on the default
data (12 wells, 855 samples), against the issue's goal of one minute on 2 cores.

    python benchmarks/reservoir_lowo.py [--profile METHOD]

Prints seconds per method (nested + chapter protocol, one process, sequential), the total and
its ratio to the 60 s goal; side by side, the batched local depth-layer estimator against a
Python loop of one spline per layer (same model, difference printed); with ``--profile``, a
pyinstrument profile of one method (what was measured before optimising).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pandas as pd
from threadpoolctl import threadpool_limits

from ipsw9.reservoir.data import prepare_dataset, simulate_reservoir
from ipsw9.reservoir.evaluation import METHODS, design_matrix, evaluate_method
from ipsw9.reservoir.models import LocalLayerEstimator, SplineInterpolant


def loop_local_layer(Xtr, ytr, Xq, alpha, layer_ms=4.0, plane_min_wells=5):
    """Reference for the queries whose layer has >= 3 training wells: one spline per layer."""
    df = pd.DataFrame({"layer": np.floor(Xtr[:, 2] / layer_ms), "x": Xtr[:, 0] / 1000,
                       "y": Xtr[:, 1] / 1000, "t": ytr})
    per = df.groupby(["layer", "x", "y"])["t"].mean().reset_index()
    ql = np.floor(Xq[:, 2] / layer_ms)
    out = np.full(len(Xq), np.nan)
    for lay, g in per.groupby("layer"):  # the loop the batched solve replaces
        sel = ql == lay
        if len(g) < 3 or not sel.any():
            continue
        xy = g[["x", "y"]].to_numpy()
        A = np.column_stack([np.ones(len(g)), xy])
        c = (np.linalg.lstsq(A, g["t"].to_numpy(), rcond=None)[0] if len(g) >= plane_min_wells
             else np.array([g["t"].mean(), 0.0, 0.0]))
        sp = SplineInterpolant(alpha=alpha, detrend=False, standardize=False).fit(
            xy, g["t"].to_numpy() - A @ c)
        q = Xq[sel, :2] / 1000
        out[sel] = sp.predict(q) + c[0] + q @ c[1:]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--profile", choices=METHODS, default=None)
    args = ap.parse_args(argv)
    # One BLAS thread per process, as the pipeline's jobs run (threads: 1); on a loaded 2-core
    # machine two spinning OpenBLAS threads made a 713 x 713 Cholesky 20x slower (measured).
    threadpool_limits(1)
    data, _, _ = simulate_reservoir()
    ds = prepare_dataset(data, source="simulated", target="velocity")
    if args.profile:
        from pyinstrument import Profiler

        prof = Profiler()
        prof.start()
        evaluate_method(ds, args.profile)
        prof.stop()
        print(prof.output_text(unicode=False, color=False))
        return 0
    total = 0.0
    print(f"{'method':<12} {'seconds':>8}  mean r nested / chapter")
    for m in METHODS:
        t0 = time.perf_counter()
        res = evaluate_method(ds, m)
        dt = time.perf_counter() - t0
        total += dt
        r = res.scores.groupby("protocol")["correlation"].mean()
        print(f"{m:<12} {dt:8.2f}  {r['nested']:.3f} / {r['chapter']:.3f}", flush=True)
    print(f"{'total':<12} {total:8.2f}  ratio to the 60 s goal: {total / 60:.2f} "
          "(one process; the pipeline runs methods as parallel jobs)")

    X = design_matrix(ds, "local_layer")
    y, wells = ds.y, ds.wells
    t_fast = t_loop = 0.0
    diffs = []
    for w in np.unique(wells):  # the outer LOWO folds
        tr = wells != w
        t0 = time.perf_counter()
        fast = LocalLayerEstimator(alpha=1.0).fit(X[tr], y[tr]).predict(X[~tr])
        t_fast += time.perf_counter() - t0
        t0 = time.perf_counter()
        ref = loop_local_layer(X[tr], y[tr], X[~tr], 1.0)
        t_loop += time.perf_counter() - t0
        ok = np.isfinite(ref)
        diffs.append(np.abs(fast[ok] - ref[ok]).max() if ok.any() else 0.0)
    print(f"local layer, 12 folds: batched {t_fast:.3f} s, loop over layers {t_loop:.3f} s, "
          f"ratio {t_loop / t_fast:.1f}x, max |difference| {max(diffs):.2e} m/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
