"""The chapter's compiled (numba) kernels, compiled once before the jobs that run them.

numba compiles a kernel the first time a process calls it with a new type signature and, with
``cache=True``, keeps the machine code in its cache (``__pycache__`` beside the module, or
``$NUMBA_CACHE_DIR``); later processes load it.  On a fresh checkout every tile job would
otherwise compile the kernels itself, at once with its neighbours: measured on the whole F3
section (2-core machine), loading the surrogates' kernels cost 10.1 CPU s and 266 MB peak RSS
compiled against 1.3 s and 209 MB loaded from the cache, and the two surrogate tiles reached
292 MB, over ``seismic.transform.memory_mb`` (256).  :func:`compile_kernels` runs the jobs' own
functions (the peaks tile, the surrogates' pick of band-limited voices and of a cube, the
band-limited tile, the planted spectra's pick) on a tiny section with the run's voice counts,
so it compiles every signature they call; the tile jobs then load them
(:func:`~ipsw9.seismic.resources.compiled_here` is empty in their timing files,
``tests/seismic/test_scripts.py``).

numba discards a kernel's cached code when its source file changes, by content or only by
modification time (a ``git checkout``, a ``touch``), and when numba is upgraded; the rule's
rerun digest sees content only.  After such a change the jobs compile what they call again,
correctly but at the old cost, and their timing files (``numba_compiled``) say so.

Without numba the jobs take the numpy paths and there is nothing to compile.
"""

from __future__ import annotations

import os
import resource
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["compile_kernels"]


def _tiny_section(ny: int = 24, nx: int = 32) -> np.ndarray:
    """Two dipping events and a flat one: every kernel's branches see peaks to pick."""
    y, x = np.mgrid[0:ny, 0:nx].astype(float)
    return (np.cos(2 * np.pi * (0.12 * y + 0.05 * x)) + 0.6 * np.cos(2 * np.pi * 0.3 * y)
            + 0.3 * np.sin(2 * np.pi * (0.2 * y - 0.1 * x)))


def compile_kernels(workdir: str | os.PathLike[str], *, n_ky: int = 9, n_kx: int = 5,
                    gamma: float = 1.0, n_sd: float = 5.0
                    ) -> tuple[dict[str, Any], dict[str, Any]]:
    """Compile (or load) every kernel signature the chapter's jobs call, through their own
    functions on a 24 x 32 section, in a temporary folder under ``workdir`` (removed after).

    The kernels are typed by the arrays' dtypes, ranks and layouts, not by their sizes or by
    ``gamma``, so the tiny section's calls are the whole section's, with one exception: a
    grid of one ky or one kx voice makes the pick's view of a block of spectra Fortran-ordered
    (``seismic.transform.n_ky`` or ``n_kx`` 1).  So the voices here are 1 where the run's
    ``n_ky`` / ``n_kx`` are 1, else 9 and 5.

    Returns
    -------
    kernels : the numba and llvmlite versions and each kernel's signatures (sorted): the same
        whether they were compiled or loaded.
    timing : per kernel how many signatures were compiled (not in the cache) and loaded, its
        cache folder, and the process's CPU seconds, wall seconds and peak RSS (MB).
    """
    # Snakemake reruns every job downstream of a job it runs, so a rerun of this rule reruns
    # every tile job: it imports no module the surrogate and band-limited tiles do not import
    # (layers.py is not imported: the surrogates' pick is peak_blocks over BandLimitedVoices or
    # a cube, called directly); the peak tiles do not import sparse.py.
    from ipsw9.seismic import peaks_fast
    from ipsw9.seismic.peaks import peak_blocks, write_peak_tile
    from ipsw9.seismic.resources import numba_dispatchers, signature_text
    from ipsw9.seismic.sparse import BandLimitedVoices, write_sparse_tile
    from ipsw9.seismic.stransform import open_cube, write_cube, write_tile_index

    t0, c0 = time.perf_counter(), time.process_time()
    kernels: dict[str, Any] = {"numba": None, "llvmlite": None, "kernels": {}}
    timing: dict[str, Any] = {"kernels": {}}
    if peaks_fast.HAVE_NUMBA:
        img = _tiny_section()
        ky = np.arange(-4, 5) if n_ky > 1 else np.array([2])
        kx = np.arange(0, 5) if n_kx > 1 else np.array([1])
        Path(workdir).mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=workdir, prefix=".kernels_") as d:
            wd = Path(d)
            tile, index = wd / "tile_0.npy", wd / "cube.json"
            write_cube(img, tile, ky, kx, gamma=gamma, memory_mb=64.0)
            write_tile_index([tile.with_suffix(".json")], index)
            cube = open_cube(index)
            # peaks_tile_seismic: Gaussian subtraction of row blocks read from the cube, with
            # and without peaks.derived_widths (each a signature of its own)
            for derived in (True, False):
                write_peak_tile(cube, wd / "peaks.npy", 4, rows=(0, img.shape[0]),
                                method="subtraction", memory_mb=1.0, derived_widths=derived)
            # layers_null_seismic (ipsw9.seismic.layers.surrogate_attributes): the first peak
            # and the second's height with derived widths, of band-limited voices held in
            # memory and in a file (the same types, different code paths) and of a cube
            # ("full" surrogate voices)
            for voices in (BandLimitedVoices(img, ky, kx, gamma, n_sd=n_sd),
                           BandLimitedVoices(img, ky, kx, gamma, n_sd=n_sd, workdir=wd), cube):
                for _ in peak_blocks(voices, 2, method="subtraction", memory_mb=1.0,
                                     second_amplitude_only=True, derived_widths=True):
                    pass
            # sparse_tile_seismic: band-limited voices beside the transform's tiles (one
            # here: a list of them reads through the same kernels, the same types)
            write_sparse_tile(img, wd / "sparse.npy", ky, kx, np.load(tile, mmap_mode="r"),
                              gamma, n_sd=n_sd)
            # transform_comparison_seismic: planted spectra (C order)
            amp = np.load(tile)
            spectra = np.ascontiguousarray(np.moveaxis(amp.reshape(len(ky), len(kx), -1), 2, 0))
            peaks_fast.gaussian_subtraction_fast(spectra, ky / img.shape[0], kx / img.shape[1],
                                                 4, gamma=gamma)
            del cube, voices, amp
        import llvmlite
        import numba

        kernels["numba"], kernels["llvmlite"] = numba.__version__, llvmlite.__version__
        for name, d in numba_dispatchers().items():
            kernels["kernels"][name] = sorted(signature_text(s) for s in d.signatures)
            timing["kernels"][name] = {"compiled": int(sum(d.stats.cache_misses.values())),
                                       "loaded": int(sum(d.stats.cache_hits.values())),
                                       "cache_path": d.stats.cache_path}
    timing.update(cpu_seconds=time.process_time() - c0, seconds=time.perf_counter() - t0,
                  peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    return kernels, timing
