"""Figures of chapter 2: 2.2-2.7, the section 2.4 checks and sweep, force control.

Each function takes what the compute steps wrote (their JSON documents and tables) and returns
a :class:`matplotlib.figure.Figure`; none refits a model.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ipsw9.footwear.elastic_block import CASES, CHAPTER_A, CHAPTER_COND, FORCES
from ipsw9.footwear.path import UNIT_SCALE, SplinePath
from ipsw9.footwear.stewart import POSE, StewartGeometry
from ipsw9.plotting import plt

__all__ = ["fig_2_2", "fig_2_3", "fig_2_4", "fig_2_5", "fig_2_6_2_7", "fig_convergence",
           "fig_force", "fig_sweep"]

UNITS = ["mm", "mm", "mm", "deg", "deg", "deg"]


def fig_2_3(st: pd.DataFrame, sj: dict, data: str) -> Figure:
    """Figure 2.3: waypoint motion, kinks, and the path from three origins."""
    fig, ax = plt.subplots(2, 3, figsize=(15, 6.5))
    c = st[st["origin"] == "central"]
    steps = sj["steps_per_segment"]
    wp = c.iloc[::steps]
    sel = c["s"] <= 4
    a = ax[0, 0]
    a.plot(c["t"][sel] * 1e3, c["z"][sel] * 1e3, "-", label="executed (legs linear)")
    a.plot(c["t"][sel] * 1e3, c["z_intended"][sel] * 1e3, "--", label="intended smooth path")
    w = wp[wp["s"] <= 4]
    a.plot(w["t"] * 1e3, w["z"] * 1e3, "ko", ms=4, label="waypoints")
    a.set(xlabel="time (ms)", ylabel="z (mm)", title="(a) portion of the path: z")
    a.legend(fontsize=7)
    a = ax[0, 1]
    for v in ("x", "y", "z"):
        a.plot(c["t"] * 1e3, (c[v] - c[f"{v}_intended"]) * 1e3, label=v)
    a.plot(wp["t"] * 1e3, 0 * wp["t"], "ko", ms=3)
    a.set(xlabel="time (ms)", ylabel="executed - intended (mm)",
          title=f"(a) kinks: tangent turns up to {sj['max_kink_deg']:.2g} deg at waypoints")
    a.legend(fontsize=7)
    for k, group in enumerate((POSE[:3], POSE[3:])):
        a = ax[1, k]
        sc = 1e6 if k == 0 else 180 / np.pi * 1e3
        for name, o in st.groupby("origin", sort=False):
            if name == "central":
                continue
            for v in group:
                a.plot(o["t"].to_numpy() * 1e3, (o[v].to_numpy() - c[v].to_numpy()) * sc,
                       label=f"{v}, origin ({o['origin_x'].iloc[0] * 100:.0f}, "
                             f"{o['origin_y'].iloc[0] * 100:.0f}) cm")
        a.set(xlabel="time (ms)",
              ylabel="difference from central origin " + ("(µm)" if k == 0 else "(mdeg)"))
        a.legend(fontsize=6, ncol=2)
    ax[1, 0].set_title(f"(b) three origins: max {sj['max_origin_difference_mm'] * 1e3:.2g} µm "
                       f"(chapter: < 2 µm)")
    ax[1, 1].set_title(f"(b) angles: max {sj['max_origin_difference_deg'] * 1e3:.2g} mdeg")
    dens = pd.DataFrame(sj["waypoint_density"])
    a = ax[0, 2]
    a.loglog(dens["waypoints"], dens["max_origin_difference_mm"] * 1e3, "o-",
             label="max position difference")
    a.axhline(2.0, color="r", ls="--", label="chapter: 2 µm")
    a.set(xlabel="waypoints in the contact phase", ylabel="µm",
          title="origin effect against waypoint density")
    a.legend(fontsize=7)
    a = ax[1, 2]
    for i in range(1, 7):
        a.plot(c["t"] * 1e3, (c[f"L{i}"] - c[f"L{i}"].iloc[0]) * 1e3, label=f"L{i}")
    a.plot(wp["t"] * 1e3, 0 * wp["t"], "ko", ms=3)
    a.set(xlabel="time (ms)", ylabel="leg length change (mm)",
          title="actuators: linear between waypoints")
    a.legend(fontsize=6, ncol=3)
    fig.suptitle(f"Figure 2.3 rebuilt: waypoint motion of a 6-6 Stewart platform ({data} path)")
    fig.tight_layout()
    return fig


def fig_2_2(sj: dict) -> Figure:
    """Figure 2.2: the joints of the platform and the three origins of its coordinates."""
    b, p = StewartGeometry(**sj["geometry"]).joints()
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.plot(*np.vstack([b, b[:1]])[:, :2].T, "s-", color="grey", label="base joints")
    ax.plot(*np.vstack([p, p[:1]])[:, :2].T, "o-", color="C0", label="platform joints")
    for i in range(6):
        ax.plot([b[i, 0], p[i, 0]], [b[i, 1], p[i, 1]], "k:", lw=0.7)
    for k, o in enumerate(sj["origins"]):
        ax.plot(o[0], o[1], "*", ms=12, label=f"origin {k}: ({o[0] * 100:.0f}, {o[1] * 100:.0f}) cm")
    ax.set_aspect("equal")
    ax.set(xlabel="x (m)", ylabel="y (m)",
           title="Figure 2.2: three origins of the platform coordinates")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return fig


def fig_2_4(el: dict) -> Figure:
    """Figure 2.4: the block's displacement in the three bottom cases, to scale."""
    f = el["figure_2_4_fields"]
    n = f["n"]
    x = np.linspace(0, 1, n + 1)
    X, Y = np.meshgrid(x, x)
    fig, ax = plt.subplots(1, 3, figsize=(11, 3.8))
    A = np.asarray(el["standard"]["A"])
    for k, name in enumerate(f["cases"]):
        u, v = np.asarray(f["u"][k]), np.asarray(f["v"][k])
        mag = np.hypot(u, v)
        Xd, Yd = X + u, Y + v
        ax[k].pcolormesh(Xd, Yd, mag, shading="gouraud", cmap="viridis")
        for j in range(0, n + 1, 2):
            ax[k].plot(Xd[j], Yd[j], "w-", lw=0.4)
            ax[k].plot(Xd[:, j], Yd[:, j], "w-", lw=0.4)
        ax[k].plot([0, 1], [1, 1], "k-", lw=3)
        ax[k].set_aspect("equal")
        ax[k].set(xlabel="x + u (block widths)", ylabel="y + v (block heights)")
        ax[k].set_title(f"{name}: F_y {A[0, k]:.3f}, F_x {A[1, k]:.3f}, M {A[2, k]:.3f}",
                        fontsize=8)
    fig.suptitle("Figure 2.4 rebuilt (model, no measured data): the block clamped on top "
                 "(black), three bottom cases;\ndisplacements to scale, colour |displacement|; "
                 "forces (2.5)-(2.7) in units of the Lamé constants")
    fig.tight_layout()
    return fig


def fig_2_5(el: dict) -> Figure:
    """Figure 2.5: two families of bottom conditions and their nearly equal forces."""
    f = el["figure_2_5"]
    s = np.asarray(f["s"])
    fig, ax = plt.subplots(3, 2, figsize=(9, 7), sharex=True)
    qn = ["c (shear)", "a (compression)", "b (ramp)"]
    for r in range(3):
        ax[r, 0].plot(s, np.asarray(f["q_base"])[:, r], label="set 1")
        ax[r, 0].plot(s, np.asarray(f["q_varied"])[:, r], label="set 2")
        ax[r, 0].set_ylabel(qn[r])
        ax[r, 1].plot(s, np.asarray(f["F_base"])[:, r], label="set 1")
        ax[r, 1].plot(s, np.asarray(f["F_varied"])[:, r], label="set 2")
        ax[r, 1].set_ylabel(FORCES[r])
    ax[0, 0].legend(fontsize=7)
    ax[0, 0].set_title("bottom conditions")
    ax[0, 1].set_title("top forces")
    ax[2, 0].set_xlabel("parametrisation")
    ax[2, 1].set_xlabel("parametrisation")
    fig.suptitle(f"Figure 2.5 rebuilt (elastic-block model): a "
                 f"{100 * f['relative_bc_change']:.0f}% change of the bottom condition moves the "
                 f"forces {100 * f['relative_force_change']:.1f}%")
    fig.tight_layout()
    return fig


def fig_2_6_2_7(path: pd.DataFrame, spline_doc: dict, data: str) -> Figure:
    """Figures 2.6/2.7: the path's x, y, z with the spline's control points, the spline
    interpolants and the path after one control point moved (``spline_doc``: the
    force-control step's ``spline`` section; nothing refitted here)."""
    t = path["t"].to_numpy()
    s = (t - t[0]) / (t[-1] - t[0])
    q = path[list(POSE)].to_numpy()
    sp = SplinePath([np.asarray(k) for k in spline_doc["knots"]])
    p = np.asarray(spline_doc["control_points"], dtype=float)
    loc = spline_doc["locality"]
    ss = np.linspace(0, 1, 400)
    ev = sp.evaluate(p, ss)
    parts = sp.split(p)
    varied = p.copy()
    varied[loc["knot"]] += loc["moved"]
    ev2 = sp.evaluate(varied, ss)
    fig, ax = plt.subplots(3, 2, figsize=(9, 7), sharex=True)
    for j in range(3):
        ax[j, 0].plot(s, q[:, j] / UNIT_SCALE[j], label="path")
        ax[j, 0].plot(sp.knots[j], parts[j], "o", mfc="none", label="control points")
        ax[j, 0].set_ylabel(f"{POSE[j]} ({UNITS[j]})")
        ax[j, 1].plot(ss, ev[:, j] / UNIT_SCALE[j], label="spline")
        ax[j, 1].plot(ss, ev2[:, j] / UNIT_SCALE[j], "--",
                      label=f"one point moved {loc['moved']:g} {UNITS[loc['variable']]}")
        ax[j, 1].plot(sp.knots[j], parts[j], "o", mfc="none")
    err = np.abs(sp.evaluate(p, s) - q).max(axis=0) / UNIT_SCALE
    ax[0, 0].set_title(f"Fig. 2.6: {sp.n_params} control points in all")
    ax[0, 1].set_title(f"Fig. 2.7: {100 * loc['share_near']:.0f}% of the change between the "
                       "neighbouring knots")
    ax[0, 0].legend(fontsize=7)
    ax[2, 1].legend(fontsize=7)
    ax[2, 0].set_xlabel("contact phase t/T")
    ax[2, 1].set_xlabel("contact phase t/T")
    fig.suptitle(f"Heel-toe contact ({data} path); spline reproduction error "
                 f"x {err[0]:.2f}, y {err[1]:.2f}, z {err[2]:.2f} mm; angles "
                 f"{err[3]:.2f}, {err[4]:.2f}, {err[5]:.2f} deg")
    fig.tight_layout()
    return fig


def fig_convergence(el: dict) -> Figure:
    """Section 2.4 checks: FD grid convergence, FD against FE, the chapter's A beside ours."""
    gc = el["grid_convergence"]
    ns = np.asarray(gc["n"])
    A = np.asarray(gc["A"])
    R = np.asarray(gc["richardson_A"])
    fe = el["finite_elements"]
    fig, ax = plt.subplots(1, 3, figsize=(12, 4))
    for r in range(3):
        for c in range(3):
            err = np.abs(A[:, r, c] - R[r, c])
            if np.abs(R[r, c]) > 1e-8:
                ax[0].loglog(1 / ns, err, "o-", ms=3,
                             label=f"{FORCES[r]}/{CASES[c]} p={gc['observed_order'][r][c]:.2f}")
    h = 1 / ns
    ax[0].loglog(h, 0.5 * h**2 / h[0] ** 2 * np.abs(A[0] - R).max(), "k:", label="slope 2")
    ax[0].set(xlabel="grid spacing h = 1/n", ylabel="|A(h) - Richardson|",
              title="FD grid convergence")
    ax[0].xaxis.set_minor_formatter(plt.NullFormatter())
    ax[0].legend(fontsize=5)
    nf = sorted(int(k) for k in fe)
    for r, c in ((0, 1), (1, 0), (2, 2)):
        ax[1].plot(ns, A[:, r, c], "o-", label=f"FD {FORCES[r]}/{CASES[c]}")
        ax[1].plot(nf, [fe[str(k)]["A"][r][c] for k in nf], "s--",
                   label=f"FE reactions {FORCES[r]}/{CASES[c]}")
        ax[1].axhline(R[r, c], color="grey", lw=0.6)
    ax[1].set_xscale("log")
    ax[1].set_xticks(ns, [str(k) for k in ns])
    ax[1].xaxis.set_minor_formatter(plt.NullFormatter())
    ax[1].set(xlabel="grid intervals n", ylabel="entry of A (units of the Lamé constants)",
              title="FD vs bilinear FE (grey: Richardson)")
    ax[1].legend(fontsize=5)
    x = np.arange(9)
    ax[2].bar(x - 0.2, CHAPTER_A.ravel(), 0.4, label=f"chapter (cond {CHAPTER_COND})")
    ax[2].bar(x + 0.2, R.ravel(), 0.4, label=f"this study (cond {gc['richardson_cond']:.1f})")
    ax[2].set_xticks(x, [f"{FORCES[r]}\n{CASES[c][:5]}" for r in range(3) for c in range(3)],
                     fontsize=6)
    ax[2].legend(fontsize=7)
    ax[2].set(ylabel="entry of A", title="A: chapter vs grid-converged")
    fe_fine = fe[str(nf[-1])]
    fig.suptitle(f"Section 2.4, (2.2)-(2.7), model only: cond(A) = "
                 f"{gc['cond'][0]:.1f} (FD, n = {ns[0]}), {gc['richardson_cond']:.1f} "
                 f"(Richardson), {fe_fine['cond']:.1f} (FE, n = {nf[-1]}); chapter 147.7 "
                 f"(its printed A gives {el['chapter']['cond_of_printed_A']:.1f}): not reproduced"
                 if abs(gc["richardson_cond"] / CHAPTER_COND - 1) >= 0.1 else
                 f"Section 2.4, (2.2)-(2.7), model only: cond(A) = "
                 f"{gc['richardson_cond']:.1f} (Richardson); chapter 147.7: reproduced",
                 fontsize=10)
    fig.tight_layout()
    return fig


def fig_sweep(sw: pd.DataFrame, el: dict) -> Figure:
    """cond(A) against Poisson's ratio and mu/lambda (the cond_sweep step)."""
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(sw["nu"], sw["cond"], "o-", ms=3, label="FD solve of (2.2)-(2.4)")
    ax[0].axhline(CHAPTER_COND, color="r", ls="--", label="chapter 147.7")
    nu0 = el["parameters"]["lam"] / (2 * (el["parameters"]["lam"] + el["parameters"]["mu"]))
    ax[0].axvline(nu0, color="k", lw=0.6, label=f"chapter's nu = {nu0:.3f}")
    ax[0].set(xlabel="Poisson's ratio nu (plane strain)", ylabel="cond(A)", yscale="log",
              title="conditioning against the unknown shoe material")
    ax[0].legend(fontsize=7)
    ok = np.isfinite(sw["mu_over_lam"]) & (sw["mu_over_lam"] > 0)
    ax[1].loglog(sw["mu_over_lam"][ok], sw["cond"][ok], "o-", ms=3)
    ax[1].axhline(CHAPTER_COND, color="r", ls="--")
    ax[1].set(xlabel="mu / lambda", ylabel="cond(A)", title="same, against mu/lambda")
    fig.suptitle(f"Section 2.4 extended (model only): cond(A) from {sw['cond'].min():.1f} to "
                 f"{sw['cond'].max():.1f} for nu in [{sw['nu'].min():.2f}, "
                 f"{sw['nu'].max():.2f}]; chapter 147.7", fontsize=10)
    fig.tight_layout()
    return fig


def fig_force(fc: pd.DataFrame, fj: dict, data: str) -> Figure:
    """Sections 2.2 and 2.5 on the simulated robot: forces, Jacobian, control, optimisers."""
    fig, axes = plt.subplots(2, 3, figsize=(15, 7))
    ax = axes[:, :2]
    sweep = pd.DataFrame(fj["friction_sweep"])
    a = axes[0, 2]
    a.plot(sweep["friction"], sweep["max_irreversibility_percent"], "o-")
    a.axhline(5.0, color="r", ls="--", label="chapter: up to 5%")
    a.set(xlabel="platform friction coefficient", ylabel="%",
          title="force change after 0.1 mm and back")
    a.legend(fontsize=7)
    a = axes[1, 2]
    a.semilogy(sweep["friction"], sweep["max_cond"], "o-", label="max cond of J (2.1)")
    nos = max(p["cond"] for p in fj["cases"]["no_slip"]["probes"])
    a.axhline(nos, color="k", ls=":", label="no slip")
    a.set(xlabel="platform friction coefficient", ylabel="cond",
          title="conditioning against the platform surface")
    a.legend(fontsize=7)
    sty = {"slip": "-", "no_slip": "--"}
    run = fc[fc["study"] == "run"]
    for case, g in run.groupby("case"):
        for q in ("F_x", "F_z"):
            v = g[g["quantity"] == q]
            ax[0, 0].plot(v["index"], v["value"], sty[str(case)], label=f"{q} {case}")
    ax[0, 0].set(xlabel="time step of the contact phase", ylabel="force on the foot (N)",
                 title="load cell along the movement path")
    ax[0, 0].legend(fontsize=7)
    pr = fc[(fc["study"] == "probe") & (fc["quantity"] == "singular_value")]
    labels = list(dict.fromkeys(pr["label"]))
    for case, g in pr.groupby("case"):
        for k, lab in enumerate(labels):
            v = g[g["label"] == lab]["value"].to_numpy() / 1e3
            ax[0, 1].semilogy(np.arange(6) + 0.08 * k, v, "o" + sty[str(case)], ms=3,
                              label=f"{case} {lab}")
    ax[0, 1].set(xlabel="singular value index", ylabel="N/mm",
                 title="singular values of the Jacobian (2.1)")
    ax[0, 1].legend(fontsize=5, ncol=2)
    nw = fc[fc["study"] == "newton"]
    for (case, lab), g in nw.groupby(["case", "label"]):
        ax[1, 0].semilogy(g["index"], g["value"], "o" + sty[str(case)], ms=3,
                          label=f"{case} {lab}")
    ax[1, 0].set(xlabel="Broyden iteration", ylabel="relative force residual",
                 title="closed-loop control to target forces")
    ax[1, 0].legend(fontsize=6)
    op = fc[fc["study"] == "optimiser"]
    for (case, lab), g in op.groupby(["case", "label"]):
        ax[1, 1].loglog(g["index"] + 1, g["value"], sty[str(case)], label=f"{lab} {case}")
    for lv in (0.05, 0.01):
        ax[1, 1].axhline(lv, color="grey", lw=0.5)
    ax[1, 1].set(xlabel="runs of the robot (function evaluations)",
                 ylabel="best relative force error", title="34-parameter path optimisation")
    ax[1, 1].legend(fontsize=7)
    nm = fj["cases"]["slip"]["optimisers"].get("nelder-mead", {}).get("runs_to", {}).get("0.05")
    irr = max(p["irreversibility_max_percent"] for p in fj["cases"]["slip"]["probes"])
    fig.suptitle(f"Sections 2.2 and 2.5 on a simulated robot ({data} path, model contact): "
                 f"0.1 mm and back changes forces up to {irr:.2g}% with slip (chapter: 5%);\n"
                 f"Nelder-Mead needs {nm if nm is not None else 'more than the allowed'} runs "
                 f"to 5% force error (chapter: 'hundreds')", fontsize=10)
    fig.tight_layout()
    return fig
