"""Measurement table validation, dropping of bad rows and the seeded generator."""

from __future__ import annotations

import logging
import re

import numpy as np
import pandas as pd
import pytest

from ipsw9.dinosaurs.data import (
    DEFAULT_MODELS,
    MEASUREMENTS,
    bad_rows,
    clean_measurements,
    group_models,
    simulate_measurements,
)
from ipsw9.io import read_table


@pytest.fixture
def table():
    return simulate_measurements({"biped": 6, "quadruped": 6}, seed=1)[0]


def test_generator_is_reproducible_and_labelled_synthetic():
    a, truth = simulate_measurements({"biped": 8, "quadruped": 6}, seed=11)
    b, _ = simulate_measurements({"biped": 8, "quadruped": 6}, seed=11)
    c, _ = simulate_measurements({"biped": 8, "quadruped": 6}, seed=12)
    pd.testing.assert_frame_equal(a, b)
    assert not np.allclose(a.tail_length_m, c.tail_length_m)
    assert truth["synthetic"] is True and a["source"].str.startswith("synthetic").all()
    assert truth["groups"]["biped"]["a"] == DEFAULT_MODELS["biped"].a
    assert (a.groupby("group").size() == pd.Series({"biped": 8, "quadruped": 6})).all()
    read_back = clean_measurements(a, drop_bad_rows=False)[0]
    assert len(read_back) == 14


def test_planted_law_holds_without_scatter():
    models = group_models({g: {"sd_leg": 1e-12} for g in ("biped", "quadruped")})
    t, truth = simulate_measurements({"biped": 10, "quadruped": 10}, seed=5, models=models)
    for g, sub in t.groupby("group"):
        gt = truth["groups"][g]
        expr = (gt["a"] * np.log10(sub.tail_length_m) + gt["b"] * np.log10(sub.tail_radius_m)
                - np.log10(sub.leg_length_m))
        np.testing.assert_allclose(expr, gt["log_const"], atol=1e-9)


def test_bad_csv_row_names_file_row_and_column(tmp_path, table):
    bad = table.copy()
    bad.loc[2, "tail_radius_m"] = -0.1
    path = tmp_path / "m.csv"
    bad.to_csv(path, index=False)
    with pytest.raises(ValueError, match=re.escape(f"{path}: column 'tail_radius_m', row 3")):
        clean_measurements(read_table(path), source=str(path), drop_bad_rows=False)


@pytest.mark.parametrize(("column", "value", "what"), [
    ("group", "triped", "not in"),
    ("leg_length_m", np.nan, "missing value"),
    ("tail_length_m", 0.0, "fails the check > 0"),
])
def test_each_kind_of_bad_row_is_an_error(table, column, value, what):
    bad = table.astype({column: object})
    bad.loc[4, column] = value
    with pytest.raises(ValueError, match=rf"column '{column}', row 5: .*{what}"):
        clean_measurements(bad, source="x.csv", drop_bad_rows=False)


def test_drop_bad_rows_drops_logs_and_reports_them(table, caplog):
    bad = table.astype({"group": object, "leg_length_m": object})
    bad.loc[1, "group"] = "triped"
    bad.loc[6, "leg_length_m"] = "n/a"
    bad.loc[7, "tail_length_m"] = -1.0
    with caplog.at_level(logging.WARNING, logger="ipsw9.dinosaurs"):
        clean, dropped = clean_measurements(bad, source="x.csv", drop_bad_rows=True)
    assert dropped["row"].tolist() == [2, 7, 8]
    assert "group" in dropped["reason"][0] and "not a number" in dropped["reason"][1]
    assert len(clean) == len(table) - 3
    assert "dropping 3 bad row(s) of 12" in caplog.text
    assert "dropped row 7" in caplog.text
    # what is kept is exactly the good rows, validated
    assert set(clean.taxon) == set(table.taxon) - set(table.taxon.iloc[[1, 6, 7]])


def test_bad_rows_lists_every_problem_of_a_row(table):
    bad = table.astype({"group": object})
    bad.loc[0, "group"] = None
    bad.loc[0, "tail_radius_m"] = np.inf
    found = bad_rows(bad)
    assert found["row"].tolist() == [1]
    assert "group: missing" in found["reason"][0]
    assert "tail_radius_m: not a finite value > 0" in found["reason"][0]


def test_too_few_rows_in_a_group_is_an_error(table):
    with pytest.raises(ValueError, match="fewer than 4 rows of group 'quadruped'"):
        clean_measurements(table.iloc[:7], source="x.csv", drop_bad_rows=False)


def test_missing_column_and_duplicate_taxon(table):
    with pytest.raises(ValueError, match="column 'tail_radius_m', header"):
        clean_measurements(table.drop(columns="tail_radius_m"), drop_bad_rows=False)
    dup = table.copy()
    dup.loc[3, "taxon"] = dup.loc[0, "taxon"]
    with pytest.raises(ValueError, match="duplicated key"):
        clean_measurements(dup, drop_bad_rows=False)


def test_schema_accepts_parquet_round_trip(tmp_path, table):
    path = tmp_path / "m.parquet"
    table.to_parquet(path)
    back = read_table(path, MEASUREMENTS)
    np.testing.assert_allclose(back.tail_length_m, table.tail_length_m)
