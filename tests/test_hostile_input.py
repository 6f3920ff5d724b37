"""Hostile input (issue 13): each test reproduces one attack and asserts the clear error or the
safe outcome.  Items are numbered as in the issue."""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path
from types import SimpleNamespace

import jinja2
import pytest
import yaml
from docutils.core import publish_parts

from ipsw9.config import MAX_CONFIG_VALUES, ConfigError, validate_config

ROOT = Path(__file__).resolve().parents[1]
SCHEMAS = ROOT / "workflow" / "schemas"
REPORT = ROOT / "workflow" / "report"
CHAPTERS = ["dinosaurs", "footwear", "seismic", "equity", "reservoir"]

# A path that, pasted into reStructuredText, becomes live HTML and a local-file inclusion.
INJECTION = ("/tmp/x\n\n.. raw:: html\n\n   <img src=x onerror=alert(1)>\n\n"
             ".. include:: /etc/hostname\n\nz.csv")


def default_config() -> dict:
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    validate_config(cfg, SCHEMAS)
    return cfg


def input_file_keys(schema: dict, prefix: tuple = ()) -> list[tuple]:
    keys = []
    for name, sub in schema.get("properties", {}).items():
        if sub.get("x-input-file"):
            keys.append((*prefix, name))
        elif "properties" in sub:
            keys += input_file_keys(sub, (*prefix, name))
    return keys


def all_input_file_keys() -> list[tuple]:
    return [k for c in CHAPTERS if (SCHEMAS / f"{c}.schema.yaml").exists()
            for k in input_file_keys(yaml.safe_load((SCHEMAS / f"{c}.schema.yaml").read_text()),
                                     (c,))]


def _set(cfg: dict, key: tuple, value) -> None:
    for p in key[:-1]:
        cfg = cfg[p]
    cfg[key[-1]] = value


# --- 1: HTML injection / local-file inclusion through input paths in the report's RST ---------

def test_1_no_template_interpolates_a_path_even_when_rendered_with_raw_and_include_on():
    """Render every caption (and the front page) as Snakemake does, with a hostile value in every
    input-file key that skipped validation, through docutils with raw/include ENABLED: the text
    must not contain the path, so no markup of it can survive."""
    cfg = default_config()
    for key in all_input_file_keys():
        _set(cfg, key, INJECTION)
    env = jinja2.Environment(trim_blocks=True, lstrip_blocks=True)
    snakemake = SimpleNamespace(config=cfg)
    templates = sorted(REPORT.rglob("*.rst"))
    assert len(templates) > 20
    for rst in templates:
        text = env.from_string(rst.read_text()).render(snakemake=snakemake, categories={},
                                                       files={})
        assert "onerror" not in text and "include::" not in text, rst
        html = publish_parts(text, writer_name="html",
                             settings_overrides={"raw_enabled": True,
                                                 "file_insertion_enabled": True,
                                                 "report_level": 5})["html_body"]
        assert "<img" not in html and "onerror" not in html, rst


@pytest.mark.parametrize("bad", [
    "data/x\n\n.. raw:: html\n\n<img src=x>.csv",   # newline: starts a directive
    "data/.. include:: /etc/hostname",              # directive text in a folder name
    "data/`x`_.csv", "data/<script>.csv", "data/a|b|.csv", "data/a\x1b[2J.csv",
])
def test_1_markup_or_control_characters_in_a_path_key_are_refused(bad, tmp_path):
    key = all_input_file_keys()[0]
    cfg = default_config()
    _set(cfg, key, bad)
    with pytest.raises(ConfigError, match=rf"'{re.escape('.'.join(key))}'"):
        validate_config(cfg, SCHEMAS)


def test_1_an_ordinary_path_with_spaces_and_dots_is_accepted(tmp_path):
    f = tmp_path / "my data v1.2 (final)" / "measurements.csv"
    f.parent.mkdir()
    f.write_text("x\n")
    cfg = default_config()
    _set(cfg, ("dinosaurs", "measurements"), str(f))
    validate_config(cfg, SCHEMAS)


# --- 7: config values: non-finite numbers, unbounded counts, alias bombs, huge echoes ---------

def _numeric_keys(schema: dict, prefix: tuple = ()) -> list[tuple[tuple, dict]]:
    out = []
    for name, sub in schema.get("properties", {}).items():
        types = sub.get("type")
        types = types if isinstance(types, list) else [types]
        if "number" in types or "integer" in types:
            out.append(((*prefix, name), sub))
        if "properties" in sub:
            out += _numeric_keys(sub, (*prefix, name))
    return out


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_7_non_finite_numbers_are_refused_naming_the_key(value):
    for chapter in CHAPTERS:
        schema = yaml.safe_load((SCHEMAS / f"{chapter}.schema.yaml").read_text())
        key, _ = next(k for k in _numeric_keys(schema, (chapter,))
                      if "number" in str(k[1].get("type")))
        cfg = default_config()
        _set(cfg, key, value)
        with pytest.raises(ConfigError, match=rf"'{re.escape('.'.join(key))}'.*not a finite"):
            validate_config(cfg, SCHEMAS)
    # ... also where the schema accepts an array of numbers
    cfg = default_config()
    cfg["footwear"]["stewart"]["origins"] = [0.0, value, 0.1]
    with pytest.raises(ConfigError, match=r"'footwear\.stewart\.origins\.1'"):
        validate_config(cfg, SCHEMAS)


def test_7_every_integer_count_has_a_schema_maximum():
    missing = []
    for chapter in CHAPTERS:
        schema = yaml.safe_load((SCHEMAS / f"{chapter}.schema.yaml").read_text())
        for key, sub in _numeric_keys(schema, (chapter,)):
            items = sub
            if "integer" in str(sub.get("type")) and "maximum" not in items \
                    and "exclusiveMaximum" not in items:
                missing.append(".".join(key))

        def arrays(s, prefix):
            for name, sub in s.get("properties", {}).items():
                it = sub.get("items")
                if isinstance(it, dict) and "integer" in str(it.get("type")) \
                        and "maximum" not in it:
                    missing.append(".".join((*prefix, name)) + "[]")
                if "properties" in sub:
                    arrays(sub, (*prefix, name))
        arrays(schema, (chapter,))
    assert not missing, f"integer options without a maximum: {missing}"


def test_7_a_huge_count_is_refused_before_the_dag_is_built():
    cfg = default_config()
    cfg["seismic"]["n_tiles"] = 200_000
    with pytest.raises(ConfigError, match=r"'seismic\.n_tiles'"):
        validate_config(cfg, SCHEMAS)


def test_7_yaml_alias_bomb_is_refused_quickly_with_a_short_message():
    levels = ["a: &a [x, x, x, x, x, x, x, x, x]"]
    for i in range(1, 9):
        prev = chr(ord("a") + i - 1)
        levels.append(f"{chr(ord('a') + i)}: &{chr(ord('a') + i)} "
                      f"[*{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}, *{prev}]")
    bomb = "\n".join(levels) + "\n"
    assert len(bomb) < 600
    cfg = default_config()
    cfg["footwear"]["bomb"] = yaml.safe_load(bomb)["i"]  # 9 * 8**8 = 150 million leaves
    with pytest.raises(ConfigError) as err:
        validate_config(cfg, SCHEMAS)
    assert str(MAX_CONFIG_VALUES) in str(err.value)
    assert len(str(err.value)) < 300


def test_7_echoed_values_are_truncated():
    cfg = default_config()
    cfg["footwear"]["stewart"]["origins"] = ["x" * 1_000_000, 0.0, 0.1]
    with pytest.raises(ConfigError) as err:
        validate_config(cfg, SCHEMAS)
    assert "footwear.stewart.origins" in str(err.value)
    assert len(str(err.value)) < 400


def test_7_the_shipped_configs_stay_valid():
    for path in sorted((ROOT / "config").glob("*.yaml")):
        cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
        for k, v in (yaml.safe_load(path.read_text()) or {}).items():
            cfg[k] = {**(cfg.get(k) or {}), **(v or {})} if isinstance(v, dict) else v
        for key in all_input_file_keys():  # real-data files need not be on this machine
            try:
                _set(cfg, key, None)
            except KeyError:
                pass
        validate_config(copy.deepcopy(cfg), SCHEMAS)
