"""Scatter: the attribute maps of this tile's phase-randomised surrogates (the layer test's null).

Surrogate ``i`` goes to tile ``i mod n_tiles`` and has its own random stream, so the null is the
same whatever the number of tiles.  Output: ``(n, 6, Ny, Nx)`` float32 (4 peak attributes of
``attribute_maps``, 2 trace attributes), surrogates in increasing index, and a JSON sidecar.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import atomic_path, write_json
from ipsw9.seismic.layers import surrogate_attributes


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--tile", type=int, required=True)
    ap.add_argument("--n-tiles", type=int, required=True)
    ap.add_argument("--method", default="subtraction")
    ap.add_argument("--pick-sig", type=float, default=1.5)
    ap.add_argument("--memory-mb", type=float, default=256.0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--stats", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image).astype(float)
    cube = json.loads(Path(a.cube).read_text())
    ky, kx = np.asarray(cube["ky_index"]), np.asarray(cube["kx_index"])
    mine = list(range(a.tile, p.get("n_surrogates", 19), a.n_tiles))
    t0, c0 = time.perf_counter(), time.process_time()
    out = Path(a.out)
    with atomic_path(out) as tmp:
        mm = np.lib.format.open_memmap(tmp, mode="w+", dtype=np.float32,
                                       shape=(len(mine), 6, *img.shape))
        offset = mm.offset
        del mm  # header on disk; each surrogate goes in by a positioned write
        with open(tmp, "r+b") as fh:
            for j, i in enumerate(mine):  # each surrogate is a whole transform + peaks
                spec, trace = surrogate_attributes(
                    img, ky, kx, p.get("seed", 2), i, gamma=cube["gamma"], method=a.method,
                    sig=a.pick_sig, memory_mb=a.memory_mb, workdir=out.parent)
                block = np.concatenate([spec, trace]).astype(np.float32)
                os.pwrite(fh.fileno(), memoryview(block).cast("B"), offset + j * block.nbytes)
                log.info("surrogate %d done", i)
    write_json({"tile": a.tile, "surrogates": mine, "seconds": time.perf_counter() - t0,
                "cpu_seconds": time.process_time() - c0}, a.stats)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
