"""Edge/layer detection pieces: surrogates, contrast, FDR, scores, correlation test."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.seismic.classify import peak_features, pseudosection
from ipsw9.seismic.layers import (
    _bh,
    analytic_signal,
    attribute_maps,
    boundary_scores,
    contrast_map,
    correlation_test,
    detect_boundaries,
    local_peaks,
    neighbour_correlation,
    phase_surrogate,
    surrogate_attributes,
    surrogate_maps,
    surrogate_rng,
    trace_attributes,
)
from ipsw9.seismic.peaks import PeakSet
from ipsw9.seismic.peaks_fast import HAVE_NUMBA


def test_phase_surrogate_keeps_amplitude_spectrum_and_is_real():
    img = np.random.default_rng(0).standard_normal((31, 40)) + np.linspace(0, 3, 40)
    sur = phase_surrogate(img, np.random.default_rng(1))
    assert sur.shape == img.shape and np.isrealobj(sur)
    np.testing.assert_allclose(np.abs(np.fft.fft2(sur)), np.abs(np.fft.fft2(img)), atol=1e-9)
    assert np.corrcoef(sur.ravel(), img.ravel())[0, 1] < 0.5


def test_phase_surrogate_of_a_known_amplitude_is_the_same_bits():
    # write_surrogate_maps works the image's amplitude spectrum out once for all its
    # surrogates, and the product is formed in place: each surrogate is the bits of the
    # definition's expression, from the image alone.
    from ipsw9.seismic.layers import surrogate_amplitude

    img = np.random.default_rng(0).standard_normal((31, 40)) + np.linspace(0, 3, 40)
    amp = surrogate_amplitude(img)
    np.testing.assert_array_equal(amp, np.abs(np.fft.rfft2(img)))
    for i in range(3):
        phase = np.angle(np.fft.rfft2(surrogate_rng(2, i).standard_normal(img.shape)))
        phase[0, 0] = 0.0
        want = np.fft.irfft2(np.abs(np.fft.rfft2(img)) * np.exp(1j * phase), s=img.shape)
        for got in (phase_surrogate(img, surrogate_rng(2, i), amplitude=amp),
                    phase_surrogate(img, surrogate_rng(2, i))):
            assert got.tobytes() == want.tobytes()


def test_contrast_peaks_at_a_step_and_detection_against_noise_null():
    rng = np.random.default_rng(0)
    f = rng.standard_normal((2, 60, 50)) * 0.3
    f[:, 30:, :] += 2.0  # a boundary between rows 29 and 30
    e, dv, dh = contrast_map(f, 4, return_parts=True)
    rows = np.nanargmax(e[:, 10:40], axis=0)
    assert np.all(np.abs(rows - 29.5) <= 1)
    null = [contrast_map(rng.standard_normal((2, 60, 50)) * 0.3, 4) for _ in range(3)]
    res = detect_boundaries(e, null, alpha=0.01, half_window=4, correction="bh",
                            vertical=np.nan_to_num(dv) >= np.nan_to_num(dh))
    ys = np.nonzero(res.boundaries)[0]
    assert ys.size > 40 and np.mean(np.abs(ys - 29.5) <= 1.5) > 0.95
    truth = np.zeros((60, 50), bool)
    truth[29, :] = True
    sc = boundary_scores(res.boundaries, truth, tolerance=1, margin=4)
    assert sc["precision"] > 0.95 and sc["recall"] > 0.9


def test_boundary_scores_exact_and_tolerance():
    t = np.zeros((20, 20), bool)
    t[10] = True
    assert boundary_scores(t, t, 2.0)["f1"] == 1.0
    shifted = np.roll(t, 2, axis=0)
    assert boundary_scores(shifted, t, tolerance=1)["f1"] == 0.0
    assert boundary_scores(shifted, t, tolerance=2)["f1"] == 1.0
    assert boundary_scores(np.zeros_like(t), t, 2.0)["recall"] == 0.0


def test_benjamini_hochberg_known_case():
    p = np.array([0.001, 0.008, 0.039, 0.041, 0.042, 0.06, 0.074, 0.205, 0.212, 0.216])
    np.testing.assert_array_equal(_bh(p, 0.05), [True, True] + [False] * 8)


def test_neighbour_correlation_and_test():
    rng = np.random.default_rng(0)
    smooth = np.cumsum(rng.standard_normal((1, 40, 400)), axis=2)  # laterally continuous
    r = neighbour_correlation(smooth, [1, 5])
    assert r[0, 0] > 0.9
    white = [neighbour_correlation(rng.standard_normal((1, 40, 400)), [1, 5]) for _ in range(9)]
    t = correlation_test(r, white)
    assert np.all(t["pvalue"] == pytest.approx(0.1)) and np.all(t["z"] > 10)


def test_pseudosection_recovers_planted_classes():
    rng = np.random.default_rng(0)
    n = 3000
    lab = rng.integers(0, 3, n)
    k1 = np.array([0.05, 0.1, 0.2])[lab] + 0.003 * rng.standard_normal(n)
    ky = np.column_stack([k1, 0.5 * k1])
    kx = np.zeros((n, 2))
    amp = np.column_stack([np.ones(n), np.array([0.1, 0.5, 0.9])[lab]])
    ps = PeakSet(ky, kx, amp, np.zeros((n, 2)), np.full((n, 2), 0.3))
    assert peak_features(ps).shape == (n, 6)
    res = pseudosection(ps, (30, 100), 3, seed=0)
    # Classes are ordered by dominant wavenumber, so they equal the planted labels.
    np.testing.assert_array_equal(res.classes.ravel(), lab)


def test_trace_attributes_of_a_cosine():
    from ipsw9.seismic.layers import trace_attributes

    y = np.arange(256)[:, None]
    img = 3.0 * np.cos(2 * np.pi * 0.07 * y + 0.3) * np.ones((1, 12))
    logenv, freq = trace_attributes(img)
    inner = slice(40, 216)  # away from the Hilbert transform's end effects
    np.testing.assert_allclose(freq[inner], 0.07, atol=2e-3)
    np.testing.assert_allclose(np.exp(logenv[inner]), 3.0, rtol=0.02)


@pytest.mark.parametrize("ny", [64, 65, 1, 2])
def test_analytic_signal_is_scipy_signals_hilbert_to_the_bit(ny):
    from scipy.signal import hilbert

    traces = np.random.default_rng(ny).standard_normal((ny, 7))
    z = analytic_signal(traces)
    np.testing.assert_array_equal(z, hilbert(traces, axis=0))
    np.testing.assert_allclose(z.real, traces, atol=1e-12)  # the signal is its real part


def test_pseudosection_estimator_predicts_new_pixels_and_get_params():
    from ipsw9.seismic.classify import PseudosectionClassifier

    rng = np.random.default_rng(1)
    lab = rng.integers(0, 2, 2000)
    x = np.column_stack([np.array([0.05, 0.2])[lab] + 0.01 * rng.standard_normal(2000),
                         rng.standard_normal((2000, 5)) * 0.01])
    est = PseudosectionClassifier(n_classes=2, seed=0).fit(x)
    assert est.get_params() == {"n_classes": 2, "seed": 0, "n_init": 4}
    np.testing.assert_array_equal(est.labels_, lab)
    np.testing.assert_array_equal(est.predict(x[:100]), lab[:100])


def test_surrogate_path_equals_the_full_treatment(tmp_path):
    # The layer test's cheaper surrogate path (cube streamed to disk, compiled picker, second
    # peak's height only) gives the attributes of the full in-memory transform + 2-peak pick.
    rng = np.random.default_rng(3)
    img = np.cumsum(rng.standard_normal((48, 64)), axis=0) + np.sin(np.arange(64) / 3)
    ky, kx = np.unique(np.round(np.linspace(-12, 12, 13))).astype(int), np.arange(0, 7, 2)
    spec, trace = surrogate_attributes(img, ky, kx, 5, 2, gamma=1.0, method="subtraction",
                                       sig=1.5, memory_mb=64, voices="full", workdir=tmp_path)
    sur = phase_surrogate(img, surrogate_rng(5, 2))
    ref = attribute_maps(local_peaks(sur, ky, kx, n_peaks=2), img.shape)
    # Dip on the kx = 0 line: +-0 either way; the rest to float32 rounding.
    np.testing.assert_allclose(spec, ref, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(trace, trace_attributes(sur))
    assert not list(tmp_path.iterdir())  # the temporary cube is gone
    # Each surrogate has its own stream: the same field whichever job computes it.
    a = phase_surrogate(img, surrogate_rng(5, 2))
    np.testing.assert_array_equal(a, sur)
    assert not np.allclose(phase_surrogate(img, surrogate_rng(5, 3)), sur)


def test_attributes_from_the_table_equal_attribute_maps(tmp_path):
    from ipsw9.io import write_table
    from ipsw9.seismic.layers import peak_attributes_from_table
    from ipsw9.seismic.peaks import PEAKS_SCHEMA, gaussian_subtraction, peakset_from_frame

    rng = np.random.default_rng(4)
    ny, nx = 6, 7
    spec = rng.random((ny * nx, 9, 5)) + np.eye(9, 5)[None]
    ps = gaussian_subtraction(spec, np.linspace(-0.2, 0.2, 9), np.linspace(0, 0.1, 5), 3)
    yy, xx = np.divmod(np.arange(ny * nx), nx)
    frame = ps.to_frame(yy, xx).sample(frac=1.0, random_state=0)  # any row order
    write_table(frame, tmp_path / "p.parquet", PEAKS_SCHEMA)
    got = peak_attributes_from_table(tmp_path / "p.parquet", (ny, nx))
    from ipsw9.io import read_table
    want = attribute_maps(peakset_from_frame(read_table(tmp_path / "p.parquet", PEAKS_SCHEMA),
                                             (ny, nx)), (ny, nx))
    np.testing.assert_array_equal(got, want)
    write_table(frame.iloc[3:], tmp_path / "q.parquet", PEAKS_SCHEMA)
    with pytest.raises(ValueError, match=r"rank \d holds 4\d pixels; expected 6 x 7"):
        peak_attributes_from_table(tmp_path / "q.parquet", (ny, nx))
    with pytest.raises(ValueError, match=r"rank 0: pixel \(\d, 6\) outside the image's 7 x 6"):
        peak_attributes_from_table(tmp_path / "p.parquet", (nx, ny))  # 6 x 7 read as 7 x 6


def test_band_limited_surrogates_on_disk_equal_those_in_memory(tmp_path, monkeypatch):
    # Over the budget the coarse voices go to a temporary file under workdir (mapped, deleted
    # at once): the same attributes, bit for bit.  The process's resident set counts against
    # the budget: the same field at the same budget goes to disk in a process that already
    # holds most of it.
    from ipsw9.seismic import layers
    from ipsw9.seismic.sparse import BandLimitedVoices

    held = []
    file = BandLimitedVoices._file

    def spy(n, workdir):
        held.append(workdir)
        return file(n, workdir)

    monkeypatch.setattr(BandLimitedVoices, "_file", staticmethod(spy))
    rng = np.random.default_rng(6)
    img = np.cumsum(rng.standard_normal((40, 48)), axis=0)
    ky, kx = np.arange(-10, 11, 2), np.arange(0, 7, 2)
    kw = {"gamma": 1.0, "method": "subtraction", "sig": 1.5, "voices": "band_limited",
          "n_sd": 5.0, "workdir": tmp_path}
    monkeypatch.setattr(layers, "resident_set_bytes", lambda: 0)
    mem = surrogate_attributes(img, ky, kx, 3, 1, memory_mb=64, **kw)
    assert held == []
    monkeypatch.setattr(layers, "resident_set_bytes", lambda: 63 * 2**20)
    disk = surrogate_attributes(img, ky, kx, 3, 1, memory_mb=64, **kw)
    assert held == [tmp_path, tmp_path]
    for a, b in zip(mem, disk):
        np.testing.assert_array_equal(a, b)
    assert not list(tmp_path.iterdir())


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
def test_surrogate_kernels_are_loaded_before_the_budget_is_checked(monkeypatch):
    # The warm-up on a 16 x 16 field loads the very signatures a section's surrogate runs, so
    # the resident set read before the coarse voices are placed already holds the kernels.
    from ipsw9.seismic import layers, peaks_fast, sparse

    kernels = (peaks_fast._kernel, sparse._rows_compiled)
    layers._load_surrogate_kernels(gamma=1.0, method="subtraction", sig=1.5,
                                   derived_widths=True)
    loaded = [set(k.signatures) for k in kernels]
    seen = []
    monkeypatch.setattr(layers, "resident_set_bytes",
                        lambda: seen.append([set(k.signatures) for k in kernels]) or 0)
    rng = np.random.default_rng(8)
    img = np.cumsum(rng.standard_normal((56, 72)), axis=0)
    surrogate_attributes(img, np.arange(-12, 13, 3), np.arange(0, 9, 2), 3, 0, gamma=1.0,
                         method="subtraction", sig=1.5, memory_mb=256,
                         voices="band_limited", n_sd=5.0)
    assert seen == [loaded]  # checked once, with every kernel the surrogate used in memory
    assert [set(k.signatures) for k in kernels] == loaded


def test_trace_attributes_in_bands_of_traces_are_the_whole_sections(monkeypatch):
    # trace_attributes takes the traces in bands of columns: the same bits whatever the band,
    # and the textbook attributes of scipy.signal.hilbert's analytic signal.
    from scipy import ndimage
    from scipy.signal import hilbert

    from ipsw9.seismic import layers

    rng = np.random.default_rng(9)
    img = np.cumsum(rng.standard_normal((50, 37)), axis=0) * np.linspace(0.5, 2, 37)
    monkeypatch.setattr(layers, "_TRACE_BAND_PIXELS", 10**9)
    whole = trace_attributes(img)
    for band_pixels in (1, 50 * 4, 50 * 36):  # one trace, 4 traces (a ragged last band), 36
        monkeypatch.setattr(layers, "_TRACE_BAND_PIXELS", band_pixels)
        np.testing.assert_array_equal(trace_attributes(img), whole)
    z = hilbert(img, axis=0)
    env = np.abs(z)
    dphi = np.angle(z[1:] * np.conj(z[:-1])) / (2 * np.pi)
    want = ndimage.uniform_filter1d(
        np.stack([np.log(env + 1e-12 * env.max()), np.abs(np.vstack([dphi[:1], dphi]))]), 5,
        axis=1, mode="nearest")
    np.testing.assert_allclose(whole, want, rtol=1e-12, atol=1e-12)


def test_surrogate_maps_of_the_stored_float32_image_are_its_float64_ones(tmp_path):
    # The surrogate job passes the image as stored (float32); its maps are the bytes of the
    # same image in float64 (the amplitude spectrum is worked out in float64 either way).
    from ipsw9.seismic.layers import write_surrogate_maps

    img = (np.cumsum(np.random.default_rng(2).standard_normal((40, 48)), axis=1)
           ).astype(np.float32)
    kw = dict(seed=2, gamma=1.0, method="subtraction", sig=1.5, memory_mb=64,
              voices="band_limited", n_sd=5.0)
    ky, kx = np.arange(-8, 9, 4), np.arange(0, 7, 3)
    for name, im in (("f32", img), ("f64", img.astype(float))):
        write_surrogate_maps(im, tmp_path / f"{name}.npy", ky, kx, [0, 3], **kw)
    assert (tmp_path / "f32.npy").read_bytes() == (tmp_path / "f64.npy").read_bytes()


@pytest.mark.parametrize("voices", ["band_limited", "full"])
def test_surrogate_maps_written_part_by_part_are_surrogate_attributes(tmp_path, voices):
    """The job writes a surrogate's trace attributes first, then its peak attributes block by
    block as they are picked (one part held at a time): the file is each surrogate's
    surrogate_attributes in float32, peak fields then trace fields, blocks of a few rows
    (memory_mb small) included."""
    from ipsw9.seismic.layers import SURROGATE_FIELDS, write_surrogate_maps

    img = np.cumsum(np.random.default_rng(6).standard_normal((36, 44)), axis=0)
    ky, kx = np.arange(-8, 9, 4), np.arange(0, 7, 3)
    kw = dict(gamma=1.0, method="subtraction", sig=1.5, voices=voices, n_sd=5.0)
    for memory_mb in (0.05, 64.0):
        out = tmp_path / f"{voices}_{memory_mb}.npy"
        write_surrogate_maps(img, out, ky, kx, [4, 1], seed=9, memory_mb=memory_mb, **kw)
        got = np.load(out)
        assert got.shape == (2, SURROGATE_FIELDS, 36, 44) and got.dtype == np.float32
        for j, i in enumerate((4, 1)):
            spec, trace = surrogate_attributes(img, ky, kx, 9, i, memory_mb=memory_mb,
                                               workdir=tmp_path, **kw)
            want = np.concatenate([spec, trace]).astype(np.float32)
            assert got[j].tobytes() == want.tobytes(), (memory_mb, i)
            # The trace fields are the surrogate field's own, computed apart.
            alone = trace_attributes(phase_surrogate(img, surrogate_rng(9, i)))
            assert got[j, 4:].tobytes() == alone.astype(np.float32).tobytes()


def test_surrogate_maps_are_the_files_surrogates_in_order(tmp_path):
    # Read by positioned reads (not a memory map that would stay resident): the files' float32
    # maps in file order, as float64, an empty tile's none; a file of another shape is named.
    rng = np.random.default_rng(3)
    tiles = [rng.standard_normal((n, 6, 5, 7)).astype(np.float32) for n in (2, 0, 3)]
    for t, a in enumerate(tiles):
        np.save(tmp_path / f"tile_{t}.npy", a)
    got = list(surrogate_maps(tmp_path / f"tile_{t}.npy" for t in range(3)))
    want = [m for a in tiles for m in a]
    assert len(got) == 5 and all(g.dtype == np.float64 for g in got)
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g, w)
    np.save(tmp_path / "bad.npy", np.zeros((2, 5, 5, 7), np.float32))
    with pytest.raises(ValueError, match=r"bad\.npy: shape \(2, 5, 5, 7\), expected \(n, 6"):
        list(surrogate_maps([tmp_path / "bad.npy"]))


def test_combined_contrast_is_the_attribute_weighted_rms_of_its_parts():
    # layer_test derives the combined feature set's D_v, D_h from the spectral and trace sets'.
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((3, 40, 60)), rng.standard_normal((2, 40, 60))
    e, d_v, d_h = contrast_map(np.concatenate([a, b]), 4, 8, return_parts=True)
    _, a_v, a_h = contrast_map(a, 4, 8, return_parts=True)
    _, b_v, b_h = contrast_map(b, 4, 8, return_parts=True)
    for got, x, y in ((d_v, a_v, b_v), (d_h, a_h, b_h)):
        np.testing.assert_allclose(np.sqrt((3 * x**2 + 2 * y**2) / 5), got, rtol=1e-12)
    np.testing.assert_allclose(np.fmax(np.sqrt((3 * a_v**2 + 2 * b_v**2) / 5),
                                       np.sqrt((3 * a_h**2 + 2 * b_h**2) / 5)), e, rtol=1e-12)


def test_contrast_map_and_p_values_against_direct_loops():
    # Independent, loop-by-loop versions of the box means and of the Monte-Carlo p-values.
    from ipsw9.seismic.layers import _sorted_quantile, contrast_map, detect_boundaries

    rng = np.random.default_rng(11)
    f = rng.normal(size=(2, 17, 23))
    w, lat = 3, 2
    e, d_v, d_h = contrast_map(f, w, lat, return_parts=True)
    from scipy import ndimage

    for axis, across, d in ((1, 2, d_v), (2, 1, d_h)):
        m = ndimage.uniform_filter1d(f, 2 * lat + 1, axis=across, mode="nearest")
        mm = np.moveaxis(m, axis, 1)
        dd = np.moveaxis(d[None], axis, 1)[0]
        n = mm.shape[1]
        for i in range(n):
            if i < w or i + w >= n:
                assert np.isnan(dd[i]).all()
            else:
                diff = mm[:, i - w:i].mean(1) - mm[:, i + 1:i + 1 + w].mean(1)
                np.testing.assert_allclose(dd[i], np.sqrt((diff**2).mean(0)), rtol=1e-12)
    null = [rng.normal(size=(17, 23)) for _ in range(3)]
    res = detect_boundaries(e, null, alpha=0.05, half_window=w, correction="none")
    pooled = np.concatenate([n.ravel() for n in null])
    for v, p in zip(e.ravel(), res.pvalue.ravel()):
        want = (1 + (pooled >= v).sum()) / (1 + pooled.size) if np.isfinite(v) else 1.0
        assert p == want
    assert res.null_q95 == float(np.quantile(pooled, 0.95))
    for q in (0.0, 0.3, 0.95, 1.0):
        assert _sorted_quantile(np.sort(pooled), q) == float(np.quantile(pooled, q))


def test_surrogate_maps_block_by_block_equal_the_whole_sections_peaks(surrogate_peaks):
    # The surrogate's four maps are filled block by block (memory of the maps, not of the
    # section's peaks): bit for bit the maps of the whole section's PeakSet (one block), held
    # as float32 (the precision the surrogates' file stores).
    from ipsw9.seismic.sparse import BandLimitedVoices

    rng = np.random.default_rng(8)
    img = np.cumsum(rng.standard_normal((36, 44)), axis=0)
    ky, kx = np.arange(-10, 11, 2), np.arange(0, 7, 2)
    maps, _ = surrogate_attributes(img, ky, kx, 5, 2, gamma=1.0, method="subtraction", sig=1.5,
                                   memory_mb=0.3, voices="band_limited", n_sd=5.0)
    bl = BandLimitedVoices(phase_surrogate(img, surrogate_rng(5, 2)), ky, kx, 1.0, n_sd=5.0)
    ps = surrogate_peaks(bl, 2, method="subtraction", memory_mb=64, second_amplitude_only=True)
    assert ps.ky.shape[0] == img.size
    assert maps.dtype == np.float32
    np.testing.assert_array_equal(maps, attribute_maps(ps, img.shape).astype(np.float32))


def _layered_image() -> np.ndarray:
    """96 x 128: a dipping cosine above row 48, a faster flat one below, plus a laterally
    continuous reflectivity and noise."""
    rng = np.random.default_rng(7)
    ny, nx = 96, 128
    y, x = np.arange(ny)[:, None], np.arange(nx)[None, :]
    refl = rng.standard_normal((ny, 1)) + 0.3 * rng.standard_normal((ny, nx))
    return np.where(y < 48, np.cos(2 * np.pi * 0.08 * y + 0.02 * x),
                    np.cos(2 * np.pi * 0.17 * y)) + 0.5 * refl


def _f3_crop() -> np.ndarray:
    from pathlib import Path

    path = (Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "seismic"
            / "f3_inline362" / "f3_inline362.npy")
    if not path.exists():
        pytest.skip(f"shared seismic data absent ({path})")
    return np.load(path)[150:246, 300:428].astype(float)


@pytest.mark.parametrize("image", [_layered_image, _f3_crop], ids=["layered", "f3_crop"])
def test_layer_test_null_with_derived_widths_is_the_exact_kernels(image, layer_test_inputs):
    # The surrogates' peaks with derived widths (peaks_fast: 4th powers/roots of the middle
    # widths' Gaussians) against the exact kernel's: the attribute maps use the first pick
    # (before any Gaussian: bit for bit) and the second height (after subtracting the first
    # peak: float32 rounding), so the layer test's null is the same.
    from ipsw9.seismic.layers import layer_test
    from ipsw9.seismic.peaks_fast import HAVE_NUMBA
    from ipsw9.seismic.stransform import voice_grid

    img = image()
    ky, kx = voice_grid(img.shape, 0.25, 41, 0.1, 9)
    data, kw = layer_test_inputs(img, ky, kx)
    maps = {dw: [np.concatenate(surrogate_attributes(
        img, ky, kx, 2, i, gamma=1.0, method="subtraction", sig=1.5, memory_mb=64,
        voices="band_limited", n_sd=5.0, derived_widths=dw)) for i in range(6)]
        for dw in (False, True)}
    exact, fast = (layer_test(img, data, iter(maps[dw]), **kw) for dw in (False, True))
    for m0, m1 in zip(maps[False], maps[True]):
        np.testing.assert_array_equal(m1[[0, 1, 2, 4, 5]], m0[[0, 1, 2, 4, 5]])
        np.testing.assert_allclose(m1[3], m0[3], rtol=1e-5, atol=1e-7)  # A_2 / A_1
    if HAVE_NUMBA:  # (the numpy fallback has no variant: the same maps)
        assert any(not np.array_equal(m1[3], m0[3]) for m0, m1 in zip(maps[False], maps[True]))
    for k in exact.edges:
        e0, e1 = exact.edges[k], fast.edges[k]
        assert e1.n_null == e0.n_null
        assert e1.null_q95 == pytest.approx(e0.null_q95, rel=1e-6, abs=0)
        np.testing.assert_array_equal(e1.pvalue, e0.pvalue)
        np.testing.assert_array_equal(e1.boundaries, e0.boundaries)
    c0, c1 = exact.correlation_null, fast.correlation_null
    np.testing.assert_array_equal(c1["pvalue"], c0["pvalue"])
    np.testing.assert_allclose(c1["z"], c0["z"], rtol=1e-6, atol=1e-6)
    assert exact.boundaries.any()  # the test has boundaries to agree on
    # The log's text (no pandas) holds summary_frame's rows: the header, then a feature set
    # a line, its numbers to six digits.
    frame, lines = exact.summary_frame(), exact.summary_text().splitlines()
    assert lines[0].split() == list(frame.columns) and len(lines) == len(frame) + 1
    for line, (_, row) in zip(lines[1:], frame.iterrows()):
        cells = line.split()
        assert cells[0] == row["features"]
        np.testing.assert_allclose([float(c) for c in cells[1:]],
                                   row.drop("features").astype(float), rtol=1e-5)


def test_local_peaks_of_a_stack_are_each_images_alone():
    # the denoisers pick the peaks of a stack of tiles at once: pixels in (tile, y, x) order
    rng = np.random.default_rng(7)
    x = np.arange(24)
    tiles = np.stack([np.cos(2 * np.pi * (0.1 * i * x[:, None] / 24 + 0.15 * x[None, :]))
                      + 0.3 * rng.standard_normal((24, 24)) for i in range(1, 4)])
    ky, kx = np.arange(-6, 7), np.arange(0, 4)
    stacked = local_peaks(tiles, ky, kx, n_peaks=2)
    assert stacked.ky.shape == (3 * 24 * 24, 2)
    for i, t in enumerate(tiles):
        alone = local_peaks(t, ky, kx, n_peaks=2)
        sl = slice(i * 576, (i + 1) * 576)
        for f in ("ky", "kx", "amplitude", "sigma", "energy_fraction"):
            assert np.array_equal(getattr(stacked, f)[sl], getattr(alone, f)), f
