"""The claims ledger: every conclusion of a chapter, with the evidence that can make it fail.

Each chapter writes ``{RESULTS}/<chapter>/claims.parquet`` with :data:`CLAIMS_SCHEMA`: one row
per claim, equation check, figure and open question of the proceedings' chapter.  A row says
what the chapter stated (``statement``), what the pipeline computed (``evidence``, one
sentence), the number that decides it (``value`` with an optional interval) and the verdict:

``reproduced``    the computation agrees with the statement;
``contradicted``  the computation disagrees;
``explained``     a discrepancy whose cause the computation shows;
``conditional``   holds only under an assumption the row states;
``open``          the chapter leaves it open and so does the computation;
``not_testable``  the data at hand cannot decide it -- in particular, data seeded with the
                  chapter's own numbers cannot confirm those numbers (never ``reproduced``).

``robustness`` is the fraction of seeds or perturbations on which the verdict holds (null when
nothing was perturbed); ``n_trials`` the number of seeds/perturbations/simulations behind the
row (1 for a single deterministic computation, 0 for a row with no computation).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import Literal

import numpy as np
import pandas as pd

from ipsw9.io import Column, TableSchema, write_table

__all__ = ["CLAIMS_SCHEMA", "DATA_KINDS", "VERDICTS", "Claim", "ledger", "seeded_verdict"]

Verdict = Literal["reproduced", "contradicted", "explained", "conditional", "open",
                  "not_testable"]
VERDICTS: tuple[str, ...] = ("reproduced", "contradicted", "explained", "conditional", "open",
                             "not_testable")
DATA_KINDS: tuple[str, ...] = ("synthetic", "real")

CLAIMS_SCHEMA = TableSchema(
    columns=(
        Column("claim_id", "str"),
        Column("section", "str"),
        Column("statement", "str"),
        Column("evidence", "str"),
        Column("value", "float", nullable=True),
        Column("ci_low", "float", nullable=True),
        Column("ci_high", "float", nullable=True),
        Column("verdict", "str", allowed=frozenset(VERDICTS)),
        Column("robustness", "float", nullable=True,
               check=lambda v: (v >= 0) & (v <= 1), check_doc="in [0, 1]"),
        Column("n_trials", "int", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("data", "str", allowed=frozenset(DATA_KINDS)),
    ),
    allow_extra=False,
    unique=("claim_id",),
)


@dataclass(frozen=True)
class Claim:
    """One ledger row (see the module docstring for the meaning of each field)."""

    claim_id: str
    section: str
    statement: str
    evidence: str
    verdict: Verdict
    data: str
    value: float | None = None
    ci_low: float | None = None
    ci_high: float | None = None
    robustness: float | None = None
    n_trials: int = 1

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"claim {self.claim_id}: verdict {self.verdict!r} not in {VERDICTS}")
        if self.data not in DATA_KINDS:
            raise ValueError(f"claim {self.claim_id}: data {self.data!r} not in {DATA_KINDS}")


def _num(v: float | None) -> float:
    if v is None:
        return math.nan
    return float(v)


def ledger(claims: Iterable[Claim]) -> pd.DataFrame:
    """The claims as a table in :data:`CLAIMS_SCHEMA` column order (numbers as floats)."""
    rows = [asdict(c) for c in claims]
    df = pd.DataFrame(rows, columns=CLAIMS_SCHEMA.names)
    for c in ("value", "ci_low", "ci_high", "robustness"):
        df[c] = np.array([_num(v) for v in df[c]], dtype=float)
    df["n_trials"] = df["n_trials"].astype(np.int64)
    return df


def seeded_verdict(verdict: Verdict, data: str) -> Verdict:
    """``verdict`` for real data; on synthetic data seeded with the chapter's own numbers a
    ``reproduced`` or ``contradicted`` verdict only recovers the planted values, so it is
    ``not_testable``."""
    if data == "synthetic" and verdict in ("reproduced", "contradicted"):
        return "not_testable"
    return verdict


def write_ledger(claims: pd.DataFrame, path: str, log) -> None:
    """Write a chapter's ``claims.parquet`` (validated) and log each row's verdict."""
    write_table(claims, path, CLAIMS_SCHEMA)
    for r in claims.itertuples():
        log.info("%s: %s (value %s)", r.claim_id, r.verdict, r.value)
