"""Seismic trace attributes at a well: the inputs of the chapter's prediction problem (§5.2).

Every function works on traces stored as rows of a 2-D array ``(n_traces, n_samples)`` (one
trace per well) sampled every ``dt_ms`` milliseconds, so a whole survey of wells is processed in
one vectorised call.  The attributes are the ones Hampson-Russell's EMERGE offers and the chapter
used 4-7 of (§5.6): band-limited inverted impedance, amplitude envelope, instantaneous phase and
frequency, integrated trace (relative impedance) and the quadrature trace.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "ATTRIBUTE_NAMES",
    "bandlimited_inversion",
    "compute_attributes",
    "convolve_traces",
    "lowpass",
    "ricker",
]

ATTRIBUTE_NAMES = (
    "impedance", "envelope", "inst_frequency", "cos_inst_phase", "integrated_trace",
    "amplitude", "quadrature",
)


def ricker(peak_hz: float, dt_ms: float, half_length_ms: float | None = None) -> np.ndarray:
    """Zero-phase Ricker wavelet ``(1 - 2 (π f t)^2) exp(-(π f t)^2)``, unit peak.

    Returns an odd-length array ``(2 k + 1,)`` centred on ``t = 0``; ``half_length_ms``
    defaults to ``1.5 / peak_hz`` seconds, where the wavelet has decayed below 1e-4.
    """
    half = half_length_ms if half_length_ms is not None else 1500.0 / peak_hz
    k = int(np.ceil(half / dt_ms))
    t = np.arange(-k, k + 1) * dt_ms * 1e-3
    a = (np.pi * peak_hz * t) ** 2
    return (1.0 - 2.0 * a) * np.exp(-a)


def convolve_traces(series: np.ndarray, wavelet: np.ndarray) -> np.ndarray:
    """Convolve each row of ``series`` ``(n, T)`` with a centred odd-length ``wavelet``.

    FFT convolution with zero padding; output ``(n, T)`` aligned with the input (the convolutional
    model of §5.1: trace = wavelet * reflectivity).
    """
    series = np.atleast_2d(np.asarray(series, dtype=float))
    n_t = series.shape[1]
    k = wavelet.size // 2
    n_fft = 1 << int(np.ceil(np.log2(n_t + wavelet.size)))
    spec = np.fft.rfft(series, n_fft, axis=1) * np.fft.rfft(wavelet, n_fft)[None, :]
    full = np.fft.irfft(spec, n_fft, axis=1)
    return full[:, k:k + n_t]


def lowpass(series: np.ndarray, dt_ms: float, cutoff_hz: float) -> np.ndarray:
    """Zero-phase low-pass of each row ``(n, T)`` with a cosine taper from 0.8 to 1.0 cutoff.

    The trace is mirrored at both ends before the FFT so the ends do not wrap round.
    """
    series = np.atleast_2d(np.asarray(series, dtype=float))
    n_t = series.shape[1]
    ext = np.concatenate([series[:, ::-1], series, series[:, ::-1]], axis=1)
    f = np.fft.rfftfreq(ext.shape[1], dt_ms * 1e-3)
    lo = 0.8 * cutoff_hz
    gain = np.clip((cutoff_hz - f) / max(cutoff_hz - lo, 1e-12), 0.0, 1.0)
    gain = np.where(f <= lo, 1.0, 0.5 - 0.5 * np.cos(np.pi * gain))
    out = np.fft.irfft(np.fft.rfft(ext, axis=1) * gain[None, :], ext.shape[1], axis=1)
    return out[:, n_t:2 * n_t]


def bandlimited_inversion(
    trace: np.ndarray,
    wavelet: np.ndarray,
    dt_ms: float,
    log_background: np.ndarray,
    *,
    low_cut_hz: float = 8.0,
    water_level: float = 0.01,
) -> np.ndarray:
    """Band-limited (recursive) inversion of traces ``(n, T)`` into impedance ``(n, T)``.

    Reflectivity is recovered by a water-level deconvolution ``R = S W* / (|W|^2 + ε max|W|^2)``;
    since ``r_i ≈ Δ ln Z / 2``, ``ln Z_rel = 2 Σ r`` (recursive inversion), high-passed above
    ``low_cut_hz`` because the seismic has no information below it; the low frequencies come from
    ``log_background`` ``(n, T)`` (the smooth ln-impedance model of the interpreter, which holds no
    information from the well being predicted).  The result resolves nothing thinner than the
    wavelet: the chapter's resolution limit (§5.6).
    """
    trace = np.atleast_2d(np.asarray(trace, dtype=float))
    n_t = trace.shape[1]
    k = wavelet.size // 2
    n_fft = 1 << int(np.ceil(np.log2(n_t + wavelet.size)))
    w_pad = np.zeros(n_fft)
    w_pad[: k + 1] = wavelet[k:]
    w_pad[-k:] = wavelet[:k]  # centred wavelet -> zero-phase spectrum
    w_spec = np.fft.rfft(w_pad)
    power = np.abs(w_spec) ** 2
    inv = np.conj(w_spec) / (power + water_level * power.max())
    refl = np.fft.irfft(np.fft.rfft(trace, n_fft, axis=1) * inv[None, :], n_fft, axis=1)[:, :n_t]
    rel = 2.0 * np.cumsum(refl, axis=1)
    rel = rel - lowpass(rel, dt_ms, low_cut_hz)
    return np.exp(lowpass(np.asarray(log_background, dtype=float), dt_ms, low_cut_hz) + rel)


def compute_attributes(
    trace: np.ndarray,
    dt_ms: float,
    names: tuple[str, ...] | list[str] = ATTRIBUTE_NAMES,
    *,
    impedance: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """Attributes of traces ``(n, T)`` sampled every ``dt_ms`` ms, each ``(n, T)``.

    ``impedance`` (the band-limited inversion, see :func:`bandlimited_inversion`) must be given
    when ``"impedance"`` is requested.  Instantaneous frequency (Hz) is the time derivative of the
    unwrapped phase of the analytic trace over 2π, clipped to [0, Nyquist]; the integrated trace
    is the running sum times ``dt`` with its linear trend removed (relative impedance).
    """
    trace = np.atleast_2d(np.asarray(trace, dtype=float))
    unknown = sorted(set(names) - set(ATTRIBUTE_NAMES))
    if unknown:
        raise ValueError(f"unknown attribute(s) {unknown}; choose from {list(ATTRIBUTE_NAMES)}")
    from scipy.signal import hilbert  # here: importing scipy.signal costs every job ~0.5 s

    analytic = hilbert(trace, axis=1)
    phase = np.unwrap(np.angle(analytic), axis=1)
    dt_s = dt_ms * 1e-3
    out: dict[str, np.ndarray] = {}
    for name in names:
        if name == "impedance":
            if impedance is None:
                raise ValueError("the 'impedance' attribute needs the inverted impedance")
            out[name] = np.atleast_2d(impedance)
        elif name == "envelope":
            out[name] = np.abs(analytic)
        elif name == "inst_frequency":
            f = np.gradient(phase, dt_s, axis=1) / (2.0 * np.pi)
            out[name] = np.clip(f, 0.0, 0.5 / dt_s)
        elif name == "cos_inst_phase":
            out[name] = np.cos(phase)
        elif name == "integrated_trace":
            out[name] = detrend_rows(np.cumsum(trace, axis=1) * dt_s)
        elif name == "amplitude":
            out[name] = trace.copy()
        elif name == "quadrature":
            out[name] = analytic.imag
    return out


def detrend_rows(a: np.ndarray) -> np.ndarray:
    """Remove the least-squares straight line from each row of ``a`` ``(n, T)``."""
    a = np.atleast_2d(np.asarray(a, dtype=float))
    t = np.arange(a.shape[1], dtype=float)
    t = t - t.mean()
    slope = (a @ t) / max(float(t @ t), 1e-300)
    return a - a.mean(axis=1, keepdims=True) - slope[:, None] * t[None, :]
