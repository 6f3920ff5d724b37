"""Declared schemas of the chapter's tables and the train/test split used by every step."""

from __future__ import annotations

import numpy as np

from ipsw9.equity.metrics import METRICS
from ipsw9.io import Column, TableSchema

__all__ = [
    "FACTOR_MONITOR", "METRICS_TABLE", "MODELS", "PBO_TABLE", "RETURNS", "ROLLING_SELECTION",
    "SLICES", "TRUTH", "WALK_FORWARD", "WEIGHTS", "split_rows",
]

#: The rankers of :mod:`ipsw9.equity.models`, by name.  Declared with the schemas (which allow
#: only these), so that a job reading or writing tables does not import the estimators
#: (scikit-learn, scipy.optimize: ~0.7 s a process).
MODELS = ("ga", "nn", "nnls", "nnls_rank", "equal_weight")

_finite = (lambda v: np.isfinite(v.astype(float)), "finite")

WEIGHTS = TableSchema((
    Column("model", "str", allowed=frozenset(MODELS)),
    Column("factor", "str"),
    Column("weight", "float", check=_finite[0], check_doc=_finite[1]),
), allow_extra=False, unique=("model", "factor"))

RETURNS = TableSchema((
    Column("model", "str"),
    Column("date", "datetime"),
    Column("period", "str", allowed=frozenset({"train", "test"})),
    Column("portfolio", "float"),
    Column("index", "float"),
    Column("excess", "float"),
    Column("turnover", "float"),
    Column("spread", "float"),
    Column("ic", "float", nullable=True),
), allow_extra=False, unique=("model", "date"))

METRICS_TABLE = TableSchema((
    Column("model", "str"),
    Column("metric", "str", allowed=frozenset(METRICS)),
    Column("value", "float", nullable=True),
    Column("period", "str", allowed=frozenset({"train", "test", "walk_forward"})),
), allow_extra=False, unique=("model", "metric", "period"))

SLICES = TableSchema((
    Column("factor", "str"),
    Column("weight", "float"),
    Column("objective", "float"),
    Column("optimum", "float"),
), allow_extra=False)

WALK_FORWARD = TableSchema((
    Column("strategy", "str"),
    Column("date", "datetime"),
    Column("portfolio", "float"),
    Column("index", "float"),
    Column("excess", "float"),
), allow_extra=False, unique=("strategy", "date"))

ROLLING_SELECTION = TableSchema((
    Column("date", "datetime"),
    Column("chosen", "str"),
    Column("portfolio", "float"),
    Column("index", "float"),
    Column("excess", "float"),
    Column("trailing_measure", "float"),
    Column("period", "str", allowed=frozenset({"train", "test"})),
), allow_extra=False, unique=("date",))

FACTOR_MONITOR = TableSchema((
    Column("date", "datetime"),
    Column("factor", "str"),
    Column("ic", "float", nullable=True),
    Column("ic_mean", "float", nullable=True),
    Column("ic_t", "float", nullable=True),
    Column("statistic", "float"),
    Column("active", "bool"),
    Column("added", "bool"),
    Column("dropped", "bool"),
    Column("sign", "float"),
), allow_extra=False, unique=("date", "factor"))

TRUTH = TableSchema((
    Column("date", "datetime"),
    Column("factor", "str"),
    Column("role", "str", allowed=frozenset({"decaying", "switch_on", "switch_off", "noise"})),
    Column("premium", "float"),
), allow_extra=False, unique=("date", "factor"))


def split_rows(n_rows: int, train_months: int | None, test_months: int) -> tuple[slice, slice]:
    """Static split of the chapter: the last ``test_months`` rows are the test period, the
    ``train_months`` rows before them (all earlier rows if None) the training period."""
    if test_months < 2 or test_months >= n_rows:
        raise ValueError(f"test_months={test_months} must be in [2, {n_rows - 1}]")
    test0 = n_rows - test_months
    train0 = 0 if train_months is None else max(0, test0 - int(train_months))
    if test0 - train0 < 2:
        raise ValueError("the training period needs at least 2 months")
    return slice(train0, test0), slice(test0, n_rows)

#: CSCV logits of the overfitting controls (pbo_cscv.parquet).
PBO_TABLE = TableSchema((Column("split", "int"), Column("logit", "float"),
                         Column("is_best", "int"), Column("oos_sharpe", "float")),
                        allow_extra=False)

CUSUM_TRIALS = TableSchema(columns=(
    Column("role", "str", allowed=frozenset({"calibration", "evaluation"})),
    Column("seed", "int"), Column("threshold", "float"), Column("false_alarms", "int"),
    Column("n_noise", "int"), Column("n_months", "int"),
    Column("start_delay", "float", nullable=True), Column("stop_delay", "float", nullable=True),
), allow_extra=False, unique=("role", "seed", "threshold"))
