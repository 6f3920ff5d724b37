"""Force control of the AFTS (sections 2.2 and 2.5) on a simulated shoe/platform contact.

Contact model (:class:`SoleContact`): the sole is a grid of contact points rigidly attached to
the fixed prosthetic foot (coordinates in the foot frame, m; origin at the heel's first contact
point, sole along +x).  The platform surface is the plane of the contact pose
``q = (x, y, z, roll, pitch, yaw)`` (see :mod:`ipsw9.footwear.stewart`): it passes through
``d = (x, y, z)`` with normal ``n = R e_z``.  Each point carries a normal spring
``N_i = k_n max(n . (d - s_i), 0)`` and a tangential spring ``k_t g_i`` to an anchor on the
platform where the point stuck, with Coulomb's law ``|k_t g_i| <= mu_f N_i``: when the trial
tangential force exceeds it the point slips and its anchor is dragged (return mapping), and when
the point leaves contact its anchor is released.  So the forces depend on the path, not only the
pose.  The ratio ``k_t / k_n`` is the elastic block's shear-to-compression stiffness of section
2.4 (``K_xx / K_yy`` of :func:`ipsw9.footwear.elastic_block.reciprocity_matrix`), i.e. the
shoe's sole is a layer of that block's material.  ``mu_f = inf`` is the no-slip case.

The load cell reports ``(F_x, F_y, F_z, M_x, M_y, M_z)`` on the foot (N, N m) about its centre.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize

from ipsw9.footwear.stewart import rotation

FORCE = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")


def _moment(arm: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``sum_i arm_i x f_i`` for ``(P, 3)`` arrays as three dot products (np.cross plus a sum
    was a third of a contact step in the profile of benchmarks/footwear_contact.py)."""
    ax, ay, az = arm.T
    fx, fy, fz = f.T
    return np.array([ay @ fz - az @ fy, az @ fx - ax @ fz, ax @ fy - ay @ fx])


@dataclass
class SoleContact:
    """Brush model of the sole on the platform with Coulomb stick/slip (module docstring).

    Parameters
    ----------
    length, width : sole size (m); ``heel_offset`` is how far the sole extends behind the
        heel contact point.
    nx, ny : contact points along and across the sole.
    k_normal : total normal stiffness of the sole (N/m), shared equally by the points.
    shear_ratio : ``k_t / k_n`` (from the elastic block).
    friction : Coulomb coefficient ``mu_f``; ``inf`` means no slip.
    load_cell : load-cell centre in the foot frame (m).
    """

    length: float = 0.26
    width: float = 0.09
    heel_offset: float = 0.03
    nx: int = 10
    ny: int = 4
    k_normal: float = 2.0e5
    shear_ratio: float = 0.215
    friction: float = 0.6
    load_cell: tuple[float, float, float] = (0.10, 0.0, 0.12)
    points: np.ndarray = field(init=False, repr=False)
    in_contact: np.ndarray = field(init=False, repr=False)
    slipping: np.ndarray = field(init=False, repr=False)
    anchor: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.k_normal <= 0 or self.shear_ratio <= 0 or self.friction < 0:
            raise ValueError("k_normal and shear_ratio must be > 0 and friction >= 0")
        xs = np.linspace(-self.heel_offset, self.length - self.heel_offset, self.nx)
        ys = np.linspace(-self.width / 2, self.width / 2, self.ny)
        X, Y = np.meshgrid(xs, ys)
        self.points = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], axis=1)  # (P, 3)
        self._arm = self.points - np.asarray(self.load_cell, dtype=float)
        self.reset()

    @property
    def k_n(self) -> float:
        return self.k_normal / len(self.points)

    @property
    def k_t(self) -> float:
        return self.shear_ratio * self.k_n

    @property
    def lever(self) -> float:
        """Reference length (m) that turns rotations into displacements: half the sole."""
        return self.length / 2

    def reset(self) -> None:
        """Lift the platform off: every point out of contact, anchors released."""
        self.in_contact = np.zeros(len(self.points), dtype=bool)
        self.anchor = np.zeros((len(self.points), 2))
        self.slipping = np.zeros(len(self.points), dtype=bool)

    def get_state(self) -> tuple[np.ndarray, np.ndarray]:
        return self.in_contact.copy(), self.anchor.copy()

    def set_state(self, state: tuple[np.ndarray, np.ndarray]) -> None:
        self.in_contact, self.anchor = state[0].copy(), state[1].copy()

    def step(self, pose: np.ndarray) -> np.ndarray:
        """Move the platform to ``pose (6,)`` (quasi-statically) and read the load cell ``(6,)``."""
        pose = np.asarray(pose, dtype=float)
        R = rotation(pose[3:])
        rel = self.points - pose[:3]                  # s_i - d
        local = rel @ R                               # R^T (s_i - d): platform coordinates
        gap = -local[:, 2]                            # penetration n . (d - s_i)
        N = self.k_n * np.maximum(gap, 0.0)
        touching = gap > 0
        xi = local[:, :2]
        # New contacts stick where they land; lost contacts release their anchor.
        fresh = touching & ~self.in_contact
        self.anchor[fresh] = xi[fresh]
        g = self.anchor - xi
        ft = self.k_t * g
        mag = np.linalg.norm(ft, axis=1)
        limit = self.friction * N if np.isfinite(self.friction) else np.full_like(N, np.inf)
        slip = touching & (mag > limit)
        self.slipping = slip
        if slip.any():
            scale = np.where(slip, limit / np.where(mag > 0, mag, 1.0), 1.0)
            ft = ft * scale[:, None]
            self.anchor[slip] = xi[slip] + ft[slip] / self.k_t
        ft[~touching] = 0.0
        self.in_contact = touching
        self.anchor[~touching] = xi[~touching]
        f_world = np.column_stack([ft, N]) @ R.T      # R f_local per point
        return np.concatenate([f_world.sum(axis=0), _moment(self._arm, f_world)])

    def move(self, start: np.ndarray, end: np.ndarray, substeps: int = 1) -> np.ndarray:
        """Move linearly in pose from ``start`` to ``end`` in ``substeps`` steps; final reading."""
        F = np.zeros(6)
        for w in np.arange(1, substeps + 1) / substeps:
            F = self.step((1 - w) * np.asarray(start) + w * np.asarray(end))
        return F

    def run(self, path: np.ndarray) -> np.ndarray:
        """One full AFTS run: reset, execute ``path (T, 6)``, return load-cell readings ``(T, 6)``."""
        self.reset()
        return np.array([self.step(q) for q in np.asarray(path, dtype=float)])


def scaled(model: SoleContact) -> tuple[np.ndarray, np.ndarray]:
    """Row and column scales that make forces/moments and displacements/rotations commensurate:
    moments divided by, and rotations multiplied by, ``model.lever``."""
    L = model.lever
    return np.array([1, 1, 1, 1 / L, 1 / L, 1 / L]), np.array([1, 1, 1, 1 / L, 1 / L, 1 / L])


@dataclass
class JacobianProbe:
    """Finite-difference Jacobian (2.1) measured as the chapter did, with its side effects.

    ``J[i, j] = (F_i(q + dq_j e_j) - F_i(q)) / dq_j`` (N/m, N/rad, N m/m, N m/rad);
    ``returned[j]`` is the load-cell reading after stepping variable ``j`` back, so
    ``returned[j] - F0`` is the irreversibility of that excursion.
    """

    F0: np.ndarray          # (6,)
    J: np.ndarray           # (6, 6)
    returned: np.ndarray    # (6, 6) readings after each return, row j for variable j
    singular_values: np.ndarray  # (6,) of the scaled Jacobian, N/m
    cond: float

    def irreversibility(self, floor: float = 0.05) -> np.ndarray:
        """``|F_back - F0| / |F0|`` per excursion and component, ``(6, 6)``; components smaller
        than ``floor`` times their group's norm (forces or moments) are not rated (NaN)."""
        F0 = self.F0
        group = np.array([np.linalg.norm(F0[:3])] * 3 + [np.linalg.norm(F0[3:])] * 3)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.abs(self.returned - F0) / np.abs(F0)
        return np.where(np.abs(F0) >= floor * group, rel, np.nan)


def probe_jacobian(model: SoleContact, pose: np.ndarray, step: float = 1e-4) -> JacobianProbe:
    """Increment each pose variable by ``step`` (m; rotations by ``step / lever`` rad), read the
    load cell, step back, read again (section 2.2).  The model's state evolves as on the robot."""
    pose = np.asarray(pose, dtype=float)
    F0 = model.step(pose)
    dq = np.where(np.arange(6) < 3, step, step / model.lever)
    J = np.zeros((6, 6))
    back = np.zeros((6, 6))
    for j in range(6):  # six physical excursions, one after the other (path-dependent)
        q = pose.copy()
        q[j] += dq[j]
        J[:, j] = (model.step(q) - F0) / dq[j]
        back[j] = model.step(pose)
    r, c = scaled(model)
    s = np.linalg.svd(r[:, None] * J * c[None, :], compute_uv=False)
    return JacobianProbe(F0, J, back, s, float(s[0] / s[-1]) if s[-1] > 0 else np.inf)


@dataclass
class NewtonResult:
    """Closed-loop force control at one path point: iterates and residuals."""

    poses: np.ndarray          # (k+1, 6)
    rel_residual: np.ndarray   # (k+1,) ||F_target - F|| / ||F_target|| (moments / lever)
    moves: int                 # platform moves used (probes included)
    converged: bool


def newton_force_control(model: SoleContact, pose0: np.ndarray, target: np.ndarray, *,
                         tol: float = 1e-3, max_iter: int = 30, step: float = 1e-4,
                         broyden: bool = True, max_move: float = 2e-3,
                         substeps: int = 4) -> NewtonResult:
    """Drive the load cell to ``target (6,)`` from ``pose0`` (section 2.2).

    The Jacobian (2.1) is probed once at ``pose0``; each iterate solves ``J dq = F_target - F``
    (least squares, so a singular ``J`` still gives a step), the step is limited to
    ``max_move`` (m; rotations ``max_move / lever``), the platform moves there in ``substeps``
    and the reading updates ``J`` by Broyden's rank-one formula (``broyden=False``: re-probe ``J``
    each iteration, six more excursions).
    """
    rs, _ = scaled(model)
    tnorm = np.linalg.norm(rs * target)
    probe = probe_jacobian(model, pose0, step)
    moves = 13
    J, q, F = probe.J.copy(), np.asarray(pose0, dtype=float).copy(), model.step(pose0)
    cap = np.where(np.arange(6) < 3, max_move, max_move / model.lever)
    poses, res = [q.copy()], [np.linalg.norm(rs * (target - F)) / tnorm]
    for _ in range(max_iter):
        if res[-1] < tol:
            break
        dq = np.linalg.lstsq(rs[:, None] * J, rs * (target - F), rcond=1e-8)[0]
        dq *= min(1.0, float(np.min(cap / np.maximum(np.abs(dq), 1e-300))))
        Fn = model.move(q, q + dq, substeps)
        moves += substeps
        if broyden:
            J += np.outer((Fn - F) - J @ dq, dq) / (dq @ dq)
        q, F = q + dq, Fn
        if not broyden:
            J = probe_jacobian(model, q, step).J
            F = model.step(q)
            moves += 13
        poses.append(q.copy())
        res.append(np.linalg.norm(rs * (target - F)) / tnorm)
    return NewtonResult(np.array(poses), np.array(res), moves, bool(res[-1] < tol))


@dataclass
class RunCounter:
    """Objective ``||F_target - F(P)||_2 / ||F_target||_2`` over a whole run, counting runs.

    Moments are divided by ``model.lever`` so all six channels are in N.
    """

    model: SoleContact
    path_of: Callable[[np.ndarray], np.ndarray]
    target: np.ndarray                    # (T, 6)
    history: list[float] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._rs = scaled(self.model)[0]
        self._tn = float(np.linalg.norm(self.target * self._rs))

    def __call__(self, params: np.ndarray) -> float:
        F = self.model.run(self.path_of(params))
        e = float(np.linalg.norm((F - self.target) * self._rs) / self._tn)
        self.history.append(e)
        return e

    def runs_to(self, level: float) -> int | None:
        """Runs (function evaluations) until the best error first fell to ``level``."""
        best = np.minimum.accumulate(np.asarray(self.history))
        hit = np.flatnonzero(best <= level)
        return int(hit[0]) + 1 if hit.size else None


def optimise_path(counter: RunCounter, p0: np.ndarray, method: str, max_runs: int,
                  scale: float = 1.0) -> np.ndarray:
    """Minimise ``counter`` from ``p0`` by a gradient-free method; return the best parameters.

    ``method``: ``"nelder-mead"`` (adaptive polytope, initial simplex of size ``scale`` in the
    scaled units) or ``"powell"`` (conjugate directions, unit line searches).
    """
    p0 = np.asarray(p0, dtype=float)
    if method == "nelder-mead":
        simplex = np.vstack([p0, p0 + scale * np.eye(len(p0))])
        res = minimize(counter, p0, method="Nelder-Mead",
                       options={"maxfev": max_runs, "initial_simplex": simplex,
                                "adaptive": True, "xatol": 1e-6, "fatol": 1e-8})
    elif method == "powell":
        res = minimize(counter, p0, method="Powell",
                       options={"maxfev": max_runs, "xtol": 1e-6, "ftol": 1e-8,
                                "direc": scale * np.eye(len(p0))})
    else:
        raise ValueError(f"unknown method {method!r} (use 'nelder-mead' or 'powell')")
    return np.asarray(res.x)
