"""Declared memory of the seismic jobs: base + bytes per pixel of the prepared section."""

from __future__ import annotations

import json

import numpy as np
import pytest
from snakemake.iocontainers import Namedlist

from ipsw9.seismic.resources import (
    mem_for_section,
    mem_for_window,
    section_mem_mb,
    section_shape,
    tile_groups,
)


def test_shape_from_image_meta_or_cube_and_the_declared_mb(tmp_path):
    img, meta, cube = tmp_path / "image.npy", tmp_path / "image.json", tmp_path / "cube.json"
    np.save(img, np.zeros((463, 951), np.float32))
    meta.write_text(json.dumps({"shape": [463, 951]}))
    cube.write_text(json.dumps({"image_shape": [463, 951]}))
    for kw in ({"image": img}, {"meta": meta}, {"cube": cube}):
        assert section_shape(**kw) == (463, 951)
    # 2048^2 pixels at 1 MB per 2^20 bytes: 4 MB per byte per pixel.
    assert section_mem_mb(400, 1700, (2048, 2048)) == 400 + 1700 * 4
    assert section_mem_mb(307, 80, (463, 951)) == int(307 + 80 * 463 * 951 / 2**20)
    # As Snakemake calls it: the job's inputs, the image preferred over meta and cube.
    fn = mem_for_section(307, 80)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"shape": [10, 10]}))
    assert fn(None, Namedlist(fromdict={"image": str(img), "meta": str(other)})) == 340
    assert fn(None, {"cube": str(cube)}) == 340
    with pytest.raises(ValueError, match="needs an image"):
        fn(None, {"peaks": "x"})


def test_window_memory_counts_the_window_not_the_section(tmp_path):
    # the transform comparison works on the central window of at most max_shape
    big, small = tmp_path / "big.npy", tmp_path / "small.npy"
    np.save(big, np.zeros((2048, 2048), np.float32))
    np.save(small, np.zeros((160, 200), np.float32))
    fn = mem_for_window(400, 24000, [256, 256])
    assert fn(None, {"image": str(big)}) == section_mem_mb(400, 24000, (256, 256))
    assert fn(None, {"image": str(small)}) == section_mem_mb(400, 24000, (160, 200))


def test_release_free_heap_gives_freed_arrays_back_to_the_system():
    # numpy arrays below glibc's mmap threshold live on the heap; freed under a live one they
    # stay resident until malloc_trim.  In a fresh process: 2000 arrays of 100 kB (200 MB)
    # freed but the last, then release_free_heap: the resident set falls by most of them.
    import subprocess
    import sys

    probe = """
import numpy as np
from ipsw9.seismic.resources import release_free_heap, resident_set_bytes
arrays = [np.ones(12_500) for _ in range(2000)]
last = arrays[-1]
del arrays
before = resident_set_bytes()
ran = release_free_heap()
print(int(ran), before - resident_set_bytes())
"""
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    ran, freed = map(int, run.stdout.split())
    if not ran:
        pytest.skip("no malloc_trim in this C library")
    assert freed > 150e6, freed


def test_tile_groups_share_the_tiles_out_in_consecutive_runs():
    for n_tiles in range(1, 30):
        for n_jobs in range(1, 35):
            groups = tile_groups(n_tiles, n_jobs)
            assert len(groups) == min(n_tiles, n_jobs)
            assert [t for g in groups for t in g] == list(range(n_tiles))  # each once, in order
            sizes = [len(g) for g in groups]
            assert min(sizes) >= 1 and max(sizes) - min(sizes) <= 1
    assert tile_groups(4, 2) == [[0, 1], [2, 3]]
    with pytest.raises(ValueError, match="must be >= 1"):
        tile_groups(4, 0)
