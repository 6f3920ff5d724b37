"""Memory the seismic chapter's jobs declare (``resources: mem_mb``), from the section's size.

A job's peak memory is a fixed part (the interpreter with numpy/pandas/numba, the voice buffers
bounded by ``seismic.transform.memory_mb``) plus what grows with the section (per-pixel peaks,
attribute maps, gathered tables).  ``workflow/rules/seismic.smk`` declares each rule's
``base_mb`` and ``bytes_per_pixel`` from measured peak RSS (benchmarks/seismic_chapter.py, whole
F3 and the 2048 x 2048 synthetic); the shape is read from the job's input when it runs, so the
declaration follows the section actually prepared (crop, decimation).  A job checks its own
buffers against its budget with :func:`resident_set_bytes` and gives freed heap pages back with
:func:`release_free_heap`.
"""

from __future__ import annotations

import json
import os
import resource
import sys
from collections.abc import Callable, Mapping, Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

__all__ = ["NUMBA_KERNELS", "central_window", "compiled_here", "mem_for_section",
           "mem_for_window", "numba_dispatchers", "release_free_heap", "resident_set_bytes",
           "section_mem_mb", "section_shape", "tile_groups"]


def tile_groups(n_tiles: int, n_jobs: int) -> list[list[int]]:
    """Tiles ``0 .. n_tiles - 1`` shared out to ``min(n_jobs, n_tiles)`` jobs as runs of
    consecutive tiles, in order, sizes differing by at most one: the split of
    :func:`~ipsw9.seismic.peaks.row_tiles`, with no job left empty."""
    from ipsw9.seismic.peaks import row_tiles

    if n_tiles < 1 or n_jobs < 1:
        raise ValueError(f"n_tiles and n_jobs must be >= 1, got {n_tiles} and {n_jobs}")
    return [list(range(a, b)) for a, b in row_tiles(n_tiles, min(n_jobs, n_tiles))]


def section_shape(image: str | os.PathLike[str] | None = None,
                  meta: str | os.PathLike[str] | None = None,
                  cube: str | os.PathLike[str] | None = None) -> tuple[int, int]:
    """``(Ny, Nx)`` of the prepared section from the first file given: its ``image.npy`` (the
    header only, by a memory map), its ``image.json`` (``shape``) or a cube's sidecar JSON
    (``image_shape``)."""
    if image is not None:
        import numpy as np

        shape = np.load(image, mmap_mode="r").shape
    elif meta is not None:
        shape = json.loads(Path(meta).read_text())["shape"]
    elif cube is not None:
        shape = json.loads(Path(cube).read_text())["image_shape"]
    else:
        raise ValueError("section_shape needs an image, meta or cube file")
    return int(shape[0]), int(shape[1])


def section_mem_mb(base_mb: float, bytes_per_pixel: float, shape: tuple[int, int]) -> int:
    """``base_mb + bytes_per_pixel * Ny * Nx / 2**20`` MB, rounded down to whole MB."""
    return int(base_mb + bytes_per_pixel * shape[0] * shape[1] / 2**20)


def mem_for_section(base_mb: float, bytes_per_pixel: float) -> Callable[..., int]:
    """A Snakemake ``resources: mem_mb`` function ``(wildcards, input) -> MB``: ``base_mb`` +
    ``bytes_per_pixel`` x the pixels of the prepared section, read from the job's ``image``,
    ``meta`` or ``cube`` input (in that order of preference)."""

    def mem_mb(wildcards: object, input: Mapping[str, str]) -> int:
        # ``input`` is Snakemake's named list of the job's inputs (or any mapping)
        files = {k: input[k] for k in ("image", "meta", "cube") if k in input.keys()}
        return section_mem_mb(base_mb, bytes_per_pixel, section_shape(**files))

    return mem_mb


def mem_for_window(base_mb: float, bytes_per_pixel: float, max_shape: Sequence[int]
                   ) -> Callable[..., int]:
    """:func:`mem_for_section` of a job that works on the :func:`central_window` of at most
    ``max_shape`` of the section in its ``image`` input (the transform comparison): its
    pixels, not the section's."""

    def mem_mb(wildcards: object, input: Mapping[str, str]) -> int:
        wy, wx = central_window(section_shape(image=input["image"]), max_shape)
        return section_mem_mb(base_mb, bytes_per_pixel, (wy.stop - wy.start, wx.stop - wx.start))

    return mem_mb


def central_window(shape: Sequence[int], max_shape: Sequence[int]) -> tuple[slice, slice]:
    """The transform comparison's window: the central ``min(shape, max_shape)`` of a section of
    ``shape`` (rows, columns).

    The comparison holds every transform's cube of its section in memory (about nine complex
    cubes: 1.1 GB at 160 x 256 with 41 x 9 voices, 24 GB and killed at 2048 x 2048), so a
    section larger than ``max_shape`` (the config's ``seismic.transforms.max_shape``) is
    compared on this window; a section within it is used whole.  The window holds only the
    planted units that cross it: at 2048 x 2048 (seed 0, 5 units) the central 256 x 256 crosses
    two of them and none of the flat unit boundaries, so the comparison's layer F1 there scores
    a different task than on the default 160 x 256 section, which it holds whole.
    """
    (ny, nx), (my, mx) = (tuple(int(v) for v in shape), tuple(int(v) for v in max_shape))
    if my < 1 or mx < 1:
        raise ValueError(f"max_shape must be positive, got {tuple(max_shape)}")
    hy, hx = min(ny, my), min(nx, mx)
    y0, x0 = (ny - hy) // 2, (nx - hx) // 2
    return slice(y0, y0 + hy), slice(x0, x0 + hx)


def resident_set_bytes() -> int:
    """This process's current resident set size in bytes (Linux /proc; elsewhere the peak
    from getrusage): what a job's memory budget is checked against."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
    except OSError:  # pragma: no cover - non-Linux
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


@lru_cache(maxsize=1)
def _malloc_trim() -> Any:
    import ctypes

    try:
        return getattr(ctypes.CDLL(None), "malloc_trim", None)
    except OSError:  # pragma: no cover - no C library to load
        return None


def release_free_heap() -> bool:
    """Give the C heap's free pages back to the system (glibc's ``malloc_trim(0)``).

    numpy's freed temporaries below the mmap threshold (which glibc raises to the largest array
    freed so far) stay in the process's resident set wherever a live block sits above them in
    the heap; a surrogate job's heap so grew by ~25 MB a surrogate on Penobscot (266 MB against
    240 with the trim before each pick).  Returns whether it ran: False without glibc, where
    there is nothing of the kind to call.
    """
    trim = _malloc_trim()
    if trim is None:
        return False
    trim(0)
    return True


# The chapter's numba kernels that Python calls, by the name the reports give them: (module,
# attribute).  peaks_fast._interp, _expf, _exponents_lanes, _exp_lanes and _derived_lanes are
# compiled into peaks_fast._kernel (and loaded with it, so a process that loads the pick from
# the cache never shows them): they are not listed.
NUMBA_KERNELS = {"peaks_fast._kernel": ("ipsw9.seismic.peaks_fast", "_kernel"),
                 "sparse._columns_abs": ("ipsw9.seismic.sparse", "_columns_abs"),
                 "sparse._rows_compiled": ("ipsw9.seismic.sparse", "_rows_compiled"),
                 "sparse._voice_spectrum": ("ipsw9.seismic.sparse", "_voice_spectrum"),
                 "sparse._voice_samples": ("ipsw9.seismic.sparse", "_voice_samples")}


def numba_dispatchers() -> dict[str, Any]:
    """The numba dispatchers of :data:`NUMBA_KERNELS` whose modules this process has imported
    (none without numba, whose fallbacks are plain functions).  Nothing is imported: a job
    reports on what it ran, and one that picked without numba does not load it to say so."""
    out = {}
    for name, (module, attr) in NUMBA_KERNELS.items():
        d = getattr(sys.modules.get(module), attr, None)
        if hasattr(d, "stats"):
            out[name] = d
    return out


def signature_text(sig: tuple) -> str:
    """A numba type signature as numba prints its types: ``(array(float32, 3d, A), int64)``."""
    return "(" + ", ".join(str(t) for t in sig) + ")"


def compiled_here() -> list[str]:
    """``"<kernel> <signature>"`` of every kernel this process compiled because numba's cache
    did not hold it, sorted: empty in a tile job once ``kernels_seismic``
    (:func:`ipsw9.seismic.kernels.compile_kernels`) has filled the cache.  A job's compile
    costs ~10 CPU s and ~60 MB of peak RSS over loading (measured on F3's surrogates)."""
    return sorted(f"{name} {signature_text(sig)}" for name, d in numba_dispatchers().items()
                  for sig in d.stats.cache_misses)
