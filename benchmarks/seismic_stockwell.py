"""1D S-transform: agreement with, and speed relative to, the ``stockwell`` package.

    pip install stockwell   # benchmark only; skipped gracefully if absent
    python benchmarks/seismic_stockwell.py [--n 1024 4096] [--signals 200]

Convention: ``stockwell.st.st`` returns the transform of the analytic signal, i.e. twice ours
for ``0 < k < N/2`` and equal at ``k = 0`` - as long as the voice's Gaussian window (standard
deviation ``k / (2 pi gamma)`` frequency samples) stays clear of the Nyquist frequency, where the
analytic signal's one-sided spectrum cuts it.  Agreement is therefore checked on the voices
``k + 6 k/(2 pi gamma) < N/2``; both compute all ``N/2 + 1`` voices of each signal for the timing.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from ipsw9.seismic.stransform import stransform1d


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[1024, 4096])
    ap.add_argument("--signals", type=int, default=30)
    ap.add_argument("--gamma", type=float, default=1.0)
    a = ap.parse_args(argv)
    try:
        from stockwell import st
    except ImportError:
        print("stockwell package not installed (pip install stockwell): comparison skipped")
        return 0
    rng = np.random.default_rng(0)
    for n in a.n:
        sig = rng.standard_normal((a.signals, n))
        k = np.arange(n // 2 + 1)
        # Timing: every signal transformed, results discarded (N=4096 is 134 MB per signal).
        t0 = time.perf_counter()
        for s in sig:
            stransform1d(s, k, a.gamma)
        t_ours = time.perf_counter() - t0
        t0 = time.perf_counter()
        for s in sig:
            st.st(s, 0, n // 2, gamma=a.gamma)
        t_theirs = time.perf_counter() - t0
        scale = np.where(k == 0, 1.0, 2.0)[:, None]
        ok = k * (1 + 6 / (2 * np.pi * a.gamma)) < n / 2
        err = 0.0
        for s in sig[:5]:  # agreement on a few signals
            o, t = stransform1d(s, k, a.gamma), st.st(s, 0, n // 2, gamma=a.gamma)
            err = max(err, np.abs(t[ok] - scale[ok] * o[ok]).max() / np.abs(t[ok]).max())
        print(f"N={n}: {a.signals} signals x {k.size} voices; max relative difference "
              f"on the {int(ok.sum())} voices clear of Nyquist (factor-2 analytic-signal "
              f"convention) {err:.1e}; "
              f"ipsw9 {t_ours:.3f} s, stockwell {t_theirs:.3f} s, "
              f"speed ratio stockwell/ipsw9 = {t_theirs / t_ours:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
