"""The seismic chapter rule by rule against its S-transform and the one-pass floor.

    python benchmarks/seismic_chapter.py [--sections f3 penobscot synth2048] [--cores 2]
        [--workdir DIR] [--keep]

Runs the chapter's Snakemake target (default settings: 41 x 9 voices, 4 tiles, 19 surrogates,
``transform.memory_mb`` 256) on each section in its own work folder and prints, per rule
(tiles summed): CPU seconds, the ratio to the transform's CPU seconds (the ``transform_tile_seismic``
jobs) and to the one-pass floor, and the largest peak RSS of its jobs against
``transform.memory_mb`` (the tile jobs' budget).  CPU and RSS are each job's own
``getrusage`` at exit (user + system, ``ru_maxrss``), recorded by a ``sitecustomize`` hook put
on the jobs' ``PYTHONPATH``: Snakemake's ``benchmark:`` files sample the process tree every
few seconds and miss the end of short jobs (they showed 4.5 CPU s for a job whose own clock
counted 7.8), so they are not used for the ratios.  The floor
is one pass over the finished cube in this process: every block of rows read and reduced over
the voices (``max``), as a peak picker must at least do.

Sections: ``f3`` the whole F3 inline 362 (463 x 951, .npy), ``penobscot`` the Penobscot
crossline 1155 (1501 x 601, SEG-Y), ``synth2048`` the seeded synthetic section at 2048 x 2048.

Where the time went (pyinstrument on F3 before these changes; the issue's table had pick_peaks
37.5 s = 5.2x, detect_layers with 6 surrogates 142 s, sparse_seismic 41.7 s, transform 7.2 s):

* pick_peaks: the numpy Gaussian subtraction spent 73 us/pixel on ``(pixels, voices, widths)``
  temporaries and small batched matmuls; the compiled kernel (``peaks_fast``) keeps one
  spectrum in cache and runs the width search SIMD over ky: 11 us/pixel (benchmarks/
  seismic_peaks.py), peaks equal to float32 rounding.  What is left above the kernel is five
  interpreter start-ups (numpy, scipy, pandas, numba: ~0.8 CPU s each) and the gather's table
  (frame 0.5 s, validation 0.45 s, Parquet 0.55 s) and two figures.
* the cube writer lost 90% of its time to first-touch page faults of a fresh output array per
  batch (300 MB/s on this VM): one reused buffer, capped batches, ``pwrite``.
* detect_layers: each surrogate is a whole transform + pick; the transform is at its FFT floor,
  so 19 surrogates cost ~19 transforms (6.5 CPU s each on F3 here: transform to a temporary
  cube, first peak + the second's height, read back).  This is most of the chapter and why
  the whole chapter stays near 27x the transform: the 12x goal needs a surrogate path cheaper
  than a transform (not done; see the issue's report).
* sparse_seismic recomputed the whole cube in memory and interpolated with dense matrices; it
  now reads the transform's tiles and interpolates by two taps, in tile jobs.

Measured on 2 shared cores (load average 6-16 from other work during these runs: CPU seconds
are inflated by contention, ratios within one run are comparable), 19 surrogates:

* F3, whole section (463 x 951): transform 6.6 CPU s; pick_peaks 12.1 s = 1.85x (tiles 1.34x +
  gather 0.51x), floor 0.23 s; layer test (tiles + gather) 145 s; whole chapter 185 s = 28x.
* Penobscot crossline (1501 x 601): transform 11.6 s; pick_peaks 18.7 s = 1.61x; whole chapter
  334 s = 29x.  Gathers within their declared mem_mb except pseudosection_seismic (1.5 GB).
* Synthetic 2048 x 2048 (transform, peaks and sparse steps only): transform 56 s, peak tiles
  57 s (1.02x), tile jobs 400-550 MB RSS: at this size the transform's fixed memory (the
  2 x 2-tiled spectrum, 134 MB, the image and FFT work arrays) alone passes memory_mb 256.
* RSS of the tile jobs against memory_mb 256: transform 169-193 MB, sparse 158-191 MB,
  peak-picking 263-298 MB and surrogate tiles 398-533 MB (the interpreter with numpy, scipy,
  pandas and numba is 160 MB before any data).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT / ".." / "shared" / "data" / "seismic"
SECTIONS = {
    "f3": {"image": str((SHARED / "f3_inline362" / "f3_inline362.npy").resolve())},
    "penobscot": {"image": str((SHARED / "penobscot_xl1155" / "penobscot_xl1155.sgy").resolve())},
    "synth2048": {"image": None, "simulate": {"shape": [2048, 2048]}},
}
TILE = re.compile(r"_(\d+)$")


HOOK = """
import atexit, json, os, resource, sys, time
_T0 = time.perf_counter()
def _ipsw9_rusage():
    ru = resource.getrusage(resource.RUSAGE_SELF)
    rec = {"argv": sys.argv, "cpu": ru.ru_utime + ru.ru_stime, "rss_mb": ru.ru_maxrss / 1024,
           "wall": time.perf_counter() - _T0}
    with open(os.environ["IPSW9_RUSAGE_LOG"], "a") as fh:
        fh.write(json.dumps(rec) + "\\n")
if os.environ.get("IPSW9_RUSAGE_LOG") and sys.argv and sys.argv[0].endswith(".py") \\
        and "/scripts/seismic/" in sys.argv[0]:
    atexit.register(_ipsw9_rusage)
"""
# Rule <step>_seismic runs scripts/seismic/<step>.py (the chapter template); scatter rules:
TILE_RULES = ("transform_tile_seismic", "peaks_tile_seismic", "layers_null_seismic",
              "sparse_tile_seismic")


def run_chapter(name: str, workdir: Path, cores: int) -> tuple[float, list[str]]:
    """Run the chapter on section ``name`` in ``workdir``: wall seconds and failed rules (the
    run goes on past a failed job, ``--keep-going``, so the other rules are still measured)."""
    workdir.mkdir(parents=True, exist_ok=True)
    cfg = workdir / "section.yaml"
    cfg.write_text(yaml.safe_dump({"seismic": SECTIONS[name]}))
    hook = workdir / "rusage_hook"
    hook.mkdir(exist_ok=True)
    (hook / "sitecustomize.py").write_text(HOOK)
    log = workdir / "rusage.jsonl"
    log.unlink(missing_ok=True)
    env = {**os.environ, "IPSW9_RUSAGE_LOG": str(log),
           "PYTHONPATH": os.pathsep.join([str(hook), *filter(None, [os.environ.get("PYTHONPATH")])])}
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory",
           str(workdir), "--cores", str(cores), "--configfile", str(cfg), "--keep-going", "-q",
           "--", "seismic"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    failed = sorted(set(re.findall(r"Error in rule (\w+):", proc.stdout + proc.stderr)))
    if proc.returncode and not failed:
        raise RuntimeError(f"{name}: snakemake failed\n{proc.stdout[-3000:]}{proc.stderr[-3000:]}")
    return wall, failed


def rule_table(log: Path) -> dict[str, dict[str, float]]:
    """Per rule (tiles summed) from the jobs' own rusage: CPU s, wall s, jobs, largest RSS MB."""
    out: dict[str, dict[str, float]] = defaultdict(lambda: {"cpu": 0.0, "wall": 0.0, "jobs": 0,
                                                             "rss": 0.0})
    for line in log.read_text().splitlines():
        rec = json.loads(line)
        stem = Path(rec["argv"][0]).stem
        rule = f"{stem}_seismic"
        r = out[rule]
        r["cpu"] += rec["cpu"]
        r["wall"] += rec["wall"]
        r["jobs"] += 1
        r["rss"] = max(r["rss"], rec["rss_mb"])
    return dict(out)


def one_pass_floor(cube_json: Path) -> float:
    """CPU seconds of one pass over the cube: read every row block, reduce over the voices."""
    from ipsw9.seismic.stransform import open_cube

    cube = open_cube(cube_json)
    nky, nkx, ny, nx = cube.shape
    rows = max(1, (64 << 20) // (4 * nky * nkx * nx))
    buf = np.empty(nky * nkx * rows * nx, dtype=np.float32)
    c0 = time.process_time()
    for y0 in range(0, ny, rows):
        block = cube.rows(y0, min(ny, y0 + rows), out=buf)
        block.reshape(nky * nkx, -1).max(axis=0)
    return time.process_time() - c0


def report(name: str, workdir: Path, wall: float, failed: list[str]) -> None:
    res = workdir / "results"
    table = rule_table(workdir / "rusage.jsonl")
    floor = one_pass_floor(res / "seismic" / "cube" / "cube.json")
    cfg = yaml.safe_load((workdir / "section.yaml").read_text())["seismic"]
    mem = cfg.get("transform", {}).get("memory_mb", 256)
    shape = np.load(res / "seismic" / "image.npy", mmap_mode="r").shape
    t_tr = table["transform_tile_seismic"]["cpu"]
    print(f"\n## {name}: {shape[0]} x {shape[1]}, wall {wall:.0f} s on the chapter, "
          f"one-pass floor {floor:.2f} CPU s, transform.memory_mb {mem}")
    print("| rule | jobs | CPU s | x transform | x floor | max RSS MB |")
    print("| --- | --- | --- | --- | --- | --- |")
    order = sorted(table, key=lambda r: -table[r]["cpu"])
    for rule in order:
        r = table[rule]
        print(f"| {rule} | {r['jobs']} | {r['cpu']:.1f} | {r['cpu'] / t_tr:.2f} | "
              f"{r['cpu'] / floor:.1f} | {r['rss']:.0f} |")
    if failed:
        print(f"\nFAILED rules (not in the sums): {failed}")
    peaks = table["peaks_tile_seismic"]["cpu"] + table["peaks_seismic"]["cpu"]
    total = sum(r["cpu"] for r in table.values())
    tiles = [r for r in table if r in TILE_RULES]
    over = [r for r in tiles if table[r]["rss"] > mem]
    print(f"\npeaks (tiles + gather) {peaks:.1f} CPU s = {peaks / t_tr:.2f}x the transform "
          f"(goal <= 1.5x), {peaks / floor:.1f}x the floor; whole chapter {total:.1f} CPU s = "
          f"{total / t_tr:.1f}x the transform (goal <= 12x); tile jobs over memory_mb: "
          f"{over or 'none'}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sections", nargs="+", default=["f3", "penobscot", "synth2048"],
                    choices=list(SECTIONS))
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--workdir", default=None, help="keep the runs here (default: a temp dir)")
    ap.add_argument("--report-only", action="store_true",
                    help="tabulate existing runs in --workdir without running them")
    a = ap.parse_args(argv)
    base = Path(a.workdir) if a.workdir else Path(tempfile.mkdtemp(
        prefix="seismic_chapter_", dir=os.environ.get("IPSW9_BENCH_DIR")))
    print(f"# seismic chapter per rule, default settings, {a.cores} cores; runs in {base}")
    for name in a.sections:
        wd = base / name
        wall, failed = (float("nan"), []) if a.report_only else run_chapter(name, wd, a.cores)
        report(name, wd, wall, failed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
