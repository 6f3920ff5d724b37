"""The S-transform (Stockwell transform) of a section, eq. (3.1) with an isotropic window.

Definition (issue 5), for an image ``h[y, x]`` of shape ``(Ny, Nx)`` with 2D DFT ``H[p, q]`` and a
voice given by integer DFT indices ``(ky, kx)``, normalised ``nu = (ky/Ny, kx/Nx)`` cycles/sample::

    S[ky, kx; y, x] = (1/(Ny Nx)) sum_{p,q} H[(p+ky) mod Ny, (q+kx) mod Nx] G(p, q)
                      exp(+2 pi i (p y/Ny + q x/Nx)),
    G(p, q) = exp(-2 pi^2 gamma^2 ((p'/Ny)^2 + (q'/Nx)^2) / |nu|^2),

``p', q'`` the signed frequency indices and ``S = mean(h)`` for ``nu = 0``.  In the space domain
this is eq. (3.1): ``h`` times the carrier ``exp(-2 pi i k.x')`` smoothed by the periodic Gaussian
window ``w = IDFT(G)`` whose width scales as ``gamma / |nu|``.  It follows that
``sum_{y,x} S[k; y, x] = H[k]`` and, for a real image, ``S[-k] = conj(S[k])``.

Every voice costs at most one inverse FFT of the image size (the floor of the algorithm), less
for the low voices whose window is narrow: the FFT is pruned to the window's support
(measured against bare ``ifft2`` calls in ``benchmarks/seismic_stransform.py``).  The full 4D cube is streamed voice by voice to disk
(:func:`write_cube`) as float32 amplitude (and optionally phase) on the half plane ``kx >= 0``,
and read back one pixel's local spectrum or one voice at a time (:class:`STCube`).

Every pixel's local spectrum is on the same wavevector grid (the voices), which answers the
chapter's issue 3 (section 3.6) about position grids that change with the wavevector.
"""

from __future__ import annotations

import contextlib
import operator
import os
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from ipsw9.io import atomic_path, pread_exact, read_json, read_mapped, write_json
from ipsw9.seismic.resources import resident_set_bytes


class _SciPyFFT:
    """``scipy.fft``, imported on first use: jobs that only read a cube (the peak tiles, the
    gathers, the explorer) then skip its import (with scipy.special, ~0.4 CPU s per job)."""

    def __getattr__(self, name: str) -> Any:
        import scipy.fft

        return getattr(scipy.fft, name)


sfft = _SciPyFFT()

__all__ = [
    "STCube",
    "merge_tile_sidecars",
    "open_cube",
    "split_voices",
    "stransform1d",
    "stransform2d",
    "stransform2d_reference",
    "stransform2d_spatial",
    "stransform_stack",
    "voice_grid",
    "window",
    "write_cube",
    "write_tile_index",
]

CUBE_FORMAT = "ipsw9.seismic.stcube/1"
WORK_BYTES = 32 << 20  # cap on the per-batch work buffers of write_cube
TILES_FORMAT = "ipsw9.seismic.stcube-tiles/1"


def window(n: int, nu2: float, gamma: float = 1.0, dtype: type = np.float64) -> np.ndarray:
    """One axis of the separable Gaussian ``G``: ``exp(-2 pi^2 gamma^2 (p'/n)^2 / |nu|^2)``.

    ``n`` samples on the axis (signed frequency order of ``fftfreq``); ``nu2 = |nu|^2`` in
    (cycles/sample)^2.  For ``nu2 == 0`` this is the Kronecker delta at ``p' = 0`` (so the voice
    ``nu = 0`` is the mean).  ``G(p, q) = window(Ny)[p] * window(Nx)[q]``.
    """
    f = sfft.fftfreq(n)
    if nu2 == 0:
        return (f == 0).astype(dtype)
    return np.exp(-2 * np.pi**2 * gamma**2 * f**2 / nu2).astype(dtype)


def _axis_window(n: int, nu2: np.ndarray, gamma: float, dtype: type) -> np.ndarray:
    """Windows for many voices at once: shape ``(len(nu2), n)``."""
    f2 = sfft.fftfreq(n) ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        g = np.exp(-2 * np.pi**2 * gamma**2 * f2[None, :] / nu2[:, None])
    zero = nu2 == 0
    if zero.any():
        g[zero] = (f2 == 0)[None, :]
    return g.astype(dtype)


def _as_index(k: Sequence[int] | np.ndarray, name: str) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(k))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1D array of integer DFT indices")
    if not np.issubdtype(arr.dtype, np.integer):
        if not np.all(arr == np.round(arr)):
            raise ValueError(f"{name} must hold integer DFT indices, got {arr[:5]}...")
        arr = arr.astype(np.int64)
    return arr.astype(np.int64)


def _complex_dtype(precision: str) -> type:
    if precision not in ("single", "double"):
        raise ValueError(f"precision must be 'single' or 'double', got {precision!r}")
    return np.complex64 if precision == "single" else np.complex128


def _check_image(image: np.ndarray) -> np.ndarray:
    arr = np.asarray(image)
    if arr.ndim != 2:
        raise ValueError(f"image must be 2D (rows = samples, columns = traces), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("image holds non-finite values")
    return arr


def _into(out: np.ndarray, result: np.ndarray) -> None:
    """``out[...] = result``, skipped where ``result`` is ``out`` itself: the second pass of a
    voice's inverse FFT runs in place (``overwrite_x``; pocketfft then transforms ``out``'s
    memory, the same values as out of place, tests/seismic/test_stransform.py), so the batch
    holds no second full-size complex array (33.5 MB a voice at 2048 x 2048 in single
    precision: the transform tiles there 218-267 -> 186-235 MB, within memory_mb 256)."""
    same = (result.__array_interface__["data"][0] == out.__array_interface__["data"][0]
            and result.strides == out.strides and result.shape == out.shape)
    if not same:
        out[...] = result


def _voice_batches(image: np.ndarray, kyv: np.ndarray, kxv: np.ndarray, gamma: float,
                   precision: str, batch: int, workers: int
                   ) -> Iterator[tuple[int, np.ndarray]]:
    """Yield ``(start, S)`` with ``S`` of shape ``(b, Ny, Nx)`` for consecutive voices.

    ``kyv, kxv`` are the flattened voice indices (same length).  ``image`` may be a stack
    ``(..., Ny, Nx)`` of equal images (the denoisers' tiles): ``S`` is then ``(b, ..., Ny, Nx)``,
    each image's voices by the same operations as alone.  The window ``G`` is separable
    and Gaussian, so ``H(p + k) G(p)`` vanishes (below ``tiny`` = 1e-3 of the precision's
    epsilon, relative to the peak of ``G``) outside a block of ``P`` rows and ``Q`` columns.
    Each voice is then a *pruned* 2D inverse FFT: the first 1D pass runs only over the ``P``
    non-zero rows (or ``Q`` columns, whichever is fewer), the second over the full image.  That
    is at most one full ``ifft2`` per voice and much less for the low voices; the result equals
    the definition to the working precision (the dropped terms are below its rounding).
    The shifted spectrum ``H[(p+ky) mod Ny, (q+kx) mod Nx]`` is a gather from the spectrum at
    the block's indices modulo the image's size (the same values as a gather from the spectrum
    tiled 2x2, without its three extra copies: 100 MB at 2048 x 2048 in single precision).  The yielded array is a work buffer, overwritten by the
    next batch: consumers copy (or reduce) it before asking for more.
    """
    if gamma <= 0:
        raise ValueError(f"gamma must be > 0, got {gamma}")
    *lead, ny, nx = image.shape  # a stack of equal images: the same voices of each at once
    cdt = _complex_dtype(precision)
    rdt = np.float32 if cdt is np.complex64 else np.float64
    tiny = 1e-3 * np.finfo(rdt).eps
    spec = sfft.fft2(image.astype(rdt, copy=False), workers=workers).astype(cdt, copy=False)
    nu2 = (kyv / ny) ** 2 + (kxv / nx) ** 2
    gy = _axis_window(ny, nu2, gamma, rdt)
    gx = _axis_window(nx, nu2, gamma, rdt)
    oy, ox = kyv % ny, kxv % nx
    out = np.empty((min(batch, len(kyv)), *lead, ny, nx), dtype=cdt)
    for start in range(0, len(kyv), batch):
        stop = min(start + batch, len(kyv))
        for j, v in enumerate(range(start, stop)):  # loop over voices, each a whole image
            rsel = np.flatnonzero(gy[v] > tiny)
            csel = np.flatnonzero(gx[v] > tiny)
            blk = spec[(..., *np.ix_((oy[v] + rsel) % ny, (ox[v] + csel) % nx))]
            blk *= gy[v][rsel][:, None]
            blk *= gx[v][csel][None, :]
            full = out[j]
            full[...] = 0
            if rsel.size <= csel.size:
                part = np.zeros((*lead, rsel.size, nx), dtype=cdt)
                part[..., csel] = blk
                full[..., rsel, :] = sfft.ifft(part, axis=-1, overwrite_x=True, workers=workers)
                _into(full, sfft.ifft(full, axis=-2, overwrite_x=True, workers=workers))
            else:
                part = np.zeros((*lead, ny, csel.size), dtype=cdt)
                part[..., rsel, :] = blk
                full[..., csel] = sfft.ifft(part, axis=-2, overwrite_x=True, workers=workers)
                _into(full, sfft.ifft(full, axis=-1, overwrite_x=True, workers=workers))
        yield start, out[: stop - start]


def stransform2d(image: np.ndarray, ky: Sequence[int], kx: Sequence[int], gamma: float = 1.0,
                 *, precision: str = "double", workers: int = 1) -> np.ndarray:
    """2D S-transform on the Cartesian product of voices ``ky x kx`` (eq. 3.1, issue 5).

    Parameters
    ----------
    image : (Ny, Nx) real (or complex) section.
    ky, kx : integer DFT indices of the voices (any sign; taken modulo Ny, Nx).
    gamma : window width factor (> 0): the Gaussian window's standard deviation is
        ``gamma / (2 pi |nu|)`` samples in space and ``|nu| / (2 pi gamma)`` cycles/sample in
        wavenumber.
    precision : ``"double"`` (complex128) or ``"single"`` (complex64).

    Returns
    -------
    complex array of shape ``(len(ky), len(kx), Ny, Nx)``.
    """
    arr = np.asarray(image)
    if arr.ndim != 2:  # (the stack checks the values, once)
        raise ValueError(f"image must be 2D (rows = samples, columns = traces), got {arr.shape}")
    return stransform_stack(arr, ky, kx, gamma, precision=precision, workers=workers)


def stransform_stack(images: np.ndarray, ky: Sequence[int], kx: Sequence[int],
                     gamma: float = 1.0, *, precision: str = "double", workers: int = 1
                     ) -> np.ndarray:
    """:func:`stransform2d` of every image of a stack ``(..., Ny, Nx)`` of equal images at once.

    Each image's voices are computed by the same operations as :func:`stransform2d` of it alone
    (the same bits, tested); one call per voice for the whole stack instead of one per image,
    which is what makes the denoisers' many small tiles affordable.

    Returns
    -------
    complex array of shape ``(len(ky), len(kx), ..., Ny, Nx)``.
    """
    images = np.asarray(images)
    if images.ndim < 2:
        raise ValueError(f"images must be a stack (..., Ny, Nx), got shape {images.shape}")
    if not np.all(np.isfinite(images)):
        raise ValueError("image holds non-finite values")
    kyi, kxi = _as_index(ky, "ky"), _as_index(kx, "kx")
    kyv, kxv = (g.ravel() for g in np.meshgrid(kyi, kxi, indexing="ij"))
    *lead, ny, nx = images.shape
    out = np.empty((kyv.size, *lead, ny, nx), dtype=_complex_dtype(precision))
    for start, s in _voice_batches(images, kyv, kxv, gamma, precision, 16, workers):
        out[start: start + len(s)] = s
    return out.reshape(kyi.size, kxi.size, *lead, ny, nx)


def stransform1d(signal: np.ndarray, k: Sequence[int], gamma: float = 1.0) -> np.ndarray:
    """1D S-transform (Stockwell, Mansinha & Lowe 1996 for ``gamma = 1``), same definition in 1D.

    ``S[k; t] = (1/N) sum_p H[(p+k) mod N] exp(-2 pi^2 gamma^2 p'^2 / k^2) exp(2 pi i p t / N)``,
    ``S = mean(h)`` for ``k = 0``.

    Parameters
    ----------
    signal : (N,) samples.
    k : integer DFT indices (voices).

    Returns
    -------
    complex128 array of shape ``(len(k), N)``.
    """
    h = np.asarray(signal)
    if h.ndim != 1:
        raise ValueError(f"signal must be 1D, got shape {h.shape}")
    if gamma <= 0:
        raise ValueError(f"gamma must be > 0, got {gamma}")
    ki = _as_index(k, "k")
    n = h.size
    spec = sfft.fft(h)
    idx, g = _plan1d(n, ki.tobytes(), float(gamma))
    return sfft.ifft(spec[idx] * g, axis=-1, overwrite_x=True)


@lru_cache(maxsize=16)
def _plan1d(n: int, k_bytes: bytes, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """Shift indices and windows of a 1D voice set (cached: they do not depend on the signal)."""
    ki = np.frombuffer(k_bytes, dtype=np.int64)
    idx = (np.arange(n)[None, :] + ki[:, None]) % n
    return idx, _axis_window(n, (ki / n) ** 2.0, gamma, np.float64)


def stransform2d_reference(image: np.ndarray, ky: Sequence[int], kx: Sequence[int],
                           gamma: float = 1.0) -> np.ndarray:
    """Plain per-voice evaluation of the definition with explicit DFT matrices (for tests).

    Independent of :func:`stransform2d`'s batching, tiling and FFTs: ``S = (1/(Ny Nx))
    E_y (roll(H) * G) E_x^T`` with ``E[y, p] = exp(2 pi i p y / N)`` and ``G`` built in full.
    Cost ``O(Ny Nx (Ny + Nx))`` per voice; shape ``(len(ky), len(kx), Ny, Nx)``.
    """
    img = np.asarray(image, dtype=float)
    ny, nx = img.shape
    ey = np.exp(2j * np.pi * np.outer(np.arange(ny), np.arange(ny)) / ny)
    ex = np.exp(2j * np.pi * np.outer(np.arange(nx), np.arange(nx)) / nx)
    spec = ey.conj() @ img @ ex.conj().T  # forward DFT by the same matrices
    fy, fx = np.fft.fftfreq(ny)[:, None], np.fft.fftfreq(nx)[None, :]
    out = np.empty((len(ky), len(kx), ny, nx), dtype=complex)
    for i, a in enumerate(ky):
        for j, b in enumerate(kx):
            nu2 = (a / ny) ** 2 + (b / nx) ** 2
            if nu2 == 0:
                g = ((fy == 0) & (fx == 0)).astype(float)
            else:
                g = np.exp(-2 * np.pi**2 * gamma**2 * (fy**2 + fx**2) / nu2)
            shifted = np.roll(spec, (-a, -b), axis=(0, 1))
            out[i, j] = ey @ (shifted * g) @ ex.T / (ny * nx)
    return out


def stransform2d_spatial(image: np.ndarray, ky: Sequence[int], kx: Sequence[int],
                         gamma: float = 1.0) -> np.ndarray:
    """Direct space-domain evaluation of eq. (3.1) (periodic), for the speed-up benchmark.

    ``S[k; y, x] = sum_{y', x'} h[y', x'] w_k(y - y', x - x') exp(-2 pi i k . x')``, where the
    periodic Gaussian window ``w_k = IDFT(G_k)``.  ``O((Ny Nx)^2)`` per voice.
    """
    img = np.asarray(image, dtype=float)
    ny, nx = img.shape
    yy, xx = np.arange(ny), np.arange(nx)
    dy = (yy[:, None] - yy[None, :]) % ny  # (y, y')
    dx = (xx[:, None] - xx[None, :]) % nx
    out = np.empty((len(ky), len(kx), ny, nx), dtype=complex)
    for i, a in enumerate(ky):
        for j, b in enumerate(kx):
            nu2 = (a / ny) ** 2 + (b / nx) ** 2
            w = np.fft.ifft2(np.outer(window(ny, nu2, gamma), window(nx, nu2, gamma)))
            carrier = img * np.exp(-2j * np.pi * (a * yy[:, None] / ny + b * xx[None, :] / nx))
            # w[(y - y'), (x - x')] as a (y, x, y', x') tensor contracted over (y', x').
            kern = w[dy[:, None, :, None], dx[None, :, None, :]]
            out[i, j] = np.einsum("abcd,cd->ab", kern, carrier)
    return out


def voice_grid(shape: Sequence[int], ky_max: float, n_ky: int, kx_max: float, n_kx: int
               ) -> tuple[np.ndarray, np.ndarray]:
    """Integer voice indices on the half plane ``kx >= 0``.

    ``ky``: ``n_ky`` values spread over ``[-ky_max, ky_max]`` cycles/sample, ``kx``: ``n_kx``
    values over ``[0, kx_max]``; both rounded to DFT indices of an image of ``shape`` and made
    unique (so a small image gets fewer, distinct voices).
    """
    ny, nx = (int(v) for v in shape)
    if not (0 < ky_max <= 0.5 and 0 <= kx_max <= 0.5):
        raise ValueError(f"ky_max must be in (0, 0.5] and kx_max in [0, 0.5] cycles/sample, "
                         f"got {ky_max}, {kx_max}")
    ky = np.unique(np.round(np.linspace(-ky_max, ky_max, n_ky) * ny).astype(np.int64))
    kx = np.unique(np.round(np.linspace(0.0, kx_max, n_kx) * nx).astype(np.int64))
    return ky, kx


def split_voices(n_ky: int, n_tiles: int) -> list[np.ndarray]:
    """Positions ``0..n_ky-1`` of the ky voices split into ``n_tiles`` contiguous tiles.

    Always ``n_tiles`` tiles (the number of scatter jobs is fixed before the image is read);
    with more tiles than voices the surplus tiles are empty and the gather skips them.
    """
    if n_tiles < 1:
        raise ValueError(f"n_tiles must be >= 1, got {n_tiles}")
    return list(np.array_split(np.arange(n_ky), n_tiles))


def _batch_size(shape: tuple[int, int], precision: str, phase: bool, memory_mb: float) -> int:
    """Voices per batch so that this process stays within ``memory_mb`` (RSS, whole process).

    Per voice in a batch: the complex work array, the IFFT output and the float32 amplitude
    (and phase); fixed: the spectrum, the image and the FFT's temporaries.  The process's
    current RSS counts against the budget too, so the budget is what ``ru_maxrss`` will show.
    """
    ny, nx = shape
    c = 8 if precision == "single" else 16
    per_voice = ny * nx * (2 * c + 4 + (4 if phase else 0))
    fixed = ny * nx * (c + 8 + 2 * c)  # spectrum, image, FFT temporaries
    avail = memory_mb * 2**20 - resident_set_bytes() - fixed
    # The budget is a ceiling, not a target: beyond a few MiB of voices a batch gains nothing
    # and every fresh page of a larger buffer costs a first-touch fault (measured: more than
    # the FFTs on this machine), so the work buffers are capped at WORK_BYTES.
    cap = max(1, WORK_BYTES // (ny * nx * (2 * c + 4 + (4 if phase else 0))))
    return int(max(1, min(avail // per_voice, cap)))


def write_cube(image: np.ndarray, path: str | os.PathLike[str], ky: Sequence[int],
               kx: Sequence[int], *, gamma: float = 1.0, memory_mb: float = 512.0,
               phase: bool = False, sample_interval: float = 1.0, trace_spacing: float = 1.0,
               sample_unit: str = "s", precision: str = "single", workers: int = 1,
               meta: Mapping[str, Any] | None = None, y_start: float = 0.0,
               x_start: float = 0.0, timing_path: str | os.PathLike[str] | None = None
               ) -> dict[str, Any]:
    """Stream the S-transform amplitude (and phase) of ``image`` to a float32 ``.npy`` cube.

    Files (all written atomically): ``path`` (amplitude, shape ``(len(ky), len(kx), Ny, Nx)``,
    voice-major so that each voice is one contiguous block), ``<stem>.phase.npy`` if ``phase``
    (radians), and the sidecar ``<stem>.json`` holding axes, wavenumbers in cycles/sample and per
    unit of the axes, the definition, ``gamma`` and ``meta`` (provenance).  Voices are computed in
    batches sized by :func:`_batch_size` so the process's RSS stays within ``memory_mb``; the
    batches are written with ``file.write`` at their offsets (no growing memory map in RSS).

    ``kx`` should be ``>= 0`` (the half plane; ``S[-k] = conj(S[k])`` gives the rest).

    The sidecar holds no timing, so it is byte-identical between runs: the batch size and CPU
    seconds of the compute and of the writes go to ``timing_path`` (JSON) when given, and are
    returned under ``"timing"`` beside the sidecar's keys.
    """
    img = _check_image(image)
    kyi = np.asarray(ky, dtype=np.int64).ravel() if len(ky) == 0 else _as_index(ky, "ky")
    kxi = _as_index(kx, "kx")
    if np.any(kxi < 0):
        raise ValueError("the cube keeps the half plane kx >= 0; got negative kx")
    ny, nx = img.shape
    path = Path(path)
    if path.suffix != ".npy":
        raise ValueError(f"{path}: the cube amplitude file must end in .npy")
    stem = path.with_suffix("")
    phase_path = stem.with_name(stem.name + ".phase.npy")
    side_path = stem.with_suffix(".json")
    shape = (kyi.size, kxi.size, ny, nx)
    batch = _batch_size((ny, nx), precision, phase, memory_mb)
    kyv, kxv = (g.ravel() for g in np.meshgrid(kyi, kxi, indexing="ij"))
    targets = [path, phase_path] if phase else [path]
    with contextlib.ExitStack() as stack:
        tmps = [stack.enter_context(atomic_path(p)) for p in targets]
        handles = []
        for tmp in tmps:
            mm = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float32, shape=shape)
            offset = mm.offset
            del mm  # header and size are on disk; data go in by plain writes below
            handles.append((stack.enter_context(open(tmp, "r+b")), offset))
        # One float32 buffer per output, reused by every batch (no fresh pages per batch).
        bufs = [np.empty((min(batch, kyv.size), ny, nx), dtype=np.float32) for _ in handles]
        t_write = 0.0
        c0 = time.process_time()
        for start, s in _voice_batches(img, kyv, kxv, gamma, precision, batch, workers):
            block = ny * nx * 4 * start
            b = len(s)
            np.abs(s, out=bufs[0][:b], casting="same_kind")
            if phase:
                np.arctan2(s.imag, s.real, out=bufs[1][:b], casting="same_kind")  # = angle
            w0 = time.process_time()
            for (fh, off), buf in zip(handles, bufs):
                os.pwrite(fh.fileno(), memoryview(buf[:b]).cast("B"), off + block)
            t_write += time.process_time() - w0
        t_compute = time.process_time() - c0 - t_write
        for fh, _ in handles:
            fh.flush()
    ky_cps, kx_cps = kyi / ny, kxi / nx
    sidecar = {
        "format": CUBE_FORMAT,
        "definition": "S[ky,kx;y,x] = 1/(Ny Nx) sum_pq H[(p+ky)%Ny,(q+kx)%Nx] "
                      "exp(-2 pi^2 gamma^2 ((p'/Ny)^2+(q'/Nx)^2)/|nu|^2) exp(2 pi i (py/Ny+qx/Nx))",
        "amplitude": path.name,
        "phase": phase_path.name if phase else None,
        "dtype": "float32",
        "shape": list(shape),
        "axes": ["ky", "kx", "y", "x"],
        "image_shape": [ny, nx],
        "gamma": gamma,
        "precision": precision,
        "ky_index": kyi.tolist(),
        "kx_index": kxi.tolist(),
        "ky_cycles_per_sample": ky_cps.tolist(),
        "kx_cycles_per_sample": kx_cps.tolist(),
        "ky_cycles_per_unit": (ky_cps / sample_interval).tolist(),
        "kx_cycles_per_m": (kx_cps / trace_spacing).tolist(),
        "sample_interval": sample_interval,
        "sample_unit": sample_unit,
        "trace_spacing_m": trace_spacing,
        # the (cropped) section's first row/column on the file's axes (s or m, and m)
        "y_axis": {"start": float(y_start), "step": sample_interval, "unit": sample_unit},
        "x_axis": {"start": float(x_start), "step": trace_spacing, "unit": "m"},
        "memory_mb": memory_mb,
        "provenance": dict(meta or {}),
    }
    write_json(sidecar, side_path)
    timing = {"voices_per_batch": batch, "cpu_seconds_compute": t_compute,
              "cpu_seconds_write": t_write}
    if timing_path is not None:
        write_json(timing, timing_path)
    return {**sidecar, "timing": timing}


def write_tile_index(tile_sidecars: Sequence[str | os.PathLike[str]],
                     path: str | os.PathLike[str], meta: Mapping[str, Any] | None = None
                     ) -> dict[str, Any]:
    """Gather: index the tile cubes (each a slab of ky voices) as one cube at ``path`` (JSON).

    Checks that the tiles share image shape, kx voices and gamma and that their ky voices are
    disjoint and ascending; tiles are referenced relative to the index (nothing is copied).
    """
    path = Path(path)
    docs = _checked_tiles([(Path(p), read_json(p)) for p in tile_sidecars], "gather")
    first = docs[0][1]
    ky = np.concatenate([d["ky_index"] for _, d in docs])
    base = path.parent.resolve()
    index = {
        "format": TILES_FORMAT,
        "tiles": [os.path.relpath(p.resolve(), base) for p, _ in docs],
        "ky_index": ky.tolist(),
        "ky_cycles_per_sample": np.concatenate(
            [d["ky_cycles_per_sample"] for _, d in docs]).tolist(),
        **{k: first[k] for k in ("kx_index", "kx_cycles_per_sample", "kx_cycles_per_m",
                                 "image_shape", "gamma", "sample_interval", "sample_unit",
                                 "trace_spacing_m", "definition", "y_axis", "x_axis")
           if k in first},
        "ky_cycles_per_unit": np.concatenate(
            [d["ky_cycles_per_unit"] for _, d in docs]).tolist(),
        "shape": [int(ky.size), len(first["kx_index"]), *first["image_shape"]],
        "phase": all(d["phase"] for _, d in docs),
        "provenance": dict(meta or {}),
    }
    write_json(index, path)
    return index


def _checked_tiles(docs: Sequence[tuple[Any, Mapping[str, Any]]], what: str
                   ) -> list[tuple[Any, Mapping[str, Any]]]:
    """The non-empty tiles of ``docs`` (``(name, sidecar)`` pairs, surplus empty tiles
    dropped), checked to share image shape, kx voices, gamma and axes and to hold disjoint
    ascending ky voices in order."""
    docs = [(p, d) for p, d in docs if d.get("shape", [1])[0] > 0]  # surplus empty tiles
    if not docs:
        raise ValueError(f"no non-empty tiles to {what}")
    first = docs[0][1]
    for p, d in docs:
        if d.get("format") != CUBE_FORMAT:
            raise ValueError(f"{p}: not an S-transform cube sidecar ({d.get('format')!r})")
        for key in ("image_shape", "kx_index", "gamma", "sample_interval", "trace_spacing_m"):
            if d[key] != first[key]:
                raise ValueError(f"{p}: tile disagrees with {docs[0][0]} on '{key}'")
    ky = np.concatenate([d["ky_index"] for _, d in docs])
    if np.any(np.diff(ky) <= 0):
        raise ValueError("tiles' ky voices must be disjoint and ascending in tile order")
    return docs


#: A tile sidecar's entries with one value per ky voice, concatenated when tiles are merged.
_KY_KEYS = ("ky_index", "ky_cycles_per_sample", "ky_cycles_per_unit")


def merge_tile_sidecars(sidecars: Sequence[Mapping[str, Any]],
                        names: Sequence[str] | None = None) -> dict[str, Any]:
    """One tile sidecar for consecutive ky tiles side by side (their voices in one
    ``(nky, nkx, Ny, Nx)`` slab): the first tile's entries, the ky voices of all, the summed
    ``shape[0]``; provenance lists the tiles merged (``provenance.tiles``).  The tiles are
    checked as the gather checks them (:func:`write_tile_index`); empty surplus tiles add
    nothing.  ``names`` (for the messages) default to the tiles' positions."""
    names = [f"tile {i}" for i in range(len(sidecars))] if names is None else list(names)
    docs = _checked_tiles(list(zip(names, sidecars, strict=True)), "merge")
    merged = dict(docs[0][1])
    for key in _KY_KEYS:
        if key in merged:
            merged[key] = [v for _, d in docs for v in d[key]]
    merged["shape"] = [len(merged["ky_index"]), *docs[0][1]["shape"][1:]]
    prov = dict(merged.get("provenance") or {})
    prov.pop("tile", None)
    prov["tiles"] = [d.get("provenance", {}).get("tile") for _, d in docs]
    merged["provenance"] = prov
    return merged


@dataclass
class STCube:
    """Read-only view of a cube (one tile or a gathered index of tiles) on disk.

    The tiles are opened as memory maps for their shapes and offsets; their values are read by
    positioned reads of the files (pages of a map would stay in the resident set).

    Attributes: ``ky_cps``, ``kx_cps`` (cycles/sample), ``shape = (nky, nkx, Ny, Nx)``, ``meta``.
    Nothing is read until asked: :meth:`pixel` touches ``nky * nkx`` values, :meth:`voice` one
    contiguous block.
    """

    meta: dict[str, Any]
    amps: list[np.ndarray]
    phases: list[np.ndarray] | None
    ky_cps: np.ndarray
    kx_cps: np.ndarray

    @property
    def shape(self) -> tuple[int, int, int, int]:
        return (int(self.ky_cps.size), int(self.kx_cps.size), *self.amps[0].shape[2:])

    def _locate(self, iky: int) -> tuple[int, int]:
        iky = operator.index(iky)
        if iky >= 0:
            for t, a in enumerate(self.amps):
                if iky < a.shape[0]:
                    return t, iky
                iky -= a.shape[0]
        raise IndexError("ky voice index out of range")

    def voice(self, iky: int, ikx: int, *, phase: bool = False) -> np.ndarray:
        """Amplitude (or phase) of one voice over the whole image, shape ``(Ny, Nx)``.

        Read by one positioned read, not through the memory map: the map's pages would stay
        in the process's resident set (a pass over every voice of a 2048 x 2048 cube, the
        explorer's, held all of its 6.2 GB)."""
        t, i = self._locate(iky)
        ikx = operator.index(ikx)
        if not 0 <= ikx < self.kx_cps.size:
            raise IndexError(f"kx voice index {ikx} outside 0..{self.kx_cps.size - 1}")
        src = self.amps if not phase else self.phases
        if src is None:
            raise ValueError("this cube was written without phase")
        a = src[t]
        out = np.empty(a.shape[2:], dtype=a.dtype)
        read_mapped(a, ((i * a.shape[1] + ikx) * out.size) * a.dtype.itemsize, out)
        return out

    def pixel(self, y: int, x: int) -> np.ndarray:
        """One pixel's local amplitude spectrum on the voice grid, shape ``(nky, nkx)``.

        One positioned read of a value per voice, not through the memory map: a mapped read
        faults in the pages around each value (64 KB and more) and they stay resident (256
        pixels of a 2048 x 2048 cube, the claims', held 4.7 GB)."""
        _, nkx, ny, nx = self.shape
        y, x = operator.index(y), operator.index(x)
        if not (0 <= y < ny and 0 <= x < nx):
            raise IndexError(f"pixel ({y}, {x}) outside the image's {ny} x {nx}")
        parts = []
        for a in self.amps:
            size = a.dtype.itemsize
            at = a.offset + size * (y * nx + x)  # voice 0's value at (y, x)
            with open(a.filename, "rb", buffering=0) as fh:
                raw = b"".join(pread_exact(fh.fileno(), size, at + size * v * ny * nx,
                                           a.filename) for v in range(a.shape[0] * nkx))
            parts.append(np.frombuffer(raw, dtype=a.dtype).reshape(a.shape[0], nkx))
        return np.concatenate(parts, axis=0)

    def rows(self, y0: int, y1: int, out: np.ndarray | None = None) -> np.ndarray:
        """Local spectra of image rows ``y0:y1``: shape ``(nky, nkx, y1 - y0, Nx)`` float32.

        Read with one positioned read per voice (each voice's rows are contiguous) rather than
        through the memory map, so a pass over the whole cube does not grow the process's
        resident set by the cube's size.  ``out`` (float32, at least ``nky nkx (y1 - y0) Nx``
        elements) is filled and returned reshaped: reusing one buffer across blocks avoids
        first-touch page faults, which on this machine cost more than the read itself.
        """
        nky_all, nkx, _, nx = self.shape
        need = nky_all * nkx * (y1 - y0) * nx
        if out is None:
            out = np.empty(need, dtype=np.float32)
        buf = out.reshape(-1)[:need].reshape(nky_all, nkx, y1 - y0, nx)
        k0 = 0
        for a in self.amps:
            nky, _, ny, _ = a.shape
            for i in range(nky):
                for j in range(nkx):  # one contiguous read per voice
                    read_mapped(a, 4 * (((i * nkx + j) * ny + y0) * nx), buf[k0 + i, j])
            k0 += nky
        return buf


def open_cube(path: str | os.PathLike[str]) -> STCube:
    """Open a cube by its sidecar ``.json`` (one tile) or gathered tile index ``.json``."""
    path = Path(path)
    meta = read_json(path)
    fmt = meta.get("format")
    if fmt == CUBE_FORMAT:
        sidecars = [path]
    elif fmt == TILES_FORMAT:
        sidecars = [path.parent / t for t in meta["tiles"]]
    else:
        raise ValueError(f"{path}: not an S-transform cube ({fmt!r})")
    amps, phases = [], []
    for sc in sidecars:
        d = read_json(sc)
        amps.append(np.load(Path(sc).parent / d["amplitude"], mmap_mode="r"))
        if d.get("phase"):
            phases.append(np.load(Path(sc).parent / d["phase"], mmap_mode="r"))
    return STCube(meta=meta, amps=amps, phases=phases if len(phases) == len(amps) else None,
                  ky_cps=np.asarray(meta["ky_cycles_per_sample"], dtype=float),
                  kx_cps=np.asarray(meta["kx_cycles_per_sample"], dtype=float))
