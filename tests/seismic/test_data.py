"""Loading sections (.npy / SEG-Y) with clear errors, and the synthetic generator's truth."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ipsw9.seismic.data import boundary_mask, load_image, ricker, simulate_seismic

SHARED = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "seismic"


def test_npy_crop_decimate(tmp_path):
    a = np.arange(3200, dtype=np.float32).reshape(40, 80)
    np.save(tmp_path / "a.npy", a)
    out = load_image(tmp_path / "a.npy", crop=[1, 39, 4, 76], decimate=[2, 3])
    np.testing.assert_array_equal(out, a[1:39, 4:76][::2, ::3])
    assert out.dtype == np.float64


@pytest.mark.parametrize(("arr", "match"), [
    (np.zeros(10), "2D section"),
    (np.ones((16, 16)), "constant"),
    (np.ones((4, 4)), "too small"),
    (np.full((16, 16), 1e300) * np.eye(16), "beyond the plausible"),
    (np.eye(16) * 1e-50, "constant once stored as float32"),
    (np.zeros((3, 3, 3)), "2D section"),
    (np.array([["a", "b"] * 8] * 16), "real numbers"),
    (np.zeros((16, 16), dtype=complex), "real numbers"),
])
def test_bad_sections_are_clear_errors(tmp_path, arr, match):
    np.save(tmp_path / "bad.npy", arr)
    with pytest.raises(ValueError, match=match) as exc:
        load_image(tmp_path / "bad.npy")
    assert "bad.npy" in str(exc.value)


def test_non_finite_names_row_and_column(tmp_path):
    a = np.random.default_rng(0).standard_normal((16, 17))
    a[4, 2] = np.nan
    np.save(tmp_path / "nan.npy", a)
    with pytest.raises(ValueError, match=r"nan.npy: non-finite value nan at row 4, column 2"):
        load_image(tmp_path / "nan.npy")


def test_bad_crop_format_and_missing(tmp_path):
    np.save(tmp_path / "a.npy", np.random.default_rng(0).standard_normal((20, 20)))
    with pytest.raises(ValueError, match="outside the section"):
        load_image(tmp_path / "a.npy", crop=[0, 40, 0, 5])
    with pytest.raises(ValueError, match="empty"):
        load_image(tmp_path / "a.npy", crop=[5, 5, 0, 5])
    (tmp_path / "a.txt").write_text("1 2 3")
    with pytest.raises(ValueError, match="unsupported section format"):
        load_image(tmp_path / "a.txt")
    with pytest.raises(FileNotFoundError):
        load_image(tmp_path / "missing.npy")
    (tmp_path / "junk.sgy").write_bytes(b"\0" * 100)
    with pytest.raises(ValueError, match="SEG-Y"):
        load_image(tmp_path / "junk.sgy")


def test_segy_matches_the_extracted_npy():
    sgy = SHARED / "penobscot_xl1155" / "penobscot_xl1155.sgy"
    if not sgy.exists():
        pytest.skip("shared seismic data absent")
    crop = [250, 400, 100, 260]
    a = load_image(sgy, crop=crop)
    b = load_image(sgy.with_suffix(".npy"), crop=crop)
    np.testing.assert_array_equal(a, b)


def test_simulation_is_seeded_and_truth_consistent():
    a = simulate_seismic((64, 96), seed=3, snr_db=10.0, n_units=5, wavelet_peak=0.09)
    b = simulate_seismic((64, 96), seed=3, snr_db=10.0, n_units=5, wavelet_peak=0.09)
    c = simulate_seismic((64, 96), seed=4, snr_db=10.0, n_units=5, wavelet_peak=0.09)
    np.testing.assert_array_equal(a.image, b.image)
    assert not np.array_equal(a.image, c.image)
    np.testing.assert_array_equal(a.boundaries, boundary_mask(a.layers))
    # Units 0..n-1 plus reef and channel all present; fault offsets the layers laterally.
    assert set(np.unique(a.layers)) == set(range(a.truth["n_units"] + 2))
    assert a.truth["unit_ky_cps"] == pytest.approx(1 / np.asarray(a.truth["unit_periods_samples"]))


def test_simulation_snr():
    clean = simulate_seismic((96, 96), seed=1, snr_db=200, n_units=5, wavelet_peak=0.09)
    noisy = simulate_seismic((96, 96), seed=1, snr_db=6, n_units=5, wavelet_peak=0.09)
    noise = noisy.image - clean.image
    snr = 10 * np.log10(clean.image.var() / noise.var())
    assert snr == pytest.approx(6, abs=0.3)


def test_ricker_peak_frequency():
    w = ricker(257, 0.1)
    f = np.fft.rfftfreq(4096)
    assert f[np.abs(np.fft.rfft(w, 4096)).argmax()] == pytest.approx(0.1, abs=0.002)


def test_config_section_defaults_and_errors(tmp_path):
    from ipsw9.config import ConfigError, validate_config

    schemas = Path(__file__).resolve().parents[2] / "workflow" / "schemas"
    cfg = {"seismic": {}}
    validate_config(cfg, schemas)
    s = cfg["seismic"]
    assert s["image"] is None and s["transform"]["n_tiles"] >= 1 and s["peaks"]["n_peaks"] == 4
    with pytest.raises(ConfigError, match=r"seismic\.transform\.n_voices"):
        validate_config({"seismic": {"transform": {"n_voices": 3}}}, schemas)
    with pytest.raises(ConfigError, match=r"seismic\.image"):
        validate_config({"seismic": {"image": str(tmp_path / "none.npy")}}, schemas)
    with pytest.raises(ConfigError, match=r"seismic\.peaks\.method"):
        validate_config({"seismic": {"peaks": {"method": "magic"}}}, schemas)


def _ascii(tmp_path, rows, name="line.ascii"):
    path = tmp_path / name
    path.write_text("\n".join("\t".join(str(v) for v in r) for r in rows) + "\n")
    return path


def test_opendtect_ascii_export_is_transposed_to_samples_by_traces(tmp_path):
    from ipsw9.seismic.data import load_image

    rng = np.random.default_rng(0)
    amp = rng.integers(-20000, 20000, size=(17, 20))  # 17 traces of 20 samples
    path = _ascii(tmp_path, [[362, 300 + i, *amp[i]] for i in range(17)])
    img = load_image(path)
    np.testing.assert_array_equal(img, amp.T.astype(float))
    np.testing.assert_array_equal(load_image(path, crop=[2, 18, 0, 16]), amp.T[2:18, 0:16])


@pytest.mark.parametrize(("rows", "match"), [
    ([[362, 300, *range(8)], [362, 301, *range(7)]], r"line 2 has 9 fields, line 1 has 10"),
    ([[362, 300, *range(8)], [362, 301, 1, "x7", *range(6)]], r"line 2, field 4: 'x7'"),
    ([[362, 300, *range(8)], [362, 300, *range(8)]], r"not one straight line"),
    ([[362.5, 300, *range(8)], [362.5, 301, *range(8)]], r"whole numbers"),
    ([[1, 2, 3]], r"has 3 fields"),
])
def test_opendtect_ascii_errors_name_file_and_line(tmp_path, rows, match):
    from ipsw9.seismic.data import read_opendtect_ascii

    path = _ascii(tmp_path, rows, "bad.ascii")
    with pytest.raises(ValueError, match=r"bad\.ascii: .*" + match):
        read_opendtect_ascii(path)


def test_f3_original_ascii_export_reads_as_published(real_dataset):
    """The original OpendTect export of F3 inline 362: 463 samples x 951 traces, whole numbers
    between -20567 and 15762 (PROVENANCE.md), no derived .npy needed."""
    from ipsw9.seismic.data import load_image

    img = load_image(real_dataset("f3_inline362"))
    assert img.shape == (463, 951)
    assert img.min() == -20567 and img.max() == 15762 and np.all(img == np.round(img))
