"""The discrete orthonormal S-transform (DOST; Stockwell 2007, Wang & Orchard 2009), 1D and 2D.

Section 3.6 asks for "an analog of a fast transform" to the S-transform, whose full cube is
``(Ny Nx)^2``-redundant.  The DOST is that analogue: ``N`` coefficients for ``N`` samples, an
orthonormal basis (so the inverse is the adjoint and Parseval holds), computed in
``O(N log N)`` by one FFT and one short inverse FFT per frequency band (Wang & Orchard's fast
algorithm).

Definition used here (1D, ``N`` samples).  The DFT indices are partitioned into contiguous
*bands* (:func:`dyadic_bands`): ``{0}``, then ``[2^(p-1), 2^p)`` for ``p = 1, 2, ...`` below
the Nyquist index, ``{N/2}`` for even ``N`` and the mirrored negative bands.  With the unitary
DFT ``H_u[f] = N^(-1/2) sum_t h[t] exp(-2 pi i f t / N)``, band ``b`` (first index ``f_b``,
``beta_b`` indices) gives ``beta_b`` coefficients::

    C_b[tau] = beta_b^(-1/2) sum_{j=0}^{beta_b-1} H_u[f_b + j] exp(+2 pi i j tau / beta_b),

i.e. a unitary inverse FFT of length ``beta_b`` of the band.  The basis function of
``(b, tau)`` is a Dirichlet kernel in time centred at ``t = tau N / beta_b`` with carrier
``f_b``: coefficient ``tau`` of band ``b`` is the band's local spectrum at that time (the
S-transform's voice ``f`` at resolution ``beta_b`` in time and frequency).  Being the product
of two unitary maps, the transform is unitary.  The 2D DOST is the tensor product (separable;
Wang & Orchard 2009): rectangles ``band_y x band_x`` of the 2D DFT, each a unitary 2D inverse
FFT of size ``beta_y x beta_x``.

Local amplitude.  A plane wave ``a cos(2 pi k.x)`` at an integer DFT frequency lying in
band ``(b_y, b_x)`` has all its energy there and ``|C| = (a/2) sqrt(N / beta)`` per axis, so
:func:`dost2d_voices` scales by ``sqrt(beta_y beta_x / (Ny Nx))`` to give the S-transform's
local amplitude ``a/2`` and reads each pixel's local spectrum on the chapter's voice grid
(the coefficient of the band holding the voice, nearest in time): piecewise constant over a
band, which is the price of non-redundancy.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.fft as sfft

__all__ = [
    "Bands",
    "dost1d",
    "dost2d",
    "dost2d_voices",
    "dost_basis",
    "dyadic_bands",
    "idost1d",
    "idost2d",
]


@dataclass(frozen=True)
class Bands:
    """A partition of the ``n`` DFT indices (in ``fftfreq`` order) into contiguous bands.

    ``start[b]`` (signed first index), ``width[b]`` (``beta_b``), ``offset[b]`` (position of the
    band's first coefficient in the coefficient vector); ``order`` maps coefficient-vector
    positions to DFT positions (``H[order]`` is the spectrum laid out band after band).
    """

    n: int
    start: np.ndarray
    width: np.ndarray
    offset: np.ndarray
    order: np.ndarray

    def band_of(self, k: np.ndarray) -> np.ndarray:
        """Band index of each signed or modular DFT index ``k`` (any integer array)."""
        pos = np.asarray(k) % self.n
        inv = np.empty(self.n, dtype=np.int64)
        inv[self.order] = np.repeat(np.arange(self.start.size), self.width)
        return inv[pos]

    def centre(self) -> np.ndarray:
        """Band centre frequencies, cycles/sample (signed)."""
        return (self.start + (self.width - 1) / 2) / self.n


@lru_cache(maxsize=64)
def dyadic_bands(n: int) -> Bands:
    """Stockwell's dyadic partition for ``n`` samples (any ``n >= 1``; exact octaves for 2^m).

    Bands in coefficient order: ``{0}``, the positive octaves ``[1, 2), [2, 4), ...`` clipped
    below the Nyquist index, ``{n/2}`` if ``n`` is even, then the negative octaves from the
    highest to ``{-1}``.
    """
    if n < 1:
        raise ValueError(f"n must be >= 1, got {n}")
    top = (n - 1) // 2  # highest positive index strictly below Nyquist
    pos = []
    lo = 1
    while lo <= top:
        hi = min(2 * lo, top + 1)
        pos.append((lo, hi - lo))
        lo = hi
    bands = [(0, 1), *pos]
    if n % 2 == 0 and n > 1:
        bands.append((n // 2, 1))
    bands += [(-(s + w - 1), w) for s, w in reversed(pos)]
    start = np.array([s for s, _ in bands], dtype=np.int64)
    width = np.array([w for _, w in bands], dtype=np.int64)
    offset = np.concatenate([[0], np.cumsum(width)[:-1]]).astype(np.int64)
    order = np.concatenate([(s + np.arange(w)) % n for s, w in bands]).astype(np.int64)
    if width.sum() != n or np.unique(order).size != n:  # a partition, or the basis is not one
        raise AssertionError(f"band partition of {n} is not a partition")
    return Bands(n=n, start=start, width=width, offset=offset, order=order)


def _band_ffts(x: np.ndarray, bands: Bands, inverse: bool) -> np.ndarray:
    """Unitary (inverse) FFT of length ``beta_b`` on every band, along axis 0 of ``x``.

    Bands of equal width are done in one batched call (an octave partition has few distinct
    widths), so the cost is ``O(N log N)`` with O(log N) calls.
    """
    out = np.empty_like(x)
    fn = sfft.fft if inverse else sfft.ifft
    for w in np.unique(bands.width):
        sel = np.flatnonzero(bands.width == w)
        idx = (bands.offset[sel][:, None] + np.arange(w)[None, :]).ravel()
        blk = x[idx].reshape(sel.size, w, *x.shape[1:])
        out[idx] = fn(blk, axis=1, norm="ortho").reshape(sel.size * w, *x.shape[1:])
    return out


def dost1d(h: np.ndarray, axis: int = 0) -> np.ndarray:
    """1D DOST along ``axis`` (per trace for ``axis=0`` of a section): same shape, complex.

    Along ``axis`` the coefficients are laid out band after band (:func:`dyadic_bands`).
    """
    x = np.moveaxis(np.asarray(h), axis, 0)
    b = dyadic_bands(x.shape[0])
    spec = sfft.fft(x, axis=0, norm="ortho")[b.order]
    return np.moveaxis(_band_ffts(spec, b, inverse=False), 0, axis)


def idost1d(c: np.ndarray, axis: int = 0, real: bool = True) -> np.ndarray:
    """Exact inverse of :func:`dost1d` (the adjoint; ``real`` keeps the real part)."""
    x = np.moveaxis(np.asarray(c, dtype=complex), axis, 0)
    b = dyadic_bands(x.shape[0])
    spec = np.empty_like(x)
    spec[b.order] = _band_ffts(x, b, inverse=True)
    out = sfft.ifft(spec, axis=0, norm="ortho")
    out = np.moveaxis(out, 0, axis)
    return out.real if real else out


def dost2d(image: np.ndarray) -> np.ndarray:
    """2D DOST (separable, Wang & Orchard 2009): ``(Ny, Nx)`` complex coefficients, band
    rectangles ``band_y x band_x`` laid out as in :func:`dost1d` along each axis."""
    return dost1d(dost1d(np.asarray(image, dtype=float), axis=0), axis=1)


def idost2d(coef: np.ndarray, real: bool = True) -> np.ndarray:
    """Exact inverse of :func:`dost2d`."""
    return idost1d(idost1d(coef, axis=1, real=False), axis=0, real=real)


def dost_basis(n: int) -> np.ndarray:
    """The 1D DOST as an ``(n, n)`` matrix ``B`` with ``dost1d(h) = B @ h`` (for tests)."""
    return dost1d(np.eye(n), axis=0)


def _time_index(n: int, width: np.ndarray) -> np.ndarray:
    """Coefficient ``tau`` nearest each sample ``t`` for bands of ``width`` beta: ``(nb, n)``.

    The basis function ``tau`` is centred at ``t = tau n / beta`` (periodic)."""
    t = np.arange(n)
    return np.rint(t[None, :] * width[:, None] / n).astype(np.int64) % width[:, None]


def dost2d_voices(image: np.ndarray, ky: Sequence[int], kx: Sequence[int]) -> np.ndarray:
    """Local amplitude spectra from the 2D DOST on the chapter's voice grid.

    For voice ``(ky, kx)`` (integer DFT indices) and pixel ``(y, x)``: the coefficient of the
    band rectangle holding the voice, at the time positions nearest ``(y, x)``, scaled by
    ``sqrt(beta_y beta_x / (Ny Nx))`` (a plane wave ``a cos`` in that band reads ``a/2``, as in
    the S-transform).  Shape ``(len(ky), len(kx), Ny, Nx)`` float32.  The ``Ny Nx`` complex
    coefficients are the representation; this expansion is for the peak picker only.
    """
    img = np.asarray(image, dtype=float)
    ny, nx = img.shape
    c = dost2d(img)
    by, bx = dyadic_bands(ny), dyadic_bands(nx)
    iy, ix = by.band_of(np.asarray(ky)), bx.band_of(np.asarray(kx))
    ty = _time_index(ny, by.width[iy]) + by.offset[iy][:, None]  # (nky, Ny) coefficient rows
    tx = _time_index(nx, bx.width[ix]) + bx.offset[ix][:, None]  # (nkx, Nx)
    scale = np.sqrt(np.outer(by.width[iy], bx.width[ix]) / (ny * nx))
    amp = np.abs(c[ty[:, None, :, None], tx[None, :, None, :]])  # (nky, nkx, Ny, Nx)
    return (amp * scale[:, :, None, None]).astype(np.float32)
