"""Memory the seismic chapter's jobs declare (``resources: mem_mb``), from the section's size.

A job's peak memory is a fixed part (the interpreter with numpy/pandas/numba, the voice buffers
bounded by ``seismic.transform.memory_mb``) plus what grows with the section (per-pixel peaks,
attribute maps, gathered tables).  ``workflow/rules/seismic.smk`` declares each rule's
``base_mb`` and ``bytes_per_pixel`` from measured peak RSS (benchmarks/seismic_chapter.py, whole
F3 and the 2048 x 2048 synthetic); the shape is read from the job's input when it runs, so the
declaration follows the section actually prepared (crop, decimation).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

__all__ = ["mem_for_section", "mem_for_window", "section_mem_mb", "section_shape"]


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
    """:func:`mem_for_section` of a job that works on the central window of at most
    ``max_shape`` of the section in its ``image`` input (the transform comparison,
    :func:`~ipsw9.seismic.compare_transforms.central_window`): its pixels, not the section's."""

    def mem_mb(wildcards: object, input: Mapping[str, str]) -> int:
        ny, nx = section_shape(image=input["image"])
        return section_mem_mb(base_mb, bytes_per_pixel,
                              (min(ny, int(max_shape[0])), min(nx, int(max_shape[1]))))

    return mem_mb
