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
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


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
    path = SCHEMAS / f"{chapter}.schema.yaml"
    if not path.exists():
        pytest.skip(f"chapter {chapter} has not landed")
    return yaml.safe_load(path.read_text())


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


@pytest.mark.parametrize("chapter", ["dinosaurs", "footwear", "seismic", "equity", "reservoir"])
def test_missing_input_file_and_wrong_type_are_named(chapter, tmp_path):
    schema = _chapter_schema_keys(chapter)
    keys = _input_file_keys(schema)
    for key in keys:
        cfg = default_config()
        validate_config(cfg, SCHEMAS)  # fills defaults
        node = cfg[chapter]
        *parents, leaf = key.split(".")
        for p in parents:
            node = node[p]
        node[leaf] = str(tmp_path / "absent.csv")
        with pytest.raises(ConfigError, match=rf"'{chapter}\.{key}': input file .* does not exist"):
            validate_config(cfg, SCHEMAS)
    # A wrong type on some scalar key of the chapter is caught with its dotted name.
    cfg = default_config()
    validate_config(cfg, SCHEMAS)
    scalar = next(
        (k, v) for k, v in schema.get("properties", {}).items()
        if v.get("type") in ("integer", "number", "boolean")
    ) if any(v.get("type") in ("integer", "number", "boolean")
             for v in schema.get("properties", {}).values()) else None
    if scalar is None:
        # Search one level down for a scalar option.
        for sec, sub in schema.get("properties", {}).items():
            for k, v in sub.get("properties", {}).items():
                if v.get("type") in ("integer", "number", "boolean"):
                    scalar = (f"{sec}.{k}", v)
                    break
            if scalar:
                break
    assert scalar is not None, f"{chapter} schema declares no typed scalar option"
    key, _ = scalar
    bad = copy.deepcopy(cfg)
    node = bad[chapter]
    *parents, leaf = key.split(".")
    for p in parents:
        node = node[p]
    node[leaf] = "not a number"
    with pytest.raises(ConfigError, match=rf"'{chapter}\.{key}'"):
        validate_config(bad, SCHEMAS)
