"""Declared tables of the footwear chapter (``ipsw9.io`` schemas) and the validated path reader."""

from __future__ import annotations

import os

import numpy as np
import pandas as pd

from ipsw9.footwear.stewart import POSE
from ipsw9.io import Column, InputError, TableSchema, read_table


def _finite(v: np.ndarray) -> np.ndarray:
    return np.isfinite(v.astype(float))


#: Plausible extent of a heel-toe contact (documented in workflow/schemas/footwear.schema.yaml):
#: a contact phase lasts seconds, a foot moves within a metre; beyond is a unit error.
MAX_PATH_TIME_S, MAX_PATH_OFFSET_M = 3600.0, 10.0

#: A movement path: time (s) and contact pose (m, rad) -- the generator's output or a user file.
PATH_SCHEMA = TableSchema(
    (Column("t", "float", check=lambda v: (v >= 0) & (v <= MAX_PATH_TIME_S),
            check_doc=f">= 0 and <= {MAX_PATH_TIME_S:g} s"),
     *(Column(p, "float", check=lambda v: np.abs(v) <= MAX_PATH_OFFSET_M,
              check_doc=f"|offset| <= {MAX_PATH_OFFSET_M:g} m") for p in POSE[:3]),
     *(Column(p, "float", check=lambda v: np.abs(v) < np.pi / 2, check_doc="|angle| < pi/2 rad")
       for p in POSE[3:])),
    allow_extra=True, unique=("t",),
)

STEWART_SCHEMA = TableSchema(
    (Column("origin", "str"), Column("origin_x", "float"), Column("origin_y", "float"),
     Column("t", "float"), Column("s", "float"),
     *(Column(p, "float") for p in POSE),
     *(Column(f"{p}_intended", "float") for p in POSE),
     *(Column(f"L{i}", "float", check=lambda v: v > 0, check_doc="> 0 m") for i in range(1, 7))),
    allow_extra=False,
)

FORCE_SCHEMA = TableSchema(
    (Column("study", "str", allowed=frozenset({"run", "probe", "newton", "optimiser",
                                                  "friction_sweep"})),
     Column("case", "str", allowed=frozenset({"slip", "no_slip"})),
     Column("label", "str"), Column("index", "int"), Column("quantity", "str"),
     Column("value", "float", nullable=True)),
    allow_extra=False,
)

SWEEP_SCHEMA = TableSchema(
    (Column("nu", "float"), Column("lam", "float"), Column("mu", "float"),
     Column("mu_over_lam", "float", nullable=True), Column("cond", "float")),
    allow_extra=False,
)


def read_path(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read and validate a movement path (CSV or Parquet, columns of :data:`PATH_SCHEMA`).

    Beyond the column checks, times must increase strictly and there must be at least 8 rows;
    errors name the file, the column and the 1-based data row.
    """
    df = read_table(path, PATH_SCHEMA).sort_index()
    t = df["t"].to_numpy()
    if len(df) < 8:
        raise InputError(f"{path}: column 't', header: need at least 8 rows, got {len(df)}")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        raise InputError(f"{path}: column 't', row {bad[0] + 2}: times must increase strictly "
                         f"(got {t[bad[0] + 1]!r} after {t[bad[0]]!r})")
    return df
