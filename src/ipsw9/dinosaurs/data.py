"""The chapter's measurement table and the seeded allometric generator of its default data.

Table (one row per taxon; lengths in metres):

===============  =====  =========================================================
column           kind   meaning
===============  =====  =========================================================
taxon            str    name of the taxon (unique)
group            str    ``biped`` or ``quadruped``
tail_length_m    float  length of the tail, L_tail > 0
leg_length_m     float  length of the hind leg (hip height), L_leg > 0
tail_radius_m    float  effective radius of the tail base, R_tail > 0
total_length_m   float  optional: total body length > 0
mass_kg          float  optional: body mass > 0
source           str    optional: where the row came from
===============  =====  =========================================================

Generator model (section 1.2, equation (1.2)).  For each group g, with log10 throughout,

    log L_tail ~ Normal(mu_g, sd_g^2)                                   (tail sizes)
    log R_tail = log r0_g + rho_g log L_tail + eta,   eta ~ N(0, s_eta^2)
    log L_leg  = a_g log L_tail + b_g log R_tail - log C_g + eps,  eps ~ N(0, s_eps^2)

so that ``L_tail^a R_tail^b / L_leg = C`` holds up to log-normal scatter: the planted (a, b)
are the exponents of (1.2), and the error sits on the leg length, which makes ordinary least
squares of log L_leg on (log L_tail, log R_tail) the unbiased estimator of them.  ``C_g`` is
calibrated so that at the median tail length the tail is ``tail_to_leg_g`` times the leg (the
chapter: about 2 for bipeds, 40% more for quadrupeds).  Because (log L_tail, log R_tail,
log L_leg) are jointly Gaussian, the population OLS and SMA lines of log L_tail on log L_leg
are known in closed form and are written to the truth file with the planted exponents.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.io import Column, TableSchema, validate_table

GROUPS = ("biped", "quadruped")
LENGTHS = ("tail_length_m", "leg_length_m", "tail_radius_m")

# Plausible ranges (upper bounds ~3x the largest known animal; documented in
# workflow/schemas/dinosaurs.schema.yaml): a value outside is a unit or typing error, and a
# 1e308 length would overflow the log-log fits.
RANGES = {"tail_length_m": 100.0, "leg_length_m": 30.0, "tail_radius_m": 10.0,
          "total_length_m": 200.0, "mass_kg": 1e6}


def _in_range(col: str) -> dict[str, Any]:
    hi = RANGES[col]
    return {"check": lambda v: (v > 0) & (v <= hi), "check_doc": f"> 0 and <= {hi:g}"}


MEASUREMENTS = TableSchema(
    columns=(
        Column("taxon", "str"),
        Column("group", "str", allowed=frozenset(GROUPS)),
        Column("tail_length_m", "float", **_in_range("tail_length_m")),
        Column("leg_length_m", "float", **_in_range("leg_length_m")),
        Column("tail_radius_m", "float", **_in_range("tail_radius_m")),
        Column("total_length_m", "float", nullable=True, required=False,
               **_in_range("total_length_m")),
        Column("mass_kg", "float", nullable=True, required=False, **_in_range("mass_kg")),
        Column("source", "str", nullable=True, required=False),
    ),
    allow_extra=True,
    unique=("taxon",),
)

#: Rows dropped by :func:`clean_measurements` (1-based data row, taxon, reasons).
DROPPED = TableSchema(columns=(Column("row", "int"), Column("taxon", "str", nullable=True),
                               Column("reason", "str")), allow_extra=False)

log = logging.getLogger("ipsw9.dinosaurs")


def bad_rows(df: pd.DataFrame) -> pd.DataFrame:
    """Every row of ``df`` that :data:`MEASUREMENTS` would reject, with the reasons.

    Returns a frame with columns ``row`` (1-based data row, as :mod:`ipsw9.io` reports it),
    ``taxon`` and ``reason`` (``"column: what"``; several reasons are joined with ``"; "``).
    Missing required columns are not row problems and are left to :func:`validate_table`.
    """
    reasons = pd.Series([""] * len(df), index=df.index, dtype=object)

    def add(mask: np.ndarray, text: str) -> None:
        nonlocal reasons
        sep = np.where(reasons.to_numpy() == "", "", "; ")
        reasons = pd.Series(np.where(mask, reasons.to_numpy() + sep + text, reasons.to_numpy()),
                            index=df.index, dtype=object)

    if "taxon" in df:
        add(df["taxon"].isna().to_numpy(), "taxon: missing")
    if "group" in df:
        g = df["group"]
        add(g.isna().to_numpy(), "group: missing")
        add((~g.isna() & ~g.isin(GROUPS)).to_numpy(), f"group: not in {list(GROUPS)}")
    for col in (*LENGTHS, "total_length_m", "mass_kg"):
        if col not in df:
            continue
        raw = df[col]
        num = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=float, na_value=np.nan)
        missing = raw.isna().to_numpy()
        if col in LENGTHS:
            add(missing, f"{col}: missing")
        add(np.isnan(num) & ~missing, f"{col}: not a number")
        add(~np.isnan(num) & ~(np.isfinite(num) & (num > 0)), f"{col}: not a finite value > 0")
        add(np.isfinite(num) & (num > RANGES[col]), f"{col}: above the plausible {RANGES[col]:g}")
    out = pd.DataFrame({
        "row": np.arange(1, len(df) + 1),
        "taxon": df["taxon"].astype(object).to_numpy() if "taxon" in df else None,
        "reason": reasons.to_numpy(),
    })
    return out[out["reason"] != ""].reset_index(drop=True)


def clean_measurements(
    df: pd.DataFrame, *, drop_bad_rows: bool, source: str = "<table>"
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Validate a measurement table; optionally drop (and log) the bad rows first.

    Parameters
    ----------
    df : the table as read (CSV or Parquet).
    source : file name used in error messages.
    drop_bad_rows : if False any bad row raises ``ValueError`` naming file, row and column; if
        True the bad rows are removed, logged (how many and which) and returned.

    Returns
    -------
    (clean table with declared dtypes, dropped rows as from :func:`bad_rows`)
    """
    dropped = bad_rows(df) if drop_bad_rows else bad_rows(df.iloc[:0])
    if len(dropped):
        log.warning("%s: dropping %d bad row(s) of %d", source, len(dropped), len(df))
        for r in dropped.itertuples():
            log.warning("%s: dropped row %d (taxon %r): %s", source, r.row, r.taxon, r.reason)
        keep = np.ones(len(df), dtype=bool)
        keep[dropped["row"].to_numpy() - 1] = False
        df = df.iloc[keep]
    out = validate_table(df.reset_index(drop=True), MEASUREMENTS, source=source)
    counts = out["group"].value_counts()
    for g in GROUPS:
        if counts.get(g, 0) < 4:
            # (a, b, log_const) of (1.2) need at least one residual degree of freedom
            raise ValueError(f"{source}: column 'group': fewer than 4 rows of group {g!r} "
                             f"(have {int(counts.get(g, 0))}); the exponents of (1.2) need 4")
    return out, dropped


@dataclass(frozen=True)
class GroupModel:
    """Planted allometry of one group (log10 units; see the module docstring).

    a, b : exponents of L_tail and R_tail in (1.2).
    tail_to_leg : L_tail / L_leg at the median tail length (calibrates C).
    log_tail_mean, log_tail_sd : distribution of log10 L_tail [log10 m].
    log_r0, rho : tail radius law log10 R = log_r0 + rho log10 L_tail.
    sd_radius, sd_leg : scatter (log10) of the radius law and of the leg in (1.2).
    trunk_to_leg : (total length - tail) / leg, for the optional total length.
    """

    a: float
    b: float
    tail_to_leg: float
    log_tail_mean: float
    log_tail_sd: float
    log_r0: float
    rho: float
    sd_radius: float
    sd_leg: float
    trunk_to_leg: float

    @property
    def log_const(self) -> float:
        """log10 C of (1.2), C = L_tail^a R_tail^b / L_leg, from the calibration target."""
        lt = self.log_tail_mean
        lr = self.log_r0 + self.rho * lt
        return self.a * lt + self.b * lr - (lt - np.log10(self.tail_to_leg))

    def moments(self) -> dict[str, float]:
        """Population OLS and SMA lines of log L_tail on log L_leg (jointly Gaussian model)."""
        vt = self.log_tail_sd**2
        slope_leg_tail = self.a + self.b * self.rho          # d log L_leg / d log L_tail
        var_leg = slope_leg_tail**2 * vt + self.b**2 * self.sd_radius**2 + self.sd_leg**2
        cov = slope_leg_tail * vt
        mean_tail = self.log_tail_mean
        mean_leg = (self.a * mean_tail + self.b * (self.log_r0 + self.rho * mean_tail)
                    - self.log_const)
        ols = cov / var_leg
        sma = np.sign(cov) * np.sqrt(vt / var_leg)
        return {
            "ols_slope": float(ols), "ols_intercept": float(mean_tail - ols * mean_leg),
            "sma_slope": float(sma), "sma_intercept": float(mean_tail - sma * mean_leg),
            "correlation": float(cov / np.sqrt(vt * var_leg)),
        }


DEFAULT_MODELS: dict[str, GroupModel] = {
    # (a, b) near the chapter's (1.2); tails of bipeds 2x the leg, quadrupeds 40% more.
    "biped": GroupModel(a=0.45, b=0.39, tail_to_leg=2.0, log_tail_mean=np.log10(2.5),
                        log_tail_sd=0.35, log_r0=np.log10(0.055), rho=1.15, sd_radius=0.08,
                        sd_leg=0.03, trunk_to_leg=1.6),
    "quadruped": GroupModel(a=0.23, b=0.69, tail_to_leg=2.8, log_tail_mean=np.log10(5.0),
                            log_tail_sd=0.25, log_r0=np.log10(0.035), rho=1.10, sd_radius=0.08,
                            sd_leg=0.03, trunk_to_leg=2.4),
}


def group_models(overrides: Mapping[str, Mapping[str, float]] | None = None
                 ) -> dict[str, GroupModel]:
    """The default :class:`GroupModel` per group, with ``overrides[group][field]`` applied."""
    out = {}
    for g, m in DEFAULT_MODELS.items():
        fields = {k: getattr(m, k) for k in m.__dataclass_fields__}
        fields.update((overrides or {}).get(g, {}))
        out[g] = GroupModel(**{k: float(v) for k, v in fields.items()})
    return out


def simulate_measurements(
    n_per_group: Mapping[str, int], seed: int,
    models: Mapping[str, GroupModel] | None = None,
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Draw a synthetic measurement table from the allometric model of the module docstring.

    Parameters
    ----------
    n_per_group : taxa per group, e.g. ``{"biped": 20, "quadruped": 20}``.
    seed : seed of ``numpy.random.default_rng``.
    models : per-group :class:`GroupModel` (default :data:`DEFAULT_MODELS`).

    Returns
    -------
    (table conforming to :data:`MEASUREMENTS`, truth dict: the planted model per group with the
    exponents a, b, log_const of (1.2) and the population tail-on-leg lines)
    """
    models = dict(models or DEFAULT_MODELS)
    rng = np.random.default_rng(seed)
    frames, truth = [], {}
    for g in GROUPS:
        m, n = models[g], int(n_per_group[g])
        lt = rng.normal(m.log_tail_mean, m.log_tail_sd, n)
        lr = m.log_r0 + m.rho * lt + rng.normal(0.0, m.sd_radius, n)
        ll = m.a * lt + m.b * lr - m.log_const + rng.normal(0.0, m.sd_leg, n)
        leg = 10.0**ll
        frames.append(pd.DataFrame({
            "taxon": [f"synthetic_{g}_{i + 1:02d}" for i in range(n)],
            "group": g,
            "tail_length_m": 10.0**lt,
            "leg_length_m": leg,
            "tail_radius_m": 10.0**lr,
            "total_length_m": 10.0**lt + m.trunk_to_leg * leg,
            "source": f"synthetic: ipsw9.dinosaurs.data.simulate_measurements(seed={seed})",
        }))
        truth[g] = {
            "n": n, "a": m.a, "b": m.b, "log_const": float(m.log_const),
            "model": {k: float(getattr(m, k)) for k in m.__dataclass_fields__},
            "tail_on_leg": m.moments(),
        }
    table = pd.concat(frames, ignore_index=True)
    doc = {"synthetic": True, "seed": int(seed), "log_base": 10,
           "model": "log10 L_leg = a log10 L_tail + b log10 R_tail - log_const + N(0, sd_leg^2)",
           "groups": truth}
    return table, doc
