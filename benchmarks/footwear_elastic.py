"""Sparse direct solve of the Navier FD system (section 2.4): ordering and fill, side by side.

Measures, on the same matrices in one run, the factorisation time and LU fill of
(a) interleaved (u, v) unknowns per node (what NavierFD uses) and (b) block ordering
[all u; all v], each with SuperLU's COLAMD and MMD_AT_PLUS_A column orderings, and checks that
every variant gives the same A.  Usage: python benchmarks/footwear_elastic.py [n ...]
"""

from __future__ import annotations

import sys
import time

import numpy as np
import scipy.sparse.linalg as spla

from ipsw9.footwear.elastic_block import NavierFD


def factor(M, spec: str) -> tuple[float, int, object]:
    t0 = time.perf_counter()
    lu = spla.splu(M.tocsc(), permc_spec=spec)
    return time.perf_counter() - t0, lu.L.nnz + lu.U.nnz, lu


def main(ns: list[int]) -> None:
    print(f"{'n':>5} {'ordering':>12} {'permc':>14} {'factor s':>9} {'fill nnz':>11} "
          f"{'time/ref':>8} {'fill/ref':>8} {'max|dz|':>9}")
    for n in ns:
        op = NavierFD(n)
        K = op._assemble().tocsr()
        m = K.shape[0]
        block = np.concatenate([np.arange(0, m, 2), np.arange(1, m, 2)])
        x = op.x
        b = op.rhs((np.zeros_like(x), np.full_like(x, 0.5)))
        ref = None
        for name, perm in (("interleaved", np.arange(m)), ("block", block)):
            Kp = K[perm][:, perm]
            for spec in ("COLAMD", "MMD_AT_PLUS_A"):
                t, fill, lu = factor(Kp, spec)
                z = np.empty(m)
                z[perm] = lu.solve(b[perm])
                if ref is None:
                    ref = (t, fill, z)
                print(f"{n:5d} {name:>12} {spec:>14} {t:9.3f} {fill:11d} {t / ref[0]:8.2f} "
                      f"{fill / ref[1]:8.2f} {np.abs(z - ref[2]).max():9.1e}")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [50, 100, 200])
