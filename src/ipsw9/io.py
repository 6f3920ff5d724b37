"""Validated, atomic reading and writing of the tables passed between rules.

Every table that crosses a rule boundary is Parquet with a declared :class:`TableSchema`
(column names, dtype kinds, nullability, optional value checks).  Inputs from users may also be
CSV.  Validation failures raise :class:`ValueError` whose message names the file, the column and
the first offending row, so a user can fix their data without reading a traceback.

Writes are atomic: the data go to a temporary file in the destination directory which is renamed
over the target only after it is complete, so an interrupted job never leaves a truncated file
that a later run would mistake for a finished output.
"""

from __future__ import annotations

import contextlib
import csv
import hashlib
import io as _io
import json
import math
import os
import re
import sys
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ipsw9.runlock import RUN_ENV, run_alive

# pandas (which loads pyarrow: ~110 MB and ~0.5 CPU s per process) is imported only by the
# functions that read or write a table, so jobs that never touch one (the seismic tile jobs,
# whose memory budget is seismic.transform.memory_mb) do not load it.
if TYPE_CHECKING:
    import pandas as pd

DtypeKind = Literal["float", "int", "str", "bool", "datetime"]

__all__ = [
    "Column",
    "InputError",
    "OrphanedJobError",
    "TableSchema",
    "arrow_table",
    "arrow_threads",
    "atomic_path",
    "binary_format",
    "check_input_digest",
    "date_order_problem",
    "digest_key",
    "expected_digest",
    "pread_exact",
    "pwrite_all",
    "read_columns",
    "read_csv_checked",
    "read_mapped",
    "read_parquet_checked",
    "read_records",
    "read_table",
    "save_npy",
    "validate_columns",
    "validate_table",
    "write_json",
    "write_table",
]


@dataclass(frozen=True)
class Column:
    """One declared column of a table.

    Parameters
    ----------
    name : column name.
    kind : dtype kind: ``float``, ``int``, ``str``, ``bool`` or ``datetime``.  Integer columns
        read from CSV are accepted for ``float``; ``int`` rejects non-integral floats.
    nullable : whether missing values (NaN/None/NaT) are allowed.
    required : whether the column must be present (optional columns are checked if present).
    check : optional vectorised predicate ``values -> bool array`` (True = valid) applied to the
        non-missing values, e.g. ``lambda v: v > 0``.
    check_doc : what ``check`` demands, used in the error message (e.g. ``"> 0"``).
    allowed : optional set of allowed values (for categorical string columns).
    """

    name: str
    kind: DtypeKind
    nullable: bool = False
    required: bool = True
    check: Callable[[np.ndarray], np.ndarray] | None = field(default=None, compare=False)
    check_doc: str = ""
    allowed: frozenset[Any] | None = None


@dataclass(frozen=True)
class TableSchema:
    """An ordered set of :class:`Column` declarations.

    ``allow_extra`` lets tables carry undeclared columns (user inputs with extra attributes);
    declared tables between rules normally set it to False.
    """

    columns: tuple[Column, ...]
    allow_extra: bool = True
    unique: tuple[str, ...] = ()

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.columns]

    def __getitem__(self, name: str) -> Column:
        for c in self.columns:
            if c.name == name:
                return c
        raise KeyError(name)

    def select(self, names: Sequence[str]) -> TableSchema:
        """The declarations of ``names`` (in this schema's order), for a table read with only
        those columns; ``unique`` is kept where all its keys are among them (a key without
        one of its columns is not one)."""
        keep = set(names)
        return TableSchema(columns=tuple(c for c in self.columns if c.name in keep),
                           allow_extra=self.allow_extra,
                           unique=self.unique if set(self.unique) <= keep else ())


class InputError(ValueError):
    """A user's file is unreadable or invalid; the one-line message names the file (and the row
    and column where there is one).  A script that dies of it prints that line, no traceback
    (the exception hook installed by :mod:`ipsw9`).
    """

    ipsw9_input_error = True

    def __init__(self, message: str) -> None:
        # One short line whatever the file holds: cut echoed cells and names, no line breaks.
        message = message.replace("\r", "\\r").replace("\n", "\\n")
        if len(message) > 400:
            message = message[:380] + f"... ({len(message)} characters)"
        super().__init__(message)


class OrphanedJobError(RuntimeError):
    """A job outlived its Snakemake run; its outputs are not committed."""


def _bad(source: str, column: str, row: int | None, what: str) -> InputError:
    where = f"row {row}" if row is not None else "header"
    return InputError(f"{source}: column '{column}', {where}: {what}")


def _row_label(df: pd.DataFrame, pos: int, one_based_data_row: bool) -> int:
    # Rows are reported as 1-based data rows (line 2 of a CSV is data row 1) so the number
    # matches what a user sees in a spreadsheet; the first data row is row 1.
    return pos + 1 if one_based_data_row else pos


def validate_table(
    df: pd.DataFrame, schema: TableSchema, source: str = "<table>"
) -> pd.DataFrame:
    """Check ``df`` against ``schema`` and return it with declared dtypes coerced.

    Raises
    ------
    ValueError
        naming ``source``, the column and the first bad (1-based data) row for: a missing
        required column, an undeclared column when ``allow_extra`` is False, a value of the wrong
        type, a missing value in a non-nullable column, a value outside ``allowed`` or failing
        ``check``, or a duplicated key of ``unique``.
    """
    out = df.copy()
    _check_column_names(list(out.columns), schema, source)
    for col in schema.columns:
        if col.name not in out.columns:
            continue
        out[col.name] = _coerce(out[col.name], col, source)
    if schema.unique:
        dup = out.duplicated(list(schema.unique), keep="first").to_numpy()
        if dup.any():
            pos = int(np.flatnonzero(dup)[0])
            raise _duplicated_key(source, schema.unique, pos,
                                  [out[k].iloc[pos] for k in schema.unique])
    return out


def _check_column_names(names: Sequence[Any], schema: TableSchema, source: str) -> None:
    """A required column missing, or an undeclared one where ``allow_extra`` is False."""
    missing = [c.name for c in schema.columns if c.required and c.name not in names]
    if missing:
        raise _bad(source, missing[0], None, f"required column missing (have {list(names)})")
    if not schema.allow_extra:
        extra = [c for c in names if c not in schema.names]
        if extra:
            raise _bad(source, str(extra[0]), None, "undeclared column")


def _duplicated_key(source: str, unique: Sequence[str], pos: int, key: Sequence[Any]
                    ) -> ValueError:
    """The error for row ``pos`` (0-based) repeating an earlier row's key ``key``."""
    shown = ", ".join(f"{k}={_scalar(v)!r}" for k, v in zip(unique, key, strict=True))
    return _bad(source, ",".join(unique), pos + 1, f"duplicated key ({shown})")


def _scalar(v: Any) -> Any:
    # numpy scalars print as np.float64(...) under numpy 2; show the plain value to users.
    return v.item() if isinstance(v, np.generic) else v


def _first(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0]) + 1


def _as_float(v: Any) -> Any:
    try:
        return float(v)
    except (TypeError, ValueError):
        return v
    except OverflowError:
        return math.inf if str(v).strip()[:1] != "-" else -math.inf


def _coerce(s: pd.Series, col: Column, source: str) -> pd.Series:
    import pandas as pd

    name = col.name
    isna = s.isna().to_numpy()
    if col.kind in ("float", "int"):
        if s.dtype == bool or pd.api.types.is_bool_dtype(s.dtype):
            raise _bad(source, name, 1, f"expected {col.kind}, got booleans")
        try:
            num = pd.to_numeric(s, errors="coerce")
        except OverflowError:  # an integer literal beyond float range: compare as floats
            num = pd.to_numeric(s.map(_as_float), errors="coerce")
        bad_type = num.isna().to_numpy() & ~isna
        if bad_type.any():
            pos = _first(bad_type)
            raise _bad(
                source, name, pos, f"expected a number, got {s.iloc[pos - 1]!r}"
            )
        values = num.to_numpy(dtype=float, na_value=np.nan)
        _check_numbers(values, isna, col, source)
        if col.kind == "int":
            if isna.any():
                coerced = pd.Series(values, index=s.index).astype("Int64")
            else:
                coerced = pd.Series(values.astype(np.int64), index=s.index)
        else:
            coerced = pd.Series(values, index=s.index, dtype="float64")
    elif col.kind == "str":
        non_str = ~isna & ~s.map(lambda v: isinstance(v, str)).to_numpy(dtype=bool)
        if non_str.any():
            pos = _first(non_str)
            raise _bad(source, name, pos, f"expected text, got {s.iloc[pos - 1]!r}")
        coerced = s.astype(object)
    elif col.kind == "bool":
        if not (pd.api.types.is_bool_dtype(s.dtype) or isna.all()):
            mapped = s.map({True: True, False: False, "true": True, "false": False,
                            "True": True, "False": False})
            bad_type = mapped.isna().to_numpy() & ~isna
            if bad_type.any():
                pos = _first(bad_type)
                raise _bad(source, name, pos, f"expected true/false, got {s.iloc[pos - 1]!r}")
            s = mapped
        coerced = s.astype("boolean") if col.nullable else s
    elif col.kind == "datetime":
        dt = pd.to_datetime(s, errors="coerce")
        bad_type = dt.isna().to_numpy() & ~isna
        if bad_type.any():
            pos = _first(bad_type)
            raise _bad(source, name, pos, f"expected a date, got {s.iloc[pos - 1]!r}")
        coerced = dt
    else:  # pragma: no cover - Literal guards this
        raise TypeError(col.kind)
    if isna.any() and not col.nullable:
        raise _bad(source, name, _first(isna), "missing value where none is allowed")
    if col.allowed is not None:
        bad = ~isna & ~coerced.isin(list(col.allowed)).to_numpy(dtype=bool)
        if bad.any():
            raise _not_allowed(source, col, _first(bad), coerced.iloc[_first(bad) - 1])
    _check_declared(coerced.to_numpy(), ~isna, col, source)
    return coerced


def _check_numbers(values: np.ndarray, isna: np.ndarray, col: Column, source: str) -> None:
    """A number column's checks on its values (float, NaN where missing; an integer array has
    nothing to check): no inf, and for an ``int`` column whole numbers and no missing value
    unless it is nullable."""
    if values.dtype.kind != "f":
        return
    name = col.name
    nonfinite = np.isinf(values)
    if nonfinite.any():
        raise _bad(source, name, _first(nonfinite), "non-finite value (inf)")
    if col.kind == "int":
        frac = ~isna & (np.where(isna, 0.0, values) % 1 != 0)
        if frac.any():
            pos = _first(frac)
            raise _bad(source, name, pos, f"expected an integer, got {_scalar(values[pos - 1])!r}")
        if isna.any() and not col.nullable:
            raise _bad(source, name, _first(isna), "missing value where none is allowed")


def _not_allowed(source: str, col: Column, pos: int, value: Any) -> ValueError:
    return _bad(source, col.name, pos,
                f"value {_scalar(value)!r} not in {sorted(map(str, col.allowed))}")


def _check_declared(vals: np.ndarray, present: np.ndarray, col: Column, source: str) -> None:
    """``col.check`` on the present values of ``vals`` (the whole array when all are present:
    no copy)."""
    if col.check is None:
        return
    ok = np.ones(len(vals), dtype=bool)
    if present.all():
        ok = np.asarray(col.check(vals), dtype=bool)
    elif present.any():
        ok[present] = np.asarray(col.check(vals[present]), dtype=bool)
    if not ok.all():
        pos = _first(~ok)
        raise _bad(source, col.name, pos,
                   f"value {_scalar(vals[pos - 1])!r} fails the check {col.check_doc or 'declared'}")


def validate_columns(
    columns: Mapping[str, np.ndarray], schema: TableSchema, source: str = "<table>"
) -> dict[str, np.ndarray]:
    """:func:`validate_table` for a table held as numeric numpy columns, without pandas.

    For the large tables a job builds itself from arrays (the seismic peaks' gather, 1.8
    million rows): the same checks, in the same order, with the same messages as
    :func:`validate_table` on ``pd.DataFrame(columns)`` (tests/test_io.py compares them), at
    the cost of a few passes over the arrays and without importing pandas (~0.7 CPU s).  The
    ``unique`` key costs one pass where its rows are in strictly increasing order (a gather's
    rows are) and a sort otherwise.

    Parameters
    ----------
    columns : name -> (n,) array, every one the same length; float, integer or boolean.
    schema : the declaration; its columns must be of kind ``float``, ``int`` or ``bool``.

    Returns
    -------
    The columns, declared ones first in the schema's order (float64 / int64 / bool), then any
    extra ones.

    Raises
    ------
    ValueError
        as :func:`validate_table`.
    TypeError
        for text, date or object columns, and nullable integers with missing values (which
        numpy cannot hold): use :func:`validate_table`.
    """
    cols = {str(k): np.asarray(v) for k, v in columns.items()}
    lengths = {v.shape for v in cols.values()}
    if len(lengths) > 1 or any(len(s) != 1 for s in lengths):
        raise ValueError(f"{source}: columns must be 1D and of one length, got shapes {lengths}")
    _check_column_names(list(cols), schema, source)
    out: dict[str, np.ndarray] = {}
    for col in schema.columns:
        if col.name in cols:
            out[col.name] = _coerce_array(cols[col.name], col, source)
    out.update({k: v for k, v in cols.items() if k not in out})
    if schema.unique:
        pos = _first_duplicate([out[k] for k in schema.unique])
        if pos is not None:
            raise _duplicated_key(source, schema.unique, pos, [out[k][pos] for k in schema.unique])
    return out


def arrow_table(columns: Mapping[str, np.ndarray]):
    """A ``pyarrow.Table`` of 1D float64 / int64 numpy columns, zero-copy, without pandas.

    ``pyarrow.table`` and ``pyarrow.array`` ask pandas whether their input is one of its
    objects, which imports it (~0.6 CPU s): the columns go in as Arrow buffers instead.  Other
    dtypes raise TypeError (use ``pyarrow.table``)."""
    import pyarrow as pa

    types = {np.dtype(np.float64): pa.float64(), np.dtype(np.int64): pa.int64()}
    arrays = []
    for name, v in columns.items():
        v = np.ascontiguousarray(v)
        if v.ndim != 1 or v.dtype not in types:
            raise TypeError(f"column '{name}': {v.dtype} {v.shape}; arrow_table takes 1D "
                            "float64 or int64 arrays")
        arrays.append(pa.Array.from_buffers(types[v.dtype], len(v), [None, pa.py_buffer(v)]))
    return pa.Table.from_arrays(arrays, names=[str(k) for k in columns])


def _coerce_array(v: np.ndarray, col: Column, source: str) -> np.ndarray:
    """:func:`_coerce` of one numeric numpy column (its messages, its order of checks)."""
    name = col.name
    kind = v.dtype.kind
    if col.kind not in ("float", "int", "bool") or kind not in "biuf":
        raise TypeError(f"{source}: column '{name}' ({col.kind}, dtype {v.dtype}): "
                        "validate_columns takes numeric columns; use validate_table")
    if col.kind == "bool":
        if kind != "b":  # (validate_table reads 0/1 numbers as booleans: leave that to it)
            raise TypeError(f"{source}: column '{name}' (bool, dtype {v.dtype}): "
                            "validate_columns takes boolean arrays for it; use validate_table")
        return v
    if kind == "b":
        raise _bad(source, name, 1, f"expected {col.kind}, got booleans")
    isna = np.isnan(v) if kind == "f" else np.zeros(v.shape, dtype=bool)
    _check_numbers(v, isna, col, source)
    if col.kind == "int":
        if isna.any():
            raise TypeError(f"{source}: column '{name}' is a nullable integer with missing "
                            "values: use validate_table")
        coerced = v.astype(np.int64, copy=False)
    else:
        coerced = v.astype(np.float64, copy=False)
    if isna.any() and not col.nullable:
        raise _bad(source, name, _first(isna), "missing value where none is allowed")
    if col.allowed is not None:
        bad = ~isna & ~np.isin(coerced, list(col.allowed))
        if bad.any():
            raise _not_allowed(source, col, _first(bad), coerced[_first(bad) - 1])
    _check_declared(coerced, ~isna, col, source)
    return coerced


def _first_duplicate(keys: Sequence[np.ndarray]) -> int | None:
    """0-based index of the first row whose key (the tuple of ``keys``' values) an earlier row
    already has (pandas' ``duplicated(keep="first")``), or None.  One pass when the keys are
    in strictly increasing lexicographic order, else a stable sort."""
    n = len(keys[0])
    if n < 2:
        return None
    # Strictly increasing: at each step the first key that changes goes up.
    decided = np.zeros(n - 1, dtype=bool)
    increasing = np.zeros(n - 1, dtype=bool)
    for k in keys:
        a, b = k[:-1], k[1:]
        new = ~decided & (a != b)
        increasing |= new & (a < b)
        decided |= new
    if increasing.all():
        return None
    order = np.lexsort(tuple(reversed(keys)))  # stable: equal keys stay in row order
    same = np.ones(n - 1, dtype=bool)
    for k in keys:
        s = k[order]
        same &= s[1:] == s[:-1]
    if not same.any():
        return None
    return int(order[1:][same].min())  # a later member of each run of equal keys


def read_table(
    path: str | os.PathLike[str],
    schema: TableSchema | None = None,
    *,
    columns: Sequence[str] | None = None,
) -> pd.DataFrame:
    """Read a Parquet or CSV table (by suffix) and validate it against ``schema``.

    CSV is read with pandas' defaults; line endings CR, LF and CRLF are all accepted.
    """
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such file")
    suffix = p.suffix.lower()
    if suffix in (".parquet", ".pq"):
        df = read_parquet_checked(p, columns=columns)
    elif suffix in (".csv", ".txt", ".tsv"):
        df = read_csv_checked(p, sep="\t" if suffix == ".tsv" else ",", usecols=columns)
    else:
        raise InputError(f"{p}: unsupported table format '{suffix}' (use .parquet or .csv)")
    if schema is not None:
        df = validate_table(df, schema, source=str(p))
    return df


# First bytes of formats a user may hand over under the wrong name.
_MAGIC = {b"PAR1": "a Parquet file", b"\x93NUMPY": "a NumPy .npy file", b"PK\x03\x04":
          "a zip archive (an .xlsx workbook?)", b"\x1f\x8b": "a gzip archive",
          b"\xd0\xcf\x11\xe0": "an old Excel/Office file", b"%PDF": "a PDF"}


def binary_format(head: bytes) -> str | None:
    """What a file starting with ``head`` is, if a known binary format (else None)."""
    for magic, what in _MAGIC.items():
        if head.startswith(magic):
            return what
    return None


#: Environment variable holding ``{digest_key(path): SHA-256}`` of the user files a job reads,
#: as hashed when the run's DAG was built (``reading()`` in ``workflow/rules/provenance.smk``).
INPUT_DIGESTS_ENV = "IPSW9_INPUT_SHA256"


def digest_key(path: str | os.PathLike[str]) -> str:
    """How :data:`INPUT_DIGESTS_ENV` names a file: its resolved path relative to the working
    directory when it lies inside it (so no local absolute path reaches the job's command or
    the report), else its resolved absolute path."""
    full = Path(path).resolve()
    try:
        return full.relative_to(Path.cwd().resolve()).as_posix()
    except ValueError:
        return str(full)


def expected_digest(path: str | os.PathLike[str]) -> str | None:
    """The SHA-256 this run recorded for ``path`` when it started, if any."""
    text = os.environ.get(INPUT_DIGESTS_ENV)
    if not text:
        return None
    return json.loads(text).get(digest_key(path))


def check_input_digest(path: str | os.PathLike[str], data: bytes | None = None) -> str:
    """SHA-256 of a user file as read now (``data``: the bytes read), checked against the run's.

    Raises :class:`InputError` when the file no longer holds what it held when the run started
    (replaced mid-run): the numbers computed from it would not belong to the recorded hash.
    """
    if data is not None:
        digest = hashlib.sha256(data).hexdigest()
    else:
        h = hashlib.sha256()
        with open(path, "rb") as fh:
            while block := fh.read(1 << 20):
                h.update(block)
        digest = h.hexdigest()
    expected = expected_digest(path)
    if expected is not None and digest != expected:
        raise InputError(f"{path}: changed since this run started (SHA-256 {digest[:12]}..., "
                         f"recorded {expected[:12]}...); rerun to use the new content")
    return digest


def date_order_problem(ordinal: np.ndarray, unit: str = "month") -> tuple[int, str] | None:
    """First position breaking a consecutive, increasing calendar, and what breaks it.

    ``ordinal`` are integer periods (e.g. ``year * 12 + month``) in file order.  Returns
    ``(position, text)`` for the first repeated or out-of-order period (reported before gaps,
    since a swap also looks like a gap), else for the first gap, else None.
    """
    step = np.diff(np.asarray(ordinal, dtype=np.int64))
    back = np.flatnonzero(step <= 0)
    if back.size:
        k = int(back[0])
        return k + 1, ("repeats the previous date" if step[k] == 0 else
                       "comes before the previous date (rows out of order)")
    gap = np.flatnonzero(step > 1)
    if gap.size:
        k = int(gap[0])
        return k + 1, f"skips {int(step[k]) - 1} {unit}(s)"
    return None


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__)[:200]


def read_csv_checked(path: str | os.PathLike[str], *, encoding: str = "utf-8",
                     **kwargs: Any) -> pd.DataFrame:
    """``pandas.read_csv`` of a user's file, with one-line :class:`InputError` s naming it.

    Refused: an empty file, a file that is another format under a text name (Parquet, npy, zip,
    ...), bytes that are not ``encoding`` (the line is named), a header naming a column twice
    (pandas would silently rename the second ``x.1``), rows with more fields than the header
    (the line is named), and anything else the parser rejects.
    """
    import pandas as pd

    p = Path(path)
    raw = p.read_bytes()
    if expected_digest(p) is not None:
        check_input_digest(p, raw)  # the bytes parsed are the bytes the run recorded
    if not raw.strip():
        raise InputError(f"{p}: empty file (no header, no rows)")
    what = binary_format(raw[:8])
    if what or b"\0" in raw[:65536]:
        raise InputError(f"{p}: not a CSV text file ({what or 'binary data'})")
    try:
        text = raw.decode(encoding)
    except UnicodeDecodeError as e:
        line = raw.count(b"\n", 0, e.start) + 1
        raise InputError(f"{p}: line {line}: byte 0x{raw[e.start]:02x} is not {encoding} text "
                         f"(save the file as {encoding.upper()})") from None
    sep = kwargs.get("sep", ",")
    if kwargs.get("header", "infer") is not None and "names" not in kwargs and len(sep) == 1:
        records = csv.reader(_io.StringIO(text, newline=None), delimiter=sep)
        try:
            names = [n.strip() for n in next(records, [])]
            err = _duplicate_name_error(p, [n for n in names if n])  # (pandas names blanks)
            if err is not None:
                raise err
            for rec in records:
                if rec and len(rec) != len(names):
                    raise InputError(f"{p}: line {records.line_num}: {len(rec)} fields where the "
                                     f"header has {len(names)} (a ragged row)")
        except csv.Error as e:
            raise InputError(f"{p}: line {records.line_num}: {e}") from None
    try:
        return pd.read_csv(_io.StringIO(text), **kwargs)
    except pd.errors.ParserError as e:
        m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", str(e))
        if m:
            raise InputError(f"{p}: line {m.group(2)}: {m.group(3)} fields where the header has "
                             f"{m.group(1)} (a ragged row)") from None
        raise InputError(f"{p}: not readable as CSV: {_first_line(e)}") from None
    except pd.errors.EmptyDataError:
        raise InputError(f"{p}: empty file (no header, no rows)") from None
    except (ValueError, TypeError, OverflowError) as e:
        raise InputError(f"{p}: not readable as CSV: {_first_line(e)}") from None


def _check_parquet_file(p: Path) -> None:
    """One-line :class:`InputError` s for a file that cannot be Parquet: empty, another
    format, no footer; and its recorded digest, where ``data/sources.yaml`` has one."""
    with open(p, "rb") as fh:
        head = fh.read(8)
        fh.seek(0, os.SEEK_END)
        size = fh.tell()
        fh.seek(max(0, size - 4))
        tail = fh.read(4)
    if size == 0:
        raise InputError(f"{p}: empty file")
    if not head.startswith(b"PAR1"):
        what = binary_format(head) or ("text (a CSV file? name it .csv)"
                                     if all(32 <= b < 127 or b in (9, 10, 13) for b in head)
                                     else "not Parquet")
        raise InputError(f"{p}: not a Parquet file ({what})")
    if tail != b"PAR1":
        raise InputError(f"{p}: truncated Parquet file (no footer)")
    if expected_digest(p) is not None:
        check_input_digest(p)


def _duplicate_name_error(p: Path, names: Sequence[Any]) -> InputError | None:
    """The one-line error of a header that names a column twice (the first name seen twice),
    shared by the CSV and Parquet readers; None where every name is unique."""
    seen: set[str] = set()
    for name in map(str, names):
        if name in seen:
            return InputError(f"{p}: header: column name '{name[:60]}' appears more than once")
        seen.add(name)
    return None


def read_parquet_checked(path: str | os.PathLike[str],
                         columns: Sequence[str] | None = None) -> pd.DataFrame:
    """``pandas.read_parquet`` of a user's file, with one-line :class:`InputError` s naming it
    (empty, another format, truncated or corrupt, a column name twice)."""
    import pandas as pd

    p = Path(path)
    _check_parquet_file(p)
    try:
        df = pd.read_parquet(p, columns=list(columns) if columns else None,
                             use_threads=arrow_threads())
    except Exception as e:  # pyarrow raises many types (ArrowInvalid, OSError, ...)
        raise InputError(f"{p}: corrupt Parquet file: {_first_line(e)}") from None
    err = _duplicate_name_error(p, df.columns)
    if err is not None:
        raise err
    return df


def arrow_threads() -> bool:
    """Whether pyarrow may read with its thread pools: only where the process has more than
    one thread to use.  Arrow's CPU count follows ``OMP_NUM_THREADS``, which Snakemake sets to
    a rule's ``threads`` (1 for most jobs).  A first read of F3's ``peaks.parquet`` (1.8
    million rows) in eight fresh processes each: 0.12-0.19 CPU s single-threaded, 0.12-0.88
    with the pools (means 0.15 and 0.28: their start-up and the allocator's page churn; the
    benchmark's fourteenth round).  The same table either way."""
    import pyarrow as pa

    return pa.cpu_count() > 1


def _parquet_path(path: str | os.PathLike[str], reader: str) -> Path:
    """``path`` checked at the door for the pandas-free readers (``reader`` names the one):
    it exists, is named as Parquet and looks like it (:func:`_check_parquet_file`)."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"{p}: no such file")
    if p.suffix.lower() not in (".parquet", ".pq"):
        raise InputError(f"{p}: {reader} reads Parquet tables; use read_table")
    _check_parquet_file(p)
    return p


def _parquet_columns(pf: Any) -> list[str]:
    """The column names of an open ``pyarrow.parquet.ParquetFile`` as pandas reads them: a
    stored index is not a column (a range index is stored as metadata only)."""
    index = [c for c in (pf.schema_arrow.pandas_metadata or {}).get("index_columns", [])
             if isinstance(c, str)]
    return [n for n in pf.schema_arrow.names if n not in index]


def read_columns(path: str | os.PathLike[str], schema: TableSchema, *,
                 columns: Sequence[str] | None = None) -> dict[str, np.ndarray]:
    """``columns`` (default or empty: all, as pandas reads them: a stored index is not a
    column) of a Parquet table as validated numpy columns (:func:`validate_columns`), without
    pandas.

    What :func:`read_table` gives for those columns, the same values, dtypes and error
    messages (tests/test_io.py; integers beyond 2**53, which ``validate_table`` passes through
    float64, come back exact), without a DataFrame: the seismic chapter's jobs read
    ``peaks.parquet`` (1.8 million rows on F3) this way, 0.5-1 CPU s less each than through
    pandas (its import, the frame's copies, ``duplicated``).  Read by ``pyarrow.parquet.
    ParquetFile`` and turned into numpy from the Arrow buffers (:func:`_numpy_column`):
    pyarrow's ``read_table`` and ``to_numpy`` import pandas.  Everything else goes through
    :func:`read_table`, for its messages: a file pyarrow cannot open, a column name twice in
    the file or in ``columns``, a column asked for that the file lacks, a column that is not
    numeric or an integer column with missing values (which numpy cannot hold; the columns are
    then what pandas' ``to_numpy`` gives: object arrays for text and such integers).
    """
    import pyarrow.parquet as pq

    p = _parquet_path(path, "read_columns")
    asked = list(columns) if columns else None
    table = None
    try:
        with pq.ParquetFile(p) as pf:
            names = _parquet_columns(pf)
            if len(set(names)) == len(names) and (asked is None or (
                    len(set(asked)) == len(asked) and set(asked) <= set(names))):
                table = pf.read(columns=asked or names, use_threads=arrow_threads())
    except MemoryError:
        raise
    except Exception:  # pyarrow raises many types: read_table names the problem
        table = None
    if table is not None and all(_numpy_holds(c.type, c.null_count) for c in table.columns):
        cols = {name: _numpy_column(table.column(i)) for i, name in enumerate(table.column_names)}
        del table
        try:
            out = validate_columns(cols, schema, source=str(p))
        except TypeError:  # (what validate_columns leaves to validate_table)
            pass
        else:
            return {name: out[name] for name in cols}  # the table's order, as read_table's

    df = read_table(p, schema, columns=asked)
    return {name: df[name].to_numpy(copy=True) for name in df.columns}


def read_records(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """A small Parquet table's rows as dicts (column name to Python value; a stored pandas
    index is not a column), read by pyarrow without pandas: for a job that needs a few values
    of a table between rules (validated where it was written) and not pandas' import (~0.5
    CPU s).  The same values as ``pandas.read_parquet(path).to_dict("records")`` (missing
    values None, not NaN; tests/test_io.py); a file that is not Parquet, or that pyarrow
    cannot read, is one :class:`InputError` line, as :func:`read_table` words it."""
    import pyarrow.parquet as pq

    p = _parquet_path(path, "read_records")
    try:
        with pq.ParquetFile(p) as pf:
            names = _parquet_columns(pf)
            err = _duplicate_name_error(p, names)
            if err is not None:
                raise err
            return pf.read(columns=names, use_threads=arrow_threads()).to_pylist()
    except (MemoryError, InputError):
        raise
    except Exception as e:  # pyarrow raises many types (ArrowInvalid, OSError, ...)
        raise InputError(f"{p}: corrupt Parquet file: {_first_line(e)}") from None


def _numpy_column(column: Any) -> np.ndarray:
    """A numeric Arrow column (chunked; floats, integers, booleans: :func:`_numpy_holds`) as
    the numpy array pandas reads it as (missing floats NaN), from its buffers."""
    import pyarrow as pa

    typ = column.type
    if pa.types.is_boolean(typ):
        dtype = np.dtype(bool)
    else:
        kind = "f" if pa.types.is_floating(typ) else "i" if pa.types.is_signed_integer(typ) else "u"
        dtype = np.dtype(f"<{kind}{typ.bit_width // 8}")
    parts = [np.empty(0, dtype)]
    for chunk in column.chunks:
        n, at = len(chunk), chunk.offset
        if n == 0:
            continue
        validity, data = chunk.buffers()[:2]
        if dtype.kind == "b":  # bit-packed, least significant bit first
            bits = np.unpackbits(np.frombuffer(data, np.uint8), bitorder="little")
            parts.append(bits[at:at + n].astype(bool))
            continue
        values = np.frombuffer(data, dtype, count=n, offset=at * dtype.itemsize)
        if chunk.null_count:  # floats only (_numpy_holds): NaN where the validity bit is 0
            valid = np.unpackbits(np.frombuffer(validity, np.uint8), bitorder="little")
            values = np.where(valid[at:at + n].astype(bool), values, np.nan).astype(dtype)
        parts.append(values)
    return np.concatenate(parts)  # (a copy: writable, as pandas' columns are)


def _numpy_holds(arrow_type: Any, null_count: int) -> bool:
    """Whether an Arrow column converts to a numeric numpy array as pandas reads it: floats
    (missing values NaN), and integers and booleans without missing values."""
    import pyarrow as pa

    if pa.types.is_floating(arrow_type):
        return True
    return (pa.types.is_integer(arrow_type) or pa.types.is_boolean(arrow_type)) and (
        null_count == 0)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` if the block succeeds.

    On any exception the temporary file is removed and the target is left untouched.  A job
    whose Snakemake run has died (``kill -9``; see :mod:`ipsw9.runlock`) does not commit: it
    raises :class:`OrphanedJobError` instead, so a late orphan never replaces a newer result.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp" + target.suffix,
                               dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        # mkstemp creates 0600 files; give the result the permissions a plain open() would.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp_path, 0o666 & ~umask)
        if not run_alive():
            raise OrphanedJobError(f"{target}: not written, the Snakemake run of this job "
                                   f"({os.environ.get(RUN_ENV)}) is gone")
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def write_table(
    df: pd.DataFrame,
    path: str | os.PathLike[str],
    schema: TableSchema | None = None,
) -> Path:
    """Validate ``df`` against ``schema`` and write it atomically as Parquet.

    Column order follows the schema (declared columns first).  The index is not written.
    """
    p = Path(path)
    if schema is not None:
        df = validate_table(df, schema, source=str(p))
        ordered = [c for c in schema.names if c in df.columns]
        df = df[ordered + [c for c in df.columns if c not in ordered]]
    with atomic_path(p) as tmp:
        df.reset_index(drop=True).to_parquet(tmp, index=False, engine="pyarrow")
    return p


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    pd = sys.modules.get("pandas")  # a Timestamp exists only where pandas is loaded
    if pd is not None and isinstance(obj, pd.Timestamp):
        return obj.isoformat()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _finite(obj: Any) -> Any:
    # JSON has no NaN/Infinity; write null so every parser accepts the file.
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {str(k): _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _finite(obj.tolist())
    return obj


def write_json(obj: Any, path: str | os.PathLike[str]) -> Path:
    """Write ``obj`` as indented JSON atomically; numpy scalars/arrays allowed, NaN -> null."""
    p = Path(path)
    with atomic_path(p) as tmp:
        tmp.write_text(json.dumps(_finite(obj), indent=2, sort_keys=False,
                                  default=_json_default) + "\n")
    return p


def read_json(path: str | os.PathLike[str]) -> Any:
    """Read a JSON file (UTF-8); an unreadable or invalid file raises :class:`InputError`
    naming it and the line and column of the first error."""
    p = Path(path)
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise InputError(f"{p}: not valid JSON at line {exc.lineno}, column {exc.colno}: "
                         f"{exc.msg}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot be read ({_first_line(exc)})") from None


def save_npy(array: np.ndarray, path: str | os.PathLike[str]) -> Path:
    """Save an array as ``.npy`` atomically."""
    p = Path(path)
    with atomic_path(p) as tmp, open(tmp, "wb") as fh:
        np.save(fh, np.asarray(array))
    return p


def pread_exact(fd: int, n: int, offset: int, name: str | os.PathLike[str]) -> bytes:
    """``n`` bytes at byte ``offset`` of the open file ``fd`` (called ``name`` in the error),
    or an ``OSError`` if the file ends before them (one read: for the few bytes of a value,
    which a regular file returns whole)."""
    data = os.pread(fd, n, offset)
    if len(data) != n:
        raise OSError(f"{name}: truncated ({n} bytes at {offset} asked, {len(data)} there)")
    return data


def pwrite_all(fd: int, data: np.ndarray, offset: int) -> None:
    """Write the bytes of the C-contiguous array ``data`` at ``offset`` of file ``fd``, all of
    them: a positioned write may write fewer than asked, so it goes on until done."""
    view = memoryview(data).cast("B")
    while view.nbytes:
        n = os.pwrite(fd, view, offset)
        view, offset = view[n:], offset + n


def read_mapped(source: np.memmap, byte_offset: int, out: np.ndarray) -> np.ndarray:
    """Fill C-contiguous ``out`` with the bytes of the memory-mapped array ``source`` from
    ``byte_offset`` (counted from its data's start), by positioned reads of its file.

    What a slice of the map would give, without the map's pages: those stay in the process's
    resident set once touched (and the kernel maps 64 KB or more around each fault), so a job
    that reads a large file piece by piece through a map ends up holding the file.
    ``source`` must be a whole C-ordered map (``np.load(..., mmap_mode="r")``), not a view of
    one: a view keeps its parent's offset."""
    import mmap

    if not isinstance(source.base, mmap.mmap) or not source.flags.c_contiguous:
        raise ValueError(f"{source.filename}: read_mapped needs a whole C-ordered memory map, "
                         "not a view or a Fortran-ordered array")
    view = memoryview(out).cast("B")
    if byte_offset < 0 or byte_offset + view.nbytes > source.nbytes:
        raise ValueError(f"{source.filename}: bytes {byte_offset}-{byte_offset + view.nbytes} "
                         f"asked of an array of {source.nbytes}")
    with open(source.filename, "rb", buffering=0) as fh:
        at, got = source.offset + byte_offset, 0
        while got < view.nbytes:  # a regular file gives it all at once; a short read goes on
            n = os.preadv(fh.fileno(), [view[got:]], at + got)
            if n == 0:
                raise OSError(f"{source.filename}: truncated ({view.nbytes} bytes at {at} "
                              f"asked, {got} there)")
            got += n
    return out
