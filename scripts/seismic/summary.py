"""results/seismic/summary.json: the chapter's headline numbers and provenance."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, read_records
from ipsw9.provenance import write_summary
from ipsw9.seismic.headline import chapter_headline
from ipsw9.seismic.stransform import open_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--methods", required=True)
    ap.add_argument("--layers", required=True)
    ap.add_argument("--sparse", required=True)
    ap.add_argument("--inputs", nargs="*", default=[], help="the user's input files")
    ap.add_argument("--summary", required=True)
    a = ap.parse_args(argv)
    configure_logging()
    meta = read_json(a.meta)
    headline = chapter_headline(meta, open_cube(a.cube).meta, read_records(a.methods),
                                read_json(a.layers), read_json(a.sparse))
    write_summary(a.summary, headline, chapter="seismic", inputs=a.inputs, config=a.params,
                  synthetic=bool(meta["synthetic"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
