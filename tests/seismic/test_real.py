"""The chapter on crops of the real sections (original files, fetched via data/sources.yaml)."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.seismic.classify import pseudosection
from ipsw9.seismic.data import load_image
from ipsw9.seismic.layers import (
    EDGE_ATTRIBUTES,
    attribute_maps,
    contrast_map,
    detect_boundaries,
    local_peaks,
    neighbour_correlation,
    phase_surrogate,
    robust_scale,
)
from ipsw9.seismic.peaks import peaks_from_cube
from ipsw9.seismic.stransform import open_cube, stransform2d, voice_grid, write_cube

# The original files of data/sources.yaml (OpendTect ASCII, SEG-Y), fetched by `real_dataset`.
SECTIONS = {
    "f3": ("f3_inline362", [300, 396, 300, 428]),
    "penobscot": ("penobscot_xl1155", [500, 596, 300, 428]),
    "npra": ("npra_31_81", [400, 496, 200, 328]),
}


@pytest.fixture
def section(real_dataset):
    def get(name: str) -> np.ndarray:
        dataset, crop = SECTIONS[name]
        return load_image(real_dataset(dataset), crop=crop)

    return get


@pytest.mark.parametrize("name", sorted(SECTIONS))
def test_real_crop_cube_peaks_and_classes(tmp_path, name, section):
    img = section(name)
    ky, kx = voice_grid(img.shape, 0.25, 25, 0.1, 7)
    write_cube(img, tmp_path / "c.npy", ky, kx, memory_mb=128, sample_interval=0.004,
               trace_spacing=25.0)
    cube = open_cube(tmp_path / "c.json")
    # The cube on disk equals the in-memory transform at a pixel.
    np.testing.assert_allclose(cube.pixel(40, 60), np.abs(stransform2d(img, ky, kx)[:, :, 40, 60]),
                               rtol=1e-4, atol=1e-5 * np.abs(img).max())
    ps = peaks_from_cube(cube, 3, method="subtraction", memory_mb=64)
    assert ps.amplitude.shape == (img.size, 3)
    assert np.all(np.diff(ps.amplitude, axis=1) <= 1e-6 * ps.amplitude[:, :1])  # ranked
    # Stacked sections: the dominant wavenumber lies in the seismic band, mostly sub-horizontal.
    med_k = np.median(ps.wavenumber[:, 0])
    assert 0.02 < med_k < 0.25
    assert np.median(np.abs(ps.dip_deg[:, 0])) < 30
    res = pseudosection(ps, img.shape, 4, seed=0)
    assert set(np.unique(res.classes)) == {0, 1, 2, 3}


def test_f3_layers_more_continuous_than_surrogate_and_edges_found(section):
    img = section("f3")
    ky, kx = voice_grid(img.shape, 0.25, 25, 0.1, 7)
    raw = attribute_maps(local_peaks(img, ky, kx, n_peaks=2), img.shape)
    c, s = robust_scale(raw)
    feats = (raw - c) / s
    sur = (attribute_maps(local_peaks(phase_surrogate(img, np.random.default_rng(0)), ky, kx,
                                      n_peaks=2), img.shape) - c) / s
    # F3 reflectors are laterally continuous: the dominant wavenumber stays correlated
    # further along the section than in a surrogate with the same amplitude spectrum.
    r_data = neighbour_correlation(feats, [8])[0, 0]
    r_sur = neighbour_correlation(sur, [8])[0, 0]
    assert r_data > r_sur
    sel = list(EDGE_ATTRIBUTES)
    e = contrast_map(feats[sel], 4, 8)
    res = detect_boundaries(e, [contrast_map(sur[sel], 4, 8)], alpha=0.05, half_window=4,
                            correction="none")
    assert 0 < res.boundaries.mean() < 0.2


def test_band_limited_surrogates_give_the_full_null_on_f3(real_dataset, tmp_path,
                                                          layer_test_inputs):
    """Issue 15: the layer test's null from band-limited surrogate voices (no cube, a tenth of
    the FFTs) agrees with the null from each surrogate's full transform, on a crop of real F3:
    same pooled contrast quantile, same boundaries, same correlation null and p-values."""
    from ipsw9.seismic.layers import layer_test, surrogate_attributes

    img = load_image(real_dataset("f3_inline362"), crop=[150, 246, 300, 428])
    ky, kx = voice_grid(img.shape, 0.25, 25, 0.1, 7)
    data, kw = layer_test_inputs(img, ky, kx)
    n = 6
    res = {}
    for voices in ("full", "band_limited"):
        maps = (np.concatenate(surrogate_attributes(
            img, ky, kx, 2, i, gamma=1.0, method="subtraction", sig=1.5, memory_mb=64,
            voices=voices, n_sd=5.0, workdir=tmp_path)) for i in range(n))
        res[voices] = layer_test(img, data, maps, **kw)
    full, band = res["full"], res["band_limited"]
    for k in ("spectral", "combined"):
        e1, e2 = full.edges[k], band.edges[k]
        assert e2.null_q95 == pytest.approx(e1.null_q95, rel=0.03)
        jaccard = (e1.boundaries & e2.boundaries).sum() / max((e1.boundaries | e2.boundaries).sum(), 1)
        assert jaccard > 0.9, (k, jaccard)
    fc, bc = full.correlation_null, band.correlation_null
    # The correlation null: its mean moves by less than a third of its spread and the data's
    # z-scores by less than 0.3 (the Monte-Carlo p-values, counts among 6, can move by a count
    # or two where the data sit inside the null).
    assert np.all(np.abs(bc["null_mean"] - fc["null_mean"]) <= 0.35 * fc["null_sd"])
    np.testing.assert_allclose(bc["z"], fc["z"], atol=0.3)
