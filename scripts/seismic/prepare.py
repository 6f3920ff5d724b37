"""Load the section (.npy / SEG-Y or the synthetic one), crop, decimate, validate; write image.npy."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import save_npy, write_json
from ipsw9.seismic.data import prepare_section


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True, help="input section (.npy, .sgy, .segy)")
    ap.add_argument("--synthetic", action="store_true", help="the input is the synthetic section")
    ap.add_argument("--section", required=True, help="the prepared section (image.npy)")
    ap.add_argument("--meta", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img, meta, warnings = prepare_section(
        a.image, crop=p["crop"], decimate=p["decimate"], sample_interval=p["sample_interval"],
        sample_unit=p["sample_unit"], trace_spacing=p["trace_spacing"], synthetic=a.synthetic)
    for w in warnings:
        log.warning("%s", w)
    save_npy(img, a.section)
    write_json(meta, a.meta)
    log.info("section %s from %s", img.shape, a.image)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
