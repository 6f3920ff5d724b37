"""Seismic sections in and out: validated loading and the seeded synthetic section.

A section is a 2D float array ``image[y, x]``: rows ``y`` are time (or depth) samples, columns
``x`` are traces (the layout of the proceedings' Figure 3.1 and of every file in
``../shared/data/seismic``).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ipsw9.io import InputError, check_input_digest, expected_digest
from ipsw9.provenance import data_kind

__all__ = [
    "SyntheticSection",
    "boundary_mask",
    "load_image",
    "prepare_section",
    "read_opendtect_ascii",
    "ricker",
    "section_kind",
    "segy_sample_interval",
    "simulate_seismic",
    "validate_image",
]


#: Largest plausible |amplitude| (documented in workflow/schemas/seismic.schema.yaml): the
#: section is stored and transformed in float32 (max 3.4e38); sums over a tile of samples must
#: not overflow, so amplitudes beyond 1e20 (any real scaling is far below) are refused.
MAX_AMPLITUDE = 1e20
#: Smallest section the chapter's local spectra, classes and layer windows can work on.
MIN_SHAPE = 16


def validate_image(image: np.ndarray, source: str = "<image>") -> np.ndarray:
    """Check that ``image`` is a finite, non-constant 2D section; return it as float64.

    Also refused: a section smaller than :data:`MIN_SHAPE` samples or traces, and amplitudes
    beyond :data:`MAX_AMPLITUDE` (they overflow the float32 section and spectra).

    Raises
    ------
    ValueError naming ``source`` and, for a bad value, its row and column.
    """
    arr = np.asarray(image)
    if arr.ndim != 2:
        raise InputError(f"{source}: expected a 2D section (rows = samples, columns = traces), "
                         f"got an array of shape {arr.shape}")
    if arr.shape[0] < MIN_SHAPE or arr.shape[1] < MIN_SHAPE:
        raise InputError(f"{source}: section of shape {arr.shape} is too small (need >= "
                         f"{MIN_SHAPE} x {MIN_SHAPE})")
    if not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        raise InputError(f"{source}: expected real numbers, got dtype {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    bad = ~np.isfinite(arr)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise InputError(f"{source}: non-finite value {float(arr[r, c])} at row {r}, column {c} "
                         f"({int(bad.sum())} non-finite values in all)")
    big = np.abs(arr) > MAX_AMPLITUDE
    if big.any():
        r, c = np.argwhere(big)[0]
        raise InputError(f"{source}: amplitude {float(arr[r, c]):g} at row {r}, column {c} is "
                         f"beyond the plausible {MAX_AMPLITUDE:g} (the float32 section and its "
                         "spectra would overflow); rescale the data")
    if np.ptp(arr) == 0:
        raise InputError(f"{source}: the section is constant (every sample = {float(arr.flat[0])}); "
                         "it has no local spectra")
    # The section is stored as float32: amplitudes too small for it all become 0 (or one value).
    if np.ptp(arr.astype(np.float32)) == 0:
        raise InputError(f"{source}: the section is constant once stored as float32 (amplitudes "
                         f"around {float(np.abs(arr).max()):g} are below its range); rescale the "
                         "data")
    return arr


def _crop_decimate(arr: np.ndarray, crop: Sequence[int] | None, decimate: Sequence[int] | None,
                   source: str) -> np.ndarray:
    if crop is not None:
        if len(crop) != 4:
            raise InputError(f"{source}: crop must be [row0, row1, col0, col1], got {crop!r}")
        r0, r1, c0, c1 = (int(v) for v in crop)
        ny, nx = arr.shape
        if not (0 <= r0 < r1 <= ny and 0 <= c0 < c1 <= nx):
            raise InputError(f"{source}: crop {list(crop)} empty or outside the section of shape "
                             f"{arr.shape} (need 0 <= row0 < row1 <= {ny}, 0 <= col0 < col1 <= {nx})")
        arr = arr[r0:r1, c0:c1]
    if decimate is not None:
        dy, dx = (int(v) for v in decimate)
        if dy < 1 or dx < 1:
            raise InputError(f"{source}: decimation factors must be >= 1, got {list(decimate)}")
        arr = arr[::dy, ::dx]
    return arr


ASCII_SUFFIXES = (".ascii", ".asc", ".dat")


def read_opendtect_ascii(path: str | os.PathLike[str]) -> np.ndarray:
    """Read a 2D line exported by OpendTect as ASCII: one row per trace, whitespace-separated.

    Each row is ``inline crossline a_0 a_1 ... a_{n-1}`` (the layout of the F3 inline 362 export
    of the SEG 2017 colored-inversion tutorial: 951 rows of 2 + 463 numbers).  The inline and
    crossline numbers are checked (integers; one of them constant, the other strictly
    monotonic, i.e. a single straight line) and dropped.

    Returns
    -------
    float64 array of shape ``(samples, traces)`` (rows = time samples, as every section here).

    Raises
    ------
    InputError naming the file and the 1-based line of a ragged or non-numeric row.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="ascii")
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not an OpendTect ASCII export (non-ASCII byte at offset "
                         f"{exc.start})") from None
    rows: list[list[str]] = [line.split() for line in text.splitlines()]
    lines = [i for i, r in enumerate(rows, start=1) if r]
    if not lines:
        raise InputError(f"{p}: empty file, expected one row per trace "
                         "(inline crossline samples...)")
    width = len(rows[lines[0] - 1])
    if width < 3 + 4:
        raise InputError(f"{p}: line {lines[0]} has {width} fields; an OpendTect ASCII export has "
                         "inline, crossline and the trace's samples on each line")
    for i in lines:
        if len(rows[i - 1]) != width:
            raise InputError(f"{p}: line {i} has {len(rows[i - 1])} fields, line {lines[0]} has "
                             f"{width} (every trace must have the same number of samples)")
    try:
        table = np.array([rows[i - 1] for i in lines], dtype=np.float64)
    except ValueError:
        for i in lines:
            for j, v in enumerate(rows[i - 1], start=1):
                try:
                    float(v)
                except ValueError:
                    raise InputError(f"{p}: line {i}, field {j}: {v[:40]!r} is not a number"
                                     ) from None
        raise
    keys = table[:, :2]
    if not np.all(np.isfinite(keys)) or np.any(keys != np.round(keys)):
        raise InputError(f"{p}: the first two fields (inline, crossline) must be whole numbers")
    steps = np.diff(keys, axis=0)
    straight = any(np.all(steps[:, a] == 0) and (np.all(steps[:, 1 - a] > 0)
                                                 or np.all(steps[:, 1 - a] < 0))
                   for a in (0, 1))
    if len(table) > 1 and not straight:
        raise InputError(f"{p}: traces are not one straight line (inline or crossline must be "
                         "constant and the other strictly monotonic)")
    return table[:, 2:].T.copy()


def load_image(path: str | os.PathLike[str], *, crop: Sequence[int] | None = None,
               decimate: Sequence[int] | None = None) -> np.ndarray:
    """Read a section from ``.npy``, SEG-Y or OpendTect ASCII, then crop and decimate.

    Parameters
    ----------
    path : ``.npy`` holding a 2D array ``[samples, traces]``, a SEG-Y file (``.sgy``/``.segy``,
        via segyio) whose traces become the columns in file order (geometry ignored, so a single
        2D line of any sorting works), or an OpendTect ASCII export (``.ascii``, ``.asc``,
        ``.dat``; see :func:`read_opendtect_ascii`).
    crop : ``[row0, row1, col0, col1]`` (half-open, in samples/traces of the file), applied first.
    decimate : ``[every_row, every_col]`` kept after cropping (no anti-alias filter: decimate
        only data that are already band-limited, or the local spectra alias).

    Returns
    -------
    float64 array of shape ``(rows, columns)``, validated by :func:`validate_image`.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such file")
    suffix = p.suffix.lower()
    if expected_digest(p) is not None:
        check_input_digest(p)  # still the file the run recorded when it started
    if suffix == ".npy":
        try:
            arr = np.load(p, mmap_mode="r", allow_pickle=False)
        except (ValueError, OSError, EOFError) as exc:
            raise InputError(f"{p}: not a plain numeric .npy array "
                             f"({str(exc).splitlines()[0][:160] if str(exc) else 'unreadable'})"
                             ) from None
    elif suffix in (".sgy", ".segy"):
        import segyio

        try:
            with segyio.open(str(p), "r", ignore_geometry=True) as f:
                arr = np.asarray(f.trace.raw[:], dtype=np.float64).T
        except (RuntimeError, OSError, ValueError, IndexError, MemoryError) as exc:
            raise InputError(f"{p}: not a readable SEG-Y file "
                             f"({str(exc).splitlines()[0][:160] if str(exc) else 'unreadable'})"
                             ) from None
    elif suffix in ASCII_SUFFIXES:
        arr = read_opendtect_ascii(p)
    else:
        raise InputError(f"{p}: unsupported section format '{suffix}' (use .npy, .sgy/.segy or "
                         f"an OpendTect ASCII export {'/'.join(ASCII_SUFFIXES)})")
    if arr.ndim != 2 or not np.issubdtype(arr.dtype, np.number) or np.iscomplexobj(arr):
        return validate_image(arr, str(p))  # raises with the shape or the dtype
    arr = _crop_decimate(arr, crop, decimate, str(p))
    return validate_image(np.array(arr, dtype=np.float64), str(p))


def segy_sample_interval(path: str | os.PathLike[str]) -> float | None:
    """Sample interval in seconds from a SEG-Y binary header (None if absent)."""
    import segyio

    with segyio.open(str(path), "r", ignore_geometry=True) as f:
        dt_us = segyio.tools.dt(f, fallback_dt=0.0)
    return dt_us * 1e-6 if dt_us > 0 else None


def section_kind(synthetic: bool) -> str:
    """The data-kind label of every seismic figure title and caption: ``"synthetic section"``
    (the seeded generator, planted truth known) or ``"real section"``."""
    return data_kind(synthetic, "section")


def ricker(n: int, peak: float) -> np.ndarray:
    """Ricker wavelet of ``n`` samples (centred) with peak frequency ``peak`` in cycles/sample.

    ``w(t) = (1 - 2 pi^2 f^2 t^2) exp(-pi^2 f^2 t^2)``, unit maximum at ``t = 0``.
    """
    t = np.arange(n) - (n - 1) / 2
    a = (np.pi * peak * t) ** 2
    return (1 - 2 * a) * np.exp(-a)


@dataclass
class SyntheticSection:
    """Output of :func:`simulate_seismic`.

    image : (Ny, Nx) float64 seismic section (reflectivity * Ricker + noise).
    layers : (Ny, Nx) int16 unit (layer) index of every pixel: the planted truth.
    boundaries : (Ny, Nx) bool, True where the unit index differs from the pixel below or to the
        right (4-neighbour unit boundaries, including across the fault).
    truth : the model parameters and, per unit, its characteristic vertical wavenumber.
    """

    image: np.ndarray
    layers: np.ndarray
    boundaries: np.ndarray
    truth: dict[str, Any] = field(default_factory=dict)


def boundary_mask(layers: np.ndarray) -> np.ndarray:
    """Pixels whose unit index differs from the pixel below or to the right, shape of ``layers``."""
    b = np.zeros(layers.shape, dtype=bool)
    b[:-1, :] |= layers[:-1, :] != layers[1:, :]
    b[:, :-1] |= layers[:, :-1] != layers[:, 1:]
    return b


def simulate_seismic(shape: Sequence[int], *, seed: int, snr_db: float, n_units: int,
                     wavelet_peak: float,
                     periods: Sequence[float] | None = None, anticline_height: float = 0.08,
                     fault_throw: float = 0.06, fault_dip_deg: float = 60.0) -> SyntheticSection:
    """Seeded layered section: anticline, reef mound, normal fault and channel (issue 5's model).

    The model, in stratigraphic time ``tau(y, x)`` (in samples):

    * ``tau = y + u(x) * taper(y) - T * [x right of the fault plane]``: an anticline uplift
      ``u(x) = h Ny exp(-((x - xa)/wa)^2)`` growing with depth (``taper = y/Ny``), and a normal
      fault of throw ``T = fault_throw * Ny`` whose plane ``x_f(y) = x0 + y / tan(dip)`` dips to
      the right (hanging wall down on the right).
    * ``n_units`` units bounded by flat ``tau`` levels; unit ``i`` has a cyclic reflectivity of
      period ``periods[i]`` samples (a characteristic vertical wavenumber ``1/period``) with a
      random amplitude modulation, so the units differ in their local spectra (seismic facies).
    * a reef mound (unit ``n_units``) grown on the top of unit 2: chaotic, weak reflectivity;
    * a channel (unit ``n_units + 1``) cut into the top of unit 1 and filled with flat-lying beds
      of its own period (onlap fill, not following ``tau``).
    * each trace is convolved with a Ricker wavelet (peak ``wavelet_peak`` cycles/sample), and
      white Gaussian noise is added at ``snr_db`` (10 log10 of signal over noise variance).

    Returns
    -------
    :class:`SyntheticSection` with the image, the unit index (truth) and boundary mask.
    """
    ny, nx = (int(v) for v in shape)
    if ny < 16 or nx < 16:
        raise ValueError(f"shape {shape!r} too small for the synthetic model (need >= 16 x 16)")
    rng = np.random.default_rng(seed)
    if periods is None:
        periods = np.geomspace(4.5, 20.0, n_units)[rng.permutation(n_units)]
    periods = np.asarray(periods, dtype=float)
    if periods.shape != (n_units,):
        raise ValueError(f"periods must have n_units={n_units} values, got {periods.shape}")
    y = np.arange(ny, dtype=float)[:, None]
    x = np.arange(nx, dtype=float)[None, :]
    # Anticline uplift, growing with depth so that shallow units drape over it.
    xa, wa = 0.3 * nx, 0.18 * nx
    uplift = anticline_height * ny * np.exp(-(((x - xa) / wa) ** 2)) * (y / ny)
    # Normal fault on the right: hanging wall (right of the plane) moved down by `throw`.
    throw = fault_throw * ny
    x_fault = 0.72 * nx + y / np.tan(np.radians(fault_dip_deg))
    hanging = x > x_fault
    tau = y + uplift - throw * hanging
    # Unit boundaries: flat tau levels with jittered thicknesses.
    thick = rng.uniform(0.7, 1.3, n_units)
    levels = np.concatenate([[-np.inf], np.cumsum(thick / thick.sum())[:-1] * ny, [np.inf]])
    layers = (np.searchsorted(levels, tau, side="right") - 1).astype(np.int16)
    # Cyclic reflectivity per unit, sampled along tau (laterally continuous along strata).
    t_fine = np.arange(-ny, 2 * ny, 0.25)
    tau_c = np.clip(tau, t_fine[0], t_fine[-1])
    refl = np.zeros((ny, nx))
    for i in range(n_units):  # a handful of units, each vectorised over the whole section
        phase = rng.uniform(0, 2 * np.pi)
        envelope = 1.0 + 0.3 * np.sin(2 * np.pi * t_fine / rng.uniform(30, 60) + phase)
        series = envelope * np.sign(np.sin(2 * np.pi * t_fine / periods[i] + phase))
        series += 0.3 * rng.standard_normal(t_fine.size)
        r_i = np.interp(tau_c, t_fine, series)
        refl = np.where(layers == i, r_i, refl)
    # Reef mound on top of unit 2 (tau just above its top level): chaotic, weak reflectivity.
    top2 = levels[min(3, n_units)]
    xr, wr, hr = 0.5 * nx, 0.1 * nx, 0.12 * ny
    mound = hr * np.clip(1 - ((x - xr) / wr) ** 2, 0, None)
    reef = (tau < top2) & (tau > top2 - mound) & ~hanging
    refl = np.where(reef, 0.4 * rng.standard_normal((ny, nx)), refl)
    layers = np.where(reef, n_units, layers)
    # Channel cut into the top of unit 1, filled with flat beds (in y, not tau).
    top1 = levels[min(2, n_units)]
    xc, wc, dc = 0.15 * nx, 0.08 * nx, 0.07 * ny
    depth = dc * np.sqrt(np.clip(1 - ((x - xc) / wc) ** 2, 0, None))
    channel = (tau >= top1) & (tau < top1 + depth)
    p_ch = 0.5 * (periods.min() + periods.max()) + 1.5
    refl = np.where(channel, np.sign(np.sin(2 * np.pi * y / p_ch)) + 0 * x, refl)
    layers = np.where(channel, n_units + 1, layers).astype(np.int16)
    # Convolve every trace with the Ricker wavelet (FFT along the time axis, zero-padded).
    w = ricker(min(ny, int(6 / wavelet_peak) | 1), wavelet_peak)
    nfft = 1 << int(np.ceil(np.log2(ny + w.size)))
    spec = np.fft.rfft(refl, nfft, axis=0) * np.fft.rfft(w, nfft)[:, None]
    signal = np.fft.irfft(spec, nfft, axis=0)[w.size // 2: w.size // 2 + ny]
    noise_sd = signal.std() * 10 ** (-snr_db / 20)
    image = signal + noise_sd * rng.standard_normal((ny, nx))
    truth = {
        "model": "layered reflectivity (cyclic per unit) + anticline + reef mound + normal fault"
                 " + channel, Ricker-convolved, white noise",
        "shape": [ny, nx], "seed": seed, "snr_db": snr_db, "wavelet_peak_cps": wavelet_peak,
        "n_units": n_units, "unit_periods_samples": periods.tolist(),
        "unit_ky_cps": (1 / periods).tolist(), "channel_period_samples": p_ch,
        "unit_levels_tau": levels[1:-1].tolist(), "fault_throw_samples": throw,
        "fault_dip_deg": fault_dip_deg, "anticline_height_samples": anticline_height * ny,
        "unit_names": [f"unit_{i}" for i in range(n_units)] + ["reef", "channel"],
        "noise_sd": float(noise_sd),
    }
    return SyntheticSection(image=image, layers=layers, boundaries=boundary_mask(layers),
                            truth=truth)


def prepare_section(path: str | os.PathLike[str], *, crop: Sequence[int] | None,
                    decimate: Sequence[int], sample_interval: float, sample_unit: str,
                    trace_spacing: float, synthetic: bool
                    ) -> tuple[np.ndarray, dict[str, Any], list[str]]:
    """The chapter's section: :func:`load_image` (crop, then decimate), as float32, with its
    metadata (``image.json``: axes after decimation, where the crop starts on the file's axes,
    the SEG-Y header's sample interval) and any warnings (a header that disagrees with the
    configured ``sample_interval``: the configured value is used)."""
    path = str(path)
    img = load_image(path, crop=crop, decimate=decimate)
    warnings = []
    header_dt = None
    if path.lower().endswith((".sgy", ".segy")):
        header_dt = segy_sample_interval(path)
        if header_dt is not None and sample_unit == "s" and abs(header_dt - sample_interval) > 1e-9:
            warnings.append(f"{path}: SEG-Y header says sample interval {header_dt:g} s, config "
                            f"says {sample_interval:g} s; using the config value")
    dec = list(decimate)
    meta = {
        "source": path, "synthetic": bool(synthetic), "shape": list(img.shape),
        "crop": None if crop is None else list(crop), "decimate": dec,
        "sample_interval": sample_interval * dec[0], "segy_header_sample_interval": header_dt,
        "sample_unit": sample_unit,
        "trace_spacing": trace_spacing * dec[1],
        # Where the (cropped) section starts on the file's axes: figures label time/depth and
        # distance from here, not from 0 (a crop starting at row 100 of 4 ms data starts at
        # 0.4 s).
        "y_start": (crop[0] if crop else 0) * sample_interval,
        "x_start": (crop[2] if crop else 0) * trace_spacing,
        "rms": float(img.std()),
    }
    return img.astype("float32"), meta, warnings
