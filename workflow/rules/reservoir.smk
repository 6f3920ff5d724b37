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
    "drop_bad_rows",
    "poseidon",
]


RES_RAW = RES["attributes"] if not RES_SYNTHETIC else f"{RES_DIR}/simulated/attributes.parquet"


rule simulate_reservoir:
    """Seeded wells with planted layered velocity and seismic attributes (section `simulate`)."""
    output:
        table=f"{RES_DIR}/simulated/attributes.parquet",
        truth_table=f"{RES_DIR}/simulated/truth.parquet",
        truth=f"{RES_DIR}/simulated/truth.json",
    log:
        log_path("reservoir", "simulate_reservoir"),
    benchmark:
        bench_path("reservoir", "simulate_reservoir")
    resources:
        mem_mb=500,
    params:
        run=step("reservoir/simulate.py"),
        files=files(),
        cfg=as_json(RES["simulate"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule prepare_reservoir:
    """Validate the attribute table (or load the Poseidon wells) into the dataset."""
    input:
        table=RES_RAW,
    output:
        dataset=f"{RES_DIR}/dataset.parquet",
        meta=f"{RES_DIR}/dataset.json",
    log:
        log_path("reservoir", "prepare_reservoir"),
    benchmark:
        bench_path("reservoir", "prepare_reservoir")
    resources:
        mem_mb=500,
    params:
        run=reading([RES_RAW], step("reservoir/prepare.py")),
        files=files(),
        cfg=as_json({k: RES[k] for k in RES_INPUT_KEYS}),
        synthetic="--synthetic" if RES_SYNTHETIC else "",
    shell:
        "{params.run} {params.files} --params {params.cfg:q} {params.synthetic} > {log} 2>&1"


rule evaluate_reservoir:
    """Leave-one-well-out of one method under the nested and the chapter's tuning."""
    input:
        dataset=rules.prepare_reservoir.output.dataset,
        meta=rules.prepare_reservoir.output.meta,
    output:
        predictions=f"{RES_DIR}/methods/{{method}}_predictions.parquet",
        scores=f"{RES_DIR}/methods/{{method}}_scores.parquet",
        chosen=f"{RES_DIR}/methods/{{method}}_chosen.json",
    log:
        log_path("reservoir", "evaluate_reservoir_{method}"),
    benchmark:
        bench_path("reservoir", "evaluate_reservoir_{method}")
    wildcard_constraints:
        method="mlr|grnn|rbfn|rbfn_exact|gam|spline|local_layer|stepwise",
    resources:
        mem_mb=1000,
    params:
        run=step("reservoir/evaluate.py"),
        files=files(),
        cfg=lambda wc: as_json({"tuning": RES["tuning"][wc.method], "criterion": RES["criterion"]}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --method {wildcards.method} --threads {threads}"
        " > {log} 2>&1"


rule baselines_reservoir:
    """Leave-one-well-out of a least-squares line on each attribute alone (baseline:<name>)."""
    input:
        dataset=rules.prepare_reservoir.output.dataset,
        meta=rules.prepare_reservoir.output.meta,
    output:
        predictions=f"{RES_DIR}/methods/baselines_predictions.parquet",
        scores=f"{RES_DIR}/methods/baselines_scores.parquet",
    log:
        log_path("reservoir", "baselines_reservoir"),
    benchmark:
        bench_path("reservoir", "baselines_reservoir")
    resources:
        mem_mb=500,
    params:
        run=step("reservoir/baselines.py"),
        files=files(),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


rule collect_reservoir:
    """Gather every method's predictions and scores into two tables."""
    input:
        method_predictions=[
            *expand(rules.evaluate_reservoir.output.predictions, method=RES_METHODS),
            rules.baselines_reservoir.output.predictions,
        ],
        method_scores=[
            *expand(rules.evaluate_reservoir.output.scores, method=RES_METHODS),
            rules.baselines_reservoir.output.scores,
        ],
    output:
        predictions=f"{RES_DIR}/predictions.parquet",
        scores=f"{RES_DIR}/scores.parquet",
    log:
        log_path("reservoir", "collect_reservoir"),
    benchmark:
        bench_path("reservoir", "collect_reservoir")
    resources:
        mem_mb=500,
    params:
        run=step("reservoir/collect.py"),
        files=files(),
        skipped=as_json(RES_SKIPPED),
    shell:
        "{params.run} {params.files} --skipped {params.skipped:q} > {log} 2>&1"


RES_CHOSEN = expand(rules.evaluate_reservoir.output.chosen, method=RES_METHODS)


if "local_layer" in RES_METHODS:

    rule local_plane_reservoir:
        """Figures 5.14-5.16's data: the local layer estimator without the central well."""
        input:
            dataset=rules.prepare_reservoir.output.dataset,
            meta=rules.prepare_reservoir.output.meta,
            scores=expand(rules.evaluate_reservoir.output.scores, method="local_layer"),
            chosen=expand(rules.evaluate_reservoir.output.chosen, method="local_layer"),
        output:
            wells=f"{RES_DIR}/local_plane/wells.parquet",
            grid=f"{RES_DIR}/local_plane/grid.parquet",
            layer_values=f"{RES_DIR}/local_plane/layer_values.parquet",
            info=f"{RES_DIR}/local_plane/info.json",
        log:
            log_path("reservoir", "local_plane_reservoir"),
        benchmark:
            bench_path("reservoir", "local_plane_reservoir")
        resources:
            mem_mb=500,
        params:
            run=step("reservoir/local_plane.py"),
            files=files(),
            cfg=as_json({"tuning": RES["tuning"]["local_layer"]}),
        shell:
            "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


# Figures (output key -> file stem); the stepwise and local ones only when those methods run.
RES_FIG_NAMES = {
    "scatter": "fig_5_9_attribute_scatter",
    "logs": "fig_5_5_best_worst_logs",
    "correlation": "fig_correlation_by_well",
}
RES_FIG_IN = {}
if "stepwise" in RES_METHODS:
    RES_FIG_NAMES["curve"] = "fig_validation_curve"
    RES_FIG_IN["stepwise_chosen"] = expand(
        rules.evaluate_reservoir.output.chosen, method="stepwise"
    )
if "local_layer" in RES_METHODS:
    RES_FIG_NAMES["plane"] = "fig_5_14_local_layer_plane"
    RES_FIG_NAMES["local_log"] = "fig_5_16_local_layer_log"
    RES_FIG_IN.update({f"plane_{k}": v for k, v in rules.local_plane_reservoir.output.items()})


rule figures_reservoir:
    """Figures 5.5-5.16 drawn from the chapter's outputs (no model is refitted)."""
    input:
        **RES_FIG_IN,
        dataset=rules.prepare_reservoir.output.dataset,
        meta=rules.prepare_reservoir.output.meta,
        predictions=rules.collect_reservoir.output.predictions,
        scores=rules.collect_reservoir.output.scores,
    output:
        **{key: figure("reservoir", stem) for key, stem in RES_FIG_NAMES.items()},
        svg=vector_figures("reservoir", list(RES_FIG_NAMES.values())),
    log:
        log_path("reservoir", "figures_reservoir"),
    benchmark:
        bench_path("reservoir", "figures_reservoir")
    resources:
        mem_mb=1000,
    params:
        run=step("reservoir/figures.py"),
        files=files(skip=("svg",)),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


rule summary_reservoir:
    """The chapter's headline numbers with provenance (summary.json)."""
    input:
        scores=rules.collect_reservoir.output.scores,
        meta=rules.prepare_reservoir.output.meta,
        dataset=rules.prepare_reservoir.output.dataset,
        chosen=RES_CHOSEN,
        data=RES_RAW,
        truth_table=[rules.simulate_reservoir.output.truth_table] if RES_SYNTHETIC else [],
    output:
        summary=f"{RES_DIR}/summary.json",
    log:
        log_path("reservoir", "summary_reservoir"),
    benchmark:
        bench_path("reservoir", "summary_reservoir")
    resources:
        mem_mb=500,
    params:
        run=reading([RES_RAW], step("reservoir/summary.py")),
        files=files(),
        cfg=as_json(RES),
        skipped=as_json(RES_SKIPPED),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --skipped {params.skipped:q} > {log} 2>&1"


rule claims_reservoir:
    """Chapter 5's claims ledger from its scores, with per-well detrended scores."""
    input:
        scores=rules.collect_reservoir.output.scores,
        predictions=rules.collect_reservoir.output.predictions,
        meta=rules.prepare_reservoir.output.meta,
        dataset=rules.prepare_reservoir.output.dataset,
        chosen=RES_CHOSEN,
    output:
        claims=f"{RES_DIR}/claims.parquet",
        detrended=f"{RES_DIR}/scores_detrended.parquet",
        size_curve=f"{RES_DIR}/grnn_rbfn_training_size.parquet",
    log:
        log_path("reservoir", "claims_reservoir"),
    benchmark:
        bench_path("reservoir", "claims_reservoir")
    resources:
        mem_mb=500,
    params:
        run=step("reservoir/claims.py"),
        files=files(),
        cfg=as_json(RES["claims"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule logs_reservoir:
    """Issue 17: self-contained interactive per-well logs (true vs prediction by well and method)."""
    input:
        predictions=rules.collect_reservoir.output.predictions,
        scores=rules.collect_reservoir.output.scores,
        meta=rules.prepare_reservoir.output.meta,
    output:
        html=report(
            f"{RES_DIR}/logs.html",
            caption="../report/reservoir/logs.rst",
            category=REPORT_CHAPTERS["reservoir"]["category"],
            subcategory="Interactive",
            labels={"name": "Per-well logs (interactive)"},
        ),
    log:
        log_path("reservoir", "logs_reservoir"),
    benchmark:
        bench_path("reservoir", "logs_reservoir")
    resources:
        mem_mb=500,
    params:
        run=step("reservoir/interactive.py"),
        files=files(),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


CHAPTER_TARGETS["reservoir"] = [
    rules.claims_reservoir.output.claims,
    rules.collect_reservoir.output.predictions,
    rules.collect_reservoir.output.scores,
    rules.summary_reservoir.output.summary,
    *(rules.figures_reservoir.output[key] for key in RES_FIG_NAMES),
    rules.logs_reservoir.output.html,
]


rule reservoir:
    """Chapter 5 target: every output of the reservoir chapter."""
    input:
        chapter_targets("reservoir"),
    localrule: True
