"""The chapter's issue 3 (section 3.6): a non-redundant S-transform by band-limited voices.

Each voice ``S[k; y, x]`` of the definition (see :mod:`ipsw9.seismic.stransform`) is the inverse
DFT of ``H(p + k) G_k(p)``, whose window ``G_k`` has standard deviation ``|nu| / (2 pi gamma)``
cycles/sample: the voice is band-limited to ``|f| <= c |nu| / (2 pi gamma)`` (``c`` standard
deviations).  It is therefore exactly representable (to ``exp(-c^2/2)``) on a coarse grid of
``M >= 2 c |nu| N / (2 pi gamma)`` samples per axis, computed by one inverse FFT of that small
size: low voices cost almost nothing.  Sampling the voice on its own coarse grid is the
"sparse subset of the transform" of section 3.6; the samples are then interpolated (linearly,
periodically) onto the common pixel grid so every pixel's spectrum is on the same wavevectors.

The total number of coarse samples is far below the ``(Ny Nx)^2``-type redundancy of the full
cube (section 3.6's "100 million data points" for 100 x 100); :func:`redundancy` reports it.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np
import scipy.fft as sfft

from ipsw9.seismic.stransform import window

__all__ = ["coarse_size", "interpolation_matrix", "redundancy", "sparse_stransform2d"]


def coarse_size(n: int, nu: float, gamma: float = 1.0, n_sd: float = 5.0) -> int:
    """Samples on one axis of length ``n`` that hold a voice of ``|nu|`` (cycles/sample)."""
    if nu == 0:
        return 1
    m = int(np.ceil(2 * n_sd * nu * n / (2 * np.pi * gamma))) + 1
    return int(min(n, sfft.next_fast_len(max(m, 2))))


@lru_cache(maxsize=256)
def interpolation_matrix(n: int, m: int) -> np.ndarray:
    """(n, m) periodic linear interpolation from ``m`` samples at ``j n/m`` to ``0..n-1``."""
    pos = np.arange(n) * m / n
    i0 = np.floor(pos).astype(int)
    frac = pos - i0
    w = np.zeros((n, m))
    w[np.arange(n), i0 % m] += 1 - frac
    w[np.arange(n), (i0 + 1) % m] += frac
    return w


def _coarse_voice(spec: np.ndarray, a: int, b: int, gamma: float, n_sd: float) -> np.ndarray:
    """One voice on its coarse grid: shape (My, Mx), complex."""
    ny, nx = spec.shape
    nu2 = (a / ny) ** 2 + (b / nx) ** 2
    nu = float(np.sqrt(nu2))
    my, mx = coarse_size(ny, nu, gamma, n_sd), coarse_size(nx, nu, gamma, n_sd)
    # Signed frequencies kept, in FFT order of the small grid.
    py = sfft.fftfreq(my, 1.0 / my).astype(int)
    px = sfft.fftfreq(mx, 1.0 / mx).astype(int)
    gy = window(ny, nu2, gamma)[py % ny]
    gx = window(nx, nu2, gamma)[px % nx]
    block = spec[np.ix_((py + a) % ny, (px + b) % nx)] * gy[:, None] * gx[None, :]
    return sfft.ifft2(block) * (my * mx) / (ny * nx)


def sparse_stransform2d(image: np.ndarray, ky: Sequence[int], kx: Sequence[int],
                        gamma: float = 1.0, *, n_sd: float = 5.0, interpolate: bool = True
                        ) -> np.ndarray | list[list[np.ndarray]]:
    """Band-limited S-transform: each voice on its own coarse grid, optionally interpolated.

    Returns, if ``interpolate``, the amplitude ``|S|`` on the full grid, shape
    ``(len(ky), len(kx), Ny, Nx)`` (comparable with :func:`stransform2d`); otherwise the
    complex coarse voices as nested lists (the non-redundant representation).
    """
    img = np.asarray(image, dtype=float)
    ny, nx = img.shape
    spec = sfft.fft2(img)
    coarse = [[_coarse_voice(spec, int(a), int(b), gamma, n_sd) for b in kx] for a in ky]
    if not interpolate:
        return coarse
    out = np.empty((len(ky), len(kx), ny, nx), dtype=np.float32)
    for i, row in enumerate(coarse):
        for j, c in enumerate(row):  # one voice per iteration, each a pair of small matmuls
            wy = interpolation_matrix(ny, c.shape[0])
            wx = interpolation_matrix(nx, c.shape[1])
            out[i, j] = np.abs(wy @ c @ wx.T)
    return out


def redundancy(shape: Sequence[int], ky: Sequence[int], kx: Sequence[int], gamma: float = 1.0,
               n_sd: float = 5.0) -> dict[str, float]:
    """Complex samples stored by the full cube and by the band-limited voices, and their ratio."""
    ny, nx = (int(v) for v in shape)
    full = len(ky) * len(kx) * ny * nx
    sparse = 0
    for a in ky:
        for b in kx:
            nu = float(np.hypot(a / ny, b / nx))
            sparse += coarse_size(ny, nu, gamma, n_sd) * coarse_size(nx, nu, gamma, n_sd)
    return {"full_samples": float(full), "sparse_samples": float(sparse),
            "ratio": full / max(sparse, 1), "image_samples": float(ny * nx)}
