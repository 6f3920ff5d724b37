"""The chapter's config sections validate against its schema; bad values name the key."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from ipsw9.config import ConfigError, validate_config

ROOT = Path(__file__).resolve().parents[2]
SCHEMAS = ROOT / "workflow" / "schemas"


def _section(name: str) -> dict:
    return (yaml.safe_load((ROOT / "config" / name).read_text()) or {}).get("reservoir") or {}


@pytest.mark.parametrize("name", ["config.yaml", "test.yaml"])
def test_shipped_configs_validate_and_fill_defaults(name):
    cfg = {"reservoir": _section(name)}
    validate_config(cfg, SCHEMAS)
    r = cfg["reservoir"]
    assert r["methods"] == ["mlr", "grnn", "rbfn", "rbfn_exact", "gam", "spline", "local_layer",
                            "stepwise"]
    assert r["tuning"]["spline"]["alpha"]
    assert r["simulate"]["seed"] == 20050516


def test_poseidon_config_validates(monkeypatch):
    from ipsw9.datasets import load_sources

    monkeypatch.chdir(ROOT)
    cfg = {"reservoir": _section("reservoir_poseidon.yaml")}
    used = validate_config(cfg, SCHEMAS, datasets=load_sources())
    assert cfg["reservoir"]["input_format"] == "poseidon"
    # the dataset name resolves to the original CSV under data/raw/ (fetched by the workflow)
    assert used["reservoir.attributes"].name == "poseidon_wells"
    assert cfg["reservoir"]["attributes"] == (
        "data/raw/poseidon_wells/poseidon_gitc2021_input_label_04-22_3.csv")


@pytest.mark.parametrize(("section", "key"), [
    ({"methods": ["mlr", "svm"]}, "reservoir.methods.1"),
    ({"tuning": {"grnn": {"sigmas": [1.0]}}}, "reservoir.tuning.grnn.sigmas"),
    ({"attributes": "/no/such/file.csv"}, "reservoir.attributes"),
    ({"drop_bad_rows": "yes"}, "reservoir.drop_bad_rows"),
])
def test_bad_values_name_the_key(section, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        validate_config({"reservoir": section}, SCHEMAS)
