"""The verdict table is computed from the outputs: planted inputs give the expected calls."""

from __future__ import annotations

import numpy as np

from ipsw9.footwear.elastic_block import CHAPTER_A
from ipsw9.footwear.verdict import verdicts


def _inputs(A: np.ndarray, origin_mm: float, irr: float, runs: int | None):
    el = {"grid_convergence": {"richardson_A": A},
          "readings": {"count": 1, "closest_A": [{"rel_distance": 0.0, "side": "standard",
                                                   "lame": "printed", "sign": 1.0}]},
          "figure_2_5": {"relative_force_change": 0.01, "relative_bc_change": 0.5}}
    st = {"max_origin_difference_mm": origin_mm, "max_origin_difference_deg": 0.0,
          "waypoints": 11, "max_kink_deg": 5.0,
          "waypoint_density": [{"waypoints": 41, "max_origin_difference_mm": 0.001}]}
    probe = {"irreversibility_max_percent": irr, "cond": 2e6}
    fc = {"cases": {"slip": {"probes": [probe], "optimisers": {
        "nelder-mead": {"runs": 2000, "runs_to": {"0.05": runs}}}},
        "no_slip": {"probes": [{"irreversibility_max_percent": 0.0, "cond": 50.0}],
                    "optimisers": {}}}}
    return el, st, fc


def test_the_chapter_itself_reproduces_everything():
    v = {r["claim"]: r["status"] for r in verdicts(*_inputs(CHAPTER_A, 0.001, 5.0, 300))}
    assert v["force-response matrix A (2.4)"] == "reproduced"
    assert v["cond(A) (2.4)"] == "reproduced"
    assert v["paths from three origins differ little (2.3)"] == "reproduced"
    assert v["0.1 mm moves and back change forces (2.2)"] == "reproduced"
    assert v["Jacobian (2.1) singular because of slip"] == "reproduced"
    assert v["runs to fit a 34-parameter path (2.5)"] == "reproduced"


def test_a_different_world_is_called_not_reproduced():
    v = {r["claim"]: r["status"]
         for r in verdicts(*_inputs(-3 * CHAPTER_A[::-1], 0.02, 0.0, None))}
    assert v["force-response matrix A (2.4)"] == "not reproduced"
    assert v["paths from three origins differ little (2.3)"] == "partly"
    assert v["0.1 mm moves and back change forces (2.2)"] == "not reproduced"
    assert v["runs to fit a 34-parameter path (2.5)"] == "not reproduced"


def test_the_verdict_table_is_an_html_table_of_every_claim():
    import html

    from ipsw9.footwear.verdict import verdict_page

    rows = verdicts(*_inputs(CHAPTER_A, 0.001, 5.0, 300))
    page = verdict_page(rows)
    assert page.startswith("<!DOCTYPE html>") and "<img" not in page
    assert "<th>claim</th><th>chapter</th><th>this pipeline</th><th>rule</th><th>verdict</th>" \
        in page
    assert page.count("<tr><td>") == len(rows)
    for r in rows:  # every cell of every record, escaped ("< 0.002 mm" must not open a tag)
        for k in ("claim", "chapter", "measured", "rule", "status"):
            assert f"<td>{html.escape(str(r[k]))}</td>" in page
