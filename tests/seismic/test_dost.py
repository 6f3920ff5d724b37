"""The DOST: an orthonormal basis, exact inverse, band localisation, O(N log N) speed."""

from __future__ import annotations

import time

import numpy as np
import pytest

from ipsw9.seismic.dost import (
    dost1d,
    dost2d,
    dost2d_voices,
    dost_basis,
    dyadic_bands,
    idost1d,
    idost2d,
)


@pytest.mark.parametrize("n", [1, 2, 7, 8, 16, 33, 64])
def test_basis_is_orthonormal(n):
    b = dost_basis(n)
    assert np.allclose(b.conj().T @ b, np.eye(n), atol=1e-12)
    assert np.allclose(b @ b.conj().T, np.eye(n), atol=1e-12)


def test_bands_are_stockwell_octaves_for_powers_of_two():
    b = dyadic_bands(16)
    # {0}, [1], [2,3], [4..7], {8}, [-7..-4], [-3,-2], [-1]
    assert b.width.tolist() == [1, 1, 2, 4, 1, 4, 2, 1]
    assert b.start.tolist() == [0, 1, 2, 4, 8, -7, -3, -1]
    assert sorted(b.order.tolist()) == list(range(16))


@pytest.mark.parametrize("shape", [(48, 40), (64, 64), (33, 17)])
def test_perfect_reconstruction_and_parseval(shape):
    h = np.random.default_rng(1).standard_normal(shape)
    c = dost2d(h)
    assert c.shape == shape  # N coefficients for N samples
    assert np.abs(idost2d(c) - h).max() < 1e-12
    assert np.sum(np.abs(c) ** 2) == pytest.approx(np.sum(h**2), rel=1e-12)
    per_trace = dost1d(h, axis=0)
    assert np.abs(idost1d(per_trace, axis=0) - h).max() < 1e-12


def test_plane_wave_energy_in_its_band():
    # a cos(2 pi (p y / N + q x / N)): all energy in the bands holding +-(p, q), |C| = a/2
    # sqrt(N / beta) per axis, i.e. the local amplitude a/2 after scaling.
    n, p, q, a = 64, 10, 5, 2.0
    y, x = np.mgrid[0:n, 0:n]
    img = a * np.cos(2 * np.pi * (p * y + q * x) / n + 0.4)
    c = dost2d(img)
    by = dyadic_bands(n)
    rows = [by.offset[by.band_of(np.array([k]))[0]] + np.arange(by.width[by.band_of(
        np.array([k]))[0]]) for k in (p, -p)]
    cols = [by.offset[by.band_of(np.array([k]))[0]] + np.arange(by.width[by.band_of(
        np.array([k]))[0]]) for k in (q, -q)]
    inside = sum(np.sum(np.abs(c[np.ix_(r, s)]) ** 2) for r, s in zip(rows, cols))
    assert inside == pytest.approx(np.sum(img**2), rel=1e-10)
    amp = dost2d_voices(img, [p, -p, 3], [q, 1])
    assert np.allclose(amp[0, 0], a / 2, atol=1e-5)  # every pixel: a stationary wave
    assert amp[1, 0].max() < 1e-5 and amp[2, 1].max() < 1e-5


def test_speed_is_a_constant_times_the_fft():
    """O(N log N): the DOST costs a bounded multiple of one FFT of the same length, measured
    side by side at sizes 64x apart (absolute times on a shared machine swing with its caches)."""
    import scipy.fft as sfft

    def best(fn, h) -> float:
        ts = []
        for _ in range(7):
            t0 = time.perf_counter()
            fn(h)
            ts.append(time.perf_counter() - t0)
        return min(ts)

    for n in (2**12, 2**18):
        h = np.random.default_rng(0).standard_normal(n)
        assert best(dost1d, h) / best(sfft.fft, h) < 25
