"""Load the section (.npy / SEG-Y or the synthetic one), crop, decimate, validate; write image.npy."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import save_npy, write_json
from ipsw9.seismic.data import load_image, segy_sample_interval


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True, help="input section (.npy, .sgy, .segy)")
    ap.add_argument("--synthetic", action="store_true", help="the input is the synthetic section")
    ap.add_argument("--out", required=True)
    ap.add_argument("--meta", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = load_image(a.image, crop=p.get("crop"), decimate=p.get("decimate"))
    dec = p.get("decimate") or [1, 1]
    dt = p.get("sample_interval", 0.004)
    header_dt = None
    if a.image.lower().endswith((".sgy", ".segy")):
        header_dt = segy_sample_interval(a.image)
        if header_dt is not None and p.get("sample_unit", "s") == "s" \
                and abs(header_dt - dt) > 1e-9:
            log.warning("%s: SEG-Y header says sample interval %g s, config says %g s; using "
                        "the config value", a.image, header_dt, dt)
    save_npy(img.astype("float32"), a.out)
    write_json({
        "source": a.image, "synthetic": a.synthetic, "shape": list(img.shape),
        "crop": p.get("crop"), "decimate": dec,
        "sample_interval": dt * dec[0], "segy_header_sample_interval": header_dt,
        "sample_unit": p.get("sample_unit", "s"),
        "trace_spacing": p.get("trace_spacing", 25.0) * dec[1],
        # Where the (cropped) section starts on the file's axes: figures label time/depth and
        # distance from here, not from 0 (a crop starting at row 100 of 4 ms data starts at
        # 0.4 s).
        "y_start": (p["crop"][0] if p.get("crop") else 0) * p.get("sample_interval", 0.004),
        "x_start": (p["crop"][2] if p.get("crop") else 0) * p.get("trace_spacing", 25.0),
        "rms": float(img.std()),
    }, a.meta)
    log.info("section %s from %s", img.shape, a.image)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
