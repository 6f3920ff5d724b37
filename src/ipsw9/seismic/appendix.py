"""The appendix's MATLAB ``pick`` / ``gaus1`` (section 3.9) ported literally, 1-based as printed.

:func:`ipsw9.seismic.peaks.pick_gaus1` is a corrected re-interpretation: it centres each removal
window on the peak it picked.  The printed code does not.  It finds the maximum at 1-based
indices ``(f0, k0)`` of an ``M x N`` matrix whose coordinate vectors are
``f = -NF_half:NF_half`` and ``k = -NK_half:NK_half`` (``NF_half = floor(M/2)``), so the entry
``(f0, k0)`` sits at coordinates ``(f0 - NF_half - 1, k0 - NK_half - 1)``; it then "transforms
the coordinates" by ``f_0 = f0 - NF_half`` in both branches of its ``if`` -- one grid step off
the peak on each axis -- and removes ``gaus1`` windows centred at ``(f_0, k_0)`` and at the
mirror ``(-f_0, -k_0)``:

    p11 = (f(m) - f0)^2 / M^2 + (k - k0)^2 / N^2,   p22 = (f(m) / M)^2 + (k / N)^2,
    gaus = exp(-2 pi^2 (p11 ./ (p22 + 1e-8)) / sig^2),
    sub_pmat = pix_mat - gaus_p .* pix_mat;  sub_pmat1 = sub_pmat - gaus_p1 .* sub_pmat.

Two things in the printed text need a reading, and this port takes the only one that runs:
``f0 = m; kO = n;`` is ``k0`` (an OCR "O" for "0": ``kpeak(ipeak) = k0`` needs it), and the
maximum search keeps the *last* ``(m, n)`` equal to ``pmax`` in its ``m``-outer, ``n``-inner
loop.  Everything else is as printed: index coordinates (not cycles/sample), ``M`` and ``N``
as the normalisers of each axis, ``sig = 1.5``.

The MATLAB works on the full wavenumber plane (it removes each peak's mirror).  The pipeline's
local spectra keep ``kx >= 0`` only (a real image's amplitude spectrum is point-symmetric), so
:func:`pick_gaus1_literal` first rebuilds the full plane, ``|S(-ky, -kx)| = |S(ky, kx)|``, then
applies the port with its index coordinates.  Vectorised over pixels; the picks loop.
"""

from __future__ import annotations

import time

import numpy as np

from ipsw9.seismic.peak_methods import method_row, planted_spectra
from ipsw9.seismic.peaks import PeakSet

__all__ = [
    "full_plane",
    "gaus1_literal",
    "pick_gaus1_literal",
    "pick_literal",
    "score_literal",
]


def gaus1_literal(f0: np.ndarray, k0: np.ndarray, M: int, N: int, k: np.ndarray, f: np.ndarray,
                  sig: float) -> np.ndarray:
    """``gaus1(f0, k0, M, N, k, f, sig)`` of the appendix for ``npix`` centres at once.

    ``f0, k0`` (npix,) centres in the index coordinates ``f`` (M,) and ``k`` (N,); returns
    (npix, M, N).
    """
    p11 = ((f[None, :, None] - f0[:, None, None]) ** 2 / M**2
           + (k[None, None, :] - k0[:, None, None]) ** 2 / N**2)
    p22 = (f[:, None] / M) ** 2 + (k[None, :] / N) ** 2
    return np.exp(-2 * np.pi**2 * (p11 / (p22[None] + 1.0e-8)) / sig**2)


def pick_literal(pix_mat: np.ndarray, npick: int, sig: float = 1.50
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The appendix's ``pick`` on full-plane matrices (npix, M, N), without its plotting.

    Returns ``fpeak, kpeak`` (npix, npick) 1-based indices as the MATLAB records them, the
    picked maxima ``pmax`` (npix, npick) and the final ``pix_mat`` (npix, M, N).
    """
    pix_mat = np.array(pix_mat, dtype=np.float64)
    npix, M, N = pix_mat.shape
    NF_half, NK_half = M // 2, N // 2
    f = np.arange(-NF_half, NF_half + 1, dtype=float)
    k = np.arange(-NK_half, NK_half + 1, dtype=float)
    if f.size != M or k.size != N:
        raise ValueError(f"the printed coordinates need odd sizes, got M = {M}, N = {N}")
    fpeak = np.zeros((npix, npick), dtype=np.int64)
    kpeak = np.zeros((npix, npick), dtype=np.int64)
    peaks = np.zeros((npix, npick))
    flat_last = M * N - 1
    for ipeak in range(npick):
        flat = pix_mat.reshape(npix, -1)
        # the m-outer, n-inner loop keeps the last (m, n) equal to pmax in row-major order
        pos = flat_last - flat[:, ::-1].argmax(axis=1)
        m0, n0 = np.divmod(pos, N)
        f0, k0 = m0 + 1, n0 + 1                      # 1-based, as in MATLAB
        pmax = flat[np.arange(npix), pos]
        fpeak[:, ipeak], kpeak[:, ipeak], peaks[:, ipeak] = f0, k0, pmax
        # "transform the coordinates": both branches of the printed if give f0 - NF_half
        f_0 = np.where(f0 >= NF_half, f0 - NF_half, -(NF_half - f0)).astype(float)
        k_0 = np.where(k0 >= NK_half, k0 - NK_half, -(NK_half - k0)).astype(float)
        gaus_p = gaus1_literal(f_0, k_0, M, N, k, f, sig)
        gaus_p1 = gaus1_literal(-f_0, -k_0, M, N, k, f, sig)
        sub_pmat = pix_mat - gaus_p * pix_mat
        pix_mat = sub_pmat - gaus_p1 * sub_pmat
    return fpeak, kpeak, peaks, pix_mat


def full_plane(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Half-plane spectra (npix, nky, nkx), ``kx[0] == 0`` and ``ky`` symmetric, on the full
    plane (npix, nky, 2 nkx - 1) with columns ``-kx[::-1] .. kx`` (``S(-k) = S(k)``)."""
    ky = np.asarray(ky, float)
    kx = np.asarray(kx, float)
    if kx[0] != 0 or not np.allclose(ky, -ky[::-1]):
        raise ValueError("need kx starting at 0 and a symmetric ky axis")
    s = np.asarray(spectra, dtype=np.float64)
    mirror = s[:, ::-1, :0:-1]                       # S(-ky, -kx) for kx > 0
    return (np.concatenate([mirror, s], axis=2), ky,
            np.concatenate([-kx[:0:-1], kx]))


def pick_gaus1_literal(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray,
                       n_peaks: int = 4, *, sig: float = 1.5) -> PeakSet:
    """The literal port on the pipeline's half-plane spectra, as a :class:`PeakSet`.

    Each pick's position is the recorded ``(fpeak, kpeak)`` on the full-plane grid, folded to
    ``kx >= 0``; amplitude the picked maximum; ``sigma`` and ``energy_fraction`` are not
    defined by the printed code and are NaN / 0.
    """
    full, fy, fx = full_plane(spectra, ky, kx)
    fpeak, kpeak, pmax, _ = pick_literal(full, n_peaks, sig)
    py, px = fy[fpeak - 1], fx[kpeak - 1]
    flip = px < 0
    py, px = np.where(flip, -py, py), np.where(flip, -px, px)
    return PeakSet(py, px, pmax, np.full(py.shape, np.nan), np.zeros(py.shape))


def score_literal(n_spectra: int, ky: np.ndarray, kx: np.ndarray, *, n_peaks: int,
                  gamma: float, seed: int, noise: float) -> dict[str, float]:
    """One ``PEAK_METHODS_SCHEMA`` row for ``pick_gaus1_literal`` on the same planted spectra
    as :func:`ipsw9.seismic.peak_methods.compare_methods` (same generator, seed and scoring)."""
    spec, kt, at = planted_spectra(n_spectra, ky, kx, gamma=gamma, seed=seed, noise=noise)
    t0 = time.perf_counter()
    found = pick_gaus1_literal(spec, ky, kx, n_peaks)
    dt = time.perf_counter() - t0
    return method_row("pick_gaus1_literal", found, kt, at, gamma=gamma, seconds=dt)
