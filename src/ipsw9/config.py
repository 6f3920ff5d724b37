"""Validation of the workflow configuration against ``workflow/schemas/*.schema.yaml``.

The top-level schema (``config.schema.yaml``) lists the chapters; each chapter's section is
validated against ``<chapter>.schema.yaml``.  Defaults declared in the schemas are filled in.
Schemas mark input files with ``x-input-file: true``; a non-null value must name an existing
file.  Every failure raises :class:`ConfigError` naming the dotted config key, so a run stops
before any job starts.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping, MutableMapping
from pathlib import Path
from typing import Any

import jsonschema
import yaml


class ConfigError(ValueError):
    """A configuration value is invalid; the message names the key."""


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
    with open(path) as fh:
        return yaml.safe_load(fh)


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
        raise ConfigError(f"config key '{key}': {e.message}")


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
            if datasets is not None and isinstance(value, str) and value in datasets:
                ds = datasets[value]
                _set_dotted(config, key, str(Path(config["data"]["raw_dir"], ds.name,
                                                  ds.primary.name)))
                used[key] = ds
                continue
            if not isinstance(value, str) or not Path(value).is_file():
                known = f" nor a dataset of data/sources.yaml ({', '.join(datasets)})" if datasets else ""
                raise ConfigError(f"config key '{key}': input file {value!r} does not exist"
                                  f"{known}")
    return used


def _set_dotted(config: MutableMapping[str, Any], key: str, value: Any) -> None:
    *parents, leaf = key.split(".")
    node: Any = config
    for p in parents:
        node = node[p]
    node[leaf] = value
