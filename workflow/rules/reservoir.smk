# Chapter 5, seismic prediction of reservoir parameters: attributes -> leave-one-well-out
# predictions of a well log by seven methods, each under nested and the chapter's tuning.

RES = config["reservoir"]
RES_DIR = f"{RESULTS}/reservoir"
RES_SYNTHETIC = RES["attributes"] is None
RES_METHODS = list(RES["methods"])
RES_RAW_FILE = None if RES["attributes"] is None else RES["attributes"]
# The local depth-layer estimator (5.6) needs each well's position.  A user's table without the
# coordinate columns (or the Poseidon file, which has none) skips it, with the reason in the
# console, the collect log and summary.json, instead of failing late in the estimator's job.
RES_SKIPPED = {}
if "local_layer" in RES_METHODS and RES_RAW_FILE is not None:
    from ipsw9.reservoir.data import coordinate_columns_missing  # noqa: E402

    _why = coordinate_columns_missing(RES_RAW_FILE, RES["input_format"], RES["coordinates"])
    if _why:
        RES_METHODS.remove("local_layer")
        RES_SKIPPED["local_layer"] = _why
        print(f"reservoir: local_layer skipped: {_why}", file=sys.stderr)
RES_INPUT_KEYS = [
    "input_format",
    "target",
    "well_column",
    "time_column",
    "features",
    "coordinates",
    "min_samples_per_well",
    "on_invalid",
    "poseidon",
]


RES_RAW = RES["attributes"] if not RES_SYNTHETIC else f"{RES_DIR}/simulated/attributes.parquet"


rule simulate_reservoir:
    output:
        table=f"{RES_DIR}/simulated/attributes.parquet",
        truth_table=f"{RES_DIR}/simulated/truth.parquet",
        truth=f"{RES_DIR}/simulated/truth.json",
    log:
        f"{LOGS}/reservoir/simulate_reservoir.log",
    benchmark:
        f"{BENCH}/reservoir/simulate_reservoir.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("reservoir/simulate.py"),
        cfg=as_json(RES["simulate"]),
    shell:
        "{params.run} --params {params.cfg:q} --out {output.table}"
        " --truth-table {output.truth_table} --truth {output.truth} > {log} 2>&1"


rule prepare_reservoir:
    input:
        table=RES_RAW,
    output:
        dataset=f"{RES_DIR}/dataset.parquet",
        meta=f"{RES_DIR}/dataset.json",
    log:
        f"{LOGS}/reservoir/prepare_reservoir.log",
    benchmark:
        f"{BENCH}/reservoir/prepare_reservoir.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=reading([RES_RAW], legacy_step("reservoir/prepare.py")),
        cfg=as_json({k: RES[k] for k in RES_INPUT_KEYS}),
        synthetic="--synthetic" if RES_SYNTHETIC else "",
    shell:
        "{params.run} --params {params.cfg:q} --input {input.table:q} --out {output.dataset}"
        " --meta {output.meta} {params.synthetic} > {log} 2>&1"


rule evaluate_reservoir:
    input:
        dataset=f"{RES_DIR}/dataset.parquet",
        meta=f"{RES_DIR}/dataset.json",
    output:
        predictions=f"{RES_DIR}/methods/{{method}}_predictions.parquet",
        scores=f"{RES_DIR}/methods/{{method}}_scores.parquet",
        chosen=f"{RES_DIR}/methods/{{method}}_chosen.json",
    log:
        f"{LOGS}/reservoir/evaluate_reservoir_{{method}}.log",
    benchmark:
        f"{BENCH}/reservoir/evaluate_reservoir_{{method}}.tsv"
    wildcard_constraints:
        method="mlr|grnn|rbfn|rbfn_exact|gam|spline|local_layer|stepwise",
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("reservoir/evaluate.py"),
        cfg=lambda wc: as_json({"tuning": RES["tuning"][wc.method], "criterion": RES["criterion"]}),
    shell:
        "{params.run} --params {params.cfg:q} --method {wildcards.method}"
        " --dataset {input.dataset} --meta {input.meta} --predictions {output.predictions}"
        " --scores {output.scores} --chosen {output.chosen} --threads {threads} > {log} 2>&1"


rule baselines_reservoir:
    """Leave-one-well-out of a least-squares line on each attribute alone (baseline:<name>)."""
    input:
        dataset=f"{RES_DIR}/dataset.parquet",
        meta=f"{RES_DIR}/dataset.json",
    output:
        predictions=f"{RES_DIR}/methods/baselines_predictions.parquet",
        scores=f"{RES_DIR}/methods/baselines_scores.parquet",
    log:
        f"{LOGS}/reservoir/baselines_reservoir.log",
    benchmark:
        f"{BENCH}/reservoir/baselines_reservoir.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("reservoir/baselines.py"),
    shell:
        "{params.run} --dataset {input.dataset} --meta {input.meta}"
        " --predictions {output.predictions} --scores {output.scores} > {log} 2>&1"


rule collect_reservoir:
    input:
        predictions=[
            *expand(f"{RES_DIR}/methods/{{m}}_predictions.parquet", m=RES_METHODS),
            rules.baselines_reservoir.output.predictions,
        ],
        scores=[
            *expand(f"{RES_DIR}/methods/{{m}}_scores.parquet", m=RES_METHODS),
            rules.baselines_reservoir.output.scores,
        ],
    output:
        predictions=f"{RES_DIR}/predictions.parquet",
        scores=f"{RES_DIR}/scores.parquet",
    log:
        f"{LOGS}/reservoir/collect_reservoir.log",
    benchmark:
        f"{BENCH}/reservoir/collect_reservoir.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("reservoir/collect.py"),
        skipped=as_json(RES_SKIPPED),
    shell:
        "{params.run} --predictions {input.predictions} --scores {input.scores}"
        " --skipped {params.skipped:q}"
        " --out-predictions {output.predictions} --out-scores {output.scores} > {log} 2>&1"


# Figures (name -> file stem); the stepwise and local ones only when those methods run.
RES_FIG_NAMES = {
    "scatter": "fig_5_9_attribute_scatter",
    "logs": "fig_5_5_best_worst_logs",
    "correlation": "fig_correlation_by_well",
}
if "stepwise" in RES_METHODS:
    RES_FIG_NAMES["curve"] = "fig_validation_curve"
if "local_layer" in RES_METHODS:
    RES_FIG_NAMES["plane"] = "fig_5_14_local_layer_plane"
    RES_FIG_NAMES["local_log"] = "fig_5_16_local_layer_log"
RES_FIG_OUT = {
    key: report(
        f"{RES_DIR}/figures/{stem}.png",
        caption=f"../report/reservoir/{stem}.rst",
        category="5 Reservoir prediction",
    )
    for key, stem in RES_FIG_NAMES.items()
}
RES_FIG_IN = {}
RES_FIG_ARGS = " --scatter {output.scatter} --logs {output.logs} --correlation {output.correlation}"
if "stepwise" in RES_METHODS:
    RES_FIG_IN["stepwise"] = f"{RES_DIR}/methods/stepwise_chosen.json"
    RES_FIG_ARGS += " --stepwise-chosen {input.stepwise} --curve {output.curve}"
if "local_layer" in RES_METHODS:
    RES_FIG_IN["local"] = f"{RES_DIR}/methods/local_layer_chosen.json"
    RES_FIG_ARGS += (
        " --local-chosen {input.local} --plane {output.plane} --local-log {output.local_log}"
    )


rule figures_reservoir:
    input:
        **RES_FIG_IN,
        dataset=f"{RES_DIR}/dataset.parquet",
        meta=f"{RES_DIR}/dataset.json",
        predictions=f"{RES_DIR}/predictions.parquet",
        scores=f"{RES_DIR}/scores.parquet",
    output:
        **RES_FIG_OUT,
    log:
        f"{LOGS}/reservoir/figures_reservoir.log",
    benchmark:
        f"{BENCH}/reservoir/figures_reservoir.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("reservoir/figures.py"),
        cfg=as_json({"tuning": {k: RES["tuning"][k] for k in ("stepwise", "local_layer")}}),
    shell:
        "{params.run} --params {params.cfg:q} --dataset {input.dataset} --meta {input.meta}"
        " --predictions {input.predictions} --scores {input.scores}"
        + RES_FIG_ARGS
        + " > {log} 2>&1"


rule summary_reservoir:
    input:
        scores=f"{RES_DIR}/scores.parquet",
        meta=f"{RES_DIR}/dataset.json",
        dataset=f"{RES_DIR}/dataset.parquet",
        chosen=expand(f"{RES_DIR}/methods/{{m}}_chosen.json", m=RES_METHODS),
        raw=RES_RAW,
        truth_table=[f"{RES_DIR}/simulated/truth.parquet"] if RES_SYNTHETIC else [],
    output:
        summary=f"{RES_DIR}/summary.json",
    log:
        f"{LOGS}/reservoir/summary_reservoir.log",
    benchmark:
        f"{BENCH}/reservoir/summary_reservoir.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=reading([RES_RAW], legacy_step("reservoir/summary.py")),
        cfg=as_json(RES),
        truth=(f"--truth-table {RES_DIR}/simulated/truth.parquet" if RES_SYNTHETIC else ""),
        skipped=as_json(RES_SKIPPED),
    shell:
        "{params.run} --params {params.cfg:q} --scores {input.scores} --meta {input.meta}"
        " --dataset {input.dataset} --chosen {input.chosen} {params.truth}"
        " --skipped {params.skipped:q}"
        " --inputs {input.raw:q} --out {output.summary} > {log} 2>&1"


rule claims_reservoir:
    """Chapter 5's claims ledger from its scores, with per-well detrended scores."""
    input:
        scores=f"{RES_DIR}/scores.parquet",
        predictions=f"{RES_DIR}/predictions.parquet",
        meta=f"{RES_DIR}/dataset.json",
        dataset=f"{RES_DIR}/dataset.parquet",
        chosen=expand(f"{RES_DIR}/methods/{{m}}_chosen.json", m=RES_METHODS),
    output:
        claims=f"{RES_DIR}/claims.parquet",
        detrended=f"{RES_DIR}/scores_detrended.parquet",
        size_curve=f"{RES_DIR}/grnn_rbfn_training_size.parquet",
    log:
        f"{LOGS}/reservoir/claims_reservoir.log",
    benchmark:
        f"{BENCH}/reservoir/claims_reservoir.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("reservoir/claims.py"),
        cfg=as_json(RES["claims"]),
    shell:
        "{params.run} --params {params.cfg:q} --scores {input.scores}"
        " --predictions {input.predictions} --dataset {input.dataset}"
        " --meta {input.meta} --chosen {input.chosen} --detrended {output.detrended}"
        " --size-curve {output.size_curve}"
        " --out {output.claims} > {log} 2>&1"


CHAPTER_TARGETS["reservoir"] = [
    f"{RES_DIR}/claims.parquet",
    f"{RES_DIR}/predictions.parquet",
    f"{RES_DIR}/scores.parquet",
    f"{RES_DIR}/summary.json",
    *[f"{RES_DIR}/figures/{stem}.png" for stem in RES_FIG_NAMES.values()],
]


rule reservoir:
    """Chapter 5 target: every output of the reservoir chapter."""
    input:
        chapter_targets("reservoir"),
    localrule: True


rule logs_reservoir:
    """Issue 17: self-contained interactive per-well logs (true vs prediction by well and method)."""
    input:
        predictions=f"{RES_DIR}/predictions.parquet",
        scores=f"{RES_DIR}/scores.parquet",
        meta=f"{RES_DIR}/dataset.json",
    output:
        html=report(
            f"{RES_DIR}/logs.html",
            caption="../report/reservoir/logs.rst",
            category="5 Reservoir prediction",
            subcategory="Interactive",
            labels={"name": "Per-well logs (interactive)"},
        ),
    log:
        f"{LOGS}/reservoir/logs_reservoir.log",
    benchmark:
        f"{BENCH}/reservoir/logs_reservoir.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("reservoir/interactive.py"),
    shell:
        "{params.run} --predictions {input.predictions} --scores {input.scores}"
        " --meta {input.meta} --out {output.html} > {log} 2>&1"


CHAPTER_TARGETS["reservoir"].append(f"{RES_DIR}/logs.html")
