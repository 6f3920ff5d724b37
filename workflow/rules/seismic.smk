# Chapter 3: seismic image analysis using local spectra (S-transform cube, peaks, pseudosection,
# layers).  The S-transform voices are scattered over n_tiles jobs and gathered into one cube;
# the peaks, the layer test's surrogates, the band-limited voices and the section's S-transform
# denoising (issue 16) scatter over tiles too.
# Timings go to <output>.timing.json files beside the outputs, so every other output is the
# same bytes run after run.

from ipsw9.seismic.resources import (  # noqa: E402
    mem_for_section,
    mem_for_window,
    section_mem_mb,
    tile_groups,
)

SEIS = config["seismic"]
SEIS_OUT = f"{RESULTS}/seismic"
SEIS_SYNTH = SEIS["image"] is None
SEIS_TILES = list(range(SEIS["transform"]["n_tiles"]))
SEIS_PEAK_TILES = list(range(SEIS["peaks"]["n_tiles"]))
SEIS_NULL_TILES = list(range(SEIS["layers"]["n_tiles"]))
# The band-limited jobs, each a run of consecutive transform tiles.
SEIS_SPARSE_GROUPS = tile_groups(len(SEIS_TILES), SEIS["sparse"]["n_tiles"])
SEIS_SPARSE_TILES = list(range(len(SEIS_SPARSE_GROUPS)))
SEIS_RAW = SEIS["image"] if not SEIS_SYNTH else f"{SEIS_OUT}/synthetic/section.npy"
SEIS_MB = SEIS["transform"]["memory_mb"]
# Memory declared from measurement (benchmarks/seismic_chapter.py: each job's peak RSS on the
# whole F3 section, 463 x 951, and the 2048 x 2048 synthetic, memory_mb 256): a base plus a
# cost per pixel of the section, fitted through both sizes with ~15% to spare.  The tile jobs'
# voice buffers stay within transform.memory_mb; what grows with the section is the per-pixel
# output (peaks, attribute maps) and the interpreter's numpy/pandas/numba (~150 MB) is fixed.
SEIS_TILE_MB = int(SEIS_MB * 1.2)
# Surrogate tiles as the other tiles: their band-limited voices are held in memory only where
# they fit memory_mb beside the job's resident set, else on disk (measured 2026-12-25, 19
# surrogates in 2 tiles: F3 203 MB, Penobscot 224 MB, 2048 x 2048 357 MB, the one kind of tile
# job over memory_mb there; benchmarks/seismic_chapter.py, fifteenth round).


wildcard_constraints:
    tile=r"\d+",


rule simulate_seismic:
    """Seeded layered section (anticline, reef, fault, channel) and its planted truth."""
    output:
        image=f"{SEIS_OUT}/synthetic/section.npy",
        layers=f"{SEIS_OUT}/synthetic/truth_layers.npy",
        boundaries=f"{SEIS_OUT}/synthetic/truth_boundaries.npy",
        truth=f"{SEIS_OUT}/synthetic/truth.json",
    log:
        log_path("seismic", "simulate_seismic"),
    benchmark:
        bench_path("seismic", "simulate_seismic")
    resources:
        mem_mb=500,
    params:
        run=step("seismic/simulate.py"),
        files=files(),
        cfg=as_json(SEIS["simulate"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule prepare_seismic:
    """Load (.npy / SEG-Y / OpendTect ASCII), crop, decimate and validate the section."""
    input:
        image=SEIS_RAW,
    output:
        section=f"{SEIS_OUT}/image.npy",
        meta=f"{SEIS_OUT}/image.json",
    log:
        log_path("seismic", "prepare_seismic"),
    benchmark:
        bench_path("seismic", "prepare_seismic")
    resources:
        mem_mb=1000,
    params:
        run=reading([SEIS["image"]], step("seismic/prepare.py")),
        files=files(),
        cfg=as_json(
            {
                k: SEIS[k]
                for k in ("crop", "decimate", "sample_interval", "sample_unit", "trace_spacing")
            }
        ),
        synth="--synthetic" if SEIS_SYNTH else "",
    shell:
        "{params.run} {params.files} --params {params.cfg:q} {params.synth} > {log} 2>&1"


rule transform_tile_seismic:
    """Scatter: one tile of ky voices of the S-transform, streamed to a float32 .npy cube."""
    input:
        image=rules.prepare_seismic.output.section,
        meta=rules.prepare_seismic.output.meta,
    output:
        amp=f"{SEIS_OUT}/cube/tile_{{tile}}.npy",
        side=f"{SEIS_OUT}/cube/tile_{{tile}}.json",
        timing=f"{SEIS_OUT}/cube/tile_{{tile}}.timing.json",
        phase=[f"{SEIS_OUT}/cube/tile_{{tile}}.phase.npy"] if SEIS["transform"]["phase"] else [],
    log:
        log_path("seismic", "transform_tile_seismic_{tile}"),
    benchmark:
        bench_path("seismic", "transform_tile_seismic_{tile}")
    resources:
        mem_mb=mem_for_section(SEIS_TILE_MB, 80),
    params:
        run=step("seismic/transform_tile.py"),
        files=files(),
        cfg=as_json(SEIS["transform"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --tile {wildcards.tile} --threads {threads}"
        " > {log} 2>&1"


rule gather_seismic:
    """Gather: index the tiles as one cube (nothing copied)."""
    input:
        sides=each_tile(rules.transform_tile_seismic.output.side, SEIS_TILES),
    output:
        cube=f"{SEIS_OUT}/cube/cube.json",
    log:
        log_path("seismic", "gather_seismic"),
    benchmark:
        bench_path("seismic", "gather_seismic")
    resources:
        mem_mb=200,
    params:
        run=step("seismic/gather.py"),
        files=files(),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


rule kernels_seismic:
    """Compile the numba kernels once, so the jobs that run them load them (none compiles)."""
    output:
        kernels=f"{SEIS_OUT}/kernels.json",
        timing=f"{SEIS_OUT}/kernels.timing.json",
    log:
        log_path("seismic", "kernels_seismic"),
    benchmark:
        bench_path("seismic", "kernels_seismic")
    resources:
        # measured 277-296 MB peak RSS compiling from an empty cache
        mem_mb=500,
    params:
        run=step("seismic/kernels.py"),
        files=files(),
        cfg=as_json({k: SEIS["transform"][k] for k in ("n_ky", "n_kx")}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule peaks_tile_seismic:
    """Scatter: Gaussian subtraction (or the appendix's pick) at every pixel of one row tile."""
    input:
        cube=rules.gather_seismic.output.cube,
        amps=each_tile(rules.transform_tile_seismic.output.amp, SEIS_TILES),
        kernels=rules.kernels_seismic.output.kernels,
    output:
        peaks=temp(f"{SEIS_OUT}/peaks/tile_{{tile}}.npy"),
        stats=f"{SEIS_OUT}/peaks/tile_{{tile}}.json",
        timing=f"{SEIS_OUT}/peaks/tile_{{tile}}.timing.json",
    log:
        log_path("seismic", "peaks_tile_seismic_{tile}"),
    benchmark:
        bench_path("seismic", "peaks_tile_seismic_{tile}")
    resources:
        mem_mb=mem_for_section(SEIS_TILE_MB, 80),
    params:
        run=step("seismic/peaks_tile.py"),
        files=files(skip=("amps", "kernels")),
        cfg=as_json(SEIS["peaks"]),
        n_tiles=len(SEIS_PEAK_TILES),
        memory_mb=SEIS_MB,
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --tile {wildcards.tile}"
        " --n-tiles {params.n_tiles} --memory-mb {params.memory_mb} > {log} 2>&1"


rule peaks_seismic:
    """Gather the row tiles' peaks -> peaks.parquet; the example pixel of Figures 3.2 and 3.3."""
    input:
        cube=rules.gather_seismic.output.cube,
        amps=each_tile(rules.transform_tile_seismic.output.amp, SEIS_TILES),
        tiles=each_tile(rules.peaks_tile_seismic.output.peaks, SEIS_PEAK_TILES),
        tile_stats=each_tile(rules.peaks_tile_seismic.output.stats, SEIS_PEAK_TILES),
        tile_timings=each_tile(rules.peaks_tile_seismic.output.timing, SEIS_PEAK_TILES),
    output:
        peaks=f"{SEIS_OUT}/peaks.parquet",
        stats=f"{SEIS_OUT}/peaks_stats.json",
        timing=f"{SEIS_OUT}/peaks.timing.json",
        example=f"{SEIS_OUT}/peaks_example.json",
    log:
        log_path("seismic", "peaks_seismic"),
    benchmark:
        bench_path("seismic", "peaks_seismic")
    resources:
        mem_mb=mem_for_section(800, 90),
    params:
        run=step("seismic/peaks.py"),
        files=files(skip=("amps",)),
        cfg=as_json(SEIS["peaks"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule peak_methods_seismic:
    """Section 3.4's comparison of peak methods on planted spectra (same voice grid)."""
    input:
        cube=rules.gather_seismic.output.cube,
    output:
        table=f"{SEIS_OUT}/peak_methods.parquet",
        timing=f"{SEIS_OUT}/peak_methods_timing.parquet",
        html=figure("seismic", "peak_methods_table", ext="html"),
    log:
        log_path("seismic", "peak_methods_seismic"),
    benchmark:
        bench_path("seismic", "peak_methods_seismic")
    resources:
        mem_mb=1000,
    params:
        run=step("seismic/peak_methods.py"),
        files=files(),
        cfg=as_json(SEIS["comparison"]),
        n_peaks=SEIS["peaks"]["n_peaks"],
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --n-peaks {params.n_peaks} > {log} 2>&1"


rule pseudosection_seismic:
    """k-means classes of every pixel from its peak features."""
    input:
        meta=rules.prepare_seismic.output.meta,
        peaks=rules.peaks_seismic.output.peaks,
    output:
        classes=f"{SEIS_OUT}/classes.npy",
        stats=f"{SEIS_OUT}/classes_stats.json",
        timing=f"{SEIS_OUT}/classes.timing.json",
    log:
        log_path("seismic", "pseudosection_seismic"),
    benchmark:
        bench_path("seismic", "pseudosection_seismic")
    resources:
        mem_mb=mem_for_section(400, 1550),
    params:
        run=step("seismic/pseudosection.py"),
        files=files(),
        cfg=as_json(SEIS["classes"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule layers_null_seismic:
    """Scatter: phase-randomised surrogates i = tile, tile + n_tiles, ..., their peak attributes."""
    input:
        image=rules.prepare_seismic.output.section,
        cube=rules.gather_seismic.output.cube,
        peak_stats=rules.peaks_seismic.output.stats,
        kernels=rules.kernels_seismic.output.kernels,
    output:
        maps=temp(f"{SEIS_OUT}/layers_null/tile_{{tile}}.npy"),
        stats=f"{SEIS_OUT}/layers_null/tile_{{tile}}.json",
        timing=f"{SEIS_OUT}/layers_null/tile_{{tile}}.timing.json",
    log:
        log_path("seismic", "layers_null_seismic_{tile}"),
    benchmark:
        bench_path("seismic", "layers_null_seismic_{tile}")
    resources:
        mem_mb=mem_for_section(SEIS_TILE_MB, 80),
    params:
        run=step("seismic/layers_null.py"),
        files=files(skip=("kernels",)),
        cfg=as_json(SEIS["layers"]),
        n_tiles=len(SEIS_NULL_TILES),
        memory_mb=SEIS_MB,
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --tile {wildcards.tile}"
        " --n-tiles {params.n_tiles} --memory-mb {params.memory_mb} > {log} 2>&1"


rule layers_seismic:
    """Gather: edge/layer detection against the surrogates; scored on synthetic truth."""
    input:
        image=rules.prepare_seismic.output.section,
        peaks=rules.peaks_seismic.output.peaks,
        nulls=each_tile(rules.layers_null_seismic.output.maps, SEIS_NULL_TILES),
        truth=[rules.simulate_seismic.output.boundaries] if SEIS_SYNTH else [],
    output:
        boundaries=f"{SEIS_OUT}/boundaries.npy",
        stats=f"{SEIS_OUT}/layers.json",
        contrast=f"{SEIS_OUT}/layers_contrast.npy",
    log:
        log_path("seismic", "layers_seismic"),
    benchmark:
        bench_path("seismic", "layers_seismic")
    resources:
        mem_mb=mem_for_section(400, 1700),
    params:
        run=step("seismic/layers.py"),
        files=files(),
        cfg=as_json(SEIS["layers"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule sparse_tile_seismic:
    """Scatter, issue 3: band-limited voices of a run of ky tiles beside the transform's tiles."""
    input:
        image=rules.prepare_seismic.output.section,
        full_side=lambda w: each_tile(
            rules.transform_tile_seismic.output.side, SEIS_SPARSE_GROUPS[int(w.tile)]
        ),
        full_amp=lambda w: each_tile(
            rules.transform_tile_seismic.output.amp, SEIS_SPARSE_GROUPS[int(w.tile)]
        ),
        kernels=rules.kernels_seismic.output.kernels,
    output:
        amp=temp(f"{SEIS_OUT}/sparse/tile_{{tile}}.npy"),
        side=temp(f"{SEIS_OUT}/sparse/tile_{{tile}}.json"),
        timing=f"{SEIS_OUT}/sparse/tile_{{tile}}.timing.json",
    log:
        log_path("seismic", "sparse_tile_seismic_{tile}"),
    benchmark:
        bench_path("seismic", "sparse_tile_seismic_{tile}")
    resources:
        mem_mb=mem_for_section(SEIS_TILE_MB, 80),
    params:
        run=step("seismic/sparse_tile.py"),
        files=files(skip=("kernels",)),
        cfg=as_json(SEIS["sparse"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule sparse_seismic:
    """Gather, issue 3: band-limited (non-redundant) voices vs the full cube."""
    input:
        meta=rules.prepare_seismic.output.meta,
        peaks=rules.peaks_seismic.output.peaks,
        amps=each_tile(rules.sparse_tile_seismic.output.amp, SEIS_SPARSE_TILES),
        sides=each_tile(rules.sparse_tile_seismic.output.side, SEIS_SPARSE_TILES),
        timings=each_tile(rules.sparse_tile_seismic.output.timing, SEIS_SPARSE_TILES),
        full_timings=each_tile(rules.transform_tile_seismic.output.timing, SEIS_TILES),
        kernels=rules.kernels_seismic.output.kernels,
    output:
        stats=f"{SEIS_OUT}/sparse.json",
        timing=f"{SEIS_OUT}/sparse.timing.json",
        index=temp(f"{SEIS_OUT}/sparse_cube.json"),
        dominant=f"{SEIS_OUT}/sparse_dominant.npy",
    log:
        log_path("seismic", "sparse_seismic"),
    benchmark:
        bench_path("seismic", "sparse_seismic")
    resources:
        # The full cube's peaks table is read whole (5 columns of 4 peaks a pixel, in Arrow and
        # in numpy): 1854 MB at 2048 x 2048 (1540 declared before), 367 MB on F3, 535 on
        # Penobscot (benchmarks/seismic_chapter.py, fourteenth round).
        mem_mb=mem_for_section(500, 400),
    params:
        run=step("seismic/sparse.py"),
        files=files(skip=("amps", "kernels")),
        cfg=as_json(SEIS["sparse"]),
        memory_mb=SEIS_MB,
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --memory-mb {params.memory_mb} > {log} 2>&1"


rule figures_seismic:
    """The chapter's figures (3.2, 3.3 and issues 3-5's) from the compute steps' outputs."""
    input:
        image=rules.prepare_seismic.output.section,
        meta=rules.prepare_seismic.output.meta,
        example=rules.peaks_seismic.output.example,
        methods=rules.peak_methods_seismic.output.table,
        methods_timing=rules.peak_methods_seismic.output.timing,
        peaks=rules.peaks_seismic.output.peaks,
        classes=rules.pseudosection_seismic.output.classes,
        layers=rules.layers_seismic.output.stats,
        contrast=rules.layers_seismic.output.contrast,
        boundaries=rules.layers_seismic.output.boundaries,
        truth=[rules.simulate_seismic.output.boundaries] if SEIS_SYNTH else [],
        dominant=rules.sparse_seismic.output.dominant,
        sparse=rules.sparse_seismic.output.stats,
        sparse_timing=rules.sparse_seismic.output.timing,
    output:
        fig_spectrum=figure("seismic", "fig_3_2_local_spectrum"),
        fig_subtraction=figure("seismic", "fig_3_3_subtraction"),
        fig_methods=figure("seismic", "fig_peak_methods"),
        fig_pseudosection=figure("seismic", "fig_pseudosection"),
        fig_layers=figure("seismic", "fig_layers"),
        fig_sparse=figure("seismic", "fig_sparse"),
        svg=vector_figures(
            "seismic",
            [
                "fig_3_2_local_spectrum",
                "fig_3_3_subtraction",
                "fig_peak_methods",
                "fig_pseudosection",
                "fig_layers",
                "fig_sparse",
            ],
        ),
    log:
        log_path("seismic", "figures_seismic"),
    benchmark:
        bench_path("seismic", "figures_seismic")
    resources:
        mem_mb=mem_for_section(450, 1050),
    params:
        run=step("seismic/figures.py"),
        files=files(skip=("svg",)),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


rule summary_seismic:
    """results/seismic/summary.json with provenance."""
    input:
        inputs=SEIS_RAW,
        meta=rules.prepare_seismic.output.meta,
        cube=rules.gather_seismic.output.cube,
        methods=rules.peak_methods_seismic.output.table,
        layers=rules.layers_seismic.output.stats,
        sparse=rules.sparse_seismic.output.stats,
    output:
        summary=f"{SEIS_OUT}/summary.json",
    log:
        log_path("seismic", "summary_seismic"),
    benchmark:
        bench_path("seismic", "summary_seismic")
    resources:
        mem_mb=500,
    params:
        run=reading([SEIS["image"]], step("seismic/summary.py")),
        files=files(),
        cfg=as_json(SEIS),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule claims_seismic:
    """Chapter 3's claims ledger; the pseudosection's adjusted Rand index on planted units."""
    input:
        methods=rules.peak_methods_seismic.output.table,
        methods_timing=rules.peak_methods_seismic.output.timing,
        layers=rules.layers_seismic.output.stats,
        sparse=rules.sparse_seismic.output.stats,
        image=rules.prepare_seismic.output.section,
        classes=rules.pseudosection_seismic.output.classes,
        units=[rules.simulate_seismic.output.layers] if SEIS_SYNTH else [],
        denoise=f"{SEIS_OUT}/denoise.parquet",  # rules further down (issue 16)
        transforms=f"{SEIS_OUT}/transform_comparison.parquet",
        cube=rules.gather_seismic.output.cube,  # Figures 3.2-3.3's rows: sampled local spectra
        amps=each_tile(rules.transform_tile_seismic.output.amp, SEIS_TILES),
        peak_stats=rules.peaks_seismic.output.stats,
        example=rules.peaks_seismic.output.example,
    output:
        claims=f"{SEIS_OUT}/claims.parquet",
        agreement=f"{SEIS_OUT}/pseudosection_agreement.json",
    log:
        log_path("seismic", "claims_seismic"),
    benchmark:
        bench_path("seismic", "claims_seismic")
    resources:
        # 215 / 215 / 820 MB measured on F3 / Penobscot / 2048 x 2048 (2026-12-24; the cube's
        # pixels read by positioned reads: 861 / 1511 / 5371 through its memory map); what grows
        # is the k-means baseline of the ARI, on synthetic sections only
        mem_mb=mem_for_section(300, 160),
    params:
        run=step("seismic/claims.py"),
        files=files(skip=("amps",)),
        data="synthetic" if SEIS_SYNTH else "real",
    shell:
        "{params.run} {params.files} --data {params.data} > {log} 2>&1"


rule explorer_seismic:
    """Issue 17: self-contained local-spectrum explorer (cube decimated to seismic.explorer.max_mb)."""
    input:
        image=rules.prepare_seismic.output.section,
        meta=rules.prepare_seismic.output.meta,
        classes=rules.pseudosection_seismic.output.classes,
        peaks=rules.peaks_seismic.output.peaks,
        cube=rules.gather_seismic.output.cube,
        amps=each_tile(rules.transform_tile_seismic.output.amp, SEIS_TILES),
    output:
        html=report(
            f"{SEIS_OUT}/explorer.html",
            caption="../report/seismic/explorer.rst",
            category=REPORT_CHAPTERS["seismic"]["category"],
            subcategory="Interactive",
            labels={"name": "Local-spectrum explorer"},
        ),
    log:
        log_path("seismic", "explorer_seismic"),
    benchmark:
        bench_path("seismic", "explorer_seismic")
    resources:
        # 467 / 686 / 2434 MB measured on F3 / Penobscot / 2048 x 2048 at max_mb 20 (2026-12-24;
        # the voices read by positioned reads: 1087 / 1949 / 8436 through the cube's memory map),
        # and ~3.8 MB more a MB of max_mb (F3: 480 MB at 20, 785 at 100)
        mem_mb=mem_for_section(210 + 4.5 * SEIS["explorer"]["max_mb"], 620),
    params:
        run=step("seismic/explorer.py"),
        files=files(skip=("amps",)),
        cfg=as_json(SEIS["explorer"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


CHAPTER_TARGETS["seismic"] = [
    rules.claims_seismic.output.claims,
    rules.summary_seismic.output.summary,
    rules.peaks_seismic.output.peaks,
    rules.peak_methods_seismic.output.table,
    rules.peak_methods_seismic.output.html,
    rules.pseudosection_seismic.output.classes,
    rules.layers_seismic.output.boundaries,
    *rules.figures_seismic.output,
    rules.explorer_seismic.output.html,
]


rule seismic:
    """Chapter 3 target: every output of the seismic chapter."""
    input:
        chapter_targets("seismic"),
    localrule: True


# Issue 16: section 3.2's SNR goal (denoising from local spectra) and the transforms of sections
# 3.5-3.6 (band-limited voices, DOST, Gabor, oriented Morlet), scored on planted truth.


# The denoisers' voice grid and peak count are the transform's and the denoise section's.
SEIS_DENOISE_PICK = {
    "gamma": SEIS["transform"]["gamma"],
    "voices": {k: SEIS["transform"][k] for k in ("ky_max", "n_ky", "kx_max", "n_kx")},
    "n_peaks": SEIS["denoise"]["n_peaks"],
}


rule denoise_seismic:
    """SNR gains of the S-transform denoisers vs f-k, wavelet and curvelet baselines; calibration."""
    output:
        table=f"{SEIS_OUT}/denoise.parquet",
        calibration=f"{SEIS_OUT}/denoise_calibration.json",
    log:
        log_path("seismic", "denoise_seismic"),
    benchmark:
        bench_path("seismic", "denoise_seismic")
    resources:
        # Peak RSS measured with one seed, SNR and setting a method: 181 MB at the default
        # 48 x 64, 209 MB at 128 x 128, 712 MB at 256 x 256 (one section's voices, ~10.7 kB a
        # pixel, set the slope; 192 MB for the default experiment in full).  512 x 512, the
        # schema's largest, is extrapolated (~2.7 GB), not measured: 256 x 256 took 496 s.
        mem_mb=section_mem_mb(800, 12000, SEIS["denoise"]["shape"]),
    params:
        run=step("seismic/denoise.py"),
        files=files(),
        cfg=as_json(
            {
                **{k: v for k, v in SEIS["denoise"].items() if k != "tile"},
                **SEIS_DENOISE_PICK,
                "model": {k: SEIS["simulate"][k] for k in ("n_units", "wavelet_peak")},
            }
        ),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule denoise_tile_seismic:
    """Scatter: the S-transform denoisers on one part of the section's windows."""
    input:
        image=rules.prepare_seismic.output.section,
        calibration=rules.denoise_seismic.output.calibration,
    output:
        tiles=temp(f"{SEIS_OUT}/denoise/tile_{{tile}}.npy"),
        timing=f"{SEIS_OUT}/denoise/tile_{{tile}}.timing.json",
    log:
        log_path("seismic", "denoise_tile_seismic_{tile}"),
    benchmark:
        bench_path("seismic", "denoise_tile_seismic_{tile}")
    resources:
        # 140 / 338-371 MB measured on F3 / 2048 x 2048.  Per pixel: the image and its padded
        # copy (16 B) and this part's windows, 2 methods x 8 B x ~4 windows over each pixel
        # / n_tiles.
        mem_mb=mem_for_section(SEIS_TILE_MB, 24 + 64 / len(SEIS_TILES)),
    params:
        run=step("seismic/denoise_tile.py"),
        files=files(),
        cfg=as_json({"tile": SEIS["denoise"]["tile"], **SEIS_DENOISE_PICK}),
        n_tiles=len(SEIS_TILES),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --part {wildcards.tile}"
        " --n-parts {params.n_tiles} > {log} 2>&1"


rule denoise_section_seismic:
    """Gather: the section's S-transform windows blended; the baselines on the whole section."""
    input:
        image=rules.prepare_seismic.output.section,
        meta=rules.prepare_seismic.output.meta,
        calibration=rules.denoise_seismic.output.calibration,
        tiles=each_tile(rules.denoise_tile_seismic.output.tiles, SEIS_TILES),
    output:
        stats=f"{SEIS_OUT}/denoise.json",
        denoised=f"{SEIS_OUT}/denoised.npy",
    log:
        log_path("seismic", "denoise_section_seismic"),
    benchmark:
        bench_path("seismic", "denoise_section_seismic")
    resources:
        # 375 / 3013 MB measured on F3 / 2048 x 2048 (every window, the baselines' transforms)
        mem_mb=mem_for_section(800, 600),
    params:
        run=step("seismic/denoise_section.py"),
        files=files(),
        cfg=as_json({"tile": SEIS["denoise"]["tile"], **SEIS_DENOISE_PICK}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule transform_comparison_seismic:
    """S-transform, band-limited voices, DOST, Gabor and Morlet: peaks, layer F1, cost, agreement."""
    input:
        image=rules.simulate_seismic.output.image,
        boundaries=rules.simulate_seismic.output.boundaries,
        kernels=rules.kernels_seismic.output.kernels,
    output:
        table=f"{SEIS_OUT}/transform_comparison.parquet",
        timing=f"{SEIS_OUT}/transform_comparison_timing.parquet",
        spectra=f"{SEIS_OUT}/transform_spectra.npy",
        spectra_meta=f"{SEIS_OUT}/transform_spectra.json",
    log:
        log_path("seismic", "transform_comparison_seismic"),
    benchmark:
        bench_path("seismic", "transform_comparison_seismic")
    resources:
        # every transform's cube of its window: 1115 / 1657 MB at 160 x 256 / 256 x 256
        mem_mb=mem_for_window(400, 24000, SEIS["transforms"]["max_shape"]),
    params:
        run=step("seismic/transform_comparison.py"),
        files=files(skip=("kernels",)),
        cfg=as_json(
            {
                **SEIS["transforms"],
                "gamma": SEIS["transform"]["gamma"],
                "n_sd": SEIS["sparse"]["n_sd"],
                "n_peaks": SEIS["peaks"]["n_peaks"],
                "voices": {k: SEIS["transform"][k] for k in ("ky_max", "n_ky", "kx_max", "n_kx")},
                "layers": {
                    k: SEIS["layers"][k]
                    for k in ("half_window", "lateral", "alpha", "tolerance", "correction")
                },
            }
        ),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule experiment_figures_seismic:
    """Issue 16's figures: the denoisers' SNR gains and the transforms compared."""
    input:
        image=rules.prepare_seismic.output.section,
        meta=rules.prepare_seismic.output.meta,
        denoise_table=rules.denoise_seismic.output.table,
        denoise_stats=rules.denoise_section_seismic.output.stats,
        denoised=rules.denoise_section_seismic.output.denoised,
        transforms=rules.transform_comparison_seismic.output.table,
        transforms_timing=rules.transform_comparison_seismic.output.timing,
        spectra=rules.transform_comparison_seismic.output.spectra,
        spectra_meta=rules.transform_comparison_seismic.output.spectra_meta,
    output:
        fig_denoise=figure("seismic", "fig_denoise"),
        fig_transform_comparison=figure("seismic", "fig_transform_comparison"),
        svg=vector_figures("seismic", ["fig_denoise", "fig_transform_comparison"]),
    log:
        log_path("seismic", "experiment_figures_seismic"),
    benchmark:
        bench_path("seismic", "experiment_figures_seismic")
    resources:
        mem_mb=mem_for_section(300, 600),
    params:
        run=step("seismic/experiment_figures.py"),
        files=files(skip=("svg",)),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


CHAPTER_TARGETS["seismic"] += [
    *rules.denoise_seismic.output,
    *rules.denoise_section_seismic.output,
    *rules.transform_comparison_seismic.output,
    *rules.experiment_figures_seismic.output,
]
