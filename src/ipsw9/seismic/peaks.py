"""The pipeline's peaks of local spectra (section 3.4): Gaussian subtraction and the appendix's pick.

A local spectrum here is the S-transform amplitude ``|S[ky, kx; y, x]|`` of one pixel on the voice
grid (half plane ``kx >= 0``), an array ``(nky, nkx)``; many pixels are ``(npix, nky, nkx)``.
Wavenumbers are in cycles/sample.

The transform's own peak shape: for a plane wave ``a cos(2 pi k0.x + phi)`` the local amplitude at
voice ``k`` is ``(a/2) exp(-2 pi^2 gamma^2 |k - k0|^2 / |k|^2)`` (plus its mirror at ``-k0``), a
Gaussian of standard deviation ``|k0| / (2 pi gamma)`` near ``k0``.  Gaussian subtraction uses that
width times an optimised factor.

* :func:`gaussian_subtraction` - the chapter's method (highest point, fit a Gaussian of
  optimised width around it, subtract, repeat; symmetric pairs through the mirror term).
* :func:`pick_gaus1` - the appendix's MATLAB ``pick``/``gaus1``: multiplicative removal
  ``P <- P - gaus1 * P`` at the peak and at its mirror, fixed ``sig``.
* :func:`peaks_from_cube` - either, over every pixel of a cube on disk, in row blocks.

The four methods section 3.4 reports as failed, and the comparison on planted spectra, are in
:mod:`ipsw9.seismic.peak_methods`.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from ipsw9.io import Column, TableSchema, read_columns

if TYPE_CHECKING:  # pandas is loaded by the functions that make or read tables, not by the
    import pandas as pd  # tile jobs that only pick (ipsw9.io says why)

__all__ = [
    "PEAKSET_FIELDS",
    "PEAKS_SCHEMA",
    "PeakSet",
    "dip_degrees",
    "first_peaks_from_table",
    "gaus1",
    "gaussian_subtraction",
    "peak_blocks",
    "peaks_from_cube",
    "peakset_from_frame",
    "peakset_from_table",
    "pick_gaus1",
    "pixel_index",
    "row_tiles",
    "subtraction_example",
    "write_peak_tile",
    "write_peaks_table",
]

PEAKS_SCHEMA = TableSchema(
    columns=(
        Column("y", "int", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("x", "int", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("rank", "int", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("ky", "float"),
        Column("kx", "float", check=lambda v: v >= -1e-12, check_doc=">= 0 (half plane)"),
        Column("wavenumber", "float", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("dip_deg", "float", check=lambda v: np.abs(v) <= 90, check_doc="in [-90, 90]"),
        Column("amplitude", "float", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("sigma", "float", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("energy_fraction", "float", check=lambda v: (v >= 0) & (v <= 1),
               check_doc="in [0, 1]"),
    ),
    allow_extra=False,
    unique=("y", "x", "rank"),
)

PEAKSET_FIELDS = ("ky", "kx", "amplitude", "sigma", "energy_fraction")


@dataclass
class PeakSet:
    """Peaks of ``npix`` local spectra, ``n`` per pixel, ranked by pick order.

    ky, kx : (npix, n) cycles/sample (kx >= 0); amplitude : (npix, n) in spectrum units;
    sigma : (npix, n) fitted Gaussian standard deviation, cycles/sample;
    energy_fraction : (npix, n) share of the pixel's spectral energy (sum of squares) the
    fitted peak explains.
    """

    ky: np.ndarray
    kx: np.ndarray
    amplitude: np.ndarray
    sigma: np.ndarray
    energy_fraction: np.ndarray

    @property
    def wavenumber(self) -> np.ndarray:
        return np.hypot(self.ky, self.kx)

    @property
    def dip_deg(self) -> np.ndarray:
        return dip_degrees(self.ky, self.kx)

    def columns(self, y: np.ndarray, x: np.ndarray) -> dict[str, np.ndarray]:
        """The long table's columns (one row per pixel and peak, ``PEAKS_SCHEMA``'s order) for
        pixels at rows ``y`` and traces ``x`` ((npix,) each): arrays of ``npix n`` rows."""
        npix, n = self.ky.shape
        return {
            "y": np.repeat(np.asarray(y, dtype=np.int64), n),
            "x": np.repeat(np.asarray(x, dtype=np.int64), n),
            "rank": np.tile(np.arange(n, dtype=np.int64), npix),
            "ky": self.ky.ravel(), "kx": self.kx.ravel(),
            "wavenumber": self.wavenumber.ravel(), "dip_deg": self.dip_deg.ravel(),
            "amplitude": self.amplitude.ravel(), "sigma": self.sigma.ravel(),
            "energy_fraction": self.energy_fraction.ravel(),
        }

    def to_frame(self, y: np.ndarray, x: np.ndarray) -> pd.DataFrame:
        """Long table (one row per pixel and peak) in the ``PEAKS_SCHEMA`` layout."""
        import pandas as pd

        return pd.DataFrame(self.columns(y, x))


def dip_degrees(ky: np.ndarray, kx: np.ndarray) -> np.ndarray:
    """Dip of the wavefronts of wavevector ``(ky, kx)`` in image (sample/trace) units, degrees.

    Phase is constant on ``ky y + kx x = c``, i.e. slope ``dy/dx = -kx/ky`` (y down): positive
    dip = reflector deepening to the right; in ``[-90, 90]``, ``+-90`` for ``ky = 0``.
    """
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.degrees(np.arctan(-kx / ky))
    return np.where(ky == 0, np.where(kx == 0, 0.0, -90.0), d)


def _parabolic(left: np.ndarray, mid: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Offset in grid steps (|.| <= 0.5) of the vertex of the parabola through three samples."""
    den = left - 2 * mid + right
    with np.errstate(divide="ignore", invalid="ignore"):
        off = 0.5 * (left - right) / den
    return np.where((den < 0) & np.isfinite(off), np.clip(off, -0.5, 0.5), 0.0)


def _refine(r: np.ndarray, iy: np.ndarray, ix: np.ndarray, ky: np.ndarray, kx: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """Sub-grid peak location by 3-point parabolas along each axis (edges: grid point)."""
    n = np.arange(r.shape[0])
    nky, nkx = r.shape[1:]
    iy0, iy1 = np.clip(iy - 1, 0, nky - 1), np.clip(iy + 1, 0, nky - 1)
    ix0, ix1 = np.clip(ix - 1, 0, nkx - 1), np.clip(ix + 1, 0, nkx - 1)
    mid = r[n, iy, ix]
    oy = _parabolic(r[n, iy0, ix], mid, r[n, iy1, ix])
    ox = _parabolic(r[n, iy, ix0], mid, r[n, iy, ix1])
    oy = np.where((iy == 0) | (iy == nky - 1), 0.0, oy)
    ox = np.where((ix == 0) | (ix == nkx - 1), 0.0, ox)
    # Grid may be non-uniform: interpolate along the axis coordinates.
    ky_ref = np.interp(iy + oy, np.arange(nky), ky)
    kx_ref = np.interp(ix + ox, np.arange(nkx), kx)
    return ky_ref, kx_ref


_EXP_FLOOR = np.float32(-27.6)


def _grid_step(k: np.ndarray) -> float:
    d = np.diff(np.unique(k))
    return float(d.min()) if d.size else 1.0


def gaussian_subtraction(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int = 4,
                         *, gamma: float = 1.0,
                         width_factors: Sequence[float] = (0.5, 0.7, 1.0, 1.4, 2.0, 2.8),
                         chunk: int = 4096, trace: list[np.ndarray] | None = None) -> PeakSet:
    """The chapter's peak picking (section 3.4, Figure 3.3), vectorised over all pixels.

    Repeat ``n_peaks`` times on the residual ``R`` (initially the spectrum):
    1. the highest point, refined to sub-grid position ``k0`` by parabolas, height ``A``;
    2. the width ``sigma = f |k0| / (2 pi gamma)`` (the transform's resolution at ``k0``, floored
       at one grid step) with ``f`` from ``width_factors`` minimising
       ``sum (R - A m)^2``, ``m = g(k - k0) + g(k + k0)`` (the symmetric pair, so a peak near
       ``kx = 0`` is removed with its mirror); separable Gaussians make every sum a bilinear form;
    3. ``R <- max(R - A m, 0)``.

    Parameters
    ----------
    spectra : (npix, nky, nkx) local amplitude spectra.
    ky, kx : (nky,), (nkx,) voice wavenumbers, cycles/sample.

    trace : if a list, the residual of the first chunk is appended before each pick and at the
        end (``n_peaks + 1`` arrays, for Figure 3.3).

    Returns
    -------
    :class:`PeakSet` of shape (npix, n_peaks).
    """
    spectra = np.asarray(spectra)
    if spectra.ndim != 3:
        raise ValueError(f"spectra must be (npix, nky, nkx), got {spectra.shape}")
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    npix = spectra.shape[0]
    out = {k: np.zeros((npix, n_peaks)) for k in ("ky", "kx", "amplitude", "sigma", "ef")}
    floor = min(_grid_step(ky), _grid_step(kx) if kx.size > 1 else _grid_step(ky))
    ky32, kx32 = ky.astype(np.float32), kx.astype(np.float32)
    factors = np.asarray(width_factors, dtype=float)
    for c0 in range(0, npix, chunk):
        # float32 work arrays (the cube's precision): half the memory traffic of float64.
        r = np.array(spectra[c0: c0 + chunk], dtype=np.float32)
        c = r.shape[0]
        total = np.square(r).sum((1, 2), dtype=np.float64)
        total = np.where(total > 0, total, 1.0)
        rows = np.arange(c)
        for j in range(n_peaks):
            if trace is not None and c0 == 0:
                trace.append(r.copy())
            flat = r.reshape(c, -1).argmax(axis=1)
            iy, ix = np.unravel_index(flat, r.shape[1:])
            amp = r[rows, iy, ix]
            k0y, k0x = _refine(r, iy, ix, ky, kx)
            base = np.hypot(k0y, k0x) / (2 * np.pi * gamma)
            rr = np.square(r).sum((1, 2), dtype=np.float64)
            # All candidate widths at once: sig (c, nf); separable Gaussians (c, nf, nky|nkx),
            # in float32 like the spectra (only the small (c, nf) sums go to float64).
            sig = np.maximum(factors[None, :] * base[:, None], factors[None, :] * floor)
            inv = (-0.5 / sig**2).astype(np.float32)[:, None, :]
            k0y32, k0x32 = k0y.astype(np.float32), k0x.astype(np.float32)
            # Layout (c, nk, nf) so the batched matmuls below see contiguous operands.
            # Exponents floored at -27.6 (1e-12): far tails would otherwise be subnormal
            # float32 numbers, on which every later multiply runs ~10x slower.
            gy, gx, my, mx = (
                np.exp(np.maximum(np.square(k[None, :, None] + sgn * k0[:, None, None]) * inv,
                                  _EXP_FLOOR))
                for k, k0, sgn in ((ky32, k0y32, -1), (kx32, k0x32, -1), (ky32, k0y32, 1),
                                   (kx32, k0x32, 1)))
            # Bilinear forms gy^T R gx for every pixel and width: one batched matmul each.
            rg = ((np.matmul(r, gx) * gy).sum(1, dtype=np.float64)
                  + (np.matmul(r, mx) * my).sum(1, dtype=np.float64))

            def s2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
                return (u * v).sum(1, dtype=np.float64)

            gg = s2(gy, gy) * s2(gx, gx) + s2(my, my) * s2(mx, mx) + 2 * s2(gy, my) * s2(gx, mx)
            a64 = amp.astype(np.float64)[:, None]
            sse = rr[:, None] - 2 * a64 * rg + a64**2 * gg
            best = np.argmin(sse, axis=1)
            best_sig = sig[rows, best]
            gyb, gxb, myb, mxb = (g[rows, :, best] for g in (gy, gx, my, mx))
            model = np.multiply(gyb[:, :, None], gxb[:, None, :])
            model += myb[:, :, None] * mxb[:, None, :]
            model *= amp[:, None, None]
            sl = slice(c0, c0 + c)
            out["ky"][sl, j], out["kx"][sl, j] = k0y, np.abs(k0x)
            out["amplitude"][sl, j], out["sigma"][sl, j] = amp, best_sig
            # ||A m||^2 = A^2 gg at the chosen width: no pass over the model needed.
            out["ef"][sl, j] = np.clip(a64[:, 0] ** 2 * gg[rows, best] / total, 0, 1)
            np.subtract(r, model, out=r)
            np.maximum(r, 0, out=r)
        if trace is not None and c0 == 0:
            trace.append(r.copy())
    return PeakSet(out["ky"], out["kx"], out["amplitude"], out["sigma"], out["ef"])


def gaus1(k0y: np.ndarray, k0x: np.ndarray, ky: np.ndarray, kx: np.ndarray, sig: float
          ) -> np.ndarray:
    """The appendix's ``gaus1``: ``exp(-2 pi^2 |k - k0|^2 / (|k|^2 + 1e-8) / sig^2)``.

    The width scales with the evaluation point's ``|k|`` (the S-transform's resolution), as in
    the MATLAB (there with ``f/M, k/N`` as the normalised coordinates, here cycles/sample).
    Shapes: ``k0y, k0x`` (npix,), result (npix, nky, nkx).
    """
    d2 = ((ky[None, :, None] - k0y[:, None, None]) ** 2
          + (kx[None, None, :] - k0x[:, None, None]) ** 2)
    k2 = ky[:, None] ** 2 + kx[None, :] ** 2
    return np.exp(-2 * np.pi**2 * d2 / (k2[None] + 1e-8) / sig**2)


def pick_gaus1(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int = 4,
               *, sig: float = 1.5, chunk: int = 4096) -> PeakSet:
    """The appendix's ``pick``: multiplicative removal of each peak and its mirror.

    For each of ``n_peaks`` picks: ``(f0, k0) = argmax P``; ``P <- P - gaus1(k0) * P``;
    ``P <- P - gaus1(-k0) * P`` (the MATLAB's ``sub_pmat``/``sub_pmat1``), vectorised over pixels.
    ``sigma`` is reported as the effective width at the peak, ``sig |k0| / (2 pi)``; the
    energy fraction as the share of energy removed by the pick.
    """
    spectra = np.asarray(spectra)
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    npix = spectra.shape[0]
    out = {k: np.zeros((npix, n_peaks)) for k in ("ky", "kx", "amplitude", "sigma", "ef")}
    for c0 in range(0, npix, chunk):
        p = np.array(spectra[c0: c0 + chunk], dtype=np.float64)
        c = p.shape[0]
        rows = np.arange(c)
        total = np.einsum("pij,pij->p", p, p)
        total = np.where(total > 0, total, 1.0)
        sl = slice(c0, c0 + c)
        for j in range(n_peaks):
            iy, ix = np.unravel_index(p.reshape(c, -1).argmax(axis=1), p.shape[1:])
            amp = p[rows, iy, ix]
            k0y, k0x = ky[iy], kx[ix]
            before = np.einsum("pij,pij->p", p, p)
            p = p - gaus1(k0y, k0x, ky, kx, sig) * p
            p = p - gaus1(-k0y, -k0x, ky, kx, sig) * p
            after = np.einsum("pij,pij->p", p, p)
            out["ky"][sl, j], out["kx"][sl, j], out["amplitude"][sl, j] = k0y, k0x, amp
            out["sigma"][sl, j] = sig * np.hypot(k0y, k0x) / (2 * np.pi)
            out["ef"][sl, j] = np.clip((before - after) / total, 0, 1)
    return PeakSet(out["ky"], out["kx"], out["amplitude"], out["sigma"], out["ef"])


def peakset_from_frame(df: pd.DataFrame, shape: tuple[int, int]) -> PeakSet:
    """Rebuild a :class:`PeakSet` (pixels in row-major order) from a ``PEAKS_SCHEMA`` table."""
    ny, nx = shape
    n = int(df["rank"].max()) + 1
    if len(df) != ny * nx * n:
        raise ValueError(f"peaks table has {len(df)} rows; expected {ny * nx} pixels x {n} peaks")
    d = df.sort_values(["y", "x", "rank"])
    get = {c: d[c].to_numpy(dtype=float).reshape(ny * nx, n)
           for c in ("ky", "kx", "amplitude", "sigma", "energy_fraction")}
    return PeakSet(get["ky"], get["kx"], get["amplitude"], get["sigma"], get["energy_fraction"])


def row_tiles(ny: int, n_tiles: int) -> list[tuple[int, int]]:
    """Image rows ``[y0, y1)`` of each of ``n_tiles`` peak-picking jobs (contiguous, in order;
    surplus tiles are empty ``(ny, ny)`` ranges when there are more tiles than rows)."""
    if n_tiles < 1:
        raise ValueError(f"n_tiles must be >= 1, got {n_tiles}")
    edges = np.linspace(0, ny, n_tiles + 1).round().astype(int)
    return [(int(a), int(b)) for a, b in itertools.pairwise(edges)]


def peak_blocks(cube, n_peaks: int, *, method: str, memory_mb: float,
                sig: float | None = None, gamma: float | None = None,
                rows_per_block: int | None = None, rows: tuple[int, int] | None = None,
                engine: str = "auto", second_amplitude_only: bool = False,
                derived_widths: bool = False) -> Iterator[tuple[int, PeakSet]]:
    """The peaks of :func:`peaks_from_cube` block by block: ``(first pixel, PeakSet)`` of each
    block of image rows, the first pixel counted from the start of ``rows``; memory of one
    block of spectra and its peaks.  ``derived_widths`` (subtraction only; the pipeline's
    ``peaks.derived_widths`` and the layer test's surrogates): see
    :func:`~ipsw9.seismic.peaks_fast.gaussian_subtraction_fast`."""
    from ipsw9.seismic.peaks_fast import gaussian_subtraction_fast

    nky, nkx, ny, nx = cube.shape
    if gamma is not None and gamma != cube.meta["gamma"]:
        raise ValueError(f"gamma {gamma} differs from the cube's {cube.meta['gamma']}")
    gamma = cube.meta["gamma"]
    if method == "pick" and sig is None:
        raise ValueError("method 'pick' needs its width sig")
    if method not in ("subtraction", "pick"):
        raise ValueError(f"unknown peak method {method!r} (use 'subtraction' or 'pick')")
    y_lo, y_hi = (0, ny) if rows is None else (int(rows[0]), int(rows[1]))
    if not 0 <= y_lo <= y_hi <= ny:
        raise ValueError(f"rows {rows} outside the image's {ny} rows")
    compiled = method == "subtraction" and engine != "numpy"
    if rows_per_block is None:
        per_row = (2 * 4 if compiled else 10 * 8) * nky * nkx * nx
        rows_per_block = int(max(1, memory_mb * 2**20 // per_row))
    rows_per_block = min(rows_per_block, max(1, y_hi - y_lo))
    buf = np.empty(nky * nkx * rows_per_block * nx, dtype=np.float32)  # reused by every block
    for y0 in range(y_lo, y_hi, rows_per_block):
        y1 = min(y_hi, y0 + rows_per_block)
        block = cube.rows(y0, y1, out=buf)  # (nky, nkx, r, Nx)
        spec = np.moveaxis(block.reshape(nky, nkx, -1), 2, 0)  # (pixels, nky, nkx), a view
        if method == "subtraction":
            ps = gaussian_subtraction_fast(
                spec, cube.ky_cps, cube.kx_cps, n_peaks, gamma=gamma, engine=engine,
                second_amplitude_only=second_amplitude_only, derived_widths=derived_widths)
        else:
            ps = pick_gaus1(spec, cube.ky_cps, cube.kx_cps, n_peaks, sig=sig)
        yield (y0 - y_lo) * nx, ps


def peaks_from_cube(cube, n_peaks: int, *, method: str, memory_mb: float,
                    sig: float | None = None, gamma: float | None = None,
                    rows_per_block: int | None = None, rows: tuple[int, int] | None = None,
                    engine: str = "auto", second_amplitude_only: bool = False,
                    derived_widths: bool = False) -> PeakSet:
    """Peaks of every pixel of an :class:`~ipsw9.seismic.stransform.STCube`, in row blocks.

    A block of image rows is read from the cube (``nky nkx rows Nx`` float32) and picked by
    ``method`` (``"subtraction"``: the chapter's Gaussian subtraction, by the compiled
    :func:`~ipsw9.seismic.peaks_fast.gaussian_subtraction_fast` reading the block in place, or
    the numpy :func:`gaussian_subtraction` with ``engine="numpy"``; ``"pick"``: the appendix's
    :func:`pick_gaus1`).  ``rows = (y0, y1)`` restricts to those image rows (one scatter job);
    pixels are returned in row-major order.  ``gamma`` is the cube's (its sidecar; a
    different value is an error); ``sig`` is the appendix's width, for ``"pick"`` only.
    ``second_amplitude_only`` (subtraction only): the last pick reports its height only (see
    :mod:`ipsw9.seismic.peaks_fast`).  ``derived_widths`` (subtraction only): see
    :func:`~ipsw9.seismic.peaks_fast.gaussian_subtraction_fast`.
    ``rows_per_block`` defaults to what fits ``memory_mb`` (the numpy paths hold about 10
    float64 copies of a block, the compiled one the block itself).  :func:`write_peak_tile` writes the same arrays to disk block by block.
    """
    _, _, ny, nx = cube.shape
    y_lo, y_hi = (0, ny) if rows is None else (int(rows[0]), int(rows[1]))
    npix = max(0, y_hi - y_lo) * nx
    out = [np.empty((npix, n_peaks)) for _ in PEAKSET_FIELDS]  # filled per block
    for p0, ps in peak_blocks(cube, n_peaks, method=method, memory_mb=memory_mb, sig=sig,
                              gamma=gamma, rows_per_block=rows_per_block, rows=rows,
                              engine=engine, second_amplitude_only=second_amplitude_only,
                              derived_widths=derived_widths):
        sl = slice(p0, p0 + ps.ky.shape[0])
        for arr, f in zip(out, PEAKSET_FIELDS):
            arr[sl] = getattr(ps, f)
    return PeakSet(*out)


def write_peak_tile(cube, path, n_peaks: int, *, rows: tuple[int, int], method: str,
                    memory_mb: float, sig: float | None = None, engine: str = "auto",
                    derived_widths: bool = False) -> int:
    """The peaks of image rows ``rows`` as a ``(5, pixels, n_peaks)`` float64 ``.npy`` at
    ``path`` (``PEAKSET_FIELDS`` in order, pixels row-major): the same file as saving
    :func:`peaks_from_cube`'s arrays stacked (the same arguments), written block by block by
    positioned writes, so the job holds one block (memory bounded by ``memory_mb``, not by
    the section's size).  Returns the number of pixels."""
    import os

    from ipsw9.io import atomic_path

    _, _, _, nx = cube.shape
    npix = (int(rows[1]) - int(rows[0])) * nx
    with atomic_path(path) as tmp:
        mm = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float64,
                                       shape=(len(PEAKSET_FIELDS), npix, n_peaks))
        offset = mm.offset
        del mm  # header on disk; the blocks go in by positioned writes (not in RSS)
        field_bytes = npix * n_peaks * 8
        with open(tmp, "r+b") as fh:
            for p0, ps in peak_blocks(cube, n_peaks, method=method, memory_mb=memory_mb,
                                      sig=sig, rows=rows, engine=engine,
                                      derived_widths=derived_widths):
                for k, f in enumerate(PEAKSET_FIELDS):
                    arr = np.ascontiguousarray(getattr(ps, f), dtype=np.float64)
                    os.pwrite(fh.fileno(), memoryview(arr).cast("B"),
                              offset + k * field_bytes + p0 * n_peaks * 8)
    return npix


def subtraction_example(cube, n_peaks: int, *, gamma: float,
                        pixel: tuple[int, int] | None = None) -> dict[str, object]:
    """Figures 3.2 and 3.3's numbers: the local spectrum of one pixel of ``cube`` (default the
    centre) and the residual of :func:`gaussian_subtraction` before each of ``n_peaks`` picks
    and at the end, with the picks (cycles/sample).  JSON-ready (lists)."""
    _, _, ny, nx = cube.shape
    y0, x0 = (ny // 2, nx // 2) if pixel is None else (int(pixel[0]), int(pixel[1]))
    spec = cube.pixel(y0, x0)
    ky, kx = cube.ky_cps, cube.kx_cps
    trace: list[np.ndarray] = []
    one = gaussian_subtraction(spec[None].astype(float), ky, kx, n_peaks, gamma=gamma,
                               trace=trace)
    return {"pixel": [y0, x0], "image_shape": [ny, nx], "gamma": gamma,
            "ky": np.asarray(ky, dtype=float).tolist(), "kx": np.asarray(kx, dtype=float).tolist(),
            "residuals": [r[0].astype(float).tolist() for r in trace],
            "picks": {"ky": one.ky[0].tolist(), "kx": one.kx[0].tolist(),
                      "amplitude": one.amplitude[0].tolist()}}


def first_peaks_from_table(path, shape: tuple[int, int]) -> np.ndarray:
    """Rank-0 ``ky, kx`` (cycles/sample) of every pixel of a ``peaks.parquet``, ``(2, Ny, Nx)``.

    Only those columns are read, into numpy columns validated against their ``PEAKS_SCHEMA``
    declarations (:func:`ipsw9.io.read_columns`: no DataFrame; an error names the row of the
    file), then rank 0 is kept; pixels are placed by ``y Nx + x``.
    """
    ny, nx = shape
    names = ("y", "x", "rank", "ky", "kx")
    cols = read_columns(path, PEAKS_SCHEMA.select(names), columns=names)
    keep = cols["rank"] == 0
    idx = pixel_index(path, cols["y"][keep], cols["x"][keep], shape, "rank 0")
    out = np.empty((2, ny * nx))
    out[0, idx], out[1, idx] = cols["ky"][keep], cols["kx"][keep]
    return out.reshape(2, ny, nx)


def peakset_from_table(path, shape: tuple[int, int]) -> PeakSet:
    """The :class:`PeakSet` of a ``peaks.parquet`` (pixels in row-major order): what
    ``peakset_from_frame(read_table(path, PEAKS_SCHEMA), shape)`` gives, read into validated
    numpy columns (:func:`ipsw9.io.read_columns`) and placed by ``(y Nx + x, rank)``, with no
    DataFrame and no sort.  An empty table is refused with its own message, and so are rows
    of pixels outside the image, which the frame's sort placed silently where their count was
    right."""
    ny, nx = shape
    cols = read_columns(path, PEAKS_SCHEMA)
    y, x, rank = cols["y"], cols["x"], cols["rank"]
    if y.size == 0:
        raise ValueError(f"{path}: no peaks (an empty table)")
    n = int(rank.max()) + 1
    if y.size != ny * nx * n:
        raise ValueError(f"{path}: {y.size} rows; expected {ny * nx} pixels x {n} peaks")
    at = pixel_index(path, y, x, shape, "the table", count=False) * n + rank  # each slot once
    get = {}
    for c in ("ky", "kx", "amplitude", "sigma", "energy_fraction"):
        v = np.empty(ny * nx * n)
        v[at] = cols[c]
        get[c] = v.reshape(ny * nx, n)
    return PeakSet(get["ky"], get["kx"], get["amplitude"], get["sigma"], get["energy_fraction"])


def pixel_index(path, y: np.ndarray, x: np.ndarray, shape: tuple[int, int], what: str, *,
                count: bool = True) -> np.ndarray:
    """``y Nx + x`` of a table's rows, each ``(y, x)`` checked to lie inside the image of
    ``shape``, and with ``count`` the rows checked to be as many as its pixels (``what`` names
    the rows in the messages).  With their keys unique (the schema's ``unique``, validated)
    the counted index is a permutation of the pixels; uncounted, the caller checks the count
    of its slots."""
    ny, nx = shape
    if count and y.size != ny * nx:
        raise ValueError(f"{path}: {what} holds {y.size} pixels; expected {ny} x {nx}")
    outside = (y < 0) | (y >= ny) | (x < 0) | (x >= nx)
    if outside.any():
        i = int(np.argmax(outside))
        raise ValueError(f"{path}: {what}: pixel ({int(y[i])}, {int(x[i])}) outside the "
                         f"image's {ny} x {nx}")
    return y * nx + x


#: Pixels per row group of ``peaks.parquet`` (~100 MB of table in pandas).
CHUNK_PIXELS = 1 << 18


def write_peaks_table(tiles: Sequence[str], rows: Sequence[Sequence[int]], shape: tuple[int, int],
                      n_peaks: int, path) -> None:
    """Gather the row tiles' ``(5, pixels, n_peaks)`` arrays (``PEAKSET_FIELDS``) into one
    ``PEAKS_SCHEMA`` Parquet file, tile by tile and chunk by chunk (memory of one chunk's
    table).  ``rows`` are the tiles' ``[y0, y1)``; they must cover the image's rows once, in
    order.  Without pandas: arrays validated by :func:`~ipsw9.io.validate_columns` straight into
    Arrow (on F3, 1.8 million rows, the gather's 2.2 CPU s were 0.7 s importing pandas, 0.8 s
    validating a DataFrame and 0.8 s trying dictionary pages on the float columns)."""
    import pyarrow.parquet as pq

    from ipsw9.io import arrow_table, atomic_path, validate_columns

    ny, nx = shape
    rows = [tuple(r) for r in rows]
    if rows[0][0] != 0 or rows[-1][1] != ny or any(
            r[1] != s[0] for r, s in itertools.pairwise(rows)):
        raise ValueError(f"row tiles {rows} do not cover the image's {ny} rows once, in order")
    with atomic_path(path) as tmp:
        writer = None
        for tile, (y0, y1) in zip(tiles, rows):
            arr = np.load(tile)
            if arr.shape != (len(PEAKSET_FIELDS), (y1 - y0) * nx, n_peaks):
                raise ValueError(f"{tile}: shape {arr.shape}, expected "
                                 f"{(len(PEAKSET_FIELDS), (y1 - y0) * nx, n_peaks)}")
            step = max(1, CHUNK_PIXELS // nx) * nx  # whole image rows per row group
            for p0 in range(0, (y1 - y0) * nx, step):
                p1 = min((y1 - y0) * nx, p0 + step)
                yy, xx = np.divmod(np.arange(y0 * nx + p0, y0 * nx + p1), nx)
                cols = validate_columns(PeakSet(*arr[:, p0:p1]).columns(yy, xx), PEAKS_SCHEMA,
                                        source=f"{path} (rows {yy[0]}-{yy[-1]})")
                table = arrow_table(cols)
                if writer is None:
                    # Dictionary pages only for the integer keys: the float columns have
                    # almost no repeats, and trying them costs 0.8 CPU s on F3's 1.8 million
                    # rows, makes the file 14% larger and reading it 3.6x slower.
                    writer = pq.ParquetWriter(tmp, table.schema, use_dictionary=["y", "x", "rank"])
                writer.write_table(table)
                del cols, table
            del arr
        writer.close()
