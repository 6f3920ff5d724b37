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

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline
from scipy.optimize import minimize

from ipsw9.footwear.path import UNIT_SCALE, SplinePath, spline_locality
from ipsw9.footwear.stewart import POSE, rotation

log = logging.getLogger(__name__)

FORCE = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")


def _moment(arm: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``sum_i arm_i x f_i`` for ``(P, 3)`` arrays as three dot products (np.cross plus a sum
    was a third of a contact step in the profile of benchmarks/footwear_contact.py)."""
    ax, ay, az = arm.T
    fx, fy, fz = f.T
    return np.array([ay @ fz - az @ fy, az @ fx - ax @ fz, ax @ fy - ay @ fx])


@dataclass(kw_only=True)
class SoleContact:
    """Brush model of the sole on the platform with Coulomb stick/slip (module docstring).

    Parameters
    ----------
    length, width : sole size (m); ``heel_offset`` is how far the sole extends behind the
        heel contact point.
    nx, ny : contact points along and across the sole (``footwear.force`` config).
    k_normal : total normal stiffness of the sole (N/m), shared equally by the points
        (``footwear.force`` config).
    shear_ratio : ``k_t / k_n`` (from the elastic block).
    friction : Coulomb coefficient ``mu_f``; ``inf`` means no slip.
    load_cell : load-cell centre in the foot frame (m).
    """

    length: float = 0.26
    width: float = 0.09
    heel_offset: float = 0.03
    nx: int
    ny: int
    k_normal: float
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

    def summary_frame(self) -> pd.DataFrame:
        """One row per singular value of the scaled Jacobian (N/m), with ``cond`` and the
        largest irreversibility (relative) of the six excursions."""
        irr = self.irreversibility()
        return pd.DataFrame({"singular_value": self.singular_values, "cond": self.cond,
                             "max_irreversibility": float(np.nanmax(np.nan_to_num(irr)))},
                            index=pd.RangeIndex(len(self.singular_values), name="k"))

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

    def summary_frame(self) -> pd.DataFrame:
        """One row per iterate: ``relative_residual`` (index ``iteration``)."""
        return pd.DataFrame({"relative_residual": self.rel_residual},
                            index=pd.RangeIndex(len(self.rel_residual), name="iteration"))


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


def _rows(study: str, case: str, label: str, quantity: str, values: np.ndarray) -> pd.DataFrame:
    v = np.atleast_1d(np.asarray(values, dtype=float)).ravel()
    return pd.DataFrame({"study": study, "case": case, "label": label,
                         "index": np.arange(len(v)), "quantity": quantity, "value": v})


def force_control_study(human: pd.DataFrame, *, shear_ratio: float, friction: float,
                        k_normal: float, nx: int, ny: int, samples: int,
                        probe_points: Sequence[float], probe_step_mm: float,
                        friction_sweep: Sequence[float], newton_offset: Sequence[float],
                        newton_tol: float, newton_max_iter: int, knots: Sequence[int],
                        start_sigma: float, max_runs: int, optimisers: Sequence[str],
                        error_levels: Sequence[float], seed: int
                        ) -> tuple[pd.DataFrame, dict[str, object]]:
    """Sections 2.2 and 2.5 on the simulated robot, with and without slip.

    ``human``: the movement path (``t`` and the six pose columns), resampled to ``samples``
    steps of the contact phase.  Per case (``slip`` at ``friction``; ``no_slip``): the load
    cell along the path; at each of ``probe_points`` the Jacobian (2.1) probed with
    ``probe_step_mm`` moves and its irreversibility, and Broyden / full Newton force control
    from a pose offset by ``newton_offset`` (mm, deg); the spline path of ``knots`` control
    points per variable fitted to the path and each of ``optimisers`` driving a seeded start
    (``start_sigma``) to the path's forces within ``max_runs`` runs.  Then the friction sweep
    (the chapter's resurfacing remedy) and the spline's locality (Figure 2.7).  The sole's
    ``k_t / k_n`` is ``shear_ratio`` (the elastic block's, section 2.4).

    Returns ``(table, doc)``: the long table of :data:`ipsw9.footwear.tables.FORCE_SCHEMA`
    and the JSON document of the step.
    """
    P = {"friction": friction, "k_normal": k_normal, "nx": nx, "ny": ny, "samples": samples,
         "probe_points": list(probe_points), "probe_step_mm": probe_step_mm,
         "friction_sweep": list(friction_sweep), "newton_offset": list(newton_offset),
         "newton_tol": newton_tol, "newton_max_iter": newton_max_iter, "knots": list(knots),
         "start_sigma": start_sigma, "max_runs": max_runs, "optimisers": list(optimisers),
         "error_levels": list(error_levels), "seed": seed}
    ratio = float(shear_ratio)
    t = human["t"].to_numpy()
    s = np.linspace(0.0, 1.0, int(P["samples"]))
    path = CubicSpline((t - t[0]) / (t[-1] - t[0]), human[list(POSE)].to_numpy(), axis=0)(s)
    spline = SplinePath.with_counts(tuple(P["knots"]))
    truth = spline.fit(s, path)
    rng = np.random.default_rng(P["seed"])
    p0 = truth + rng.normal(0.0, P["start_sigma"], truth.size)
    offset = np.asarray(P["newton_offset"], dtype=float) * UNIT_SCALE

    frames: list[pd.DataFrame] = []
    doc: dict[str, object] = {"shear_ratio_from_elastic_block": ratio, "parameters": P,
                              "n_params": spline.n_params,
                              "spline_reproduction_max_error": dict(zip(
                                  POSE, np.abs(spline.evaluate(truth, s) - path).max(axis=0)
                                  / UNIT_SCALE)),
                              "path_range": dict(zip(POSE, np.ptp(path, axis=0) / UNIT_SCALE)),
                              "cases": {}}
    for case, friction in (("slip", float(P["friction"])), ("no_slip", np.inf)):
        def model(friction: float = friction) -> SoleContact:
            return SoleContact(nx=P["nx"], ny=P["ny"], k_normal=P["k_normal"],
                               shear_ratio=ratio, friction=friction)

        m = model()
        F_ref = m.run(path)
        for j, f in enumerate(FORCE):
            frames.append(_rows("run", case, "human_path", f, F_ref[:, j]))
        res: dict[str, object] = {"friction": friction, "peak_F_z": float(F_ref[:, 2].max())}

        probes, newtons = [], []
        for frac in P["probe_points"]:
            k = round(frac * (len(s) - 1))
            label = f"s={frac:g}"
            m.reset()
            for q in path[: k + 1]:
                m.step(q)
            slipping = float(m.slipping.sum() / max(m.in_contact.sum(), 1))
            pr = probe_jacobian(m, path[k], P["probe_step_mm"] * 1e-3)
            irr = pr.irreversibility()
            frames += [_rows("probe", case, label, "singular_value", pr.singular_values),
                       _rows("probe", case, label, "irreversibility_max_by_variable",
                             np.nanmax(np.nan_to_num(irr, nan=0.0), axis=1))]
            probes.append({"s": frac, "cond": pr.cond, "slipping_fraction": slipping,
                           "singular_values_N_per_mm": pr.singular_values / 1e3,
                           "irreversibility_max_percent": float(np.nanmax(irr) * 100)})
            # Newton/Broyden: arrive at a perturbed pose along the path, drive to the forces
            # the human path gives there
            start = path[k] + offset
            rec: dict[str, object] = {"s": frac}
            for broyden in (True, False):
                m.reset()
                for q in path[:k]:
                    m.step(q)
                m.move(path[k - 1], start, 4)
                nr = newton_force_control(m, start, F_ref[k], tol=P["newton_tol"],
                                          max_iter=P["newton_max_iter"], broyden=broyden)
                if broyden:
                    frames.append(_rows("newton", case, label, "relative_residual",
                                        nr.rel_residual))
                    rec |= {"converged": nr.converged, "iterations": len(nr.rel_residual) - 1,
                            "moves": nr.moves,
                            "final_relative_residual": float(nr.rel_residual[-1]),
                            "pose_error_mm_deg": (nr.poses[-1] - path[k]) / UNIT_SCALE}
                else:
                    rec["full_newton"] = {"converged": nr.converged,
                                          "iterations": len(nr.rel_residual) - 1,
                                          "moves": nr.moves,
                                          "final_relative_residual": float(nr.rel_residual[-1])}
            newtons.append(rec)
        res["probes"], res["newton"] = probes, newtons

        m = model()
        target = m.run(spline.evaluate(truth, s))
        opt = {}
        for method in P["optimisers"]:
            counter = RunCounter(m, lambda q: spline.evaluate(q, s), target)
            optimise_path(counter, p0, method, int(P["max_runs"]), scale=P["start_sigma"])
            best = np.minimum.accumulate(np.asarray(counter.history))
            frames.append(_rows("optimiser", case, method, "best_relative_error", best))
            opt[method] = {"runs": len(counter.history), "start_error": counter.history[0],
                           "best_error": float(best[-1]),
                           "runs_to": {f"{lv:g}": counter.runs_to(lv)
                                       for lv in P["error_levels"]}}
            log.info("%s %s: %d runs, error %.3g -> %.3g, runs to levels %s", case, method,
                     len(counter.history), counter.history[0], best[-1],
                     opt[method]["runs_to"])
        res["optimisers"] = opt
        doc["cases"][case] = res  # type: ignore[index]

    # the chapter's remedy, a new platform surface: irreversibility and conditioning against
    # the friction coefficient, probed at the same path points
    sweep = []
    for mu_f in P["friction_sweep"]:
        m = SoleContact(nx=P["nx"], ny=P["ny"], k_normal=P["k_normal"], shear_ratio=ratio,
                        friction=float(mu_f))
        irr, conds, slips = [], [], []
        for frac in P["probe_points"]:
            k = round(frac * (len(s) - 1))
            m.reset()
            for q in path[: k + 1]:
                m.step(q)
            slips.append(float(m.slipping.sum() / max(m.in_contact.sum(), 1)))
            pr = probe_jacobian(m, path[k], P["probe_step_mm"] * 1e-3)
            irr.append(float(np.nanmax(pr.irreversibility()) * 100))
            conds.append(pr.cond)
        sweep.append({"friction": float(mu_f), "max_irreversibility_percent": max(irr),
                      "max_cond": max(conds), "mean_slipping_fraction": float(np.mean(slips))})
        for q_name, val in (("max_irreversibility_percent", max(irr)),
                            ("max_cond", max(conds)),
                            ("mean_slipping_fraction", float(np.mean(slips)))):
            frames.append(_rows("friction_sweep", "slip", f"mu={mu_f:g}", q_name,
                                np.array([val])))
    doc["friction_sweep"] = sweep
    log.info("friction sweep: %s", sweep)

    doc["spline"] = {"knots": [k.tolist() for k in spline.knots], "control_points": truth,
                     "locality": spline_locality(spline, truth)}
    return pd.concat(frames, ignore_index=True), doc
