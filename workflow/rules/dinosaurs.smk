# Chapter 1: mechanics and dynamics of the tails of dinosaurs (proceedings sections 1.2-1.5).

DINO = f"{RESULTS}/dinosaurs"
DINO_CFG = config["dinosaurs"]
DINO_SYNTHETIC = DINO_CFG["measurements"] is None
DINO_INPUT = f"{DINO}/measurements.parquet" if DINO_SYNTHETIC else DINO_CFG["measurements"]
DINO_CAT = "1 Dinosaur tails"


rule simulate_dinosaurs:
    """Seeded allometric generator (planted exponents of (1.2)); truth beside the table."""
    output:
        table=f"{DINO}/measurements.parquet",
        truth=f"{DINO}/measurements_truth.json",
    log:
        f"{LOGS}/dinosaurs/simulate_dinosaurs.log",
    benchmark:
        f"{BENCH}/dinosaurs/simulate_dinosaurs.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("dinosaurs/simulate.py"),
        cfg=as_json(DINO_CFG["simulate"]),
    shell:
        "{params.run} --params {params.cfg:q} --out {output.table} --truth {output.truth}"
        " > {log} 2>&1"


rule validate_dinosaurs:
    """Validate the measurement table; optionally drop and log its bad rows."""
    input:
        table=DINO_INPUT,
    output:
        table=f"{DINO}/measurements_valid.parquet",
        dropped=f"{DINO}/dropped_rows.parquet",
    log:
        f"{LOGS}/dinosaurs/validate_dinosaurs.log",
    benchmark:
        f"{BENCH}/dinosaurs/validate_dinosaurs.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=reading([DINO_INPUT], legacy_step("dinosaurs/validate.py")),
        cfg=as_json({"drop_bad_rows": DINO_CFG["drop_bad_rows"]}),
    shell:
        "{params.run} --params {params.cfg:q} --input {input.table:q} --out {output.table}"
        " --dropped {output.dropped} > {log} 2>&1"


rule scaling_dinosaurs:
    """Figure 1.4 lines (OLS, SMA), invariant (1.1), exponents (1.2), tests, verbal claims."""
    input:
        table=rules.validate_dinosaurs.output.table,
    output:
        scaling=f"{DINO}/scaling.parquet",
        tests=f"{DINO}/tests.parquet",
        invariants=f"{DINO}/invariants.parquet",
        claims=f"{DINO}/verbal_claims.parquet",
    log:
        f"{LOGS}/dinosaurs/scaling_dinosaurs.log",
    benchmark:
        f"{BENCH}/dinosaurs/scaling_dinosaurs.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("dinosaurs/scaling.py"),
        cfg=as_json(DINO_CFG["scaling"]),
    shell:
        "{params.run} --params {params.cfg:q} --table {input.table}"
        " --scaling {output.scaling} --tests {output.tests}"
        " --invariants {output.invariants} --claims {output.claims} > {log} 2>&1"


rule tail_modes_dinosaurs:
    """Block model (1.11): modes per taxon vs leg pendulum, convergence, driven simulation."""
    input:
        table=rules.validate_dinosaurs.output.table,
    output:
        modes=f"{DINO}/tail_modes.parquet",
        shapes=f"{DINO}/mode_shapes.parquet",
        convergence=f"{DINO}/convergence.parquet",
        synchrony=f"{DINO}/synchrony.parquet",
        simulation=f"{DINO}/tail_simulation.parquet",
    log:
        f"{LOGS}/dinosaurs/tail_modes_dinosaurs.log",
    benchmark:
        f"{BENCH}/dinosaurs/tail_modes_dinosaurs.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("dinosaurs/tail_modes.py"),
        cfg=as_json(DINO_CFG["tail"]),
    shell:
        "{params.run} --params {params.cfg:q} --table {input.table} --modes {output.modes}"
        " --shapes {output.shapes} --convergence {output.convergence}"
        " --synchrony {output.synchrony} --simulation {output.simulation} > {log} 2>&1"


rule figures_dinosaurs:
    """Figures 1.4 and 1.5, mode shapes, frequency ratios and the driven tail."""
    input:
        table=rules.validate_dinosaurs.output.table,
        invariants=rules.scaling_dinosaurs.output.invariants,
        modes=rules.tail_modes_dinosaurs.output.modes,
        shapes=rules.tail_modes_dinosaurs.output.shapes,
        simulation=rules.tail_modes_dinosaurs.output.simulation,
    output:
        fig_1_4=report(
            f"{DINO}/figures/fig_1_4.png",
            caption="../report/dinosaurs/fig_1_4.rst",
            category=DINO_CAT,
        ),
        fig_1_5=report(
            f"{DINO}/figures/fig_1_5.png",
            caption="../report/dinosaurs/fig_1_5.rst",
            category=DINO_CAT,
        ),
        modes=report(
            f"{DINO}/figures/fig_tail_modes.png",
            caption="../report/dinosaurs/fig_tail_modes.rst",
            category=DINO_CAT,
        ),
        ratio=report(
            f"{DINO}/figures/fig_frequency_ratio.png",
            caption="../report/dinosaurs/fig_frequency_ratio.rst",
            category=DINO_CAT,
        ),
        sim=report(
            f"{DINO}/figures/fig_tail_simulation.png",
            caption="../report/dinosaurs/fig_tail_simulation.rst",
            category=DINO_CAT,
        ),
    log:
        f"{LOGS}/dinosaurs/figures_dinosaurs.log",
    benchmark:
        f"{BENCH}/dinosaurs/figures_dinosaurs.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("dinosaurs/figures.py"),
        cfg=as_json({"synthetic": DINO_SYNTHETIC, "alpha": DINO_CFG["scaling"]["alpha"]}),
        outdir=lambda wildcards, output: os.path.dirname(output.fig_1_4),
    shell:
        "{params.run} --params {params.cfg:q} --table {input.table}"
        " --invariants {input.invariants} --modes {input.modes} --shapes {input.shapes}"
        " --simulation {input.simulation} --outdir {params.outdir} > {log} 2>&1"


if DINO_CFG["limbs"] is not None:

    rule limb_scaling_dinosaurs:
        """Real limb data: body mass on femoral circumference per gait (OLS/SMA, tests)."""
        input:
            limbs=DINO_CFG["limbs"],
        output:
            fits=f"{DINO}/limb_scaling.parquet",
            tests=f"{DINO}/limb_tests.parquet",
            headline=f"{DINO}/limbs.json",
            figure=report(
                f"{DINO}/figures/fig_limb_scaling.png",
                caption="../report/dinosaurs/fig_limb_scaling.rst",
                category=DINO_CAT,
            ),
        log:
            f"{LOGS}/dinosaurs/limb_scaling_dinosaurs.log",
        benchmark:
            f"{BENCH}/dinosaurs/limb_scaling_dinosaurs.tsv"
        resources:
            mem_mb=500,
        params:
            run=legacy_step("dinosaurs/limb_scaling.py"),
            cfg=as_json(DINO_CFG["scaling"]),
        shell:
            "{params.run} --params {params.cfg:q} --limbs {input.limbs:q} --fits {output.fits}"
            " --tests {output.tests} --headline {output.headline} --figure {output.figure}"
            " > {log} 2>&1"


rule summary_dinosaurs:
    """results/dinosaurs/summary.json with provenance."""
    input:
        measurements=DINO_INPUT,
        scaling=rules.scaling_dinosaurs.output.scaling,
        tests=rules.scaling_dinosaurs.output.tests,
        claims=rules.scaling_dinosaurs.output.claims,
        synchrony=rules.tail_modes_dinosaurs.output.synchrony,
        convergence=rules.tail_modes_dinosaurs.output.convergence,
        truth=[f"{DINO}/measurements_truth.json"] if DINO_SYNTHETIC else [],
        limbs=[f"{DINO}/limbs.json", DINO_CFG["limbs"]] if DINO_CFG["limbs"] else [],
    output:
        summary=f"{DINO}/summary.json",
    log:
        f"{LOGS}/dinosaurs/summary_dinosaurs.log",
    benchmark:
        f"{BENCH}/dinosaurs/summary_dinosaurs.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=reading([DINO_INPUT], legacy_step("dinosaurs/summary.py")),
        cfg=as_json(DINO_CFG),
        truth=lambda wildcards, input: f"--truth {input.truth[0]}" if input.truth else "",
        limbs=lambda wildcards, input: (
            f"--limbs {input.limbs[0]} --limbs-input {input.limbs[1]}" if input.limbs else ""
        ),
    shell:
        "{params.run} --params {params.cfg:q} --scaling {input.scaling} --tests {input.tests}"
        " --claims {input.claims} --synchrony {input.synchrony}"
        " --convergence {input.convergence} {params.truth} {params.limbs}"
        " --inputs {input.measurements:q}"
        " --out {output.summary} > {log} 2>&1"


rule claims_dinosaurs:
    """Chapter 1's claims ledger from its outputs, with the hip-stiffness / bone-column sweep."""
    input:
        table=rules.validate_dinosaurs.output.table,
        verbal=rules.scaling_dinosaurs.output.claims,
        tests=rules.scaling_dinosaurs.output.tests,
        scaling=rules.scaling_dinosaurs.output.scaling,
        invariants=rules.scaling_dinosaurs.output.invariants,
        synchrony=rules.tail_modes_dinosaurs.output.synchrony,
        convergence=rules.tail_modes_dinosaurs.output.convergence,
    output:
        claims=f"{DINO}/claims.parquet",
        sweep=f"{DINO}/synchrony_sweep.parquet",
    log:
        f"{LOGS}/dinosaurs/claims_dinosaurs.log",
    benchmark:
        f"{BENCH}/dinosaurs/claims_dinosaurs.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("dinosaurs/claims.py"),
        cfg=as_json({"tail": DINO_CFG["tail"], "alpha": DINO_CFG["scaling"]["alpha"]}),
        data="synthetic" if DINO_SYNTHETIC else "real",
    shell:
        "{params.run} --params {params.cfg:q} --table {input.table} --verbal {input.verbal}"
        " --tests {input.tests} --scaling {input.scaling} --invariants {input.invariants}"
        " --synchrony {input.synchrony} --convergence {input.convergence}"
        " --data {params.data} --sweep {output.sweep} --out {output.claims} > {log} 2>&1"


CHAPTER_TARGETS["dinosaurs"] = [
    rules.claims_dinosaurs.output.claims,
    rules.summary_dinosaurs.output.summary,
    *rules.figures_dinosaurs.output,
    rules.scaling_dinosaurs.output.scaling,
    rules.scaling_dinosaurs.output.tests,
    rules.tail_modes_dinosaurs.output.modes,
]
if DINO_CFG["limbs"] is not None:
    CHAPTER_TARGETS["dinosaurs"] += [*rules.limb_scaling_dinosaurs.output]


rule dinosaurs:
    """All of chapter 1."""
    input:
        chapter_targets("dinosaurs"),
    localrule: True
