"""Inputs of the reservoir chapter: the seeded generator, the Poseidon loader and validation.

The prediction problem (§5.2) needs, for each well, samples in time of a well-log target
``t_j`` (velocity, m/s) and ``M`` seismic attributes ``x_j`` at the same time.  Every input
reaches the models as one *dataset* table with the columns ``well``, ``time_ms``, ``target``,
optional ``x_m``/``y_m`` (well position, used by the local depth-layer estimator of §5.6) and one
float column per attribute, sorted by well and time.

The generator (:func:`simulate_reservoir`) implements this model, with the truth written beside
the data:

1. A layered earth: ``n_layers`` interfaces whose two-way times dip linearly across the field;
   layer velocities follow a compaction trend plus a random contrast per layer with a lateral
   gradient, and a small AR(1) roughness along each log.
2. Thin high-velocity beds (carbonate stringers) at each well: a Poisson process of beds
   0.5-2 ms thick, far thinner than the seismic wavelet: the spikes no method can predict (§5.5.3,
   §5.6).
3. Density by Gardner's relation ``ρ = a V^b`` (``a = 0.31``, ``b = 0.25``, SI velocity, g/cm³),
   impedance ``Z = ρ V``, normal-incidence reflectivity ``(Z_{i+1} - Z_i)/(Z_{i+1} + Z_i)``.
4. A Ricker-wavelet synthetic trace (convolutional model, §5.1) at 0.5 ms, resampled to the
   seismic ``dt_ms`` with additive noise, and the attributes of :mod:`.attributes` computed from
   it; band-limited inverted impedance is the one that carries the target (Figure 5.9).
5. The target: the velocity log averaged over each seismic sample interval.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.io import Column, InputError, TableSchema, read_table, validate_table
from ipsw9.reservoir.attributes import (
    ATTRIBUTE_NAMES,
    bandlimited_inversion,
    compute_attributes,
    convolve_traces,
    detrend_rows,
    ricker,
)

__all__ = [
    "GARDNER_A",
    "GARDNER_B",
    "POSEIDON_SCHEMA",
    "RESERVED",
    "Dataset",
    "dataset_schema",
    "load_poseidon",
    "prepare_dataset",
    "simulate_reservoir",
]

log = logging.getLogger("ipsw9.reservoir")

GARDNER_A = 0.31
GARDNER_B = 0.25
RESERVED = ("well", "time_ms", "target", "x_m", "y_m")


# Plausibility ranges (documented in workflow/schemas/reservoir.schema.yaml, `poseidon`): values
# outside are unit or typing errors (a twt of 1e308 would overflow the integer time bins).
TWT_RANGE_MS = (0.0, 20_000.0)      # two-way time, ms: the deepest marine wells stay < 10 s
VELOCITY_RANGE_M_S = (100.0, 20_000.0)
RHOB_RANGE_G_CC = (0.5, 6.0)
AMPLITUDE_MAX = 1e12                 # |seismic amplitude| or any attribute/target, any scaling
COORDINATE_MAX_M = 1e8               # |easting|, |northing|: beyond the Earth's circumference


def _within(lo: float, hi: float) -> Callable[[np.ndarray], np.ndarray]:
    return lambda v: (v >= lo) & (v <= hi)


def dataset_schema(features: Sequence[str], coordinates: bool) -> TableSchema:
    """Schema of the normalised dataset table passed between rules."""
    cols = [Column("well", "str"), Column("time_ms", "float"), Column("target", "float")]
    if coordinates:
        cols += [Column("x_m", "float"), Column("y_m", "float")]
    cols += [Column(f, "float") for f in features]
    return TableSchema(tuple(cols), allow_extra=False, unique=("well", "time_ms"))


@dataclass
class Dataset:
    """A validated dataset: the table plus what validation decided.

    ``table`` columns: ``well, time_ms, target[, x_m, y_m], *features``, sorted by well, time.
    """

    table: pd.DataFrame
    features: list[str]
    target_name: str
    dropped: dict[str, Any] = field(default_factory=dict)

    @property
    def has_coordinates(self) -> bool:
        return {"x_m", "y_m"} <= set(self.table.columns)

    @property
    def X(self) -> np.ndarray:
        return self.table[self.features].to_numpy(dtype=float)

    @property
    def y(self) -> np.ndarray:
        return self.table["target"].to_numpy(dtype=float)

    @property
    def wells(self) -> np.ndarray:
        return self.table["well"].to_numpy(dtype=object)


def prepare_dataset(
    raw: pd.DataFrame,
    *,
    source: str,
    target: str,
    well_column: str,
    time_column: str,
    features: Sequence[str] | None,
    coordinates: Sequence[str] | None,
    min_samples_per_well: int,
    drop_bad_rows: bool,
) -> Dataset:
    """Validate a user table and normalise it into a :class:`Dataset`.

    Parameters
    ----------
    raw : the table as read (one row per well and time sample).
    source : file name used in error messages.
    target : name of the well-log column to predict (e.g. ``velocity`` or ``vp``).
    well_column, time_column : names of the well identifier and two-way time (ms) columns.
    features : attribute columns; ``None`` = every other numeric column (a text column whose
        cells are mostly numbers counts as numeric, so its bad cells are reported by row).
    coordinates : optional ``(x, y)`` columns of the well position (m); used if present.
    min_samples_per_well : wells with fewer samples are an error or dropped
        (``drop_bad_rows``).
    drop_bad_rows : ``False``: any missing/non-finite value, short well or constant attribute
        raises ``ValueError`` naming file, row and column; ``True``: such rows, wells and
        attributes are dropped and logged (the option's name in every chapter).

    Every keyword but ``source`` and ``target`` is a key of the config section ``reservoir``
    (its default is in the schema).

    Raises
    ------
    ValueError
        naming the file, column and (1-based data) row of the first offending value.
    """
    for name, what in ((well_column, "well"), (time_column, "time"), (target, "target")):
        if name not in raw.columns:
            raise ValueError(f"{source}: column '{name}', header: required {what} column missing"
                             f" (have {list(map(str, raw.columns))})")
    coord_cols = [c for c in (coordinates or ()) if c in raw.columns]
    if coordinates and 0 < len(coord_cols) < 2:
        raise ValueError(f"{source}: column '{coordinates[1 - coordinates.index(coord_cols[0])]}'"
                         ", header: well coordinates need both columns")
    skip = {well_column, time_column, target, *coord_cols}
    if features is None:
        # A column read as text because a few cells are not numbers (a typo such as ``1.2e``)
        # is still an attribute: it is validated below, so the bad cell is reported by row
        # instead of the whole attribute silently disappearing.  Text columns are ignored.
        features = [str(c) for c in raw.columns
                    if c not in skip and (pd.api.types.is_numeric_dtype(raw[c].dtype)
                                          or _mostly_numeric(raw[c]))]
        ignored = [str(c) for c in raw.columns if c not in skip and c not in features]
        if ignored:
            log.warning("%s: non-numeric column(s) %s ignored; list them in features to have "
                        "them validated as attributes", source, ignored)
    else:
        features = list(features)
        missing = [f for f in features if f not in raw.columns]
        if missing:
            raise ValueError(f"{source}: column '{missing[0]}', header: listed feature missing")
    clash = [f for f in features if f in RESERVED or f in skip]
    if clash:
        raise ValueError(f"{source}: column '{clash[0]}', header: feature name is reserved")
    if not features:
        raise ValueError(f"{source}: no attribute columns (numeric columns besides well, time, "
                         "target and coordinates)")
    df = raw[[well_column, time_column, target, *coord_cols, *features]].reset_index(drop=True)
    df[well_column] = df[well_column].map(lambda v: v if pd.isna(v) else str(v))
    numeric = [time_column, target, *coord_cols, *features]
    nullable = bool(drop_bad_rows)
    if nullable:
        # io rejects inf outright; in drop mode inf is treated as missing and dropped below.
        for c in numeric:
            vals = pd.to_numeric(df[c], errors="coerce")
            ok_type = vals.notna() | df[c].isna()
            df[c] = df[c].where(~ok_type, vals.replace([np.inf, -np.inf], np.nan))
    def plausible(c: str) -> Column:
        lo, hi = (TWT_RANGE_MS if c == time_column else
                   (-COORDINATE_MAX_M, COORDINATE_MAX_M) if c in coord_cols else
                   (-AMPLITUDE_MAX, AMPLITUDE_MAX))
        return Column(c, "float", nullable=nullable, check=_within(lo, hi),
                      check_doc=f"in [{lo:g}, {hi:g}]")

    schema = TableSchema(
        (Column(well_column, "str"), *(plausible(c) for c in numeric)),
        unique=(well_column, time_column),
    )
    df = validate_table(df, schema, source=source)
    dropped: dict[str, Any] = {"rows": [], "wells": [], "features": []}
    bad = df[numeric].isna().to_numpy().any(axis=1)
    if bad.any():
        rows = (np.flatnonzero(bad) + 1).tolist()
        log.warning("%s: dropping %d row(s) with missing or non-finite values (data rows %s%s)",
                    source, len(rows), rows[:10], " ..." if len(rows) > 10 else "")
        dropped["rows"] = rows
        df = df.loc[~bad]
    counts = df.groupby(well_column, sort=True).size()
    short = counts[counts < min_samples_per_well]
    if len(short):
        if not drop_bad_rows:
            w = short.index[0]
            row = int(np.flatnonzero((df[well_column] == w).to_numpy())[0]) + 1
            raise ValueError(f"{source}: column '{well_column}', row {row}: well {w!r} has "
                             f"{int(short.iloc[0])} samples, fewer than min_samples_per_well="
                             f"{min_samples_per_well}")
        log.warning("%s: dropping wells with < %d samples: %s", source, min_samples_per_well,
                    dict(short.astype(int)))
        dropped["wells"] = [str(w) for w in short.index]
        df = df.loc[~df[well_column].isin(short.index)]
    std = df[features].std(ddof=0).to_numpy()
    const = [f for f, s in zip(features, std) if not s > 0]
    if const:
        if not drop_bad_rows:
            raise ValueError(f"{source}: column '{const[0]}', row 1: attribute is constant "
                             "over all samples (it carries no information)")
        log.warning("%s: dropping constant attribute(s) %s", source, const)
        dropped["features"] = const
        features = [f for f in features if f not in const]
        if not features:
            raise ValueError(f"{source}: every attribute is constant")
    if coord_cols:
        for c in coord_cols:
            first_val = df.groupby(well_column, sort=False)[c].transform("first")
            differs = (df[c] != first_val).to_numpy()
            if differs.any():
                pos = int(np.flatnonzero(differs)[0])
                raise ValueError(
                    f"{source}: column '{c}', row {df.index[pos] + 1}: well "
                    f"{df[well_column].iloc[pos]!r} has {c} = {float(df[c].iloc[pos])!r}, but "
                    f"{float(first_val.iloc[pos])!r} on its first row (a well's coordinates must be "
                    "the same on all its rows)")
    n_wells = df[well_column].nunique()
    if n_wells < 3:
        raise ValueError(f"{source}: column '{well_column}': {n_wells} well(s) left; "
                         "nested leave-one-well-out needs at least 3")
    rename = {well_column: "well", time_column: "time_ms", target: "target"}
    if coord_cols:
        rename.update({coord_cols[0]: "x_m", coord_cols[1]: "y_m"})
    df = df.rename(columns=rename)[["well", "time_ms", "target",
                                    *(["x_m", "y_m"] if coord_cols else []), *features]]
    df = df.sort_values(["well", "time_ms"], kind="stable").reset_index(drop=True)
    df["well"] = df["well"].astype(object)
    return Dataset(df, list(features), target, dropped)


def _mostly_numeric(col: pd.Series) -> bool:
    """True if most non-missing cells of a text column parse as numbers."""
    vals = col.dropna()
    if vals.empty or pd.api.types.is_bool_dtype(col.dtype):
        return False
    parsed = pd.to_numeric(vals.astype(str).str.strip(), errors="coerce")
    return bool(parsed.notna().mean() > 0.5)


def simulate_reservoir(
    *,
    seed: int,
    n_wells: int,
    n_samples: int,
    dt_ms: float,
    peak_hz: float,
    noise: float,
    attributes: Sequence[str],
    n_layers: int,
    layer_contrast_m_s: float,
    spikes_per_100ms: float,
    roughness_m_s: float,
    spike_velocity: tuple[float, float] = (700.0, 1500.0),
    extent_m: float = 5000.0,
    zone_top_ms: float = 1000.0,
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, Any]]:
    """Simulate the chapter's data set: ``n_wells`` wells, ``n_samples`` samples in all.

    The parameters without a default are the config section ``reservoir.simulate`` (its
    defaults, 12 wells and 855 samples like the chapter's data, are in the schema).

    Implements the model in the module docstring.  ``layer_contrast_m_s`` is the standard deviation
    (m/s) of the layer velocity contrasts; ``noise`` the ratio of the noise rms to the trace rms.

    Returns
    -------
    data : columns ``well, time_ms, velocity, x_m, y_m, *attributes`` (velocity in m/s).
    truth_table : per sample ``well, time_ms, velocity_bandlimited`` (the velocity a noise-free
        band-limited inversion recovers: the resolution ceiling) and ``velocity_no_spikes``.
    truth : the planted parameters (JSON-serialisable).
    """
    attributes = list(attributes)
    unknown = sorted(set(attributes) - set(ATTRIBUTE_NAMES))
    if unknown:
        raise ValueError(f"unknown attribute(s) {unknown}; choose from {list(ATTRIBUTE_NAMES)}")
    if "impedance" not in attributes:
        raise ValueError("the attributes must include 'impedance' (the chapter's attribute 1)")
    if n_wells < 3 or n_samples < 10 * n_wells:
        raise ValueError("need at least 3 wells and 10 samples per well")
    rng = np.random.default_rng(seed)
    fine = 0.5
    step = round(dt_ms / fine)
    if abs(step * fine - dt_ms) > 1e-9:
        raise ValueError("dt_ms must be a multiple of 0.5 ms")
    # Sample counts per well: a Dirichlet partition of n_samples (zone thickness varies).
    share = rng.dirichlet(np.full(n_wells, 30.0))
    counts = np.floor(share * n_samples).astype(int)
    counts[np.argsort(share * n_samples - counts)[::-1][: n_samples - counts.sum()]] += 1
    if counts.min() < 10:
        raise ValueError("a well got fewer than 10 samples; raise n_samples")
    xy = rng.uniform(0.0, extent_m, size=(n_wells, 2))
    xy_c = (xy - extent_m / 2) / extent_m  # in [-0.5, 0.5]
    dip = rng.normal(0.0, 15.0, size=2)  # ms of two-way time across the field
    window_ms = counts.max() * dt_ms
    margin = 150.0 + 1500.0 / peak_hz
    t0 = zone_top_ms - margin
    n_fine = int(np.ceil((window_ms + 2 * margin + 60.0) / fine))
    t_fine = t0 + fine * np.arange(n_fine)
    tau = np.sort(rng.uniform(t_fine[0], t_fine[-1], n_layers))
    # Interfaces dip across the field; each layer has a velocity contrast and lateral gradient.
    shift = xy_c @ dip  # (n_wells,)
    interfaces = tau[None, :] + shift[:, None]  # (n_wells, n_layers)
    contrast = rng.normal(0.0, layer_contrast_m_s, n_layers + 1)
    lateral = rng.normal(0.0, 0.3 * layer_contrast_m_s, size=(n_layers + 1, 2))

    def trend(t: np.ndarray) -> np.ndarray:  # compaction: m/s at two-way time t (ms)
        return 2600.0 + 1.6 * (t - t0)

    layer = (t_fine[None, :, None] > interfaces[:, None, :]).sum(axis=2)  # (n_wells, n_fine)
    layer_time = np.concatenate([[t_fine[0]], tau])[layer]
    v_layer = trend(layer_time) + contrast[layer] + np.einsum(
        "wtk,wk->wt", lateral[layer], xy_c)
    # AR(1) roughness along each log (correlation 0.9 per 0.5 ms), std roughness_m_s.
    eps = rng.normal(0.0, roughness_m_s * np.sqrt(1 - 0.81), size=(n_wells, n_fine))
    eps[:, 0] /= np.sqrt(1 - 0.81)  # start in the stationary distribution
    from scipy.signal import lfilter  # here: importing scipy.signal costs every job ~0.5 s

    rough = lfilter([1.0], [1.0, -0.9], eps, axis=1)
    v_smooth = v_layer + rough
    # Thin fast beds: Poisson starts, thickness 1-4 fine samples, velocity increase uniform.
    starts = rng.random((n_wells, n_fine)) < spikes_per_100ms * fine / 100.0
    thick = rng.integers(1, 5, size=(n_wells, n_fine))
    dv = rng.uniform(*spike_velocity, size=(n_wells, n_fine))
    s_w, s_t = np.nonzero(starts)
    spike = np.zeros((n_wells, n_fine))
    for lag in range(4):  # at most 4 fine samples per bed; loop over lags, not samples
        keep = (lag < thick[s_w, s_t]) & (s_t + lag < n_fine)
        np.maximum.at(spike, (s_w[keep], s_t[keep] + lag), dv[s_w[keep], s_t[keep]])
    v_fine = v_smooth + spike
    rho = GARDNER_A * v_fine ** GARDNER_B
    z = rho * v_fine
    refl = np.zeros_like(z)
    refl[:, :-1] = (z[:, 1:] - z[:, :-1]) / (z[:, 1:] + z[:, :-1])
    w_fine = ricker(peak_hz, fine)
    trace_fine = convolve_traces(refl, w_fine)
    n_coarse = n_fine // step
    trace = trace_fine[:, : n_coarse * step : step]
    clean = trace.copy()
    trace = trace + rng.normal(0.0, noise * np.sqrt(np.mean(trace ** 2)), size=trace.shape)
    t_coarse = t_fine[: n_coarse * step : step]
    vel = v_fine[:, : n_coarse * step].reshape(n_wells, n_coarse, step).mean(axis=2)
    vel_ns = v_smooth[:, : n_coarse * step].reshape(n_wells, n_coarse, step).mean(axis=2)
    # The interpreter's low-frequency model: the compaction trend (no well-specific information).
    bg = np.log(GARDNER_A * trend(t_coarse) ** (1 + GARDNER_B))
    bg = np.broadcast_to(bg, trace.shape)
    w_coarse = ricker(peak_hz, dt_ms)
    imp = bandlimited_inversion(trace, w_coarse, dt_ms, bg)
    imp_clean = bandlimited_inversion(clean, w_coarse, dt_ms, bg, water_level=1e-3)
    v_band = (imp_clean / GARDNER_A) ** (1.0 / (1.0 + GARDNER_B))
    attrs = compute_attributes(trace, dt_ms, attributes, impedance=imp)
    # Crop each well's zone: from the dipping zone top, counts[w] samples.
    top = zone_top_ms + shift
    first = np.searchsorted(t_coarse, top)
    offs = np.concatenate([[0], np.cumsum(counts)])
    well_of = np.repeat(np.arange(n_wells), counts)
    pos = first[well_of] + (np.arange(n_samples) - offs[well_of])
    names = np.array([f"W{i + 1:02d}" for i in range(n_wells)], dtype=object)
    data = pd.DataFrame({
        "well": names[well_of],
        "time_ms": t_coarse[pos],
        "velocity": vel[well_of, pos],
        "x_m": xy[well_of, 0],
        "y_m": xy[well_of, 1],
    })
    for a in attributes:
        data[a] = attrs[a][well_of, pos]
    truth_table = pd.DataFrame({
        "well": data["well"], "time_ms": data["time_ms"],
        "velocity_bandlimited": v_band[well_of, pos],
        "velocity_no_spikes": vel_ns[well_of, pos],
    })
    truth = {
        "model": "layered earth, Gardner density, Ricker convolutional synthetic (see "
                 "ipsw9.reservoir.data)",
        "seed": seed, "n_wells": n_wells, "n_samples": n_samples, "dt_ms": dt_ms,
        "peak_hz": peak_hz, "noise_to_signal_rms": noise, "attributes": attributes,
        "gardner": {"a": GARDNER_A, "b": GARDNER_B},
        "n_layers": n_layers, "layer_contrast_m_s": layer_contrast_m_s,
        "spikes_per_100ms": spikes_per_100ms, "spike_velocity_m_s": list(spike_velocity),
        "roughness_m_s": roughness_m_s, "dip_ms": dip.tolist(), "extent_m": extent_m, "zone_top_ms": zone_top_ms,
        "wells": {str(n): {"x_m": float(xy[i, 0]), "y_m": float(xy[i, 1]),
                           "n": int(counts[i])} for i, n in enumerate(names)},
        "spike_fraction_of_target_variance": float(
            np.var(data["velocity"] - truth_table["velocity_no_spikes"])
            / np.var(data["velocity"])),
    }
    return data, truth_table, truth


POSEIDON_SCHEMA = TableSchema((
    Column("well_id", "str"),
    Column("twt", "float", check=_within(*TWT_RANGE_MS),
           check_doc=f"in [{TWT_RANGE_MS[0]:g}, {TWT_RANGE_MS[1]:g}] ms"),
    Column("vp", "float", check=_within(*VELOCITY_RANGE_M_S),
           check_doc=f"in [{VELOCITY_RANGE_M_S[0]:g}, {VELOCITY_RANGE_M_S[1]:g}] m/s"),
    *(Column(f"seis_{s}", "float", check=_within(-AMPLITUDE_MAX, AMPLITUDE_MAX),
             check_doc=f"|amplitude| <= {AMPLITUDE_MAX:g}") for s in ("near", "mid", "far")),
    Column("bg_vel", "float", check=_within(*VELOCITY_RANGE_M_S),
           check_doc=f"in [{VELOCITY_RANGE_M_S[0]:g}, {VELOCITY_RANGE_M_S[1]:g}] m/s"),
), unique=("well_id", "twt"))

_TARGET_RANGE = {"vp": (VELOCITY_RANGE_M_S, "m/s"), "vs": (VELOCITY_RANGE_M_S, "m/s"),
                 "rhob": (RHOB_RANGE_G_CC, "g/cc")}

POSEIDON_ATTRIBUTES = (
    "integrated_near", "integrated_mid", "integrated_far", "envelope_near", "envelope_mid",
    "envelope_far", "bg_vel",
)


def load_poseidon(
    path: str | Path,
    *,
    resample_ms: float,
    attributes: Sequence[str],
    target: str,
) -> pd.DataFrame:
    """Read the Poseidon (GeoML 2021) well table and derive attributes at the seismic 4 ms.

    The file holds six wells at 0.5 ms with the near/mid/far angle stacks interpolated from 4 ms
    (see its PROVENANCE.md).  Samples are averaged in ``resample_ms`` bins of two-way time
    (``floor(twt / resample_ms)``; the log is block-averaged, i.e. anti-aliased) so that samples
    are not pseudo-replicated 8 times.  Per well and stack: ``integrated_<stack>`` is the running
    sum of the amplitude, linearly detrended (relative impedance; §5.1), ``envelope_<stack>`` the
    modulus of the analytic trace; ``bg_vel`` is the migration velocity.

    Returns a table ``well, time_ms, <target>, *attributes`` (``well`` = ``well_id``).
    """
    unknown = sorted(set(attributes) - set(POSEIDON_ATTRIBUTES))
    if unknown:
        raise ValueError(f"unknown Poseidon attribute(s) {unknown}; choose from "
                         f"{list(POSEIDON_ATTRIBUTES)}")
    if target not in ("vp", "vs", "rhob"):
        raise ValueError(f"Poseidon target must be vp, vs or rhob, got {target!r}")
    (lo, hi), unit = _TARGET_RANGE[target]
    target_col = Column(target, "float", check=_within(lo, hi),
                        check_doc=f"in [{lo:g}, {hi:g}] {unit}")
    schema = TableSchema((*(c for c in POSEIDON_SCHEMA.columns if c.name != target), target_col),
                         unique=POSEIDON_SCHEMA.unique)
    raw = read_table(path, schema)
    if len(raw) == 0:
        raise InputError(f"{path}: no data rows")
    raw["row"] = np.arange(1, len(raw) + 1)  # data row of the file, for error messages
    raw = raw.sort_values(["well_id", "twt"], kind="stable")
    raw["bin"] = np.floor(raw["twt"].to_numpy() / resample_ms).astype(np.int64)
    # A gap in a well's time axis would make the running sums integrate across it.
    step = np.diff(raw["bin"].to_numpy())
    same_well = raw["well_id"].to_numpy()[1:] == raw["well_id"].to_numpy()[:-1]
    gap = same_well & (step > 1)
    if gap.any():
        k = int(np.flatnonzero(gap)[0])
        a, b = raw["twt"].iloc[k], raw["twt"].iloc[k + 1]
        raise InputError(f"{path}: column 'twt', row {int(raw['row'].iloc[k + 1])}: well "
                         f"{raw['well_id'].iloc[k]!r} has no sample between twt {a:g} and {b:g} ms"
                         f" (a gap of more than one {resample_ms:g} ms bin; running sums would "
                         "integrate across it)")
    cols = [target, "seis_near", "seis_mid", "seis_far", "bg_vel"]
    binned = raw.groupby(["well_id", "bin"], sort=True)[cols].mean().reset_index()
    binned["time_ms"] = (binned["bin"].to_numpy() + 0.5) * resample_ms
    per_well = binned.groupby("well_id", sort=True).size()
    if (per_well < 4).any():
        w = per_well.index[np.argmax((per_well < 4).to_numpy())]
        raise InputError(f"{path}: column 'well_id': well {w!r} spans {int(per_well[w])} "
                         f"{resample_ms:g} ms bin(s); at least 4 are needed for its attributes")
    out = [binned[["well_id", "time_ms", target]].rename(columns={"well_id": "well"})]
    from scipy.signal import hilbert

    derived: dict[str, np.ndarray] = {}
    for _, g in binned.groupby("well_id", sort=True):
        # Gaps in a well's time axis would break running sums; the file has none (PROVENANCE).
        for stack in ("near", "mid", "far"):
            amp = g[f"seis_{stack}"].to_numpy()[None, :]
            derived.setdefault(f"integrated_{stack}", []).append(
                detrend_rows(np.cumsum(amp, axis=1) * resample_ms * 1e-3)[0])
            derived.setdefault(f"envelope_{stack}", []).append(np.abs(hilbert(amp[0])))
        derived.setdefault("bg_vel", []).append(g["bg_vel"].to_numpy())
    table = out[0].reset_index(drop=True)
    for a in attributes:
        table[a] = np.concatenate(derived[a])
    return table


def coordinate_columns_missing(path: str | os.PathLike[str], input_format: str,
                               coordinates: Sequence[str] | None) -> str | None:
    """Why the local depth-layer estimator (5.6) cannot run on this input, or None if it can.

    Reads only the header (CSV) or the schema (Parquet), so the workflow can decide when the
    Snakefile is parsed, before any job starts.  The Poseidon well file has no well positions.
    """
    p = Path(path)
    if input_format == "poseidon":
        return f"{p.name} (Poseidon well file) has no well coordinates"
    if not coordinates:
        return "reservoir.coordinates is null: no well coordinates to fit a layer plane on"
    try:
        if p.suffix.lower() in (".parquet", ".pq"):
            import pyarrow.parquet as pq

            columns = list(pq.read_schema(p).names)
        else:
            columns = [str(c).strip() for c in pd.read_csv(p, nrows=0).columns]
    except Exception:  # unreadable: the prepare step reports it with file, row and column
        return None
    missing = [c for c in coordinates if c not in columns]
    if missing:
        return (f"{p.name} lacks the well coordinate column(s) {', '.join(missing)} "
                f"(config key reservoir.coordinates) that it needs")
    return None
