"""Gabor and oriented Morlet on the voice grid: analytic plane waves, the Morlet's admissibility,
and the comparison's planted truth and scoring."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.seismic.compare_transforms import (
    TRANSFORM_SCHEMA,
    central_window,
    compare_transforms,
    planted_images,
    spectrum_agreement,
)
from ipsw9.seismic.data import simulate_seismic
from ipsw9.seismic.peaks import PeakSet
from ipsw9.seismic.stransform import voice_grid
from ipsw9.seismic.transforms import (
    TRANSFORMS,
    gabor_window,
    local_amplitude_cube,
    morlet_filter,
    representation_values,
)


def _params():
    from ipsw9.config import default_config

    seismic = default_config()["seismic"]
    return {**seismic["transforms"], "n_sd": seismic["sparse"]["n_sd"]}


@pytest.mark.parametrize("name", TRANSFORMS)
def test_plane_wave_reads_half_its_amplitude_at_its_voice(name):
    ny, nx, p, q, a = 64, 96, 10, 6, 2.0
    y, x = np.mgrid[0:ny, 0:nx]
    img = a * np.cos(2 * np.pi * (p * y / ny + q * x / nx) + 0.3)
    cube = local_amplitude_cube(name, img, [p, -p], [q], gamma=1.0, params=_params())
    assert np.allclose(cube[0, 0, 20:44, 30:66], a / 2, rtol=1e-3)
    assert cube[1, 0].max() < 0.01 * a  # the other half plane's voice: nothing


def test_gabor_window_is_fixed_and_the_morlet_scales_with_the_voice():
    g1, g2 = gabor_window((64, 64), 4, 2, 0.02), gabor_window((64, 64), 16, 8, 0.02)
    assert g1.sum() == pytest.approx(g2.sum(), rel=1e-9)  # same width everywhere
    m1, m2 = morlet_filter((512, 512), 16, 8), morlet_filter((512, 512), 64, 32)
    assert m2.sum() / m1.sum() == pytest.approx(16.0, rel=0.02)  # area ~ |nu|^2
    assert m1[0, 0] == pytest.approx(0.0, abs=1e-15)  # admissible: no DC
    assert m1[16, 8] == pytest.approx(1.0)


def test_morlet_is_oriented():
    # wider along its wavevector than across it (epsilon = 0.5): second moments about nu
    m = morlet_filter((256, 256), 40, 0, epsilon=0.5)
    f = np.fft.fftfreq(256)
    along = (m * (f[:, None] - 40 / 256) ** 2).sum() / m.sum()
    across = (m * f[None, :] ** 2).sum() / m.sum()
    assert across / along == pytest.approx(0.25, rel=0.02)


def test_planted_images_hold_their_planted_waves():
    imgs, kt, at = planted_images(20, 32, seed=4, noise=0.0)
    assert imgs.shape == (20, 32, 32) and np.all(kt[:, :, 1] >= 0)
    spec = np.abs(np.fft.fft2(imgs)) / (32 * 32)  # a cos -> a/2 at +-k
    for i in range(20):
        for j in range(3):
            iy, ix = (np.rint(kt[i, j] * 32).astype(int)) % 32
            assert spec[i, iy, ix] == pytest.approx(at[i, j], rel=1e-9)


def test_spectrum_agreement_of_a_cube_with_itself_is_perfect():
    cube = np.random.default_rng(0).random((5, 3, 8, 8))
    ps = PeakSet(*(np.random.default_rng(1).random((64, 2)) for _ in range(5)))
    a = spectrum_agreement(cube, cube, ps, ps)
    assert a == {"spectrum_correlation": pytest.approx(1.0), "spectrum_rel_l2": 0.0,
                 "dominant_agreement": 1.0}


def test_storage_counts():
    ky, kx = np.arange(-8, 9), np.arange(0, 5)
    full = representation_values("stransform", (64, 96), ky, kx)
    assert full == 17 * 5 * 64 * 96
    assert representation_values("dost", (64, 96), ky, kx) == 64 * 96
    assert representation_values("band_limited", (64, 96), ky, kx) < full


def test_comparison_table_on_a_small_section():
    from ipsw9.config import default_config

    seismic = default_config()["seismic"]
    model = seismic["simulate"]
    s = simulate_seismic((48, 64), seed=0, snr_db=10, n_units=model["n_units"],
                         wavelet_peak=model["wavelet_peak"])
    ky, kx = voice_grid(s.image.shape, 0.25, 13, 0.1, 4)
    df = compare_transforms(s.image, s.boundaries, ky, kx, n_planted=20, planted_size=32,
                            n_surrogates=1, params=_params(),
                            layers={**seismic["layers"], "half_window": 3, "lateral": 6})
    from ipsw9.io import validate_table

    validate_table(df[TRANSFORM_SCHEMA.names], TRANSFORM_SCHEMA, source="comparison")
    ref = df.set_index("transform").loc["stransform"]
    assert ref["speedup_vs_stransform"] == 1.0 and ref["storage_ratio"] == 1.0
    assert ref["spectrum_correlation"] == pytest.approx(1.0)
    bl = df.set_index("transform").loc["band_limited"]
    assert bl["spectrum_correlation"] > 0.99  # band-limited voices ~ the full cube
    assert df.set_index("transform").loc["dost", "storage_ratio"] == pytest.approx(
        1 / (len(ky) * len(kx)))


def test_central_window_keeps_small_sections_whole_and_centres_large_ones():
    assert central_window((160, 256), (256, 256)) == (slice(0, 160), slice(0, 256))
    wy, wx = central_window((2048, 2048), (256, 256))
    assert (wy, wx) == (slice(896, 1152), slice(896, 1152))
    img = np.arange(41 * 64).reshape(41, 64)
    win = img[central_window(img.shape, (20, 64))]
    assert win.shape == (20, 64) and win[0, 0] == img[10, 0]  # (41 - 20) // 2 rows above
    with pytest.raises(ValueError, match="positive"):
        central_window((10, 10), (0, 5))


def test_the_comparison_figure_names_its_window_and_the_pixel_in_section_coordinates():
    from ipsw9.seismic.figures import comparison_region

    whole = {"shape": [160, 256], "section_shape": [160, 256], "window": [[0, 160], [0, 256]]}
    assert comparison_region(whole) == ("synthetic 160 x 256 section", (0, 0))
    assert comparison_region({"shape": [160, 256]})[1] == (0, 0)  # sidecars before the window
    wy, wx = central_window((2048, 2048), (256, 256))
    big = {"shape": [256, 256], "section_shape": [2048, 2048],
           "window": [[wy.start, wy.stop], [wx.start, wx.stop]]}
    text, origin = comparison_region(big)
    assert origin == (896, 896)
    assert text == ("central 256 x 256 window (rows 896-1151, traces 896-1151) of the "
                    "synthetic 2048 x 2048 section")
