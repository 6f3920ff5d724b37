"""Speed of the chapter-1 hot paths, measured side by side in one run (ratios printed).

1. Paired BCa bootstrap of an SMA slope: ipsw9's vectorised (B, n) version against a Python
   loop over replicates and against ``scipy.stats.bootstrap`` (vectorised, BCa).
2. Natural modes of many taxa: ``block_modes`` (LAPACK's subset solver, ``scipy.linalg.eigh``,
   one tail after another, lowest modes only) against numpy's batched Cholesky reduction and
   full ``eigh`` of the whole stack.
3. The driven nonlinear tail: ``solve_ivp`` methods on the same problem (time, RHS calls).

Run: ``python benchmarks/dinosaurs_speed.py`` (about a minute on 2 cores; the explicit
solve_ivp methods take most of it).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml
from bench_common import best
from scipy import stats

from ipsw9.dinosaurs import lines as ln
from ipsw9.dinosaurs import tail as tl

# the material of the default config (the schema's defaults: written once, there)
_SCHEMA = yaml.safe_load((Path(__file__).resolve().parents[1] / "workflow" / "schemas"
                          / "dinosaurs.schema.yaml").read_text())
MATERIAL = tl.tail_material({k: v["default"] for k, v in
                             _SCHEMA["properties"]["tail"]["properties"].items()})


def tail_of(*args, **kw):
    """``TaperedTail`` of the default material with ``length``, ``base_radius`` and overrides."""
    return replace(MATERIAL, **dict(zip(("length", "base_radius"), args)), **kw)


def bootstrap_loop(x, y, n_boot, rng):
    n = x.size
    slopes = np.empty(n_boot)
    for b in range(n_boot):  # the reference the vectorised version replaces
        i = rng.integers(0, n, n)
        slopes[b] = ln.fit_line(x[i], y[i], "sma").slope
    return slopes


def main() -> None:
    rng = np.random.default_rng(0)
    n, n_boot = 40, 4000
    x = rng.normal(size=n)
    y = 0.9 * x + rng.normal(scale=0.4, size=n)
    t_vec = best(lambda: ln.bootstrap_line(x, y, "sma", n_boot=n_boot, random_state=1))
    t_loop = best(lambda: bootstrap_loop(x, y, n_boot, np.random.default_rng(1)), 1)
    t_scipy = best(lambda: stats.bootstrap(
        (x, y), lambda a, b, axis=-1: ln._line(a, b, "sma")[0], paired=True, vectorized=True,
        n_resamples=n_boot, method="BCa", random_state=2), 3)
    print(f"BCa bootstrap, n = {n}, B = {n_boot}:")
    print(f"  vectorised {t_vec * 1e3:8.1f} ms | python loop {t_loop * 1e3:8.1f} ms "
          f"({t_loop / t_vec:5.1f}x) | scipy.stats.bootstrap {t_scipy * 1e3:8.1f} ms "
          f"({t_scipy / t_vec:5.1f}x)")

    n_taxa, n_blocks = 400, 40
    lengths = 10 ** rng.uniform(-0.5, 1.2, n_taxa)
    radii = 0.05 * lengths ** 1.1
    many = tail_of(length=lengths, base_radius=radii)
    blocks = many.blocks(n_blocks)
    k_all, m_all = blocks.stiffness_matrix(), blocks.mass_matrix()

    def numpy_batched():
        # Cholesky reduction L^-1 K L^-T of the whole stack, then one batched full eigh
        chol = np.linalg.cholesky(m_all)
        a = np.linalg.solve(chol, np.linalg.solve(chol, k_all).swapaxes(-1, -2))
        w2, u = np.linalg.eigh(0.5 * (a + a.swapaxes(-1, -2)))
        return w2[:, :3], np.linalg.solve(chol.swapaxes(-1, -2), u[..., :3])

    t_ours = best(lambda: tl.block_modes(blocks, 3), 3)
    t_numpy = best(numpy_batched, 3)
    err = np.abs(tl.block_modes(blocks, 3)[0] ** 2 / numpy_batched()[0] - 1).max()
    print(f"modes of {n_taxa} tails x {n_blocks} blocks: block_modes (LAPACK subset solver "
          f"per tail) {t_ours * 1e3:7.1f} ms | numpy batched full eigh {t_numpy * 1e3:7.1f} ms "
          f"({t_numpy / t_ours:4.1f}x); max rel. difference of omega^2 {err:.1e}")

    tail = tail_of(length=3.0, base_radius=0.15).blocks(10)
    drive = tl.HipDrive(frequency_hz=float(tl.leg_pendulum_frequency(1.5)), yaw_amplitude=0.2)
    print("driven tail, 10 blocks, 8 strides, damping 0.05 (solve_ivp method: time, RHS calls, "
          "steady tip amplitude):")
    base = None
    for method in ("BDF", "LSODA", "Radau", "RK45", "DOP853"):
        t0 = time.perf_counter()
        res = tl.simulate_driven(tail, drive, damping_ratio=0.05, n_periods=8, method=method)
        dt = time.perf_counter() - t0
        base = base or dt
        print(f"  {method:6s} {dt:6.2f} s ({dt / base:5.2f}x BDF)  nfev {res.nfev:7d}  "
              f"amplitude {res.steady_amplitude(1, drive.frequency_hz):.5f} m")


if __name__ == "__main__":
    main()
