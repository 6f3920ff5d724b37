"""Compile the chapter's numba kernels once, before the tile jobs that run them (they then load
them from numba's cache): their signatures, and what was compiled or loaded, in what time."""

from __future__ import annotations

import argparse
from pathlib import Path

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import write_json
from ipsw9.seismic.kernels import compile_kernels


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    params_arg(ap)
    ap.add_argument("--kernels", required=True, help="versions and signatures (JSON)")
    ap.add_argument("--timing", required=True, help="compiled/loaded, CPU s, peak RSS (JSON)")
    a = ap.parse_args(argv)
    log = configure_logging()
    kernels, timing = compile_kernels(Path(a.kernels).parent, n_ky=a.params["n_ky"],
                                      n_kx=a.params["n_kx"])
    write_json(kernels, a.kernels)
    write_json(timing, a.timing)
    for name, k in timing["kernels"].items():
        log.info("%s: %d compiled, %d loaded", name, k["compiled"], k["loaded"])
    log.info("%.2f CPU s, peak RSS %.0f MB", timing["cpu_seconds"], timing["peak_rss_mb"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
