"""Report captions: they render, say synthetic vs real, and their default-run numbers are current."""

from __future__ import annotations

import copy
import types
from pathlib import Path

import jinja2
import numpy as np
import pytest
import yaml

from ipsw9.dinosaurs import lines as ln
from ipsw9.dinosaurs import scaling as sc
from ipsw9.dinosaurs import tail as tl
from ipsw9.dinosaurs.data import simulate_measurements

ROOT = Path(__file__).resolve().parents[2]
# fig_limb_scaling is always real data (dinosaurs.limbs); the others follow the measurements.
LIMB_CAPTION = ROOT / "workflow" / "report" / "dinosaurs" / "fig_limb_scaling.rst"
CAPTIONS = sorted(p for p in (ROOT / "workflow" / "report" / "dinosaurs").glob("*.rst")
                  if p != LIMB_CAPTION)


def _defaults(schema: dict) -> dict:
    """Defaults of a (nested) JSON schema object, as Snakemake's validation fills them in."""
    out = {}
    for key, sub in schema.get("properties", {}).items():
        if sub.get("type") == "object" and "properties" in sub and key != "models":
            out[key] = _defaults(sub)
        elif "default" in sub:
            out[key] = copy.deepcopy(sub["default"])
    return out


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _config(*files: str) -> dict:
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "dinosaurs.schema.yaml").read_text())
    cfg = _defaults(schema)
    for f in files:
        # a config file holds only what differs from the schema: maybe no dinosaurs section
        cfg = _merge(cfg, (yaml.safe_load((ROOT / "config" / f).read_text()) or {}).get(
            "dinosaurs", {}))
    return {"dinosaurs": cfg}


def _render(path: Path, config: dict) -> str:
    return jinja2.Template(path.read_text()).render(snakemake=types.SimpleNamespace(config=config))


@pytest.fixture(scope="module")
def default_text():
    cfg = _config("config.yaml")
    return {p.stem: _render(p, cfg) for p in CAPTIONS}


def test_every_caption_renders_and_states_the_data_kind(default_text):
    assert set(default_text) == {"fig_1_4", "fig_1_5", "fig_frequency_ratio", "fig_tail_modes",
                                 "fig_tail_simulation"}
    for name, text in default_text.items():
        assert "synthetic" in text, name
        assert "(1." in text or "Figure 1." in text, name  # names the proceedings' equation
    real = _merge(_config("config.yaml"), {"dinosaurs": {"measurements": "my.csv"}})
    for p in CAPTIONS:
        text = _render(p, real)
        assert "synthetic" not in text and "real" in text, p.stem
        assert "Default run" not in text, p.stem


def test_limb_caption_states_real_data_and_why_the_tails_stay_synthetic():
    text = _render(LIMB_CAPTION, _config("config.yaml"))
    assert text.startswith("**Real data**") and "no public machine-readable table" in text
    assert "Figure 1.4" in text


def test_default_run_numbers_appear_only_for_the_default_config():
    test_cfg = _config("config.yaml", "test.yaml")
    for p in CAPTIONS:
        assert "Default run" not in _render(p, test_cfg), p.stem


def test_default_run_numbers_in_the_captions_are_current(default_text):
    """The numbers quoted for the default run are what the code computes for it now."""
    sim = _config("config.yaml")["dinosaurs"]["simulate"]
    table, _ = simulate_measurements({"biped": sim["n_biped"], "quadruped": sim["n_quadruped"]},
                                     seed=sim["seed"])
    for g, sub in table.groupby("group"):
        lx, ly = np.log10(sub.leg_length_m.to_numpy()), np.log10(sub.tail_length_m.to_numpy())
        f = ln.fit_line(lx, ly, "sma")
        assert f"{f.slope:.2f} [{f.slope_ci[0]:.2f}, {f.slope_ci[1]:.2f}]" in \
            default_text["fig_1_4"].replace("\n", " "), g
        ex = sc.optimal_exponents(sub.tail_length_m, sub.leg_length_m, sub.tail_radius_m, alpha=0.05)
        ci = ex.conf_int()
        for k in range(2):
            assert f"{ex.params[k]:.2f} [{ci[k, 0]:.2f}, {ci[k, 1]:.2f}]" in \
                default_text["fig_1_5"].replace("\n", " "), (g, k)
        assert f"{ex.log_sd:.3f} dex" in default_text["fig_1_5"].replace("\n", " "), g
    tail = _config("config.yaml")["dinosaurs"]["tail"]
    template = tl.TaperedTail(length=1.0, base_radius=1.0, tip_fraction=tail["tip_fraction"],
                              density=tail["density_kg_m3"], e_bone=tail["e_bone_pa"],
                              e_collagen=tail["e_collagen_pa"],
                              joint_fraction=tail["joint_fraction"],
                              column_fraction=tail["column_fraction"],
                              rotary_inertia=tail["rotary_inertia"])
    modes, _ = tl.taxon_modes(table, template, n_blocks=tail["n_blocks"],
                              n_modes=tail["n_modes"])
    sync = tl.synchrony_tests(modes, band=0.2).set_index(["group", "statistic"])
    text = default_text["fig_frequency_ratio"].replace("\n", " ")
    for g in ("biped", "quadruped"):
        r = sync.loc[(g, "geomean_ratio_mode1")]
        assert f"{r.estimate:.1f} [{r.ci_low:.1f}, {r.ci_high:.1f}]" in text, g
        assert sync.loc[(g, "share_with_mode_within_0.2"), "estimate"] == 0.0  # "no taxon"
