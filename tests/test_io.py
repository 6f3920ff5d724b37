"""ipsw9.io: schema validation names file, column and first bad row; writes are atomic."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ipsw9.io import (
    Column,
    TableSchema,
    atomic_path,
    read_table,
    save_npy,
    validate_table,
    write_json,
    write_table,
)

SCHEMA = TableSchema(
    columns=(
        Column("taxon", "str"),
        Column("group", "str", allowed=frozenset({"biped", "quadruped"})),
        Column("length_m", "float", check=lambda v: v > 0, check_doc="> 0"),
        Column("count", "int"),
        Column("mass_kg", "float", nullable=True, required=False),
    ),
    unique=("taxon",),
)


def good_frame() -> pd.DataFrame:
    return pd.DataFrame({
        "taxon": ["a", "b", "c"],
        "group": ["biped", "quadruped", "biped"],
        "length_m": [1.0, 2.5, 0.3],
        "count": [1, 2, 3],
        "mass_kg": [np.nan, 10.0, 2.0],
    })


def test_roundtrip_parquet_keeps_values_and_dtypes(tmp_path):
    p = write_table(good_frame(), tmp_path / "t.parquet", SCHEMA)
    back = read_table(p, SCHEMA)
    pd.testing.assert_series_equal(back["length_m"], good_frame()["length_m"])
    assert back["count"].dtype == np.int64
    assert back["mass_kg"].isna().sum() == 1


@pytest.mark.parametrize(
    ("column", "value", "row", "fragment"),
    [
        ("length_m", -1.0, 2, "fails the check > 0"),
        ("length_m", "abc", 3, "expected a number"),
        ("length_m", np.nan, 1, "missing value"),
        ("count", 1.5, 2, "expected an integer"),
        ("group", "triped", 3, "not in"),
    ],
)
def test_bad_value_names_file_column_and_first_bad_row(tmp_path, column, value, row, fragment):
    df = good_frame().astype(object)
    df.loc[row - 1, column] = value
    path = tmp_path / "bad.csv"
    df.to_csv(path, index=False)
    with pytest.raises(ValueError) as err:
        read_table(path, SCHEMA)
    msg = str(err.value)
    assert str(path) in msg
    assert f"column '{column}'" in msg
    assert f"row {row}" in msg
    assert fragment in msg


def test_non_text_in_text_column():
    df = good_frame().astype(object)
    df.loc[0, "taxon"] = 7
    with pytest.raises(ValueError, match=r"src: column 'taxon', row 1: expected text"):
        validate_table(df, SCHEMA, source="src")


def test_missing_required_column(tmp_path):
    path = tmp_path / "m.parquet"
    good_frame().drop(columns="count").to_parquet(path)
    with pytest.raises(ValueError, match=r"m\.parquet: column 'count', header: required column"):
        read_table(path, SCHEMA)


def test_duplicate_key_is_reported():
    df = good_frame()
    df.loc[2, "taxon"] = "a"
    with pytest.raises(ValueError, match=r"column 'taxon', row 3: duplicated key"):
        validate_table(df, SCHEMA, source="x")


def test_wrong_dtype_in_parquet_is_reported(tmp_path):
    path = tmp_path / "w.parquet"
    df = good_frame()
    df["count"] = ["1", "2", "x"]
    df.to_parquet(path)
    with pytest.raises(ValueError, match=r"column 'count', row 3: expected a number"):
        read_table(path, SCHEMA)


def test_undeclared_column_rejected_when_strict():
    strict = TableSchema(columns=SCHEMA.columns, allow_extra=False)
    df = good_frame().assign(extra=1)
    with pytest.raises(ValueError, match="column 'extra', header: undeclared column"):
        validate_table(df, strict, source="s")


def test_crlf_and_cr_only_csv_are_read(tmp_path):
    for eol in ("\r\n", "\r"):
        path = tmp_path / "e.csv"
        path.write_bytes(eol.join(["taxon,group,length_m,count", "a,biped,1.0,1", ""]).encode())
        assert read_table(path, SCHEMA)["length_m"].tolist() == [1.0]


def test_failed_write_leaves_no_file_and_keeps_old_one(tmp_path):
    target = tmp_path / "out.parquet"
    write_table(good_frame(), target, SCHEMA)
    before = target.read_bytes()
    bad = good_frame()
    bad.loc[0, "length_m"] = -5.0
    with pytest.raises(ValueError):
        write_table(bad, target, SCHEMA)
    assert target.read_bytes() == before
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("killed mid-write")
    assert target.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.parquet"]


def test_json_nan_becomes_null_and_npy_roundtrip(tmp_path):
    import json

    write_json({"a": np.float64("nan"), "b": np.arange(3), "c": np.int64(4)}, tmp_path / "s.json")
    assert json.loads((tmp_path / "s.json").read_text()) == {"a": None, "b": [0, 1, 2], "c": 4}
    arr = np.linspace(0, 1, 7).reshape(7, 1)
    save_npy(arr, tmp_path / "a.npy")
    np.testing.assert_array_equal(np.load(tmp_path / "a.npy"), arr)
    assert oct((tmp_path / "a.npy").stat().st_mode & 0o777) != oct(0o600)
