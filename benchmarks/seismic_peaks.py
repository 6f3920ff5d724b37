"""Gaussian subtraction: the numpy path against the compiled kernel and the one-pass floor.

    python benchmarks/seismic_peaks.py [--rows 40] [--image F3.npy]

On a block of rows of the whole F3 inline 362 (default 41 x 9 voices): the S-transform of the
section is written as a cube (4 tiles, as the workflow does), then per pixel, side by side in
this run: the numpy :func:`~ipsw9.seismic.peaks.gaussian_subtraction` and the numba
:func:`~ipsw9.seismic.peaks_fast.gaussian_subtraction_fast` (4 peaks), the floor (read the
block and reduce over the voices, ``max``), and the whole section's transform CPU seconds, so
that the picker's extrapolated whole-section time is a ratio to the transform.  Also the share
of pixels whose peaks agree (sign-free on the kx = 0 line, rtol 1e-4).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from ipsw9.seismic.peaks import gaussian_subtraction
from ipsw9.seismic.peaks_fast import gaussian_subtraction_fast
from ipsw9.seismic.stransform import (
    open_cube,
    split_voices,
    voice_grid,
    write_cube,
    write_tile_index,
)

F3 = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "seismic" / \
    "f3_inline362" / "f3_inline362.npy"


def cpu(fn):
    c0 = time.process_time()
    out = fn()
    return time.process_time() - c0, out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--image", default=str(F3))
    ap.add_argument("--rows", type=int, default=40)
    a = ap.parse_args(argv)
    img = np.load(a.image).astype(float)
    ky, kx = voice_grid(img.shape, 0.25, 41, 0.1, 9)
    with tempfile.TemporaryDirectory(dir=os.environ.get("IPSW9_BENCH_DIR")) as d:
        sides = []
        c0 = time.process_time()
        for t, sel in enumerate(split_voices(ky.size, 4)):
            write_cube(img, Path(d) / f"tile_{t}.npy", ky[sel], kx, memory_mb=256)
            sides.append(Path(d) / f"tile_{t}.json")
        t_transform = time.process_time() - c0
        write_tile_index(sides, Path(d) / "cube.json")
        cube = open_cube(Path(d) / "cube.json")
        nky, nkx, ny, nx = cube.shape
        y0 = ny // 2 - a.rows // 2
        gaussian_subtraction_fast(np.ones((2, nky, nkx), np.float32), cube.ky_cps, cube.kx_cps)
        buf = np.empty(nky * nkx * a.rows * nx, dtype=np.float32)
        buf[:] = 0  # touched once: the workflow reuses its block buffer the same way
        t_floor, block = cpu(lambda: cube.rows(y0, y0 + a.rows, out=buf))
        t_max, _ = cpu(lambda: block.reshape(nky * nkx, -1).max(axis=0))
        spec = np.moveaxis(block.reshape(nky, nkx, -1), 2, 0)
        npix = spec.shape[0]
        t_np, ref = cpu(lambda: gaussian_subtraction(spec, cube.ky_cps, cube.kx_cps, 4))
        t_nb, fast = cpu(lambda: gaussian_subtraction_fast(spec, cube.ky_cps, cube.kx_cps, 4))

        def canon(p):
            return np.where(p.kx < 1e-12, np.abs(p.ky), p.ky)

        ok = np.isclose(canon(ref), canon(fast), rtol=1e-4, atol=1e-7).all(1)
        for f in ("kx", "amplitude", "sigma", "energy_fraction"):
            ok &= np.isclose(getattr(ref, f), getattr(fast, f), rtol=1e-4, atol=1e-7).all(1)
    scale = ny * nx / npix
    print(f"# Gaussian subtraction, 4 peaks, {nky} x {nkx} voices, {npix} pixels of "
          f"{Path(a.image).name} ({ny} x {nx}); CPU seconds, 1 thread")
    print(f"transform of the whole section (4 tiles, to disk): {t_transform:.2f} s")
    for name, t in (("numpy gaussian_subtraction", t_np), ("numba gaussian_subtraction_fast",
                                                           t_nb),
                    ("floor: read the block + max over voices", t_floor + t_max)):
        print(f"{name}: {1e6 * t / npix:.2f} us/pixel, whole section {t * scale:.2f} s = "
              f"{t * scale / t_transform:.2f}x the transform")
    print(f"numba / numpy speed-up {t_np / t_nb:.1f}x; pixels whose peaks agree: "
          f"{ok.mean():.5f} ({(~ok).sum()} of {npix} differ: near-ties of the width search)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
