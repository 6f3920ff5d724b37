# Chapter 2, footwear testing robot (AFTS): elastic-block conditioning (2.4), Stewart platform
# paths (2.3), force control (2.2, 2.5).  All inputs are models run in the pipeline; the movement
# path is the seeded generator's unless footwear.path_file names a file.

FW = config["footwear"]
FW_OUT = f"{RESULTS}/footwear"
FW_FIG = f"{FW_OUT}/figures"
FW_CAT = "2 Footwear robot"
# the movement path: the user's file if given, else the generator's output
FW_PATH = FW["path_file"] or f"{FW_OUT}/human_path.parquet"


rule simulate_footwear_path:
    output:
        table=f"{FW_OUT}/human_path.parquet",
        truth=f"{FW_OUT}/human_path_truth.json",
    log:
        f"{LOGS}/footwear/simulate_footwear_path.log",
    benchmark:
        f"{BENCH}/footwear/simulate_footwear_path.tsv"
    threads: 1
    resources:
        mem_mb=300,
    params:
        run=legacy_step("footwear/simulate_path.py"),
        cfg=as_json(FW["path"]),
    shell:
        "{params.run} --params {params.cfg:q} --out {output.table} --truth {output.truth}"
        " > {log} 2>&1"


rule footwear_elastic_block:
    output:
        json=f"{FW_OUT}/elastic_block.json",
    log:
        f"{LOGS}/footwear/footwear_elastic_block.log",
    benchmark:
        f"{BENCH}/footwear/footwear_elastic_block.tsv"
    threads: 1
    resources:
        mem_mb=2500,
    params:
        run=legacy_step("footwear/elastic_block.py"),
        cfg=as_json(FW["elastic"]),
    shell:
        "{params.run} --params {params.cfg:q} --out {output.json} > {log} 2>&1"


rule footwear_cond_sweep:
    output:
        table=f"{FW_OUT}/cond_sweep.parquet",
    log:
        f"{LOGS}/footwear/footwear_cond_sweep.log",
    benchmark:
        f"{BENCH}/footwear/footwear_cond_sweep.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("footwear/cond_sweep.py"),
        cfg=as_json(FW["sweep"]),
        elastic=as_json(FW["elastic"]),
    shell:
        "{params.run} --params {params.cfg:q} --elastic {params.elastic:q}"
        " --out {output.table} > {log} 2>&1"


rule footwear_stewart:
    input:
        path=FW_PATH,
    output:
        table=f"{FW_OUT}/stewart_paths.parquet",
        json=f"{FW_OUT}/stewart.json",
    log:
        f"{LOGS}/footwear/footwear_stewart.log",
    benchmark:
        f"{BENCH}/footwear/footwear_stewart.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=reading([FW_PATH], legacy_step("footwear/stewart_paths.py")),
        cfg=as_json(FW["stewart"]),
    shell:
        "{params.run} --params {params.cfg:q} --path {input.path:q} --out {output.table}"
        " --json {output.json} > {log} 2>&1"


rule footwear_force_control:
    input:
        path=FW_PATH,
    output:
        table=f"{FW_OUT}/force_control.parquet",
        json=f"{FW_OUT}/force_control.json",
    log:
        f"{LOGS}/footwear/footwear_force_control.log",
    benchmark:
        f"{BENCH}/footwear/footwear_force_control.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=reading([FW_PATH], legacy_step("footwear/force_control.py")),
        cfg=as_json(FW["force"]),
        elastic=as_json(FW["elastic"]),
    shell:
        "{params.run} --params {params.cfg:q} --path {input.path:q}"
        " --elastic {params.elastic:q} --out {output.table} --json {output.json} > {log} 2>&1"


FW_FIGURES = {
    "fig_2_2": "2.2 platform origins",
    "fig_2_3": "2.3 platform path, kinks and origins",
    "fig_2_4": "2.4 elastic block, three bottom cases",
    "fig_2_5": "2.5 forces barely follow the bottom conditions",
    "fig_2_6_2_7": "2.6/2.7 spline parametrisation of the path",
    "fig_2_4_convergence": "2.4 grid convergence and FE check",
    "fig_2_4_cond_sweep": "2.4 conditioning against Poisson's ratio",
    "fig_2_2_force_control": "2.2/2.5 force control on the simulated robot",
    "fig_2_verdict": "what reproduced and what did not",
}


rule footwear_figures:
    input:
        path=FW_PATH,
        elastic=f"{FW_OUT}/elastic_block.json",
        sweep=f"{FW_OUT}/cond_sweep.parquet",
        stewart=f"{FW_OUT}/stewart_paths.parquet",
        stewart_json=f"{FW_OUT}/stewart.json",
        force=f"{FW_OUT}/force_control.parquet",
        force_json=f"{FW_OUT}/force_control.json",
    output:
        **{
            k: report(
                f"{FW_FIG}/{k}.png",
                caption=f"../report/footwear/{k}.rst",
                category=FW_CAT,
                labels={"figure": v},
            )
            for k, v in FW_FIGURES.items()
        },
    log:
        f"{LOGS}/footwear/footwear_figures.log",
    benchmark:
        f"{BENCH}/footwear/footwear_figures.tsv"
    threads: 1
    resources:
        mem_mb=800,
    params:
        run=reading([FW_PATH], legacy_step("footwear/figures.py")),
        knots=as_json(FW["force"]["knots"]),
        synthetic=FW["path_file"] is None,
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
    shell:
        "{params.run} --path {input.path:q} --elastic {input.elastic} --sweep {input.sweep}"
        " --stewart {input.stewart} --stewart-json {input.stewart_json}"
        " --force {input.force} --force-json {input.force_json} --knots {params.knots:q}"
        " --synthetic {params.synthetic} --outdir {params.outdir} > {log} 2>&1"


rule footwear_summary:
    input:
        path=FW_PATH,
        elastic=f"{FW_OUT}/elastic_block.json",
        sweep=f"{FW_OUT}/cond_sweep.parquet",
        stewart_json=f"{FW_OUT}/stewart.json",
        force_json=f"{FW_OUT}/force_control.json",
    output:
        json=f"{FW_OUT}/summary.json",
    log:
        f"{LOGS}/footwear/footwear_summary.log",
    benchmark:
        f"{BENCH}/footwear/footwear_summary.tsv"
    threads: 1
    resources:
        mem_mb=300,
    params:
        run=reading([FW_PATH], legacy_step("footwear/summary.py")),
        cfg=as_json(FW),
    shell:
        "{params.run} --config {params.cfg:q} --path {input.path:q} --elastic {input.elastic}"
        " --sweep {input.sweep} --stewart {input.stewart_json} --force {input.force_json}"
        " --out {output.json} > {log} 2>&1"


rule claims_footwear:
    """Chapter 2's claims ledger; the Gauss-Seidel reading of the printed A and cond(A)."""
    input:
        elastic=f"{FW_OUT}/elastic_block.json",
        stewart=f"{FW_OUT}/stewart.json",
        force=f"{FW_OUT}/force_control.json",
        force_table=f"{FW_OUT}/force_control.parquet",
    output:
        claims=f"{FW_OUT}/claims.parquet",
        gauss_seidel=f"{FW_OUT}/gauss_seidel_readings.parquet",
    log:
        f"{LOGS}/footwear/claims_footwear.log",
    benchmark:
        f"{BENCH}/footwear/claims_footwear.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("footwear/claims.py"),
        data="real" if FW["path_file"] else "synthetic",
    shell:
        "{params.run} --elastic {input.elastic} --stewart {input.stewart} --force {input.force}"
        " --force-table {input.force_table} --data {params.data}"
        " --gauss-seidel {output.gauss_seidel} --out {output.claims} > {log} 2>&1"


CHAPTER_TARGETS["footwear"] = [
    f"{FW_OUT}/claims.parquet",
    f"{FW_OUT}/summary.json",
    f"{FW_OUT}/elastic_block.json",
    f"{FW_OUT}/stewart_paths.parquet",
    f"{FW_OUT}/force_control.parquet",
    *[f"{FW_FIG}/{k}.png" for k in FW_FIGURES],
]


rule footwear:
    """Chapter 2 target: every output of the footwear chapter."""
    input:
        chapter_targets("footwear"),
    localrule: True
