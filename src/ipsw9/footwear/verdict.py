"""What of chapter 2 reproduced: each claim beside the measured number, with the rule used."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from ipsw9.footwear.elastic_block import CHAPTER_A, CHAPTER_COND, cond2
from ipsw9.overview import table_page


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(np.asarray(a) - b) / np.linalg.norm(b))


def verdicts(elastic: dict[str, Any], stewart: dict[str, Any],
             force: dict[str, Any]) -> list[dict[str, Any]]:
    """One record per claim: ``claim``, ``chapter``, ``measured``, ``rule``, ``status``
    (``reproduced`` / ``partly`` / ``not reproduced``), from the chapter's JSON outputs."""
    out: list[dict[str, Any]] = []

    def add(claim: str, chapter: str, measured: str, rule: str, status: str) -> None:
        out.append({"claim": claim, "chapter": chapter, "measured": measured, "rule": rule,
                    "status": status})

    A = np.asarray(elastic["grid_convergence"]["richardson_A"])
    d = min(_rel(A, CHAPTER_A), _rel(-A, CHAPTER_A))   # the sign is a convention
    add("force-response matrix A (2.4)", "printed 3x3 A",
        f"grid-converged A differs by {100 * d:.0f}% (rel. Frobenius, best sign)", "within 10%",
        "reproduced" if d < 0.1 else "not reproduced")
    best = elastic["readings"]["closest_A"][0]
    add("a reading of 2.4 that gives the printed A", f"{elastic['readings']['count']} readings",
        f"closest: {best['rel_distance'] * 100:.0f}% off ({best['side']} sides, "
        f"{best['lame']} Lamé, sign {best['sign']:+.0f})", "within 10%",
        "reproduced" if best["rel_distance"] < 0.1 else "not reproduced")
    c = cond2(A)
    add("cond(A) (2.4)", f"{CHAPTER_COND}", f"{c:.1f}", "within 10%",
        "reproduced" if abs(c / CHAPTER_COND - 1) < 0.1 else "not reproduced")
    add("forces insensitive to the bottom condition", "cond(A) large",
        f"cond {c:.1f}; Fig. 2.5 direction changes forces "
        f"{100 * elastic['figure_2_5']['relative_force_change']:.1f}% for a "
        f"{100 * elastic['figure_2_5']['relative_bc_change']:.0f}% change",
        "cond > 10 and force change < 1/5 of BC change",
        "partly" if c > 10 and elastic["figure_2_5"]["relative_force_change"]
        < 0.2 * elastic["figure_2_5"]["relative_bc_change"] else "not reproduced")
    md = stewart["max_origin_difference_mm"]
    dens = [r for r in stewart.get("waypoint_density", [])
            if r["max_origin_difference_mm"] < 0.002]
    below = min((r["waypoints"] for r in dens), default=None)
    extra = (f"; below 0.002 mm from {below} waypoints" if below is not None
             else "; above 0.002 mm at every density tried")
    add("paths from three origins differ little (2.3)", "< 0.002 mm",
        f"{md:.2g} mm at {stewart['waypoints']} waypoints{extra}", "< 0.002 mm",
        "reproduced" if md < 0.002 else ("partly" if below is not None else "not reproduced"))
    k = stewart["max_kink_deg"]
    add("kinks at waypoints (Fig. 2.3)", "visible kinks", f"tangent turns up to {k:.2g} deg",
        "> 0.1 deg", "reproduced" if k > 0.1 else "not reproduced")
    cases = force["cases"]
    irr = max(p["irreversibility_max_percent"] for p in cases["slip"]["probes"])
    irr0 = max(p["irreversibility_max_percent"] for p in cases["no_slip"]["probes"])
    add("0.1 mm moves and back change forces (2.2)", "up to 5%",
        f"{irr:.2g}% with slip, {irr0:.2g}% without", "0.5% to 20% with slip, ~0 without",
        "reproduced" if 0.5 <= irr <= 20 and irr0 < 1e-6 else
        ("partly" if irr > irr0 else "not reproduced"))
    cs = [p["cond"] for p in cases["slip"]["probes"]]
    cn = [p["cond"] for p in cases["no_slip"]["probes"]]
    worse = sum(a > b for a, b in zip(cs, cn))
    add("Jacobian (2.1) singular because of slip", "singular",
        f"cond {min(cs):.0f}-{max(cs):.0f} with slip vs {min(cn):.0f}-{max(cn):.0f} without",
        "cond > 1e6 (singular) / larger with slip (trend)",
        "reproduced" if max(cs) > 1e6 else ("partly" if worse > len(cs) / 2
                                            else "not reproduced"))
    nm = cases["slip"]["optimisers"].get("nelder-mead")
    if nm is not None:
        r = nm["runs_to"].get("0.05")
        add("runs to fit a 34-parameter path (2.5)", "possibly hundreds",
            f"Nelder-Mead: {r if r is not None else '>' + str(nm['runs'])} runs to 5% error",
            "100 to 1000 runs", "reproduced" if r is not None and 100 <= r <= 1000
            else "not reproduced")
    return out


def verdict_page(v: list[dict[str, Any]]) -> str:
    """The verdict table of :func:`verdicts` as a self-contained HTML page (report entry
    ``fig_2_verdict.html``): claim, the chapter's value, this pipeline's, rule, verdict."""
    table = pd.DataFrame(v, columns=["claim", "chapter", "measured", "rule", "status"]).rename(
        columns={"measured": "this pipeline", "status": "verdict"})
    return table_page(table, "Chapter 2: what reproduced and what did not",
                      note="Each claim of the chapter beside the number this pipeline measured "
                           "and the rule used to call it reproduced, partly reproduced or not "
                           "reproduced.")
