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

import math
import os
import time
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import scipy.fft as sfft

from ipsw9.io import atomic_path, pwrite_all, read_mapped
from ipsw9.seismic.stransform import window

DISK_BANDS = 16  # bands of image rows of the coarse voices held on disk (BandLimitedVoices)
WRITE_GROUPS = 64  # groups of voices written at a time to the coarse voices on disk

__all__ = ["BandLimitedVoices", "HermitianSpectrum", "band_limited_speed", "coarse_size",
           "dominant_comparison", "interpolate_voice", "interpolation_matrix", "redundancy",
           "sparse_stransform2d", "write_sparse_tile"]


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


def _coarse_shape(ny: int, nx: int, a: int, b: int, gamma: float, n_sd: float
                  ) -> tuple[int, int]:
    """(My, Mx) of voice ``(a, b)`` (integer wavenumbers) of an ``(ny, nx)`` image."""
    nu = float(np.sqrt((a / ny) ** 2 + (b / nx) ** 2))
    return coarse_size(ny, nu, gamma, n_sd), coarse_size(nx, nu, gamma, n_sd)


@lru_cache(maxsize=1024, typed=True)
def _voice_plan(ny: int, nx: int, a: int, b: int, gamma: float, n_sd: float
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where voice ``(a, b)`` of an ``(ny, nx)`` image reads the image's spectrum and with
    what window: the rows ``(My,)`` and columns ``(Mx,)`` of its band (the small grid's signed
    frequencies, in its FFT order, shifted by the voice's wavenumbers) and the window's
    factors there, ``gy (My,)`` and ``gx (Mx,)`` (float64).

    Cached (the arrays are shared, never written): the layer test's surrogates ask for the
    same 369 plans each (two windows of the image's length each, ~0.03 CPU s an F3
    surrogate)."""
    nu2 = (a / ny) ** 2 + (b / nx) ** 2
    my, mx = _coarse_shape(ny, nx, a, b, gamma, n_sd)
    py = sfft.fftfreq(my, 1.0 / my).astype(int)
    px = sfft.fftfreq(mx, 1.0 / mx).astype(int)
    gy = window(ny, nu2, gamma)[py % ny]
    gx = window(nx, nu2, gamma)[px % nx]
    return (py + a) % ny, (px + b) % nx, gy, gx


# Columns of the Hermitian check's blocks: ~8 MB of temporaries at a time.
_MIRROR_CHECK_BYTES = 8 * 2**20


class HermitianSpectrum:
    """``scipy.fft.fft2`` of a real image held as its columns ``0 .. Nx // 2``: half the
    memory of the whole spectrum (a 2048 x 2048 section's is 67 MB), the voices read the same
    values.

    The other columns are their mirrors' conjugates, ``F[r, c] = conj(F[-r mod Ny, Nx - c])``:
    scipy's pocketfft makes a real input's ``fft2`` so (a real-to-complex transform, the second
    half filled in by conjugation), so :meth:`take` gives the whole spectrum's values bit for
    bit.  That is an implementation's way, not a documented promise, so the constructor checks
    every mirrored column against the whole spectrum it has just computed, and keeps the whole
    spectrum where any differs (``half`` False; the same values either way).  The whole
    spectrum is made, checked and dropped before anything else is held: the job's peak is the
    FFT's, not the FFT's and the voices' together.

    ``shape`` is the whole spectrum's ``(Ny, Nx)``.
    """

    def __init__(self, image: np.ndarray) -> None:
        full = sfft.fft2(np.asarray(image, dtype=float))  # a float32 image's copy goes at once
        ny, nx = full.shape
        self.shape = (ny, nx)
        h = nx // 2 + 1
        self.half = _mirrors_exactly(full, h)
        self.data = _first_columns_in_place(full, h) if self.half else full

    @property
    def nbytes(self) -> int:
        return self.data.nbytes

    def take(self, rows: np.ndarray, cols: np.ndarray, out: np.ndarray | None = None
             ) -> np.ndarray:
        """``F[np.ix_(rows, cols)]`` of the whole spectrum ``F``: complex128 ``(rows, cols)``,
        in ``out`` (C-contiguous, of that shape) or a new array (``rows``, ``cols``
        non-negative int64 indices below ``shape``)."""
        if out is None:
            out = np.empty((rows.size, cols.size), np.complex128)
        if not self.half:
            out[...] = self.data[np.ix_(rows, cols)]
            return out
        ny, nx = self.shape
        lower = cols < self.data.shape[1]
        out[:, lower] = self.data[np.ix_(rows, cols[lower])]
        upper = ~lower
        if upper.any():
            out[:, upper] = np.conj(self.data[np.ix_((-rows) % ny, nx - cols[upper])])
        return out


def _first_columns_in_place(a: np.ndarray, h: int) -> np.ndarray:
    """Columns ``0 .. h - 1`` of the C-contiguous 2-D array ``a``, which owns its memory and of
    which no view is held, moved to the front of that memory row after row and the rest given
    back (``ndarray.resize``): the half spectrum without a second buffer beside the whole one
    (a 2048 x 2048 spectrum's 67 MB and its half's 34 at once).  ``a`` is consumed."""
    ny, nx = a.shape
    if not (a.flags.c_contiguous and a.flags.owndata):  # (then a copy, as before)
        return a[:, :h].copy()
    flat = a.reshape(-1)
    for r in range(1, ny):  # to lower addresses, in order: a row never overwrites one unread
        flat[r * h:(r + 1) * h] = flat[r * nx:r * nx + h]
    del flat
    a.resize((ny * h,), refcheck=False)  # (no view of it is held: the memory past ny h goes)
    return a.reshape(ny, h)


def _mirrors_exactly(full: np.ndarray, h: int) -> bool:
    """Whether columns ``h ..`` of ``full`` (a real image's ``fft2``, ``h = Nx // 2 + 1``) are
    the conjugates of their mirrors ``F[-r, Nx - c]``, bit for bit (compared in blocks of
    columns: ~8 MB of temporaries)."""
    ny, nx = full.shape
    if not full.flags.c_contiguous:  # (another FFT backend's layout: kept whole)
        return False
    mirror_rows = (-np.arange(ny)) % ny
    step = max(1, _MIRROR_CHECK_BYTES // (16 * max(ny, 1)))
    for c0 in range(h, nx, step):
        c1 = min(c0 + step, nx)
        want = full[np.ix_(mirror_rows, nx - np.arange(c0, c1))]
        np.conjugate(want, out=want)
        # Compared as their bits (a NaN, or a signed zero that differs, keeps the whole).
        if not np.array_equal(want.view(np.uint64), full[:, c0:c1].view(np.uint64)):
            return False
    return True


def _coarse_voice(spec: np.ndarray | HermitianSpectrum, a: int, b: int, gamma: float,
                  n_sd: float, buffer: np.ndarray | None = None) -> np.ndarray:
    """One voice on its coarse grid: shape (My, Mx), complex (the reference of
    :func:`_coarse_voice_parts`), from the image's ``fft2`` whole or as its
    :class:`HermitianSpectrum` (the same bits).  ``buffer``: flat complex128 memory of at
    least My Mx samples for the voice (reused from voice to voice: a job that makes a new
    array for each leaves its heap fragmented, ~15 MB of a 2048 x 2048 tile's peak)."""
    ny, nx = spec.shape
    rows, cols, gy, gx = _voice_plan(ny, nx, a, b, gamma, n_sd)
    my, mx = rows.size, cols.size
    out = None if buffer is None else buffer[:my * mx].reshape(my, mx)
    # The same products in the same order, in place on the gathered block (a copy): no
    # temporaries, 20% less time for the 369 voices of an F3 surrogate, the same bits.
    if isinstance(spec, HermitianSpectrum):
        block = spec.take(rows, cols, out)
    elif out is None:
        block = spec[np.ix_(rows, cols)]
    else:
        block = out
        block[...] = spec[np.ix_(rows, cols)]
    block *= gy[:, None]
    block *= gx[None, :]
    out = sfft.ifft2(block, overwrite_x=True)
    out *= my * mx  # then the division: the two roundings of ``* (my * mx) / (ny * nx)``
    out /= ny * nx
    return out


def _coarse_voice_parts(spec: np.ndarray | HermitianSpectrum, a: int, b: int, gamma: float,
                        n_sd: float, re: np.ndarray, im: np.ndarray,
                        buffer: np.ndarray | None = None) -> None:
    """:func:`_coarse_voice` cast to complex64, its real and imaginary parts written into
    ``re`` and ``im`` (float32, ``(My Mx,)``, row-major): the bits of
    ``_coarse_voice(...).astype(np.complex64)`` (tests/seismic/test_sparse.py), from the
    image's ``fft2`` or its :class:`HermitianSpectrum`; ``buffer`` as :func:`_coarse_voice`'s.

    Compiled, the gather and the window's products (:func:`_voice_spectrum_kernel`) and the
    scaling and the cast (:func:`_voice_samples_kernel`) are one pass each around the inverse
    FFT, where numpy made six (the gather, two products, two scalings, the cast): an F3
    surrogate's 369 voices 0.37-0.40 -> 0.18-0.20 CPU s (one process, alternately, the same
    bits).  numpy multiplies a complex array by a real one as by complex numbers of zero
    imaginary part, and divides by one by Smith's method (times the reciprocal); the kernels
    write those operations out, signed zeros included.  Only where a product rounds to zero
    though it is not (magnitude at most 2^-1075) can its zero's sign differ, numpy fusing the
    multiply-add on FMA hardware: at the default ``n_sd`` 5 the smallest window product is
    ~1e-16 (F3, Penobscot), and the amplitudes, the voices' only use, are the same either
    way."""
    ny, nx = spec.shape
    rows, cols, gy, gx = _voice_plan(ny, nx, a, b, gamma, n_sd)
    my, mx = rows.size, cols.size
    if re.shape != (my * mx,) or im.shape != (my * mx,):  # (the kernels check no bounds)
        raise ValueError(f"voice ({a}, {b}) has {my} x {mx} samples: re and im must be "
                         f"({my * mx},), got {re.shape} and {im.shape}")
    if _voice_spectrum is None:
        c = _coarse_voice(spec, a, b, gamma, n_sd)
        re.reshape(c.shape)[...] = c.real
        im.reshape(c.shape)[...] = c.imag
        return
    block = (np.empty((my, mx), np.complex128) if buffer is None
             else buffer[:my * mx].reshape(my, mx))
    data, h = (spec.data, spec.data.shape[1]) if isinstance(spec, HermitianSpectrum) else (
        spec, nx)
    _voice_spectrum(data, rows, (-rows) % ny, cols, h, nx, gy, gx, block)
    out = sfft.ifft2(block, overwrite_x=True)
    _voice_samples(out, float(my * mx), 1.0 / (ny * nx), re, im)


@lru_cache(maxsize=256)
def _taps(n: int, m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The two non-zero columns and weights of each row of :func:`interpolation_matrix`."""
    pos = np.arange(n) * m / n
    i0 = np.floor(pos).astype(np.intp)
    frac = (pos - i0).astype(np.float32)
    return i0 % m, (i0 + 1) % m, frac


def interpolate_voice(coarse: np.ndarray, shape: Sequence[int]) -> np.ndarray:
    """``|W_y c W_x^T|`` with the periodic linear interpolation matrices of
    :func:`interpolation_matrix`, by two taps per axis (``O(Ny Nx)``, not dense products):
    float32 amplitude of shape ``shape``."""
    ny, nx = (int(v) for v in shape)
    out = np.empty((ny, nx), dtype=np.float32)
    _interpolate_rows(np.asarray(coarse, dtype=np.complex64), (ny, nx), 0, ny, out)
    return out


def _interpolate_rows(c: np.ndarray, shape: Sequence[int], y0: int, y1: int,
                      out: np.ndarray) -> None:
    """Rows ``[y0, y1)`` of :func:`interpolate_voice` of the complex64 coarse voice ``c``
    into ``out`` (float32 ``(y1 - y0, Nx)``): each row is its own two taps, so a voice made
    block by block is the whole one's bytes."""
    ny, nx = shape
    a0, a1, fy = (t[y0:y1] for t in _taps(ny, c.shape[0]))
    b0, b1, fx = _taps(nx, c.shape[1])
    rows = c[a0] * (1 - fy)[:, None] + c[a1] * fy[:, None]  # (y1 - y0, Mx)
    _columns_abs(rows, b0, b1, fx, out)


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
        for j, c in enumerate(row):  # one voice per iteration, two taps per axis
            out[i, j] = interpolate_voice(c, (ny, nx))
    return out


def write_sparse_tile(image: np.ndarray | HermitianSpectrum, path: str | os.PathLike[str],
                      ky: Sequence[int],
                      kx: Sequence[int], full_amplitude: np.ndarray | Sequence[np.ndarray],
                      gamma: float, *, n_sd: float) -> dict[str, Any]:
    """One tile of band-limited voices, interpolated and streamed to a float32 ``.npy`` cube
    ``(len(ky), len(kx), Ny, Nx)`` (the transform's tile layout), voice by voice.

    ``full_amplitude`` is the full cube's tile of the same voices (``np.load(...,
    mmap_mode="r")``), or consecutive tiles whose ky voices together are ``ky`` (a job that
    takes several of the transform's tiles), read by positioned reads (pages of a map would
    count in the job's RSS) for the agreement.  Each voice is computed alone, so its bytes do
    not depend on how the voices are split into tiles.  Returns CPU seconds of the coarse
    voices and of the interpolation, and the largest absolute difference and amplitude.

    ``image`` is the section ``(Ny, Nx)`` or its :class:`HermitianSpectrum` (a caller that
    makes the spectrum itself need not hold the image beside it).  Memory: the image's spectrum
    as its :class:`HermitianSpectrum` (half the whole one's), one coarse voice, and blocks of
    ``_TILE_BLOCK_BYTES`` of interpolated and full rows (a voice is interpolated, written and
    compared block by block: the same bytes as whole).
    """
    spec = image if isinstance(image, HermitianSpectrum) else HermitianSpectrum(image)
    ny, nx = spec.shape
    fulls = [full_amplitude] if isinstance(full_amplitude, np.ndarray) else list(full_amplitude)
    # Voice (i, j) of this tile is voice (k, j) of full tile ``slab``: (slab, k) per i.
    full_voice = [(f, k) for f in fulls for k in range(f.shape[0])]
    if len(full_voice) != len(ky) or any(f.shape[1:] != (len(kx), ny, nx) for f in fulls):
        raise ValueError(f"the full tiles {[f.shape for f in fulls]} do not hold the "
                         f"({len(ky)}, {len(kx)}, {ny}, {nx}) voices of this tile")
    _load_tile_kernels()  # (numba's loads out of the timers: they time the voices' work)
    t_coarse = t_interp = 0.0
    max_diff = max_amp = 0.0
    path = Path(path)
    step = max(1, _TILE_BLOCK_BYTES // (4 * max(nx, 1)))
    amp = np.empty((min(step, ny), nx), dtype=np.float32)
    ref = np.empty_like(amp)
    # Every voice's coarse samples in the same two buffers, sized for the largest voice.
    largest = max((math.prod(_coarse_shape(ny, nx, int(a), int(b), gamma, n_sd))
                   for a in ky for b in kx), default=0)  # (a surplus tile holds none)
    voice128 = np.empty(largest, np.complex128)
    voice_re, voice_im = np.empty(largest, np.float32), np.empty(largest, np.float32)
    voice64 = np.empty(largest, np.complex64)
    with atomic_path(path) as tmp:
        mm = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float32,
                                       shape=(len(ky), len(kx), ny, nx))
        offset = mm.offset
        del mm  # header on disk; voices go in by positioned writes (not in RSS)
        with open(tmp, "r+b") as fh:
            for i, a in enumerate(ky):
                full, k = full_voice[i]
                for j, b in enumerate(kx):  # one voice at a time, by blocks of rows
                    c0 = time.process_time()
                    # interpolate_voice's complex64 voice, as the surrogates' voices are made
                    my, mx = _coarse_shape(ny, nx, int(a), int(b), gamma, n_sd)
                    re, im = voice_re[:my * mx], voice_im[:my * mx]
                    _coarse_voice_parts(spec, int(a), int(b), gamma, n_sd, re, im, voice128)
                    c = voice64[:my * mx].reshape(my, mx)
                    c.real, c.imag = re.reshape(my, mx), im.reshape(my, mx)
                    t_coarse += time.process_time() - c0
                    at = 4 * ny * nx * (i * len(kx) + j)
                    full_at = 4 * ny * nx * (k * len(kx) + j)
                    block_amp, block_diff = [], []  # each block's largest, then the voice's
                    for y0 in range(0, ny, step):
                        y1 = min(y0 + step, ny)
                        part, want = amp[:y1 - y0], ref[:y1 - y0]
                        c1 = time.process_time()
                        _interpolate_rows(c, (ny, nx), y0, y1, part)
                        t_interp += time.process_time() - c1
                        pwrite_all(fh.fileno(), part, offset + at + 4 * nx * y0)
                        read_mapped(full, full_at + 4 * nx * y0, want)
                        block_amp.append(want.max())
                        np.subtract(want, part, out=want)  # |full - band-limited|, in place
                        block_diff.append(np.abs(want, out=want).max())
                    # A voice's largest as the whole voice's max (a NaN anywhere makes it NaN),
                    # then over voices as before.
                    max_amp = max(max_amp, float(np.max(block_amp)))
                    max_diff = max(max_diff, float(np.max(block_diff)))
    return {"cpu_seconds_coarse": t_coarse, "cpu_seconds_interpolation": t_interp,
            "max_abs_difference": max_diff, "max_amplitude": max_amp}


def _load_tile_kernels() -> None:
    """Load write_sparse_tile's compiled kernels (the coarse voice's passes, the interpolation)
    on a 4 x 4 field with the same signatures, before its timers start: their first call loads
    them from numba's cache (0.1-0.3 CPU s), which would otherwise count as the coarse voices'
    or the interpolation's time (sparse.timing.json's speed-ups)."""
    spec = HermitianSpectrum(np.cos(np.arange(16.0)).reshape(4, 4))
    my, mx = _coarse_shape(4, 4, 1, 1, 1.0, 5.0)
    re, im = np.empty(my * mx, np.float32), np.empty(my * mx, np.float32)
    _coarse_voice_parts(spec, 1, 1, 1.0, 5.0, re, im, np.empty(my * mx, np.complex128))
    c = np.empty((my, mx), np.complex64)
    c.real, c.imag = re.reshape(my, mx), im.reshape(my, mx)
    _interpolate_rows(c, (4, 4), 0, 4, np.empty((4, 4), np.float32))


# Bytes of a block of interpolated (and of full) rows in write_sparse_tile: 2 MB (an F3 voice
# in one block, a Penobscot one in two, a 2048 x 2048 one in eight).
_TILE_BLOCK_BYTES = 2 * 2**20


def redundancy(shape: Sequence[int], ky: Sequence[int], kx: Sequence[int], gamma: float, *,
               n_sd: float) -> dict[str, float]:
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


def dominant_comparison(sparse_cube, first_full: np.ndarray, *, gamma: float, n_sd: float,
                        memory_mb: float, tiles: Sequence[dict[str, Any]]
                        ) -> tuple[dict[str, float], np.ndarray]:
    """The band-limited cube's dominant peak against the full cube's, pixel by pixel.

    ``sparse_cube`` is the gathered band-limited tiles (an
    :class:`~ipsw9.seismic.stransform.STCube`); ``first_full`` (2, Ny, Nx) the full cube's
    rank-0 ``ky, kx`` (cycles/sample, from ``peaks.parquet``); ``tiles`` the band-limited
    tiles' ``band_limited`` records (largest difference and amplitude).  The dominant peak of the
    band-limited voices is the first pick of Gaussian subtraction, as rank 0 of the full cube's
    peaks.  Peaks at ``k`` and at its mirror ``-k`` are the same peak (``kx = 0`` line): the
    distance is sign-free.  Returns the agreement statistics and the array ``(5, Ny, Nx)``: full
    ``ky, kx``, band-limited ``ky, kx`` and their distance (cycles/sample).
    """
    from ipsw9.seismic.peaks import peaks_from_cube

    ny, nx = sparse_cube.shape[2:]
    # The first pick's position comes before any width is fitted, so the derived widths
    # (cheaper Gaussians for the width that is not used here) leave it the same, bit for bit.
    ps = peaks_from_cube(sparse_cube, 1, method="subtraction", memory_mb=memory_mb,
                         derived_widths=True)
    d_sparse = np.stack([ps.ky[:, 0], ps.kx[:, 0]]).reshape(2, ny, nx)
    d_full = np.asarray(first_full, dtype=float)
    ky = np.asarray(sparse_cube.meta["ky_index"])
    kx = np.asarray(sparse_cube.meta["kx_index"])
    step = float(np.diff(ky).min() / ny)
    dk = np.hypot(*(d_full - d_sparse))
    dk = np.minimum(dk, np.hypot(d_full[0] + d_sparse[0], d_full[1] - d_sparse[1]))
    red = redundancy((ny, nx), ky, kx, gamma, n_sd=n_sd)
    rel = max(b["max_abs_difference"] for b in tiles) / max(b["max_amplitude"] for b in tiles)
    stats = {
        "n_sd": n_sd,
        **{f"redundancy_{k}": v for k, v in red.items()},
        "max_relative_amplitude_difference": rel,
        "dominant_agreement_within_half_step": float((dk <= 0.5 * step).mean()),
        "dominant_agreement_within_one_step": float((dk <= step + 1e-12).mean()),
        "median_dominant_difference_cps": float(np.median(dk)),
        "ky_step_cps": step,
    }
    return stats, np.concatenate([d_full, d_sparse, dk[None]])


def band_limited_speed(full_timings: Sequence[dict[str, Any]],
                       band_timings: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """CPU seconds (summed over tiles) of the transform's compute (no disk writes, from its
    tiles' timing files) against the band-limited voices' coarse FFTs (+ interpolation), and
    the speed-ups."""
    t_full = sum(t["cpu_seconds_compute"] for t in full_timings)
    t_coarse = sum(t["cpu_seconds_coarse"] for t in band_timings)
    t_interp = t_coarse + sum(t["cpu_seconds_interpolation"] for t in band_timings)
    return {"seconds_full": t_full, "seconds_coarse": t_coarse,
            "seconds_coarse_plus_interpolation": t_interp,
            "seconds_are": "CPU seconds summed over the tiles: the transform's compute (no disk "
                           "writes) vs the band-limited voices' coarse FFTs (+ interpolation)",
            "speedup_coarse": t_full / max(t_coarse, 1e-9),
            "speedup_with_interpolation": t_full / max(t_interp, 1e-9)}


class BandLimitedVoices:
    """The band-limited voices of an image held on their coarse grids, read like a cube.

    Each voice ``(ky[i], kx[j])`` is kept as its complex coarse samples (:func:`_coarse_voice`,
    ``n_sd`` standard deviations of its window: the non-redundant representation of section
    3.6, :func:`redundancy` times smaller than the cube); :meth:`rows` interpolates a block of
    image rows of every voice to the full grid (two taps per axis, as
    :func:`interpolate_voice`) and returns the amplitudes ``(nky, nkx, rows, Nx)`` float32.
    It has the attributes :func:`~ipsw9.seismic.peaks.peaks_from_cube` reads of an
    :class:`~ipsw9.seismic.stransform.STCube` (``shape``, ``rows``, ``ky_cps``, ``kx_cps``,
    ``meta["gamma"]``), so the peaks of a field are picked without its cube ever being written:
    the layer test's surrogates (:func:`~ipsw9.seismic.layers.surrogate_attributes`).
    With ``workdir`` the coarse voices are held in a deleted temporary file there, laid out by
    bands of image rows (each band the coarse rows of every voice it reads), mapped into memory
    and given back to the file band by band as the blocks move down the image (fields whose
    coarse voices exceed a job's memory: 790 MB at 2048 x 2048 with 41 x 9 voices); the same
    bits.
    """

    def __init__(self, image: np.ndarray | HermitianSpectrum, ky: Sequence[int],
                 kx: Sequence[int], gamma: float, *, n_sd: float,
                 workdir: str | os.PathLike[str] | None = None) -> None:
        # The spectrum as its Hermitian half (the same voices, bit for bit): a 2048 x 2048
        # surrogate's voices took its whole 67 MB.  A caller that makes it from the field
        # (``image`` a HermitianSpectrum) need not hold the field beside the voices.
        spec = image if isinstance(image, HermitianSpectrum) else HermitianSpectrum(image)
        self.image_shape = spec.shape
        ny, nx = spec.shape
        # (0-d arrays as their numpy scalars, of the same type: the cached plans' keys)
        gamma, n_sd = (v[()] if isinstance(v, np.ndarray) else v for v in (gamma, n_sd))
        self.ky_index = np.asarray(ky, dtype=np.int64)
        self.kx_index = np.asarray(kx, dtype=np.int64)
        self.ky_cps = self.ky_index / ny
        self.kx_cps = self.kx_index / nx
        self.meta = {"gamma": gamma, "n_sd": n_sd, "ky_index": self.ky_index.tolist(),
                     "kx_index": self.kx_index.tolist()}
        # Every voice's complex64 samples as real and imaginary parts in two flat float32
        # buffers, filled voice by voice: memory of the coarse voices once.  The layout
        # (:func:`_band_layout`): in memory, voice after voice, each whole; with ``workdir``
        # (fields whose coarse voices exceed the job's memory) the buffers are unlinked
        # temporary files mapped into memory and laid out band-major: for each of DISK_BANDS
        # bands of image rows, the coarse rows of every voice that band reads, so that a block
        # touches one band's pages (the kernel maps 64 KB around each page fault: voice-major,
        # a block of a few rows mapped a third of Penobscot's voices).  The pages of the bands
        # already read are given back (:meth:`_release`): memory of a band, not of every
        # coarse voice.  The grids, taps and layout are the geometry's (:func:`_voices_geometry`).
        bands = 1 if workdir is None else min(DISK_BANDS, ny)
        geo = _voices_geometry(ny, nx, tuple(self.ky_index.tolist()),
                               tuple(self.kx_index.tolist()), gamma, n_sd, bands)
        nv = geo.height.size
        self._height, self._width = geo.height, geo.width
        self._ytaps, self._xtaps = geo.ytaps, geo.xtaps
        self._band_edges, self._band_of_row = geo.band_edges, geo.band_of_row
        self._base, self._first = geo.base, geo.first
        total = geo.total
        self._maps: list[Any] = []
        self._released_below = 0  # bands whose pages were given back
        # On disk the voices go in by positioned writes, a group of voices (1/WRITE_GROUPS of
        # them) at a time: a band's rows of consecutive voices are consecutive in the file, so
        # a group is one write per band; the file is mapped once written.  Writing through the
        # mapping instead costs a page fault a page (+0.35 s a F3 surrogate).
        files = [] if workdir is None else [self._file(total, workdir) for _ in range(2)]
        if not files:
            self._re, self._im = (np.empty(total, np.float32) for _ in range(2))
        group = max(1, nv // WRITE_GROUPS) if files else nv
        try:
            self._fill(spec, gamma, n_sd, bands, geo.band_rows, files, group)
        except BaseException:
            for fd in files:  # not yet mapped: the descriptors are all that hold the files
                os.close(fd)
            raise
        if files:
            self._re, self._im = (self._map(fd, total) for fd in files)

    def _fill(self, spec: HermitianSpectrum, gamma: float, n_sd: float, bands: int,
              band_rows: tuple[tuple[slice | np.ndarray, ...], ...], files: list[int],
              group: int) -> None:
        """Compute every coarse voice from the image's spectrum ``spec`` and put its bands'
        rows in place: into the buffers in memory, or written to ``files`` (real, imaginary)
        ``group`` voices at a time (``band_rows[v][band]`` the coarse rows of voice ``v`` that
        ``band`` stores, :func:`_voices_geometry`)."""
        nv = self._height.size
        pending: list[list[tuple[np.ndarray, np.ndarray]]] = []
        # Every voice's spectrum block in one buffer, sized for the largest voice (a new one
        # each voice fragments the heap).
        buffer = np.empty(int((self._height * self._width).max(initial=0)), np.complex128)
        v = 0
        for a in self.ky_index:
            for b in self.kx_index:
                m, n = int(self._height[v]), int(self._width[v])
                if not files:  # in memory: one band, every voice stored whole (_band_layout)
                    o = int(self._base[0, v])
                    _coarse_voice_parts(spec, int(a), int(b), gamma, n_sd,
                                        self._re[o:o + m * n], self._im[o:o + m * n], buffer)
                    v += 1
                    continue
                # The voice's complex64 parts, then each band's rows of them.
                re, im = np.empty(m * n, np.float32), np.empty(m * n, np.float32)
                _coarse_voice_parts(spec, int(a), int(b), gamma, n_sd, re, im, buffer)
                re, im = re.reshape(m, n), im.reshape(m, n)
                # (a band's run of rows is a view; only a run that wraps round is a copy)
                parts = [(re[rows].ravel(), im[rows].ravel()) for rows in band_rows[v]]
                pending.append(parts)
                v += 1
                if v % group == 0 or v == nv:
                    v0 = v - len(pending)
                    for band in range(bands):
                        at = 4 * int(self._base[band, v0])
                        for fd, plane in zip(files, (0, 1)):  # real, imaginary
                            _pwritev_all(fd, [p[band][plane] for p in pending], at)
                    pending = []

    @staticmethod
    def _file(n: int, workdir: str | os.PathLike[str]) -> int:
        """An unlinked temporary file of ``n`` float32 under ``workdir``, open: its descriptor."""
        import tempfile

        fd, name = tempfile.mkstemp(dir=workdir, prefix="coarse_voices_", suffix=".f32")
        os.unlink(name)  # the descriptor (then the mapping) keeps it: nothing is left behind
        try:
            # Allocated now: a full disk is an OSError here, not a SIGBUS when a page is read.
            os.posix_fallocate(fd, 0, max(1, 4 * n))
        except BaseException:
            os.close(fd)
            raise
        return fd

    def _map(self, fd: int, n: int) -> np.ndarray:
        """The written file ``fd`` mapped into memory as ``n`` float32 (the descriptor closed)."""
        import mmap

        try:
            m = mmap.mmap(fd, max(1, 4 * n))
        finally:
            os.close(fd)
        # A block reads a few coarse rows of every voice of its band: no read-ahead around it.
        m.madvise(mmap.MADV_RANDOM)
        self._maps.append(m)
        return np.frombuffer(m, np.float32, count=n)

    def _release(self, lo: int = 0, hi: int | None = None) -> None:
        """Give the mapped buffers' pages of samples ``[lo, hi)`` back to the file (all of them
        by default): out of the process's memory, still in the file (a shared mapping keeps
        its data); a no-op in memory.  ``madvise`` is Linux's and the BSDs'."""
        import mmap

        start = (4 * lo) // mmap.PAGESIZE * mmap.PAGESIZE
        for m in self._maps:
            stop = len(m) if hi is None else min(len(m), 4 * hi)
            if stop > start:
                m.madvise(mmap.MADV_DONTNEED, start, stop - start)

    def coarse_voice(self, i: int, j: int) -> np.ndarray:
        """Voice ``(ky[i], kx[j])`` on its coarse grid, complex64 ``(My, Mx)`` (gathered from
        the bands' rows when laid out band-major)."""
        v = i * self.kx_index.size + j
        m, n = int(self._height[v]), int(self._width[v])
        c = np.empty((m, n), np.complex64)
        for band in range(self._base.shape[0]):
            o, lo = self._base[band, v], self._first[band, v]
            if lo < 0:  # stored whole
                c.real = self._re[o:o + m * n].reshape(m, n)
                c.imag = self._im[o:o + m * n].reshape(m, n)
                return c
            hi = int(self._ytaps[0][v, self._band_edges[band + 1] - 1]) + 1
            rows = np.arange(lo, hi + 1) % m
            c.real[rows] = self._re[o:o + rows.size * n].reshape(-1, n)
            c.imag[rows] = self._im[o:o + rows.size * n].reshape(-1, n)
        return c

    @property
    def shape(self) -> tuple[int, int, int, int]:
        return (self.ky_index.size, self.kx_index.size, *self.image_shape)

    @property
    def nbytes(self) -> int:
        return self._re.nbytes + self._im.nbytes

    def rows(self, y0: int, y1: int, out: np.ndarray | None = None) -> np.ndarray:
        """Amplitudes of image rows ``[y0, y1)`` of every voice, ``(nky, nkx, y1 - y0, Nx)``
        float32 (in ``out``'s memory when given, as ``STCube.rows``)."""
        nx = self.image_shape[1]
        nky, nkx = self.ky_index.size, self.kx_index.size
        r = y1 - y0
        n = nky * nkx * r * nx
        block = (np.empty(n, np.float32) if out is None else out.reshape(-1)[:n]).reshape(
            nky, nkx, r, nx)
        if self._maps and r:  # the bands above this block are read: their pages go back
            band = int(self._band_of_row[y0])
            if band > self._released_below:
                self._release(0, int(self._base[band, 0]))
                self._released_below = band
        if _rows_compiled is not None:  # both passes of every voice in one compiled call
            _rows_compiled(self._re, self._im, self._base, self._first, self._band_of_row,
                           self._width, *self._ytaps, *self._xtaps, y0, y1,
                           block.reshape(nky * nkx, r, nx))
        else:
            self._rows_numpy(y0, y1, block)
        return block

    def _rows_numpy(self, y0: int, y1: int, block: np.ndarray) -> np.ndarray:
        """:meth:`rows` voice by voice, the y pass in numpy (the reference of the compiled
        reader, which computes the same float32 operations in the same order)."""
        ny, nx = self.image_shape
        for i in range(self.ky_index.size):
            for j in range(self.kx_index.size):  # a voice per iteration, over the block's pixels
                c = self.coarse_voice(i, j)
                a0, a1, fy = (t[y0:y1] for t in _taps(ny, c.shape[0]))
                b0, b1, fx = _taps(nx, c.shape[1])
                part = c[a0] * (1 - fy)[:, None] + c[a1] * fy[:, None]  # (r, Mx)
                _columns_abs(part, b0, b1, fx, block[i, j])
        return block


def _columns_abs_numpy(part: np.ndarray, b0: np.ndarray, b1: np.ndarray, fx: np.ndarray,
                       out: np.ndarray) -> None:
    """``out = |part[:, b0] (1 - fx) + part[:, b1] fx|``: the second interpolation pass and the
    amplitude (the reference for the compiled one)."""
    np.abs(part[:, b0] * (1 - fx)[None, :] + part[:, b1] * fx[None, :], out=out)


def _columns_abs_kernel(part, b0, b1, fx, out):  # pragma: no cover - compiled
    r, n = out.shape
    for y in range(r):
        for x in range(n):
            w = fx[x]
            v = part[y, b0[x]] * (1 - w) + part[y, b1[x]] * w
            out[y, x] = math.sqrt(v.real * v.real + v.imag * v.imag)


def _pwritev_all(fd: int, arrays: Sequence[np.ndarray], offset: int) -> None:
    """Write the bytes of the contiguous arrays ``arrays``, one after the other, at ``offset``
    of file ``fd``, all of them: one ``pwritev`` (no concatenated copy) where the platform has
    it, else one ``pwrite`` of their concatenation."""
    if not hasattr(os, "pwritev"):
        pwrite_all(fd, np.concatenate(arrays), offset)
        return
    views = [memoryview(a).cast("B") for a in arrays if a.size]
    try:
        limit = max(16, int(os.sysconf("SC_IOV_MAX")))  # buffers a call (Linux 1024)
    except (ValueError, OSError):
        limit = 16  # POSIX's least
    while views:
        batch = views[:limit]
        n = os.pwritev(fd, batch, offset)
        offset += n
        while views and n >= views[0].nbytes:  # the buffers written whole
            n -= views[0].nbytes
            views.pop(0)
        if n:  # one written in part
            views[0] = views[0][n:]


class _VoicesGeometry(NamedTuple):
    """What :class:`BandLimitedVoices` needs of its field's shape and voices, not of its
    values (:func:`_voices_geometry`).  Shared by every instance of that geometry, so never
    written; not flagged read-only, as numba would type (and compile) its kernels apart for
    read-only arrays."""

    height: np.ndarray  # (nvoices,) int64: each voice's coarse rows My
    width: np.ndarray  # (nvoices,) int64: its coarse columns Mx
    ytaps: tuple[np.ndarray, np.ndarray, np.ndarray]  # (nvoices, Ny): first, second, weight
    xtaps: tuple[np.ndarray, np.ndarray]  # (nvoices, Nx): first tap, weight
    band_edges: np.ndarray  # (bands + 1,) image rows
    band_of_row: np.ndarray  # (Ny,) int32
    base: np.ndarray  # (bands, nvoices) int64: _band_layout's
    first: np.ndarray
    stored_rows: np.ndarray
    total: int  # samples of each buffer
    band_rows: tuple[tuple[slice | np.ndarray, ...], ...]  # [v][band]: the rows it stores


@lru_cache(maxsize=2, typed=True)
def _voices_taps(ny: int, nx: int, ky: tuple[int, ...], kx: tuple[int, ...], gamma: float,
                 n_sd: float) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...],
                                       tuple[np.ndarray, ...]]:
    """Each voice's coarse rows and columns ``(nvoices,)`` (int64) and its interpolation taps
    packed ``(nvoices, Ny)`` (first, second, weight) and ``(nvoices, Nx)`` (first, weight), for
    :func:`_voices_geometry`."""
    shapes = [_coarse_shape(ny, nx, a, b, gamma, n_sd) for a in ky for b in kx]
    nv = len(shapes)
    height = np.array([m for m, _ in shapes], dtype=np.int64)
    width = np.array([n for _, n in shapes], dtype=np.int64)
    # Each voice's interpolation taps packed (nvoices, N) for the compiled reader (both per
    # row, the first per column); tap indices as int32 (coarse grids are far below 2**31
    # samples): ~40% less memory for the packed taps than int64, ~5 MB of a Penobscot
    # surrogate job's budget.
    ty = [_taps(ny, m) for m, _ in shapes]
    tx = [_taps(nx, n) for _, n in shapes]
    tap_type = (np.int32, np.int32, np.float32)
    ytaps = tuple(np.array([t[k] for t in ty], dtype=tap_type[k]).reshape(nv, ny)
                  for k in range(3))
    # The x pass needs each pixel's first tap and weight only: the second tap is the next
    # coarse sample, periodically (_taps), which the compiled reader pairs with the first.
    xtaps = tuple(np.array([t[k] for t in tx], dtype=tap_type[k]).reshape(nv, nx)
                  for k in (0, 2))
    return height, width, ytaps, xtaps


@lru_cache(maxsize=4, typed=True)
def _voices_geometry(ny: int, nx: int, ky: tuple[int, ...], kx: tuple[int, ...], gamma: float,
                     n_sd: float, bands: int) -> _VoicesGeometry:
    """The coarse grids, interpolation taps and band layout of the voices ``ky x kx`` of an
    ``(ny, nx)`` field held in ``bands`` bands: the same for every field of that shape, so
    the layer test's surrogates (one shape, one voice grid) work them out once a job and not
    once a surrogate (~0.03 CPU s of an F3 surrogate).  Cached for four geometries: a job's
    surrogates and the kernels' 16 x 16 warm-up (:func:`ipsw9.seismic.layers.
    _load_surrogate_kernels`) take two, and a job whose surrogates go some to memory (one
    band), some to disk, three: the taps, which do not depend on the bands, are cached apart
    (:func:`_voices_taps`) and held once.  Typed, as :func:`_voice_plan`: ``gamma`` and
    ``n_sd`` as the voices get them (a float32 gamma computes in float32)."""
    height, width, ytaps, xtaps = _voices_taps(ny, nx, ky, kx, gamma, n_sd)
    nv = height.size
    band_edges = np.linspace(0, ny, bands + 1).round().astype(np.int64)
    band_of_row = (np.searchsorted(band_edges, np.arange(ny), side="right") - 1).astype(np.int32)
    base, first, stored = _band_layout(ytaps[0], height, width, band_edges)
    total = int((stored * width[None, :]).sum())
    # A band's rows of a voice: all of them, a run (a slice: a view of the voice, no copy)
    # or, where the run wraps round past the last coarse row, their indices.
    band_rows = tuple(
        tuple(slice(None) if first[band, v] < 0 else
              slice(int(first[band, v]), int(first[band, v] + stored[band, v]))
              if first[band, v] + stored[band, v] <= height[v] else
              np.arange(first[band, v], first[band, v] + stored[band, v]) % height[v]
              for band in range(bands))
        for v in range(nv))
    return _VoicesGeometry(height, width, ytaps, xtaps, band_edges, band_of_row, base, first,
                           stored, total, band_rows)


def _band_layout(ya0: np.ndarray, height: np.ndarray, width: np.ndarray,
                 band_edges: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where each voice's coarse rows go in :class:`BandLimitedVoices`' buffers, band-major.

    ``ya0`` (nvoices, Ny) the first interpolation tap of every image row (non-decreasing in
    the row; the second is the next coarse row, periodically); ``band_edges`` (bands + 1,)
    image rows.  Band ``b`` of voice ``v`` stores coarse rows ``first[b, v] ..`` (``stored[b,
    v]`` rows, periodically: the last band's second tap of the last row is row 0), or the
    whole voice (``first = -1``) where the band reads all its rows; ``base[b, v]`` is its
    first sample.  One band: every voice whole, voice after voice.
    Returns ``base`` (int64), ``first`` (int64), ``stored`` (int64), each (bands, nvoices).
    """
    nb = band_edges.size - 1
    lo = ya0[:, band_edges[:-1]].T.astype(np.int64)  # (bands, nvoices): taps non-decreasing
    hi = ya0[:, band_edges[1:] - 1].T.astype(np.int64) + 1
    rows = hi - lo + 1
    whole = rows >= height[None, :]
    first = np.where(whole, -1, lo)
    stored = np.where(whole, height[None, :], rows)
    sizes = (stored * width[None, :]).ravel()  # band-major
    base = np.concatenate([[0], np.cumsum(sizes)[:-1]]).reshape(nb, -1).astype(np.int64)
    return base, first, stored


def _rows_kernel(re, im, base, first, band_of_row, width, ya0, ya1, yf, xb0, xf, y0, y1,
                 out):  # pragma: no cover - compiled
    # BandLimitedVoices.rows for every voice v: out[v, y - y0, x] = |W_y c_v W_x^T| by two
    # taps per axis, real and imaginary parts apart (the same products and sums as complex
    # times a real weight, bit for bit) so the x pass is SIMD.  Row y's taps are read from
    # its band's copy of the voice (_band_layout): the whole voice, or its rows from first on.
    # The x pass's second tap is the first's next coarse sample, periodically (_taps: xb1 =
    # (xb0 + 1) mod Mx), so it is not passed.
    nv, _, nx = out.shape
    f32 = np.float32
    one = f32(1.0)
    # Each row's two taps gathered into contiguous rows first, so that the arithmetic below
    # runs over contiguous memory (SIMD): 15% less time for the same bits.  The taps are
    # gathered as pairs: the y pass lays the row's samples out (c[q], c[q + 1 mod Mx]) for
    # every q, so that one 64-bit gather fetches both taps of a pixel (half the gathered
    # elements: the F3 surrogate's rows 0.34-0.39 -> 0.26-0.29 CPU s, the same bits).
    pair_r = np.empty(2 * width.max(), np.float32)
    pair_i = np.empty(2 * width.max(), np.float32)
    pair_r64 = pair_r.view(np.uint64)
    pair_i64 = pair_i.view(np.uint64)
    tap_r = np.empty(2 * nx, np.float32)  # (c[a], c[a + 1]) of each pixel, real parts
    tap_i = np.empty(2 * nx, np.float32)
    tap_r64 = tap_r.view(np.uint64)
    tap_i64 = tap_i.view(np.uint64)
    for v in range(nv):
        m = width[v]
        for y in range(y0, y1):
            w = yf[v, y]
            w1 = one - w
            band = band_of_row[y]
            o = base[band, v]
            lo = first[band, v]
            if lo < 0:
                r0 = o + ya0[v, y] * m
                r1 = o + ya1[v, y] * m
            else:
                r0 = o + (ya0[v, y] - lo) * m
                r1 = r0 + m
            for q in range(m):
                cr = re[r0 + q] * w1 + re[r1 + q] * w
                ci = im[r0 + q] * w1 + im[r1 + q] * w
                # c[q] opens pair q and closes pair q - 1 (the last pair for q = 0: the last
                # sample's next one is the first)
                closes = 2 * q - 1 if q > 0 else 2 * m - 1
                pair_r[2 * q] = cr
                pair_r[closes] = cr
                pair_i[2 * q] = ci
                pair_i[closes] = ci
            for x in range(nx):
                a = xb0[v, x]
                tap_r64[x] = pair_r64[a]
                tap_i64[x] = pair_i64[a]
            for x in range(nx):  # in float64, as _columns_abs (its weights are 1 - w)
                u = float(xf[v, x])
                u1 = 1.0 - u
                vr = tap_r[2 * x] * u1 + tap_r[2 * x + 1] * u
                vi = tap_i[2 * x] * u1 + tap_i[2 * x + 1] * u
                out[v, y - y0, x] = math.sqrt(vr * vr + vi * vi)


def _voice_spectrum_kernel(spec, rows, mirror_rows, cols, h, nx, gy, gx,
                           out):  # pragma: no cover - compiled
    # out = F[rows][:, cols] * gy[:, None] * gx[None, :] as numpy computes it, F the whole
    # spectrum: spec's columns c < h are F's, a column c >= h is the conjugate of column nx - c
    # at the mirrored row (HermitianSpectrum; h = nx for a whole spectrum).  Each product is
    # complex times (g + 0j), (zr g - zi 0) + (zr 0 + zi g) i, the zeros' products kept (they
    # decide the signed zeros; no fast-math, so the compiler keeps them).
    zero = 0.0
    for i in range(rows.size):
        g = gy[i]
        r = rows[i]
        q = mirror_rows[i]
        for j in range(cols.size):
            c = cols[j]
            if c < h:
                z = spec[r, c]
                zr = z.real
                zi = z.imag
            else:
                z = spec[q, nx - c]
                zr = z.real
                zi = -z.imag
            tr = zr * g - zi * zero
            ti = zr * zero + zi * g
            w = gx[j]
            out[i, j] = complex(tr * w - ti * zero, tr * zero + ti * w)


def _voice_samples_kernel(c, scale, inv, re, im):  # pragma: no cover - compiled
    # re + i im = complex64((c * scale) / n) as numpy computes it, inv = 1 / n: the product by
    # (scale + 0j) as in _voice_spectrum_kernel, the division by (n + 0j) by Smith's method
    # (ratio 0 / n = +0, then times 1 / (n + 0 * 0)), each part rounded to float32.
    zero = 0.0
    m, n = c.shape
    for i in range(m):
        for j in range(n):
            z = c[i, j]
            cr = z.real
            ci = z.imag
            ar = cr * scale - ci * zero
            ai = cr * zero + ci * scale
            re[i * n + j] = np.float32((ar + ai * zero) * inv)
            im[i * n + j] = np.float32((ai - ar * zero) * inv)


try:  # one pass instead of five full-size temporaries; numpy where numba is missing
    import numba

    _columns_abs = numba.njit(cache=True, nogil=True)(_columns_abs_kernel)
    _rows_compiled = numba.njit(cache=True, nogil=True)(_rows_kernel)
    _voice_spectrum = numba.njit(cache=True, nogil=True)(_voice_spectrum_kernel)
    _voice_samples = numba.njit(cache=True, nogil=True)(_voice_samples_kernel)
except ImportError:  # pragma: no cover
    _columns_abs = _columns_abs_numpy
    _rows_compiled = None
    _voice_spectrum = _voice_samples = None

