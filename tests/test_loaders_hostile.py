"""Every loader of a user's file against hostile input (issue 13, items 5 and 6).

First the specific attacks of the issue, each a clear error naming the file (and row/line and
column); then a property-based fuzz suite: random corruptions of a valid file of each format
give either a valid result or ONE error line naming the file -- never a traceback from deep
inside (KeyError, IndexError, LinAlgError, "could not broadcast", ...).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.equity.french import industry_panel, sp500_panel
from ipsw9.equity.panel import load_panel
from ipsw9.footwear.tables import read_path
from ipsw9.io import InputError, read_table
from ipsw9.reservoir.data import load_poseidon, prepare_dataset
from ipsw9.seismic.data import load_image

# --- valid files of every format a user may hand over ----------------------------------------


def months(n: int, start: str = "2000-01") -> pd.DatetimeIndex:
    return pd.date_range(start, periods=n, freq="ME")


def write_dinosaurs(p: Path) -> None:
    rng = np.random.default_rng(0)
    n = 12
    pd.DataFrame({"taxon": [f"t{i}" for i in range(n)],
                  "group": ["biped", "quadruped"] * (n // 2),
                  "tail_length_m": rng.uniform(1, 10, n), "leg_length_m": rng.uniform(0.5, 3, n),
                  "tail_radius_m": rng.uniform(0.05, 0.5, n)}).to_csv(p, index=False)


def write_path(p: Path) -> None:
    t = np.linspace(0, 0.6, 20)
    pd.DataFrame({"t": t, "x": 0.2 * t, "y": 0.0 * t, "z": 0.01 * np.sin(t), "roll": 0.0 * t,
                  "pitch": 0.3 * np.sin(5 * t), "yaw": 0.0 * t}).to_csv(p, index=False)


def write_french(p: Path) -> None:
    rng = np.random.default_rng(1)
    m = months(30, "2000-01")
    assets = ["Food", "Beer", "Smoke", "Games"]

    def table(title: str, values: np.ndarray, keys: list[str]) -> str:
        rows = [f"{k},{','.join(f'{v:.2f}' for v in row)}" for k, row in zip(keys, values)]
        return f"  {title}\n,{','.join(assets)}\n" + "\n".join(rows) + "\n\n"

    mk = [d.strftime("%Y%m") for d in m]
    text = "This file was created using a synthetic CRSP database.\n\n"
    text += table("Average Value Weighted Returns -- Monthly", rng.normal(1, 5, (30, 4)), mk)
    text += table("Average Equal Weighted Returns -- Monthly", rng.normal(1, 5, (30, 4)), mk)
    text += table("Number of Firms in Portfolios", np.full((30, 4), 20.0), mk)
    text += table("Average Firm Size", rng.uniform(100, 900, (30, 4)), mk)
    text += table("Sum of BE / Sum of ME", rng.uniform(0.3, 1.2, (4, 4)),
                  ["1999", "2000", "2001", "2002"])
    p.write_text(text)


def write_sp500(p: Path) -> None:
    rng = np.random.default_rng(2)
    df = pd.DataFrame(rng.normal(0.01, 0.05, (30, 5)), columns=[f"S{i}" for i in range(5)])
    df.insert(0, "sp500_dates", months(30).strftime("%Y-%m"))
    df.to_csv(p, index=False)


def write_panel(p: Path) -> None:
    rng = np.random.default_rng(3)
    rows = [(d, f"A{a}", rng.normal(0.01, 0.05), rng.normal(), rng.normal())
            for d in months(12) for a in range(5)]
    pd.DataFrame(rows, columns=["date", "asset", "return", "f1", "f2"]).to_csv(p, index=False)


def write_poseidon(p: Path) -> None:
    rng = np.random.default_rng(4)
    frames = []
    for w in range(3):
        twt = 2000 + 0.5 * np.arange(160)
        n = len(twt)
        frames.append(pd.DataFrame({
            "well_id": f"well_0{w}", "twt": twt, "rhob": rng.uniform(2, 2.6, n),
            "vp": rng.uniform(2500, 4500, n), "vs": rng.uniform(1200, 2500, n),
            "seis_near": rng.normal(0, 1e4, n), "seis_mid": rng.normal(0, 1e4, n),
            "seis_far": rng.normal(0, 1e4, n), "bg_vel": rng.uniform(3000, 5000, n)}))
    pd.concat(frames).to_csv(p, index=False)


def write_reservoir(p: Path) -> None:
    rng = np.random.default_rng(5)
    n = 15
    pd.DataFrame({"well": np.repeat(["W1", "W2", "W3"], n), "time_ms": np.tile(np.arange(n) * 4.0, 3),
                  "velocity": rng.uniform(2000, 4000, 3 * n), "a1": rng.normal(size=3 * n),
                  "a2": rng.normal(size=3 * n)}).to_csv(p, index=False)


def write_npy(p: Path) -> None:
    np.save(p, np.random.default_rng(6).standard_normal((24, 20)).astype(np.float32))


def write_segy(p: Path) -> None:
    import segyio

    segyio.tools.from_array2D(str(p), np.random.default_rng(7).standard_normal(
        (20, 24)).astype(np.float32), dt=4000)


def write_ascii(p: Path) -> None:  # OpendTect ASCII export: inline crossline samples...
    a = np.random.default_rng(8).standard_normal((24, 20))
    p.write_text("".join(f"362 {300 + i} " + " ".join(f"{v:.5f}" for v in row) + "\n"
                         for i, row in enumerate(a)))


def load_reservoir(p: Path):  # as scripts/reservoir/prepare.py does
    return prepare_dataset(read_table(p), source=str(p), target="velocity", well_column="well",
                           time_column="time_ms", features=None, coordinates=None,
                           min_samples_per_well=10, drop_bad_rows=False)


LOADERS: dict[str, tuple[str, Callable[[Path], None], Callable[[Path], object]]] = {
    "dinosaurs": ("measurements.csv", write_dinosaurs, lambda p: read_table(p, MEASUREMENTS)),
    "footwear": ("path.csv", write_path, read_path),
    "french": ("49_Industry_Portfolios.CSV", write_french,
               lambda p: industry_panel(p, weighting="value")),
    "sp500": ("sp500_rets.csv", write_sp500, sp500_panel),
    "panel": ("panel.csv", write_panel, load_panel),
    "poseidon": ("wells.csv", write_poseidon,
                 lambda p: load_poseidon(p, resample_ms=4.0, target="vp",
                                         attributes=["integrated_near", "integrated_mid",
                                                     "integrated_far", "envelope_mid",
                                                     "bg_vel"])),
    "reservoir": ("attributes.csv", write_reservoir, load_reservoir),
    "seismic_npy": ("section.npy", write_npy, load_image),
    "seismic_segy": ("section.sgy", write_segy, load_image),
    "seismic_ascii": ("line.ascii", write_ascii, load_image),
}


def valid_file(tmp_path: Path, name: str) -> Path:
    fname, write, _ = LOADERS[name]
    p = tmp_path / fname
    write(p)
    return p


def one_line_naming(p: Path, err: BaseException) -> str:
    text = str(err)
    assert isinstance(err, ValueError), f"{type(err).__name__} from deep inside: {text[:300]}"
    assert str(p) in text, f"error does not name the file: {text[:300]}"
    assert "\n" not in text and len(text) < 600, f"not one short line: {text[:600]!r}"
    return text


def expect_error(name: str, p: Path, *patterns: str) -> str:
    with pytest.raises(ValueError) as err:
        LOADERS[name][2](p)
    text = one_line_naming(p, err.value)
    for pat in patterns:
        assert re.search(pat, text), f"{pat!r} not in {text!r}"
    return text


@pytest.mark.parametrize("name", list(LOADERS))
def test_the_valid_files_load(tmp_path, name):
    assert LOADERS[name][2](valid_file(tmp_path, name)) is not None


# --- 5: silent corruption that used to exit 0 ---------------------------------------------------

def _edit_csv(p: Path, fn) -> None:
    df = pd.read_csv(p)
    fn(df)
    df.to_csv(p, index=False)


def test_5_poseidon_twt_overflow_is_an_error_naming_row_and_column(tmp_path):
    p = valid_file(tmp_path, "poseidon")
    _edit_csv(p, lambda d: d.__setitem__("twt", d["twt"].where(d.index != 7, 1e308)))
    expect_error("poseidon", p, r"column 'twt', row 8", r"1e\+308")


def test_5_poseidon_time_gap_is_an_error(tmp_path):
    p = valid_file(tmp_path, "poseidon")
    df = pd.read_csv(p)
    df = df.drop(index=range(40, 50)).reset_index(drop=True)  # 5 ms missing in well_00
    df.to_csv(p, index=False)
    expect_error("poseidon", p, r"column 'twt', row 41", "well_00", "gap")


def _french_lines(p: Path) -> list[str]:
    return p.read_text().splitlines()


@pytest.mark.parametrize(("edit", "what"), [
    (lambda ls, i: ls.__setitem__(slice(i, i + 2), [ls[i + 1], ls[i]]), "out of order"),
    (lambda ls, i: ls.insert(i, ls[i]), "repeats"),
    (lambda ls, i: ls.__setitem__(i, ls[i - 1]), "repeats"),
    (lambda ls, i: ls.pop(i), "skips 1 month"),
])
def test_5_french_swapped_duplicated_or_missing_months_are_errors(tmp_path, edit, what):
    p = valid_file(tmp_path, "french")
    lines = _french_lines(p)
    i = next(k for k, ln in enumerate(lines) if ln.startswith("200005"))
    edit(lines, i)
    p.write_text("\n".join(lines) + "\n")
    expect_error("french", p, r"line \d+", what)


@pytest.mark.parametrize("value", ["inf", "-150.00"])
def test_5_french_inf_or_below_minus_100_percent_returns_are_errors(tmp_path, value):
    p = valid_file(tmp_path, "french")
    lines = _french_lines(p)
    i = next(k for k, ln in enumerate(lines) if ln.startswith("200003"))
    f = lines[i].split(",")
    f[2] = value
    lines[i] = ",".join(f)
    p.write_text("\n".join(lines) + "\n")
    expect_error("french", p, rf"line {i + 1}", "column 'Beer'")


@pytest.mark.parametrize(("edit", "what"), [
    (lambda d: d.iloc[[0, 1, 3, 2, *range(4, len(d))]], "out of order"),
    (lambda d: d.iloc[[0, 1, 2, 2, *range(3, len(d))]], "repeats"),
    (lambda d: d.drop(index=3), "skips 1 month"),
])
def test_5_sp500_swapped_duplicated_or_missing_months_are_errors(tmp_path, edit, what):
    p = valid_file(tmp_path, "sp500")
    edit(pd.read_csv(p)).to_csv(p, index=False)
    expect_error("sp500", p, r"column 'sp500_dates', row 4", what)


@pytest.mark.parametrize("value", [math.inf, -1.5, 1e308])
def test_5_sp500_impossible_returns_are_errors(tmp_path, value):
    p = valid_file(tmp_path, "sp500")
    _edit_csv(p, lambda d: d.__setitem__("S3", d["S3"].where(d.index != 5, value)))
    expect_error("sp500", p, r"row 6", "column 'S3'")


def test_5_all_missing_or_single_asset_panels_are_errors(tmp_path):
    p = valid_file(tmp_path, "panel")
    df = pd.read_csv(p)
    df.assign(**{"return": np.nan}).to_csv(p, index=False)
    expect_error("panel", p, "every return is missing")
    df[df["asset"] == "A0"].to_csv(p, index=False)
    expect_error("panel", p, "1 asset")
    q = valid_file(tmp_path, "sp500")
    pd.read_csv(q)[["sp500_dates", "S0"]].to_csv(q, index=False)
    expect_error("sp500", q, "1 asset")


# --- 6: errors name the user's file, row and column; parsers wrapped -----------------------------

def test_6_extreme_finite_values_name_file_row_and_column(tmp_path):
    p = valid_file(tmp_path, "dinosaurs")
    _edit_csv(p, lambda d: d.__setitem__("leg_length_m", d["leg_length_m"].where(d.index != 3,
                                                                                  1e308)))
    expect_error("dinosaurs", p, r"column 'leg_length_m', row 4")
    q = tmp_path / "big.npy"
    a = np.random.default_rng(0).standard_normal((20, 20))
    a[5, 6] = 1e39  # finite in float64, inf once cast to float32
    np.save(q, a)
    expect_error("seismic_npy", q, r"row 5, column 6")
    np.save(q, np.ones((4, 4)) * np.arange(4))
    expect_error("seismic_npy", q, "too small")


CSV_LOADERS = [n for n, (f, _, _) in LOADERS.items() if f.lower().endswith(".csv")]


@pytest.mark.parametrize("name", CSV_LOADERS)
@pytest.mark.parametrize(("corrupt", "pattern"), [
    (lambda b: b"", "empty"),
    (lambda b: b.replace(b"\n", b"\n\xff\xfe", 1) if b.count(b"\n") > 3 else b"\xff", "not|UTF"),
    (lambda b: b"PAR1" + b[4:], "Parquet"),
], ids=["empty", "non-utf8", "parquet-named-csv"])
def test_6_every_csv_loader_names_the_file_for_broken_files(tmp_path, name, corrupt, pattern):
    if name == "french" and pattern.startswith("not"):
        pytest.skip("Kenneth French files are Latin-1 text: any byte is valid")
    p = valid_file(tmp_path, name)
    p.write_bytes(corrupt(p.read_bytes()))
    expect_error(name, p, pattern)


@pytest.mark.parametrize("name", ["dinosaurs", "footwear", "sp500", "panel", "poseidon",
                                  "reservoir"])
def test_6_duplicate_headers_and_ragged_rows_are_named(tmp_path, name):
    p = valid_file(tmp_path, name)
    lines = p.read_text().splitlines()
    first = lines[0].split(",")
    p.write_text("\n".join([",".join([*first[:-1], first[1]]), *lines[1:]]) + "\n")
    expect_error(name, p, "appears more than once")
    p.write_text("\n".join([*lines[:3], lines[3] + ",9", *lines[4:]]) + "\n")
    expect_error(name, p, r"line 4", "ragged")


def test_6_a_csv_named_parquet_and_a_truncated_parquet_are_named(tmp_path):
    src = valid_file(tmp_path, "dinosaurs")
    p = tmp_path / "measurements.parquet"
    p.write_bytes(src.read_bytes())
    with pytest.raises(InputError, match=r"not a Parquet file .*CSV"):
        read_table(p, MEASUREMENTS)
    pd.read_csv(src).to_parquet(p)
    p.write_bytes(p.read_bytes()[:-30])
    with pytest.raises(InputError, match="truncated Parquet"):
        read_table(p, MEASUREMENTS)


def test_6_a_bad_user_file_ends_a_script_with_one_line_not_a_traceback(tmp_path):
    import subprocess
    import sys

    root = Path(__file__).resolve().parents[1]
    p = valid_file(tmp_path, "dinosaurs")
    p.write_text(p.read_text().replace("biped", "biped,extra", 1))
    proc = subprocess.run([sys.executable, str(root / "scripts" / "dinosaurs" / "validate.py"),
                           "--params", '{"drop_bad_rows": false}', "--measurements", str(p),
                           "--valid", str(tmp_path / "o.parquet"),
                           "--dropped", str(tmp_path / "d.parquet")],
                          capture_output=True, text=True, timeout=60,
                          env={"PYTHONPATH": str(root / "src"), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 1
    assert proc.stderr.strip().splitlines()[-1].startswith(f"error: {p}: line 2")
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "o.parquet").exists()


# --- fuzz: random corruptions of valid files ------------------------------------------------------

CELLS = ["", "nan", "NaN", "inf", "-inf", "1e308", "-1e308", "0", "-150", "abc", "true",
         "2001-13", "\"", "1,2", " ", "9" * 400]


@st.composite
def csv_corruption(draw):
    kind = draw(st.sampled_from(["cell", "drop_col", "dup_col", "rename_col", "truncate",
                                 "shuffle", "dup_row", "drop_row", "bytes"]))
    return kind, draw(st.integers(0, 10**6)), draw(st.sampled_from(CELLS)), \
        draw(st.binary(min_size=1, max_size=8))


def corrupt_csv(raw: bytes, corruption) -> bytes:
    kind, k, cell, junk = corruption
    lines = raw.decode("latin-1").splitlines()
    rng = np.random.default_rng(k)
    data = [i for i, ln in enumerate(lines) if ln.count(",") > 0 and i > 0] or [0]
    i = data[k % len(data)]
    fields = lines[i].split(",")
    j = k % len(fields)
    if kind == "cell":
        fields[j] = cell
        lines[i] = ",".join(fields)
    elif kind in ("drop_col", "dup_col", "rename_col"):
        for r, ln in enumerate(lines):
            f = ln.split(",")
            if len(f) > j:
                if kind == "drop_col":
                    del f[j]
                elif kind == "dup_col":
                    f.insert(j, f[j])
                elif r == 0 or not ln[:1].isdigit():
                    f[j] = cell or "renamed"
            lines[r] = ",".join(f)
    elif kind == "truncate":
        return raw[: k % max(len(raw), 1)]
    elif kind == "shuffle":
        body = [lines[d] for d in data]
        rng.shuffle(body)
        for d, ln in zip(data, body):
            lines[d] = ln
    elif kind == "dup_row":
        lines.insert(i, lines[i])
    elif kind == "drop_row":
        del lines[i]
    else:
        pos = k % max(len(raw), 1)
        return raw[:pos] + junk + raw[pos:]
    return ("\n".join(lines) + "\n").encode("latin-1", errors="replace")


def check_loader(name: str, p: Path) -> None:
    try:
        out = LOADERS[name][2](p)
    except FileNotFoundError:
        raise
    except Exception as e:  # the property is about which exceptions escape
        one_line_naming(p, e)
        return
    if isinstance(out, np.ndarray):
        assert np.isfinite(out).all()
    elif hasattr(out, "returns"):  # an equity panel: returns are plausible or missing
        r = out.returns[np.isfinite(out.returns)]
        assert r.size and (r > -1).all()


FUZZ = settings(max_examples=30, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


@pytest.mark.parametrize("name", CSV_LOADERS)
@FUZZ
@given(corruption=csv_corruption())
def test_fuzz_text_loaders_give_a_result_or_one_line_naming_the_file(tmp_path, name,
                                                                     corruption):
    p = valid_file(tmp_path, name)
    p.write_bytes(corrupt_csv(p.read_bytes(), corruption))
    check_loader(name, p)


@pytest.mark.parametrize("name", ["seismic_npy", "seismic_segy", "seismic_ascii"])
@FUZZ
@given(kind=st.sampled_from(["truncate", "flip", "prepend", "value"]),
       k=st.integers(0, 10**6),
       value=st.sampled_from([np.nan, np.inf, 1e39, -1e300, 1e-300, 0.0]))
def test_fuzz_binary_loaders_give_a_result_or_one_line_naming_the_file(tmp_path, name, kind, k,
                                                                       value):
    p = valid_file(tmp_path, name)
    raw = bytearray(p.read_bytes())
    if kind == "truncate":
        raw = raw[: k % len(raw)]
    elif kind == "flip":
        raw[k % len(raw)] ^= 0xFF
    elif kind == "prepend":
        raw = bytearray(b"junk") + raw
    elif name == "seismic_npy":
        a = np.load(p).astype(np.float64)
        a.flat[k % a.size] = value
        np.save(p, a)
        raw = bytearray(p.read_bytes())
    p.write_bytes(bytes(raw))
    check_loader(name, p)


def test_fuzz_parquet_tables_give_a_result_or_one_line_naming_the_file(tmp_path):
    src = valid_file(tmp_path, "dinosaurs")
    p = tmp_path / "measurements.parquet"
    pd.read_csv(src).to_parquet(p)
    raw = p.read_bytes()
    rng = np.random.default_rng(0)
    for _ in range(40):
        b = bytearray(raw)
        pos = int(rng.integers(len(b)))
        b[pos] ^= int(rng.integers(1, 256))
        p.write_bytes(bytes(b[: int(rng.integers(len(b) // 2, len(b) + 1))]))
        try:
            read_table(p, MEASUREMENTS)
        except Exception as e:  # the property is about which exceptions escape
            one_line_naming(p, e)
