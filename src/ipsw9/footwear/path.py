"""Heel-toe running contact path (synthetic "human subject" data) and its spline
parametrisation of section 2.5 (Figures 2.6, 2.7).

The path is the motion of the platform's contact frame relative to the fixed foot during one
ground contact of duration ``T`` (s), as contact poses ``(x, y, z, roll, pitch, yaw)`` in m and
rad (origin: the heel's first point of contact; sole along +x).  With ``s = t / T`` in [0, 1]
the documented model is

* heel and toe penetrations (m) of the platform into the sole, at ``x = 0`` and ``x = L_ht``:
  ``delta_h(s) = 0.06 s (1 - s)^2 - 0.05 s^3`` (heel loads, then lifts by 5 cm) and
  ``delta_t(s) = -0.04 (1 - s)^3 + 0.06 s^2 (1 - s)`` (toe starts 4 cm clear, loads, leaves);
* pitch ``beta = arcsin((delta_h - delta_t) / L_ht)`` and height
  ``z = (delta_h - x sin beta) / cos beta`` (plane through both penetration points);
* fore-aft shear ``x = -4 mm sin(2 pi s)`` (braking, then propulsion), lateral
  ``y = 2 mm sin^2(pi s)``, roll (eversion) ``alpha = 4 deg sin^2(pi s)``, yaw
  ``gamma = 1.5 deg (1 - cos(pi s)) / 2``.

All amplitudes are scaled by ``amplitude`` (the ``footwear.simulate`` config section gives
both parameters).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ipsw9.footwear.stewart import POSE

#: control points per pose variable (x, y, z, roll, pitch, yaw): 34 in all, as in section 2.5
DEFAULT_KNOTS = (6, 5, 7, 5, 6, 5)


def heel_toe_path(s: np.ndarray, *, heel_toe_length: float, amplitude: float) -> np.ndarray:
    """Contact poses ``(len(s), 6)`` (m, rad) of the documented heel-toe model above."""
    s = np.asarray(s, dtype=float)
    dh = amplitude * (0.06 * s * (1 - s) ** 2 - 0.05 * s**3)
    dt = amplitude * (-0.04 * (1 - s) ** 3 + 0.06 * s**2 * (1 - s))
    x = amplitude * -0.004 * np.sin(2 * np.pi * s)
    y = amplitude * 0.002 * np.sin(np.pi * s) ** 2
    pitch = np.arcsin(np.clip((dh - dt) / heel_toe_length, -1.0, 1.0))
    z = (dh - x * np.sin(pitch)) / np.cos(pitch)
    roll = amplitude * np.deg2rad(4.0) * np.sin(np.pi * s) ** 2
    yaw = amplitude * np.deg2rad(1.5) * (1 - np.cos(np.pi * s)) / 2
    return np.stack([x, y, z, roll, pitch, yaw], axis=1)


#: scale of each pose variable for the optimiser and for reporting: mm and degrees
UNIT_SCALE = np.array([1e-3, 1e-3, 1e-3, np.pi / 180, np.pi / 180, np.pi / 180])


def knot_times(counts: tuple[int, ...] = DEFAULT_KNOTS) -> list[np.ndarray]:
    """Knot positions ``s_k`` per variable: Chebyshev-Lobatto points (denser at heel strike and
    toe-off, where the z curve rises and falls sharply)."""
    return [0.5 * (1 - np.cos(np.pi * np.arange(m) / (m - 1))) for m in counts]


@dataclass
class SplinePath:
    """``Path = P(p_1, ..., p_34)`` of section 2.5: a cubic spline per pose variable through
    control values ``p`` at fixed knot times.

    Parameters are in mm (x, y, z) and degrees (angles) so that a unit step is comparable in
    every direction (the scale a gradient-free optimiser sees).
    """

    knots: list[np.ndarray]

    @classmethod
    def with_counts(cls, counts: tuple[int, ...] = DEFAULT_KNOTS) -> SplinePath:
        if len(counts) != 6 or min(counts) < 2:
            raise ValueError(f"need six knot counts >= 2, got {counts}")
        return cls(knot_times(counts))

    @property
    def n_params(self) -> int:
        return int(sum(len(k) for k in self.knots))

    def fit(self, s: np.ndarray, path: np.ndarray) -> np.ndarray:
        """Control values (scaled units) from a sampled path ``(len(s), 6)`` in SI units: the
        samples' own cubic interpolant read at the knots (increasing ``s`` covering [0, 1])."""
        s = np.asarray(s, dtype=float)
        if s.ndim != 1 or len(s) < 4 or np.any(np.diff(s) <= 0):
            raise ValueError("path samples need at least 4 strictly increasing times")
        fitted = CubicSpline(s, np.asarray(path, dtype=float), axis=0)
        return np.concatenate([fitted(k)[:, j] / UNIT_SCALE[j]
                               for j, k in enumerate(self.knots)])

    def split(self, params: np.ndarray) -> list[np.ndarray]:
        edges = np.cumsum([0] + [len(k) for k in self.knots])
        return [np.asarray(params)[edges[j]:edges[j + 1]] for j in range(6)]

    def evaluate(self, params: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Contact poses ``(len(s), 6)`` in SI units of the spline path (not-a-knot cubic
        splines; linear for a variable with two knots)."""
        cols = []
        for j, (k, p) in enumerate(zip(self.knots, self.split(params))):
            f = CubicSpline(k, p) if len(k) > 2 else (lambda t, k=k, p=p: np.interp(t, k, p))
            cols.append(np.asarray(f(s)) * UNIT_SCALE[j])
        return np.stack(cols, axis=1)

    def labels(self) -> list[str]:
        return [f"{POSE[j]}_{i}" for j, k in enumerate(self.knots) for i in range(len(k))]


def spline_locality(spline: SplinePath, params: np.ndarray, variable: int = 2,
                    moved: float = 3.0, points: int = 400) -> dict[str, float | int]:
    """How local a change of one control point is (Figure 2.7): move the middle control point
    of ``variable`` (0-5; default z) by ``moved`` scaled units (mm or degrees) and measure the
    change of the spline path over ``points`` times in [0, 1].

    Returns ``knot`` (the parameter's index in ``params``), ``moved``, ``max_change`` (scaled
    units), ``share_near`` -- the share of the change's squared 2-norm over the time grid that
    falls within the two knot intervals next to the moved point (one either side) -- and
    ``other_variables_change`` (max change of the other five variables; 0 for independent
    splines).
    """
    knots = spline.knots[variable]
    mid = len(knots) // 2
    index = int(sum(len(k) for k in spline.knots[:variable]) + mid)
    varied = np.asarray(params, dtype=float).copy()
    varied[index] += moved
    s = np.linspace(0.0, 1.0, points)
    d = (spline.evaluate(varied, s) - spline.evaluate(params, s)) / UNIT_SCALE
    lo, hi = knots[max(mid - 1, 0)], knots[min(mid + 1, len(knots) - 1)]
    near = (s >= lo) & (s <= hi)
    dz = d[:, variable]
    return {"variable": int(variable), "knot": index, "moved": float(moved),
            "max_change": float(np.abs(dz).max()),
            "share_near": float((dz[near] ** 2).sum() / (dz**2).sum()),
            "other_variables_change": float(np.abs(np.delete(d, variable, axis=1)).max())}
