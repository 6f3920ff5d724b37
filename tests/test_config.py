"""Config validation: wrong types, unknown keys and missing files stop the run, naming the key."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from ipsw9.config import ConfigError, validate_config

ROOT = Path(__file__).resolve().parents[1]
SCHEMAS = ROOT / "workflow" / "schemas"


def default_config() -> dict:
    """config/config.yaml with the schema's defaults filled in (as the Snakefile does)."""
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    validate_config(cfg, SCHEMAS)
    return cfg


def test_default_and_test_configs_are_valid():
    for name in ("config.yaml", "test.yaml"):
        cfg = default_config()
        override = yaml.safe_load((ROOT / "config" / name).read_text())
        for k, v in override.items():
            cfg.setdefault(k, {}).update(v or {})
        validate_config(cfg, SCHEMAS)


def test_unknown_top_level_key_is_named():
    cfg = default_config()
    cfg["dinosuars"] = {}
    with pytest.raises(ConfigError, match="'dinosuars': unknown key"):
        validate_config(cfg, SCHEMAS)


def _chapter_schema_keys(chapter: str) -> dict:
    return yaml.safe_load((SCHEMAS / f"{chapter}.schema.yaml").read_text())


@pytest.mark.parametrize("chapter", ["dinosaurs", "footwear", "seismic", "equity", "reservoir"])
def test_unknown_chapter_key_is_named(chapter):
    _chapter_schema_keys(chapter)
    cfg = default_config()
    cfg[chapter]["no_such_option"] = 1
    with pytest.raises(ConfigError, match=rf"'{chapter}\.no_such_option': unknown key"):
        validate_config(cfg, SCHEMAS)


def _input_file_keys(schema: dict, prefix: str = "") -> list[str]:
    keys = []
    for name, sub in schema.get("properties", {}).items():
        if sub.get("x-input-file"):
            keys.append(f"{prefix}{name}")
        elif sub.get("type") == "object" or "properties" in sub:
            keys += _input_file_keys(sub, f"{prefix}{name}.")
    return keys


def _first_typed_scalar(schema: dict, prefix: str = "") -> str | None:
    """Dotted name of the first integer/number/boolean option, depth first."""
    for name, sub in schema.get("properties", {}).items():
        if sub.get("type") in ("integer", "number", "boolean"):
            return f"{prefix}{name}"
        if "properties" in sub and (found := _first_typed_scalar(sub, f"{prefix}{name}.")):
            return found
    return None


def _set(cfg: dict, dotted: str, value) -> None:
    *parents, leaf = dotted.split(".")
    for p in parents:
        cfg = cfg[p]
    cfg[leaf] = value


@pytest.mark.parametrize("chapter", ["dinosaurs", "footwear", "seismic", "equity", "reservoir"])
def test_missing_input_file_and_wrong_type_are_named(chapter, tmp_path):
    schema = _chapter_schema_keys(chapter)
    for key in _input_file_keys(schema):
        cfg = default_config()
        validate_config(cfg, SCHEMAS)  # fills defaults
        _set(cfg[chapter], key, str(tmp_path / "absent.csv"))
        with pytest.raises(ConfigError, match=rf"'{chapter}\.{key}': input file .* does not exist"):
            validate_config(cfg, SCHEMAS)
    # A wrong type on a typed option is caught with its dotted name.
    key = _first_typed_scalar(schema)
    assert key is not None, f"{chapter} schema declares no typed scalar option"
    cfg = default_config()
    validate_config(cfg, SCHEMAS)
    bad = copy.deepcopy(cfg)
    _set(bad[chapter], key, "not a number")
    with pytest.raises(ConfigError, match=rf"'{chapter}\.{key}'"):
        validate_config(bad, SCHEMAS)
