"""Where a simulated AFTS run spends its time, and what vectorising over sole points buys.

1. pyinstrument profile of 30 runs of the contact model (the function evaluations of the
   section 2.5 path optimisation), printed.
2. Side by side in one run: SoleContact.run (numpy over sole points) against a plain Python
   loop over points computing the same stick/slip update; outputs checked equal.
3. Batched forward kinematics of the Stewart platform (one Newton over all poses) against one
   Newton solve per pose.
Usage: python benchmarks/footwear_contact.py
"""

from __future__ import annotations

import time

import numpy as np

from ipsw9.footwear.force_control import SoleContact, _moment
from ipsw9.footwear.path import heel_toe_path
from ipsw9.footwear.stewart import StewartGeometry, StewartPlatform, rotation

# the heel-toe model's parameters (those of the default config)
PATH = {"heel_toe_length": 0.2, "amplitude": 1.0}

#: the platform of the default config (footwear.stewart.geometry)
GEOM = StewartGeometry(base_radius=0.40, platform_radius=0.25, base_half_angle_deg=12.0,
                       platform_half_angle_deg=8.0, neutral_height=0.55)
#: the sole of the default config (footwear.force)
SOLE = {"nx": 10, "ny": 4, "k_normal": 2.0e5}


def loop_run(m: SoleContact, path: np.ndarray) -> np.ndarray:
    """Reference: the same model, one sole point at a time."""
    P = len(m.points)
    touch = [False] * P
    anchor = [np.zeros(2) for _ in range(P)]
    out = []
    lc = np.asarray(m.load_cell)
    for q in path:
        R = rotation(q[3:])
        F = np.zeros(3)
        M = np.zeros(3)
        for i in range(P):
            loc = R.T @ (m.points[i] - q[:3])
            gap = -loc[2]
            xi = loc[:2]
            if gap <= 0:
                touch[i], anchor[i] = False, xi.copy()
                continue
            if not touch[i]:
                anchor[i] = xi.copy()
            touch[i] = True
            N = m.k_n * gap
            ft = m.k_t * (anchor[i] - xi)
            mag = np.linalg.norm(ft)
            if mag > m.friction * N:
                ft *= m.friction * N / mag
                anchor[i] = xi + ft / m.k_t
            f = R @ np.array([ft[0], ft[1], N])
            F += f
            M += np.cross(m.points[i] - lc, f)
        out.append(np.concatenate([F, M]))
    return np.array(out)


def timed(f, *a, repeat: int = 3) -> tuple[float, object]:
    best, res = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = f(*a)
        best = min(best, time.perf_counter() - t0)
    return best, res


def main() -> None:
    s = np.linspace(0, 1, 41)
    path = heel_toe_path(s, **PATH)
    m = SoleContact(**SOLE, friction=0.3)
    try:
        from pyinstrument import Profiler

        prof = Profiler(interval=0.0005)
        prof.start()
        for _ in range(30):
            m.run(path)
        prof.stop()
        print(prof.output_text(unicode=False, color=False, show_all=False)[:2500])
    except ImportError:  # pragma: no cover - optional benchmark dependency
        print("pyinstrument not installed; skipping the profile")

    print(f"{'sole points':>11} {'numpy run s':>11} {'loop run s':>10} {'loop/numpy':>10} "
          f"{'max|dF| N':>9}")
    for nx, ny in ((10, 4), (20, 8), (40, 12)):
        mm = SoleContact(nx=nx, ny=ny, k_normal=SOLE["k_normal"], friction=0.3)
        tv, Fv = timed(mm.run, path)
        tl, Fl = timed(loop_run, mm, path, repeat=1)
        print(f"{nx * ny:11d} {tv:11.4f} {tl:10.4f} {tl / tv:10.1f} "
              f"{np.abs(np.asarray(Fv) - np.asarray(Fl)).max():9.1e}")

    rng = np.random.default_rng(0)
    arm, f = rng.normal(size=(40, 3)), rng.normal(size=(40, 3))
    reps = 20000
    t0 = time.perf_counter()
    for _ in range(reps):
        a = np.cross(arm, f).sum(axis=0)
    tc = time.perf_counter() - t0
    t0 = time.perf_counter()
    for _ in range(reps):
        b = _moment(arm, f)
    td = time.perf_counter() - t0
    print(f"moment of 40 point forces: np.cross+sum {tc / reps * 1e6:.1f} us, dot products "
          f"{td / reps * 1e6:.1f} us, ratio {tc / td:.1f}, max diff {np.abs(a - b).max():.1e}")

    sp = StewartPlatform(GEOM, origin=(0.05, 0.0))
    q = np.repeat(heel_toe_path(np.linspace(0, 1, 400), **PATH), 1, axis=0)
    c = sp.centre_pose(q)
    L = sp.inverse_kinematics(c)
    tb, qb = timed(sp.forward_kinematics, L)
    tp, qp = timed(lambda: np.array([sp.forward_kinematics(x) for x in L]), repeat=1)
    print(f"forward kinematics of {len(q)} poses: batched {tb:.4f} s, per pose {tp:.4f} s, "
          f"ratio {tp / tb:.1f}, max |dq| {np.abs(np.asarray(qb) - np.asarray(qp)).max():.1e}")


if __name__ == "__main__":
    main()
