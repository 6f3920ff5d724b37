"""Figures of chapter 2 (drawing code in ipsw9.footwear.figures): 2.2-2.7, the 2.4 checks and
sweep, force control; and the verdict table as an HTML page (ipsw9.footwear.verdict)."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear import figures as fg
from ipsw9.footwear.tables import FORCE_SCHEMA, STEWART_SCHEMA, SWEEP_SCHEMA, read_path
from ipsw9.footwear.verdict import verdict_page, verdicts
from ipsw9.io import atomic_path, read_json, read_table
from ipsw9.plotting import save_figure

FIGURES = ("fig_2_2", "fig_2_3", "fig_2_4", "fig_2_5", "fig_2_6_2_7", "fig_2_4_convergence",
           "fig_2_4_cond_sweep", "fig_2_2_force_control")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    for k in ("path", "elastic", "sweep", "stewart", "stewart_json", "force", "force_json",
              *FIGURES, "fig_2_verdict"):
        ap.add_argument(f"--{k.replace('_', '-')}", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    data = args.params["data"]
    el, sj, fj = (read_json(p) for p in (args.elastic, args.stewart_json, args.force_json))
    figs = {
        "fig_2_2": lambda: fg.fig_2_2(sj),
        "fig_2_3": lambda: fg.fig_2_3(read_table(args.stewart, STEWART_SCHEMA), sj, data),
        "fig_2_4": lambda: fg.fig_2_4(el),
        "fig_2_5": lambda: fg.fig_2_5(el),
        "fig_2_6_2_7": lambda: fg.fig_2_6_2_7(read_path(args.path), fj["spline"], data),
        "fig_2_4_convergence": lambda: fg.fig_convergence(el),
        "fig_2_4_cond_sweep": lambda: fg.fig_sweep(read_table(args.sweep, SWEEP_SCHEMA), el),
        "fig_2_2_force_control": lambda: fg.fig_force(read_table(args.force, FORCE_SCHEMA), fj,
                                                      data),
    }
    for name, draw in figs.items():
        out = getattr(args, name)
        save_figure(draw(), out)
        log.info("wrote %s", out)
    with atomic_path(args.fig_2_verdict) as tmp:
        tmp.write_text(verdict_page(verdicts(el, sj, fj)))
    log.info("wrote %s", args.fig_2_verdict)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
