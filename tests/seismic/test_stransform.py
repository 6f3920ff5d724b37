"""The S-transform against the definition, its identities, plane waves, and the on-disk cube."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ipsw9.seismic.peak_methods import plane_wave_local_spectrum
from ipsw9.seismic.stransform import (
    merge_tile_sidecars,
    open_cube,
    split_voices,
    stransform1d,
    stransform2d,
    stransform2d_reference,
    stransform2d_spatial,
    stransform_stack,
    voice_grid,
    write_cube,
    write_tile_index,
)

RNG = np.random.default_rng(42)
IMG = RNG.standard_normal((20, 26))
KY = np.array([-7, -3, 0, 2, 5])
KX = np.array([0, 1, 4, 9])


def test_matches_plain_per_voice_definition():
    s = stransform2d(IMG, KY, KX, gamma=0.8)
    r = stransform2d_reference(IMG, KY, KX, gamma=0.8)
    assert s.shape == (5, 4, 20, 26)
    np.testing.assert_allclose(s, r, atol=1e-12 * np.abs(r).max())


def test_single_precision_close_to_double():
    s = stransform2d(IMG, KY, KX, precision="single")
    r = stransform2d_reference(IMG, KY, KX)
    assert s.dtype == np.complex64
    np.testing.assert_allclose(s, r, atol=2e-6 * np.abs(r).max())


def test_matches_space_domain_eq_3_1():
    small = IMG[:10, :12]
    np.testing.assert_allclose(stransform2d(small, [-2, 3], [0, 2]),
                               stransform2d_spatial(small, [-2, 3], [0, 2]), atol=1e-12)


def test_sum_over_pixels_is_fourier_transform_and_mean_voice():
    s = stransform2d(IMG, KY, KX)
    spec = np.fft.fft2(IMG)
    np.testing.assert_allclose(s.sum(axis=(2, 3)), spec[np.ix_(KY % 20, KX % 26)], atol=1e-10)
    np.testing.assert_allclose(s[2, 0], IMG.mean(), atol=1e-14)  # nu = 0


def test_conjugate_symmetry_for_real_images():
    np.testing.assert_allclose(stransform2d(IMG, -KY, -KX), np.conj(stransform2d(IMG, KY, KX)),
                               atol=1e-13)


@settings(max_examples=25, deadline=None)
@given(ny=st.integers(6, 17), nx=st.integers(6, 17), gamma=st.floats(0.3, 3.0),
       seed=st.integers(0, 10_000))
def test_identities_hold_for_any_image(ny, nx, gamma, seed):
    img = np.random.default_rng(seed).standard_normal((ny, nx))
    ky, kx = np.array([-2, 1, 3]), np.array([0, 2])
    s = stransform2d(img, ky, kx, gamma)
    spec = np.fft.fft2(img)
    np.testing.assert_allclose(s.sum(axis=(2, 3)), spec[np.ix_(ky % ny, kx % nx)], atol=1e-9)
    np.testing.assert_allclose(stransform2d(img, -ky, -kx, gamma), np.conj(s), atol=1e-10)


def test_plane_wave_peaks_at_planted_wavevector_everywhere():
    ny, nx, k0 = 64, 64, (6, 3)
    y, x = np.mgrid[:ny, :nx]
    img = np.cos(2 * np.pi * (k0[0] * y / ny + k0[1] * x / nx) + 0.4)
    ky, kx = np.arange(-12, 13), np.arange(0, 9)
    amp = np.abs(stransform2d(img, ky, kx))
    flat = amp.reshape(-1, ny * nx).argmax(0)
    iy, ix = np.unravel_index(flat, (ky.size, kx.size))
    # Every pixel: peak at the planted voice (the image is periodic, so no border effects).
    assert np.all(ky[iy] == k0[0]) and np.all(kx[ix] == k0[1])
    # ... with the analytic local spectrum of a plane wave (pixel 0, phase 0.4).
    ref = plane_wave_local_spectrum(ky / ny, kx / nx, np.array([[[k0[0] / ny, k0[1] / nx]]]),
                                    np.array([[1.0]]), np.array([[0.4]]))[0]
    np.testing.assert_allclose(amp[:, :, 0, 0], ref, atol=1e-12)


def test_stransform1d_is_the_2d_definition_in_1d_and_stockwell():
    h = RNG.standard_normal(40)
    k = np.array([0, 1, 5, 13, -4])
    s = stransform1d(h, k)
    np.testing.assert_allclose(s, stransform2d(h[:, None], k, [0])[:, 0, :, 0], atol=1e-13)
    np.testing.assert_allclose(s.sum(1), np.fft.fft(h)[k % 40], atol=1e-10)
    # Stockwell (1996) eq. with H normalised by 1/N: S[j, n] = sum_m H[m+n] e^{-2 pi^2 m^2/n^2}
    # e^{i 2 pi m j / N}, m over all signed frequencies.
    n, N = 5, 40
    big_h = np.fft.fft(h) / N
    m = np.fft.fftfreq(N, 1 / N)
    direct = np.array([(big_h[(m.astype(int) + n) % N] * np.exp(-2 * np.pi**2 * m**2 / n**2)
                        * np.exp(2j * np.pi * m * j / N)).sum() for j in range(N)])
    np.testing.assert_allclose(s[2], direct, atol=1e-12)


def test_bad_arguments():
    with pytest.raises(ValueError, match="2D"):
        stransform2d(np.zeros(5), [1], [1])
    with pytest.raises(ValueError, match="gamma"):
        stransform2d(IMG, [1], [1], gamma=0)
    with pytest.raises(ValueError, match="integer"):
        stransform2d(IMG, [1.5], [1])
    with pytest.raises(ValueError, match="non-finite"):
        stransform2d(np.full((4, 4), np.nan), [1], [1])


def test_voice_grid_half_plane_and_tiles():
    ky, kx = voice_grid((100, 50), 0.2, 9, 0.1, 3)
    assert np.all(kx >= 0) and kx[0] == 0 and np.all(np.diff(ky) > 0)
    np.testing.assert_array_equal(ky, -ky[::-1])
    tiles = split_voices(ky.size, 4)
    assert len(tiles) == 4 and np.array_equal(np.concatenate(tiles), np.arange(ky.size))
    assert len(split_voices(2, 5)) == 5  # surplus tiles are empty


@pytest.mark.parametrize("memory_mb", [64, 1024])
def test_cube_round_trip_pixel_voice_and_phase(tmp_path, memory_mb):
    img = RNG.standard_normal((48, 40))
    ky, kx = np.arange(-8, 9, 2), np.arange(0, 7, 3)
    side = write_cube(img, tmp_path / "c.npy", ky, kx, phase=True, memory_mb=memory_mb,
                      sample_interval=0.004, trace_spacing=25.0, meta={"who": "test"})
    ref = stransform2d(img, ky, kx)
    cube = open_cube(tmp_path / "c.json")
    assert cube.shape == (9, 3, 48, 40) and side["provenance"] == {"who": "test"}
    np.testing.assert_allclose(cube.pixel(7, 30), np.abs(ref[:, :, 7, 30]), rtol=1e-5,
                               atol=1e-6)
    np.testing.assert_allclose(cube.voice(3, 2), np.abs(ref[3, 2]), rtol=1e-5, atol=1e-6)
    dphi = np.angle(np.exp(1j * (cube.voice(3, 2, phase=True) - np.angle(ref[3, 2]))))
    big = np.abs(ref[3, 2]) > 1e-3 * np.abs(ref[3, 2]).max()
    assert np.abs(dphi[big]).max() < 1e-4
    meta = json.loads((tmp_path / "c.json").read_text())
    np.testing.assert_allclose(meta["ky_cycles_per_unit"], ky / 48 / 0.004)
    np.testing.assert_allclose(meta["kx_cycles_per_m"], kx / 40 / 25.0)
    assert np.load(tmp_path / "c.npy", mmap_mode="r").dtype == np.float32


def test_tiles_gather_to_the_same_cube(tmp_path):
    img = RNG.standard_normal((32, 36))
    ky, kx = np.arange(-6, 7, 2), np.arange(0, 5, 2)
    sides = []
    for t, sel in enumerate([*split_voices(ky.size, 3), np.array([], dtype=int)]):
        write_cube(img, tmp_path / f"t{t}.npy", ky[sel], kx)
        sides.append(tmp_path / f"t{t}.json")
    write_tile_index(sides, tmp_path / "cube.json")
    cube = open_cube(tmp_path / "cube.json")
    ref = np.abs(stransform2d(img, ky, kx))
    assert cube.shape == ref.shape
    np.testing.assert_allclose(cube.rows(0, 32), ref, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(cube.pixel(5, 6), ref[:, :, 5, 6], rtol=1e-5, atol=1e-6)


def test_merged_tile_sidecars_describe_the_tiles_side_by_side(tmp_path):
    """merge_tile_sidecars: consecutive tiles as one slab (the band-limited jobs' tiles), the
    same ky voices, wavenumbers and shape as the gather's index of them; empty surplus tiles
    add nothing; tiles the gather would refuse are refused."""
    img = RNG.standard_normal((24, 30))
    ky, kx = np.arange(-6, 7, 2), np.arange(0, 5, 2)
    sides = []
    for t, sel in enumerate([*split_voices(ky.size, 3), np.array([], dtype=int)]):
        write_cube(img, tmp_path / f"t{t}.npy", ky[sel], kx)
        sides.append(json.loads((tmp_path / f"t{t}.json").read_text()))
        sides[-1]["provenance"] = {"image": "x.npy", "tile": t, "n_tiles": 4}
    merged = merge_tile_sidecars(sides[1:])
    index = write_tile_index([tmp_path / f"t{t}.json" for t in (1, 2, 3)], tmp_path / "i.json")
    for key in ("ky_index", "ky_cycles_per_sample", "ky_cycles_per_unit", "shape",
                "kx_index", "image_shape", "gamma"):
        assert merged[key] == index[key], key
    assert merged["provenance"] == {"image": "x.npy", "tiles": [1, 2], "n_tiles": 4}
    assert merge_tile_sidecars([sides[0]])["ky_index"] == sides[0]["ky_index"]
    with pytest.raises(ValueError, match="disjoint and ascending"):
        merge_tile_sidecars([sides[1], sides[0]])
    other = {**sides[1], "kx_index": [0, 1, 2]}
    with pytest.raises(ValueError, match="b: tile disagrees with a on 'kx_index'"):
        merge_tile_sidecars([sides[0], other], ["a", "b"])
    with pytest.raises(ValueError, match="no non-empty tiles to merge"):
        merge_tile_sidecars([sides[3]])


def test_cube_pixels_and_voices_equal_the_map_and_leave_none_of_it_resident(tmp_path):
    # pixel() and voice() read by positioned reads: what the memory map holds, and a pass
    # over the cube (200 pixels, every voice) leaves none of its pages in the resident set,
    # where the same reads through the map hold most of the file (the kernel maps the pages
    # around each fault).  In a fresh process, on a 64 MB cube.
    import subprocess
    import sys

    amp = np.lib.format.open_memmap(tmp_path / "c.npy", mode="w+", dtype=np.float32,
                                    shape=(16, 4, 512, 512))
    rng = np.random.default_rng(5)  # (not the module's RNG: later tests' data stay as they are)
    amp[:] = rng.random(amp.shape[1:], dtype=np.float32)[None] + np.arange(16)[:, None, None,
                                                                           None]
    amp.flush()
    del amp
    # The layer test's surrogate maps are read the same way: a 53 MB file of 64 of them.
    np.save(tmp_path / "maps.npy", np.zeros((64, 6, 256, 136), np.float32))
    probe = """
import sys
import numpy as np
from ipsw9.seismic.layers import surrogate_maps
from ipsw9.seismic.resources import resident_set_bytes
from ipsw9.seismic.stransform import STCube
a = np.load(sys.argv[1], mmap_mode="r")
cube = STCube(meta={}, amps=[a], phases=None,
              ky_cps=np.zeros(16), kx_cps=np.zeros(4))
pts = np.random.default_rng(0).integers(0, 512, size=(200, 2))
def grown(read):
    base = resident_set_bytes()
    for y, x in pts:
        read("pixel", y, x)
    for i in range(16):
        for j in range(4):
            read("voice", i, j)
    return resident_set_bytes() - base
positioned = grown(lambda k, i, j: cube.pixel(i, j) if k == "pixel" else cube.voice(i, j))
base = resident_set_bytes()
for m in surrogate_maps([sys.argv[2]]):  # (a map would be held until its file is read)
    positioned = max(positioned, resident_set_bytes() - base)
mapped = grown(lambda k, i, j: np.array(a[:, :, i, j] if k == "pixel" else a[i, j]))
# (compared last: reading through the map first would have mapped it)
same = all(np.array_equal(cube.pixel(y, x), a[:, :, y, x]) for y, x in pts[:5])
same &= np.array_equal(cube.voice(7, 3), a[7, 3])
print(int(same), positioned, mapped)
"""
    run = subprocess.run([sys.executable, "-c", probe, str(tmp_path / "c.npy"),
                          str(tmp_path / "maps.npy")],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    same, positioned, mapped = map(int, run.stdout.split())
    assert same
    assert positioned < 16e6, positioned
    assert mapped > 32e6, mapped  # the probe sees what the map would have cost


def test_cube_pixel_or_voice_outside_the_cube_is_an_index_error(tmp_path):
    img = np.random.default_rng(6).standard_normal((12, 10))
    write_cube(img, tmp_path / "c.npy", np.arange(-2, 3), [0, 1])
    cube = open_cube(tmp_path / "c.json")
    with pytest.raises(IndexError, match=r"pixel \(12, 0\) outside the image's 12 x 10"):
        cube.pixel(12, 0)
    with pytest.raises(IndexError, match="outside"):
        cube.pixel(0, -1)
    with pytest.raises(TypeError):
        cube.pixel(1.5, 2)  # not silently row 1
    assert cube.pixel(np.int32(3), np.uint8(4)).shape == (5, 2)
    for iky, ikx in ((5, 0), (-1, 0), (0, 2), (0, -1)):
        with pytest.raises(IndexError, match="voice index"):
            cube.voice(iky, ikx)
    with pytest.raises(TypeError):
        cube.voice(0, 1.0)


def test_cube_writer_rejects_negative_kx_and_leaves_nothing(tmp_path):
    with pytest.raises(ValueError, match="half plane"):
        write_cube(IMG, tmp_path / "c.npy", [1], [-1])
    with pytest.raises(ValueError, match="non-finite"):
        write_cube(np.full((8, 8), np.inf), tmp_path / "c.npy", [1], [1])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("precision", ["double", "single"])
def test_stack_transform_is_each_image_alone_bit_for_bit(precision):
    # A stack of equal images (the denoisers' tiles) by one call per voice: the same operations
    # on each image as stransform2d of it alone, with two leading axes to check their order.
    imgs = RNG.standard_normal((2, 3, 20, 28))
    ky, kx = [-7, -1, 0, 4, 9], [0, 3, 14]
    st = stransform_stack(imgs, ky, kx, 1.3, precision=precision)
    assert st.shape == (5, 3, 2, 3, 20, 28)
    for a in range(2):
        for b in range(3):
            alone = stransform2d(imgs[a, b], ky, kx, 1.3, precision=precision)
            assert np.array_equal(st[:, :, a, b], alone)
    # and the definition itself (independent of the pruned FFTs), on one image of the stack
    ref = stransform2d_reference(imgs[1, 2], ky, kx, 1.3)
    tol = 1e-12 if precision == "double" else 1e-5
    assert np.abs(st[:, :, 1, 2] - ref).max() < tol * np.abs(ref).max()


@pytest.mark.parametrize("shape", [(256, 320), (320, 256)], ids=["rows_first", "columns_first"])
def test_voice_second_pass_runs_in_place_with_the_same_values(shape):
    # The second 1D pass of a voice's pruned inverse FFT overwrites the voice's buffer
    # (overwrite_x): no second full-size complex array in the batch (33.5 MB a voice at
    # 2048 x 2048), the values those of the definition (eq. 3.1, explicit DFT matrices) to
    # single precision.  The window is isotropic, so the pruned first pass runs over rows
    # where Ny <= Nx and over columns where Ny > Nx: both branches.
    import tracemalloc

    from ipsw9.seismic.stransform import _voice_batches

    rng = np.random.default_rng(11)
    img = rng.standard_normal(shape)
    ky, kx = np.array([2]), np.array([1])
    n = img.size * 8  # bytes of one complex64 image
    next(_voice_batches(img, ky, kx, 1.0, "single", 1, 1))  # scipy.fft's lazy imports, not traced
    tracemalloc.start()
    try:
        _, s = next(_voice_batches(img, ky, kx, 1.0, "single", 1, 1))
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    # The spectrum and the voice's buffer (2 n; the image's float32 copy, n / 2, is gone by
    # then) and the pruned first pass's few rows or columns: 2.03 n; an out-of-place second
    # pass holds n more (3.02-3.04 n measured with it, in both branches).
    assert peak < 2.5 * n, f"{peak / n:.2f} complex images traced"
    expected = stransform2d_reference(img, ky, kx, 1.0)[0, 0]
    np.testing.assert_allclose(s[0], expected, rtol=0, atol=2e-5 * np.abs(expected).max())
