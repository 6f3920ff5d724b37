"""Peak RSS of the cube writer against its memory budget, and pixels/s of peaks + k-means, on the
full F3 inline 362 (463 x 951) from ../shared/data/seismic (skipped if absent).

    python benchmarks/seismic_memory.py [--budget-mb 256] [--n-ky 41] [--n-kx 9]

The writer runs in a child process so that its ``ru_maxrss`` is its own; issue 5's goal is
peak RSS <= budget + 20 %.  The chapter gave up on k-means after two hours for a tenth of its
image; here every pixel of F3 is picked (Gaussian subtraction, 4 peaks) and classified.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

F3 = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "seismic" / \
    "f3_inline362" / "f3_inline362.npy"

CHILD = """
import json, resource, sys, numpy as np
from ipsw9.seismic.data import load_image
from ipsw9.seismic.stransform import voice_grid, write_cube
img = load_image(sys.argv[1])
ky, kx = voice_grid(img.shape, 0.25, int(sys.argv[3]), 0.1, int(sys.argv[4]))
side = write_cube(img, sys.argv[2], ky, kx, memory_mb=float(sys.argv[5]))
print(json.dumps({"maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "batch": side["timing"]["voices_per_batch"], "shape": side["shape"]}))
"""


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget-mb", type=float, default=256)
    ap.add_argument("--n-ky", type=int, default=41)
    ap.add_argument("--n-kx", type=int, default=9)
    a = ap.parse_args(argv)
    if not F3.exists():
        print(f"F3 section absent ({F3}): skipped")
        return 0
    with tempfile.TemporaryDirectory(dir=os.environ.get("IPSW9_BENCH_DIR")) as d:
        cube_path = Path(d) / "f3.npy"
        t0 = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", CHILD, str(F3), str(cube_path),
                              str(a.n_ky), str(a.n_kx), str(a.budget_mb)],
                             capture_output=True, text=True, check=True)
        t_cube = time.perf_counter() - t0
        res = json.loads(out.stdout.strip().splitlines()[-1])
        cube_mb = cube_path.stat().st_size / 2**20
        print(f"# cube of F3 {res['shape']} ({cube_mb:.0f} MiB float32) in {t_cube:.1f} s, "
              f"{res['batch']} voices/batch")
        print(f"peak RSS {res['maxrss_mb']:.0f} MiB vs budget {a.budget_mb:.0f} MiB: "
              f"ratio {res['maxrss_mb'] / a.budget_mb:.2f} (goal <= 1.20)")
        from ipsw9.seismic.classify import pseudosection
        from ipsw9.seismic.peaks import peaks_from_cube
        from ipsw9.seismic.stransform import open_cube

        cube = open_cube(cube_path.with_suffix(".json"))
        npix = cube.shape[2] * cube.shape[3]
        t0 = time.perf_counter()
        ps = peaks_from_cube(cube, 4, method="subtraction", memory_mb=256)
        t_peaks = time.perf_counter() - t0
        t0 = time.perf_counter()
        pseudosection(ps, cube.shape[2:], 6, seed=0)
        t_km = time.perf_counter() - t0
        print(f"peaks (Gaussian subtraction, 4/pixel, {cube.shape[0] * cube.shape[1]} voices): "
              f"{npix / t_peaks:,.0f} pixels/s; k-means (6 classes): {npix / t_km:,.0f} "
              f"pixels/s; all {npix:,} pixels in {t_peaks + t_km:.1f} s "
              f"(the chapter: > 7200 s for a tenth of its image)")
        own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(f"(this process, peaks + k-means, peak RSS {own:.0f} MiB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
