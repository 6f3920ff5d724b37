"""The section's S-transform denoisers (issue 16) by stacks of tiles against tile by tile.

    python benchmarks/seismic_denoise.py [--rows 160] [--cols 320] [--image F3.npy]

On a crop of the F3 inline 362 (default: its first 160 rows and 320 traces; ``--rows 0`` for
the whole section) with the denoise config's defaults (32 x 32 tiles at half overlap, every DFT
index of a tile a voice), side by side in this run, CPU seconds (``time.process_time``):

* ``tile by tile``: each S-transform denoiser on its own, one tile per call of
  :func:`~ipsw9.seismic.denoise.denoise_tiled` (``batch=1``): the calls the code made before
  stacks (a transform call per voice row per tile, for each denoiser), through today's code;
* ``stacks``: :func:`~ipsw9.seismic.denoise.denoise_section`'s path, 30 tiles of 32 x 32 per
  call (a row of voices near 8 MB; 120 until 2026-12-24's second round, which measured 30 as
  10% faster and half the memory) and both denoisers on one transform of each tile (their
  reductions side by side).  The workflow splits the windows over ``transform.n_tiles`` jobs
  (``denoise_tile_seismic``) and blends them in one (the same bytes).

The two give the same bits (checked here, and in tests/seismic/test_denoise.py); the ratio is
the speed-up.  Settings: the calibrated values of a default run (retained peaks width 2.0,
lambda 3.0; soft threshold lambda 1.5; n_peaks 3; 41 x 9 peak voices).

Measured on the 2-core development machine (2026-12-24): this script's default crop
(160 x 320), 40.1 CPU s tile by tile against 13.4 s by stacks, 2.99x, the same bits.  The
whole F3 section, old and new code (one process beside other work): 300.2 CPU s tile by tile
(the code before stacks), 138 s with stacks of one denoiser at a time, 101 s with both on one
transform: 3.0x, the same bytes (all five methods' sections bit for bit).  Where the rest
goes (pyinstrument, a 192 x 384 crop): the transform's per-voice gathers and inverse FFTs
~45%, the numpy Gaussian subtraction of the retained-peaks denoiser ~30% (kept: the compiled
kernel agrees only to float32 rounding), the reductions the rest.
"""

from __future__ import annotations

import argparse
import time
from functools import partial
from pathlib import Path

import numpy as np

from ipsw9.seismic.denoise import denoise_section, denoise_tiled, denoise_variants, noise_sigma

F3 = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "seismic" / \
    "f3_inline362" / "f3_inline362.npy"
CHOSEN = {"st_peaks": {"width": 2.0, "lambda": 3.0}, "st_threshold": {"lambda": 1.5}}
OPTS = {"gamma": 1.0, "voices": {"ky_max": 0.25, "n_ky": 41, "kx_max": 0.1, "n_kx": 9},
        "n_peaks": 3}


def tile_by_tile(img: np.ndarray, tile: int) -> np.ndarray:
    """Each denoiser alone, one tile per call (the path before stacks)."""
    sigma = noise_sigma(img)
    out = []
    for m, setting in CHOSEN.items():
        only = {k: [v] for k, v in setting.items()}
        one = partial(lambda t, m, only: denoise_variants(m, t, sigma, only, **OPTS)[0][0],
                      m=m, only=only)
        out.append(denoise_tiled(img, one, tile, batch=1))
    return np.stack(out).astype(np.float32)


def stacked(img: np.ndarray, tile: int) -> np.ndarray:
    return denoise_section(img, CHOSEN, tile=tile, methods=tuple(CHOSEN), **OPTS)[0]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--image", default=str(F3))
    ap.add_argument("--rows", type=int, default=160, help="0: every row")
    ap.add_argument("--cols", type=int, default=320, help="0: every trace")
    ap.add_argument("--tile", type=int, default=32)
    a = ap.parse_args(argv)
    img = np.load(a.image).astype(float)
    img = img[: a.rows or None, : a.cols or None]
    times, outs = {}, {}
    for name, fn in (("tile by tile", tile_by_tile), ("stacks", stacked)):
        c0 = time.process_time()
        outs[name] = fn(img, a.tile)
        times[name] = time.process_time() - c0
    same = all(np.array_equal(x, y) for x, y in zip(outs["tile by tile"], outs["stacks"]))
    print(f"# S-transform denoisers on {img.shape[0]} x {img.shape[1]}, {a.tile} x {a.tile} "
          "tiles, CPU s")
    print("| path | CPU s | x stacks |")
    print("| --- | --- | --- |")
    for name, t in times.items():
        print(f"| {name} | {t:.1f} | {t / times['stacks']:.2f} |")
    print(f"\nsame bits: {same}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
