"""One scatter job: the S-transform voices of one ky tile, streamed to a float32 .npy cube."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.seismic.stransform import split_voices, voice_grid, write_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--tile", type=int, required=True)
    ap.add_argument("--out", required=True, help="tile amplitude .npy (sidecar .json beside it)")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image)
    meta = json.loads(open(a.meta).read())
    ky, kx = voice_grid(img.shape, p.get("ky_max", 0.25), p.get("n_ky", 41),
                        p.get("kx_max", 0.1), p.get("n_kx", 9))
    tiles = split_voices(ky.size, p.get("n_tiles", 4))
    sel = tiles[a.tile]  # empty when there are more tiles than ky voices (gather skips it)
    side = write_cube(img, a.out, ky[sel], kx, gamma=p.get("gamma", 1.0),
                      memory_mb=p.get("memory_mb", 256), phase=p.get("phase", False),
                      sample_interval=meta["sample_interval"], trace_spacing=meta["trace_spacing"],
                      sample_unit=meta["sample_unit"], workers=a.threads,
                      meta={"image": a.image, "tile": a.tile, "n_tiles": len(tiles)},
                      y_start=meta.get("y_start", 0.0), x_start=meta.get("x_start", 0.0))
    log.info("tile %d: %d x %d voices, batch %d", a.tile, sel.size, kx.size,
             side["voices_per_batch"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
