"""Local-spectrum explorer page (explorer.html): section, pseudosection overlay, local spectra
with picked peaks and voice maps, the cube decimated to the size budget."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.seismic.explore import load_explorer_files, write_explorer


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--classes", required=True)
    ap.add_argument("--peaks", required=True)
    ap.add_argument("--cube", required=True, help="cube.json (gathered tile index)")
    ap.add_argument("--html", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    data = load_explorer_files(a.image, a.meta, a.classes, a.peaks, a.cube)
    dec = write_explorer(data, a.html, float(a.params["max_mb"]))
    log.info("%s Page: %.2f MiB.", dec.describe(), dec.page_bytes / 2**20)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
