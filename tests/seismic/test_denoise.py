"""Denoising from local spectra: the exact inverse, what a band-limited cube recovers, the noise
level of |S|, the baselines, and seed-separated calibration."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from ipsw9.config import default_config
from ipsw9.io import validate_table
from ipsw9.seismic.denoise import (
    DENOISE_SCHEMA,
    curvelet_threshold,
    denoise_experiment,
    denoise_tiled,
    denoise_variants,
    fk_threshold,
    noise_sigma,
    noisy_section,
    peak_weights,
    snr_db,
    st_inverse,
    st_masked_inverse,
    st_noise_sd,
    wavelet_soft,
)
from ipsw9.seismic.peaks import PeakSet
from ipsw9.seismic.stransform import stransform2d

#: the default run's synthetic model (the schema's seismic.simulate)
MODEL = {k: default_config()["seismic"]["simulate"][k] for k in ("n_units", "wavelet_peak")}


@pytest.mark.parametrize("shape", [(24, 30), (17, 20)])
def test_sum_over_pixels_inverts_the_full_cube(shape):
    h = np.random.default_rng(0).standard_normal(shape)
    assert np.abs(st_inverse(h) - h).max() < 1e-12


def test_band_limited_cube_recovers_the_projection_onto_its_modes():
    ny, nx = 24, 30
    y, x = np.mgrid[0:ny, 0:nx]
    inside = (np.cos(2 * np.pi * (3 * y / ny + 2 * x / nx) + 0.4)
              + 0.5 * np.cos(2 * np.pi * (-5 * y / ny + 4 * x / nx)) + 0.2)
    outside = 0.3 * np.cos(2 * np.pi * 7 * x / nx) + 0.1 * np.cos(2 * np.pi * 6 * y / ny)
    ky, kx = np.array([-5, -3, 0, 3, 5]), np.array([0, 2, 4])
    assert np.abs(st_inverse(inside + outside, ky, kx) - inside).max() < 1e-12


def test_noise_level_of_the_s_transform_matches_white_noise():
    sigma = 0.7
    # voices whose windows span several DFT bins (each bin is one complex noise value)
    ky, kx = np.array([24, -16, 12]), np.array([10, 6, 0])
    rng = np.random.default_rng(2)
    # low voices have wide windows (few independent pixels): average several realisations
    s2 = [np.abs(stransform2d(rng.standard_normal((128, 128)) * sigma, ky, kx)) ** 2
          for _ in range(8)]
    emp = np.sqrt(np.mean(s2, axis=(0, 3, 4)))
    pred = st_noise_sd(ky[:, None], kx[None, :], (128, 128), sigma)
    assert np.allclose(emp, pred, rtol=0.1)
    nu = np.hypot(24 / 128, 10 / 128)  # wide window: sigma |nu| / (2 sqrt(pi))
    assert pred[0, 0] == pytest.approx(sigma * nu / (2 * np.sqrt(np.pi)), rel=0.01)


def test_noise_level_of_every_voice_at_once_is_the_per_voice_windows_to_the_bit():
    # st_noise_sd takes every window of a chunk of voices at once; the reference is the
    # transform's window() one voice at a time.  4096 rows: three chunks, and nu = 0.
    from ipsw9.seismic.stransform import window

    ny, nx, sigma, gamma = 4096, 64, 0.7, 1.3
    ky, kx = np.arange(-300, 300)[:, None], np.array([0, 3])[None, :]
    got = st_noise_sd(ky, kx, (ny, nx), sigma, gamma)
    ref = np.empty(got.shape)
    for (i, j), _ in np.ndenumerate(ref):
        nu2 = (ky[i, 0] / ny) ** 2 + (kx[0, j] / nx) ** 2
        ref[i, j] = np.sqrt(np.sum(window(ny, nu2, gamma) ** 2)
                            * np.sum(window(nx, nu2, gamma) ** 2) / (ny * nx))
    np.testing.assert_array_equal(got, sigma * ref)
    assert got[300, 0] == sigma / np.sqrt(ny * nx)  # nu = 0: the mean's single bin


def test_noise_sigma_recovers_a_planted_level_under_signal():
    clean, noisy, sd = noisy_section((64, 96), 3, 0.0, MODEL)
    assert noise_sigma(noisy) == pytest.approx(sd, rel=0.1)
    assert snr_db(clean, noisy) == pytest.approx(0.0, abs=0.3)


def test_baselines_at_zero_threshold_are_the_identity():
    h = np.random.default_rng(3).standard_normal((32, 48))
    assert np.allclose(fk_threshold(h, 1.0, [0.0])[0], h)
    assert np.allclose(wavelet_soft(h, 1.0, [0.0])[0], h)
    assert np.allclose(curvelet_threshold(h, 1.0, [0.0])[0], h)  # the UDCT's exact inverse


def test_curvelet_threshold_removes_white_noise_alone():
    # pure noise: at 3 noise levels per band little survives outside the low-pass
    n = np.random.default_rng(5).standard_normal((64, 64))
    out = curvelet_threshold(n, 1.0, [3.0])[0]
    assert out.std() < 0.35


def test_peak_weights_are_one_at_a_peak_and_mirror_symmetric():
    one = np.ones((8, 1))
    ps = PeakSet(ky=0.125 * one, kx=0 * one, amplitude=one, sigma=0.02 * one,
                 energy_fraction=one)
    keep = np.ones((8, 1), bool)
    w_pos = peak_weights(ps, 1, np.array([0, 1]), (8, 1), keep, 1.0)  # nu = (1/8, 0)
    w_neg = peak_weights(ps, -1, np.array([0, 1]), (8, 1), keep, 1.0)
    assert w_pos[0, 0, 0] == pytest.approx(1.0) and w_neg[0, 0, 0] == pytest.approx(1.0)


def test_st_denoisers_with_everything_kept_return_the_input():
    _, noisy, _ = noisy_section((32, 32), 1, 5.0, MODEL)
    out, _ = denoise_variants("st_threshold", noisy, 1.0, {"lambda": [0.0]})
    assert np.abs(out[0] - noisy).max() < 1e-10


def test_st_peaks_denoiser_gains_on_planted_noise():
    clean, noisy, _ = noisy_section((32, 48), 5, 0.0, MODEL)
    out, settings = denoise_variants(
        "st_peaks", noisy, noise_sigma(noisy), {"lambda": [3.0], "width": [2.0]},
        voices={"ky_max": 0.25, "n_ky": 17, "kx_max": 0.1, "n_kx": 5}, n_peaks=3)
    assert settings == [{"width": 2.0, "lambda": 3.0}]
    assert snr_db(clean, out[0]) - snr_db(clean, noisy) > 5.0


def test_st_peaks_fast_path_equals_the_weights_written_out():
    # the row loop's separable Gaussians against peak_weights() through st_masked_inverse
    from ipsw9.seismic.denoise import st_masked_inverse, st_noise_sd
    from ipsw9.seismic.layers import local_peaks
    from ipsw9.seismic.stransform import voice_grid

    _, noisy, _ = noisy_section((24, 32), 2, 0.0, MODEL)
    sig, v = noise_sigma(noisy), {"ky_max": 0.25, "n_ky": 9, "kx_max": 0.1, "n_kx": 3}
    out, _ = denoise_variants("st_peaks", noisy, sig, {"lambda": [2.0], "width": [1.5]},
                              voices=v, n_peaks=2)
    ps = local_peaks(noisy, *voice_grid(noisy.shape, 0.25, 9, 0.1, 3), n_peaks=2)
    ky, kx = np.fft.fftfreq(24, 1 / 24).astype(int), np.arange(17)
    lev = st_noise_sd(ky[:, None], kx[None, :], noisy.shape, sig)[
        np.rint(ps.ky * 24).astype(int) % 24, np.clip(np.rint(ps.kx * 32).astype(int), 0, 16)]
    keep = ps.amplitude > 2.0 * lev
    ref = st_masked_inverse(noisy, lambda a, b, s: (peak_weights(
        ps, a, b, noisy.shape, keep, 1.5) * s).sum(axis=(-2, -1))[None])[0]
    assert np.abs(out[0] - ref).max() < 1e-4 * np.abs(ref).max()


def test_tiled_identity_is_exact():
    h = np.random.default_rng(4).standard_normal((50, 70))
    assert np.allclose(denoise_tiled(h, lambda t: t, 16), h)


def test_experiment_rejects_shared_seeds_and_writes_its_table():
    grids = {"fk_threshold": {"lambda": [2.0, 3.0]}, "wavelet_soft": {"lambda": [1.0, 2.0]}}
    with pytest.raises(ValueError, match="calibration seeds"):
        denoise_experiment((32, 32), [0.0], [1, 2], [2], grids, MODEL, methods=list(grids))
    df, chosen = denoise_experiment((32, 32), [0.0, 10.0], [1, 2, 3], [9], grids, MODEL,
                                    methods=list(grids))
    validate_table(df, DENOISE_SCHEMA, source="denoise")
    assert set(chosen) == set(grids) and len(df) == 4
    assert (df["gain_db_ci_low"] <= df["gain_db"]).all()
    assert (df["gain_db"] <= df["gain_db_ci_high"]).all()


@pytest.mark.parametrize("method, grid", [
    ("st_threshold", {"lambda": [0.5, 1.5, 3.0]}),
    ("st_peaks", {"lambda": [2.0, 4.0], "width": [1.5, 2.5]}),
])
def test_st_denoisers_of_a_stack_of_tiles_are_each_tile_alone(method, grid):
    # denoise_tiled hands the S-transform denoisers a stack of tiles: every setting of every
    # tile must be what the tile gives alone, bit for bit (the settings axis first).
    tiles = np.stack([noisy_section((16, 24), s, 0.0, MODEL)[1] for s in (3, 4, 5)])
    v = {"ky_max": 0.25, "n_ky": 9, "kx_max": 0.1, "n_kx": 3}
    out, settings = denoise_variants(method, tiles, 1.0, grid, voices=v, n_peaks=2)
    assert out.shape == (len(settings), 3, 16, 24)
    # the experiment's sections: one noise level each
    sigmas = np.array([0.3, 1.0, 4.0])
    own, _ = denoise_variants(method, tiles, sigmas, grid, voices=v, n_peaks=2)
    for i, t in enumerate(tiles):
        alone, same = denoise_variants(method, t, 1.0, grid, voices=v, n_peaks=2)
        assert same == settings
        assert np.array_equal(out[:, i], alone)
        alone, _ = denoise_variants(method, t, sigmas[i], grid, voices=v, n_peaks=2)
        assert np.array_equal(own[:, i], alone)
    # the levels did reach the thresholds
    assert not np.array_equal(own[:, 2], out[:, 2])


def test_masked_inverse_of_a_stack_keeps_each_images_sums():
    imgs = np.random.default_rng(8).standard_normal((4, 12, 10))
    # the unweighted inverse returns each image, and a weighting by the image's index scales it
    back = st_masked_inverse(imgs, lambda a, b, s: s.sum(axis=(-2, -1))[None])[0]
    assert np.abs(back - imgs).max() < 1e-12
    scaled = st_masked_inverse(imgs, lambda a, b, s: (
        s * np.arange(1, 5)[:, None, None]).sum(axis=(-2, -1))[None])[0]
    assert np.abs(scaled - imgs * np.arange(1, 5)[:, None, None]).max() < 1e-11
    with pytest.raises(ValueError, match="one image"):
        denoise_variants("fk_threshold", imgs, 1.0, {"lambda": [1.0]})


def test_tiled_blend_by_stacks_equals_tile_by_tile_blending():
    # an independent per-tile loop (sin^2 weights at half overlap, reflection padding) against
    # the stacked blend, for a tile-dependent fn and several stack sizes
    h = np.random.default_rng(5).standard_normal((37, 53))
    tile, hop = 16, 8

    def fn(t):  # each tile scaled by its own mean and shifted: order matters
        return t * t.mean(axis=(-2, -1), keepdims=True) + t.std(axis=(-2, -1), keepdims=True)

    pad = np.pad(h, ((hop, (-(37 + hop)) % hop + hop), (hop, (-(53 + hop)) % hop + hop)),
                 mode="reflect")
    w1 = np.sin(np.pi * (np.arange(tile) + 0.5) / tile) ** 2
    acc, norm = np.zeros_like(pad), np.zeros_like(pad)
    for y0 in range(0, pad.shape[0] - tile + 1, hop):
        for x0 in range(0, pad.shape[1] - tile + 1, hop):
            acc[y0:y0 + tile, x0:x0 + tile] += np.outer(w1, w1) * fn(
                pad[y0:y0 + tile, x0:x0 + tile])
            norm[y0:y0 + tile, x0:x0 + tile] += np.outer(w1, w1)
    ref = (acc / norm)[hop:hop + 37, hop:hop + 53]
    for batch in (1, 5, 1000):
        assert np.array_equal(denoise_tiled(h, fn, tile, batch=batch), ref)
    with pytest.raises(ValueError, match="batch"):
        denoise_tiled(h, fn, tile, batch=0)


def test_section_runs_both_st_denoisers_on_one_transform_as_each_alone():
    # denoise_section's shared transform and its labels, against each denoiser alone through
    # denoise_tiled one tile at a time (the calls before stacks); a one-tile section too
    from ipsw9.seismic.denoise import denoise_section

    chosen = {"st_peaks": {"width": 2.0, "lambda": 3.0}, "st_threshold": {"lambda": 1.5}}
    v = {"ky_max": 0.25, "n_ky": 9, "kx_max": 0.1, "n_kx": 3}
    for shape in ((40, 56), (16, 16)):  # the second: one tile, handed over whole
        img = noisy_section(shape, 6, 0.0, MODEL)[1]
        sigma = noise_sigma(img)
        den, stats, sig = denoise_section(img, chosen, tile=16, gamma=1.0, voices=v, n_peaks=2,
                                          methods=("st_threshold", "st_peaks"))
        assert sig == sigma and list(stats) == ["st_threshold", "st_peaks"]
        for i, m in enumerate(("st_threshold", "st_peaks")):
            only = {k: [x] for k, x in chosen[m].items()}
            alone = denoise_tiled(img, lambda t, m=m, only=only, s=sigma: denoise_variants(
                m, t, s, only, voices=v, n_peaks=2)[0][0], 16, batch=1)
            assert np.array_equal(den[i], alone.astype(np.float32)), (shape, m)


def test_experiment_scores_by_stacks_equal_the_case_by_case_loop():
    # _scores stacks the (snr, seed) sections in chunks: the gains must come back in the
    # loop's (snrs, seeds, settings) order
    from ipsw9.seismic import denoise as dn

    snrs, seeds = [0.0, 10.0], [1, 2, 3]
    grid = {"lambda": [1.0, 2.0]}
    got = dn._scores("st_threshold", (16, 24), seeds, snrs, grid, MODEL, {})
    ref = np.empty((2, 3, 2))
    for a, snr in enumerate(snrs):
        for b, seed in enumerate(seeds):
            clean, noisy, _ = noisy_section((16, 24), seed, snr, MODEL)
            imgs, _ = denoise_variants("st_threshold", noisy, noise_sigma(noisy), grid)
            ref[a, b] = [snr_db(clean, im) - snr_db(clean, noisy) for im in imgs]
    assert np.array_equal(got, ref)


def test_st_peaks_takes_its_voice_grid_and_peak_count_from_the_config_not_a_default():
    _, noisy, _ = noisy_section((24, 32), 2, 0.0, MODEL)
    grid = {"lambda": [2.0], "width": [1.5]}
    with pytest.raises(ValueError, match="st_peaks needs voices"):
        denoise_variants("st_peaks", noisy, 1.0, grid, n_peaks=2)
    with pytest.raises(ValueError, match="n_peaks"):
        denoise_variants("st_peaks", noisy, 1.0, grid,
                         voices={"ky_max": 0.25, "n_ky": 9, "kx_max": 0.1, "n_kx": 3})


def test_the_window_parts_cover_every_window_once_contiguously_and_evenly():
    from ipsw9.seismic.denoise import tile_part

    for n, parts in ((36, 4), (7, 3), (2, 5), (1, 4)):
        sl = [tile_part(n, k, parts) for k in range(parts)]
        assert sl[0].start == 0 and sl[-1].stop == n
        assert all(a.stop == b.start for a, b in itertools.pairwise(sl))
        sizes = [s.stop - s.start for s in sl]
        assert max(sizes) - min(sizes) <= 1
    with pytest.raises(ValueError, match="part"):
        tile_part(10, 4, 4)


def test_tile_corners_cover_the_padded_section_at_half_tile_hops():
    from ipsw9.seismic.denoise import tile_corners

    assert tile_corners((10, 10), 16) == [(0, 0)]  # the section itself
    corners = tile_corners((40, 50), 16)
    ys, xs = sorted({y for y, _ in corners}), sorted({x for _, x in corners})
    assert ys == list(range(0, ys[-1] + 1, 8)) and xs == list(range(0, xs[-1] + 1, 8))
    assert len(corners) == len(ys) * len(xs)
    # the last windows reach past the section's last row and column (padded by 8 on top/left)
    assert ys[-1] + 16 >= 8 + 40 and xs[-1] + 16 >= 8 + 50


@pytest.mark.parametrize("shape, n_parts", [((40, 50), 3), ((10, 10), 4), ((12, 40), 2),
                                            ((17, 16), 3), ((40, 40), 100)])
def test_windows_in_parts_blend_to_the_one_process_section_bit_for_bit(shape, n_parts):
    from ipsw9.seismic.denoise import (
        blend_tiles,
        denoise_tiled,
        denoised_tiles,
        tile_corners,
        tile_part,
    )

    img = np.random.default_rng(3).standard_normal(shape)

    def fn(t):  # window-dependent, two "methods": any change of order or window shows
        return np.stack([np.sqrt(np.abs(t)) + t.mean((1, 2))[:, None, None], t ** 2], axis=1)

    whole = denoise_tiled(img, fn, 16, batch=5)
    corners = tile_corners(shape, 16)
    parts = [denoised_tiles(img, fn, 16, corners[tile_part(len(corners), k, n_parts)], batch=3)
             for k in range(n_parts)]
    blended = blend_tiles(shape, 16, np.concatenate([p for p in parts if len(p)]))
    assert whole.shape == (2, *shape) and blended.tobytes() == whole.tobytes()
    # A float32 section (as the jobs load it) is padded as given, then in float64: the
    # windows of its float64 copy, bit for bit.
    img32 = img.astype(np.float32)
    mine = corners[tile_part(len(corners), 0, n_parts)]
    assert (denoised_tiles(img32, fn, 16, mine, batch=3).tobytes()
            == denoised_tiles(img32.astype(float), fn, 16, mine, batch=3).tobytes())
    if len(corners) > 1:  # (a section of one window is that window, fn's result as it is)
        with pytest.raises(ValueError, match="results for a stack of"):
            denoised_tiles(img, lambda t: fn(t)[1:], 16, corners, batch=3)
    with pytest.raises(ValueError, match="denoised tiles"):
        blend_tiles(shape, 16, np.concatenate([p for p in parts if len(p)])[1:])


def test_section_st_tiles_in_parts_give_denoise_section():
    from ipsw9.seismic.denoise import denoise_section, section_st_tiles

    _, noisy, _ = noisy_section((40, 56), 4, 0.0, MODEL)
    chosen = {"st_peaks": {"width": 2.0, "lambda": 3.0}, "st_threshold": {"lambda": 1.5}}
    v = {"ky_max": 0.25, "n_ky": 9, "kx_max": 0.1, "n_kx": 3}
    opts = {"tile": 16, "gamma": 1.0, "voices": v, "n_peaks": 2,
            "methods": ("st_peaks", "st_threshold")}
    parts = [section_st_tiles(noisy, chosen, part=k, n_parts=3, **opts) for k in range(3)]
    assert all(p.shape[1:] == (2, 16, 16) for p in parts)
    alone = denoise_section(noisy, chosen, **opts)
    scattered = denoise_section(noisy, chosen, st_tiles=np.concatenate(parts), **opts)
    assert scattered[0].tobytes() == alone[0].tobytes() and scattered[1:] == alone[1:]
    empty = section_st_tiles(noisy[:10, :10], chosen, part=0, n_parts=2, **opts)
    assert empty.shape == (0, 2, 16, 16)  # one window, in the last part
    with pytest.raises(ValueError, match="no S-transform denoiser"):
        section_st_tiles(noisy, chosen, **{**opts, "methods": ("fk_threshold",)})
