"""The discrete block model (1.11) of a dinosaur tail, seen from above (gravity out of plane).

Geometry.  The tail, of length L and base radius R_0, is a chain of N rigid blocks of
lengths ``L_i`` and orientations ``phi_i``, the first hinged at the hip.  The hinges are the
joints of (1.10): block i and block i+1 are joined by a rotational spring of stiffness
``kappa_i = k_i I_i / l_i = E_i I_i / ((L_i + L_{i+1}) / 2)`` [N m / rad], and the hip joint
(index 0) has ``kappa_0 = E_0 I_0 / (L_1 / 2)`` so that a uniform chain is the staggered
finite-difference (method-of-lines) form of the beam (1.9) with F = 0, as section 1.5 notes.

Linearised dynamics.  With the hip fixed and small angles, block centres move laterally by
``y = T phi`` where ``T[k, i] = L_i`` for i < k and ``L_k / 2`` for i = k; kinetic and strain
energies give the generalised eigenproblem ``K v = omega^2 M v`` with

    M = T' diag(m) T + diag(J),   J_i = m_i L_i^2 / 12 + rho I_i L_i  (rigid block + (1.11e)),
    K = D' diag(kappa) D,         (D phi)_0 = phi_1,  (D phi)_j = phi_{j+1} - phi_j.

Nonlinear dynamics.  Lagrange's equations of the planar chain (the inextensible (1.11a-f)
with the constraint forces F_i, G_i eliminated) driven by a hip that yaws, ``theta_0(t)``,
through the hip spring and sways laterally, ``y_h(t)``:

    sum_j S_ij cos(phi_i - phi_j) phi_j'' + J_i phi_i'' + sum_j S_ij sin(phi_i - phi_j) phi_j'^2
        + (K phi)_i - kappa_0 theta_0 delta_i0 + c [(K phi')_i - kappa_0 theta_0' delta_i0]
        + w_i (cos(phi_i) y_h'' - sin(phi_i) x_h'') = 0,

``S = T' diag(m) T``, ``w = T' m``, and stiffness-proportional damping ``c = 2 zeta / omega_1``
(damping ratio zeta in the first mode).  Integrated with :func:`scipy.integrate.solve_ivp`.

Material model (section 1.5: "E_bone ~ 20 GPa, E_collagen ~ 1 GPa").  The bending stiffness
is carried by the vertebral column of radius ``column_fraction * R(s)``; along a joint
spacing a fraction ``joint_fraction`` is collagen and the rest bone, in series, so
``E_eff = 1 / (joint_fraction / E_collagen + (1 - joint_fraction) / E_bone)``.  Mass and
rotary inertia are those of the whole (flesh and bone) circular section of density rho.
The radius tapers linearly from R_0 to ``tip_fraction * R_0`` (a truncated cone).

Independent check.  :func:`fe_beam_modes` solves the continuous Euler-Bernoulli (or Rayleigh,
with rotary inertia) cantilever with cubic Hermite finite elements and Gauss quadrature of the
same EI(s), rho A(s); it shares nothing with the block discretisation.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy import integrate, linalg, optimize, stats

__all__ = [
    "CANTILEVER_BETA",
    "BlockTail",
    "DriveResult",
    "G",
    "HipDrive",
    "TaperedTail",
    "block_modes",
    "cantilever_beta",
    "chain_energy",
    "fe_beam_modes",
    "leg_pendulum_frequency",
    "linear_tip_response",
    "simulate_driven",
    "synchrony_requirements",
    "synchrony_sweep",
    "synchrony_tests",
    "taxon_modes",
]

G = 9.80665  # m / s^2

log = logging.getLogger(__name__)
#: First roots of cos(beta) cosh(beta) = -1 (uniform clamped-free beam), as usually tabulated.
CANTILEVER_BETA = (1.87510, 4.69409, 7.85476)


def cantilever_beta(n_modes: int) -> np.ndarray:
    """Roots beta_n of ``cos(beta) cosh(beta) + 1 = 0``; omega_n = beta_n^2 sqrt(EI/(rho A L^4))."""
    f = lambda b: np.cos(b) * np.cosh(b) + 1.0  # noqa: E731
    # root n lies within (n - 1/2) pi +- pi/2 and approaches (n - 1/2) pi
    return np.array([optimize.brentq(f, (k + 0.5) * np.pi - 1.4, (k + 0.5) * np.pi + 1.4,
                                     xtol=1e-14) for k in range(n_modes)])


def leg_pendulum_frequency(leg_length: np.ndarray, g: float = G) -> np.ndarray:
    """Frequency [Hz] of the leg as a simple pendulum, ``sqrt(g / L_leg) / (2 pi)`` (§1.2)."""
    return np.sqrt(g / np.asarray(leg_length, dtype=float)) / (2 * np.pi)


# --------------------------------------------------------------------------- block model


@dataclass(frozen=True)
class BlockTail:
    """A chain of N rigid blocks; arrays of shape (..., N) so many tails can be stacked.

    length : L_i [m]; mass : m_i [kg]; inertia : J_i about the block centre [kg m^2];
    stiffness : kappa_i [N m / rad], index 0 the hip joint, index i the joint between blocks
    i and i+1 (0-based i-1 and i).
    """

    length: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    stiffness: np.ndarray

    @property
    def n_blocks(self) -> int:
        return int(np.shape(self.length)[-1])

    def lever(self) -> np.ndarray:
        """T (..., N, N): lateral position of block centres per unit angle, ``y = T phi``."""
        n = self.n_blocks
        pattern = np.tril(np.ones((n, n)), -1) + 0.5 * np.eye(n)
        return pattern * np.asarray(self.length)[..., None, :]

    def mass_matrix(self) -> np.ndarray:
        """M (..., N, N) of the linearised kinetic energy (kg m^2)."""
        t = self.lever()
        m = np.einsum("...ki,...k,...kj->...ij", t, self.mass, t)
        idx = np.arange(self.n_blocks)
        m[..., idx, idx] += self.inertia
        return m

    def difference(self) -> np.ndarray:
        """D (N, N): hip angle and relative joint angles from block angles."""
        n = self.n_blocks
        return np.eye(n) - np.eye(n, k=-1)

    def stiffness_matrix(self) -> np.ndarray:
        """K (..., N, N) of the joint strain energy (N m)."""
        d = self.difference()
        return np.einsum("ai,...a,aj->...ij", d, self.stiffness, d)

    def tip_lever(self) -> np.ndarray:
        """(..., N): lateral tip displacement per unit block angle (full block lengths)."""
        return np.asarray(self.length, dtype=float)


def block_modes(tail: BlockTail, n_modes: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Natural angular frequencies and mode shapes of the linearised block model (1.11).

    Solves ``K v = omega^2 M v`` with LAPACK's subset solver (only the ``n_modes`` lowest
    pairs).  Stacked tails (..., N) are solved one after another: measured in
    ``benchmarks/dinosaurs_speed.py``, this is 2-9x faster than numpy's batched full
    ``eigh`` of the Cholesky-reduced stack, which must compute all N pairs of every tail.

    Returns
    -------
    omega : (..., n_modes) rad/s, ascending.
    shapes : (..., N, n_modes) lateral displacement of the block centres, scaled so the
        largest magnitude is 1 and the last block moves positively.
    """
    k, m = tail.stiffness_matrix(), tail.mass_matrix()
    lead, n = k.shape[:-2], k.shape[-1]
    k2, m2 = k.reshape(-1, n, n), m.reshape(-1, n, n)
    w2 = np.empty((k2.shape[0], n_modes))
    v = np.empty((k2.shape[0], n, n_modes))
    for i in range(k2.shape[0]):
        w2[i], v[i] = linalg.eigh(k2[i], m2[i], subset_by_index=(0, n_modes - 1),
                                  check_finite=False)
    w2, v = w2.reshape(*lead, n_modes), v.reshape(*lead, n, n_modes)
    y = tail.lever() @ v
    scale = np.take_along_axis(y, np.abs(y).argmax(-2)[..., None, :], axis=-2)
    y = y / np.abs(scale) * np.sign(y[..., -1:, :] + (y[..., -1:, :] == 0))
    return np.sqrt(np.clip(w2, 0.0, None)), y


@dataclass(frozen=True)
class TaperedTail:
    """A truncated-cone tail of the material model of the module docstring.

    length, base_radius : L [m] and R_0 [m]; scalars or (T,) arrays for T tails at once.
    tip_fraction : R(L) / R_0 (1 gives a uniform beam).
    density : rho of the whole section [kg/m^3].
    e_bone, e_collagen : Young's moduli [Pa]; joint_fraction : collagen share of the spacing.
    column_fraction : radius of the load-bearing vertebral column / R(s).
    rotary_inertia : include rho I of the section (the (1.11e) term; the Rayleigh beam).

    The material has no defaults here: its values are the ``dinosaurs.tail`` config section's
    (schema defaults), see :func:`tail_material`.
    """

    length: np.ndarray | float
    base_radius: np.ndarray | float
    tip_fraction: float
    density: float
    e_bone: float
    e_collagen: float
    joint_fraction: float
    column_fraction: float
    rotary_inertia: bool

    @property
    def e_effective(self) -> float:
        """Series modulus of bone and collagen along the column [Pa]."""
        return 1.0 / (self.joint_fraction / self.e_collagen
                      + (1 - self.joint_fraction) / self.e_bone)

    def radius(self, s: np.ndarray) -> np.ndarray:
        """R at arc length s [m].  For stacked tails (T,) the leading axis of s is the tail."""
        s = np.asarray(s, dtype=float)
        L = np.asarray(self.length, dtype=float)
        r0 = np.asarray(self.base_radius, dtype=float)
        if L.ndim:
            shape = L.shape + (1,) * (s.ndim - L.ndim)
            L, r0 = L.reshape(shape), r0.reshape(shape)
        return r0 * (1.0 - (1.0 - self.tip_fraction) * s / L)

    def bending_stiffness(self, s: np.ndarray) -> np.ndarray:
        """EI(s) [N m^2] of the vertebral column."""
        return self.e_effective * np.pi * (self.column_fraction * self.radius(s)) ** 4 / 4

    def mass_per_length(self, s: np.ndarray) -> np.ndarray:
        """rho A(s) [kg/m]."""
        return self.density * np.pi * self.radius(s) ** 2

    def rotary_inertia_per_length(self, s: np.ndarray) -> np.ndarray:
        """rho I(s) [kg m] of the whole section (0 when ``rotary_inertia`` is False)."""
        return float(self.rotary_inertia) * self.density * np.pi * self.radius(s) ** 4 / 4

    def blocks(self, n_blocks: int) -> BlockTail:
        """The N-block model: equal blocks; masses and rotary inertia by 3-point Gauss over
        each block, joint springs ``kappa = EI(s_joint) / spacing`` (the (1.10) form)."""
        scalar = np.ndim(self.length) == 0
        L = np.atleast_1d(np.asarray(self.length, dtype=float))
        tails = self if not scalar else TaperedTail(**{**self.__dict__, "length": L,
                                                       "base_radius": np.atleast_1d(
                                                           self.base_radius)})
        h = L / n_blocks                                                   # (T,)
        gx, gw = np.polynomial.legendre.leggauss(3)
        frac = (np.arange(n_blocks)[:, None] + (gx[None, :] + 1) / 2) / n_blocks  # (N, 3)
        s = L[:, None, None] * frac                                        # (T, N, 3)
        mass = (tails.mass_per_length(s) @ gw) * h[:, None] / 2
        rot = (tails.rotary_inertia_per_length(s) @ gw) * h[:, None] / 2
        length = np.repeat(h[:, None], n_blocks, axis=1)
        spacing = length.copy()
        spacing[:, 0] = length[:, 0] / 2  # hip to the centre of block 1
        s_joint = L[:, None] * np.arange(n_blocks) / n_blocks
        stiff = tails.bending_stiffness(s_joint) / spacing
        out = [length, mass, mass * length**2 / 12 + rot, stiff]
        if scalar:
            out = [a[0] for a in out]
        return BlockTail(*out)


def fe_beam_modes(tail: TaperedTail, n_elements: int = 100, n_modes: int = 3
                  ) -> np.ndarray:
    """Angular frequencies [rad/s] of the continuous clamped-free beam (1.9) with F = 0.

    Cubic Hermite elements (deflection and slope at each node), element matrices by 4-point
    Gauss quadrature of EI(s), rho A(s) and (Rayleigh) rho I(s); single tail only.
    """
    L = float(tail.length)
    h = L / n_elements
    gx, gw = np.polynomial.legendre.leggauss(4)
    xi = (gx + 1) / 2
    w = gw / 2 * h
    # shape functions (4, q) and derivatives in s
    n0 = np.array([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3),
                   3 * xi**2 - 2 * xi**3, h * (-(xi**2) + xi**3)])
    n1 = np.array([(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2,
                   (6 * xi - 6 * xi**2) / h, -2 * xi + 3 * xi**2])
    n2 = np.array([(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2,
                   (-2 + 6 * xi) / h])
    s = (np.arange(n_elements)[:, None] + xi[None, :]) * h  # (E, q)
    ei = tail.bending_stiffness(s) * w
    ra = tail.mass_per_length(s) * w
    ri = tail.rotary_inertia_per_length(s) * w
    ke = np.einsum("eq,aq,bq->eab", ei, n2, n2)
    me = np.einsum("eq,aq,bq->eab", ra, n0, n0) + np.einsum("eq,aq,bq->eab", ri, n1, n1)
    ndof = 2 * (n_elements + 1)
    dofs = 2 * np.arange(n_elements)[:, None] + np.arange(4)[None, :]
    kg, mg = np.zeros((ndof, ndof)), np.zeros((ndof, ndof))
    rows, cols = dofs[:, :, None], dofs[:, None, :]
    np.add.at(kg, (np.broadcast_to(rows, ke.shape), np.broadcast_to(cols, ke.shape)), ke)
    np.add.at(mg, (np.broadcast_to(rows, me.shape), np.broadcast_to(cols, me.shape)), me)
    free = slice(2, None)  # clamped at the hip: deflection and slope zero
    w2 = linalg.eigh(kg[free, free], mg[free, free], eigvals_only=True,
                     subset_by_index=(0, n_modes - 1))
    return np.sqrt(w2)


# ----------------------------------------------------------------------- driven dynamics


@dataclass(frozen=True)
class HipDrive:
    """Periodic hip motion: yaw ``theta_0 = yaw_amplitude sin(2 pi f t)`` [rad] of the hip
    spring's anchor and lateral sway ``y_h = sway_amplitude sin(2 pi f t)`` [m]."""

    frequency_hz: float
    yaw_amplitude: float = 0.1
    sway_amplitude: float = 0.0


@dataclass(frozen=True)
class DriveResult:
    """Time series of a driven simulation: t (T,) s, phi and dphi (T, N) rad and rad/s,
    tip_y (T,) m, hip_y (T,) m, hip_yaw (T,) rad; ``solver`` the solve_ivp message and
    ``nfev`` its count of right-hand-side evaluations."""

    t: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray
    tip_y: np.ndarray
    hip_y: np.ndarray
    hip_yaw: np.ndarray
    nfev: int
    solver: str

    def summary_frame(self) -> pd.DataFrame:
        """One row: ``samples, t_end_s, max_tip_y_m, max_abs_phi_rad, nfev, solver``."""
        return pd.DataFrame({"samples": [self.t.size], "t_end_s": [float(self.t[-1])],
                             "max_tip_y_m": [float(np.abs(self.tip_y).max())],
                             "max_abs_phi_rad": [float(np.abs(self.phi).max())],
                             "nfev": [self.nfev], "solver": [self.solver]})

    def steady_amplitude(self, periods: float, frequency_hz: float) -> float:
        """Half peak-to-peak tip displacement over the last ``periods`` drive periods [m]."""
        keep = self.t >= self.t[-1] - periods / frequency_hz
        tip = self.tip_y[keep]
        return float((tip.max() - tip.min()) / 2)


def _rayleigh_coefficient(tail: BlockTail, damping_ratio: float) -> float:
    omega1 = block_modes(tail, 1)[0][0]
    return 2.0 * damping_ratio / omega1


def simulate_driven(tail: BlockTail, drive: HipDrive, *, damping_ratio: float,
                    n_periods: float = 8.0, samples_per_period: int = 40,
                    phi0: np.ndarray | None = None, rtol: float = 1e-7, atol: float = 1e-10,
                    method: str = "BDF") -> DriveResult:
    """Integrate the nonlinear block chain (module docstring) under the hip ``drive``.

    Parameters
    ----------
    tail : a single :class:`BlockTail` (arrays of shape (N,)).
    drive : hip yaw/sway; a zero-amplitude drive with ``phi0`` gives free vibration.
    damping_ratio : zeta of the first mode (stiffness-proportional damping), 0 for none.
    n_periods, samples_per_period : span and output sampling, in drive periods.
    phi0 : initial block angles (N,) [rad], default straight; velocities start at zero.
    method : solve_ivp method.  The damped chain is stiff (stiffness-proportional damping
        over-damps the high modes): BDF was the fastest of LSODA, BDF, Radau, RK45 and DOP853
        in ``benchmarks/dinosaurs_speed.py`` at stride frequencies well below the first mode
        (explicit methods took 6-14x longer); driven near resonance, with large motion,
        DOP853 is competitive.
    """
    n = tail.n_blocks
    t_lever = tail.lever()
    s_mat = t_lever.T @ (tail.mass[:, None] * t_lever)
    w = t_lever.T @ tail.mass
    k = tail.stiffness_matrix()
    k0 = float(tail.stiffness[0])
    jd = np.asarray(tail.inertia, dtype=float)
    c = _rayleigh_coefficient(tail, damping_ratio) if damping_ratio > 0 else 0.0
    om = 2 * np.pi * drive.frequency_hz

    def rhs(t: float, z: np.ndarray) -> np.ndarray:
        phi, dphi = z[:n], z[n:]
        cs = np.cos(phi)
        diff = phi[:, None] - phi[None, :]
        mass = s_mat * np.cos(diff)
        sin_d = np.sin(diff)
        mass[np.diag_indices(n)] += jd
        th, dth = drive.yaw_amplitude * np.sin(om * t), drive.yaw_amplitude * om * np.cos(om * t)
        ddy = -drive.sway_amplitude * om**2 * np.sin(om * t)
        force = -(s_mat * sin_d) @ (dphi**2) - k @ phi - c * (k @ dphi) - w * cs * ddy
        force[0] += k0 * (th + c * dth)
        return np.concatenate([dphi, np.linalg.solve(mass, force)])

    period = 1.0 / drive.frequency_hz
    t_eval = np.linspace(0.0, n_periods * period, int(n_periods * samples_per_period) + 1)
    z0 = np.concatenate([np.zeros(n) if phi0 is None else np.asarray(phi0, float), np.zeros(n)])
    sol = integrate.solve_ivp(rhs, (0.0, t_eval[-1]), z0, method=method, t_eval=t_eval,
                              rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    phi = sol.y[:n].T
    hip_y = drive.sway_amplitude * np.sin(om * sol.t)
    tip_y = hip_y + np.sin(phi) @ tail.tip_lever()
    return DriveResult(t=sol.t, phi=phi, dphi=sol.y[n:].T, tip_y=tip_y, hip_y=hip_y,
                       hip_yaw=drive.yaw_amplitude * np.sin(om * sol.t), nfev=int(sol.nfev),
                       solver=str(sol.message))


def chain_energy(tail: BlockTail, phi: np.ndarray, dphi: np.ndarray) -> np.ndarray:
    """Mechanical energy [J] of the undriven chain for states (T, N): kinetic + strain."""
    t_lever = tail.lever()
    s_mat = t_lever.T @ (tail.mass[:, None] * t_lever)
    cos_d = np.cos(phi[:, :, None] - phi[:, None, :])
    kin = 0.5 * (np.einsum("ti,ij,tij,tj->t", dphi, s_mat, cos_d, dphi)
                 + np.einsum("ti,i,ti->t", dphi, tail.inertia, dphi))
    pot = 0.5 * np.einsum("ti,ij,tj->t", phi, tail.stiffness_matrix(), phi)
    return kin + pot


def linear_tip_response(tail: BlockTail, drive: HipDrive, damping_ratio: float) -> complex:
    """Complex steady tip displacement [m] of the linearised chain under ``drive``.

    Solves ``(K - omega^2 M + i omega c K) Phi = kappa_0 (1 + i omega c) Theta e_0
    + omega^2 Y w`` and returns ``Y + tip_lever . Phi`` (phasor of sin(omega t)).
    """
    om = 2 * np.pi * drive.frequency_hz
    k, m = tail.stiffness_matrix(), tail.mass_matrix()
    c = _rayleigh_coefficient(tail, damping_ratio) if damping_ratio > 0 else 0.0
    t_lever = tail.lever()
    w = t_lever.T @ tail.mass
    rhs = om**2 * drive.sway_amplitude * w.astype(complex)
    rhs[0] += tail.stiffness[0] * (1 + 1j * om * c) * drive.yaw_amplitude
    phi = np.linalg.solve(k - om**2 * m + 1j * om * c * k, rhs)
    return complex(drive.sway_amplitude + tail.tip_lever() @ phi)


# ---------------------------------------------------------------------- taxa and synchrony


def taxon_modes(table: pd.DataFrame, template: TaperedTail, *, n_blocks: int,
                n_modes: int, g: float = G) -> tuple[pd.DataFrame, np.ndarray]:
    """Tail natural frequencies of every taxon against its leg-pendulum frequency.

    Each tail is the truncated cone of ``template``'s material with the taxon's
    ``tail_length_m`` and ``tail_radius_m`` (base radius); all taxa are solved at once.

    Returns
    -------
    (long table ``taxon, group, mode, frequency_hz, leg_frequency_hz, ratio`` with
     ratio = f_tail / f_leg, mode shapes (T, N, n_modes) at the block centres)
    """
    tails = replace(template, length=table["tail_length_m"].to_numpy(dtype=float),
                    base_radius=table["tail_radius_m"].to_numpy(dtype=float))
    omega, shapes = block_modes(tails.blocks(n_blocks), n_modes)
    f_tail = omega / (2 * np.pi)                                    # (T, n_modes)
    f_leg = leg_pendulum_frequency(table["leg_length_m"].to_numpy(dtype=float), g)
    n_t = len(table)
    out = pd.DataFrame({
        "taxon": np.repeat(table["taxon"].astype(object).to_numpy(), n_modes),
        "group": np.repeat(table["group"].astype(object).to_numpy(), n_modes),
        "mode": np.tile(np.arange(1, n_modes + 1), n_t),
        "frequency_hz": f_tail.ravel(),
        "leg_frequency_hz": np.repeat(f_leg, n_modes),
    })
    out["ratio"] = out["frequency_hz"] / out["leg_frequency_hz"]
    return out, shapes


def synchrony_tests(modes: pd.DataFrame, *, band: float, alpha: float = 0.05
                    ) -> pd.DataFrame:
    """Per group: geometric mean of f_tail,1 / f_leg with a t interval, the share of taxa with
    some tail mode within ``band`` (relative) of the leg frequency, and a Welch t test of
    log ratio between the first two groups (row group ``all``).

    Returns a frame ``group, statistic, estimate, ci_low, ci_high, p_value, n``.
    """
    first = modes[modes["mode"] == 1]
    near = (np.abs(np.log(modes["ratio"])) <= np.log1p(band)).groupby(
        [modes["group"], modes["taxon"]]).any().groupby(level=0).mean()
    rows, logs = [], {}
    for grp, sub in first.groupby("group", sort=True):
        lr = np.log(sub["ratio"].to_numpy())
        logs[grp] = lr
        n = lr.size
        se = lr.std(ddof=1) / np.sqrt(n) if n > 1 else np.nan
        t = stats.t.ppf(1 - alpha / 2, max(n - 1, 1))
        rows.append({"group": grp, "statistic": "geomean_ratio_mode1",
                     "estimate": float(np.exp(lr.mean())),
                     "ci_low": float(np.exp(lr.mean() - t * se)),
                     "ci_high": float(np.exp(lr.mean() + t * se)), "p_value": np.nan, "n": n})
        rows.append({"group": grp, "statistic": f"share_with_mode_within_{band:g}",
                     "estimate": float(near.get(grp, np.nan)), "ci_low": np.nan,
                     "ci_high": np.nan, "p_value": np.nan, "n": n})
        # one-sample t test of synchrony: log(f_tail,1 / f_leg) = 0
        p = stats.ttest_1samp(lr, 0.0).pvalue if n > 1 else np.nan
        rows.append({"group": grp, "statistic": "t_test_ratio_mode1_eq_1",
                     "estimate": float(lr.mean()), "ci_low": np.nan, "ci_high": np.nan,
                     "p_value": float(p), "n": n})
    if len(logs) >= 2:
        (g1, a), (g2, b) = list(logs.items())[:2]
        res = stats.ttest_ind(a, b, equal_var=False)
        rows.append({"group": "all", "statistic": f"welch_log_ratio_{g1}_vs_{g2}",
                     "estimate": float(np.exp(a.mean() - b.mean())), "ci_low": np.nan,
                     "ci_high": np.nan, "p_value": float(res.pvalue), "n": a.size + b.size})
    return pd.DataFrame(rows)


def synchrony_requirements(modes: pd.DataFrame, template: TaperedTail) -> pd.DataFrame:
    """What the tail would need for its first mode to beat with the legs (ratio 1).

    Bending stiffness enters only through ``EI = E_eff pi (c R)^4 / 4`` while mass and rotary
    inertia do not depend on the column fraction c, so every frequency scales exactly as
    ``c^2`` and as ``sqrt(E_eff)``.  For a group whose geometric-mean ratio is r the
    synchronous tail needs ``c / sqrt(r)`` or ``E_eff / r^2``.

    Returns rows ``group, statistic, estimate`` (statistics ``column_fraction_for_synchrony``
    and ``e_effective_pa_for_synchrony``), shaped like :func:`synchrony_tests`.
    """
    first = modes[modes["mode"] == 1]
    geo = np.exp(np.log(first["ratio"]).groupby(first["group"]).mean())
    n = first.groupby("group").size()
    rows = []
    for grp, r in geo.items():
        for stat, value in (("column_fraction_for_synchrony", template.column_fraction
                             / np.sqrt(r)),
                            ("e_effective_pa_for_synchrony", template.e_effective / r**2)):
            rows.append({"group": grp, "statistic": stat, "estimate": float(value),
                         "ci_low": np.nan, "ci_high": np.nan, "p_value": np.nan,
                         "n": int(n[grp])})
    return pd.DataFrame(rows)


# ------------------------------------------------------------- hip boundary and bone sweep


def synchrony_sweep(table: pd.DataFrame, template: TaperedTail, hip_factors: list[float],
                    column_fractions: list[float], *, n_blocks: int, band: float,
                    g: float = G) -> pd.DataFrame:
    """Tail / leg frequency ratio over the hip boundary condition and the bone-column fraction.

    Section 1.3.1 leaves the base condition open ("clamped, hinged, or simply supported").  The
    block model's hip spring ``kappa_0`` is scaled by each ``hip_factor``: 1 is the default
    (clamped-like: ``E I_0 / (L_1 / 2)``), 0 a hinge.  A hinged chain seen from above has a
    rigid rotation of zero frequency, so for ``hip_factor == 0`` the tail's frequency is that
    of its second mode (the first flexible one); any positive spring keeps the lowest mode.  ``column_fraction``
    replaces ``template.column_fraction``.

    Returns
    -------
    one row per (group, hip_factor, column_fraction): ``geomean_ratio`` (geometric mean over
    the group's taxa of f_tail / f_leg), ``n`` taxa and ``asynchronous`` -- True when the ratio
    lies outside ``[1 / (1 + band), 1 + band]``, i.e. the tail does not beat with the legs.
    """
    f_leg = leg_pendulum_frequency(table["leg_length_m"].to_numpy(dtype=float), g)
    groups = table["group"].astype(str).to_numpy()
    rows = []
    for c in column_fractions:
        tails = replace(template, length=table["tail_length_m"].to_numpy(dtype=float),
                        base_radius=table["tail_radius_m"].to_numpy(dtype=float),
                        column_fraction=float(c))
        base = tails.blocks(n_blocks)
        for h in hip_factors:
            stiff = base.stiffness.copy()
            stiff[..., 0] *= h
            omega, _ = block_modes(replace(base, stiffness=stiff), 2)
            f_tail = omega[:, 1 if h == 0 else 0] / (2 * np.pi)
            lr = np.log(f_tail / f_leg)
            for grp in np.unique(groups):
                r = float(np.exp(lr[groups == grp].mean()))
                rows.append({"group": grp, "hip_factor": float(h), "column_fraction": float(c),
                             "geomean_ratio": r, "n": int((groups == grp).sum()),
                             "asynchronous": bool(abs(np.log(r)) > np.log1p(band))})
    return pd.DataFrame(rows)


# ------------------------------------------------------------- the chapter's computations


def tail_material(p: Mapping[str, object]) -> TaperedTail:
    """The unit tail (L = R_0 = 1) of the ``tail`` config section's material keys.

    Keys (schema ``dinosaurs.tail``): ``tip_fraction, density_kg_m3, e_bone_pa,
    e_collagen_pa, joint_fraction, column_fraction, rotary_inertia``.
    """
    return TaperedTail(
        length=1.0, base_radius=1.0, tip_fraction=float(p["tip_fraction"]),
        density=float(p["density_kg_m3"]), e_bone=float(p["e_bone_pa"]),
        e_collagen=float(p["e_collagen_pa"]), joint_fraction=float(p["joint_fraction"]),
        column_fraction=float(p["column_fraction"]), rotary_inertia=bool(p["rotary_inertia"]))


def convergence_table(template: TaperedTail, ns: Sequence[int], *, n_modes: int,
                      fe_elements: int) -> pd.DataFrame:
    """Block-model frequencies against two references, per block count in ``ns``.

    ``uniform``: a uniform Euler-Bernoulli cantilever (no rotary inertia), reference
    ``beta_n^2`` of ``cos(b) cosh(b) = -1``; ``tapered``: ``template``'s material on a slender
    tapered tail (R_0 / L = 0.05) against the Hermite finite-element beam of
    :func:`fe_beam_modes` with ``fe_elements`` elements.  Frequencies are made dimensionless
    by ``sqrt(EI_0 / (rho A_0))`` (L = 1).

    Returns ``case, n_blocks, mode, block_value, reference_value, reference,
    relative_error``.
    """
    rows = []
    beta2 = cantilever_beta(n_modes) ** 2
    # frequencies in units of sqrt(EI_0 / rho A_0) do not depend on the material
    uniform = replace(template, length=1.0, base_radius=1.0, tip_fraction=1.0,
                      rotary_inertia=False)
    scale = np.sqrt(uniform.bending_stiffness(0.0) / uniform.mass_per_length(0.0))
    tapered = replace(template, length=1.0, base_radius=0.05)
    fe = fe_beam_modes(tapered, fe_elements, n_modes)
    fe_scale = np.sqrt(tapered.bending_stiffness(0.0) / tapered.mass_per_length(0.0))
    for n in ns:
        om_u = block_modes(uniform.blocks(int(n)), n_modes)[0] / scale
        om_t = block_modes(tapered.blocks(int(n)), n_modes)[0] / fe_scale
        for k in range(n_modes):
            rows.append({"case": "uniform", "n_blocks": int(n), "mode": k + 1,
                         "block_value": om_u[k], "reference_value": beta2[k],
                         "reference": "beta_n^2, cos(b)cosh(b) = -1"})
            rows.append({"case": "tapered", "n_blocks": int(n), "mode": k + 1,
                         "block_value": om_t[k], "reference_value": fe[k] / fe_scale,
                         "reference": f"Hermite FE beam, {fe_elements} elements"})
    out = pd.DataFrame(rows)
    out["relative_error"] = out["block_value"] / out["reference_value"] - 1
    return out


def representative_taxa(table: pd.DataFrame) -> list[object]:
    """Index labels of one taxon per group: leg length nearest the group's median (log)."""
    reps = []
    for _, sub in table.groupby("group", sort=True):
        leg = sub["leg_length_m"].to_numpy(dtype=float)
        reps.append(sub.index[np.argmin(np.abs(np.log(leg / np.median(leg))))])
    return reps


def mode_shape_table(table: pd.DataFrame, shapes: np.ndarray, reps: Sequence[object]
                     ) -> pd.DataFrame:
    """Long table of the mode shapes (T, N, n_modes) of :func:`taxon_modes` for the taxa
    ``reps`` (index labels of ``table``): ``taxon, group, mode, s_over_length, deflection``
    at the block centres."""
    n_blocks, n_modes = shapes.shape[1:]
    s_centres = (np.arange(n_blocks) + 0.5) / n_blocks
    return pd.concat([pd.DataFrame({"taxon": table.loc[i, "taxon"], "group": table.loc[i, "group"],
                                    "mode": k + 1, "s_over_length": s_centres,
                                    "deflection": shapes[table.index.get_loc(i), :, k]})
                      for i in reps for k in range(n_modes)], ignore_index=True)


def drive_cases(table: pd.DataFrame, template: TaperedTail, reps: Sequence[object], *,
                sim_blocks: int, damping_ratio: float, n_strides: float,
                resonant_periods: float, yaw_amplitude_rad: float,
                resonant_yaw_amplitude_rad: float) -> pd.DataFrame:
    """The hip-driven tail of each representative taxon in four cases (nonlinear, solve_ivp).

    ``stride_small`` / ``stride_large``: driven at the leg-pendulum (stride) frequency with
    yaw 1e-3 rad (which traces the linear response, transient included) and
    ``yaw_amplitude_rad`` over ``n_strides`` periods (BDF); ``resonant_small`` /
    ``resonant_large``: at the tail's own first frequency with 1e-4 rad and
    ``resonant_yaw_amplitude_rad`` over ``resonant_periods`` (DOP853: see
    :func:`simulate_driven`), where the linear theory fails.  Each tail has ``sim_blocks``
    blocks of ``template``'s material and the taxon's length and base radius.

    Returns ``taxon, group, case, drive_hz, t_s, t_over_period, hip_yaw_rad, tip_y_m,
    tip_y_linear_m`` (the last: the linear steady state of :func:`linear_tip_response`).
    """
    sims = []
    for i in reps:
        row = table.loc[i]
        tail = replace(template, length=float(row["tail_length_m"]),
                       base_radius=float(row["tail_radius_m"])).blocks(sim_blocks)
        f_leg = float(leg_pendulum_frequency(row["leg_length_m"]))
        f_tail = float(block_modes(tail, 1)[0][0] / (2 * np.pi))
        cases = (("stride_small", f_leg, 1e-3, "BDF", n_strides),
                 ("stride_large", f_leg, yaw_amplitude_rad, "BDF", n_strides),
                 ("resonant_small", f_tail, 1e-4, "DOP853", resonant_periods),
                 ("resonant_large", f_tail, resonant_yaw_amplitude_rad, "DOP853",
                  resonant_periods))
        for label, f_drive, amp, method, periods in cases:
            drive = HipDrive(frequency_hz=f_drive, yaw_amplitude=amp)
            res = simulate_driven(tail, drive, damping_ratio=damping_ratio, method=method,
                                  n_periods=periods)
            lin = linear_tip_response(tail, drive, damping_ratio)
            om = 2 * np.pi * f_drive
            sims.append(pd.DataFrame({
                "taxon": row["taxon"], "group": row["group"], "case": label,
                "drive_hz": f_drive, "t_s": res.t, "t_over_period": res.t * f_drive,
                "hip_yaw_rad": res.hip_yaw, "tip_y_m": res.tip_y,
                "tip_y_linear_m": np.imag(lin * np.exp(1j * om * res.t)),
            }))
            log.info("%s (%s) %s: driven at %.3g Hz, yaw %.3g rad: steady tip amplitude %.4g m "
                     "(linear %.4g m), %d RHS evaluations", row["taxon"], row["group"], label,
                     f_drive, amp, res.steady_amplitude(1, f_drive), abs(lin), res.nfev)
    return pd.concat(sims, ignore_index=True)


def mode_nodes(shapes: pd.DataFrame, rel_tol: float = 1e-6) -> pd.DataFrame:
    """Interior nodes (sign changes along the tail) of each mode shape of
    :func:`mode_shape_table`: ``taxon, group, mode, nodes``.  Deflections below ``rel_tol``
    of the shape's largest are skipped (a node that falls on a block centre counts once).

    A clamped-free Euler-Bernoulli beam -- tapered or not, a Sturm-Liouville problem -- has
    exactly ``k - 1`` interior nodes in its k-th mode; so does a discrete chain of positive
    masses and springs (a Jacobi-matrix oscillation property).
    """
    rows = []
    for (taxon, group, mode), part in shapes.groupby(["taxon", "group", "mode"], sort=True):
        d = part.sort_values("s_over_length")["deflection"].to_numpy()
        d = d[np.abs(d) > rel_tol * np.abs(d).max()]
        rows.append({"taxon": taxon, "group": group, "mode": int(mode),
                     "nodes": int(np.sum(np.sign(d[1:]) != np.sign(d[:-1])))})
    return pd.DataFrame(rows)
