"""Shared command-line plumbing for the thin scripts in ``scripts/<chapter>/``."""

from __future__ import annotations

import argparse
import json
import logging
import sys
from typing import Any


def configure_logging(level: int = logging.INFO) -> logging.Logger:
    """Log to stderr (Snakemake rules redirect it to ``results/logs/...``)."""
    logging.basicConfig(
        level=level, stream=sys.stderr, force=True,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    return logging.getLogger("ipsw9")


def params_arg(parser: argparse.ArgumentParser) -> None:
    """Add ``--params JSON``: the rule's config section, passed as one JSON string."""
    parser.add_argument("--params", type=json.loads, default={},
                        help="JSON object of parameters (the rule's config section)")


def get(params: dict[str, Any], key: str, default: Any) -> Any:
    return params.get(key, default) if params else default
