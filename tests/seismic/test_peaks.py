"""The pipeline's peak picking: planted peaks, the appendix's MATLAB pick/gaus1, the table."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.io import validate_table
from ipsw9.seismic.peak_methods import plane_wave_local_spectrum, planted_spectra
from ipsw9.seismic.peaks import (
    PEAKS_SCHEMA,
    PEAKSET_FIELDS,
    dip_degrees,
    gaussian_subtraction,
    peakset_from_frame,
    pick_gaus1,
    pixel_index,
    write_peaks_table,
)

KY = np.linspace(-0.25, 0.25, 51)
KX = np.linspace(0.0, 0.12, 13)


def _gauss(k0y, k0x, amp, sig):
    gy, gx = np.meshgrid(KY, KX, indexing="ij")
    return amp * np.exp(-((gy - k0y) ** 2 + (gx - k0x) ** 2) / (2 * sig**2))


def test_subtraction_recovers_two_planted_gaussians():
    spec = _gauss(0.1, 0.04, 1.0, 0.02) + _gauss(-0.15, 0.08, 0.4, 0.03)
    ps = gaussian_subtraction(spec[None], KY, KX, 2, width_factors=np.linspace(0.3, 3, 40))
    np.testing.assert_allclose([ps.ky[0, 0], ps.kx[0, 0]], [0.1, 0.04], atol=1e-3)
    np.testing.assert_allclose([ps.ky[0, 1], ps.kx[0, 1]], [-0.15, 0.08], atol=2e-3)
    np.testing.assert_allclose(ps.amplitude[0], [1.0, 0.4], rtol=0.03)
    np.testing.assert_allclose(ps.sigma[0], [0.02, 0.03], rtol=0.15)
    assert ps.energy_fraction[0].sum() <= 1.0 + 1e-9


def test_subtraction_on_exact_plane_wave_spectrum():
    # The transform's own peak: a plane wave of amplitude 2 gives local amplitude 1 at k0.
    k0 = np.array([[[0.123, 0.031]]])
    spec = plane_wave_local_spectrum(KY, KX, k0, np.array([[2.0]]), np.array([[0.0]]))
    ps = gaussian_subtraction(spec, KY, KX, 1)
    step = KY[1] - KY[0]
    assert abs(ps.ky[0, 0] - 0.123) < 0.25 * step and abs(ps.kx[0, 0] - 0.031) < 0.25 * step
    assert ps.amplitude[0, 0] == pytest.approx(1.0, rel=0.03)


def test_subtraction_vectorised_equals_pixel_by_pixel_and_chunking():
    spec, _, _ = planted_spectra(30, KY, KX, seed=5)
    whole = gaussian_subtraction(spec, KY, KX, 3, chunk=7)
    for i in (0, 13, 29):
        one = gaussian_subtraction(spec[i:i + 1], KY, KX, 3)
        np.testing.assert_allclose(whole.ky[i], one.ky[0])
        np.testing.assert_allclose(whole.amplitude[i], one.amplitude[0])


def _matlab_pick(pix_mat, npick, sig):
    """Loop transcription of the corrected reading that pick_gaus1 implements (window centred
    on the picked peak, cycles/sample coordinates); the printed MATLAB, one grid step off, is
    ported literally in ipsw9.seismic.appendix and tested in test_appendix.py."""
    m_, n_ = pix_mat.shape
    f = KY  # normalised coordinates f/M, k/N of the MATLAB, in cycles/sample here
    k = KX
    out = []
    for _ in range(npick):
        pmax = pix_mat.max()
        f0 = k0 = 0
        for m in range(m_):
            for n in range(n_):
                if pix_mat[m, n] == pmax and (f0, k0) == (0, 0):
                    f0, k0 = m, n
        out.append((f[f0], k[k0], pmax))

        def gaus1(fc, kc):
            p11 = np.zeros((m_, n_))
            p22 = np.zeros((m_, n_))
            for m in range(m_):
                p11[m, :] = (f[m] - fc) ** 2 + (k - kc) ** 2
                p22[m, :] = f[m] ** 2 + k**2
            return np.exp(-2 * np.pi**2 * (p11 / (p22 + 1e-8)) / sig**2)

        sub = pix_mat - gaus1(f[f0], k[k0]) * pix_mat
        pix_mat = sub - gaus1(-f[f0], -k[k0]) * sub
    return np.array(out)


def test_pick_gaus1_matches_its_corrected_loop_reading():
    spec, _, _ = planted_spectra(4, KY, KX, seed=9)
    ps = pick_gaus1(spec, KY, KX, 5, sig=1.5)
    for i in range(4):
        ref = _matlab_pick(spec[i].copy(), 5, 1.5)
        np.testing.assert_allclose(ps.ky[i], ref[:, 0])
        np.testing.assert_allclose(ps.kx[i], ref[:, 1])
        np.testing.assert_allclose(ps.amplitude[i], ref[:, 2])


def test_dip_degrees():
    np.testing.assert_allclose(dip_degrees([0.1, 0.1, -0.1, 0.0], [0.0, 0.1, 0.1, 0.1]),
                               [0.0, -45.0, 45.0, -90.0])


def test_peaks_table_schema_round_trip():
    spec, _, _ = planted_spectra(6, KY, KX, seed=1)
    ps = gaussian_subtraction(spec, KY, KX, 3)
    df = ps.to_frame(np.repeat([0, 1], 3), np.tile([0, 1, 2], 2))
    df = validate_table(df, PEAKS_SCHEMA, "peaks")
    back = peakset_from_frame(df, (2, 3))
    np.testing.assert_allclose(back.ky, ps.ky)
    bad = df.copy()
    bad.loc[4, "energy_fraction"] = 2.0
    with pytest.raises(ValueError, match=r"energy_fraction.*row 5"):
        validate_table(bad, PEAKS_SCHEMA, "peaks")




def _peak_tiles(tmp_path, shape, n_peaks, rows):
    """Row tiles of planted peaks as the tile jobs write them: (5, pixels, n_peaks) arrays."""
    ny, nx = shape
    spec, _, _ = planted_spectra(ny * nx, KY, KX, seed=4)
    ps = gaussian_subtraction(spec, KY, KX, n_peaks)
    paths = []
    for t, (y0, y1) in enumerate(rows):
        arr = np.stack([getattr(ps, f)[y0 * nx:y1 * nx] for f in PEAKSET_FIELDS])
        paths.append(tmp_path / f"tile_{t}.npy")
        np.save(paths[-1], arr)
    return ps, paths


def test_peaks_table_gather_is_the_validated_frame(tmp_path, monkeypatch):
    import pandas as pd

    from ipsw9.seismic import peaks as peaks_mod

    shape, rows = (7, 5), [(0, 3), (3, 4), (4, 7)]
    ps, paths = _peak_tiles(tmp_path, shape, 3, rows)
    monkeypatch.setattr(peaks_mod, "CHUNK_PIXELS", 8)  # several row groups a tile
    write_peaks_table([str(p) for p in paths], rows, shape, 3, tmp_path / "peaks.parquet")
    yy, xx = np.divmod(np.arange(35), 5)
    expected = validate_table(ps.to_frame(yy, xx), PEAKS_SCHEMA, "peaks")
    got = pd.read_parquet(tmp_path / "peaks.parquet")
    pd.testing.assert_frame_equal(got, expected[PEAKS_SCHEMA.names], check_exact=True)
    bad = np.load(paths[1])
    bad[4, 2, 0] = 1.5  # an energy fraction over 1: the row's place in the user's file
    np.save(paths[1], bad)
    with pytest.raises(ValueError, match=r"peaks\.parquet \(rows 3-3\): column "
                                         r"'energy_fraction', row 7: value 1\.5 fails"):
        write_peaks_table([str(p) for p in paths], rows, shape, 3, tmp_path / "peaks.parquet")
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "peaks.parquet"), got)  # kept


def test_peaks_table_gather_does_not_import_pandas(tmp_path):
    import subprocess
    import sys

    shape, rows = (4, 6), [(0, 2), (2, 4)]
    _, paths = _peak_tiles(tmp_path, shape, 2, rows)
    code = ("import sys\nfrom ipsw9.seismic.peaks import write_peaks_table\n"
            f"write_peaks_table({[str(p) for p in paths]!r}, {rows!r}, {shape!r}, 2, "
            f"{str(tmp_path / 'p.parquet')!r})\nprint(sorted(m for m in ('pandas', 'pandera') "
            "if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_peakset_and_first_peaks_from_the_table_equal_the_frames(tmp_path):
    """peakset_from_table and first_peaks_from_table (numpy columns, placed without a sort)
    give what the pandas path gives on a table in any row order; a missing row is refused."""
    from ipsw9.io import read_table, write_table
    from ipsw9.seismic.peaks import first_peaks_from_table, peakset_from_table

    ny, nx = 3, 4
    spec, _, _ = planted_spectra(ny * nx, KY, KX, seed=2)
    ps = gaussian_subtraction(spec, KY, KX, 3)
    yy, xx = np.divmod(np.arange(ny * nx), nx)
    frame = ps.to_frame(yy, xx).sample(frac=1.0, random_state=1)  # any row order
    write_table(frame, tmp_path / "p.parquet", PEAKS_SCHEMA)
    want = peakset_from_frame(read_table(tmp_path / "p.parquet", PEAKS_SCHEMA), (ny, nx))
    got = peakset_from_table(tmp_path / "p.parquet", (ny, nx))
    for f in PEAKSET_FIELDS:
        np.testing.assert_array_equal(getattr(got, f), getattr(want, f))
    first = first_peaks_from_table(tmp_path / "p.parquet", (ny, nx))
    np.testing.assert_array_equal(first, np.stack([want.ky[:, 0], want.kx[:, 0]]).reshape(2, ny, nx))
    write_table(frame.iloc[1:], tmp_path / "q.parquet", PEAKS_SCHEMA)
    with pytest.raises(ValueError, match="35 rows; expected 12 pixels x 3 peaks"):
        peakset_from_table(tmp_path / "q.parquet", (ny, nx))
    with pytest.raises(ValueError, match="rank 0 holds 12 pixels; expected 4 x 4"):
        first_peaks_from_table(tmp_path / "p.parquet", (ny + 1, nx))
    # The right number of pixels, not the image's (4 x 3 read as 3 x 4): refused by name,
    # where the frame's sort placed them silently.
    with pytest.raises(ValueError, match=r"pixel \(\d, 3\) outside the image's 4 x 3"):
        peakset_from_table(tmp_path / "p.parquet", (nx, ny))
    with pytest.raises(ValueError, match=r"rank 0: pixel \(\d, 3\) outside"):
        first_peaks_from_table(tmp_path / "p.parquet", (nx, ny))
    with pytest.raises(ValueError, match=r"pixel \(-1, 0\) outside"):
        pixel_index("t", np.array([-1, 0]), np.array([0, 1]), (1, 2), "t")
    write_table(frame.iloc[:0], tmp_path / "e.parquet", PEAKS_SCHEMA)
    with pytest.raises(ValueError, match="no peaks"):
        peakset_from_table(tmp_path / "e.parquet", (ny, nx))
