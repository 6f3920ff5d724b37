"""A default is written once, in the schema (CONTRIBUTING.md, rule 1)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SCHEMAS = ROOT / "workflow" / "schemas"


def _schema_defaults(node, prefix=()):
    """(path, default) of every schema key that writes a default."""
    for key, sub in (node.get("properties") or {}).items():
        path = (*prefix, key)
        if "default" in sub:
            yield path, sub["default"]
        yield from _schema_defaults(sub, path)


def _schema(name):
    return yaml.safe_load((SCHEMAS / f"{name}.schema.yaml").read_text())


def _all_defaults():
    out = dict(_schema_defaults(_schema("config")))
    for chapter in ("dinosaurs", "footwear", "seismic", "equity", "reservoir"):
        out.update({(chapter, *k): v for k, v in _schema_defaults(_schema(chapter))})
    return out


def _leaves(node, prefix=()):
    if isinstance(node, dict) and node:
        for k, v in node.items():
            yield from _leaves(v, (*prefix, k))
    else:
        yield prefix, node


def test_config_yaml_holds_only_values_that_differ_from_the_schema():
    defaults = _all_defaults()
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text()) or {}
    repeated = [".".join(k) for k, v in _leaves(config) if k and k in defaults
                and defaults[k] == v]
    assert not repeated, f"config/config.yaml repeats schema defaults: {repeated}"


def _schema_keys():
    keys = {k[-1] for k in _all_defaults()}
    return keys


#: Names under which scripts and modules hold a config section (``p = args.params``, ...).
CONFIG_NAMES = {"p", "params", "cfg", "config", "conf", "section", "settings", "tuning", "spec"}


def _root_name(node: ast.AST) -> str | None:
    """``p`` of ``p``, ``p["a"]``, ``p.a``, ``args.params`` (the last attribute counts)."""
    while isinstance(node, ast.Subscript):
        node = node.value
    if isinstance(node, ast.Attribute):
        return node.attr
    return node.id if isinstance(node, ast.Name) else None


def _get_calls_with_default(path: Path, keys: set[str]):
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr in ("get", "setdefault") and len(node.args) == 2
                and _root_name(node.func.value) in CONFIG_NAMES
                and isinstance(node.args[0], ast.Constant) and node.args[0].value in keys):
            yield f"{path.relative_to(ROOT)}:{node.lineno}: .{node.func.attr}({node.args[0].value!r}, ...)"


@pytest.mark.parametrize("tree", ["scripts", "src/ipsw9"])
def test_no_script_or_module_writes_a_config_default_again(tree):
    """``p.get("key", default)`` on a config key would be a second copy of the schema's default
    (three such copies had drifted from it)."""
    keys = _schema_keys()
    found = [hit for path in sorted((ROOT / tree).rglob("*.py"))
             for hit in _get_calls_with_default(path, keys)]
    assert not found, "\n".join(found)
