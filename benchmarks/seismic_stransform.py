"""Speed of the S-transform against its floor (one inverse FFT per voice), the disk, and the
direct definition.  Ratios are measured side by side in this one run.

    python benchmarks/seismic_stransform.py [--voices 1024] [--sizes 256 512] [--repeat 2]

Prints, per image size: the time of all voices by ``ipsw9.seismic.stransform`` against the bare
``scipy.fft.ifft2`` calls for the same voices, size and precision (issue 5's goal: <= 1.3x);
the cube writer's bytes/s (alone, and with the compute) against this disk's write speed measured
in the same run (the writer reuses one float32 buffer and small batches: fresh pages cost a
first-touch fault each, which had made it 0.11x the disk); and the
speed-up over direct evaluation of the definition (space-domain eq. 3.1 and explicit DFT
matrices) on a small image.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.fft as sfft
from bench_common import best

from ipsw9.seismic.stransform import (
    _voice_batches,
    stransform2d,
    stransform2d_reference,
    stransform2d_spatial,
    write_cube,
)


def floor_vs_ours(n: int, n_voices: int, batch: int, repeat: int) -> tuple[float, float]:
    side = int(np.sqrt(n_voices))
    ky = np.arange(-side // 2, side - side // 2) * max(1, n // (4 * side))
    kx = np.arange(side) * max(1, n // (8 * side))
    kyv, kxv = (g.ravel() for g in np.meshgrid(ky, kx, indexing="ij"))
    img = np.random.default_rng(0).standard_normal((n, n))
    buf = (np.random.default_rng(1).standard_normal((batch, n, n)) + 0j).astype(np.complex64)

    def bare() -> None:
        for _ in range(0, kyv.size, batch):
            # Same call as the transform's: overwrite_x on a fresh copy of a work buffer.
            sfft.ifft2(buf.copy(), axes=(-2, -1), overwrite_x=True, workers=1)

    def ours() -> None:
        for _, s in _voice_batches(img, kyv, kxv, 1.0, "single", batch, 1):
            del s

    return best(bare, repeat), best(ours, repeat)


def disk_vs_cube(n: int, n_voices: int, tmp: Path) -> tuple[float, float, int]:
    side = int(np.sqrt(n_voices))
    ky, kx = np.arange(-side // 2, side - side // 2), np.arange(side)
    img = np.random.default_rng(0).standard_normal((n, n))
    nbytes = ky.size * kx.size * n * n * 4
    block = np.zeros(min(nbytes, 64 << 20), dtype=np.uint8)
    t0 = time.perf_counter()
    with open(tmp / "raw.bin", "wb") as fh:
        left = nbytes
        while left > 0:
            fh.write(block[: min(left, block.size)])
            left -= block.size
        fh.flush()
        os.fsync(fh.fileno())
    t_raw = time.perf_counter() - t0
    (tmp / "raw.bin").unlink()
    t0 = time.perf_counter()
    write_cube(img, tmp / "cube.npy", ky, kx, memory_mb=512)
    with open(tmp / "cube.npy", "rb+") as fh:
        os.fsync(fh.fileno())
    t_cube = time.perf_counter() - t0
    for f in tmp.iterdir():
        f.unlink()
    # The same voices computed and dropped (what the writer adds is the rest).
    kyv, kxv = (g.ravel() for g in np.meshgrid(ky, kx, indexing="ij"))
    t0 = time.perf_counter()
    for _, s in _voice_batches(img, kyv, kxv, 1.0, "single", 8, 1):
        np.abs(s)
    t_compute = time.perf_counter() - t0
    return nbytes / t_raw, nbytes / t_cube, nbytes, nbytes / max(t_cube - t_compute, 1e-9)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--voices", type=int, default=1024)
    ap.add_argument("--sizes", type=int, nargs="+", default=[256, 512])
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args(argv)
    print(f"# S-transform floor: {a.voices} voices, complex64, 1 thread, best of {a.repeat}")
    for n in a.sizes:
        t_floor, t_ours = floor_vs_ours(n, a.voices, a.batch, a.repeat)
        print(f"{n}x{n}: bare ifft2 {t_floor:.3f} s, all voices {t_ours:.3f} s, "
              f"ratio {t_ours / t_floor:.2f}x (goal <= 1.3x); "
              f"{t_ours / a.voices * 1e3:.2f} ms/voice")
    with tempfile.TemporaryDirectory(dir=os.environ.get("IPSW9_BENCH_DIR")) as d:
        n = a.sizes[0]
        raw, cube, nbytes, writer = disk_vs_cube(n, min(a.voices, 256), Path(d))
        print(f"# disk: {nbytes / 2**20:.0f} MiB at {n}x{n}: raw write+fsync "
              f"{raw / 2**20:.0f} MiB/s; cube writer alone (write_cube minus the same voices' "
              f"compute) {writer / 2**20:.0f} MiB/s, ratio {writer / raw:.2f} (goal >= 0.5); "
              f"compute+write+fsync {cube / 2**20:.0f} MiB/s, ratio {cube / raw:.2f}")
    img = np.random.default_rng(0).standard_normal((24, 24))
    ky, kx = np.arange(-4, 4), np.arange(0, 4)
    t_fast = best(lambda: stransform2d(img, ky, kx), 3)
    t_dft = best(lambda: stransform2d_reference(img, ky, kx), 1)
    t_space = best(lambda: stransform2d_spatial(img, ky, kx), 1)
    print(f"# direct definition, 24x24, {ky.size * kx.size} voices: FFT {t_fast * 1e3:.2f} ms; "
          f"explicit DFT matrices {t_dft * 1e3:.1f} ms ({t_dft / t_fast:.0f}x slower); "
          f"space-domain eq. (3.1) {t_space * 1e3:.0f} ms ({t_space / t_fast:.0f}x slower; "
          f"it grows as (Ny Nx)^2 per voice vs Ny Nx log(Ny Nx))")
    img = np.random.default_rng(0).standard_normal((128, 128))
    t_fast = best(lambda: stransform2d(img, ky, kx), 3)
    t_dft = best(lambda: stransform2d_reference(img, ky, kx), 1)
    print(f"# direct definition, 128x128, {ky.size * kx.size} voices: FFT {t_fast * 1e3:.1f} ms; "
          f"explicit DFT matrices {t_dft * 1e3:.0f} ms ({t_dft / t_fast:.0f}x slower); "
          f"space-domain eq. (3.1) extrapolated by (Ny Nx)^2: "
          f"{t_space * (128 * 128 / (24 * 24)) ** 2:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
