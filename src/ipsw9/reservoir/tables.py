"""Schemas of the tables the reservoir rules pass on, and the dataset reader."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from ipsw9.io import Column, TableSchema, read_table
from ipsw9.reservoir.data import Dataset, dataset_schema

__all__ = ["BASELINE_PREFIX", "DETRENDED_SCHEMA", "METHODS", "PREDICTIONS_SCHEMA",
           "PUBLISHED_MEAN_CORRELATION", "SCORES_SCHEMA", "SIZE_CURVE_SCHEMA", "TRUTH_SCHEMA",
           "is_method_name", "read_dataset"]

# The method names live with the schemas that allow only them (and are re-exported by
# ipsw9.reservoir.evaluation), so that a job reading or writing tables does not import the
# estimators (scikit-learn, scipy.stats: ~0.7 s a process).
METHODS = ("mlr", "grnn", "rbfn", "rbfn_exact", "gam", "spline", "local_layer", "stepwise")
BASELINE_PREFIX = "baseline:"

# Published averages of per-well LOWO correlation in the chapter (12 wells, other data).
PUBLISHED_MEAN_CORRELATION = {"mlr": 0.5857, "gam": 0.5860, "grnn": 0.633, "spline": 0.631}


def is_method_name(names: np.ndarray) -> np.ndarray:
    """True where a name is one of :data:`METHODS` or ``baseline:<attribute>``."""
    return np.array([str(v) in METHODS or (str(v).startswith(BASELINE_PREFIX)
                                           and len(str(v)) > len(BASELINE_PREFIX))
                     for v in names], dtype=bool)


_methods = frozenset(METHODS)
# a method of METHODS or a single-attribute baseline "baseline:<attribute>"
_method = {"check": is_method_name, "check_doc": f"one of {sorted(_methods)} or baseline:<attribute>"}
_protocols = frozenset({"nested", "chapter"})

PREDICTIONS_SCHEMA = TableSchema((
    Column("method", "str", **_method),
    Column("protocol", "str", allowed=_protocols),
    Column("well", "str"),
    Column("time_ms", "float"),
    Column("true", "float"),
    Column("predicted", "float"),
), allow_extra=False, unique=("method", "protocol", "well", "time_ms"))

SCORES_SCHEMA = TableSchema((
    Column("method", "str", **_method),
    Column("protocol", "str", allowed=_protocols),
    Column("well", "str"),
    Column("n", "int", check=lambda v: v > 0, check_doc="> 0"),
    Column("correlation", "float", nullable=True,
           check=lambda v: np.abs(v) <= 1 + 1e-9, check_doc="in [-1, 1]"),
    Column("l2_error_sigma", "float", check=lambda v: v >= 0, check_doc=">= 0"),
    Column("l1_error_sigma", "float", check=lambda v: v >= 0, check_doc=">= 0"),
), allow_extra=False, unique=("method", "protocol", "well"))


DETRENDED_SCHEMA = TableSchema((
    Column("method", "str", **_method),
    Column("protocol", "str", allowed=_protocols),
    Column("well", "str"),
    Column("n", "int", check=lambda v: v > 0, check_doc="> 0"),
    Column("correlation", "float", nullable=True),
    Column("correlation_detrended", "float", nullable=True),
), allow_extra=False, unique=("method", "protocol", "well"))


SIZE_CURVE_SCHEMA = TableSchema((
    Column("method", "str", allowed=frozenset({"grnn", "rbfn_exact"})),
    Column("n_train", "int", check=lambda v: v > 0, check_doc="> 0"),
    Column("seed", "int"),
    Column("well", "str"),
    Column("correlation", "float", nullable=True),
), allow_extra=False, unique=("method", "n_train", "seed", "well"))


# Per-sample truth written by the generator beside its data (m/s).
TRUTH_SCHEMA = TableSchema((
    Column("well", "str"),
    Column("time_ms", "float"),
    Column("velocity_bandlimited", "float", check=lambda v: v > 0, check_doc="> 0"),
    Column("velocity_no_spikes", "float", check=lambda v: v > 0, check_doc="> 0"),
), allow_extra=False, unique=("well", "time_ms"))


def read_dataset(path: str | os.PathLike[str], meta: Mapping[str, Any]) -> Dataset:
    """Read the dataset table written by the prepare step, validated against its schema."""
    features = list(meta["features"])
    table = read_table(path, dataset_schema(features, bool(meta["coordinates"])))
    table["well"] = table["well"].astype(object)
    return Dataset(table, features, str(meta["target"]), dict(meta.get("dropped", {})))
