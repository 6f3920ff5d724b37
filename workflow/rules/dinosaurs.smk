# Chapter 1: mechanics and dynamics of the tails of dinosaurs (proceedings sections 1.2-1.5).

DINO = f"{RESULTS}/dinosaurs"
DINO_CFG = config["dinosaurs"]
DINO_SYNTHETIC = DINO_CFG["measurements"] is None
DINO_INPUT = f"{DINO}/measurements.parquet" if DINO_SYNTHETIC else DINO_CFG["measurements"]
DINO_DATA = "synthetic" if DINO_SYNTHETIC else "real"
DINO_LIMBS = DINO_CFG["limbs"]


rule simulate_dinosaurs:
    """Seeded allometric measurements with known exponents (Figure 1.4's data, synthetic)."""
    output:
        table=f"{DINO}/measurements.parquet",
        truth=f"{DINO}/measurements_truth.json",
    log:
        log_path("dinosaurs", "simulate_dinosaurs"),
    benchmark:
        bench_path("dinosaurs", "simulate_dinosaurs")
    resources:
        mem_mb=500,
    params:
        run=step("dinosaurs/simulate.py"),
        files=files(),
        cfg=as_json(DINO_CFG["simulate"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule validate_dinosaurs:
    """Validate the measurement table; optionally drop and log its bad rows."""
    input:
        measurements=DINO_INPUT,
    output:
        valid=f"{DINO}/measurements_valid.parquet",
        dropped=f"{DINO}/dropped_rows.parquet",
    log:
        log_path("dinosaurs", "validate_dinosaurs"),
    benchmark:
        bench_path("dinosaurs", "validate_dinosaurs")
    resources:
        mem_mb=500,
    params:
        run=reading([DINO_INPUT], step("dinosaurs/validate.py")),
        files=files(),
        cfg=as_json({"drop_bad_rows": DINO_CFG["drop_bad_rows"]}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule scaling_dinosaurs:
    """Figure 1.4 lines (OLS, SMA), invariant (1.1), exponents (1.2), tests, verbal claims."""
    input:
        measurements=rules.validate_dinosaurs.output.valid,
    output:
        scaling=f"{DINO}/scaling.parquet",
        tests=f"{DINO}/tests.parquet",
        invariants=f"{DINO}/invariants.parquet",
        verbal=f"{DINO}/verbal_claims.parquet",
        bands=f"{DINO}/line_bands.parquet",
    log:
        log_path("dinosaurs", "scaling_dinosaurs"),
    benchmark:
        bench_path("dinosaurs", "scaling_dinosaurs")
    resources:
        mem_mb=1000,
    params:
        run=step("dinosaurs/scaling.py"),
        files=files(),
        cfg=as_json(DINO_CFG["scaling"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule tail_modes_dinosaurs:
    """Block model (1.11): modes per taxon vs leg pendulum, convergence, driven simulation."""
    input:
        measurements=rules.validate_dinosaurs.output.valid,
    output:
        modes=f"{DINO}/tail_modes.parquet",
        shapes=f"{DINO}/mode_shapes.parquet",
        convergence=f"{DINO}/convergence.parquet",
        synchrony=f"{DINO}/synchrony.parquet",
        simulation=f"{DINO}/tail_simulation.parquet",
    log:
        log_path("dinosaurs", "tail_modes_dinosaurs"),
    benchmark:
        bench_path("dinosaurs", "tail_modes_dinosaurs")
    resources:
        mem_mb=1000,
    params:
        run=step("dinosaurs/tail_modes.py"),
        files=files(),
        cfg=as_json(DINO_CFG["tail"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


if DINO_LIMBS is not None:

    rule limb_scaling_dinosaurs:
        """Real limb data: body mass on femoral circumference per gait (OLS/SMA, tests)."""
        input:
            limbs=DINO_LIMBS,
        output:
            fits=f"{DINO}/limb_scaling.parquet",
            tests=f"{DINO}/limb_tests.parquet",
            headline=f"{DINO}/limbs.json",
        log:
            log_path("dinosaurs", "limb_scaling_dinosaurs"),
        benchmark:
            bench_path("dinosaurs", "limb_scaling_dinosaurs")
        resources:
            mem_mb=500,
        params:
            run=step("dinosaurs/limb_scaling.py"),
            files=files(),
            cfg=as_json(DINO_CFG["scaling"]),
        shell:
            "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule figures_dinosaurs:
    """Figures 1.4 and 1.5, mode shapes, frequency ratios, the driven tail, the limb data."""
    input:
        measurements=rules.validate_dinosaurs.output.valid,
        scaling=rules.scaling_dinosaurs.output.scaling,
        bands=rules.scaling_dinosaurs.output.bands,
        invariants=rules.scaling_dinosaurs.output.invariants,
        modes=rules.tail_modes_dinosaurs.output.modes,
        shapes=rules.tail_modes_dinosaurs.output.shapes,
        simulation=rules.tail_modes_dinosaurs.output.simulation,
        limbs=[DINO_LIMBS] if DINO_LIMBS else [],
        limb_fits=[f"{DINO}/limb_scaling.parquet"] if DINO_LIMBS else [],
    output:
        **({"fig_limb_scaling": figure("dinosaurs", "fig_limb_scaling")} if DINO_LIMBS else {}),
        fig_1_4=figure("dinosaurs", "fig_1_4"),
        fig_1_5=figure("dinosaurs", "fig_1_5"),
        fig_tail_modes=figure("dinosaurs", "fig_tail_modes"),
        fig_frequency_ratio=figure("dinosaurs", "fig_frequency_ratio"),
        fig_tail_simulation=figure("dinosaurs", "fig_tail_simulation"),
        svg=vector_figures(
            "dinosaurs",
            [
                *(["fig_limb_scaling"] if DINO_LIMBS else []),
                "fig_1_4",
                "fig_1_5",
                "fig_tail_modes",
                "fig_frequency_ratio",
                "fig_tail_simulation",
            ],
        ),
    log:
        log_path("dinosaurs", "figures_dinosaurs"),
    benchmark:
        bench_path("dinosaurs", "figures_dinosaurs")
    resources:
        mem_mb=1000,
    params:
        run=reading([DINO_LIMBS], step("dinosaurs/figures.py")),
        files=files(skip=("svg",)),
        cfg=as_json({"data": DINO_DATA}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule summary_dinosaurs:
    """results/dinosaurs/summary.json with provenance."""
    input:
        inputs=DINO_INPUT,
        scaling=rules.scaling_dinosaurs.output.scaling,
        tests=rules.scaling_dinosaurs.output.tests,
        verbal=rules.scaling_dinosaurs.output.verbal,
        synchrony=rules.tail_modes_dinosaurs.output.synchrony,
        convergence=rules.tail_modes_dinosaurs.output.convergence,
        truth=[rules.simulate_dinosaurs.output.truth] if DINO_SYNTHETIC else [],
        limbs=[f"{DINO}/limbs.json"] if DINO_LIMBS else [],
        limbs_input=[DINO_LIMBS] if DINO_LIMBS else [],
    output:
        summary=f"{DINO}/summary.json",
    log:
        log_path("dinosaurs", "summary_dinosaurs"),
    benchmark:
        bench_path("dinosaurs", "summary_dinosaurs")
    resources:
        mem_mb=500,
    params:
        run=reading([DINO_INPUT, DINO_LIMBS], step("dinosaurs/summary.py")),
        files=files(),
        cfg=as_json(DINO_CFG),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule claims_dinosaurs:
    """Chapter 1's claims ledger from its outputs, with the hip-stiffness / bone-column sweep."""
    input:
        measurements=rules.validate_dinosaurs.output.valid,
        verbal=rules.scaling_dinosaurs.output.verbal,
        tests=rules.scaling_dinosaurs.output.tests,
        scaling=rules.scaling_dinosaurs.output.scaling,
        invariants=rules.scaling_dinosaurs.output.invariants,
        synchrony=rules.tail_modes_dinosaurs.output.synchrony,
        convergence=rules.tail_modes_dinosaurs.output.convergence,
        shapes=rules.tail_modes_dinosaurs.output.shapes,
        simulation=rules.tail_modes_dinosaurs.output.simulation,
    output:
        claims=f"{DINO}/claims.parquet",
        sweep=f"{DINO}/synchrony_sweep.parquet",
    log:
        log_path("dinosaurs", "claims_dinosaurs"),
    benchmark:
        bench_path("dinosaurs", "claims_dinosaurs")
    resources:
        mem_mb=1000,
    params:
        run=step("dinosaurs/claims.py"),
        files=files(),
        cfg=as_json({"tail": DINO_CFG["tail"], "alpha": DINO_CFG["scaling"]["alpha"]}),
        data=DINO_DATA,
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --data {params.data} > {log} 2>&1"


CHAPTER_TARGETS["dinosaurs"] = [
    rules.claims_dinosaurs.output.claims,
    rules.summary_dinosaurs.output.summary,
    *rules.figures_dinosaurs.output,
    rules.scaling_dinosaurs.output.scaling,
    rules.scaling_dinosaurs.output.tests,
    rules.tail_modes_dinosaurs.output.modes,
]
if DINO_LIMBS is not None:
    CHAPTER_TARGETS["dinosaurs"] += [*rules.limb_scaling_dinosaurs.output]


rule dinosaurs:
    """All of chapter 1."""
    input:
        chapter_targets("dinosaurs"),
    localrule: True
