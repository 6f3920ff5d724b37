"""Walk-forward re-estimation of one model: refitted every month on a rolling and on an
expanding window, trading the next month only (no look-ahead: row m is fitted on rows < m)."""

from __future__ import annotations

import argparse
import time

import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.adaptive import walk_forward
from ipsw9.equity.backtest import run_backtest
from ipsw9.equity.models import MODELS, make_model
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.tables import WALK_FORWARD
from ipsw9.io import write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--model", required=True, choices=MODELS)
    parser.add_argument("--panel", required=True)
    parser.add_argument("--walk-forward", required=True, help="walk_forward/<model>.parquet")
    args = parser.parse_args(argv)
    log = configure_logging()
    p, name = args.params, args.model
    ap, st = p["adaptive"], p["strategy"]
    d = design(load_panel(args.panel), winsor=p["winsor"])
    M, L = d.n_months, int(ap["window"])
    if L >= M - 2:
        raise ValueError(f"adaptive.window={L} leaves no month to trade in {M} months")
    warm = ({"generations": int(ap["ga_generations"])} if name == "ga" else
            {"iterations": int(ap["nn_iterations"])} if name == "nn" else None)
    frames = []
    # Equal weights need no estimation: one stream, not two identical ones.
    for kind in (("rolling",) if name == "equal_weight" else ("rolling", "expanding")):
        t0 = time.perf_counter()
        model = make_model(name, p["models"][name], quantile=st["quantile"])
        S, _ = walk_forward(model, d.X, d.R, d.valid, window=L, expanding=kind == "expanding",
                            refit_every=int(ap["refit_every"]), warm_start=warm)
        res = run_backtest(S[L:], d.R[L:], d.valid[L:], quantile=st["quantile"],
                           cost_bps=st["cost_bps"])
        label = name if name == "equal_weight" else f"{name}_{kind}"
        frames.append(pd.DataFrame({"strategy": label, "date": d.dates[L:],
                                    "portfolio": res.portfolio, "index": res.index,
                                    "excess": res.excess}))
        log.info("walk-forward %s: %d refits in %.1f s", label, M - L, time.perf_counter() - t0)
    write_table(pd.concat(frames, ignore_index=True), args.walk_forward, WALK_FORWARD)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
