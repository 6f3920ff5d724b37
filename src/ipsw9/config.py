"""Validation of the workflow configuration against ``workflow/schemas/*.schema.yaml``.

The top-level schema (``config.schema.yaml``) lists the chapters; each chapter's section is
validated against ``<chapter>.schema.yaml``.  Defaults declared in the schemas are filled in.
Schemas mark input files with ``x-input-file: true``; a non-null value must name an existing
file.  Every failure raises :class:`ConfigError` naming the dotted config key, so a run stops
before any job starts.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterator, Mapping, MutableMapping
from pathlib import Path
from typing import Any

import jsonschema
import yaml


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key."""


# A config is a small tree; a YAML alias bomb ("a: &a [x, x]", "b: &b [*a, *a]", ...) is a tiny
# file that expands to billions of values when walked, dumped or echoed in an error.
MAX_CONFIG_VALUES = 100_000
# Echoed config values are cut to this many characters in error messages.
MAX_ECHO = 120
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")
# reStructuredText / HTML markup in a file name: directive or comment start, role or literal
# quote, substitution, interpreted text, tags.  No real data path needs these characters.
_MARKUP = re.compile(r"(^|\s)\.\.(\s|$)|::|`|\||<|>|\*\*|_`")


def _echo(value: Any) -> str:
    """``repr(value)`` cut to :data:`MAX_ECHO` characters (error messages stay one short line)."""
    text = repr(value)
    return text if len(text) <= MAX_ECHO else text[:MAX_ECHO] + f"... ({len(text)} characters)"


def _walk(node: Any, path: tuple[str, ...], budget: list[int]) -> Iterator[tuple[str, Any]]:
    budget[0] -= 1
    if budget[0] < 0:
        raise ConfigError(f"config holds more than {MAX_CONFIG_VALUES} values (a YAML alias "
                          f"bomb?); stopped at key '{'.'.join(path) or '<top level>'}'")
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _walk(v, (*path, str(k)), budget)
    elif isinstance(node, (list, tuple)):
        for i, v in enumerate(node):
            yield from _walk(v, (*path, str(i)), budget)
    else:
        yield ".".join(path) or "<top level>", node


def check_config_values(config: Any) -> None:
    """Reject what a JSON schema cannot: too many values, non-finite numbers, control characters.

    Walks every value (shared YAML aliases counted each time they are reached, so an alias bomb
    stops after :data:`MAX_CONFIG_VALUES`).  NaN and +-Inf pass ``minimum``/``exclusiveMinimum``
    (every comparison with NaN is false) and would crash a job later, so they are errors here;
    so are control characters (newlines, escapes) in any string.  Raises :class:`ConfigError`
    naming the dotted key.
    """
    for key, value in _walk(config, (), [MAX_CONFIG_VALUES]):
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"config key '{key}': {value} is not a finite number")
        if isinstance(value, str) and _CONTROL.search(value):
            raise ConfigError(f"config key '{key}': control character in {_echo(value)}")


def check_path_text(key: str, value: str) -> None:
    """Reject file names holding markup (see :data:`_MARKUP`): paths are data, never markup."""
    if _CONTROL.search(value) or _MARKUP.search(value):
        raise ConfigError(f"config key '{key}': file name {_echo(value)} holds control or markup "
                          "characters (:: .. ` | < > **); rename the file or folder")


def _extend_with_default(validator_class: type) -> type:
    validate_properties = validator_class.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):  # type: ignore[no-untyped-def]
        if isinstance(instance, dict):
            for prop, sub in properties.items():
                if "default" in sub and prop not in instance:
                    default = sub["default"]
                    instance[prop] = (dict(default) if isinstance(default, dict)
                                      else list(default) if isinstance(default, list)
                                      else default)
        yield from validate_properties(validator, properties, instance, schema)

    return jsonschema.validators.extend(validator_class, {"properties": set_defaults})


_Validator = _extend_with_default(jsonschema.Draft202012Validator)


def load_schema(path: str | os.PathLike[str]) -> dict[str, Any]:
    # libyaml's loader when present: the schema is read on every Snakemake start.
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    with open(path) as fh:
        return yaml.load(fh, Loader=loader)


def _key(prefix: str, path: Any) -> str:
    parts = [prefix] if prefix else []
    parts += [str(p) for p in path]
    return ".".join(parts) or "<top level>"


def _validate(instance: Any, schema: dict[str, Any], prefix: str) -> None:
    errors = sorted(_Validator(schema).iter_errors(instance), key=lambda e: list(e.path))
    if errors:
        e = errors[0]
        key = _key(prefix, e.absolute_path)
        if e.validator == "additionalProperties":
            extra = sorted(set(e.instance) - set(e.schema.get("properties", {})))
            raise ConfigError(f"config key '{_key(key if key != '<top level>' else '', [extra[0]])}'"
                              f": unknown key (allowed: {sorted(e.schema.get('properties', {}))})")
        # jsonschema's message starts with repr(instance): cut it, a value may be huge.
        message = e.message
        if len(message) > 2 * MAX_ECHO:
            message = f"{_echo(e.instance)} fails '{e.validator}' {_echo(e.validator_value)}"
        raise ConfigError(f"config key '{key}': {message}")


def _input_file_keys(schema: dict[str, Any], instance: Any, path: tuple[str, ...] = ()
                     ) -> Iterator[tuple[str, Any]]:
    if not isinstance(schema, dict):
        return
    if schema.get("x-input-file"):
        yield ".".join(path), instance
        return
    if isinstance(instance, dict):
        for prop, sub in schema.get("properties", {}).items():
            if prop in instance:
                yield from _input_file_keys(sub, instance[prop], (*path, prop))


def validate_config(config: MutableMapping[str, Any], schema_dir: str | os.PathLike[str],
                    datasets: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """Validate ``config`` in place (filling defaults); raise :class:`ConfigError` naming the key.

    Parameters
    ----------
    config : the merged Snakemake config (``config`` in the Snakefile).
    schema_dir : folder holding ``config.schema.yaml`` and ``<chapter>.schema.yaml``.
    datasets : the datasets of ``data/sources.yaml`` (:func:`ipsw9.datasets.load_sources`). An
        input-file key whose value is a dataset's name is replaced by that dataset's primary file
        under ``data.raw_dir`` (fetched by the workflow), instead of having to exist.

    Returns
    -------
    ``{dotted key: Dataset}`` for every input key that named a dataset.
    """
    schema_dir = Path(schema_dir)
    used: dict[str, Any] = {}
    check_config_values(config)
    top = load_schema(schema_dir / "config.schema.yaml")
    _validate(config, top, "")
    for chapter in top.get("properties", {}):
        sub_path = schema_dir / f"{chapter}.schema.yaml"
        if chapter not in config or not sub_path.exists():
            continue
        sub = load_schema(sub_path)
        _validate(config[chapter], sub, chapter)
        for key, value in _input_file_keys(sub, config[chapter], (chapter,)):
            if value is None:
                continue
            if isinstance(value, str):
                check_path_text(key, value)
            if datasets is not None and isinstance(value, str) and value in datasets:
                ds = datasets[value]
                _set_dotted(config, key, str(Path(config["data"]["raw_dir"], ds.name,
                                                  ds.primary.name)))
                used[key] = ds
                continue
            if not isinstance(value, str) or not Path(value).is_file():
                known = (f" nor a dataset of data/sources.yaml ({', '.join(datasets)})"
                         if datasets else "")
                raise ConfigError(f"config key '{key}': input file {_echo(value)} does not exist"
                                  f"{known}")
    return used


def _set_dotted(config: MutableMapping[str, Any], key: str, value: Any) -> None:
    *parents, leaf = key.split(".")
    node: Any = config
    for p in parents:
        node = node[p]
    node[leaf] = value


def default_config(schema_dir: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """The whole configuration as the schemas' defaults give it (what ``config/config.yaml``,
    which is empty, runs with): for tests and benchmarks that need a chapter's settings without
    writing a default a second time.  ``schema_dir`` defaults to this checkout's
    ``workflow/schemas``."""
    from pathlib import Path

    if schema_dir is None:
        schema_dir = Path(__file__).resolve().parents[2] / "workflow" / "schemas"
    config: dict[str, Any] = {}
    validate_config(config, schema_dir)
    return config
