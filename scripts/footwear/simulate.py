"""Generate the synthetic heel-toe contact path (the "human subject" movement path).

Writes the path table (t in s; x, y, z in m; roll, pitch, yaw in rad) and, beside it, the
documented model and parameters that produced it (the planted truth).
"""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear.path import heel_toe_path
from ipsw9.footwear.stewart import POSE
from ipsw9.footwear.tables import PATH_SCHEMA
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--table", required=True, help="human_path.parquet")
    ap.add_argument("--truth", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    p = args.params
    s = np.linspace(0.0, 1.0, int(p["samples"]))
    q = heel_toe_path(s, heel_toe_length=p["heel_toe_length"], amplitude=p["amplitude"])
    df = pd.DataFrame({"t": s * p["duration_s"], **{k: q[:, j] for j, k in enumerate(POSE)}})
    write_table(df, args.table, PATH_SCHEMA)
    write_json({"model": "ipsw9.footwear.path.heel_toe_path (documented in its module)",
                "parameters": p, "units": {"t": "s", "x,y,z": "m", "angles": "rad"}},
               args.truth)
    log.info("path: %d samples over %.3f s", len(df), p["duration_s"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
