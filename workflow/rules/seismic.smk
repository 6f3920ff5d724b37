# Chapter 3: seismic image analysis using local spectra (S-transform cube, peaks, pseudosection,
# layers).  The S-transform voices are scattered over n_tiles jobs and gathered into one cube.

SEIS = config["seismic"]
SEIS_OUT = f"{RESULTS}/seismic"
SEIS_FIG = f"{SEIS_OUT}/figures"
SEIS_SYNTH = SEIS["image"] is None
SEIS_TILES = list(range(SEIS["transform"]["n_tiles"]))
SEIS_CAT = "3 Seismic local spectra"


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
        f"{LOGS}/seismic/simulate_seismic.log",
    benchmark:
        f"{BENCH}/seismic/simulate_seismic.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("seismic/simulate.py"),
        cfg=as_json(SEIS["simulate"]),
    shell:
        "{params.run} --params {params.cfg:q} --image {output.image} --layers {output.layers}"
        " --boundaries {output.boundaries} --truth {output.truth} > {log} 2>&1"


rule prepare_seismic:
    """Load (.npy / SEG-Y), crop, decimate and validate the section."""
    input:
        image=SEIS["image"] if not SEIS_SYNTH else f"{SEIS_OUT}/synthetic/section.npy",
    output:
        image=f"{SEIS_OUT}/image.npy",
        meta=f"{SEIS_OUT}/image.json",
    log:
        f"{LOGS}/seismic/prepare_seismic.log",
    benchmark:
        f"{BENCH}/seismic/prepare_seismic.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=reading([SEIS["image"]], legacy_step("seismic/prepare.py")),
        cfg=as_json(
            {
                k: SEIS[k]
                for k in ("crop", "decimate", "sample_interval", "sample_unit", "trace_spacing")
            }
        ),
        synth="--synthetic" if SEIS_SYNTH else "",
    shell:
        "{params.run} --params {params.cfg:q} --image {input.image:q} {params.synth}"
        " --out {output.image} --meta {output.meta} > {log} 2>&1"


rule stransform_tile:
    """Scatter: one tile of ky voices of the S-transform, streamed to a float32 .npy cube."""
    input:
        image=f"{SEIS_OUT}/image.npy",
        meta=f"{SEIS_OUT}/image.json",
    output:
        amp=f"{SEIS_OUT}/cube/tile_{{tile}}.npy",
        side=f"{SEIS_OUT}/cube/tile_{{tile}}.json",
        phase=[f"{SEIS_OUT}/cube/tile_{{tile}}.phase.npy"] if SEIS["transform"]["phase"] else [],
    log:
        f"{LOGS}/seismic/stransform_tile_{{tile}}.log",
    benchmark:
        f"{BENCH}/seismic/stransform_tile_{{tile}}.tsv"
    threads: 1
    resources:
        mem_mb=int(SEIS["transform"]["memory_mb"] * 1.2),
    params:
        run=legacy_step("seismic/transform_tile.py"),
        cfg=as_json(SEIS["transform"]),
    shell:
        "{params.run} --params {params.cfg:q} --image {input.image} --meta {input.meta}"
        " --tile {wildcards.tile} --threads {threads} --out {output.amp} > {log} 2>&1"


rule gather_cube:
    """Gather: index the tiles as one cube (nothing copied)."""
    input:
        amps=expand(f"{SEIS_OUT}/cube/tile_{{tile}}.npy", tile=SEIS_TILES),
        sides=expand(f"{SEIS_OUT}/cube/tile_{{tile}}.json", tile=SEIS_TILES),
    output:
        cube=f"{SEIS_OUT}/cube/cube.json",
    log:
        f"{LOGS}/seismic/gather_cube.log",
    benchmark:
        f"{BENCH}/seismic/gather_cube.tsv"
    threads: 1
    resources:
        mem_mb=200,
    params:
        run=legacy_step("seismic/gather.py"),
    shell:
        "{params.run} --tiles {input.sides} --out {output.cube} > {log} 2>&1"


rule pick_peaks_tile:
    """Scatter: Gaussian subtraction (or the appendix's pick) at every pixel of one row tile."""
    input:
        cube=f"{SEIS_OUT}/cube/cube.json",
        amps=expand(f"{SEIS_OUT}/cube/tile_{{tile}}.npy", tile=SEIS_TILES),
    output:
        peaks=temp(f"{SEIS_OUT}/peaks/tile_{{tile}}.npy"),
        stats=f"{SEIS_OUT}/peaks/tile_{{tile}}.json",
    log:
        f"{LOGS}/seismic/pick_peaks_tile_{{tile}}.log",
    benchmark:
        f"{BENCH}/seismic/pick_peaks_tile_{{tile}}.tsv"
    threads: 1
    resources:
        mem_mb=int(SEIS["transform"]["memory_mb"] * 1.2),
    params:
        run=legacy_step("seismic/peaks_tile.py"),
        cfg=as_json(SEIS["peaks"]),
        n_tiles=len(SEIS_TILES),
        memory_mb=SEIS["transform"]["memory_mb"],
    shell:
        "{params.run} --params {params.cfg:q} --cube {input.cube} --tile {wildcards.tile}"
        " --n-tiles {params.n_tiles} --memory-mb {params.memory_mb} --out {output.peaks}"
        " --stats {output.stats} > {log} 2>&1"


rule pick_peaks:
    """Gather the row tiles' peaks -> peaks.parquet; Figures 3.2 and 3.3."""
    input:
        cube=f"{SEIS_OUT}/cube/cube.json",
        amps=expand(f"{SEIS_OUT}/cube/tile_{{tile}}.npy", tile=SEIS_TILES),
        tiles=expand(f"{SEIS_OUT}/peaks/tile_{{tile}}.npy", tile=SEIS_TILES),
        tile_stats=expand(f"{SEIS_OUT}/peaks/tile_{{tile}}.json", tile=SEIS_TILES),
        meta=f"{SEIS_OUT}/image.json",
    output:
        peaks=f"{SEIS_OUT}/peaks.parquet",
        stats=f"{SEIS_OUT}/peaks_stats.json",
        fig_spectrum=report(
            f"{SEIS_FIG}/fig_3_2_local_spectrum.png",
            caption="../report/seismic/fig_3_2_local_spectrum.rst",
            category=SEIS_CAT,
        ),
        fig_subtraction=report(
            f"{SEIS_FIG}/fig_3_3_subtraction.png",
            caption="../report/seismic/fig_3_3_subtraction.rst",
            category=SEIS_CAT,
        ),
    log:
        f"{LOGS}/seismic/pick_peaks.log",
    benchmark:
        f"{BENCH}/seismic/pick_peaks.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("seismic/peaks.py"),
        cfg=as_json(SEIS["peaks"]),
    shell:
        "{params.run} --params {params.cfg:q} --cube {input.cube} --tiles {input.tiles}"
        " --tile-stats {input.tile_stats} --meta {input.meta}"
        " --out {output.peaks} --stats {output.stats} --fig-spectrum {output.fig_spectrum}"
        " --fig-subtraction {output.fig_subtraction} > {log} 2>&1"


rule compare_peak_methods:
    """Section 3.4's comparison of peak methods on planted spectra (same voice grid)."""
    input:
        cube=f"{SEIS_OUT}/cube/cube.json",
    output:
        table=f"{SEIS_OUT}/peak_methods.parquet",
        timing=f"{SEIS_OUT}/peak_methods_timing.parquet",
        html=report(
            f"{SEIS_OUT}/peak_methods.html",
            caption="../report/seismic/peak_methods_table.rst",
            category=SEIS_CAT,
        ),
        fig=report(
            f"{SEIS_FIG}/fig_peak_methods.png",
            caption="../report/seismic/fig_peak_methods.rst",
            category=SEIS_CAT,
        ),
    log:
        f"{LOGS}/seismic/compare_peak_methods.log",
    benchmark:
        f"{BENCH}/seismic/compare_peak_methods.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("seismic/peak_methods.py"),
        cfg=as_json(SEIS["comparison"]),
        n_peaks=SEIS["peaks"]["n_peaks"],
    shell:
        "{params.run} --params {params.cfg:q} --cube {input.cube} --n-peaks {params.n_peaks}"
        " --out {output.table} --timing {output.timing} --html {output.html} --fig {output.fig}"
        " > {log} 2>&1"


rule pseudosection_seismic:
    """k-means classes of every pixel from its peak features."""
    input:
        image=f"{SEIS_OUT}/image.npy",
        meta=f"{SEIS_OUT}/image.json",
        peaks=f"{SEIS_OUT}/peaks.parquet",
    output:
        classes=f"{SEIS_OUT}/classes.npy",
        stats=f"{SEIS_OUT}/classes_stats.json",
        fig=report(
            f"{SEIS_FIG}/fig_pseudosection.png",
            caption="../report/seismic/fig_pseudosection.rst",
            category=SEIS_CAT,
        ),
    log:
        f"{LOGS}/seismic/pseudosection_seismic.log",
    benchmark:
        f"{BENCH}/seismic/pseudosection_seismic.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("seismic/pseudosection.py"),
        cfg=as_json(SEIS["classes"]),
    shell:
        "{params.run} --params {params.cfg:q} --image {input.image} --meta {input.meta}"
        " --peaks {input.peaks} --out {output.classes} --stats {output.stats}"
        " --fig {output.fig} > {log} 2>&1"


rule layers_null_tile:
    """Scatter: phase-randomised surrogates i = tile, tile + n_tiles, ... (transform + peaks each)."""
    input:
        image=f"{SEIS_OUT}/image.npy",
        cube=f"{SEIS_OUT}/cube/cube.json",
    output:
        maps=temp(f"{SEIS_OUT}/layers_null/tile_{{tile}}.npy"),
        stats=f"{SEIS_OUT}/layers_null/tile_{{tile}}.json",
    log:
        f"{LOGS}/seismic/layers_null_tile_{{tile}}.log",
    benchmark:
        f"{BENCH}/seismic/layers_null_tile_{{tile}}.tsv"
    threads: 1
    resources:
        mem_mb=int(SEIS["transform"]["memory_mb"] * 1.2),
    params:
        run=legacy_step("seismic/layers_null.py"),
        cfg=as_json(SEIS["layers"]),
        method=SEIS["peaks"]["method"],
        sig=SEIS["peaks"]["pick_sig"],
        n_tiles=len(SEIS_TILES),
        memory_mb=SEIS["transform"]["memory_mb"],
    shell:
        "{params.run} --params {params.cfg:q} --image {input.image} --cube {input.cube}"
        " --tile {wildcards.tile} --n-tiles {params.n_tiles} --method {params.method}"
        " --pick-sig {params.sig} --memory-mb {params.memory_mb} --out {output.maps}"
        " --stats {output.stats} > {log} 2>&1"


rule detect_layers:
    """Gather: edge/layer detection against the surrogates; scored on synthetic truth."""
    input:
        image=f"{SEIS_OUT}/image.npy",
        peaks=f"{SEIS_OUT}/peaks.parquet",
        nulls=expand(f"{SEIS_OUT}/layers_null/tile_{{tile}}.npy", tile=SEIS_TILES),
        truth=[f"{SEIS_OUT}/synthetic/truth_boundaries.npy"] if SEIS_SYNTH else [],
    output:
        boundaries=f"{SEIS_OUT}/boundaries.npy",
        stats=f"{SEIS_OUT}/layers.json",
        fig=report(
            f"{SEIS_FIG}/fig_layers.png",
            caption="../report/seismic/fig_layers.rst",
            category=SEIS_CAT,
        ),
    log:
        f"{LOGS}/seismic/detect_layers.log",
    benchmark:
        f"{BENCH}/seismic/detect_layers.tsv"
    threads: 1
    resources:
        mem_mb=2000,
    params:
        run=legacy_step("seismic/layers.py"),
        cfg=as_json(SEIS["layers"]),
        truth=lambda wildcards, input: f"--truth {input.truth}" if input.truth else "",
    shell:
        "{params.run} --params {params.cfg:q} --image {input.image} --peaks {input.peaks}"
        " --nulls {input.nulls} {params.truth}"
        " --out {output.boundaries} --stats {output.stats} --fig {output.fig} > {log} 2>&1"


rule sparse_tile:
    """Scatter, issue 3: band-limited voices of one ky tile beside the transform's tile."""
    input:
        image=f"{SEIS_OUT}/image.npy",
        full=f"{SEIS_OUT}/cube/tile_{{tile}}.json",
        amp=f"{SEIS_OUT}/cube/tile_{{tile}}.npy",
    output:
        amp=temp(f"{SEIS_OUT}/sparse/tile_{{tile}}.npy"),
        side=temp(f"{SEIS_OUT}/sparse/tile_{{tile}}.json"),
    log:
        f"{LOGS}/seismic/sparse_tile_{{tile}}.log",
    benchmark:
        f"{BENCH}/seismic/sparse_tile_{{tile}}.tsv"
    threads: 1
    resources:
        mem_mb=int(SEIS["transform"]["memory_mb"] * 1.2),
    params:
        run=legacy_step("seismic/sparse_tile.py"),
        cfg=as_json(SEIS["sparse"]),
    shell:
        "{params.run} --params {params.cfg:q} --image {input.image} --full {input.full}"
        " --out {output.amp} > {log} 2>&1"


rule sparse_seismic:
    """Gather, issue 3: band-limited (non-redundant) voices vs the full cube."""
    input:
        image=f"{SEIS_OUT}/image.npy",
        meta=f"{SEIS_OUT}/image.json",
        cube=f"{SEIS_OUT}/cube/cube.json",
        peaks=f"{SEIS_OUT}/peaks.parquet",
        amps=expand(f"{SEIS_OUT}/sparse/tile_{{tile}}.npy", tile=SEIS_TILES),
        sides=expand(f"{SEIS_OUT}/sparse/tile_{{tile}}.json", tile=SEIS_TILES),
    output:
        stats=f"{SEIS_OUT}/sparse.json",
        index=temp(f"{SEIS_OUT}/sparse_cube.json"),
        fig=report(
            f"{SEIS_FIG}/fig_sparse.png",
            caption="../report/seismic/fig_sparse.rst",
            category=SEIS_CAT,
        ),
    log:
        f"{LOGS}/seismic/sparse_seismic.log",
    benchmark:
        f"{BENCH}/seismic/sparse_seismic.tsv"
    threads: 1
    resources:
        mem_mb=2000,
    params:
        run=legacy_step("seismic/sparse.py"),
        cfg=as_json(SEIS["sparse"]),
        memory_mb=SEIS["transform"]["memory_mb"],
    shell:
        "{params.run} --params {params.cfg:q} --image {input.image} --meta {input.meta}"
        " --cube {input.cube} --tiles {input.sides} --peaks {input.peaks}"
        " --memory-mb {params.memory_mb} --out {output.stats} --fig {output.fig} > {log} 2>&1"


rule summary_seismic:
    """results/seismic/summary.json with provenance."""
    input:
        src=SEIS["image"] if not SEIS_SYNTH else f"{SEIS_OUT}/synthetic/section.npy",
        meta=f"{SEIS_OUT}/image.json",
        cube=f"{SEIS_OUT}/cube/cube.json",
        peaks=f"{SEIS_OUT}/peaks_stats.json",
        methods=f"{SEIS_OUT}/peak_methods.parquet",
        classes=f"{SEIS_OUT}/classes_stats.json",
        layers=f"{SEIS_OUT}/layers.json",
        sparse=f"{SEIS_OUT}/sparse.json",
    output:
        summary=f"{SEIS_OUT}/summary.json",
    log:
        f"{LOGS}/seismic/summary_seismic.log",
    benchmark:
        f"{BENCH}/seismic/summary_seismic.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=reading([SEIS["image"]], legacy_step("seismic/summary.py")),
        cfg=as_json(SEIS),
    shell:
        "{params.run} --params {params.cfg:q} --meta {input.meta} --cube {input.cube}"
        " --peak-stats {input.peaks} --methods {input.methods}"
        " --classes {input.classes}"
        " --layers {input.layers} --sparse {input.sparse} --inputs {input.src:q}"
        " --out {output.summary} > {log} 2>&1"


rule claims_seismic:
    """Chapter 3's claims ledger; the pseudosection's adjusted Rand index on planted units."""
    input:
        methods=f"{SEIS_OUT}/peak_methods.parquet",
        methods_timing=f"{SEIS_OUT}/peak_methods_timing.parquet",
        layers=f"{SEIS_OUT}/layers.json",
        sparse=f"{SEIS_OUT}/sparse.json",
        image=f"{SEIS_OUT}/image.npy",
        classes=f"{SEIS_OUT}/classes.npy",
        units=[f"{SEIS_OUT}/synthetic/truth_layers.npy"] if SEIS_SYNTH else [],
    output:
        claims=f"{SEIS_OUT}/claims.parquet",
        agreement=f"{SEIS_OUT}/pseudosection_agreement.json",
    log:
        f"{LOGS}/seismic/claims_seismic.log",
    benchmark:
        f"{BENCH}/seismic/claims_seismic.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("seismic/claims.py"),
        data="synthetic" if SEIS_SYNTH else "real",
        units=lambda wildcards, input: f"--units {input.units[0]}" if input.units else "",
    shell:
        "{params.run} --methods {input.methods} --methods-timing {input.methods_timing}"
        " --layers {input.layers} --sparse {input.sparse}"
        " --image {input.image} --classes {input.classes} {params.units} --data {params.data}"
        " --agreement {output.agreement} --out {output.claims} > {log} 2>&1"


CHAPTER_TARGETS["seismic"] = [
    f"{SEIS_OUT}/claims.parquet",
    f"{SEIS_OUT}/summary.json",
    f"{SEIS_OUT}/peaks.parquet",
    f"{SEIS_OUT}/peak_methods.parquet",
    f"{SEIS_OUT}/peak_methods.html",
    f"{SEIS_OUT}/classes.npy",
    f"{SEIS_OUT}/boundaries.npy",
    f"{SEIS_FIG}/fig_3_2_local_spectrum.png",
    f"{SEIS_FIG}/fig_3_3_subtraction.png",
    f"{SEIS_FIG}/fig_peak_methods.png",
    f"{SEIS_FIG}/fig_pseudosection.png",
    f"{SEIS_FIG}/fig_layers.png",
    f"{SEIS_FIG}/fig_sparse.png",
]


rule seismic:
    """Chapter 3 target: every output of the seismic chapter."""
    input:
        chapter_targets("seismic"),
    localrule: True


rule explorer_seismic:
    """Issue 17: self-contained local-spectrum explorer (cube decimated to seismic.explorer.max_mb)."""
    input:
        image=f"{SEIS_OUT}/image.npy",
        meta=f"{SEIS_OUT}/image.json",
        classes=f"{SEIS_OUT}/classes.npy",
        peaks=f"{SEIS_OUT}/peaks.parquet",
        cube=f"{SEIS_OUT}/cube/cube.json",
        amps=expand(f"{SEIS_OUT}/cube/tile_{{tile}}.npy", tile=SEIS_TILES),
    output:
        html=report(
            f"{SEIS_OUT}/explorer.html",
            caption="../report/seismic/explorer.rst",
            category=SEIS_CAT,
            subcategory="Interactive",
            labels={"name": "Local-spectrum explorer"},
        ),
    log:
        f"{LOGS}/seismic/explorer_seismic.log",
    benchmark:
        f"{BENCH}/seismic/explorer_seismic.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("seismic/explorer.py"),
        cfg=as_json(SEIS["explorer"]),
    shell:
        "{params.run} --params {params.cfg:q} --image {input.image} --meta {input.meta}"
        " --classes {input.classes} --peaks {input.peaks} --cube {input.cube}"
        " --out {output.html} > {log} 2>&1"


CHAPTER_TARGETS["seismic"].append(f"{SEIS_OUT}/explorer.html")


# Issue 16: section 3.2's SNR goal (denoising from local spectra) and the transforms of sections
# 3.5-3.6 (band-limited voices, DOST, Gabor, oriented Morlet), scored on planted truth.


rule denoise_seismic:
    """SNR gains of the S-transform denoisers vs f-k and wavelet baselines; the section's removed noise."""
    input:
        image=rules.prepare_seismic.output.image,
        meta=rules.prepare_seismic.output.meta,
    output:
        table=f"{SEIS_OUT}/denoise.parquet",
        stats=f"{SEIS_OUT}/denoise.json",
        fig=figure("seismic", "fig_denoise"),
    log:
        log_path("seismic", "denoise_seismic"),
    benchmark:
        bench_path("seismic", "denoise_seismic")
    resources:
        mem_mb=1500,
    params:
        run=step("seismic/denoise.py"),
        cfg=as_json(
            {
                **SEIS["denoise"],
                "gamma": SEIS["transform"]["gamma"],
                "voices": {k: SEIS["transform"][k] for k in ("ky_max", "n_ky", "kx_max", "n_kx")},
            }
        ),
    shell:
        "{params.run} --params {params.cfg:q} > {log} 2>&1"


rule transform_comparison_seismic:
    """S-transform, band-limited voices, DOST, Gabor and Morlet: peaks, layer F1, cost, agreement."""
    input:
        image=rules.simulate_seismic.output.image,
        boundaries=rules.simulate_seismic.output.boundaries,
    output:
        table=f"{SEIS_OUT}/transform_comparison.parquet",
        fig=figure("seismic", "fig_transform_comparison"),
    log:
        log_path("seismic", "transform_comparison_seismic"),
    benchmark:
        bench_path("seismic", "transform_comparison_seismic")
    resources:
        mem_mb=2000,
    params:
        run=step("seismic/transform_comparison.py"),
        cfg=as_json(
            {
                **SEIS["transforms"],
                "gamma": SEIS["transform"]["gamma"],
                "n_sd": SEIS["sparse"]["n_sd"],
                "n_peaks": SEIS["peaks"]["n_peaks"],
                "voices": {k: SEIS["transform"][k] for k in ("ky_max", "n_ky", "kx_max", "n_kx")},
                "layers": {
                    k: SEIS["layers"][k] for k in ("half_window", "lateral", "alpha", "tolerance")
                },
            }
        ),
    shell:
        "{params.run} --params {params.cfg:q} > {log} 2>&1"


CHAPTER_TARGETS["seismic"] += [
    f"{SEIS_OUT}/denoise.parquet",
    f"{SEIS_OUT}/transform_comparison.parquet",
    f"{SEIS_FIG}/fig_denoise.png",
    f"{SEIS_FIG}/fig_transform_comparison.png",
]
