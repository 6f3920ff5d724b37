# Chapter 2, footwear testing robot (AFTS): elastic-block conditioning (2.4), Stewart platform
# paths (2.3), force control (2.2, 2.5).  All inputs are models run in the pipeline; the movement
# path is the seeded generator's unless footwear.path_file names a file.

FW = config["footwear"]
FW_OUT = f"{RESULTS}/footwear"
FW_DATA = "real" if FW["path_file"] else "synthetic"
# the movement path: the user's file if given, else the generator's output
FW_PATH = FW["path_file"] or f"{FW_OUT}/human_path.parquet"


rule simulate_footwear:
    """Seeded synthetic heel-toe contact path (the 'human subject'), truth beside it."""
    output:
        table=f"{FW_OUT}/human_path.parquet",
        truth=f"{FW_OUT}/human_path_truth.json",
    log:
        log_path("footwear", "simulate_footwear"),
    benchmark:
        bench_path("footwear", "simulate_footwear")
    resources:
        mem_mb=300,
    params:
        run=step("footwear/simulate.py"),
        files=files(),
        cfg=as_json(FW["simulate"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule elastic_block_footwear:
    """Section 2.4: A and cond(A) by FD and FE, grid study, readings, B-bar as nu -> 0.5."""
    output:
        json=f"{FW_OUT}/elastic_block.json",
        timing=f"{FW_OUT}/elastic_block_timing.json",
    log:
        log_path("footwear", "elastic_block_footwear"),
    benchmark:
        bench_path("footwear", "elastic_block_footwear")
    resources:
        mem_mb=2500,
    params:
        run=step("footwear/elastic_block.py"),
        files=files(),
        cfg=as_json(FW["elastic"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule cond_sweep_footwear:
    """cond(A) against Poisson's ratio of the shoe (FD)."""
    output:
        table=f"{FW_OUT}/cond_sweep.parquet",
    log:
        log_path("footwear", "cond_sweep_footwear"),
    benchmark:
        bench_path("footwear", "cond_sweep_footwear")
    resources:
        mem_mb=500,
    params:
        run=step("footwear/cond_sweep.py"),
        files=files(),
        cfg=as_json(FW["sweep"]),
        elastic=as_json(FW["elastic"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --elastic {params.elastic:q} > {log} 2>&1"


rule stewart_paths_footwear:
    """Section 2.3: the path through waypoints from three platform origins (Figures 2.2, 2.3)."""
    input:
        path=FW_PATH,
    output:
        table=f"{FW_OUT}/stewart_paths.parquet",
        json=f"{FW_OUT}/stewart.json",
    log:
        log_path("footwear", "stewart_paths_footwear"),
    benchmark:
        bench_path("footwear", "stewart_paths_footwear")
    resources:
        mem_mb=500,
    params:
        run=reading([FW_PATH], step("footwear/stewart_paths.py")),
        files=files(),
        cfg=as_json(FW["stewart"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule force_control_footwear:
    """Sections 2.2, 2.5: slip, Jacobian (2.1), closed-loop control, path optimisation."""
    input:
        path=FW_PATH,
        elastic=rules.elastic_block_footwear.output.json,
    output:
        table=f"{FW_OUT}/force_control.parquet",
        json=f"{FW_OUT}/force_control.json",
    log:
        log_path("footwear", "force_control_footwear"),
    benchmark:
        bench_path("footwear", "force_control_footwear")
    resources:
        mem_mb=500,
    params:
        run=reading([FW_PATH], step("footwear/force_control.py")),
        files=files(),
        cfg=as_json(FW["force"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule figures_footwear:
    """Figures 2.2-2.7, the section 2.4 checks and sweep, force control, the verdict table."""
    input:
        path=FW_PATH,
        elastic=rules.elastic_block_footwear.output.json,
        sweep=rules.cond_sweep_footwear.output.table,
        stewart=rules.stewart_paths_footwear.output.table,
        stewart_json=rules.stewart_paths_footwear.output.json,
        force=rules.force_control_footwear.output.table,
        force_json=rules.force_control_footwear.output.json,
    output:
        fig_2_2=figure("footwear", "fig_2_2"),
        fig_2_3=figure("footwear", "fig_2_3"),
        fig_2_4=figure("footwear", "fig_2_4"),
        fig_2_5=figure("footwear", "fig_2_5"),
        fig_2_6_2_7=figure("footwear", "fig_2_6_2_7"),
        fig_2_4_convergence=figure("footwear", "fig_2_4_convergence"),
        fig_2_4_cond_sweep=figure("footwear", "fig_2_4_cond_sweep"),
        fig_2_2_force_control=figure("footwear", "fig_2_2_force_control"),
        fig_2_verdict=figure("footwear", "fig_2_verdict", ext="html"),
        svg=vector_figures(
            "footwear",
            [
                "fig_2_2",
                "fig_2_3",
                "fig_2_4",
                "fig_2_5",
                "fig_2_6_2_7",
                "fig_2_4_convergence",
                "fig_2_4_cond_sweep",
                "fig_2_2_force_control",
            ],
        ),
    log:
        log_path("footwear", "figures_footwear"),
    benchmark:
        bench_path("footwear", "figures_footwear")
    resources:
        mem_mb=800,
    params:
        run=reading([FW_PATH], step("footwear/figures.py")),
        files=files(skip=("svg",)),
        cfg=as_json({"data": FW_DATA}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule summary_footwear:
    """results/footwear/summary.json: headline numbers beside the chapter's, with provenance."""
    input:
        path=FW_PATH,
        elastic=rules.elastic_block_footwear.output.json,
        sweep=rules.cond_sweep_footwear.output.table,
        stewart=rules.stewart_paths_footwear.output.json,
        force=rules.force_control_footwear.output.json,
    output:
        summary=f"{FW_OUT}/summary.json",
    log:
        log_path("footwear", "summary_footwear"),
    benchmark:
        bench_path("footwear", "summary_footwear")
    resources:
        mem_mb=300,
    params:
        run=reading([FW_PATH], step("footwear/summary.py")),
        files=files(),
        cfg=as_json(FW),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule claims_footwear:
    """Chapter 2's claims ledger; the Gauss-Seidel reading of the printed A and cond(A)."""
    input:
        elastic=rules.elastic_block_footwear.output.json,
        stewart=rules.stewart_paths_footwear.output.json,
        force=rules.force_control_footwear.output.json,
        force_table=rules.force_control_footwear.output.table,
    output:
        claims=f"{FW_OUT}/claims.parquet",
        gauss_seidel=f"{FW_OUT}/gauss_seidel_readings.parquet",
    log:
        log_path("footwear", "claims_footwear"),
    benchmark:
        bench_path("footwear", "claims_footwear")
    resources:
        mem_mb=1000,
    params:
        run=step("footwear/claims.py"),
        files=files(),
        data=FW_DATA,
    shell:
        "{params.run} {params.files} --data {params.data} > {log} 2>&1"


CHAPTER_TARGETS["footwear"] = [
    rules.claims_footwear.output.claims,
    rules.summary_footwear.output.summary,
    rules.elastic_block_footwear.output.json,
    rules.stewart_paths_footwear.output.table,
    rules.force_control_footwear.output.table,
    *rules.figures_footwear.output,
]


rule footwear:
    """Chapter 2 target: every output of the footwear chapter."""
    input:
        chapter_targets("footwear"),
    localrule: True
