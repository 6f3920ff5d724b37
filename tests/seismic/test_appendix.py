"""The appendix's MATLAB pick/gaus1 ported literally (1-based, as printed), against a line-by-line
loop transcription, and what its off-by-one centring does to the picks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ipsw9.seismic.appendix import full_plane, pick_gaus1_literal, pick_literal, score_literal
from ipsw9.seismic.peak_methods import planted_spectra
from ipsw9.seismic.peaks import pick_gaus1

KY = np.linspace(-0.25, 0.25, 17)
KX = np.array([0.0, 0.02, 0.05, 0.075, 0.1])


def _matlab(pix_mat, npick, sig=1.50):
    """The printed pick/gaus1, statement by statement, with MATLAB's 1-based indices."""
    M, N = pix_mat.shape
    NF_half, NK_half = math.floor(M / 2), math.floor(N / 2)
    f = list(range(-NF_half, NF_half + 1))
    k = np.array(range(-NK_half, NK_half + 1), dtype=float)

    def gaus1(f0, k0):
        p11 = np.zeros((M, N))
        p22 = np.zeros((M, N))
        stab = 1.0e-8
        for m in range(1, M + 1):
            p11[m - 1, :] = (f[m - 1] - f0) ** 2 / M**2 + (k - k0) ** 2 / N**2
            p22[m - 1, :] = (f[m - 1] / M) ** 2 + (k / N) ** 2
        return np.exp(-2 * np.pi**2 * (p11 / (p22 + stab)) / (sig**2))

    fpeak, kpeak = [], []
    for _ipeak in range(1, npick + 1):
        pmax = pix_mat.max()
        for m in range(1, M + 1):
            for n in range(1, N + 1):
                temp = pix_mat[m - 1, n - 1]
                if temp == pmax:
                    f0 = m
                    k0 = n  # printed "kO"
        fpeak.append(f0)
        kpeak.append(k0)
        f_0 = f0 - NF_half if f0 >= NF_half else -(NF_half - f0)
        k_0 = k0 - NK_half if k0 >= NK_half else -(NK_half - k0)
        f_01, k_01 = -f_0, -k_0
        gaus_p = gaus1(f_0, k_0)
        gaus_p1 = gaus1(f_01, k_01)
        sub_pmat = pix_mat - gaus_p * pix_mat
        sub_pmat1 = sub_pmat - gaus_p1 * sub_pmat
        pix_mat = sub_pmat1
    return np.array(fpeak), np.array(kpeak), pix_mat


def test_vectorised_port_equals_the_statement_by_statement_transcription():
    spec, _, _ = planted_spectra(5, KY, KX, seed=3)
    full, _, _ = full_plane(spec, KY, KX)
    fp, kp, _, rest = pick_literal(full, 4)
    for i in range(5):
        rf, rk, rmat = _matlab(full[i].copy(), 4)
        np.testing.assert_array_equal(fp[i], rf)
        np.testing.assert_array_equal(kp[i], rk)
        np.testing.assert_allclose(rest[i], rmat, rtol=1e-12)


def test_full_plane_is_point_symmetric():
    spec, _, _ = planted_spectra(3, KY, KX, seed=2)
    full, _, fx = full_plane(spec, KY, KX)
    # kx < 0 columns mirror kx > 0 through the origin (the kx = 0 column is kept as given)
    np.testing.assert_allclose(full[:, :, :4], full[:, ::-1, ::-1][:, :, :4])
    np.testing.assert_allclose(fx, -fx[::-1])
    np.testing.assert_allclose(full[:, :, 4:], spec)


def test_the_printed_window_is_one_step_off_the_peak():
    # a single isolated maximum: the corrected window removes it, the printed one leaves most
    spec = np.full((1, 17, 5), 0.01)
    spec[0, 12, 2] = 1.0
    full, _, _ = full_plane(spec, KY, KX)
    fp, kp, pmax, rest = pick_literal(full, 1)
    assert (fp[0, 0], kp[0, 0]) == (13, 7)                # 1-based position of the maximum
    remaining = rest[0, 12, 6] / pmax[0, 0]
    # gaus1 at one index step off on both axes, from the printed formula
    M, N, f, k = 17, 9, 12 - 8, 6 - 4
    expect = 1 - np.exp(-2 * np.pi**2 * ((1 / M) ** 2 + (1 / N) ** 2)
                        / ((f / M) ** 2 + (k / N) ** 2 + 1e-8) / 1.5**2)
    assert remaining == pytest.approx(expect, rel=1e-9)
    assert remaining > 0.3
    corrected = pick_gaus1(spec, KY, KX, 2)
    lit = pick_gaus1_literal(spec, KY, KX, 2)
    assert corrected.ky[0, 0] == lit.ky[0, 0] == KY[12]
    assert lit.ky[0, 1] == lit.ky[0, 0]                  # the second pick lands on the first
    assert corrected.amplitude[0, 1] < 0.5 * lit.amplitude[0, 1]


def test_literal_row_scores_like_the_other_methods():
    row = score_literal(30, KY, KX, n_peaks=4, gamma=1.0, seed=1, noise=0.02)
    assert row["method"] == "pick_gaus1_literal" and row["n_spectra"] == 30
    assert 0 <= row["dominant_found_ci_low"] <= row["dominant_found"] <= row[
        "dominant_found_ci_high"] <= 1
