"""Layer and edge detection from local-spectrum peaks, with a surrogate null (section 3.5).

Section 3.5 asks for "a statistical test that can distinguish correlations that come from data
with those that are merely a reflection of the slowly changing nature of the S-transform".  The
null here is a *phase-randomised surrogate*: an image with the same 2D amplitude spectrum as the
data and random phases (a stationary Gaussian field), run through the same transform and peak
picking.  Any continuity or contrast it shows is the transform's own smoothness.

* :func:`contrast_map` - at each pixel, the standardised difference of mean peak attributes in
  windows above/below (layer boundaries) and left/right (faults, edges of bodies).
* :func:`detect_boundaries` - per-pixel p-values against the pooled surrogate contrasts,
  Benjamini-Hochberg FDR, then thinning to ridge lines.
* :func:`neighbour_correlation` - the correlation of peak attributes between pixels ``lag``
  traces apart (lateral continuity), for the data and the surrogates.
* :func:`boundary_scores` - precision/recall/F1 against planted boundaries with a tolerance.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from scipy import ndimage

from ipsw9.io import pwrite_all, read_columns
from ipsw9.seismic.peaks import (
    PEAKS_SCHEMA,
    PeakSet,
    gaussian_subtraction,
    peak_blocks,
    pick_gaus1,
    pixel_index,
)
from ipsw9.seismic.resources import release_free_heap, resident_set_bytes
from ipsw9.seismic.stransform import open_cube, stransform_stack, write_cube

if TYPE_CHECKING:  # pandas only where a table is made (ipsw9.io says why)
    import pandas as pd

# Attributes (rows of attribute_maps) used for edges: |k_1|, log A_1, A_2/A_1.  The dip is left
# out: it is noisy where the dominant peak sits on the kx = 0 line.
EDGE_ATTRIBUTES = (0, 2, 3)

__all__ = [
    "EDGE_ATTRIBUTES",
    "EdgeResult",
    "LayerTest",
    "analytic_signal",
    "attribute_maps",
    "boundary_scores",
    "contrast_map",
    "correlation_test",
    "detect_boundaries",
    "layer_test",
    "local_peaks",
    "neighbour_correlation",
    "peak_attributes_from_table",
    "phase_surrogate",
    "robust_scale",
    "surrogate_amplitude",
    "surrogate_attributes",
    "surrogate_maps",
    "surrogate_rng",
    "trace_attributes",
    "write_surrogate_maps",
]


def local_peaks(image: np.ndarray, ky: np.ndarray, kx: np.ndarray, *, gamma: float = 1.0,
                n_peaks: int = 2, workers: int = 1, method: str = "subtraction",
                sig: float = 1.5) -> PeakSet:
    """Transform ``image`` in memory (single precision) and pick ``n_peaks`` per pixel.

    ``ky, kx`` are integer voice indices; ``method`` as in
    :func:`~ipsw9.seismic.peaks.peaks_from_cube`.  Memory ``4 nky nkx Ny Nx`` bytes for the
    amplitudes: for large images use the cube on disk.  ``image`` may be a stack
    ``(..., Ny, Nx)`` of equal images (the denoisers' tiles, transformed together by
    :func:`~ipsw9.seismic.stransform.stransform_stack`): the pixels are then those of every
    image in row-major order, each image's peaks the same as alone.
    """
    image = np.asarray(image)
    amp = np.abs(stransform_stack(image, ky, kx, gamma, precision="single", workers=workers))
    ny, nx = image.shape[-2:]
    spectra = amp.reshape(len(ky) * len(kx), -1).T.reshape(-1, len(ky), len(kx))
    if method == "pick":
        return pick_gaus1(spectra, ky / ny, kx / nx, n_peaks, sig=sig)
    return gaussian_subtraction(spectra, ky / ny, kx / nx, n_peaks, gamma=gamma)


def surrogate_rng(seed: int, index: int) -> np.random.Generator:
    """Generator of surrogate ``index``: its own stream, so surrogates can be computed in any
    order and in separate jobs and still be the same fields."""
    return np.random.default_rng([int(seed), int(index)])


def surrogate_attributes(image: np.ndarray, ky: np.ndarray, kx: np.ndarray, seed: int,
                         index: int, *, gamma: float, method: str, sig: float,
                         memory_mb: float, voices: str, n_sd: float | None = None,
                         workdir: str | os.PathLike[str] | None = None,
                         derived_widths: bool = True, amplitude: np.ndarray | None = None
                         ) -> tuple[np.ndarray, np.ndarray]:
    """Raw attribute maps of phase-randomised surrogate ``index``: ``(4, Ny, Nx)`` peak
    attributes (:func:`attribute_maps`, computed in float64 and held as float32, the precision
    :func:`write_surrogate_maps` stores) and ``(2, Ny, Nx)`` trace attributes (float64).

    Only what the attributes use is picked: the first peak in full and the second peak's
    height (for Gaussian subtraction, ``second_amplitude_only``: the same heights as the full
    pick, exactly).  The surrogate's local spectra come from

    * ``voices="full"``: the same transform as the data, its cube streamed to a temporary file
      (``workdir``) by :func:`~ipsw9.seismic.stransform.write_cube` and picked in row blocks;
    * ``voices="band_limited"``: its band-limited voices (``n_sd`` window SDs, section 3.6's
      non-redundant transform, :class:`~ipsw9.seismic.sparse.BandLimitedVoices`) held on
      their coarse grids and interpolated block by block as they are picked: no cube is
      written, and the voices cost a tenth of the transform's FFTs.  The amplitudes differ
      from the transform's by the interpolation (a few per cent at the voices' edges); the
      layer test's null made this way agrees with the full one (tests/seismic/test_layers.py
      and benchmarks/seismic_chapter.py compare them on F3).  The coarse voices are held in
      memory when the process's resident set, measured once the compiled kernels are loaded
      (:func:`_load_surrogate_kernels`), plus the voices and the pick's working set fit
      ``memory_mb``; else in a deleted temporary file under ``workdir`` (default: the
      system's temporary folder), mapped block by block, with the same result.

    ``derived_widths`` (Gaussian subtraction): the narrow and wide widths' Gaussians derived
    from the middle ones' (:func:`~ipsw9.seismic.peaks_fast.gaussian_subtraction_fast`); the
    null made so is the exact kernel's (tests/seismic/test_layers.py).  ``amplitude``: the
    image's :func:`surrogate_amplitude`, where the caller holds it for several surrogates.
    """
    # Both parts are returned, so both are held (the trace attributes from the start: the jobs,
    # write_surrogate_maps, write each as it comes and hold one).
    parts = dict(_surrogate_parts(image, ky, kx, seed, index, gamma=gamma, method=method,
                                  sig=sig, memory_mb=memory_mb, voices=voices, n_sd=n_sd,
                                  workdir=workdir, derived_widths=derived_widths,
                                  amplitude=amplitude))
    return parts["peaks"], parts["trace"]


PeakBlockSink = Callable[[int, np.ndarray], None]


def _surrogate_parts(image: np.ndarray, ky: np.ndarray, kx: np.ndarray, seed: int, index: int,
                     *, gamma: float, method: str, sig: float, memory_mb: float, voices: str,
                     n_sd: float | None = None,
                     workdir: str | os.PathLike[str] | None = None,
                     derived_widths: bool = True, amplitude: np.ndarray | None = None,
                     peak_sink: PeakBlockSink | None = None
                     ) -> Iterator[tuple[str, np.ndarray | None]]:
    """:func:`surrogate_attributes`' two parts one after the other, each computed once the
    last is let go, so that a caller that stores each as it comes holds one at a time:
    ``("trace", (2, Ny, Nx) float64)``, then ``("peaks", (4, Ny, Nx) float32)``; with
    ``peak_sink`` the peak attributes go to it block by block instead
    (``peak_sink(p0, maps)``, ``maps`` the ``(4, n)`` float32 attributes of flat pixels
    ``p0 .. p0 + n``) and ``("peaks", None)`` comes last.  The surrogate field is let go once
    its spectrum (band-limited voices) or its cube (full voices) is made: the trace attributes
    come first for that.  A 2048 x 2048 surrogate held the field, its whole spectrum and both
    parts at once: 402 MB (benchmarks/seismic_chapter.py, fourteenth round)."""
    # With the amplitude known the image gives only its shape: no float64 copy of it.
    sur = phase_surrogate(image if amplitude is not None else np.asarray(image, dtype=float),
                          surrogate_rng(seed, index), amplitude=amplitude)
    shape = sur.shape
    trace = trace_attributes(sur)
    yield "trace", trace
    del trace
    if voices == "band_limited":
        from ipsw9.seismic.sparse import BandLimitedVoices, HermitianSpectrum, redundancy

        if n_sd is None:
            raise ValueError("band-limited surrogate voices need their n_sd")
        # The coarse voices in memory when they fit what the budget leaves (the process's
        # resident set counts, as for the transform's batches: the budget is what ru_maxrss
        # shows); else held in a temporary file under ``workdir`` and mapped block by block
        # (F3, Penobscot, 2048 x 2048 at the default 256 MB), the same amplitudes.
        _load_surrogate_kernels(gamma=gamma, method=method, sig=sig,
                                derived_widths=derived_widths)
        release_free_heap()  # the last surrogate's freed temporaries out of the resident set
        coarse_bytes = 8 * redundancy(shape, ky, kx, gamma, n_sd=n_sd)["sparse_samples"]
        on_disk = None
        if resident_set_bytes() + coarse_bytes + _surrogate_working_bytes(shape, memory_mb) > (
                memory_mb * 2**20):
            on_disk = tempfile.gettempdir() if workdir is None else workdir
        spec = HermitianSpectrum(sur)
        del sur
        bl = BandLimitedVoices(spec, ky, kx, gamma, n_sd=n_sd, workdir=on_disk)
        del spec
        release_free_heap()  # the voices' temporaries too, before the pick's peak
        maps = _attribute_maps_of_cube(bl, method=method, sig=sig,
                                       memory_mb=memory_mb / SURROGATE_BLOCK_PARTS,
                                       derived_widths=derived_widths, sink=peak_sink)
        del bl
        yield "peaks", maps
        return
    if voices != "full":
        raise ValueError(f"voices must be 'full' or 'band_limited', got {voices!r}")
    with tempfile.TemporaryDirectory(dir=workdir, prefix="surrogate_") as d:
        path = Path(d) / "cube.npy"
        write_cube(sur, path, ky, kx, gamma=gamma, memory_mb=memory_mb)
        del sur
        cube = open_cube(path.with_suffix(".json"))
        maps = _attribute_maps_of_cube(cube, method=method, sig=sig, memory_mb=memory_mb / 8,
                                       derived_widths=derived_widths, sink=peak_sink)
        del cube
    yield "peaks", maps


# The band-limited surrogates' pick reads blocks of memory_mb / SURROGATE_BLOCK_PARTS (the
# block's float32 buffer is half that: peak_blocks' rows per block).  Each block's
# interpolation reads every voice's x taps (2.8 MB on F3) once, so blocks of few rows pay
# that read often: at 256 MB, 32 parts gave F3 blocks of 2 rows and 16 parts give 5 (the
# interpolation alone 0.49 -> 0.33 CPU s a surrogate at 2 and 6 rows; a whole F3 surrogate
# 1.67 -> 1.50 s, medians of six alternations in one process, the same bits; 8 parts 1.42 s).
# 16 keeps the budget for the coarse voices' mapped pages: the buffer grows by ~4.5 MB on F3
# and Penobscot (benchmarks/seismic_chapter.py, twelfth round); the estimate that decides
# whether the coarse voices fit in memory (_surrogate_working_bytes) reserves the whole
# memory_mb / 16, 8 MB more than at 32 (a borderline field goes to disk: the same bits).
SURROGATE_BLOCK_PARTS = 16


def _surrogate_working_bytes(shape: tuple[int, int], memory_mb: float) -> int:
    """Bytes a band-limited surrogate holds beside its coarse voices: the field's spectrum
    (complex128), the surrogate and the image (float64), the four attribute maps (float32) and
    the pick's block of voices (``memory_mb / SURROGATE_BLOCK_PARTS``)."""
    npix = int(shape[0]) * int(shape[1])
    return npix * (16 + 8 + 8 + 4 * 4) + int(memory_mb / SURROGATE_BLOCK_PARTS * 2**20)


def _load_surrogate_kernels(*, gamma: float, method: str, sig: float,
                            derived_widths: bool) -> None:
    """Load the compiled kernels a band-limited surrogate runs before its buffers are sized.

    numba loads a kernel from its cache on the first call; the code and the compiler's state
    then take ~100 MB of the job's resident set (measured on F3: 62 MB after the imports, 170
    MB once loaded), so the budget is checked after they are in.  A 16 x 16 field through the
    same path: the same signatures (the spectra are typed by dtype and rank, any strides), a
    millisecond once loaded.  Without numba it is the numpy path on a tiny field.
    """
    from ipsw9.seismic.sparse import BandLimitedVoices

    field = np.cos(np.arange(16.0) / 2)[:, None] * np.ones((1, 16))
    bl = BandLimitedVoices(field, np.arange(-2, 3), np.arange(0, 3), gamma, n_sd=5.0)
    _attribute_maps_of_cube(bl, method=method, sig=sig, memory_mb=1.0,
                            derived_widths=derived_widths)


def _attribute_maps_of_cube(cube, *, method: str, sig: float, memory_mb: float,
                            derived_widths: bool = True, sink: PeakBlockSink | None = None
                            ) -> np.ndarray | None:
    """:func:`attribute_maps` of the first two peaks of every pixel of ``cube`` (the second's
    height only, ``second_amplitude_only``), filled block by block: the job holds the four
    maps (float32), not the whole section's peaks (five fields of two peaks); with ``sink``,
    each block's ``(4, n)`` float32 maps go to ``sink(p0, maps)`` and nothing is held (None
    is returned).  Gaussian subtraction with ``derived_widths``
    (:func:`~ipsw9.seismic.peaks_fast.gaussian_subtraction_fast`: a third of the exps; the
    same null, tests/seismic/test_layers.py)."""
    _, _, ny, nx = cube.shape
    out = np.empty((4, ny * nx), np.float32) if sink is None else None
    for p0, ps in peak_blocks(cube, 2, method=method, sig=sig, memory_mb=memory_mb,
                              second_amplitude_only=True, derived_widths=derived_widths):
        n = ps.ky.shape[0]
        if out is None:
            sink(p0, attribute_maps(ps, (n,)).astype(np.float32))
        else:
            out[:, p0:p0 + n] = attribute_maps(ps, (n,))
    return None if out is None else out.reshape(4, ny, nx)


def attribute_maps(peaks: PeakSet, shape: tuple[int, int]) -> np.ndarray:
    """Sign-free peak attributes, shape (4, Ny, Nx): ``|k_1|`` (cycles/sample), ``dip_1``
    (degrees), ``log A_1`` and ``A_2/A_1``.

    ``ky`` itself is not used: on the ``kx = 0`` line the peak and its mirror are equal and the
    sign of ``ky`` is arbitrary.
    """
    a1 = np.maximum(peaks.amplitude[:, 0], np.finfo(float).tiny)
    f = np.stack([peaks.wavenumber[:, 0], peaks.dip_deg[:, 0], np.log(a1),
                  peaks.amplitude[:, 1] / a1])
    return f.reshape(4, *shape)


_ATTRIBUTE_COLUMNS = ("y", "x", "rank", "wavenumber", "dip_deg", "amplitude")


def peak_attributes_from_table(path, shape: tuple[int, int]) -> np.ndarray:
    """:func:`attribute_maps` of a ``peaks.parquet`` (``PEAKS_SCHEMA``) read in bounded memory.

    Only the columns the attributes use are read and validated (the table's ``wavenumber`` and
    ``dip_deg`` are those of :class:`~ipsw9.seismic.peaks.PeakSet`), and only ranks 0 and 1 are
    kept; pixels are placed by ``y Nx + x`` (no sort).  Same result as
    ``attribute_maps(peakset_from_frame(read_table(path, PEAKS_SCHEMA), shape), shape)``.
    Read into numpy columns (:func:`ipsw9.io.read_columns`: the same checks, no DataFrame).
    """
    ny, nx = shape
    cols = read_columns(path, PEAKS_SCHEMA.select(_ATTRIBUTE_COLUMNS),
                        columns=_ATTRIBUTE_COLUMNS)
    out = np.full((4, ny * nx), np.nan)
    amp = np.full((2, ny * nx), np.nan)
    for rank in (0, 1):
        keep = cols["rank"] == rank
        idx = pixel_index(path, cols["y"][keep], cols["x"][keep], shape, f"rank {rank}")
        amp[rank, idx] = cols["amplitude"][keep]
        if rank == 0:
            out[0, idx] = cols["wavenumber"][keep]
            out[1, idx] = cols["dip_deg"][keep]
    del cols
    a1 = np.maximum(amp[0], np.finfo(float).tiny)
    out[2] = np.log(a1)
    out[3] = amp[1] / a1
    return out.reshape(4, ny, nx)


def analytic_signal(traces: np.ndarray) -> np.ndarray:
    """Analytic signal of each column of ``traces`` (time along axis 0), complex ``(Ny, Nx)``:
    the one-sided spectrum (positive frequencies doubled, negative ones zeroed) transformed
    back, as ``scipy.signal.hilbert(traces, axis=0)`` computes it, to the bit
    (tests/seismic/test_layers.py).  Written out with ``scipy.fft`` because importing
    ``scipy.signal`` costs each surrogate job ~0.4 CPU s and ~40 MB, a sixth of its memory
    budget."""
    import scipy.fft as sfft

    n = traces.shape[0]
    spec = sfft.fft(traces, axis=0)
    spec[1:(n + 1) // 2] *= 2.0
    spec[n // 2 + 1:] = 0.0
    return sfft.ifft(spec, axis=0)


_TRACE_BAND_PIXELS = 2**17  # pixels of a band of traces in trace_attributes (~10 MB of temporaries)


def trace_attributes(image: np.ndarray) -> np.ndarray:
    """Baseline without the S-transform: per-trace complex-trace attributes, shape (2, Ny, Nx).

    ``log`` envelope and instantaneous frequency (cycles/sample) of the analytic signal along
    the time axis (Hilbert transform), smoothed over 5 samples: what an interpreter gets from a
    plain trace-attribute edge detector, to compare the local-spectrum attributes against.

    Every step runs along the time axis, so the traces are taken in bands of columns
    (``_TRACE_BAND_PIXELS``): the complex temporaries of a band, not of the section (a
    surrogate job's peak memory); the same bits as the whole section at once (the FFTs of
    separate columns are independent; tests/seismic/test_layers.py).  The envelope's floor
    ``1e-12 max(envelope)`` is the whole section's, so the envelopes are kept in a first pass.
    """
    img = np.asarray(image, dtype=float)
    ny, nx = img.shape
    step = max(1, _TRACE_BAND_PIXELS // max(ny, 1))
    bands = [slice(c, min(c + step, nx)) for c in range(0, nx, step)]
    f = np.empty((2, ny, nx))
    for band in bands:
        z = analytic_signal(img[:, band])
        f[0, :, band] = np.abs(z)
        dphi = np.angle(z[1:] * np.conj(z[:-1])) / (2 * np.pi)
        f[1, :1, band] = np.abs(dphi[:1])
        f[1, 1:, band] = np.abs(dphi)
    floor = 1e-12 * f[0].max()
    for band in bands:
        part = f[:, :, band]
        part[0] = np.log(part[0] + floor)
        f[:, :, band] = ndimage.uniform_filter1d(part, 5, axis=1, mode="nearest")
    return f


def robust_scale(features: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-attribute median and MAD-scale (SD where the MAD is 0), shapes (F, 1, 1).

    Surrogates are standardised with the *data's* centre and scale, so that contrasts are in
    the same units for data and null.
    """
    f = features.reshape(features.shape[0], -1)
    med = np.median(f, axis=1)
    mad = 1.4826 * np.median(np.abs(f - med[:, None]), axis=1)
    sd = f.std(axis=1)
    scale = np.where(mad > 0, mad, np.where(sd > 0, sd, 1.0))
    return med[:, None, None], scale[:, None, None]


def _side_difference_rms(f: np.ndarray, w: int, axis: int) -> np.ndarray:
    """Root-mean-square over the first axis (attributes) of the difference between the means
    of ``f`` over the ``w`` samples strictly before and strictly after each pixel along
    ``axis`` (1 or 2), shape ``f.shape[1:]``; NaN where either window leaves the array.

    Box means by cumulative sums, O(size), computed only where both windows fit (a slab of
    slices: no index arrays, no NaN-filled intermediates)."""
    n = f.shape[axis]

    def along(lo: int, hi: int) -> tuple[slice, ...]:
        return tuple(slice(lo, hi) if d == axis else slice(None) for d in range(f.ndim))

    # The cumulative sums after a row of zeros, summed in place (no copy to prepend it).
    c = np.empty(tuple(n + 1 if d == axis else s for d, s in enumerate(f.shape)))
    c[along(0, 1)] = 0.0
    np.cumsum(f, axis=axis, out=c[along(1, n + 1)])
    out = np.full(f.shape[1:], np.nan)
    if n - 2 * w > 0:  # pixels i with w <= i < n - w: windows [i - w, i) and [i + 1, i + 1 + w)
        # The same operations in the same order as ((before - after) ** 2).mean(0), in place.
        before = c[along(w, n - w)] - c[along(0, n - 2 * w)]
        before /= w
        after = c[along(2 * w + 1, n + 1)] - c[along(w + 1, n - w + 1)]
        after /= w
        before -= after
        np.square(before, out=before)
        inner = tuple(slice(w, n - w) if d == axis - 1 else slice(None) for d in range(2))
        out[inner] = np.sqrt(before.mean(0))
    return out


def contrast_map(features: np.ndarray, half_window: int, lateral: int | None = None,
                 *, return_parts: bool = False
                 ) -> np.ndarray | tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Edge strength ``E[y, x] = max(D_v, D_h)``, shape (Ny, Nx), NaN near the borders.

    ``D_v``: root-mean-square over the (standardised) attributes of the difference between the
    mean over the box of ``half_window`` rows directly above the pixel and the box directly
    below, each box ``2 lateral + 1`` traces wide (``lateral`` defaults to ``2 half_window``):
    averaging sideways rewards laterally continuous changes (layer boundaries) over the
    speckle of a stationary field.  ``D_h``: the same with left/right boxes (faults, flanks of
    bodies).  Box means by uniform filters and cumulative sums, O(F Ny Nx).  The transform's
    smoothness leaves ``E`` without a textbook null; :func:`detect_boundaries` calibrates it
    with surrogates.  ``return_parts`` also returns ``D_v`` and ``D_h``.
    """
    w = int(half_window)
    lat = 2 * w if lateral is None else int(lateral)
    f = np.asarray(features, dtype=float)
    out = []
    for axis, across in ((1, 2), (2, 1)):
        m = ndimage.uniform_filter1d(f, 2 * lat + 1, axis=across, mode="nearest")
        out.append(_side_difference_rms(m, w, axis))
    e = np.fmax(out[0], out[1])
    return (e, out[0], out[1]) if return_parts else e


def phase_surrogate(image: np.ndarray, rng: np.random.Generator, *,
                    amplitude: np.ndarray | None = None) -> np.ndarray:
    """Same 2D amplitude spectrum as ``image``, random phases (real, Hermitian-symmetric).

    The phases are those of the DFT of white noise, so the surrogate is real; the mean (DC) is
    kept.  ``amplitude``: :func:`surrogate_amplitude` of ``image``, where it is already known
    (every surrogate of one image shares it).
    """
    if amplitude is None:
        amplitude = surrogate_amplitude(image)
    noise_phase = np.angle(np.fft.rfft2(rng.standard_normal(image.shape)))
    noise_phase[0, 0] = 0.0
    # amplitude * exp(1j * noise_phase), the same operations in place in one complex array:
    # a surrogate job's peak resident set is here, and a second one was 7 MB of Penobscot's.
    spectrum = np.multiply(1j, noise_phase)
    del noise_phase
    np.exp(spectrum, out=spectrum)
    np.multiply(amplitude, spectrum, out=spectrum)
    return np.fft.irfft2(spectrum, s=image.shape)


def surrogate_amplitude(image: np.ndarray) -> np.ndarray:
    """``|rfft2(image)|``: the amplitude spectrum every :func:`phase_surrogate` of ``image``
    keeps, shape ``(Ny, Nx // 2 + 1)``."""
    return np.abs(np.fft.rfft2(image))


def correlation_test(data: np.ndarray, surrogates: Sequence[np.ndarray]) -> dict[str, np.ndarray]:
    """Is the data's pixel-to-pixel correlation more than the transform's own smoothness gives?

    ``data`` (F, L) and each surrogate (F, L) from :func:`neighbour_correlation`.  Returns the
    surrogate mean and SD, the z-score ``(r - mean) / sd`` and the one-sided Monte-Carlo p-value
    ``(1 + #{r_sur >= r}) / (1 + n)`` per attribute and lag.
    """
    sur = np.stack(surrogates)
    mean, sd = sur.mean(0), sur.std(0, ddof=1) if len(sur) > 1 else np.zeros(data.shape)
    z = np.where(sd > 0, (data - mean) / np.where(sd > 0, sd, 1), np.nan)
    p = (1 + (sur >= data[None]).sum(0)) / (1 + len(sur))
    return {"null_mean": mean, "null_sd": sd, "z": z, "pvalue": p}


def neighbour_correlation(features: np.ndarray, lags: Sequence[int]) -> np.ndarray:
    """Pearson correlation of each attribute between pixels ``lag`` traces apart (along x).

    Returns (F, len(lags)); the chapter's "correlations between spectral peaks as one moves from
    pixel to pixel".
    """
    out = np.empty((features.shape[0], len(lags)))
    for j, lag in enumerate(lags):  # a few lags, each over all pixels
        # Centred copies of the two shifted views (one pass each), then the three sums of
        # products without temporaries.
        a = features[:, :, :-lag]
        b = features[:, :, lag:]
        a = a - a.mean((1, 2), keepdims=True)
        b = b - b.mean((1, 2), keepdims=True)
        den = np.sqrt(np.einsum("fyx,fyx->f", a, a) * np.einsum("fyx,fyx->f", b, b))
        ab = np.einsum("fyx,fyx->f", a, b)
        out[:, j] = np.where(den > 0, ab / np.where(den > 0, den, 1), 0.0)
    return out


def _bh(p: np.ndarray, alpha: float) -> np.ndarray:
    """Benjamini-Hochberg rejections for the flat array ``p`` at FDR ``alpha``."""
    order = np.argsort(p)
    m = p.size
    ok = p[order] <= alpha * np.arange(1, m + 1) / m
    k = np.flatnonzero(ok).max() + 1 if ok.any() else 0
    rej = np.zeros(m, dtype=bool)
    rej[order[:k]] = True
    return rej


@dataclass
class EdgeResult:
    """``boundaries`` (Ny, Nx) bool; ``pvalue`` (Ny, Nx); ``contrast`` (Ny, Nx); ``null_q95``
    the 95th percentile of the surrogate contrasts; ``n_null`` pooled surrogate values."""

    boundaries: np.ndarray
    pvalue: np.ndarray
    contrast: np.ndarray
    null_q95: float
    n_null: int


def _sorted_quantile(values: np.ndarray, q: float) -> float:
    """``np.quantile(values, q)`` (its default "linear" method, the same arithmetic) of an
    already sorted 1D array, read at the two samples around ``q (n - 1)``: no copy."""
    pos = (values.size - 1) * q
    lo = int(np.floor(pos))
    hi = min(lo + 1, values.size - 1)
    t = pos - lo
    a, b = values[lo], values[hi]
    diff = b - a
    return float(b - diff * (1 - t) if t >= 0.5 else a + diff * t)


def detect_boundaries(contrast: np.ndarray, null_contrasts: Sequence[np.ndarray], *,
                      alpha: float, half_window: int, correction: str,
                      vertical: np.ndarray | None = None) -> EdgeResult:
    """Boundaries where the contrast exceeds what phase-randomised surrogates produce.

    p-value of pixel ``i``: ``(1 + #{null >= E_i}) / (1 + n_null)`` over the pooled (stationary)
    surrogate contrasts; significant where ``p <= alpha`` (``correction="none"``: a pointwise
    test, the surrogate's ``1 - alpha`` quantile as threshold) or by Benjamini-Hochberg FDR at
    ``alpha`` (``"bh"``; with tens of thousands of strongly correlated pixel tests it keeps only
    the strongest edges); then thinning to ridge lines: a pixel is kept if
    ``E`` is the maximum within ``half_window`` across the edge, i.e. vertically where the
    vertical contrast dominates (``vertical``, from ``contrast_map(..., return_parts=True)``:
    ``D_v >= D_h``) and horizontally elsewhere (default: vertically everywhere).
    """
    null = np.concatenate([n[np.isfinite(n)] for n in null_contrasts])
    null.sort()  # in place: the pooled null can be large
    if null.size == 0:
        raise ValueError("no finite surrogate contrasts (image too small for the window?)")
    e = np.where(np.isfinite(contrast), contrast, -np.inf)
    # Queries in increasing order walk the sorted null forwards (numpy's search starts from
    # the previous answer): the same counts as searching in pixel order, without its cache
    # misses on a null of tens of millions of values.
    order = np.argsort(e, axis=None, kind="stable")
    exceed = np.empty(e.size, dtype=np.int64)
    exceed[order] = null.size - np.searchsorted(null, e.ravel()[order], side="left")
    exceed = exceed.reshape(e.shape)
    p = (1 + exceed) / (1 + null.size)
    p = np.where(np.isfinite(contrast), p, 1.0)
    if correction == "bh":
        sig = _bh(p.ravel(), alpha).reshape(p.shape)
    elif correction == "none":
        sig = p <= alpha
    else:
        raise ValueError(f"correction must be 'none' or 'bh', got {correction!r}")
    size = 2 * half_window + 1
    ridge_v = e >= ndimage.maximum_filter1d(e, size, axis=0, mode="nearest")
    ridge_h = e >= ndimage.maximum_filter1d(e, size, axis=1, mode="nearest")
    vert = np.ones(e.shape, dtype=bool) if vertical is None else np.asarray(vertical, bool)
    ridge = np.where(vert, ridge_v, ridge_h)
    return EdgeResult(boundaries=sig & ridge, pvalue=p, contrast=contrast,
                      null_q95=_sorted_quantile(null, 0.95), n_null=int(null.size))


def boundary_scores(detected: np.ndarray, truth: np.ndarray, tolerance: float,
                    margin: int = 0) -> dict[str, float]:
    """Precision, recall and F1 of a boundary map with a distance ``tolerance`` (pixels).

    Precision: share of detected pixels within ``tolerance`` of a true boundary; recall: share of
    true boundary pixels within ``tolerance`` of a detection.  ``margin`` pixels at the image
    border (where no contrast is defined) are excluded from both.
    """
    det = np.asarray(detected, bool)
    tru = np.asarray(truth, bool)
    inner = np.zeros(det.shape, dtype=bool)
    inner[margin: det.shape[0] - margin, margin: det.shape[1] - margin] = True
    d_true = ndimage.distance_transform_edt(~tru) if tru.any() else np.full(det.shape, np.inf)
    d_det = ndimage.distance_transform_edt(~det) if det.any() else np.full(det.shape, np.inf)
    nd, nt = (det & inner).sum(), (tru & inner).sum()
    precision = float((d_true[det & inner] <= tolerance).mean()) if nd else 0.0
    recall = float((d_det[tru & inner] <= tolerance).mean()) if nt else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall > 0 else 0.0
    return {"precision": precision, "recall": recall, "f1": f1, "n_detected": int(nd),
            "n_true": int(nt)}


SURROGATE_FIELDS = 6  # rows of a surrogate's maps: 4 peak attributes, 2 trace attributes


def write_surrogate_maps(image: np.ndarray, path: str | os.PathLike[str], ky: np.ndarray,
                         kx: np.ndarray, indices: Sequence[int], *, seed: int, gamma: float,
                         method: str, sig: float, memory_mb: float, voices: str,
                         n_sd: float | None = None) -> None:
    """The layer test's null for surrogates ``indices``: ``(len(indices), 6, Ny, Nx)`` float32
    ``.npy`` at ``path`` (:func:`surrogate_attributes`' 4 peak and 2 trace attributes), each
    surrogate's parts written by positioned writes as they come (:func:`_surrogate_parts`: the
    trace attributes a field at a time, then the peak attributes block by block), so the job
    holds one part of one surrogate at a time.

    Surrogate ``i`` has its own random stream (:func:`surrogate_rng`), so the null is the same
    however the indices are split over jobs; ``voices``/``n_sd`` as there.
    """
    from ipsw9.io import atomic_path

    img = np.asarray(image)
    # Every surrogate's amplitude spectrum, worked out once (from the image in float64); the
    # image then gives only its shape, and is held as it came (the job's is float32, the
    # precision stored: 3.6 MB of a Penobscot surrogate job's budget, which the amplitude
    # spectrum, also 3.6 MB, takes back; no surrogate's rfft2 of the image is made).
    amplitude = surrogate_amplitude(np.asarray(img, dtype=float))
    out = Path(path)
    with atomic_path(out) as tmp:
        mm = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float32,
                                       shape=(len(indices), SURROGATE_FIELDS, *img.shape))
        offset = mm.offset
        del mm  # header on disk; each surrogate goes in by a positioned write
        npix = img.size
        with open(tmp, "r+b") as fh:
            fd = fh.fileno()
            for j, i in enumerate(indices):  # each surrogate is a whole transform + peaks
                at = offset + j * SURROGATE_FIELDS * npix * 4  # its 4 peak, then 2 trace fields

                def peak_block(p0: int, maps: np.ndarray, at: int = at) -> None:
                    for f in range(4):  # each field's run of pixels p0 .. p0 + n
                        pwrite_all(fd, maps[f], at + 4 * (f * npix + p0))

                # Each part goes in as it comes, the trace attributes cast to float32 a field at
                # a time, the peak attributes block by block: one part held at a time.
                for name, part in _surrogate_parts(
                        img, ky, kx, seed, i, gamma=gamma, method=method, sig=sig,
                        memory_mb=memory_mb, voices=voices, n_sd=n_sd, workdir=out.parent,
                        amplitude=amplitude, peak_sink=peak_block):
                    if name == "trace":
                        for f in range(2):
                            pwrite_all(fd, part[f].astype(np.float32),
                                        at + 4 * ((4 + f) * npix))
                    del part  # not held while the next part is computed


def surrogate_maps(paths: Iterable[str | os.PathLike[str]]) -> Iterator[np.ndarray]:
    """Every surrogate's ``(6, Ny, Nx)`` maps from the files of :func:`write_surrogate_maps`,
    in file order, one at a time (float64; memory of one surrogate).

    Each is read by a positioned read of its bytes, not through a memory map: the map's pages
    would stay in the process's resident set after use (19 surrogates of a 2048 x 2048 section
    are 1.9 GB of them)."""
    from ipsw9.io import read_mapped

    for path in paths:
        maps = np.load(path, mmap_mode="r")  # the header: shape, dtype, where the data start
        if maps.ndim != 4 or maps.shape[1] != SURROGATE_FIELDS:
            raise ValueError(f"{path}: shape {maps.shape}, expected (n, {SURROGATE_FIELDS}, "
                             "Ny, Nx)")
        one = np.empty(maps.shape[1:], dtype=maps.dtype)
        for k in range(maps.shape[0]):
            yield read_mapped(maps, k * one.nbytes, one).astype(float)
        del maps


ATTRIBUTE_NAMES = ("wavenumber_1", "dip_deg_1", "log_amplitude_1", "amplitude_ratio_2_1")
TRACE_ATTRIBUTE_NAMES = ("log_envelope", "instantaneous_frequency")
FEATURE_SETS = ("spectral", "trace", "combined")


@dataclass
class LayerTest:
    """Result of :func:`layer_test`.

    ``edges`` one :class:`EdgeResult` per feature set (``FEATURE_SETS``); ``features`` the set
    whose boundaries are the step's output; ``correlation`` (4, L) the data's neighbour
    correlations and ``correlation_null`` the :func:`correlation_test` of them; ``scores`` per
    feature set against planted truth (or None); ``settings`` the test's parameters.
    """

    edges: dict[str, EdgeResult]
    features: str
    lags: list[int]
    correlation: np.ndarray
    correlation_null: dict[str, np.ndarray]
    n_surrogates: int
    scores: dict[str, dict[str, float]] | None
    settings: dict[str, object]

    @property
    def boundaries(self) -> np.ndarray:
        return self.edges[self.features].boundaries

    @property
    def contrast(self) -> np.ndarray:
        return self.edges[self.features].contrast

    def stats(self) -> dict[str, object]:
        """The step's ``layers.json``."""
        main = self.edges[self.features]
        t = self.correlation_null
        out: dict[str, object] = {
            "n_surrogates": self.n_surrogates,
            **{k: v for k, v in self.settings.items() if k != "tolerance"},
            "features": self.features,
            "edge_attributes": {"spectral": [ATTRIBUTE_NAMES[i] for i in EDGE_ATTRIBUTES],
                                "trace": list(TRACE_ATTRIBUTE_NAMES)},
            "boundary_fraction": float(main.boundaries.mean()),
            "null_contrast_q95": main.null_q95,
            "data_contrast_q95": float(np.nanquantile(main.contrast, 0.95)),
            "lags": self.lags, "attributes": list(ATTRIBUTE_NAMES),
            "correlation": self.correlation.tolist(),
            "correlation_null_mean": t["null_mean"].tolist(),
            "correlation_null_sd": t["null_sd"].tolist(), "correlation_z": t["z"].tolist(),
            "correlation_pvalue": t["pvalue"].tolist(),
        }
        if self.scores is not None:
            out["scores_by_features"] = self.scores
            out["scores"] = self.scores[self.features]
            out["scores_tolerance_px"] = self.settings["tolerance"]
        return out

    def summary_rows(self) -> list[dict[str, object]]:
        """One row per feature set: boundary fraction, the null's 95% contrast and, with
        truth, precision/recall/F1."""
        rows = []
        for k, e in self.edges.items():
            row = {"features": k, "boundary_fraction": float(e.boundaries.mean()),
                   "null_contrast_q95": e.null_q95, "n_null": e.n_null}
            if self.scores is not None:
                row.update({m: self.scores[k][m] for m in ("precision", "recall", "f1")})
            rows.append(row)
        return rows

    def summary_frame(self) -> pd.DataFrame:
        """:meth:`summary_rows` as a DataFrame."""
        import pandas as pd

        return pd.DataFrame(self.summary_rows())

    def summary_text(self) -> str:
        """:meth:`summary_rows` as aligned text, for a log: without pandas, whose import
        cost the layer gather ~0.4 CPU s for its last log line."""
        rows = self.summary_rows()
        if not rows:
            return ""
        names = list(rows[0])
        cells = [names] + [[f"{r[n]:.6g}" if isinstance(r[n], (float, np.floating)) else
                            str(r[n]) for n in names] for r in rows]
        widths = [max(len(c[j]) for c in cells) for j in range(len(names))]
        return "\n".join("  ".join(c.rjust(w) for c, w in zip(line, widths)) for line in cells)


def layer_test(image: np.ndarray, peak_attributes: np.ndarray,
               surrogates: Iterable[np.ndarray], *, half_window: int, lateral: int,
               lags: Sequence[int], alpha: float, correction: str, features: str,
               truth: np.ndarray | None = None, tolerance: float) -> LayerTest:
    """Section 3.5's test: edges and lateral correlation of the data against surrogates.

    ``peak_attributes`` (4, Ny, Nx) are the data's :func:`attribute_maps` (e.g. from
    :func:`peak_attributes_from_table`); ``surrogates`` yields each surrogate's ``(6, Ny, Nx)``
    raw maps (:func:`surrogate_maps`).  Three detectors on the same test: the local-spectrum
    peak attributes (``EDGE_ATTRIBUTES``), plain trace attributes (the baseline) and both; each
    standardised with the *data's* robust centre and scale, contrasts by :func:`contrast_map`,
    boundaries by :func:`detect_boundaries`; correlations at ``lags`` (those shorter than the
    image's width) by :func:`neighbour_correlation` and :func:`correlation_test`.  With
    ``truth`` every feature set is scored by :func:`boundary_scores` (``margin`` the window).
    """
    img = np.asarray(image, dtype=float)
    if features not in FEATURE_SETS:
        raise ValueError(f"features must be one of {FEATURE_SETS}, got {features!r}")
    w, lat = int(half_window), int(lateral)
    lags = [int(lag) for lag in lags if lag < img.shape[1]]
    centre, scale = robust_scale(peak_attributes)
    feats = (peak_attributes - centre) / scale
    corr = neighbour_correlation(feats, lags)
    trace_raw = trace_attributes(img)
    tc, ts = robust_scale(trace_raw)
    sel = list(EDGE_ATTRIBUTES)

    def contrasts(spec_std: np.ndarray, trace: np.ndarray
                  ) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        # Three detectors on the same test: the spectral attributes, the trace attributes and
        # both.  D_v, D_h are root-mean-squares over attributes, so the combined set's are the
        # attribute-weighted means of the other two's squares: no third pass of box means.
        spec = contrast_map(spec_std[sel], w, lat, return_parts=True)
        tr = contrast_map((trace - tc) / ts, w, lat, return_parts=True)
        fs, ft = len(sel), trace.shape[0]
        d_v, d_h = (np.sqrt((fs * a**2 + ft * b**2) / (fs + ft))
                    for a, b in ((spec[1], tr[1]), (spec[2], tr[2])))
        return {"spectral": spec, "trace": tr, "combined": (np.fmax(d_v, d_h), d_v, d_h)}

    parts = contrasts(feats, trace_raw)
    nulls: dict[str, list[np.ndarray]] = {k: [] for k in FEATURE_SETS}
    null_corr = []
    for m in surrogates:
        sf = (m[:4] - centre) / scale
        null_corr.append(neighbour_correlation(sf, lags))
        for k, v in contrasts(sf, m[4:]).items():
            nulls[k].append(v[0])
    if not null_corr:
        raise ValueError("no surrogates: the layer test needs at least one")
    edges = {}
    for k, (e, d_v, d_h) in parts.items():
        edges[k] = detect_boundaries(
            e, nulls[k], alpha=alpha, half_window=w,
            vertical=np.nan_to_num(d_v, nan=-1) >= np.nan_to_num(d_h, nan=-1),
            correction=correction)
    scores = None
    if truth is not None:
        scores = {k: boundary_scores(v.boundaries, truth, tolerance, margin=w)
                  for k, v in edges.items()}
    return LayerTest(edges=edges, features=features, lags=lags, correlation=corr,
                     correlation_null=correlation_test(corr, null_corr),
                     n_surrogates=len(null_corr), scores=scores,
                     settings={"half_window": w, "alpha": alpha, "lateral": lat,
                               "correction": correction, "tolerance": tolerance})
