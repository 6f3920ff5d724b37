"""Denoising from local spectra: section 3.2's final goal ("improve the signal to noise ratio").

The S-transform's exact inverse (section 3.3): ``sum_{y,x} S[k; y, x] = H[k]`` for every DFT
index ``k`` (see :mod:`ipsw9.seismic.stransform`), so any weighting ``M[k; y, x]`` of the cube
gives an image back, ``h_M = IDFT(sum_{y,x} M S)``; ``M = 1`` returns ``h`` to rounding.  This
needs *every* DFT index as a voice (all ``ky``, ``kx = 0..Nx/2``, the rest by Hermitian
symmetry): on a subset of voices (the pipeline's band-limited grid) the same sum recovers only
``H`` on those indices, i.e. the orthogonal projection of ``h`` onto their Fourier modes (see
:func:`st_inverse`; tested on a planted image that lies in that span).  The voices are streamed
one ``ky`` row at a time (never the whole cube), so memory is ``O(Nx Ny Nx)``.  Stacks of equal
images (a section's tiles, the experiment's sections) go through together: one transform call per
voice for the whole stack (:func:`~ipsw9.seismic.stransform.stransform_stack`), each image's
result the same bits as alone, and the two S-transform denoisers share each tile's transform
(``benchmarks/seismic_denoise.py``: 3x on F3).

Denoisers (each returns one image per value of its parameter grid, so a threshold can be
calibrated on separate seeds; :func:`denoise_variants`):

* ``st_peaks`` - the cube restricted to each pixel's retained peaks: the peaks picked by the
  chapter's Gaussian subtraction on the voice grid (:func:`~ipsw9.seismic.layers.local_peaks`),
  each kept if its height exceeds ``lambda`` times the noise level of ``|S|`` at its wavevector
  (:func:`st_noise_sd`), weighted by the Gaussian of its fitted width ``sigma_p`` (times
  ``width``) and its mirror, the weights summed and clipped to 1.
* ``st_threshold`` - the cube soft-thresholded voice by voice at ``lambda`` times the noise
  level of ``|S|`` there.
* ``fk_threshold`` - baseline: hard threshold of the 2D DFT (f-k spectrum) at ``lambda`` times
  the noise level ``sigma sqrt(Ny Nx)`` of a DFT coefficient.
* ``wavelet_soft`` - baseline: 2D orthogonal wavelet (PyWavelets, ``sym4``, periodised) soft
  threshold of the detail coefficients at ``lambda sigma``.
* ``curvelet_threshold`` - baseline, section 3.5's curvelets: the uniform discrete curvelet
  transform of the ``curvelets`` package (Nguyen & Chauris' UDCT; exact inverse), hard threshold
  of every band but the low-pass at ``lambda`` times the band's noise level (the classic
  curvelet denoiser; the levels measured on white noise through the same transform).

The noise level ``sigma`` is estimated from the data by every method alike (:func:`noise_sigma`,
Donoho's MAD of the finest diagonal wavelet coefficients).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.fft as sfft

from ipsw9.io import Column, TableSchema
from ipsw9.seismic.layers import local_peaks
from ipsw9.seismic.peaks import PeakSet, row_tiles
from ipsw9.seismic.stransform import _axis_window, stransform_stack, voice_grid

if TYPE_CHECKING:  # the section's tile jobs load no table library (CONTRIBUTING rule 11)
    import pandas as pd

__all__ = [
    "DENOISE_METHODS",
    "DENOISE_SCHEMA",
    "METHOD_LABELS",
    "blend_tiles",
    "calibrate",
    "curvelet_threshold",
    "denoise_experiment",
    "denoise_section",
    "denoise_tiled",
    "denoise_variants",
    "denoise_verdict",
    "denoised_tiles",
    "fk_threshold",
    "grid_settings",
    "lateral_correlation",
    "method_grids",
    "noise_sigma",
    "noisy_section",
    "peak_gaussians",
    "peak_weights",
    "section_st_tiles",
    "snr_db",
    "st_inverse",
    "st_masked_inverse",
    "st_noise_sd",
    "tile_corners",
    "tile_part",
    "wavelet_soft",
]

DENOISE_METHODS = ("st_peaks", "st_threshold", "fk_threshold", "wavelet_soft",
                   "curvelet_threshold")
BASELINES = ("fk_threshold", "wavelet_soft", "curvelet_threshold")

DENOISE_SCHEMA = TableSchema(
    columns=(
        Column("method", "str"),
        Column("snr_in_db", "float"),
        Column("n_seeds", "int", check=lambda v: v >= 2, check_doc=">= 2"),
        Column("gain_db", "float"),
        Column("gain_db_ci_low", "float"),
        Column("gain_db_ci_high", "float"),
        Column("diff_vs_best_baseline_db", "float"),
        Column("diff_vs_best_baseline_ci_low", "float"),
        Column("diff_vs_best_baseline_ci_high", "float"),
        Column("best_baseline", "str"),
        Column("parameter", "str"),
        Column("parameter_value", "float"),
        Column("n_calibration_seeds", "int", check=lambda v: v >= 1, check_doc=">= 1"),
    ),
    allow_extra=False,
    unique=("method", "snr_in_db"),
)


def snr_db(clean: np.ndarray, estimate: np.ndarray) -> float:
    """``10 log10(|clean|^2 / |estimate - clean|^2)`` in dB."""
    err = np.sum((np.asarray(estimate) - clean) ** 2)
    return float(10 * np.log10(np.sum(np.asarray(clean) ** 2) / max(err, 1e-300)))


def noise_sigma(image: np.ndarray) -> float:
    """White-noise standard deviation from the data: ``median |HH_1| / 0.6745`` of the finest
    diagonal ``sym4`` wavelet coefficients (Donoho & Johnstone 1994; the basis is orthonormal,
    so white noise keeps its variance there, and the seismic band lies well below it)."""
    import pywt

    _, (_, _, hh) = pywt.dwt2(np.asarray(image, dtype=float), "sym4", mode="periodization")
    return float(np.median(np.abs(hh)) / 0.6745)


def st_noise_sd(ky: np.ndarray, kx: np.ndarray, shape: Sequence[int], sigma: float,
                gamma: float = 1.0) -> np.ndarray:
    """Standard deviation of ``S[k; y, x]`` for white noise of ``sigma``, at voices ``(ky, kx)``
    (integer DFT indices, same shape arrays): ``sigma sqrt(sum_p G_k(p)^2 / (Ny Nx))``, with the
    transform's own window (about ``sigma |nu| / (2 sqrt(pi) gamma)`` when the window spans
    several bins)."""
    ny, nx = (int(v) for v in shape)
    ky, kx = np.broadcast_arrays(np.asarray(ky), np.asarray(kx))
    nu2 = ((ky / ny) ** 2 + (kx / nx) ** 2).ravel()
    out = np.empty(nu2.size)
    step = max(1, (1 << 21) // max(ny, nx))  # voices per chunk: windows of ~16 MB
    for v0 in range(0, nu2.size, step):  # every window of a chunk at once (was one per voice)
        v = nu2[v0: v0 + step]
        ey = np.sum(_axis_window(ny, v, gamma, np.float64) ** 2, axis=1)
        ex = np.sum(_axis_window(nx, v, gamma, np.float64) ** 2, axis=1)
        out[v0: v0 + step] = np.sqrt(ey * ex / (ny * nx))
    return sigma * out.reshape(ky.shape)


def _all_voices(shape: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Every DFT index on the half plane: ``ky`` signed (fftfreq order), ``kx = 0..Nx/2``."""
    ny, nx = (int(v) for v in shape)
    return (sfft.fftfreq(ny, 1.0 / ny).astype(np.int64),
            np.arange(nx // 2 + 1, dtype=np.int64))


def _hermitian_image(half: np.ndarray, ky: np.ndarray, kx: np.ndarray, ny: int, nx: int
                     ) -> np.ndarray:
    """Real image(s) from spectra known on voices ``(ky, kx >= 0)`` (``half``: ``(..., nky,
    nkx)``), zero elsewhere, completed by ``H[-k] = conj(H[k])``; the real part projects any
    non-Hermitian remainder (on ``kx = 0, Nx/2``) onto real images."""
    full = np.zeros((*half.shape[:-2], ny, nx), dtype=complex)
    rows = (ky % ny)[:, None]
    full[..., rows, (kx % nx)[None, :]] = half
    neg = kx[(kx > 0) & (2 * kx != nx)]
    sel = np.isin(kx, neg)
    full[..., ((-ky) % ny)[:, None], ((-neg) % nx)[None, :]] = np.conj(half[..., sel])
    return np.real(sfft.ifft2(full, axes=(-2, -1)))


def st_masked_inverse(image: np.ndarray, reduce: Callable[[int, np.ndarray, np.ndarray],
                      np.ndarray], gamma: float = 1.0, *, ky: np.ndarray | None = None,
                      kx: np.ndarray | None = None, workers: int = 1) -> np.ndarray:
    """``IDFT(sum_{y,x} M_v S)`` for ``V`` weightings at once, streamed one ``ky`` row at a time.

    ``reduce(ky, kx, S_row)`` gets one ``ky`` index, the ``kx`` indices and that row of the cube
    ``(nkx, Ny, Nx)`` (complex) and returns ``(V, nkx)``: for each weighting ``v`` the sum over
    pixels of the weighted (or thresholded: it may be nonlinear in ``S``) row.  Voices default to
    every DFT index (:func:`_all_voices`).  Returns ``(V, Ny, Nx)`` images.

    ``image`` may be a stack ``(..., Ny, Nx)`` of equal images (the tiles of
    :func:`denoise_tiled`), all transformed at once by
    :func:`~ipsw9.seismic.stransform.stransform_stack`: ``S_row`` is then ``(nkx, ..., Ny, Nx)``,
    ``reduce`` returns ``(V, nkx, ...)`` (each image's own sums) and the result is
    ``(V, ..., Ny, Nx)``, each image's the same as alone.
    """
    img = np.asarray(image, dtype=float)
    *lead, ny, nx = img.shape
    aky, akx = _all_voices((ny, nx))
    ky = aky if ky is None else np.asarray(ky, dtype=np.int64)
    kx = akx if kx is None else np.asarray(kx, dtype=np.int64)
    half = None
    for i, a in enumerate(ky):  # one row of voices at a time: the cube is never held
        s = stransform_stack(img, [int(a)], kx, gamma, workers=workers)[0]
        row = np.asarray(reduce(int(a), kx, s))  # (V, nkx, ...): sum over pixels = the inverse
        if half is None:
            half = np.zeros((row.shape[0], *lead, ky.size, kx.size), dtype=complex)
        half[..., i, :] = np.moveaxis(row, 1, -1)
    return _hermitian_image(half, ky, kx, ny, nx)


def st_inverse(image: np.ndarray, ky: np.ndarray | None = None, kx: np.ndarray | None = None,
               gamma: float = 1.0) -> np.ndarray:
    """The unweighted inverse: ``h`` itself on all voices; on a subset, the projection of ``h``
    onto the Fourier modes ``+-(ky, kx)`` of the voices (what a band-limited cube recovers)."""
    return st_masked_inverse(image, lambda a, b, s: s.sum(axis=(-2, -1))[None], gamma,
                             ky=ky, kx=kx)[0]


def peak_gaussians(peaks: PeakSet, ky: int, kx: np.ndarray, shape: Sequence[int],
                   width: float) -> np.ndarray:
    """``g(nu - k_p) + g(nu + k_p)`` at voices ``(ky, kx)`` for every pixel's peaks:
    ``(nkx, npix, n_peaks)`` float32, ``g`` the Gaussian of standard deviation
    ``width * sigma_p`` (the peak's fitted width, cycles/sample); 0 for peaks of no width."""
    ny, nx = (int(v) for v in shape)
    nuy = np.float32(((ky + ny // 2) % ny - ny // 2) / ny)
    nux = (np.asarray(kx) / nx).astype(np.float32)[:, None, None]
    s = (width * np.nan_to_num(peaks.sigma, nan=0.0)).astype(np.float32)
    inv = (-0.5 / np.maximum(s, np.float32(1e-12)) ** 2)[None]
    p_y, p_x = peaks.ky.astype(np.float32)[None], peaks.kx.astype(np.float32)[None]
    g = (np.exp(((nuy - p_y) ** 2 + (nux - p_x) ** 2) * inv)
         + np.exp(((nuy + p_y) ** 2 + (nux + p_x) ** 2) * inv))
    return np.where((s > 0)[None], g, np.float32(0))


def peak_weights(peaks: PeakSet, ky: int, kx: np.ndarray, shape: Sequence[int],
                 keep: np.ndarray, width: float) -> np.ndarray:
    """Weights ``(nkx, Ny, Nx)`` of voices ``(ky, kx)`` from each pixel's retained peaks:
    ``sum_p keep_p [g(nu - k_p) + g(nu + k_p)]`` (:func:`peak_gaussians`) clipped to 1;
    ``keep`` (npix, n_peaks) bool."""
    ny, nx = (int(v) for v in shape)
    g = peak_gaussians(peaks, ky, kx, shape, width)
    return np.minimum((g * keep[None]).sum(-1), 1.0).reshape(len(kx), ny, nx)


def fk_threshold(image: np.ndarray, sigma: float, lambdas: Sequence[float]) -> np.ndarray:
    """f-k (2D DFT) hard threshold at ``lambda sigma sqrt(Ny Nx)``: ``(len(lambdas), Ny, Nx)``."""
    img = np.asarray(image, dtype=float)
    spec = sfft.fft2(img)
    mag = np.abs(spec)
    lev = sigma * np.sqrt(img.size)
    out = np.stack([np.real(sfft.ifft2(np.where(mag > lam * lev, spec, 0))) for lam in lambdas])
    return out


def wavelet_soft(image: np.ndarray, sigma: float, lambdas: Sequence[float], *,
                 wavelet: str = "sym4", level: int | None = None) -> np.ndarray:
    """2D orthogonal wavelet soft threshold (PyWavelets) of the detail coefficients at
    ``lambda sigma``: ``(len(lambdas), Ny, Nx)``."""
    import pywt

    img = np.asarray(image, dtype=float)
    if level is None:
        level = max(1, min(4, pywt.dwtn_max_level(img.shape, wavelet)))
    coeffs = pywt.wavedec2(img, wavelet, mode="periodization", level=level)
    out = []
    for lam in lambdas:
        t = lam * sigma
        c = [coeffs[0]] + [tuple(pywt.threshold(d, t, mode="soft") for d in lev)
                           for lev in coeffs[1:]]
        out.append(pywt.waverec2(c, wavelet, mode="periodization")[: img.shape[0], : img.shape[1]])
    return np.stack(out)


def grid_settings(method: str, grid: Mapping[str, Sequence[float]]) -> list[dict[str, float]]:
    """The parameter settings of ``method``, in the order :func:`denoise_variants` returns them."""
    lams = [float(v) for v in grid["lambda"]]
    if method == "st_peaks":
        return [{"width": float(w), "lambda": lam} for w in grid["width"] for lam in lams]
    return [{"lambda": lam} for lam in lams]


def _udct(shape: tuple[int, int]):
    """The curvelet transform of ``shape``: ``log2(min side) - 2`` scales (2 to 5), 3 wedges per
    direction at the coarsest (doubling finer)."""
    from curvelets.numpy import UDCT

    scales = int(np.clip(np.floor(np.log2(min(shape))) - 2, 2, 5))
    return UDCT(shape=tuple(int(v) for v in shape), num_scales=scales, wedges_per_direction=3)


def _bands(coeffs):
    """The curvelet bands as one flat list (scale 0, the low-pass, first)."""
    return [w for s in coeffs for d in s for w in d]


def curvelet_threshold(image: np.ndarray, sigma: float, lambdas: Sequence[float]) -> np.ndarray:
    """Curvelet (UDCT) hard threshold at ``lambda sigma s_b`` in every band ``b`` but the
    low-pass, ``s_b`` the band's RMS coefficient for unit white noise (averaged over 4 noise
    fields through the same transform): ``(len(lambdas), Ny, Nx)``."""
    img = np.asarray(image, dtype=float)
    tr = _udct(img.shape)
    rng = np.random.default_rng(0)
    levels = np.sqrt(np.mean([[np.mean(np.abs(b) ** 2) for b in _bands(tr.forward(
        rng.standard_normal(img.shape)))] for _ in range(4)], axis=0))
    coeffs = tr.forward(img)
    out = []
    for lam in lambdas:
        k = 0
        kept = []
        for s_i, s in enumerate(coeffs):
            ds = []
            for d in s:
                ws = []
                for w in d:  # a few dozen bands
                    ws.append(w if s_i == 0 else np.where(np.abs(w) > lam * sigma * levels[k],
                                                          w, 0))
                    k += 1
                ds.append(ws)
            kept.append(ds)
        out.append(np.real(tr.backward(kept)))
    return np.stack(out)


def denoise_variants(method: str, image: np.ndarray, sigma: float | np.ndarray,
                     grid: Mapping[str, Sequence[float]], *, gamma: float = 1.0,
                     voices: Mapping[str, Any] | None = None, n_peaks: int | None = None
                     ) -> tuple[np.ndarray, list[dict[str, float]]]:
    """Every parameter setting of ``method`` on ``image``: ``(V, Ny, Nx)`` and the settings.

    ``grid``: ``lambda`` (all methods) and ``width`` (``st_peaks``).  ``st_peaks`` also needs
    ``voices``, the peak picker's voice grid (``ky_max, n_ky, kx_max, n_kx`` as in the
    transform config), and ``n_peaks`` (the config's ``denoise.n_peaks``): the schema is where
    their defaults are written.
    The S-transform denoisers also take a stack ``(..., Ny, Nx)`` of equal images, with
    ``sigma`` one value or one per image (shape ``...``): the result is then
    ``(V, ..., Ny, Nx)``, each image's the same bits as alone (tested).
    """
    img = np.asarray(image, dtype=float)
    lams = [float(v) for v in grid["lambda"]]
    if img.ndim != 2 and method in BASELINES:
        raise ValueError(f"{method} denoises one image (Ny, Nx), got a stack {img.shape}")
    if method == "fk_threshold":
        return fk_threshold(img, sigma, lams), [{"lambda": v} for v in lams]
    if method == "wavelet_soft":
        return wavelet_soft(img, sigma, lams), [{"lambda": v} for v in lams]
    if method == "curvelet_threshold":
        return curvelet_threshold(img, sigma, lams), [{"lambda": v} for v in lams]
    reduce, settings = _st_reducer(method, img, sigma, grid, gamma=gamma, voices=voices,
                                   n_peaks=n_peaks)
    return st_masked_inverse(img, reduce, gamma), settings


def _st_reducer(method: str, img: np.ndarray, sigma: float | np.ndarray,
                grid: Mapping[str, Sequence[float]], *, gamma: float,
                voices: Mapping[str, Any] | None, n_peaks: int | None
                ) -> tuple[Callable[[int, np.ndarray, np.ndarray], np.ndarray],
                           list[dict[str, float]]]:
    """The ``reduce`` of :func:`st_masked_inverse` for an S-transform denoiser on ``img``
    (``(..., Ny, Nx)``, ``sigma`` broadcast to its images), and its settings: what
    :func:`denoise_variants` inverts, and what :func:`denoise_section` runs side by side on
    one transform of each tile."""
    lams = [float(v) for v in grid["lambda"]]
    *lead, ny, nx = img.shape  # the S-transform denoisers also take a stack of equal tiles
    # Noise levels are sigma times the unit-noise ones (st_noise_sd is linear in sigma: the
    # same products, per image of the stack).
    sig = np.broadcast_to(np.asarray(sigma, dtype=float), tuple(lead))
    aky, akx = _all_voices((ny, nx))
    if method == "st_threshold":
        lam = np.asarray(lams, dtype=np.float32)

        def soft(a: int, kx: np.ndarray, s: np.ndarray) -> np.ndarray:
            t = np.multiply.outer(st_noise_sd(np.full(kx.shape, a), kx, (ny, nx), 1.0, gamma),
                                  sig)  # (nkx, ...)
            mag = np.abs(s)  # s: (nkx, ..., Ny, Nx); lam and t broadcast along their axes
            level = lam.reshape((-1,) + (1,) * s.ndim) * t.reshape((1, *t.shape, 1, 1))
            shrink = np.maximum(0, 1 - level / np.maximum(mag, 1e-30))
            return (shrink * s[None]).sum(axis=(-2, -1))

        return soft, [{"lambda": v} for v in lams]
    if method == "st_peaks":
        need = ("ky_max", "n_ky", "kx_max", "n_kx")
        if voices is None or n_peaks is None or any(k not in voices for k in need):
            raise ValueError(f"st_peaks needs voices {need} and n_peaks (the config's "
                             f"transform.voices and denoise.n_peaks), got voices={voices!r}, "
                             f"n_peaks={n_peaks!r}")
        cky, ckx = voice_grid((ny, nx), *(voices[k] for k in need))
        ps = local_peaks(img, cky, ckx, gamma=gamma, n_peaks=n_peaks)
        # Noise level of |S| at each peak (nearest DFT index), for the retention test.
        iy = np.rint(ps.ky * ny).astype(np.int64)
        ix = np.rint(ps.kx * nx).astype(np.int64)
        table = st_noise_sd(aky[:, None], akx[None, :], (ny, nx), 1.0, gamma)
        level = table[iy % ny, np.clip(ix, 0, akx[-1])] * np.repeat(sig.ravel(), ny * nx)[:, None]
        combos = [(float(w), lam) for w in grid["width"] for lam in lams]
        keeps = {(w, lam): ps.amplitude > lam * level for w, lam in combos}

        # The Gaussians are separable: their kx factors do not depend on the ky row, so they
        # are computed once per width (no exp in the row loop; measured 3x faster).
        py, px = ps.ky.astype(np.float32), ps.kx.astype(np.float32)
        nux = (akx / nx).astype(np.float32)[:, None, None]
        inv = {}
        fx = {}
        for w in map(float, grid["width"]):
            s_p = (w * np.nan_to_num(ps.sigma, nan=0.0)).astype(np.float32)
            inv[w] = np.where(s_p > 0, -0.5 / np.maximum(s_p, np.float32(1e-12)) ** 2,
                              np.float32(-np.inf)).astype(np.float32)
            # (n_peaks, nkx, npix): one contiguous slab per peak rank for the row loop
            fx[w] = (np.ascontiguousarray(np.exp((nux - px) ** 2 * inv[w]).transpose(2, 0, 1)),
                     np.ascontiguousarray(np.exp((nux + px) ** 2 * inv[w]).transpose(2, 0, 1)))
        keep_f = {c: k.astype(np.float32) for c, k in keeps.items()}

        def restrict(a: int, kx: np.ndarray, s: np.ndarray) -> np.ndarray:
            flat = s.reshape(len(kx), -1)
            nuy = np.float32(((a + ny // 2) % ny - ny // 2) / ny)
            out = []
            for w in map(float, grid["width"]):
                ey = np.exp((nuy - py) ** 2 * inv[w])  # (npix, n_peaks)
                my = np.exp((nuy + py) ** 2 * inv[w])
                ex, mx = fx[w]
                for lam in lams:
                    k = keep_f[(w, lam)]
                    a_p, a_m = (ey * k).T, (my * k).T  # (n_peaks, npix)
                    wt = np.zeros(flat.shape, dtype=np.float32)
                    for r in range(a_p.shape[0]):  # a few peak ranks, each a whole row slab
                        wt += a_p[r] * ex[r, kx] + a_m[r] * mx[r, kx]
                    # each image's own sum over its pixels: (nkx, ...)
                    out.append((np.minimum(wt, 1.0) * flat).reshape(len(kx), *lead, -1).sum(-1))
            return np.stack(out)

        return restrict, [{"width": float(w), "lambda": float(lam)} for w, lam in combos]
    raise ValueError(f"unknown denoiser {method!r}; use one of {DENOISE_METHODS}")


def noisy_section(shape: Sequence[int], seed: int, snr_in_db: float, model: Mapping[str, Any]
                  ) -> tuple[np.ndarray, np.ndarray, float]:
    """Clean synthetic section (:func:`~ipsw9.seismic.data.simulate_seismic` without noise, its
    ``n_units`` and ``wavelet_peak`` from ``model``: the config's ``seismic.simulate``) and a
    noisy copy with white noise at ``snr_in_db`` (``10 log10`` of signal over noise variance);
    returns ``(clean, noisy, noise_sd)``.  The noise has its own stream per (seed, SNR)."""
    from ipsw9.seismic.data import simulate_seismic

    clean = simulate_seismic(shape, seed=seed, snr_db=np.inf, n_units=model["n_units"],
                             wavelet_peak=model["wavelet_peak"]).image
    sd = float(clean.std() * 10 ** (-snr_in_db / 20))
    rng = np.random.default_rng([int(seed), round(100 * float(snr_in_db)) % 2**31, 16])
    return clean, clean + sd * rng.standard_normal(clean.shape), sd


def _scores(method: str, shape, seeds, snrs, grid, model, opts) -> np.ndarray:
    """SNR gains (dB), shape ``(len(snrs), len(seeds), V)``.

    The S-transform denoisers take the sections as stacks (one transform call per voice for
    several sections, each its own ``sigma``; the same bits as one at a time), as many as
    keep a row of voices and its ``V`` weightings near ``2^20`` complex numbers: at the default
    48 x 64 that is one section at a time for ``st_peaks`` (6 settings) and two for
    ``st_threshold`` (4).  Measured on 3 seeds x 4 SNRs of 48 x 64: 101 MB peak RSS against
    245 MB at ``2^22`` (4 and 8 sections a stack), the same CPU time within the machine's
    noise; the whole default experiment's job peaks at 192 MB."""
    cases = [(snr, seed) for snr in snrs for seed in seeds]
    ny, nx = (int(v) for v in shape)
    n_set = len(grid["lambda"]) * (len(grid["width"]) if method == "st_peaks" else 1)
    stack = 1 if method in BASELINES else max(1, (1 << 20) // (n_set * (nx // 2 + 1) * ny * nx))
    gains = []
    for c0 in range(0, len(cases), stack):
        part = [noisy_section(shape, seed, snr, model) for snr, seed in cases[c0: c0 + stack]]
        sigmas = np.array([noise_sigma(noisy) for _, noisy, _ in part])
        if method in BASELINES:
            den = denoise_variants(method, part[0][1], sigmas[0], grid, **opts)[0][:, None]
        else:  # (V, sections, Ny, Nx)
            den = denoise_variants(method, np.stack([noisy for _, noisy, _ in part]), sigmas,
                                   grid, **opts)[0]
        for j, (clean, noisy, _) in enumerate(part):
            base = snr_db(clean, noisy)
            gains.append([snr_db(clean, im) - base for im in den[:, j]])
    return np.asarray(gains).reshape(len(snrs), len(seeds), -1)


def calibrate(method: str, shape, seeds, snrs, grid, model, **opts
              ) -> tuple[int, dict[str, float]]:
    """Index and setting of the parameter grid with the highest mean SNR gain over the
    calibration ``seeds`` and all ``snrs`` (one setting for every noise level: the methods adapt
    through their estimated ``sigma``)."""
    gains = _scores(method, shape, seeds, snrs, grid, model, opts)
    best = int(np.argmax(gains.mean(axis=(0, 1))))
    return best, grid_settings(method, grid)[best]


def _mean_ci(x: np.ndarray) -> tuple[float, float, float]:
    """Mean and Student-t 95% interval over seeds."""
    from scipy import stats  # (rule 12: only the experiment's job pays for it)

    m, n = float(np.mean(x)), len(x)
    h = float(stats.t.ppf(0.975, n - 1) * np.std(x, ddof=1) / np.sqrt(n)) if n > 1 else np.nan
    return m, m - h, m + h


def denoise_experiment(shape: Sequence[int], snrs: Sequence[float], seeds: Sequence[int],
                       calibration_seeds: Sequence[int], grids: Mapping[str, Mapping],
                       model: Mapping[str, Any], *, methods: Sequence[str] = DENOISE_METHODS,
                       **opts
                       ) -> tuple[pd.DataFrame, dict[str, dict[str, float]]]:
    """SNR gain of every method at every input SNR, 95% CIs over ``seeds``.

    Each method's parameter is calibrated on ``calibration_seeds`` (disjoint from ``seeds``) and
    then applied unchanged to the reported seeds.  Returns the ``DENOISE_SCHEMA`` table and the
    calibrated settings.
    """
    import pandas as pd

    if set(seeds) & set(calibration_seeds):
        raise ValueError("calibration seeds must differ from the reported seeds")
    gains, chosen = {}, {}
    for m in methods:
        idx, setting = calibrate(m, shape, calibration_seeds, snrs, grids[m], model, **opts)
        chosen[m] = setting
        gains[m] = _scores(m, shape, seeds, snrs, grids[m], model, opts)[:, :, idx]
    rows = []
    for i, snr in enumerate(snrs):
        base = [b for b in BASELINES if b in gains]
        best = max(base, key=lambda b: gains[b][i].mean()) if base else None
        for m in methods:
            g, lo, hi = _mean_ci(gains[m][i])
            d = gains[m][i] - gains[best][i] if best else np.full(len(seeds), np.nan)
            dm, dlo, dhi = _mean_ci(d)
            key = "width,lambda" if m == "st_peaks" else "lambda"
            rows.append({
                "method": m, "snr_in_db": float(snr), "n_seeds": len(seeds), "gain_db": g,
                "gain_db_ci_low": lo, "gain_db_ci_high": hi, "diff_vs_best_baseline_db": dm,
                "diff_vs_best_baseline_ci_low": dlo, "diff_vs_best_baseline_ci_high": dhi,
                "best_baseline": best or "", "parameter": key,
                "parameter_value": float(chosen[m]["lambda"]),
                "n_calibration_seeds": len(calibration_seeds),
            })
    return pd.DataFrame(rows), chosen


def _pad_widths(shape: Sequence[int], tile: int
                ) -> tuple[tuple[int, int], tuple[int, int]] | None:
    """``np.pad`` widths of :func:`denoise_tiled`'s reflection padding: ``hop = tile // 2`` on
    the top and left, to whole hops plus one on the bottom and right; ``None`` for a section no
    larger than one tile (one window, the section itself)."""
    ny, nx = (int(v) for v in shape)
    if ny <= tile and nx <= tile:
        return None
    hop = tile // 2
    return (hop, (-(ny + hop)) % hop + hop), (hop, (-(nx + hop)) % hop + hop)


def tile_corners(shape: Sequence[int], tile: int) -> list[tuple[int, int]]:
    """Upper-left corners of the ``tile x tile`` windows of :func:`denoise_tiled`, in the order
    they are blended: half-tile hops over the section padded by reflection (``hop = tile // 2``
    on the top and left, to whole tiles on the bottom and right).  A section no larger than one
    tile is one window, the section itself, at ``(0, 0)``."""
    pad = _pad_widths(shape, tile)
    if pad is None:
        return [(0, 0)]
    height, width = (int(n) + a + b for n, (a, b) in zip(shape, pad, strict=True))
    hop = tile // 2
    return [(y0, x0) for y0 in range(0, height - tile + 1, hop)
            for x0 in range(0, width - tile + 1, hop)]


def denoised_tiles(image: np.ndarray, fn: Callable[[np.ndarray], np.ndarray], tile: int,
                   corners: Sequence[tuple[int, int]], *, batch: int = 128) -> np.ndarray:
    """``fn`` of the windows of ``image`` at ``corners`` (some of :func:`tile_corners`), a stack
    of ``batch`` at a time: ``(len(corners), ..., tile, tile)`` (the section itself for a
    section of one tile).  Each window's result is the same whatever stack it is in, so the
    corners can be split over jobs and :func:`blend_tiles` gives :func:`denoise_tiled`'s bits.
    """
    image = np.asarray(image)
    if batch < 1:
        raise ValueError(f"batch must be >= 1 tile, got {batch}")
    widths = _pad_widths(image.shape, tile)
    if widths is None:  # one window: the whole section
        return fn(np.asarray(image, dtype=float)[None]) if len(corners) else np.empty((0,))
    # Padded as given, then in float64 (a reflection moves values, and float32 -> float64 is
    # exact: the bits of padding the float64 image), so no float64 copy of the image is held.
    pad = np.pad(image, widths, mode="reflect").astype(float, copy=False)
    # Each stack's result goes straight into the output (allocated at the first stack's shape
    # and dtype): the stacks are not held beside their concatenation (a 2048 x 2048 part's
    # 68 MB of windows twice).
    out = None
    for b0 in range(0, len(corners), batch):
        stack = corners[b0: b0 + batch]
        part = fn(np.stack([pad[y0: y0 + tile, x0: x0 + tile] for y0, x0 in stack]))
        if part.shape[0] != len(stack):
            raise ValueError(f"fn gave {part.shape[0]} results for a stack of {len(stack)} windows")
        if out is None:
            out = np.empty((len(corners), *part.shape[1:]), part.dtype)
        out[b0: b0 + part.shape[0]] = part
    return out if out is not None else np.empty((0,))


def blend_tiles(shape: Sequence[int], tile: int, tiles: np.ndarray) -> np.ndarray:
    """The section ``(..., Ny, Nx)`` from the denoised windows of every one of
    :func:`tile_corners` (``(n, ..., tile, tile)``, in that order), blended with ``sin^2``
    weights (which sum to 1 at half overlap) in corner order."""
    ny, nx = (int(v) for v in shape)
    corners = tile_corners((ny, nx), tile)
    if len(tiles) != len(corners):
        raise ValueError(f"{len(tiles)} denoised tiles for the {len(corners)} windows of a "
                         f"{ny} x {nx} section in {tile} x {tile} tiles")
    widths = _pad_widths((ny, nx), tile)
    if widths is None:  # one window: the section itself
        return tiles[0]
    hop = tile // 2
    (top, bottom), (left, right) = widths
    height, width = ny + top + bottom, nx + left + right
    w1 = np.sin(np.pi * (np.arange(tile) + 0.5) / tile) ** 2
    w = np.outer(w1, w1)
    acc = np.zeros((*tiles.shape[1:-2], height, width))
    norm = np.zeros((height, width))
    for (y0, x0), d in zip(corners, tiles, strict=True):
        acc[..., y0: y0 + tile, x0: x0 + tile] += w * d
        norm[y0: y0 + tile, x0: x0 + tile] += w
    return (acc / np.maximum(norm, 1e-12))[..., hop: hop + ny, hop: hop + nx]


def denoise_tiled(image: np.ndarray, fn: Callable[[np.ndarray], np.ndarray], tile: int, *,
                  batch: int = 128) -> np.ndarray:
    """Apply ``fn`` on ``tile x tile`` windows at half-tile hops and blend them with ``sin^2``
    weights (which sum to 1 at half overlap), the section padded by reflection to whole tiles:
    :func:`blend_tiles` of :func:`denoised_tiles` at every one of :func:`tile_corners`.

    ``fn`` denoises a stack of tiles, ``(B, tile, tile) -> (B, ..., tile, tile)`` (``...``:
    e.g. several denoisers' results, blended alike; the result is then ``(..., Ny, Nx)``),
    ``batch`` tiles at a time: the S-transform denoisers then make one transform call per
    voice for the whole stack (:func:`st_masked_inverse`) instead of one per tile, each tile's
    result the same as alone (on F3 that was ~1800 tiles x 32 voice rows of small-array
    calls).  A row of voices of a stack is ``batch (tile / 2 + 1) tile^2`` complex numbers
    (36 MB for 128 tiles of 32 x 32; the two denoisers' reductions and peaks held ~175 MB):
    :func:`denoise_section` sizes ``batch`` to keep it near 8 MB whatever the tile.  Sections
    no larger than one tile go to ``fn`` whole, as a stack of one.
    """
    img = np.asarray(image, dtype=float)
    return blend_tiles(img.shape, tile, denoised_tiles(img, fn, tile,
                                                       tile_corners(img.shape, tile),
                                                       batch=batch))


def tile_part(n_tiles: int, part: int, n_parts: int) -> slice:
    """Part ``part`` of ``n_parts`` of ``n_tiles`` windows: contiguous, sizes within one (the
    peak tiles' split of rows, :func:`~ipsw9.seismic.peaks.row_tiles`)."""
    if not 0 <= part < n_parts:
        raise ValueError(f"part must be in [0, {n_parts}), got {part}")
    return slice(*row_tiles(n_tiles, n_parts)[part])


#: Readable names of the denoisers (figures, verdicts).
METHOD_LABELS = {"st_peaks": "S-transform, retained peaks",
                 "st_threshold": "S-transform, soft threshold",
                 "fk_threshold": "f-k threshold", "wavelet_soft": "wavelet soft threshold",
                 "curvelet_threshold": "curvelet threshold"}


def method_grids(p: Mapping[str, Any]) -> dict[str, dict[str, list[float]]]:
    """Each denoiser's parameter grid from the config's ``seismic.denoise`` section."""
    return {"st_peaks": {"lambda": p["st_lambda"], "width": p["st_width"]},
            "st_threshold": {"lambda": p["st_threshold_lambda"]},
            "fk_threshold": {"lambda": p["fk_lambda"]},
            "wavelet_soft": {"lambda": p["wavelet_lambda"]},
            "curvelet_threshold": {"lambda": p["curvelet_lambda"]}}


def lateral_correlation(x: np.ndarray) -> float:
    """Correlation of neighbouring traces of ``x`` (Ny, Nx): ~0 for white noise, high for
    reflections."""
    a, b = x[:, :-1].ravel(), x[:, 1:].ravel()
    return float(np.corrcoef(a, b)[0, 1])


def denoise_verdict(table: pd.DataFrame) -> list[str]:
    """Per input SNR of a :data:`DENOISE_SCHEMA` table: the best method by mean gain, and
    whether each S-transform denoiser beats the better baseline with its paired 95 % interval
    above 0 (or loses, below 0)."""
    out = []
    for snr, d in table.groupby("snr_in_db"):
        best = d.loc[d["gain_db"].idxmax()]
        parts = [f"{snr:g} dB: best {best['method']} (+{best['gain_db']:.1f} dB)"]
        for m in ("st_peaks", "st_threshold"):
            r = d[d["method"] == m].iloc[0]
            word = ("beats" if r["diff_vs_best_baseline_ci_low"] > 0 else
                    "loses to" if r["diff_vs_best_baseline_ci_high"] < 0 else "ties")
            parts.append(f"{m} {word} {r['best_baseline']} ({r['diff_vs_best_baseline_db']:+.1f})")
        out.append("; ".join(parts))
    return out


def _st_stack_fn(sigma: float, chosen: Mapping[str, Mapping[str, float]], st: Sequence[str],
                 *, gamma: float, voices: Mapping[str, Any] | None, n_peaks: int
                 ) -> Callable[[np.ndarray], np.ndarray]:
    """``fn`` of :func:`denoised_tiles` for the S-transform denoisers ``st`` at their settings:
    ``(B, t, t) -> (B, len(st), t, t)``, every denoiser on one transform of each tile (their
    reductions side by side on each row of voices: the same bits as one denoiser at a time,
    half the FFTs)."""
    only = {m: {k: [v] for k, v in chosen[m].items()} for m in st}  # calibrated alone

    def st_all(tiles: np.ndarray) -> np.ndarray:
        reducers = [_st_reducer(m, tiles, sigma, only[m], gamma=gamma, voices=voices,
                                n_peaks=n_peaks)[0] for m in st]
        den = st_masked_inverse(tiles, lambda a, kx, s: np.concatenate(
            [r(a, kx, s) for r in reducers]), gamma)  # (len(st), B, t, t)
        return np.moveaxis(den, 0, 1)

    return st_all


def _st_batch(tile: int) -> int:
    # Tiles per stack: a row of voices of the stack (complex128) near 8 MB whatever the tile
    # (30 tiles of 32 x 32).  Measured on F3 (a quarter of its windows, 2 runs each): 120
    # tiles a stack (32 MB) took 28.2-29.9 CPU s and 280-289 MB, 30 took 23.8-25.6 s and
    # 140-144 MB (fewer page faults), 8 took 27-28 s; the same bits at any size (tested).
    return max(1, (1 << 19) // (tile * tile * (tile // 2 + 1)))


def section_st_tiles(image: np.ndarray, chosen: Mapping[str, Mapping[str, float]], *,
                     tile: int, gamma: float, voices: Mapping[str, Any] | None, n_peaks: int,
                     part: int = 0, n_parts: int = 1,
                     methods: Sequence[str] = DENOISE_METHODS) -> np.ndarray:
    """The S-transform denoisers' windows of part ``part`` of ``n_parts`` of the section (the
    scatter of :func:`denoise_section`, one job each): ``(n, len(st), tile, tile)`` float64
    for the windows :func:`tile_part` gives that part (``n`` may be 0), ``st`` the S-transform
    methods of ``methods`` in order; a section no larger than one tile is one window, the
    section itself, ``(1, len(st), Ny, Nx)``.  ``sigma`` is the whole section's
    :func:`noise_sigma` in every part.
    The parts' windows, concatenated in part order, are :func:`denoise_section`'s ``st_tiles``
    (the same bits as one process, tested)."""
    image = np.asarray(image)  # float32 as stored: denoised_tiles pads it, then in float64
    st = [m for m in methods if m.startswith("st_")]
    if not st:
        raise ValueError(f"no S-transform denoiser among {tuple(methods)}")
    corners = tile_corners(image.shape, tile)
    mine = corners[tile_part(len(corners), part, n_parts)]
    if not mine:  # more parts than windows: this part has none
        return np.empty((0, len(st), tile, tile))
    fn = _st_stack_fn(noise_sigma(np.asarray(image, dtype=float)), chosen, st, gamma=gamma,
                      voices=voices, n_peaks=n_peaks)
    return denoised_tiles(image, fn, tile, mine, batch=_st_batch(tile))


def denoise_section(image: np.ndarray, chosen: Mapping[str, Mapping[str, float]], *, tile: int,
                    gamma: float, voices: Mapping[str, Any] | None, n_peaks: int,
                    methods: Sequence[str] = DENOISE_METHODS,
                    st_tiles: np.ndarray | None = None
                    ) -> tuple[np.ndarray, dict[str, dict[str, Any]], float]:
    """Every denoiser at its calibrated setting (``chosen``) on a section (Ny, Nx).

    The S-transform denoisers stream every voice of the image, so they run on ``tile``-sized
    windows (:func:`denoise_tiled`, a stack of tiles at a time, both denoisers on one transform
    of each tile); ``gamma, voices, n_peaks`` as in :func:`denoise_variants`.  ``st_tiles``:
    those windows already denoised (:func:`section_st_tiles` of every part, concatenated in
    part order: the workflow's scatter), blended here instead of computed.  Returns the
    denoised sections ``(len(methods), Ny, Nx)`` float32 in ``methods`` order, per method
    what it removed (rms over the estimated noise level, lateral correlations) and the
    estimated noise level ``sigma_hat``.
    """
    img = np.asarray(image, dtype=float)
    sigma = noise_sigma(img)
    only = {m: {k: [v] for k, v in chosen[m].items()} for m in methods}  # calibrated alone
    st = [m for m in methods if m.startswith("st_")]
    if st and st_tiles is None:  # every window in this process: the scatter's one part
        st_tiles = section_st_tiles(img, chosen, tile=tile, gamma=gamma, voices=voices,
                                    n_peaks=n_peaks, methods=methods)
    if st and (st_tiles.ndim != 4 or st_tiles.shape[1] != len(st)):
        raise ValueError(f"st_tiles must be (windows, {len(st)}, tile, tile) for {st}, got "
                         f"{st_tiles.shape}")
    st_den = (dict(zip(st, blend_tiles(img.shape, tile, st_tiles), strict=True))
              if st else {})
    out, stats = [], {}
    for m in methods:
        den = (st_den[m] if m in st_den
               else denoise_variants(m, img, sigma, only[m], gamma=gamma, voices=voices,
                                     n_peaks=n_peaks)[0][0])
        removed = img - den
        stats[m] = {"setting": dict(chosen[m]),
                    "removed_rms_over_sigma": float(removed.std() / sigma),
                    "removed_lateral_correlation": lateral_correlation(removed),
                    "kept_lateral_correlation": lateral_correlation(den)}
        out.append(den.astype(np.float32))
    return np.stack(out), stats, float(sigma)
