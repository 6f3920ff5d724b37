"""Alternatives to the S-transform named in sections 3.5-3.6, each on the chapter's voice grid.

Every transform here maps a section ``h[y, x]`` ``(Ny, Nx)`` and voices given by integer DFT
indices ``(ky, kx)`` (as :func:`~ipsw9.seismic.stransform.voice_grid` makes them) to a cube of
local amplitudes ``(len(ky), len(kx), Ny, Nx)`` normalised like the S-transform: a plane wave
``a cos(2 pi nu.x + phi)`` at voice ``nu`` reads ``a/2`` there.  So each cube goes through the
same peak picker and layer detector as the S-transform's.

* :func:`gabor2d` - section 3.5's "localised Fourier" / section 3.6's "Gabor transform": a
  short-time Fourier transform with one *fixed* Gaussian window for every voice, standard
  deviation ``sigma_f`` cycles/sample in wavenumber (``1 / (2 pi sigma_f)`` samples in space).
  The S-transform is the same formula with ``sigma_f = |nu| / (2 pi gamma)`` growing with the
  voice.
* :func:`morlet2d` - an oriented 2D Morlet continuous wavelet transform (Antoine & Murenzi's
  anisotropic Morlet, with its admissibility correction): for the voice ``nu`` the wavelet's
  spectrum is a Gaussian centred at ``nu`` of standard deviation ``|nu| / (2 pi gamma)`` along
  ``nu`` and ``epsilon`` times that across it, minus the correction that makes it vanish at
  ``f = 0``.  Scale ``|nu|`` and orientation ``atan2(ky, kx)`` come from the voice, so its own
  (scale, angle) grid *is* the voice grid.  Written with FFTs here (a few lines of numpy):
  PyWavelets' ``cwt`` is 1D only; kymatio (not installed, last release 2022) builds 2D Morlet
  filters for its scattering networks but offers no CWT evaluated on a given set of
  wavevectors.
* :func:`local_amplitude_cube` - every transform of the comparison by name: the S-transform
  (:func:`~ipsw9.seismic.stransform.stransform2d`), its band-limited voices
  (:func:`~ipsw9.seismic.sparse.sparse_stransform2d`), the DOST
  (:func:`~ipsw9.seismic.dost.dost2d_voices`), Gabor and Morlet.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import scipy.fft as sfft

from ipsw9.seismic.dost import dost2d_voices
from ipsw9.seismic.stransform import stransform2d

__all__ = [
    "TRANSFORMS",
    "gabor2d",
    "gabor_window",
    "local_amplitude_cube",
    "morlet2d",
    "morlet_filter",
    "representation_values",
]

#: Names of the transforms compared (rows of transform_comparison.parquet).
TRANSFORMS = ("stransform", "band_limited", "dost", "gabor", "morlet")


def _freq_grids(ny: int, nx: int) -> tuple[np.ndarray, np.ndarray]:
    return sfft.fftfreq(ny)[:, None], sfft.fftfreq(nx)[None, :]


def _wrap(d: np.ndarray) -> np.ndarray:
    """Periodic frequency difference in ``[-0.5, 0.5)`` cycles/sample."""
    return (d + 0.5) % 1.0 - 0.5


def gabor_window(shape: Sequence[int], ky: int, kx: int, sigma_f: float) -> np.ndarray:
    """Gabor filter of voice ``(ky, kx)``: ``exp(-|f - nu|^2 / (2 sigma_f^2))`` on the DFT grid
    (periodic distance), shape ``shape``; peak 1 at ``nu``."""
    ny, nx = (int(v) for v in shape)
    fy, fx = _freq_grids(ny, nx)
    dy, dx = _wrap(fy - ky / ny), _wrap(fx - kx / nx)
    return np.exp(-(dy**2 + dx**2) / (2 * sigma_f**2))


def morlet_filter(shape: Sequence[int], ky: int, kx: int, gamma: float = 1.0,
                  epsilon: float = 0.5) -> np.ndarray:
    """Oriented anisotropic Morlet of voice ``(ky, kx)`` in the wavenumber domain, peak 1.

    With ``u = nu/|nu|``, ``f_par = f.u``, ``f_perp = f x u`` and ``s = |nu| / (2 pi gamma)``:
    ``psi(f) = exp(-q(f - nu)/2) - exp(-q(nu)/2) exp(-q(f)/2)``,
    ``q(f) = f_par^2 / s^2 + f_perp^2 / (epsilon s)^2``; ``psi(0) = 0`` (admissible), divided by
    ``psi(nu)``.  ``epsilon < 1`` narrows it across ``nu``: longer along the wavefronts (the
    reflectors) than across them.  ``nu = 0``: the mean (a delta at ``f = 0``).
    """
    ny, nx = (int(v) for v in shape)
    fy, fx = _freq_grids(ny, nx)
    nuy, nux = ky / ny, kx / nx
    nu = float(np.hypot(nuy, nux))
    if nu == 0:
        return ((fy == 0) & (fx == 0)).astype(float)
    uy, ux = nuy / nu, nux / nu
    s = nu / (2 * np.pi * gamma)

    def q(gy: np.ndarray, gx: np.ndarray) -> np.ndarray:
        par = gy * uy + gx * ux
        perp = gx * uy - gy * ux
        return par**2 / s**2 + perp**2 / (epsilon * s) ** 2

    fyw, fxw = np.broadcast_arrays(fy, fx)
    corr = np.exp(-q(np.float64(nuy), np.float64(nux)) / 2)
    psi = np.exp(-q(_wrap(fyw - nuy), _wrap(fxw - nux)) / 2) - corr * np.exp(-q(fyw, fxw) / 2)
    return psi / (1.0 - corr * corr)


def _filter_bank(image: np.ndarray, ky: Sequence[int], kx: Sequence[int], make,
                 batch: int = 16) -> np.ndarray:
    """``|IDFT(H F_k)|`` for the filter ``F_k = make(ky, kx)`` of every voice: float32 cube
    ``(len(ky), len(kx), Ny, Nx)``, voices in batches (one inverse FFT each)."""
    img = np.asarray(image, dtype=float)
    ny, nx = img.shape
    spec = sfft.fft2(img)
    voices = [(int(a), int(b)) for a in ky for b in kx]
    out = np.empty((len(voices), ny, nx), dtype=np.float32)
    for s0 in range(0, len(voices), batch):
        vs = voices[s0: s0 + batch]
        filt = np.stack([make(a, b) for a, b in vs])  # one filter per voice
        out[s0: s0 + len(vs)] = np.abs(sfft.ifft2(spec[None] * filt, axes=(-2, -1)))
    return out.reshape(len(ky), len(kx), ny, nx)


def gabor2d(image: np.ndarray, ky: Sequence[int], kx: Sequence[int],
            sigma_f: float) -> np.ndarray:
    """2D Gabor (STFT with a fixed Gaussian window of ``sigma_f`` cycles/sample) on the voice
    grid: local amplitudes ``(len(ky), len(kx), Ny, Nx)`` float32."""
    if sigma_f <= 0:
        raise ValueError(f"sigma_f must be > 0, got {sigma_f}")
    shape = np.shape(image)
    return _filter_bank(image, ky, kx, lambda a, b: gabor_window(shape, a, b, sigma_f))


def morlet2d(image: np.ndarray, ky: Sequence[int], kx: Sequence[int], gamma: float = 1.0,
             epsilon: float = 0.5) -> np.ndarray:
    """Oriented 2D Morlet CWT (:func:`morlet_filter`) on the voice grid: local amplitudes
    ``(len(ky), len(kx), Ny, Nx)`` float32."""
    if epsilon <= 0:
        raise ValueError(f"epsilon must be > 0, got {epsilon}")
    shape = np.shape(image)
    return _filter_bank(image, ky, kx, lambda a, b: morlet_filter(shape, a, b, gamma, epsilon))


def local_amplitude_cube(name: str, image: np.ndarray, ky: Sequence[int], kx: Sequence[int],
                         *, gamma: float, params: Mapping[str, Any]) -> np.ndarray:
    """Local amplitude cube ``(len(ky), len(kx), Ny, Nx)`` float32 of transform ``name``.

    ``params`` (the schema's ``seismic.transforms`` values, ``n_sd`` from ``seismic.sparse``):
    ``gabor_sigma_f`` (cycles/sample), ``morlet_epsilon``, ``n_sd`` (band-limited voices'
    support in standard deviations).
    """
    p = params
    if name == "stransform":
        return np.abs(stransform2d(image, ky, kx, gamma, precision="single"))
    if name == "band_limited":
        from ipsw9.seismic.sparse import sparse_stransform2d  # (numba: where it is run only)

        return sparse_stransform2d(image, ky, kx, gamma, n_sd=p["n_sd"])
    if name == "dost":
        return dost2d_voices(image, ky, kx)
    if name == "gabor":
        return gabor2d(image, ky, kx, p["gabor_sigma_f"])
    if name == "morlet":
        return morlet2d(image, ky, kx, gamma, p["morlet_epsilon"])
    raise ValueError(f"unknown transform {name!r}; use one of {TRANSFORMS}")


def representation_values(name: str, shape: Sequence[int], ky: Sequence[int],
                          kx: Sequence[int], *, gamma: float = 1.0, n_sd: float = 5.0) -> int:
    """Complex values each transform needs to represent the section on this voice grid.

    Full cube (S-transform, Gabor, Morlet): ``nky nkx Ny Nx``; band-limited voices: the sum of
    the voices' coarse grids (:func:`~ipsw9.seismic.sparse.coarse_size`); DOST: ``Ny Nx``
    (all voices at once: the basis is complete).
    """
    from ipsw9.seismic.sparse import coarse_size

    ny, nx = (int(v) for v in shape)
    if name in ("stransform", "gabor", "morlet"):
        return len(ky) * len(kx) * ny * nx
    if name == "dost":
        return ny * nx
    if name == "band_limited":
        tot = 0
        for a in ky:
            for b in kx:  # a few hundred voices: sizes only
                nu = float(np.hypot(a / ny, b / nx))
                tot += coarse_size(ny, nu, gamma, n_sd) * coarse_size(nx, nu, gamma, n_sd)
        return tot
    raise ValueError(f"unknown transform {name!r}; use one of {TRANSFORMS}")
