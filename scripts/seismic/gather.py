"""Gather: index the tile cubes as one cube (cube.json); nothing is copied."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging
from ipsw9.seismic.stransform import write_tile_index


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sides", nargs="+", required=True, help="tile sidecar .json files in order")
    ap.add_argument("--cube", required=True, help="the cube's index (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    idx = write_tile_index(a.sides, a.cube)
    log.info("cube %s from %d tiles", idx["shape"], len(a.sides))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
