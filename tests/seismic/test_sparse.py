"""The band-limited (non-redundant) voices of issue 3 against the full transform."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.seismic.sparse import coarse_size, interpolation_matrix, redundancy, sparse_stransform2d
from ipsw9.seismic.stransform import stransform2d


def test_coarse_voices_are_the_full_voices_at_their_samples():
    rng = np.random.default_rng(0)
    img = rng.standard_normal((60, 72))
    ky, kx = np.array([-6, 4, 10]), np.array([0, 3])
    full = stransform2d(img, ky, kx)
    coarse = sparse_stransform2d(img, ky, kx, n_sd=6.0, interpolate=False)
    for i in range(3):
        for j in range(2):
            c = coarse[i][j]
            my, mx = c.shape
            if 60 % my == 0 and 72 % mx == 0:  # samples fall on pixels: compare exactly
                sub = full[i, j][:: 60 // my, :: 72 // mx]
                np.testing.assert_allclose(c, sub, atol=1e-6 * np.abs(full[i, j]).max())
            assert my < 60 or mx < 72 or (ky[i] / 60) ** 2 + (kx[j] / 72) ** 2 > 0.02


def test_interpolated_amplitudes_close_and_storage_smaller():
    rng = np.random.default_rng(1)
    img = np.cumsum(rng.standard_normal((64, 80)), axis=0)
    ky, kx = np.arange(-12, 13, 3), np.arange(0, 9, 4)
    full = np.abs(stransform2d(img, ky, kx))
    approx = sparse_stransform2d(img, ky, kx)
    assert np.abs(full - approx).max() < 0.1 * full.max()
    assert redundancy(img.shape, ky, kx, 1.0, n_sd=5.0)["ratio"] > 2


def test_interpolation_matrix_rows_sum_to_one_and_reproduce_samples():
    w = interpolation_matrix(12, 4)
    np.testing.assert_allclose(w.sum(1), 1.0)
    np.testing.assert_allclose(w[::3], np.eye(4))
    assert coarse_size(100, 0.0) == 1 and coarse_size(100, 0.5) <= 100


def test_streamed_tile_equals_in_memory_band_limited_voices(tmp_path):
    from ipsw9.seismic.sparse import write_sparse_tile
    from ipsw9.seismic.stransform import write_cube

    rng = np.random.default_rng(2)
    img = np.cumsum(rng.standard_normal((40, 56)), axis=1)
    ky, kx = np.array([-8, -3, 0, 5, 9]), np.array([0, 2, 5])
    write_cube(img, tmp_path / "full.npy", ky, kx, memory_mb=64)
    full = np.load(tmp_path / "full.npy", mmap_mode="r")
    res = write_sparse_tile(img, tmp_path / "sparse.npy", ky, kx, full, 1.0,
                            n_sd=5.0)
    got = np.load(tmp_path / "sparse.npy")
    want = sparse_stransform2d(img, ky, kx)
    np.testing.assert_allclose(got, want, rtol=1e-4, atol=1e-5 * want.max())
    assert res["max_abs_difference"] == np.float32(np.abs(np.asarray(full) - got).max())
    assert res["max_amplitude"] == np.asarray(full).max()


def test_a_tile_over_several_full_tiles_is_their_tiles_bytes_side_by_side(tmp_path):
    """A band-limited job that takes consecutive transform tiles (sparse.n_tiles below
    transform.n_tiles) writes each voice as the one-tile jobs do, byte for byte, and compares
    it with the right full tile."""
    from ipsw9.seismic.sparse import write_sparse_tile
    from ipsw9.seismic.stransform import write_cube

    rng = np.random.default_rng(4)
    img = np.cumsum(rng.standard_normal((36, 44)), axis=1)
    ky, kx = np.array([-8, -3, 0, 5, 9]), np.array([0, 2, 5])
    parts = (slice(0, 2), slice(2, 5))
    fulls, alone = [], []
    for t, sel in enumerate(parts):
        write_cube(img, tmp_path / f"full{t}.npy", ky[sel], kx, memory_mb=64)
        fulls.append(np.load(tmp_path / f"full{t}.npy", mmap_mode="r"))
        alone.append(write_sparse_tile(img, tmp_path / f"one{t}.npy", ky[sel], kx, fulls[t], 1.0,
                                       n_sd=5.0))
    both = write_sparse_tile(img, tmp_path / "both.npy", ky, kx, fulls, 1.0, n_sd=5.0)
    got = np.load(tmp_path / "both.npy")
    want = np.concatenate([np.load(tmp_path / f"one{t}.npy") for t in range(2)])
    assert got.tobytes() == want.tobytes()
    assert both["max_abs_difference"] == max(r["max_abs_difference"] for r in alone)
    assert both["max_amplitude"] == max(r["max_amplitude"] for r in alone)
    with pytest.raises(ValueError, match="do not hold the"):
        write_sparse_tile(img, tmp_path / "bad.npy", ky, kx, fulls[:1], 1.0, n_sd=5.0)
    assert not (tmp_path / "bad.npy").exists()


@pytest.mark.parametrize("shape", [(40, 56), (37, 51), (463, 951), (64, 1), (1, 9)])
def test_hermitian_spectrum_gives_the_whole_spectrums_bits(shape):
    """The half spectrum's gathers are fft2's values bit for bit, the mirrored columns
    included, and into a given buffer (shapes even and odd, F3's)."""
    import scipy.fft as sfft

    from ipsw9.seismic import sparse

    rng = np.random.default_rng(sum(shape))
    img = rng.standard_normal(shape).astype(np.float32)
    full = sfft.fft2(img.astype(float))
    spec = sparse.HermitianSpectrum(img)
    assert spec.shape == shape and spec.half and spec.nbytes == full[:, :shape[1] // 2 + 1].nbytes
    ny, nx = shape
    picks = [(np.arange(ny), np.arange(nx)),  # the whole spectrum back
             (rng.integers(0, ny, 7), rng.integers(0, nx, 11)),
             ((np.arange(-3, 4) + 2) % ny, (np.arange(-4, 5) + 1) % nx)]  # a voice's band
    for rows, cols in picks:
        want = full[np.ix_(rows, cols)]
        assert spec.take(rows, cols).tobytes() == want.tobytes()
        buf = np.full(rows.size * cols.size + 5, np.nan, np.complex128)
        got = spec.take(rows, cols, buf[:want.size].reshape(want.shape))
        assert got.base is buf and buf[:want.size].tobytes() == want.tobytes()


def test_hermitian_spectrum_keeps_the_whole_where_a_mirror_differs(monkeypatch):
    """Where the FFT's second half is not its first's conjugates bit for bit (another
    implementation), the whole spectrum is kept: the same values."""
    import scipy.fft as sfft

    from ipsw9.seismic import sparse

    img = np.random.default_rng(3).standard_normal((12, 10))
    full = sfft.fft2(img)
    off = full.copy()
    off[5, 7] += 1e-12  # one upper-half value, not its mirror's conjugate
    monkeypatch.setattr(sparse.sfft, "fft2", lambda x: off.copy())
    spec = sparse.HermitianSpectrum(img)
    assert not spec.half and spec.data.shape == (12, 10)
    rows, cols = np.arange(12), np.arange(10)
    assert spec.take(rows, cols).tobytes() == off.tobytes()
    assert sparse._mirrors_exactly(full, 6) and not sparse._mirrors_exactly(off, 6)
    with_nan = full.copy()
    with_nan[2, 8] = np.nan  # a NaN is not its mirror
    assert not sparse._mirrors_exactly(with_nan, 6)
    assert not sparse._mirrors_exactly(np.asfortranarray(full), 6)  # another layout: whole
    # Checked in blocks of columns: a difference in the last block is found too.
    monkeypatch.setattr(sparse, "_MIRROR_CHECK_BYTES", 16 * 12)  # one column a block
    late = full.copy()
    late[3, 9] = np.conj(late[-3 % 12, 1]) * (1 + 1e-15)
    assert sparse._mirrors_exactly(full, 6) and not sparse._mirrors_exactly(late, 6)


def test_tile_written_by_blocks_of_rows_is_each_voices_whole_bytes(tmp_path, monkeypatch):
    """write_sparse_tile interpolates, writes and compares a voice by blocks of rows: every
    voice is interpolate_voice's bytes of the whole coarse voice, the agreement the whole
    cube's, however many rows a block holds, from the image or its spectrum."""
    from ipsw9.seismic import sparse
    from ipsw9.seismic.stransform import write_cube

    rng = np.random.default_rng(5)
    img = np.cumsum(rng.standard_normal((45, 38)), axis=0).astype(np.float32)
    ky, kx = np.array([-9, -2, 0, 6]), np.array([0, 3, 7])
    write_cube(img, tmp_path / "full.npy", ky, kx, memory_mb=64)
    full = np.load(tmp_path / "full.npy", mmap_mode="r")
    spec = sparse.HermitianSpectrum(img)
    whole = np.fft.fft2(img.astype(float))  # (any spectrum: the voices' own, in a buffer below)
    buf = np.empty(45 * 38, np.complex128)
    for a, b in ((-9, 0), (6, 7)):
        alone = sparse._coarse_voice(whole, a, b, 1.0, 5.0)
        assert sparse._coarse_voice(whole, a, b, 1.0, 5.0, buf).tobytes() == alone.tobytes()
    want = np.stack([[sparse.interpolate_voice(
        sparse._coarse_voice(spec, int(a), int(b), 1.0, 5.0), img.shape) for b in kx]
        for a in ky])
    diff = np.float32(np.abs(np.asarray(full) - want).max())
    for rows_a_block in (1, 7, 45, 200):
        monkeypatch.setattr(sparse, "_TILE_BLOCK_BYTES", 4 * 38 * rows_a_block)
        for source in (img, spec):
            out = tmp_path / f"tile_{rows_a_block}.npy"
            res = sparse.write_sparse_tile(source, out, ky, kx, full, 1.0, n_sd=5.0)
            assert np.load(out).tobytes() == want.tobytes(), rows_a_block
            assert res["max_abs_difference"] == diff
            assert res["max_amplitude"] == np.asarray(full).max()


def test_band_limited_voices_read_like_a_cube_and_equal_the_interpolated_transform():
    from ipsw9.seismic.sparse import BandLimitedVoices, _columns_abs, _columns_abs_numpy

    rng = np.random.default_rng(4)
    img = np.cumsum(rng.standard_normal((50, 72)), axis=0)
    ky, kx = np.arange(-12, 13, 3), np.arange(0, 9, 4)
    bl = BandLimitedVoices(img, ky, kx, 1.0, n_sd=5.0)
    want = sparse_stransform2d(img, ky, kx, n_sd=5.0)
    assert bl.shape == want.shape
    # By row blocks of any size, into a reused buffer, as the peak picker reads a cube.
    buf = np.empty(want.size, np.float32)
    got = np.concatenate([bl.rows(y0, min(50, y0 + 7), out=buf).copy()
                          for y0 in range(0, 50, 7)], axis=2)
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-6 * want.max())
    assert bl.nbytes < 8 * want.size / 2  # the coarse voices: fewer complex samples than pixels
    # The compiled amplitude pass against its numpy reference.
    part = (rng.standard_normal((5, 9)) + 1j * rng.standard_normal((5, 9))).astype(np.complex64)
    b0, b1 = rng.integers(0, 9, 30), rng.integers(0, 9, 30)
    fx = rng.uniform(0, 1, 30).astype(np.float32)
    a, b = np.empty((5, 30), np.float32), np.empty((5, 30), np.float32)
    _columns_abs(part, b0, b1, fx, a)
    _columns_abs_numpy(part, b0, b1, fx, b)
    np.testing.assert_allclose(a, b, rtol=1e-6)


def test_coarse_voices_are_their_formula_bit_for_bit(tmp_path):
    # _coarse_voice works in place on its gathered block; it must give the bytes of the plain
    # formula (window products, the inverse FFT, times My Mx, divided by Ny Nx), and the
    # held voices those of its complex64 cast, in memory and on disk.
    import scipy.fft as sfft

    from ipsw9.seismic.sparse import BandLimitedVoices, _coarse_shape, _coarse_voice
    from ipsw9.seismic.stransform import window

    rng = np.random.default_rng(12)
    img = rng.standard_normal((120, 96))
    spec = sfft.fft2(img)
    ky, kx = np.array([-30, -7, 0, 5, 44]), np.array([0, 3, 20])
    expect = []
    for a in ky:
        for b in kx:
            ny, nx = spec.shape
            nu2 = (a / ny) ** 2 + (b / nx) ** 2
            my, mx = _coarse_shape(ny, nx, int(a), int(b), 1.0, 5.0)
            py = sfft.fftfreq(my, 1.0 / my).astype(int)
            px = sfft.fftfreq(mx, 1.0 / mx).astype(int)
            gy = window(ny, nu2, 1.0)[py % ny]
            gx = window(nx, nu2, 1.0)[px % nx]
            block = spec[np.ix_((py + a) % ny, (px + b) % nx)] * gy[:, None] * gx[None, :]
            want = sfft.ifft2(block) * (my * mx) / (ny * nx)
            got = _coarse_voice(spec, int(a), int(b), 1.0, 5.0)
            assert got.dtype == want.dtype and got.tobytes() == want.tobytes(), (a, b)
            expect.append(want.astype(np.complex64))
    for workdir in (None, tmp_path):  # in memory; in files laid out by bands of rows
        bl = BandLimitedVoices(img, ky, kx, 1.0, n_sd=5.0, workdir=workdir)
        held = [bl.coarse_voice(i, j) for i in range(ky.size) for j in range(kx.size)]
        assert all(h.tobytes() == e.tobytes() for h, e in zip(held, expect)), workdir


def _signed_values(rng, n):
    """Values from 1e-8 to 1e8 and zeros of both signs, mixed: no product of two underflows
    (where one does, numpy's fused multiply-adds on FMA hardware can give the zero the other
    sign; an amplitude is the same either way)."""
    pool = np.array([0.0, -0.0, 1.5, -1.5])
    v = rng.standard_normal(n) * 10.0 ** rng.integers(-8, 8, n)
    pick = rng.random(n) < 0.4
    v[pick] = rng.choice(pool, pick.sum())
    return v


def test_compiled_voice_products_are_numpys_bit_for_bit_signed_zeros_included():
    # The compiled gather-and-window and scale-and-cast write numpy's complex arithmetic out
    # (times (g + 0j), divided by (n + 0j)): the same bits as numpy's operators, the signs of
    # zeros included, on values chosen to reach every case.
    from ipsw9.seismic.sparse import _voice_samples, _voice_spectrum

    if _voice_spectrum is None:
        pytest.skip("numba not installed")
    rng = np.random.default_rng(31)
    spec = (_signed_values(rng, 40 * 36) + 1j * _signed_values(rng, 40 * 36)).reshape(40, 36)
    rows, cols = rng.integers(0, 40, 17), rng.integers(0, 36, 11)
    gy, gx = np.abs(_signed_values(rng, 17)), _signed_values(rng, 11)
    gy[:3] = (0.0, -0.0, 1.0)
    got = np.empty((17, 11), np.complex128)
    _voice_spectrum(spec, rows, rows, cols, 36, 36, gy, gx, got)  # a whole spectrum (h = nx)
    want = spec[np.ix_(rows, cols)] * gy[:, None] * gx[None, :]
    assert got.view(np.uint64).tobytes() == want.view(np.uint64).tobytes()
    # Its Hermitian half (columns 0 .. 18): the upper columns the mirrors' conjugates.
    herm = spec + np.conj(spec[(-np.arange(40)) % 40][:, (-np.arange(36)) % 36])
    _voice_spectrum(herm[:, :19].copy(), rows, (-rows) % 40, cols, 19, 36, gy, gx, got)
    want = herm[np.ix_(rows, cols)] * gy[:, None] * gx[None, :]
    assert got.view(np.uint64).tobytes() == want.view(np.uint64).tobytes()
    c = (_signed_values(rng, 23 * 19) + 1j * _signed_values(rng, 23 * 19)).reshape(23, 19)
    re, im = np.empty(c.size, np.float32), np.empty(c.size, np.float32)
    _voice_samples(c, float(23 * 19), 1.0 / (120 * 96), re, im)
    want = ((c * (23 * 19)) / (120 * 96)).astype(np.complex64).ravel()
    assert re.view(np.uint32).tobytes() == want.real.copy().view(np.uint32).tobytes()
    assert im.view(np.uint32).tobytes() == want.imag.copy().view(np.uint32).tobytes()


def test_coarse_voice_parts_refuses_buffers_of_another_size():
    import scipy.fft as sfft

    from ipsw9.seismic.sparse import _coarse_shape, _coarse_voice_parts

    spec = sfft.fft2(np.random.default_rng(3).standard_normal((40, 30)))
    my, mx = _coarse_shape(40, 30, 5, 2, 1.0, 5.0)
    good = np.empty(my * mx, np.float32)
    with pytest.raises(ValueError, match=f"{my} x {mx} samples"):
        _coarse_voice_parts(spec, 5, 2, 1.0, 5.0, good, np.empty(my * mx - 1, np.float32))


def test_held_voices_are_the_same_bits_without_the_compiled_voice_kernels(monkeypatch, tmp_path):
    from ipsw9.seismic import sparse

    rng = np.random.default_rng(8)
    img = np.cumsum(rng.standard_normal((50, 40)), axis=1)
    ky, kx = np.arange(-9, 10, 3), np.arange(0, 7, 2)
    held = {wd: sparse.BandLimitedVoices(img, ky, kx, 1.0, n_sd=5.0, workdir=wd)
            for wd in (None, tmp_path)}
    monkeypatch.setattr(sparse, "_voice_spectrum", None)
    for wd, fast in held.items():
        ref = sparse.BandLimitedVoices(img, ky, kx, 1.0, n_sd=5.0, workdir=wd)
        assert ref._re.tobytes() == fast._re.tobytes() and ref._im.tobytes() == fast._im.tobytes()


def test_voices_of_a_cached_geometry_are_those_worked_out_afresh(tmp_path):
    # The layer test's surrogates share one shape and voice grid: their coarse grids, taps,
    # band layout and window plans are worked out once (_voices_taps, _voices_geometry,
    # _voice_plan) and reused.  Every field's voices are the bits of a geometry worked out
    # for it alone, in memory and on disk, and using a geometry (building voices on it,
    # reading their rows and coarse voices) writes nothing into it.
    from ipsw9.seismic import sparse

    def clear():
        for cached in (sparse._voices_taps, sparse._voices_geometry, sparse._voice_plan):
            cached.cache_clear()

    def arrays(geo):
        return [geo.height, geo.width, *geo.ytaps, *geo.xtaps, geo.band_edges, geo.band_of_row,
                geo.base, geo.first, geo.stored_rows,
                *(r for rows in geo.band_rows for r in rows if isinstance(r, np.ndarray))]

    rng = np.random.default_rng(9)
    fields = [np.cumsum(rng.standard_normal((44, 52)), axis=i) for i in (0, 1, 0)]
    ky, kx = np.arange(-9, 10, 3), np.arange(0, 7, 2)
    for wd in (None, tmp_path):
        clear()
        first = sparse.BandLimitedVoices(fields[0], ky, kx, 1.0, n_sd=5.0, workdir=wd)
        geo = sparse._voices_geometry(44, 52, tuple(ky.tolist()), tuple(kx.tolist()), 1.0,
                                      5.0, 1 if wd is None else sparse.DISK_BANDS)
        if wd is not None:  # some runs wrap round: their rows are indices, copied
            assert any(isinstance(r, np.ndarray) for rows in geo.band_rows for r in rows)
        before = [np.array(a, copy=True) for a in arrays(geo)]
        cached = [first] + [sparse.BandLimitedVoices(f, ky, kx, 1.0, n_sd=5.0, workdir=wd)
                            for f in fields[1:]]
        assert sparse._voices_geometry.cache_info().hits == 3  # (the lookup above is one)
        assert sparse._voice_plan.cache_info().hits == 2 * ky.size * kx.size
        got = [(bl.rows(0, 44).copy(), [bl.coarse_voice(i, j) for i, j in
                                        np.ndindex(ky.size, kx.size)]) for bl in cached]
        for a, b in zip(before, arrays(geo)):
            np.testing.assert_array_equal(a, b)
        for f, bl, (rows, voices) in zip(fields, cached, got):
            clear()
            fresh = sparse.BandLimitedVoices(f, ky, kx, 1.0, n_sd=5.0, workdir=wd)
            assert fresh._re.tobytes() == bl._re.tobytes()
            assert fresh._im.tobytes() == bl._im.tobytes()
            np.testing.assert_array_equal(fresh.rows(0, 44), rows)
            for (i, j), v in zip(np.ndindex(ky.size, kx.size), voices):
                np.testing.assert_array_equal(fresh.coarse_voice(i, j), v)
    # Voices in memory and on disk in one job share the taps; a float32 gamma is its own key.
    clear()
    for wd in (None, tmp_path):
        sparse.BandLimitedVoices(fields[0], ky, kx, 1.0, n_sd=5.0, workdir=wd)
    assert sparse._voices_taps.cache_info().currsize == 1
    sparse._voices_taps(44, 52, tuple(ky.tolist()), tuple(kx.tolist()), np.float32(1.0), 5.0)
    assert sparse._voices_taps.cache_info().currsize == 2


def test_voices_written_to_disk_are_their_bytes_however_the_writes_fall(tmp_path, monkeypatch):
    # The coarse voices go to disk by one pwritev of a group's rows a band (views, no
    # concatenated copy): a write that stops short, anywhere in a buffer, is resumed, and
    # without pwritev the concatenation is written.
    import os

    from ipsw9.seismic import sparse

    rng = np.random.default_rng(4)
    arrays = [rng.standard_normal(k).astype(np.float32) for k in (5, 0, 17, 1, 9)]
    want = np.concatenate(arrays).tobytes()
    real = os.pwritev

    def short(fd, buffers, offset):  # at most 7 bytes a call
        head, left = [], 7
        for b in buffers:
            if not left:
                break
            head.append(memoryview(b)[:left])
            left -= head[-1].nbytes
        return real(fd, head, offset)

    for name, patch in (("short", short), ("none", None)):
        path = tmp_path / name
        path.write_bytes(b"\0" * (len(want) + 8))
        if patch is None:
            monkeypatch.delattr(os, "pwritev")
        else:
            monkeypatch.setattr(os, "pwritev", patch)
        fd = os.open(path, os.O_RDWR)
        try:
            sparse._pwritev_all(fd, arrays, 4)
        finally:
            os.close(fd)
        monkeypatch.undo()
        assert path.read_bytes() == b"\0" * 4 + want + b"\0" * 4


def test_compiled_voice_reader_equals_the_numpy_one_bit_for_bit():
    from ipsw9.seismic.sparse import BandLimitedVoices, _rows_compiled

    if _rows_compiled is None:
        pytest.skip("numba not installed")
    rng = np.random.default_rng(6)
    img = np.cumsum(rng.standard_normal((45, 64)), axis=0)
    bl = BandLimitedVoices(img, np.arange(-10, 11, 2), np.arange(0, 9, 2), 1.0, n_sd=5.0)
    for y0, y1 in ((0, 45), (3, 4), (17, 31)):
        fast = bl.rows(y0, y1).copy()
        ref = bl._rows_numpy(y0, y1, np.empty_like(fast))
        np.testing.assert_array_equal(fast, ref)


def test_coarse_voices_held_on_disk_read_as_in_memory_and_give_their_pages_back(tmp_path):
    # Fields whose coarse voices exceed a job's memory keep them in an unlinked temporary file
    # mapped into memory; the pages are given back every 1/16 of the image.
    from ipsw9.seismic.sparse import BandLimitedVoices

    rng = np.random.default_rng(5)
    img = np.cumsum(rng.standard_normal((40, 56)), axis=0)
    ky, kx = np.arange(-9, 10, 3), np.arange(0, 7, 3)
    disk = BandLimitedVoices(img, ky, kx, 1.0, n_sd=5.0, workdir=tmp_path)
    mem = BandLimitedVoices(img, ky, kx, 1.0, n_sd=5.0)
    assert list(tmp_path.iterdir()) == []  # unlinked at once: nothing is left behind
    for y0, y1 in ((0, 40), (5, 30), (39, 40)):
        np.testing.assert_array_equal(disk.rows(y0, y1), mem.rows(y0, y1))
    np.testing.assert_array_equal(disk.coarse_voice(2, 1), mem.coarse_voice(2, 1))
    assert disk.nbytes >= mem.nbytes  # band-major: the rows two bands read, twice
    # Fewer rows than bands (a band a row), every voice read row by row and whole.
    small = img[:9, :20]
    disk = BandLimitedVoices(small, ky[:4], kx, 1.0, n_sd=5.0, workdir=tmp_path)
    mem = BandLimitedVoices(small, ky[:4], kx, 1.0, n_sd=5.0)
    np.testing.assert_array_equal(np.concatenate([disk.rows(y, y + 1) for y in range(9)], 2),
                                  mem.rows(0, 9))
    for i, j in np.ndindex(4, kx.size):
        np.testing.assert_array_equal(disk.coarse_voice(i, j), mem.coarse_voice(i, j))
    # 116 MB of coarse voices (768 x 768, the chapter's 41 x 9 voices), written and then read
    # block by block in a fresh process: its peak RSS grows by at least a third of the
    # voices less than with the voices in memory.
    # The peak is reset after the kernel is loaded (compiling it, in a fresh clone, peaks
    # higher than what is measured): /proc/self/clear_refs, then VmHWM.
    probe = """
import sys
import numpy as np
from ipsw9.seismic.sparse import BandLimitedVoices
from ipsw9.seismic.stransform import voice_grid
def peak():
    with open("/proc/self/status") as f:
        return next(int(v.split()[1]) for v in f if v.startswith("VmHWM:")) * 1024
n = 768
img = np.cumsum(np.random.default_rng(1).standard_normal((n, n)), axis=0)
ky, kx = voice_grid((n, n), 0.25, 41, 0.1, 9)
BandLimitedVoices(img[:8, :8], ky[:2], kx[:2], 1.0, n_sd=5.0).rows(0, 8)  # load the kernel
with open("/proc/self/clear_refs", "w") as f:
    f.write("5")
before = peak()
held = BandLimitedVoices(img, ky, kx, 1.0, n_sd=5.0, workdir=sys.argv[1])
for y0 in range(0, n, 8):
    held.rows(y0, y0 + 8)
print(held.nbytes, peak() - before)
"""
    import subprocess
    import sys

    grown = {}
    for where, code in (("disk", probe), ("memory", probe.replace(", workdir=sys.argv[1]", ""))):
        run = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True,
                             text=True, timeout=300)
        assert run.returncode == 0, run.stderr[-2000:]
        nbytes, grown[where] = map(int, run.stdout.split())
    assert nbytes > 100e6 and grown["memory"] > nbytes, (nbytes, grown)
    # Band-major on disk: a block maps one band's pages, about 1/16 of the voices.
    assert grown["disk"] < grown["memory"] - 0.75 * nbytes, (nbytes, grown)


def test_dominant_comparison_picks_the_first_peak_as_the_exact_kernel(tmp_path):
    """The band-limited cube's dominant peak (derived widths: the width fitted after the
    position is not used) is the exact pick's first peak, bit for bit, and a cube compared with
    its own first peaks agrees everywhere."""
    from ipsw9.seismic.peaks import peaks_from_cube
    from ipsw9.seismic.sparse import dominant_comparison
    from ipsw9.seismic.stransform import open_cube, voice_grid, write_cube

    rng = np.random.default_rng(8)
    img = np.cumsum(rng.standard_normal((40, 48)), axis=0)
    ky, kx = voice_grid(img.shape, 0.25, 17, 0.1, 5)
    write_cube(img, tmp_path / "c.npy", ky, kx, memory_mb=64)
    cube = open_cube(tmp_path / "c.json")
    exact = peaks_from_cube(cube, 1, method="subtraction", memory_mb=64)
    first = np.stack([exact.ky[:, 0], exact.kx[:, 0]]).reshape(2, *img.shape)
    stats, dominant = dominant_comparison(
        cube, first, gamma=1.0, n_sd=5.0, memory_mb=1.0,
        tiles=[{"max_abs_difference": 0.0, "max_amplitude": 1.0}])
    assert dominant[2:4].tobytes() == first.tobytes()
    assert stats["dominant_agreement_within_half_step"] == 1.0
    assert np.all(dominant[4] == 0)
