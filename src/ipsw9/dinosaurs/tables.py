"""Declared schemas of the tables the chapter's rules pass to each other (see ipsw9.io)."""

from __future__ import annotations

from ipsw9.io import Column, TableSchema

SCALING = TableSchema(columns=(
    Column("group", "str"), Column("fit", "str"), Column("parameter", "str"),
    Column("estimate", "float"), Column("ci_low", "float", nullable=True),
    Column("ci_high", "float", nullable=True), Column("n", "int"),
    Column("ci_method", "str"),
), allow_extra=False, unique=("group", "fit", "parameter", "ci_method"))

TESTS = TableSchema(columns=(
    Column("group", "str"), Column("test", "str"), Column("statistic", "float"),
    Column("p_value", "float"),
), allow_extra=False, unique=("group", "test"))

INVARIANTS = TableSchema(columns=(
    Column("taxon", "str"), Column("group", "str"), Column("leg_length_m", "float"),
    Column("log10_invariant_1_1", "float"), Column("log10_optimal_1_2", "float"),
    Column("log10_published_1_2", "float"), Column("log10_cantilever", "float"),
), allow_extra=False, unique=("taxon",))

CLAIMS = TableSchema(columns=(
    Column("claim", "str"), Column("group", "str"), Column("stated", "float", nullable=True),
    Column("implied_by_published", "float", nullable=True),
    Column("estimate", "float", nullable=True), Column("ci_low", "float", nullable=True),
    Column("ci_high", "float", nullable=True), Column("published_agrees", "bool", nullable=True),
    Column("data_agrees", "bool", nullable=True),
), allow_extra=False)

TAIL_MODES = TableSchema(columns=(
    Column("taxon", "str"), Column("group", "str"), Column("mode", "int"),
    Column("frequency_hz", "float", check=lambda v: v > 0, check_doc="> 0"),
    Column("leg_frequency_hz", "float"), Column("ratio", "float"),
), allow_extra=False, unique=("taxon", "mode"))

MODE_SHAPES = TableSchema(columns=(
    Column("taxon", "str"), Column("group", "str"), Column("mode", "int"),
    Column("s_over_length", "float"), Column("deflection", "float"),
), allow_extra=False)

CONVERGENCE = TableSchema(columns=(
    Column("case", "str"), Column("n_blocks", "int"), Column("mode", "int"),
    Column("block_value", "float"), Column("reference_value", "float"),
    Column("reference", "str"), Column("relative_error", "float"),
), allow_extra=False, unique=("case", "n_blocks", "mode"))

SYNCHRONY = TableSchema(columns=(
    Column("group", "str"), Column("statistic", "str"), Column("estimate", "float"),
    Column("ci_low", "float", nullable=True), Column("ci_high", "float", nullable=True),
    Column("p_value", "float", nullable=True), Column("n", "int"),
), allow_extra=False, unique=("group", "statistic"))

SIMULATION = TableSchema(columns=(
    Column("taxon", "str"), Column("group", "str"),
    Column("case", "str", allowed=frozenset({"stride_small", "stride_large", "resonant_small",
                                           "resonant_large"})),
    Column("drive_hz", "float"), Column("t_s", "float"), Column("t_over_period", "float"),
    Column("hip_yaw_rad", "float"),
    Column("tip_y_m", "float"), Column("tip_y_linear_m", "float"),
), allow_extra=False)

SWEEP = TableSchema(columns=(
    Column("group", "str"), Column("hip_factor", "float", check=lambda v: v >= 0,
                                   check_doc=">= 0"),
    Column("column_fraction", "float"), Column("geomean_ratio", "float"), Column("n", "int"),
    Column("asynchronous", "bool"),
), allow_extra=False, unique=("group", "hip_factor", "column_fraction"))

BANDS = TableSchema(columns=(
    Column("group", "str"), Column("fit", "str"), Column("log10_x", "float"),
    Column("log10_y", "float"), Column("log10_y_low", "float"), Column("log10_y_high", "float"),
), allow_extra=False)
