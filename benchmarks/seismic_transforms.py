"""Cost of the alternative transforms (issue 16) against the S-transform, side by side in one run.

    python benchmarks/seismic_transforms.py [--sizes 128 256] [--repeat 3]

Per image size, on the chapter's default voice grid (41 x 9 voices): the time of each transform's
local-amplitude cube (:func:`ipsw9.seismic.transforms.local_amplitude_cube`) and its ratio to the
S-transform's; the values each representation holds and their ratio; and the DOST's forward and
inverse time against one ``scipy.fft.fft2`` of the same image (its floor: the DOST is one FFT plus
short inverse FFTs per band).  Also the S-transform denoiser's exact inverse (every DFT index a
voice, streamed by ky rows) against one full-grid S-transform of the pipeline's voices.
"""

from __future__ import annotations

import argparse

import numpy as np
import scipy.fft as sfft
from bench_common import best

from ipsw9.config import default_config
from ipsw9.seismic.data import simulate_seismic
from ipsw9.seismic.denoise import st_inverse
from ipsw9.seismic.dost import dost2d, idost2d
from ipsw9.seismic.stransform import voice_grid
from ipsw9.seismic.transforms import TRANSFORMS, local_amplitude_cube, representation_values

_SEISMIC = default_config()["seismic"]
#: the default run's transform settings (the schema's defaults)
PARAMS = {**_SEISMIC["transforms"], "n_sd": _SEISMIC["sparse"]["n_sd"]}


def one_size(n: int, repeat: int) -> None:
    model = _SEISMIC["simulate"]
    img = simulate_seismic((n, n), seed=0, snr_db=model["snr_db"], n_units=model["n_units"],
                           wavelet_peak=model["wavelet_peak"]).image
    ky, kx = voice_grid(img.shape, 0.25, 41, 0.1, 9)
    print(f"\n{n} x {n} image, {len(ky)} x {len(kx)} voices")
    ref_t = ref_v = None
    for name in TRANSFORMS:
        t = best(lambda name=name: local_amplitude_cube(name, img, ky, kx, gamma=1.0,
                                                        params=PARAMS), repeat)
        v = representation_values(name, img.shape, ky, kx)
        ref_t, ref_v = (t, v) if ref_t is None else (ref_t, ref_v)
        print(f"  {name:13s} {t:8.3f} s  x{t / ref_t:6.2f} of the S-transform   "
              f"{v:>12,d} values  x{v / ref_v:.4f}")
    t_fft = best(lambda: sfft.fft2(img), 5 * repeat)
    c = dost2d(img)
    t_fwd = best(lambda: dost2d(img), 5 * repeat)
    t_inv = best(lambda: idost2d(c), 5 * repeat)
    print(f"  DOST forward {t_fwd * 1e3:.2f} ms = x{t_fwd / t_fft:.1f} one fft2, "
          f"inverse {t_inv * 1e3:.2f} ms = x{t_inv / t_fft:.1f}; "
          f"reconstruction error {np.abs(idost2d(c) - img).max():.1e}")
    if n <= 128:
        t_exact = best(lambda: st_inverse(img), 1)
        print(f"  S-transform exact inverse (all {n * (n // 2 + 1)} voices): {t_exact:.2f} s "
              f"= x{t_exact / ref_t:.1f} the {len(ky) * len(kx)}-voice cube")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes", type=int, nargs="+", default=[128, 256])
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    for n in a.sizes:
        one_size(n, a.repeat)


if __name__ == "__main__":
    main()
