"""Run ``snakemake --report`` with strict, safe reStructuredText rendering.

Snakemake renders every caption and the report's front page with docutils' defaults: warnings
become a red "Docutils System Messages" block inside the report, and the ``raw`` and ``include``
directives are enabled.  This entry point patches the two docutils calls of
``snakemake.report`` so that

- any docutils warning or error stops the build (``halt_level`` 2): a broken caption can never
  ship, the build fails naming the problem instead;
- ``raw`` HTML and file insertion (``include``, ``csv-table :file:``) are disabled: text that
  reaches a caption can neither inject markup nor copy a local file into the report.

Usage: ``python -m ipsw9.strict_report <snakemake arguments>`` (what ``build_report.py`` runs).
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any

SAFE_DOCUTILS_SETTINGS: dict[str, Any] = {
    "halt_level": 2,            # 2 = warning: stop on any warning or error
    "report_level": 2,
    "raw_enabled": False,
    "file_insertion_enabled": False,
    "traceback": True,
}


def _strict(fn: Callable[..., Any]) -> Callable[..., Any]:
    def wrapped(*args: Any, **kwargs: Any) -> Any:
        overrides = dict(kwargs.pop("settings_overrides", None) or {})
        overrides.update(SAFE_DOCUTILS_SETTINGS)
        return fn(*args, settings_overrides=overrides, **kwargs)

    wrapped.__name__ = getattr(fn, "__name__", "publish")
    return wrapped


def patch_snakemake_report() -> None:
    """Make ``snakemake.report``'s docutils calls strict and safe (idempotent)."""
    import snakemake.report as smk_report

    for name in ("publish_parts", "publish_file"):
        fn = getattr(smk_report, name)
        if not getattr(fn, "_ipsw9_strict", False):
            strict = _strict(fn)
            strict._ipsw9_strict = True  # type: ignore[attr-defined]
            setattr(smk_report, name, strict)


def main(argv: list[str] | None = None) -> int:
    patch_snakemake_report()
    from snakemake.cli import main as snakemake_main

    snakemake_main(sys.argv[1:] if argv is None else argv)  # exits with snakemake's status
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
