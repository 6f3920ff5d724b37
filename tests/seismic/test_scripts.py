"""The chapter's scripts run in-process through ``main(argv)`` on a small synthetic section, in
the rules' order and with the rules' flags: what each step writes, that the steps agree with the
library they wrap, and that every output but the timing files is the same bytes on a rerun."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ipsw9.config import validate_config
from ipsw9.seismic.layers import surrogate_attributes
from ipsw9.seismic.peaks import peaks_from_cube
from ipsw9.seismic.resources import tile_groups
from ipsw9.seismic.stransform import open_cube

ROOT = Path(__file__).resolve().parents[2]
N_TILES = 2
OVERRIDES = {
    "simulate": {"shape": [40, 64], "seed": 1},
    "transform": {"n_ky": 17, "n_kx": 5, "n_tiles": N_TILES, "memory_mb": 64},
    "comparison": {"n_spectra": 40, "n_lsq": 2},
    "layers": {"n_surrogates": 3, "half_window": 3, "lateral": 4, "lags": [1, 2, 4]},
    # one band-limited job for both transform tiles: their voices merged into one tile
    "sparse": {"n_tiles": 1},
    "denoise": {"shape": [24, 32], "snrs": [0.0], "n_seeds": 2, "n_calibration_seeds": 1,
                "st_lambda": [3.0], "st_width": [2.0], "st_threshold_lambda": [1.0],
                "fk_lambda": [2.0], "wavelet_lambda": [1.0], "curvelet_lambda": [1.0]},
    # max_shape below the section's 40 x 64: the comparison runs on the central window
    "transforms": {"n_planted": 10, "planted_size": 16, "n_surrogates": 1, "max_shape": [32, 48]},
}


def _sparse_groups(p: dict) -> list[list[int]]:
    """The transform tiles of each band-limited job, as workflow/rules/seismic.smk shares them."""
    return tile_groups(p["transform"]["n_tiles"], p["sparse"]["n_tiles"])


def _voices(p: dict) -> dict:
    return {k: p["transform"][k] for k in ("ky_max", "n_ky", "kx_max", "n_kx")}


def _denoise_pick(p: dict) -> dict:
    """The denoisers' voice grid and peak count, as workflow/rules/seismic.smk builds them."""
    return {"gamma": p["transform"]["gamma"], "voices": _voices(p),
            "n_peaks": p["denoise"]["n_peaks"]}


def _denoise_params(p: dict) -> dict:
    """The denoising experiment's params, as workflow/rules/seismic.smk builds them."""
    return {**{k: v for k, v in p["denoise"].items() if k != "tile"}, **_denoise_pick(p),
            "model": {k: p["simulate"][k] for k in ("n_units", "wavelet_peak")}}


def _denoise_section_params(p: dict) -> dict:
    """The section's denoising (its scatter and gather), as the rules build its params."""
    return {"tile": p["denoise"]["tile"], **_denoise_pick(p)}


def _transforms_params(p: dict) -> dict:
    """The transform comparison's params, as workflow/rules/seismic.smk builds them."""
    return {**p["transforms"], "gamma": p["transform"]["gamma"], "n_sd": p["sparse"]["n_sd"],
            "n_peaks": p["peaks"]["n_peaks"], "voices": _voices(p),
            "layers": {k: p["layers"][k] for k in ("half_window", "lateral", "alpha",
                                                   "tolerance", "correction")}}


def _params() -> dict:
    cfg = {"seismic": json.loads(json.dumps(OVERRIDES))}
    validate_config(cfg, ROOT / "workflow" / "schemas")  # fills the schema's defaults
    return cfg["seismic"]


def _argv(params: dict | None, **files) -> list[str]:
    """A script's command line: ``--params`` as JSON, then one flag per file or value."""
    argv = [] if params is None else ["--params", json.dumps(params)]
    for key, value in files.items():
        if isinstance(value, list):
            if value:
                argv += [f"--{key.replace('_', '-')}", *map(str, value)]
        elif value is True:
            argv.append(f"--{key.replace('_', '-')}")
        else:
            argv += [f"--{key.replace('_', '-')}", str(value)]
    return argv


def _run(run_script, name: str, params: dict | None, **files) -> None:
    assert run_script(f"seismic/{name}.py", *_argv(params, **files)) == 0


def _tile_steps(d: Path, p: dict, t: int, out: Path | None = None) -> dict[str, tuple]:
    """The five scatter steps of tile ``t`` as workflow/rules/seismic.smk runs them (the
    band-limited one of :func:`_sparse_groups`' job ``t``, or its last):
    ``{script: (params, inputs, outputs)}``.  The outputs go into the chapter's folders, or
    with ``out`` under ``out/<script>/`` by the same names (a tile's side is named after its
    array), the inputs staying the chapter's."""
    cube, peaks, nul, sp, den = (d / s for s in ("cube", "peaks", "layers_null", "sparse",
                                                 "denoise"))
    # The band-limited job: tile t's, or the last where there are fewer of them (its group
    # of transform tiles).
    ts = min(t, len(_sparse_groups(p)) - 1)
    group = _sparse_groups(p)[ts]
    steps = {
        "transform_tile": (
            p["transform"], {"image": d / "image.npy", "meta": d / "image.json", "tile": t,
                             "threads": 1},
            {"amp": cube / f"tile_{t}.npy", "side": cube / f"tile_{t}.json",
             "timing": cube / f"tile_{t}.timing.json"}),
        "peaks_tile": (
            p["peaks"], {"cube": cube / "cube.json", "tile": t, "n_tiles": N_TILES,
                         "memory_mb": 64},
            {"peaks": peaks / f"tile_{t}.npy", "stats": peaks / f"tile_{t}.json",
             "timing": peaks / f"tile_{t}.timing.json"}),
        "layers_null": (
            p["layers"], {"image": d / "image.npy", "cube": cube / "cube.json",
                          "peak_stats": d / "peaks_stats.json", "tile": t, "n_tiles": N_TILES,
                          "memory_mb": 64},
            {"maps": nul / f"tile_{t}.npy", "stats": nul / f"tile_{t}.json",
             "timing": nul / f"tile_{t}.timing.json"}),
        "sparse_tile": (
            p["sparse"], {"image": d / "image.npy",
                          "full_side": [cube / f"tile_{k}.json" for k in group],
                          "full_amp": [cube / f"tile_{k}.npy" for k in group]},
            {"amp": sp / f"tile_{ts}.npy", "side": sp / f"tile_{ts}.json",
             "timing": sp / f"tile_{ts}.timing.json"}),
        "denoise_tile": (
            _denoise_section_params(p), {"image": d / "image.npy",
                                         "calibration": d / "denoise_calibration.json",
                                         "part": t, "n_parts": N_TILES},
            {"tiles": den / f"tile_{t}.npy", "timing": den / f"tile_{t}.timing.json"}),
    }
    if out is None:
        return steps
    for s in steps:
        (out / s).mkdir(parents=True, exist_ok=True)
    return {s: (params, inputs, {k: out / s / v.name for k, v in outputs.items()})
            for s, (params, inputs, outputs) in steps.items()}


def _run_tile(run_script, d: Path, p: dict, step: str, t: int) -> None:
    params, inputs, outputs = _tile_steps(d, p, t)[step]
    _run(run_script, step, params, **inputs, **outputs)


def _chapter(run_script, d: Path, p: dict, *, draw: bool = True) -> None:
    """Every step of workflow/rules/seismic.smk, flags as step() gives them (``draw``: the
    figures and the explorer page too).  The claims step gets no planted units: their
    trace-attribute k-means baseline is tested in test_claims.py and costs seconds here."""
    syn, cube, peaks, nul, sp, fig, den = (d / s for s in ("synthetic", "cube", "peaks",
                                                           "layers_null", "sparse", "figures",
                                                           "denoise"))
    for folder in (syn, cube, peaks, nul, sp, fig, den):
        folder.mkdir(parents=True, exist_ok=True)
    _run(run_script, "simulate", p["simulate"], image=syn / "section.npy",
         layers=syn / "truth_layers.npy", boundaries=syn / "truth_boundaries.npy",
         truth=syn / "truth.json")
    _run(run_script, "prepare", {k: p[k] for k in ("crop", "decimate", "sample_interval",
                                                  "sample_unit", "trace_spacing")},
         image=syn / "section.npy", synthetic=True, section=d / "image.npy", meta=d / "image.json")
    tiles = range(N_TILES)
    for t in tiles:
        _run_tile(run_script, d, p, "transform_tile", t)
    _run(run_script, "gather", None, sides=[cube / f"tile_{t}.json" for t in tiles],
         cube=cube / "cube.json")
    for t in tiles:
        _run_tile(run_script, d, p, "peaks_tile", t)
    _run(run_script, "peaks", p["peaks"], cube=cube / "cube.json",
         tiles=[peaks / f"tile_{t}.npy" for t in tiles],
         tile_stats=[peaks / f"tile_{t}.json" for t in tiles],
         tile_timings=[peaks / f"tile_{t}.timing.json" for t in tiles],
         peaks=d / "peaks.parquet", stats=d / "peaks_stats.json", timing=d / "peaks.timing.json",
         example=d / "peaks_example.json")
    _run(run_script, "peak_methods", p["comparison"], cube=cube / "cube.json",
         n_peaks=p["peaks"]["n_peaks"], table=d / "peak_methods.parquet",
         timing=d / "peak_methods_timing.parquet", html=d / "peak_methods.html")
    _run(run_script, "pseudosection", p["classes"], meta=d / "image.json",
         peaks=d / "peaks.parquet", classes=d / "classes.npy", stats=d / "classes_stats.json",
         timing=d / "classes.timing.json")
    for t in tiles:
        _run_tile(run_script, d, p, "layers_null", t)
    _run(run_script, "layers", p["layers"], image=d / "image.npy", peaks=d / "peaks.parquet",
         nulls=[nul / f"tile_{t}.npy" for t in tiles], truth=[syn / "truth_boundaries.npy"],
         boundaries=d / "boundaries.npy", stats=d / "layers.json",
         contrast=d / "layers_contrast.npy")
    sparse_tiles = range(len(_sparse_groups(p)))
    for t in sparse_tiles:
        _run_tile(run_script, d, p, "sparse_tile", t)
    _run(run_script, "sparse", p["sparse"], meta=d / "image.json", peaks=d / "peaks.parquet",
         sides=[sp / f"tile_{t}.json" for t in sparse_tiles],
         timings=[sp / f"tile_{t}.timing.json" for t in sparse_tiles],
         full_timings=[cube / f"tile_{t}.timing.json" for t in tiles], memory_mb=64,
         stats=d / "sparse.json", timing=d / "sparse.timing.json", index=d / "sparse_cube.json",
         dominant=d / "sparse_dominant.npy")
    _run(run_script, "denoise", _denoise_params(p), table=d / "denoise.parquet",
         calibration=d / "denoise_calibration.json")
    for t in tiles:
        _run_tile(run_script, d, p, "denoise_tile", t)
    _run(run_script, "denoise_section", _denoise_section_params(p), image=d / "image.npy",
         meta=d / "image.json", calibration=d / "denoise_calibration.json",
         tiles=[den / f"tile_{t}.npy" for t in tiles], stats=d / "denoise.json",
         denoised=d / "denoised.npy")
    _run(run_script, "transform_comparison", _transforms_params(p), image=syn / "section.npy",
         boundaries=syn / "truth_boundaries.npy", table=d / "transform_comparison.parquet",
         timing=d / "transform_comparison_timing.parquet", spectra=d / "transform_spectra.npy",
         spectra_meta=d / "transform_spectra.json")
    if draw:
        _draw(run_script, d)
    _run(run_script, "summary", p, inputs=[syn / "section.npy"], meta=d / "image.json",
         cube=cube / "cube.json", methods=d / "peak_methods.parquet", layers=d / "layers.json",
         sparse=d / "sparse.json", summary=d / "summary.json")
    _run(run_script, "claims", None, methods=d / "peak_methods.parquet",
         methods_timing=d / "peak_methods_timing.parquet", layers=d / "layers.json",
         sparse=d / "sparse.json", image=d / "image.npy", classes=d / "classes.npy",
         units=[], denoise=d / "denoise.parquet", transforms=d / "transform_comparison.parquet",
         cube=cube / "cube.json", peak_stats=d / "peaks_stats.json",
         example=d / "peaks_example.json", data="synthetic", claims=d / "claims.parquet",
         agreement=d / "pseudosection_agreement.json")


def _draw(run_script, d: Path) -> None:
    syn, fig, cube = d / "synthetic", d / "figures", d / "cube"
    _run(run_script, "figures", None, image=d / "image.npy", meta=d / "image.json",
         example=d / "peaks_example.json", methods=d / "peak_methods.parquet",
         methods_timing=d / "peak_methods_timing.parquet", peaks=d / "peaks.parquet",
         classes=d / "classes.npy", layers=d / "layers.json",
         contrast=d / "layers_contrast.npy", boundaries=d / "boundaries.npy",
         truth=[syn / "truth_boundaries.npy"], dominant=d / "sparse_dominant.npy",
         sparse=d / "sparse.json", sparse_timing=d / "sparse.timing.json",
         **{f"fig_{k}": fig / f"{k}.png" for k in ("spectrum", "subtraction", "methods",
                                                   "pseudosection", "layers", "sparse")})
    _run(run_script, "experiment_figures", None, image=d / "image.npy", meta=d / "image.json",
         denoise_table=d / "denoise.parquet", denoise_stats=d / "denoise.json",
         denoised=d / "denoised.npy", transforms=d / "transform_comparison.parquet",
         transforms_timing=d / "transform_comparison_timing.parquet",
         spectra=d / "transform_spectra.npy", spectra_meta=d / "transform_spectra.json",
         fig_denoise=fig / "denoise.png", fig_transform_comparison=fig / "transform_comparison.png")
    _run(run_script, "explorer", {"max_mb": 2.0}, image=d / "image.npy", meta=d / "image.json",
         classes=d / "classes.npy", peaks=d / "peaks.parquet", cube=cube / "cube.json",
         html=d / "explorer.html")


TIMING_KEYS = ("seconds", "cpu_seconds", "pixels_per_second", "voices_per_batch", "speedup",
               "us_per_pixel")


def _step_outputs(d: Path) -> dict[str, bytes]:
    """Every table, array and JSON of the run except the timing files (and the pictures and
    pages, whose encoders are not the pipeline's)."""
    return {str(f.relative_to(d)): f.read_bytes() for f in sorted(d.rglob("*"))
            if f.suffix in (".parquet", ".npy", ".json") and ".timing." not in f.name
            and not f.name.endswith("_timing.parquet")}


@pytest.fixture(scope="module")
def chapter_dir(tmp_path_factory, run_script):
    d = tmp_path_factory.mktemp("seismic_scripts")
    _chapter(run_script, d, _params())
    return d


def test_every_step_writes_its_outputs_and_figures(chapter_dir):
    d = chapter_dir
    for png in ("spectrum", "subtraction", "methods", "pseudosection", "layers", "sparse",
                "denoise", "transform_comparison"):
        assert (d / "figures" / f"{png}.png").stat().st_size > 5000
    summary = json.loads((d / "summary.json").read_text())
    assert summary["headline"]["image_shape"] == [40, 64] and summary["data"] == "synthetic"
    layers = json.loads((d / "layers.json").read_text())
    assert layers["n_surrogates"] == 3 and layers["half_window"] == 3  # the params, not defaults
    claims = pd.read_parquet(d / "claims.parquet").set_index("claim_id")
    assert {"fig-3.2", "fig-3.3"} <= set(claims.index)
    # the transform comparison ran on the section's central 32 x 48 window (max_shape)
    meta = json.loads((d / "transform_spectra.json").read_text())
    assert meta["shape"] == [32, 48] and meta["window"] == [[4, 36], [8, 56]]


def test_timings_are_only_in_timing_files(chapter_dir):
    """Issue 13, item 10: no clock in any step output; each timing file holds its clock."""
    for name, data in _step_outputs(chapter_dir).items():
        if name.endswith(".json"):
            text = data.decode()
            assert not any(f'"{k}' in text for k in TIMING_KEYS), name
        if name.endswith(".parquet"):
            cols = pd.read_parquet(chapter_dir / name).columns
            assert not any(k in c for c in cols for k in TIMING_KEYS), name
    d = chapter_dir
    assert json.loads((d / "peaks.timing.json").read_text())["pixels_per_second"] > 0
    assert json.loads((d / "cube" / "tile_0.timing.json").read_text())["voices_per_batch"] >= 1
    assert "speedup_coarse" in json.loads((d / "sparse.timing.json").read_text())
    assert set(pd.read_parquet(d / "peak_methods_timing.parquet").columns) == {"method",
                                                                              "us_per_pixel"}


def test_rerun_gives_the_same_bytes(chapter_dir, run_script):
    """Issue 13, item 10: the chapter run again in the same place writes every step output
    (Parquet, arrays, JSON) byte for byte as before."""
    first = _step_outputs(chapter_dir)
    assert sum(n.endswith(".parquet") for n in first) >= 3
    _chapter(run_script, chapter_dir, _params(), draw=False)
    second = _step_outputs(chapter_dir)
    assert first.keys() == second.keys()
    assert [n for n in first if first[n] != second[n]] == []


def test_peaks_step_equals_the_library_and_the_null_uses_the_picked_method(chapter_dir):
    d = chapter_dir
    cube = open_cube(d / "cube" / "cube.json")
    # The library's pick with the config's peaks.derived_widths (on by default), bit for bit.
    assert _params()["peaks"]["derived_widths"] is True
    picked = peaks_from_cube(cube, 4, method="subtraction", memory_mb=64, derived_widths=True)
    table = pd.read_parquet(d / "peaks.parquet").sort_values(["y", "x", "rank"])
    for f in ("ky", "kx", "amplitude", "sigma"):
        np.testing.assert_array_equal(table[f].to_numpy().reshape(-1, 4), getattr(picked, f))
    # Surrogate 1 went to tile 1 (1 mod 2) and is what the library gives for it.
    maps = np.load(d / "layers_null" / "tile_1.npy")
    assert json.loads((d / "layers_null" / "tile_1.json").read_text())["surrogates"] == [1]
    img = np.load(d / "image.npy").astype(float)
    meta = cube.meta
    spec, trace = surrogate_attributes(img, np.asarray(meta["ky_index"]),
                                       np.asarray(meta["kx_index"]), 2, 1, gamma=1.0,
                                       method="subtraction", sig=1.5, memory_mb=64,
                                       voices="band_limited", n_sd=5.0,
                                       workdir=d)
    np.testing.assert_allclose(maps[0], np.concatenate([spec, trace]).astype(np.float32))


def test_the_section_denoised_in_parts_is_the_one_process_section_bit_for_bit(chapter_dir):
    """The scatter (denoise_tile, N_TILES parts of the windows) and gather (denoise_section)
    give the bytes of denoise_section in one process; denoise.json holds the experiment's
    calibration."""
    from ipsw9.seismic.denoise import denoise_section, tile_corners

    d, p = chapter_dir, _params()
    cal = json.loads((d / "denoise_calibration.json").read_text())
    img = np.load(d / "image.npy").astype(float)
    opts = _denoise_section_params(p)
    parts = [np.load(d / "denoise" / f"tile_{t}.npy") for t in range(N_TILES)]
    assert sum(len(t) for t in parts) == len(tile_corners(img.shape, opts["tile"])) > N_TILES
    alone, section, sigma = denoise_section(img, cal["calibrated"], **opts)
    assert np.load(d / "denoised.npy").tobytes() == alone.tobytes()
    stats = json.loads((d / "denoise.json").read_text())
    assert stats["section"] == json.loads(json.dumps(section)) and stats["sigma_hat"] == sigma
    assert {k: stats[k] for k in cal} == cal


# What a process that loaded pandas holds before it does anything: pandas and the pyarrow it
# loads (~110 MB), nearly half of seismic.transform.memory_mb's default 256 MB.
TABLE_MODULES = ("pandas", "pyarrow")


def test_tile_jobs_load_no_table_library_and_write_the_same_bytes(chapter_dir, tmp_path,
                                                                  script_imports):
    """Issue 15: the scatter jobs (transform, peaks, surrogates, band-limited voices, the
    section's S-transform denoising) never read or write a table, so a fresh process of each
    imports neither pandas nor pyarrow (~110 MB of RSS against memory_mb) and writes the same
    bytes as the chapter's run."""
    d, p = chapter_dir, _params()
    chapters = _tile_steps(d, p, 1)
    for name, (params, inputs, outputs) in _tile_steps(d, p, 1, out=tmp_path).items():
        loaded = script_imports(f"seismic/{name}.py", *_argv(params, **inputs, **outputs))
        assert not loaded & set(TABLE_MODULES), f"{name} loaded a table library"
        # The arrays are the job's result; its JSON sides name their own paths.
        arrays = [k for k, v in outputs.items() if v.suffix == ".npy"]
        assert arrays, name
        for k in arrays:
            assert outputs[k].read_bytes() == chapters[name][2][k].read_bytes(), \
                f"{name}: {k} differs"


@pytest.mark.slow
def test_tile_jobs_load_the_kernels_that_kernels_seismic_compiled(chapter_dir, tmp_path,
                                                                  fresh_python):
    """On an empty numba cache each tile job compiles kernels itself (~10 CPU s and ~60 MB
    of RSS over loading, measured on F3), so the check is sensitive; after kernels_seismic's
    script has filled the cache they compile nothing, every signature they compiled is in its
    kernels.json, and they write the same bytes."""
    d, p = chapter_dir, _params()
    jobs = ("peaks_tile", "layers_null", "sparse_tile")

    def run(script: str, cache: Path, argv: list[str]) -> None:
        fresh_python(ROOT / "scripts" / "seismic" / script, *argv, numba_cache=cache)

    def tile_jobs(cache: Path, out: Path) -> dict[str, tuple[list[str], dict]]:
        done = {}
        for name, (params, inputs, outputs) in _tile_steps(d, p, 0, out=out).items():
            if name in jobs:
                run(f"{name}.py", cache, _argv(params, **inputs, **outputs))
                done[name] = (json.loads(outputs["timing"].read_text())["numba_compiled"],
                              outputs)
        return done

    cold = tile_jobs(tmp_path / "empty_cache", tmp_path / "cold")
    assert all(compiled for compiled, _ in cold.values()), {k: v[0] for k, v in cold.items()}
    cache = tmp_path / "cache"
    voices = {k: p["transform"][k] for k in ("n_ky", "n_kx")}
    run("kernels.py", cache, ["--params", json.dumps(voices),
                              "--kernels", str(tmp_path / "kernels.json"),
                              "--timing", str(tmp_path / "kernels.timing.json")])
    listed = json.loads((tmp_path / "kernels.json").read_text())["kernels"]
    compiled = json.loads((tmp_path / "kernels.timing.json").read_text())["kernels"]
    assert {k: v["compiled"] for k, v in compiled.items()} == {k: len(v) for k, v in listed.items()}
    signatures = {f"{name} {sig}" for name, sigs in listed.items() for sig in sigs}
    assert {s for c, _ in cold.values() for s in c} <= signatures
    warm = tile_jobs(cache, tmp_path / "warm")
    assert {k: v[0] for k, v in warm.items()} == {key: [] for key in jobs}
    for name in jobs:
        for key, path in cold[name][1].items():
            if path.suffix == ".npy":
                assert path.read_bytes() == warm[name][1][key].read_bytes(), (name, key)


def test_band_limited_jobs_over_surplus_empty_tiles_gather_as_one_job(tmp_path, run_script):
    """More transform tiles than ky voices (the surplus tiles are empty): the band-limited jobs
    of sparse.n_tiles take a mixed group and an all-empty one, list every tile of their group,
    refuse an amplitude file that is not its sidecar's, and gather to the bytes of one job."""
    from ipsw9.seismic.stransform import open_cube, split_voices, write_cube, write_tile_index

    rng = np.random.default_rng(3)
    img = np.cumsum(rng.standard_normal((24, 32)), axis=1)
    np.save(tmp_path / "image.npy", img.astype(np.float32))
    ky, kx = np.array([-4, 0, 3]), np.array([0, 2])
    full = tmp_path / "full"
    full.mkdir()
    n_tiles = 6
    for t, sel in enumerate(split_voices(ky.size, n_tiles)):
        write_cube(img.astype(np.float32).astype(float), full / f"tile_{t}.npy", ky[sel], kx,
                   memory_mb=64)
        side = json.loads((full / f"tile_{t}.json").read_text())
        side["provenance"] = {"image": "image.npy", "tile": t, "n_tiles": n_tiles}
        (full / f"tile_{t}.json").write_text(json.dumps(side))
    sizes = [json.loads((full / f"tile_{t}.json").read_text())["shape"][0] for t in range(6)]
    assert sizes.count(0) == 3

    def job(groups: list[list[int]], out: Path) -> list[Path]:
        out.mkdir()
        sides = []
        for j, group in enumerate(groups):
            _run(run_script, "sparse_tile", {"n_sd": 5.0}, image=tmp_path / "image.npy",
                 full_side=[full / f"tile_{t}.json" for t in group],
                 full_amp=[full / f"tile_{t}.npy" for t in group],
                 amp=out / f"tile_{j}.npy", side=out / f"tile_{j}.json",
                 timing=out / f"tile_{j}.timing.json")
            sides.append(out / f"tile_{j}.json")
            assert json.loads(sides[-1].read_text())["provenance"]["tiles"] == group
        return sides

    groups = tile_groups(n_tiles, 3)
    shared = job(groups, tmp_path / "three")
    assert any(sizes[t] == 0 for t in groups[1]) and all(sizes[t] == 0 for t in groups[2])
    one = job([list(range(n_tiles))], tmp_path / "one")
    write_tile_index(shared, tmp_path / "three.json")
    write_tile_index(one, tmp_path / "one.json")
    a, b = open_cube(tmp_path / "three.json"), open_cube(tmp_path / "one.json")
    assert a.shape == b.shape == (3, 2, 24, 32)
    assert a.rows(0, 24).tobytes() == b.rows(0, 24).tobytes()
    with pytest.raises(ValueError, match=r"its amplitude file is tile_0\.npy, not"):
        run_script("seismic/sparse_tile.py", "--params", json.dumps({"n_sd": 5.0}),
                   "--image", tmp_path / "image.npy",
                   "--full-side", full / "tile_0.json", full / "tile_1.json",
                   "--full-amp", full / "tile_1.npy", full / "tile_0.npy",
                   "--amp", tmp_path / "bad.npy", "--side", tmp_path / "bad.json",
                   "--timing", tmp_path / "bad.timing.json")
    assert not (tmp_path / "bad.npy").exists()


def test_peak_tile_without_derived_widths_is_the_exact_pick(chapter_dir, tmp_path, run_script):
    """peaks.derived_widths false reaches the peak tile job: its tile is the exact kernel's
    (every width by exp), bit for bit, and not the default's."""
    from ipsw9.seismic.peaks import PEAKSET_FIELDS, row_tiles

    d, p = chapter_dir, _params()
    cube = open_cube(d / "cube" / "cube.json")
    rows = row_tiles(cube.shape[2], N_TILES)[1]
    _, inputs, outputs = _tile_steps(d, p, 1, out=tmp_path)["peaks_tile"]
    _run(run_script, "peaks_tile", {**p["peaks"], "derived_widths": False}, **inputs, **outputs)
    tile = np.load(outputs["peaks"])
    exact = peaks_from_cube(cube, 4, method="subtraction", memory_mb=64, rows=rows)
    for k, f in enumerate(PEAKSET_FIELDS):
        np.testing.assert_array_equal(tile[k], getattr(exact, f))
    assert tile.tobytes() != np.load(d / "peaks" / "tile_1.npy").tobytes()
