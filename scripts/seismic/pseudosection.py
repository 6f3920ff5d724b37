"""k-means pseudosection from the peaks -> classes.npy, its stats and timing."""

from __future__ import annotations

import argparse
import time

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, save_npy, write_json
from ipsw9.seismic.classify import pseudosection
from ipsw9.seismic.peaks import peakset_from_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--meta", required=True, help="image.json (the section's shape)")
    ap.add_argument("--peaks", required=True)
    ap.add_argument("--classes", required=True)
    ap.add_argument("--stats", required=True)
    ap.add_argument("--timing", required=True, help="seconds of the fit (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    shape = tuple(read_json(a.meta)["shape"])
    ps = peakset_from_table(a.peaks, shape)
    t0 = time.perf_counter()
    res = pseudosection(ps, shape, p["n_classes"], seed=p["seed"])
    dt = time.perf_counter() - t0
    save_npy(res.classes, a.classes)
    write_json(res.stats(), a.stats)
    write_json({"seconds": dt, "pixels_per_second": res.classes.size / dt}, a.timing)
    log.info("k-means of %d pixels in %.2f s\n%s", res.classes.size, dt, res.summary_frame())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
