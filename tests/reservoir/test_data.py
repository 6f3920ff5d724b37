"""The generator's planted model, input validation at the door, and the Poseidon loader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ipsw9.config import default_config
from ipsw9.reservoir.attributes import lowpass, ricker
from ipsw9.reservoir.data import (
    GARDNER_A,
    GARDNER_B,
    load_poseidon,
    prepare_dataset,
    simulate_reservoir,
)


@pytest.fixture(scope="module")
def sim(simulate):
    return simulate()


def test_generator_shape_and_determinism(sim, simulate):
    data, _, truth = sim
    assert data["well"].nunique() == 12
    assert len(data) == 855
    assert sum(w["n"] for w in truth["wells"].values()) == 855
    again = simulate()[0]
    pd.testing.assert_frame_equal(data, again)
    assert not data.equals(simulate(seed=1)[0])
    assert set(truth["attributes"]) <= set(data.columns)
    assert 4 <= len(truth["attributes"]) <= 7


def test_impedance_dominates_and_spikes_are_beyond_resolution(sim):
    data, truth_table, truth = sim
    r = data.drop(columns=["well", "time_ms", "x_m", "y_m"]).corr()["velocity"].drop("velocity")
    assert r.abs().idxmax() == "impedance"
    assert r["impedance"] > 0.5
    # Thin beds carry target variance that the band-limited (noise-free) inversion cannot see.
    assert truth["spike_fraction_of_target_variance"] > 0.1
    rb = np.corrcoef(data["velocity"], truth_table["velocity_bandlimited"])[0, 1]
    assert 0.6 < rb < 0.98


def test_gardner_and_inversion_round_trip():
    # Band-limited inversion of a noise-free synthetic recovers the band-passed impedance.
    from ipsw9.reservoir.attributes import bandlimited_inversion, convolve_traces

    rng = np.random.default_rng(0)
    dt = 2.0
    v = 3000 + np.cumsum(rng.normal(0, 30, size=(1, 400)), axis=1)
    z = GARDNER_A * v ** (1 + GARDNER_B)
    refl = np.zeros_like(z)
    refl[:, :-1] = np.diff(z, axis=1) / (z[:, 1:] + z[:, :-1])
    w = ricker(25.0, dt)
    trace = convolve_traces(refl, w)
    bg = lowpass(np.log(z), dt, 8.0)
    inv = bandlimited_inversion(trace, w, dt, bg, water_level=1e-4)
    target = lowpass(np.log(z), dt, 45.0)
    inner = slice(60, 340)
    r = np.corrcoef(np.log(inv)[0, inner], target[0, inner])[0, 1]
    assert r > 0.9


def _table():
    from ipsw9.config import _validate, load_schema

    cfg: dict = {}
    _validate(cfg, load_schema(Path(__file__).resolve().parents[2] / "workflow" / "schemas"
                               / "reservoir.schema.yaml"), "reservoir")
    data, _, _ = simulate_reservoir(**{**cfg["simulate"], "n_wells": 4, "n_samples": 120})
    return data


def test_prepare_normalises_and_sorts():
    raw = _table().sample(frac=1.0, random_state=0)
    ds = _prepare(raw, source="t.csv", target="velocity")
    assert list(ds.table.columns[:5]) == ["well", "time_ms", "target", "x_m", "y_m"]
    assert ds.features == ["impedance", "envelope", "inst_frequency", "cos_inst_phase",
                           "integrated_trace", "amplitude"]
    assert (ds.table.groupby("well")["time_ms"].diff().dropna() > 0).all()


def test_prepare_errors_name_file_row_and_column():
    raw = _table()
    bad = raw.copy()
    bad.loc[5, "envelope"] = np.inf
    with pytest.raises(ValueError, match=r"t\.csv: column 'envelope', row 6"):
        _prepare(bad, source="t.csv", target="velocity")
    bad = raw.copy()
    bad.loc[7, "velocity"] = np.nan
    with pytest.raises(ValueError, match=r"column 'velocity', row 8: missing"):
        _prepare(bad, source="t.csv", target="velocity")
    with pytest.raises(ValueError, match="column 'vp', header"):
        _prepare(raw, source="t.csv", target="vp")
    const = raw.assign(amplitude=1.0)
    with pytest.raises(ValueError, match=r"column 'amplitude'.*constant"):
        _prepare(const, source="t.csv", target="velocity")
    short = raw[~((raw["well"] == "W02") & (raw.index % 2 == 0))]
    with pytest.raises(ValueError, match=r"well 'W02' has .* fewer than"):
        _prepare(short, source="t.csv", target="velocity", min_samples_per_well=20)
    dup = pd.concat([raw, raw.iloc[[3]]])
    with pytest.raises(ValueError, match="duplicated key"):
        _prepare(dup, source="t.csv", target="velocity")
    text = raw.astype({"envelope": object})
    text.loc[2, "envelope"] = "n/a"
    with pytest.raises(ValueError, match=r"column 'envelope', row 3: expected a number"):
        _prepare(text, source="t.csv", target="velocity",
                        features=["impedance", "envelope"])
    # Without a features list, a numeric column with one typo is still validated (not dropped).
    with pytest.raises(ValueError, match=r"column 'envelope', row 3: expected a number"):
        _prepare(text, source="t.csv", target="velocity")
    moved = raw.copy()
    moved.loc[4, "x_m"] = moved.loc[4, "x_m"] + 10.0
    with pytest.raises(ValueError, match=r"column 'x_m', row 5: well 'W01'"):
        _prepare(moved, source="t.csv", target="velocity")


def test_prepare_drop_mode_logs_and_drops(caplog):
    raw = _table()
    raw.loc[5, "envelope"] = np.inf
    raw.loc[9, "velocity"] = np.nan
    raw["dead"] = 0.0
    with caplog.at_level("WARNING"):
        ds = _prepare(raw, source="t.csv", target="velocity", drop_bad_rows=True,
                             min_samples_per_well=5)
    assert ds.dropped["rows"] == [6, 10]
    assert ds.dropped["features"] == ["dead"]
    assert len(ds.table) == len(raw) - 2
    assert "dropping 2 row(s)" in caplog.text


def test_poseidon_loader_resamples_to_4_ms(poseidon_path):
    raw = pd.read_csv(poseidon_path)
    t = load_poseidon(poseidon_path, **_DEFAULTS["poseidon"])
    assert set(t["well"]) == set(raw["well_id"])
    # 0.5 ms -> 4 ms: about 8 times fewer samples per well, and a 4 ms step.
    n_raw = raw.groupby("well_id").size()
    n_new = t.groupby("well").size()
    assert ((n_raw / n_new).between(7.5, 8.5)).all()
    steps = t.groupby("well")["time_ms"].diff().dropna().unique()
    np.testing.assert_allclose(steps, 4.0)
    # Block averages preserve each well's mean log.
    np.testing.assert_allclose(t.groupby("well")["vp"].mean(),
                               raw.groupby("well_id")["vp"].mean(), rtol=5e-3)
    ds = _prepare(t, source=str(poseidon_path), target="vp", coordinates=None)
    assert ds.features == ["integrated_near", "integrated_mid", "integrated_far",
                           "envelope_mid", "bg_vel"]
    assert not ds.has_coordinates
    # As PROVENANCE.md notes: bg_vel correlates with vp within wells.
    r = t.groupby("well").apply(lambda g: np.corrcoef(g["vp"], g["bg_vel"])[0, 1],
                                include_groups=False)
    assert (r > 0.5).all()


def test_poseidon_bad_file_names_row_and_column(tmp_path, poseidon_path):
    raw = pd.read_csv(poseidon_path, nrows=50)
    raw.loc[10, "vp"] = -1.0
    p = tmp_path / "bad.csv"
    raw.to_csv(p, index=False)
    with pytest.raises(ValueError, match=r"bad\.csv: column 'vp', row 11"):
        load_poseidon(p, **_DEFAULTS["poseidon"])


def test_local_layer_skip_reason_from_header_only(tmp_path):
    """Issue 11: a table without well coordinates skips the local estimator before any job."""
    from ipsw9.reservoir.data import coordinate_columns_missing

    no_xy = tmp_path / "wells.csv"
    no_xy.write_text("well,time_ms,velocity,a1\nw1,0,2000,0.1\n")
    with_xy = tmp_path / "wells_xy.csv"
    with_xy.write_text("well,time_ms,velocity,a1,x_m,y_m\nw1,0,2000,0.1,5,6\n")
    why = coordinate_columns_missing(no_xy, "table", ["x_m", "y_m"])
    assert "wells.csv" in why and "x_m, y_m" in why and "reservoir.coordinates" in why
    assert coordinate_columns_missing(with_xy, "table", ["x_m", "y_m"]) is None
    assert "no well coordinates" in coordinate_columns_missing(with_xy, "poseidon", ["x_m", "y_m"])


def _prepare(raw, **kw):
    """prepare_dataset with the schema's settings for every keyword not given."""
    keys = ("well_column", "time_column", "features", "coordinates", "min_samples_per_well",
            "drop_bad_rows")
    return prepare_dataset(raw, **{**{k: _DEFAULTS[k] for k in keys}, **kw})


_DEFAULTS = default_config()["reservoir"]  # the schema's settings
