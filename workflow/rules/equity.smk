# Chapter 4: adaptive statistical evaluation tools for equity ranking models (Genus Capital).
# simulate (or real data) -> prepare -> fit (static 113/36) / monitor / walk_forward (one job
# per model, run in parallel) -> adaptive (selection), overfit -> figures -> summary.

EQ = config["equity"]
EQ_DIR = f"{RESULTS}/equity"
_EQ_SOURCES = {k: EQ[k] for k in ("panel", "french_industries", "sp500_returns") if EQ[k]}
if len(_EQ_SOURCES) > 1:
    raise ValueError(
        f"config keys {sorted('equity.' + k for k in _EQ_SOURCES)}: "
        "give at most one equity input"
    )
EQ_SYNTHETIC = not _EQ_SOURCES
EQ_SOURCE = (
    {"panel": "panel", "french_industries": "french", "sp500_returns": "sp500"}[
        next(iter(_EQ_SOURCES))
    ]
    if _EQ_SOURCES
    else "panel"
)
EQ_INPUT = next(iter(_EQ_SOURCES.values())) if _EQ_SOURCES else f"{EQ_DIR}/simulated/panel.parquet"
EQ_TRUTH = f"{EQ_DIR}/simulated/truth.json" if EQ_SYNTHETIC else None
EQ_FIGS = [f"{EQ_DIR}/figures/fig_4_{i}.png" for i in range(1, 9)]
EQ_TRUTH_ARG = f"--truth-meta {EQ_TRUTH}" if EQ_SYNTHETIC else ""


rule simulate_equity:
    output:
        panel=f"{EQ_DIR}/simulated/panel.parquet",
        truth=f"{EQ_DIR}/simulated/truth.parquet",
        meta=f"{EQ_DIR}/simulated/truth.json",
    log:
        f"{LOGS}/equity/simulate_equity.log",
    benchmark:
        f"{BENCH}/equity/simulate_equity.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("equity/simulate.py"),
        cfg=as_json(EQ["simulate"]),
    shell:
        "{params.run} --params {params.cfg:q} --panel {output.panel} --truth {output.truth}"
        " --meta {output.meta} > {log} 2>&1"


rule prepare_equity:
    input:
        data=EQ_INPUT,
    output:
        panel=f"{EQ_DIR}/panel.parquet",
        info=f"{EQ_DIR}/panel_info.json",
    log:
        f"{LOGS}/equity/prepare_equity.log",
    benchmark:
        f"{BENCH}/equity/prepare_equity.tsv"
    threads: 1
    resources:
        mem_mb=2000,
    params:
        run=reading([EQ_INPUT], legacy_step("equity/prepare.py")),
        cfg=as_json({k: EQ[k] for k in ("factors", "french_weighting", "start", "end")}),
        source=EQ_SOURCE,
        synthetic="--synthetic" if EQ_SYNTHETIC else "",
    shell:
        "{params.run} --params {params.cfg:q} --source {params.source} --input {input.data:q}"
        " {params.synthetic} --out {output.panel} --info {output.info} > {log} 2>&1"


rule fit_equity:
    input:
        panel=rules.prepare_equity.output.panel,
    output:
        weights=f"{EQ_DIR}/weights.parquet",
        returns=f"{EQ_DIR}/returns.parquet",
        metrics=f"{EQ_DIR}/metrics.parquet",
        band=f"{EQ_DIR}/band_metrics.parquet",
        slices=f"{EQ_DIR}/objective_slices.parquet",
        info=f"{EQ_DIR}/fit_info.json",
    log:
        f"{LOGS}/equity/fit_equity.log",
    benchmark:
        f"{BENCH}/equity/fit_equity.tsv"
    threads: 1
    resources:
        mem_mb=2000,
    params:
        run=legacy_step("equity/fit.py"),
        cfg=as_json({k: EQ[k] for k in ("winsor", "split", "strategy", "models", "slice_points")}),
    shell:
        "{params.run} --params {params.cfg:q} --panel {input.panel} --weights {output.weights}"
        " --returns {output.returns} --metrics {output.metrics}"
        " --band-metrics {output.band} --slices {output.slices} --fit-info {output.info}"
        " > {log} 2>&1"


rule monitor_equity:
    input:
        panel=rules.prepare_equity.output.panel,
        truth=EQ_TRUTH or [],
    output:
        monitor=f"{EQ_DIR}/factor_monitor.parquet",
        info=f"{EQ_DIR}/monitor_info.json",
    log:
        f"{LOGS}/equity/monitor_equity.log",
    benchmark:
        f"{BENCH}/equity/monitor_equity.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("equity/monitor.py"),
        cfg=as_json({k: EQ[k] for k in ("winsor", "monitor")}),
        truth=EQ_TRUTH_ARG,
    shell:
        "{params.run} --params {params.cfg:q} --panel {input.panel} {params.truth}"
        " --out {output.monitor} --info {output.info} > {log} 2>&1"


rule walk_forward_equity:
    input:
        panel=rules.prepare_equity.output.panel,
    output:
        walk_forward=f"{EQ_DIR}/walk_forward/{{model}}.parquet",
    log:
        f"{LOGS}/equity/walk_forward_equity_{{model}}.log",
    benchmark:
        f"{BENCH}/equity/walk_forward_equity_{{model}}.tsv"
    wildcard_constraints:
        model="ga|nn|nnls|equal_weight",
    threads: 1
    resources:
        mem_mb=1500,
    params:
        run=legacy_step("equity/walk_forward.py"),
        cfg=lambda wildcards: as_json(
            {
                "winsor": EQ["winsor"],
                "adaptive": EQ["adaptive"],
                "strategy": EQ["strategy"],
                "models": {wildcards.model: EQ["models"].get(wildcards.model, {})},
            }
        ),
    shell:
        "{params.run} --params {params.cfg:q} --model {wildcards.model} --panel {input.panel}"
        " --out {output.walk_forward} > {log} 2>&1"


rule adaptive_equity:
    input:
        panel=rules.prepare_equity.output.panel,
        monitor=rules.monitor_equity.output.monitor,
        walk_forward=expand(
            f"{EQ_DIR}/walk_forward/{{model}}.parquet", model=EQ["adaptive"]["models"]
        ),
    output:
        walk_forward=f"{EQ_DIR}/walk_forward.parquet",
        selection=f"{EQ_DIR}/rolling_selection.parquet",
        metrics=f"{EQ_DIR}/adaptive_metrics.parquet",
        info=f"{EQ_DIR}/adaptive_info.json",
    log:
        f"{LOGS}/equity/adaptive_equity.log",
    benchmark:
        f"{BENCH}/equity/adaptive_equity.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        run=legacy_step("equity/adaptive.py"),
        cfg=as_json({k: EQ[k] for k in ("winsor", "split", "strategy", "adaptive", "overfit")}),
    shell:
        "{params.run} --params {params.cfg:q} --panel {input.panel} --monitor {input.monitor}"
        " --walk-forward-in {input.walk_forward} --walk-forward {output.walk_forward}"
        " --selection {output.selection} --metrics {output.metrics} --info {output.info}"
        " > {log} 2>&1"


rule overfit_equity:
    input:
        panel=rules.prepare_equity.output.panel,
        weights=rules.fit_equity.output.weights,
    output:
        pbo=f"{EQ_DIR}/pbo_cscv.parquet",
        info=f"{EQ_DIR}/overfit_info.json",
    log:
        f"{LOGS}/equity/overfit_equity.log",
    benchmark:
        f"{BENCH}/equity/overfit_equity.tsv"
    threads: 1
    resources:
        mem_mb=3000,
    params:
        run=legacy_step("equity/overfit.py"),
        cfg=as_json({k: EQ[k] for k in ("winsor", "split", "strategy", "overfit")}),
    shell:
        "{params.run} --params {params.cfg:q} --panel {input.panel} --weights {input.weights}"
        " --pbo {output.pbo} --info {output.info} > {log} 2>&1"


rule figures_equity:
    input:
        weights=rules.fit_equity.output.weights,
        returns=rules.fit_equity.output.returns,
        metrics=rules.fit_equity.output.metrics,
        slices=rules.fit_equity.output.slices,
        fit_info=rules.fit_equity.output.info,
        monitor=rules.monitor_equity.output.monitor,
        monitor_info=rules.monitor_equity.output.info,
        walk_forward=rules.adaptive_equity.output.walk_forward,
        pbo=rules.overfit_equity.output.pbo,
        overfit_info=rules.overfit_equity.output.info,
        panel_info=rules.prepare_equity.output.info,
        truth=EQ_TRUTH or [],
    output:
        report(EQ_FIGS[0], caption="../report/equity/fig_4_1.rst", category="4 Equity ranking"),
        report(EQ_FIGS[1], caption="../report/equity/fig_4_2.rst", category="4 Equity ranking"),
        report(EQ_FIGS[2], caption="../report/equity/fig_4_3.rst", category="4 Equity ranking"),
        report(EQ_FIGS[3], caption="../report/equity/fig_4_4.rst", category="4 Equity ranking"),
        report(EQ_FIGS[4], caption="../report/equity/fig_4_5.rst", category="4 Equity ranking"),
        report(EQ_FIGS[5], caption="../report/equity/fig_4_6.rst", category="4 Equity ranking"),
        report(EQ_FIGS[6], caption="../report/equity/fig_4_7.rst", category="4 Equity ranking"),
        report(EQ_FIGS[7], caption="../report/equity/fig_4_8.rst", category="4 Equity ranking"),
    log:
        f"{LOGS}/equity/figures_equity.log",
    benchmark:
        f"{BENCH}/equity/figures_equity.tsv"
    threads: 1
    resources:
        mem_mb=1500,
    params:
        run=legacy_step("equity/figures.py"),
        outdir=lambda wildcards, output: os.path.dirname(output[0]),
        truth=EQ_TRUTH_ARG,
    shell:
        "{params.run} --weights {input.weights} --returns {input.returns}"
        " --metrics {input.metrics} --slices {input.slices} --fit-info {input.fit_info}"
        " --monitor {input.monitor} --monitor-info {input.monitor_info}"
        " --walk-forward {input.walk_forward} --pbo {input.pbo}"
        " --overfit-info {input.overfit_info} --panel-info {input.panel_info} {params.truth}"
        " --outdir {params.outdir} > {log} 2>&1"


rule summary_equity:
    input:
        data=EQ_INPUT,
        metrics=rules.fit_equity.output.metrics,
        band=rules.fit_equity.output.band,
        adaptive_metrics=rules.adaptive_equity.output.metrics,
        fit_info=rules.fit_equity.output.info,
        monitor_info=rules.monitor_equity.output.info,
        adaptive_info=rules.adaptive_equity.output.info,
        overfit_info=rules.overfit_equity.output.info,
        panel_info=rules.prepare_equity.output.info,
        weights=rules.fit_equity.output.weights,
        truth=EQ_TRUTH or [],
    output:
        summary=f"{EQ_DIR}/summary.json",
    log:
        f"{LOGS}/equity/summary_equity.log",
    benchmark:
        f"{BENCH}/equity/summary_equity.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=reading([EQ_INPUT], legacy_step("equity/summary.py")),
        cfg=as_json(EQ),
        truth=EQ_TRUTH_ARG,
    shell:
        "{params.run} --params {params.cfg:q} --metrics {input.metrics}"
        " --band-metrics {input.band} --adaptive-metrics {input.adaptive_metrics}"
        " --fit-info {input.fit_info} --monitor-info {input.monitor_info}"
        " --adaptive-info {input.adaptive_info} --overfit-info {input.overfit_info}"
        " --panel-info {input.panel_info} --weights {input.weights} {params.truth}"
        " --inputs {input.data:q} --out {output.summary} > {log} 2>&1"


if EQ_SYNTHETIC:

    rule cusum_calibration_equity:
        """CUSUM h calibrated on separate seeds; false alarms and delays over fresh seeds."""
        output:
            trials=f"{EQ_DIR}/cusum_trials.parquet",
            info=f"{EQ_DIR}/cusum_calibration.json",
        log:
            f"{LOGS}/equity/cusum_calibration_equity.log",
        benchmark:
            f"{BENCH}/equity/cusum_calibration_equity.tsv"
        threads: 1
        resources:
            mem_mb=1000,
        params:
            run=legacy_step("equity/cusum_calibration.py"),
            cfg=as_json({k: EQ[k] for k in ("winsor", "monitor", "simulate")}),
        shell:
            "{params.run} --params {params.cfg:q} --trials {output.trials}"
            " --info {output.info} > {log} 2>&1"


rule claims_equity:
    """Chapter 4's claims ledger from its outputs."""
    input:
        returns=rules.fit_equity.output.returns,
        overfit=rules.overfit_equity.output.info,
        monitor=rules.monitor_equity.output.info,
        calibration=[f"{EQ_DIR}/cusum_calibration.json"] if EQ_SYNTHETIC else [],
    output:
        claims=f"{EQ_DIR}/claims.parquet",
    log:
        f"{LOGS}/equity/claims_equity.log",
    benchmark:
        f"{BENCH}/equity/claims_equity.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("equity/claims.py"),
        data="synthetic" if EQ_SYNTHETIC else "real",
        source=EQ_SOURCE if not EQ_SYNTHETIC else "synthetic",
        calibration=lambda wildcards, input: (
            f"--calibration {input.calibration[0]}" if input.calibration else ""
        ),
    shell:
        "{params.run} --returns {input.returns} --overfit {input.overfit}"
        " --monitor {input.monitor} {params.calibration} --data {params.data}"
        " --source {params.source} --out {output.claims} > {log} 2>&1"


CHAPTER_TARGETS["equity"] = [
    rules.claims_equity.output.claims,
    rules.summary_equity.output.summary,
    rules.fit_equity.output.weights,
    rules.fit_equity.output.returns,
    rules.fit_equity.output.metrics,
    rules.adaptive_equity.output.selection,
    rules.monitor_equity.output.monitor,
    *EQ_FIGS,
]


rule equity:
    """Chapter 4 target: every output of the equity chapter."""
    input:
        chapter_targets("equity"),
    localrule: True


rule selection_page_equity:
    """Issue 17: self-contained interactive page of the rolling model selection over time."""
    input:
        selection=rules.adaptive_equity.output.selection,
        walk_forward=rules.adaptive_equity.output.walk_forward,
        info=rules.adaptive_equity.output.info,
    output:
        html=report(
            f"{EQ_DIR}/selection.html",
            caption="../report/equity/selection.rst",
            category="4 Equity ranking",
            subcategory="Interactive",
            labels={"name": "Rolling model selection (interactive)"},
        ),
    log:
        f"{LOGS}/equity/selection_page_equity.log",
    benchmark:
        f"{BENCH}/equity/selection_page_equity.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=legacy_step("equity/interactive.py"),
    shell:
        "{params.run} --selection {input.selection} --walk-forward {input.walk_forward}"
        " --info {input.info} --out {output.html} > {log} 2>&1"


CHAPTER_TARGETS["equity"].append(f"{EQ_DIR}/selection.html")
