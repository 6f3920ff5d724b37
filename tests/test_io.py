"""ipsw9.io: schema validation names file, column and first bad row; writes are atomic."""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
import pytest

from ipsw9.io import (
    Column,
    InputError,
    TableSchema,
    atomic_path,
    pread_exact,
    read_columns,
    read_mapped,
    read_records,
    read_table,
    save_npy,
    validate_columns,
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


# validate_columns: validate_table's checks for numeric numpy columns, without pandas.
NUMERIC = TableSchema(
    columns=(
        Column("y", "int", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("x", "int"),
        Column("level", "int", allowed=frozenset({1, 2, 3})),
        Column("value", "float", check=lambda v: v <= 1, check_doc="<= 1"),
        Column("weight", "float", nullable=True, check=lambda v: v > 0, check_doc="> 0"),
        Column("note", "float", required=False),
    ),
    allow_extra=False,
    unique=("y", "x"),
)


def numeric_columns(n: int = 12) -> dict[str, np.ndarray]:
    y, x = np.divmod(np.arange(n), 4)
    return {"y": y.astype(np.int64), "x": x.astype(np.int64),
            "level": np.arange(n) % 3 + 1, "value": np.linspace(-1, 1, n),
            "weight": np.where(np.arange(n) % 5 == 0, np.nan, 1.0 + np.arange(n))}


def _set(cols, name, row, value, dtype=None):
    out = {k: v.copy() for k, v in cols.items()}
    arr = out[name].astype(dtype) if dtype is not None else out[name]
    arr[row] = value
    out[name] = arr
    return out


def _shuffled_duplicate(cols):
    out = {k: v[::-1].copy() for k, v in cols.items()}
    out["x"][7] = out["x"][2]
    out["y"][7] = out["y"][2]
    return out


CASES = ["good", "negative_y", "float_y_fraction", "float_y_integral", "nan_in_int",
         "inf_value", "nan_value", "check_value", "allowed_level", "nullable_check",
         "sorted_duplicate", "shuffled_duplicate", "missing_column", "undeclared_column",
         "booleans", "extra_optional"]


def _case_columns(case):
    return {
        "good": lambda c: c,
        "negative_y": lambda c: _set(c, "y", 5, -1),
        "float_y_fraction": lambda c: _set(c, "y", 3, 0.5, float),
        "float_y_integral": lambda c: {**c, "y": c["y"].astype(float)},
        "nan_in_int": lambda c: _set(c, "x", 6, np.nan, float),
        "inf_value": lambda c: _set(c, "value", 4, np.inf),
        "nan_value": lambda c: _set(c, "value", 9, np.nan),
        "check_value": lambda c: _set(c, "value", 10, 1.5),
        "allowed_level": lambda c: _set(c, "level", 8, 7),
        "nullable_check": lambda c: _set(c, "weight", 2, -3.0),
        "sorted_duplicate": lambda c: _set(c, "x", 9, 0),  # rows (2, 0), (2, 1), (2, 0)
        "shuffled_duplicate": _shuffled_duplicate,
        "missing_column": lambda c: {k: v for k, v in c.items() if k != "level"},
        "undeclared_column": lambda c: {**c, "extra": np.zeros(12)},
        "booleans": lambda c: {**c, "value": np.ones(12, dtype=bool)},
        "extra_optional": lambda c: {**c, "note": np.arange(12)},
    }[case](numeric_columns())


@pytest.mark.parametrize("case", CASES)
def test_validate_columns_agrees_with_validate_table(case):
    cols = _case_columns(case)
    try:
        expected = validate_table(pd.DataFrame(cols), NUMERIC, source="t.parquet")
    except ValueError as err:
        with pytest.raises(ValueError) as got:
            validate_columns(cols, NUMERIC, source="t.parquet")
        assert str(got.value) == str(err)
        return
    got = validate_columns(cols, NUMERIC, source="t.parquet")
    assert list(got) == list(expected.columns)
    for name, values in got.items():
        np.testing.assert_array_equal(values, expected[name].to_numpy())
        assert values.dtype == expected[name].dtype, name


def test_schema_select_keeps_the_declarations_and_a_whole_key():
    part = NUMERIC.select(["value", "x", "y"])
    assert part.names == ["y", "x", "value"]  # the schema's order
    assert part["value"] is NUMERIC["value"] and part.allow_extra is False
    assert part.unique == ("y", "x")
    assert NUMERIC.select(["y", "value"]).unique == ()  # no key without x
    cols = numeric_columns()
    cols["x"][3] = cols["x"][2]
    cols["y"][3] = cols["y"][2]  # a duplicated (y, x) that the selected key still sees
    with pytest.raises(ValueError, match="duplicated key"):
        validate_columns({k: cols[k] for k in ("y", "x", "value")}, part)


def test_validate_columns_refuses_what_numpy_cannot_hold():
    with pytest.raises(TypeError, match="use validate_table"):
        validate_columns({"taxon": np.array(["a", "b"])},
                         TableSchema(columns=(Column("taxon", "str"),)))
    with pytest.raises(TypeError, match="nullable integer"):
        validate_columns({"n": np.array([1.0, np.nan])},
                         TableSchema(columns=(Column("n", "int", nullable=True),)))
    with pytest.raises(ValueError, match="one length"):
        validate_columns({"y": np.arange(3), "x": np.arange(4)}, NUMERIC)


def _same_as_read_table(path, schema, **kw):
    """read_columns gives read_table's columns (values and dtypes) or its error message."""
    try:
        expected = read_table(path, schema, **kw)
    except ValueError as err:
        with pytest.raises(ValueError) as got:
            read_columns(path, schema, **kw)
        assert str(got.value) == str(err)
        return None
    got = read_columns(path, schema, **kw)
    assert list(got) == list(expected.columns)
    for name, values in got.items():
        want = expected[name].to_numpy()  # (object arrays for text and nullable integers)
        np.testing.assert_array_equal(values, want)
        assert values.dtype == want.dtype, name
        assert values.flags.writeable, name
    return got


@pytest.mark.parametrize("row_group_size", [None, 5])
@pytest.mark.parametrize("case", CASES)
def test_read_columns_agrees_with_read_table(tmp_path, case, row_group_size):
    """Every validate_columns case written to Parquet (missing floats stored as nulls, several
    row groups: several chunks) reads as through pandas, or fails with its message."""
    cols = _case_columns(case)
    path = tmp_path / "t.parquet"
    pd.DataFrame(cols).to_parquet(path, index=False, row_group_size=row_group_size)
    _same_as_read_table(path, NUMERIC, columns=list(cols))
    _same_as_read_table(path, NUMERIC)  # every column of the file


def test_read_columns_falls_back_to_pandas_where_numpy_cannot_hold_the_table(tmp_path):
    path = tmp_path / "t.parquet"
    df = pd.DataFrame({"taxon": ["a", "b"], "group": ["biped", "quadruped"],
                       "length_m": [1.0, 2.0], "count": [1, 2]})
    df.to_parquet(path)  # text columns
    assert _same_as_read_table(path, SCHEMA)["taxon"].tolist() == ["a", "b"]
    nullable = TableSchema(columns=(Column("n", "int", nullable=True),))
    pd.DataFrame({"n": pd.array([1, None, 3], dtype="Int64")}).to_parquet(path)
    _same_as_read_table(path, nullable)  # an integer column with a missing value
    stored_index = pd.DataFrame({"y": [0, 1], "x": [3, 4], "level": [1, 2], "value": [0.0, 0.5],
                                 "weight": [1.0, 2.0]}, index=[10, 20])
    stored_index.to_parquet(path)  # the index is stored as a column, not read as one
    assert list(_same_as_read_table(path, NUMERIC)) == ["y", "x", "level", "value", "weight"]


def test_read_columns_asked_for_odd_columns_answers_as_read_table(tmp_path):
    """Columns the file lacks, asked twice, none (all), a stored index's name, a name twice in
    the file: read_table's answer, value for value or message for message."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    open_schema = TableSchema(columns=(Column("y", "int"),), allow_extra=True)
    path = tmp_path / "t.parquet"
    pd.DataFrame(numeric_columns()).to_parquet(path, index=False)
    for cols in (["y", "zz"], ["y", "y"], [], ["zz"], ["value", "x", "y"]):
        _same_as_read_table(path, open_schema, columns=cols)
    assert list(read_columns(path, open_schema, columns=["value", "y"])) == ["value", "y"]
    indexed = tmp_path / "i.parquet"
    pd.DataFrame({"v": [1.0, 2.0]}, index=pd.Index([3, 4], name="y")).to_parquet(indexed)
    _same_as_read_table(indexed, open_schema, columns=["y"])
    _same_as_read_table(indexed, TableSchema(columns=(Column("v", "float"),)))
    twice = tmp_path / "d.parquet"
    pq.write_table(pa.table([pa.array([1, 2]), pa.array([3, 4])], names=["y", "y"]), twice)
    _same_as_read_table(twice, open_schema)


def test_read_columns_keeps_large_integers_exact(tmp_path):
    # validate_table passes integers through float64 (2**53 + 1 -> 2**53); numpy columns are
    # checked as they are.
    path = tmp_path / "t.parquet"
    pd.DataFrame({"y": np.array([2**53 + 1, 0], dtype=np.int64)}).to_parquet(path, index=False)
    got = read_columns(path, TableSchema(columns=(Column("y", "int"),)))
    assert got["y"].tolist() == [2**53 + 1, 0]


def test_read_records_are_pandas_records_without_pandas(tmp_path):
    # A small table between rules read without pandas: the values of pandas' own records
    # (text, floats, integers, booleans, a stored index left out), one line for a bad file.
    df = pd.DataFrame({"method": ["a", "b", "c"], "rate": [0.5, np.nan, 1.0],
                       "n": [3, 4, 5], "ok": [True, False, True]}, index=[7, 8, 9])
    df.to_parquet(tmp_path / "t.parquet")
    got = read_records(tmp_path / "t.parquet")
    want = pd.read_parquet(tmp_path / "t.parquet").to_dict("records")
    assert [list(r) for r in got] == [list(r) for r in want]
    for g, w in zip(got, want):
        for k in g:
            assert g[k] == w[k] or (g[k] is None and np.isnan(w[k]))
    (tmp_path / "bad.parquet").write_text("method,rate\na,1\n")
    with pytest.raises(InputError, match=r"bad\.parquet: not a Parquet file \(text"):
        read_records(tmp_path / "bad.parquet")
    (tmp_path / "cut.parquet").write_bytes((tmp_path / "t.parquet").read_bytes()[:-9] + b"PAR1")
    with pytest.raises(InputError, match=r"cut\.parquet: corrupt Parquet file"):
        read_records(tmp_path / "cut.parquet")


def test_read_columns_names_a_bad_file_as_read_table_does(tmp_path):
    bad = tmp_path / "t.parquet"
    for content in (b"", b"y,x\n1,2\n", b"PAR1" + b"\0" * 20, b"PAR1" + b"\1" * 20 + b"PAR1"):
        bad.write_bytes(content)
        with pytest.raises(ValueError) as err:
            read_table(bad, NUMERIC)
        with pytest.raises(ValueError) as got:
            read_columns(bad, NUMERIC)
        assert str(got.value) == str(err.value)


def test_numpy_column_is_pyarrows_conversion():
    import pyarrow as pa

    from ipsw9.io import _numpy_column

    for values, typ in [([1.5, None, 3.0, None, 5.0, 6.0, 7.0, 8.0, 9.0], pa.float64()),
                        ([1.0, 2.0, None], pa.float32()), ([1, -2, 3, 4], pa.int32()),
                        ([1, 2, 3], pa.uint16()), ([True, False, True, True] * 3, pa.bool_())]:
        whole = pa.chunked_array([pa.array(values, typ), pa.array(values[:2], typ)])
        for col in (whole, whole.slice(1, len(values) - 1), whole.slice(3)):  # offsets
            expected = np.concatenate([c.to_numpy(zero_copy_only=False) for c in col.chunks])
            got = _numpy_column(col)
            np.testing.assert_array_equal(got, expected)
            assert got.dtype == expected.dtype
    assert _numpy_column(pa.chunked_array([], pa.int64())).dtype == np.int64


def test_read_columns_imports_no_pandas(tmp_path):
    import subprocess
    import sys

    pd.DataFrame(numeric_columns()).to_parquet(tmp_path / "t.parquet", index=False)
    code = ("import sys\n"
            "from ipsw9.io import Column, TableSchema, read_columns\n"
            f"cols = read_columns({str(tmp_path / 't.parquet')!r}, TableSchema(columns=(\n"
            "    Column('y', 'int'), Column('weight', 'float', nullable=True)),\n"
            "    allow_extra=True), columns=['y', 'weight'])\n"
            "print(int(cols['y'].sum()), int((cols['weight'] != cols['weight']).sum()),\n"
            "      'pandas' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["12", "3", "False"]


def test_first_duplicate_is_pandas_duplicated():
    from ipsw9.io import _first_duplicate

    rng = np.random.default_rng(5)

    for n, high in [(1, 3), (2, 1), (50, 3), (200, 6), (200, 50), (1000, 40)]:
        keys = [rng.integers(0, high, n) for _ in range(2)]
        dup = pd.DataFrame({"a": keys[0], "b": keys[1]}).duplicated(keep="first").to_numpy()
        assert _first_duplicate(keys) == (int(np.flatnonzero(dup)[0]) if dup.any() else None)
        order = np.lexsort((keys[1], keys[0]))
        first = np.unique(np.stack(keys, 1)[order], axis=0, return_index=True)[1]
        sorted_unique = [k[order][first] for k in keys]  # strictly increasing: the fast path
        assert _first_duplicate(sorted_unique) is None


def test_arrow_table_is_the_columns_without_pandas(tmp_path):
    import subprocess
    import sys

    code = (
        "import sys, numpy as np, pyarrow.parquet as pq\n"
        "from ipsw9.io import arrow_table\n"
        "t = arrow_table({'i': np.arange(5), 'f': np.linspace(0, 1, 5)[::-1]})\n"
        f"pq.write_table(t, {str(tmp_path / 'a.parquet')!r})\n"
        "print('pandas' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False"]
    back = pd.read_parquet(tmp_path / "a.parquet")
    assert back["i"].dtype == np.int64
    np.testing.assert_array_equal(back["i"], np.arange(5))
    np.testing.assert_array_equal(back["f"], np.linspace(0, 1, 5)[::-1])
    with pytest.raises(TypeError, match="float64 or int64"):
        from ipsw9.io import arrow_table

        arrow_table({"s": np.arange(3, dtype=np.int32)})


def test_read_mapped_gives_the_maps_bytes_and_names_a_truncated_file(tmp_path):
    ref = np.arange(3 * 5 * 7, dtype="<f4").reshape(3, 5, 7)
    np.save(tmp_path / "a.npy", ref)
    mapped = np.load(tmp_path / "a.npy", mmap_mode="r")
    for k in range(3):  # each plane, from its byte offset in the data
        out = read_mapped(mapped, k * 35 * 4, np.empty((5, 7), "<f4"))
        np.testing.assert_array_equal(out, ref[k])
    tail = read_mapped(mapped, 100 * 4, np.empty(5, "<f4"))
    np.testing.assert_array_equal(tail, ref.ravel()[100:])
    with open(tmp_path / "a.npy", "rb") as fh:
        assert pread_exact(fh.fileno(), 4, mapped.offset + 8, "a.npy") == ref.ravel()[2].tobytes()
        with pytest.raises(OSError, match=r"a\.npy: truncated \(8 bytes at \d+ asked, 4 there\)"):
            pread_exact(fh.fileno(), 8, mapped.offset + 104 * 4, "a.npy")
    with pytest.raises(ValueError, match=r"a\.npy: bytes 400-424 asked of an array of 420"):
        read_mapped(mapped, 100 * 4, np.empty(6, "<f4"))  # one value past the end
    with pytest.raises(ValueError, match="whole C-ordered memory map"):
        read_mapped(mapped[1:], 0, np.empty(5, "<f4"))  # a view keeps its parent's offset
    os.truncate(tmp_path / "a.npy", mapped.offset + 50 * 4)  # shorter than its header says
    with pytest.raises(OSError, match=r"a\.npy: truncated \(80 bytes at \d+ asked, 40 there\)"):
        read_mapped(mapped, 40 * 4, np.empty(20, "<f4"))


def test_arrow_threads_follow_the_jobs_thread_budget(tmp_path):
    """pyarrow reads with its pools only where the process has more than one thread (Snakemake
    sets OMP_NUM_THREADS to a rule's threads); the table is the same either way."""
    import os
    import subprocess
    import sys

    pd.DataFrame(numeric_columns()).to_parquet(tmp_path / "t.parquet", index=False)
    code = ("from ipsw9.io import Column, TableSchema, arrow_threads, read_columns\n"
            f"cols = read_columns({str(tmp_path / 't.parquet')!r}, TableSchema(columns=(\n"
            "    Column('y', 'int'), Column('weight', 'float', nullable=True)),\n"
            "    allow_extra=True), columns=['y', 'weight'])\n"
            "print(arrow_threads(), cols['y'].tobytes().hex(), cols['weight'].tobytes().hex())\n")
    out = {}
    for n in ("1", "2"):
        env = dict(os.environ, OMP_NUM_THREADS=n)
        out[n] = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                check=True, env=env).stdout.split()
    assert out["1"][0] == "False" and out["2"][0] == "True"
    assert out["1"][1:] == out["2"][1:]
