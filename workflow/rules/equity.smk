# Chapter 4: adaptive statistical evaluation tools for equity ranking models (Genus Capital).
# simulate (or real data) -> prepare -> fit (static 113/36) / monitor / walk_forward (one job
# per model, run in parallel) -> adaptive (selection), overfit -> figures -> summary, claims.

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
EQ_TRUTH = [f"{EQ_DIR}/simulated/truth.json"] if EQ_SYNTHETIC else []
EQ_FIGS = [f"fig_4_{i}" for i in range(1, 9)]


rule simulate_equity:
    """Seeded Genus-like panel with planted factor premia (section `simulate`)."""
    output:
        panel=f"{EQ_DIR}/simulated/panel.parquet",
        truth=f"{EQ_DIR}/simulated/truth.parquet",
        meta=f"{EQ_DIR}/simulated/truth.json",
    log:
        log_path("equity", "simulate_equity"),
    benchmark:
        bench_path("equity", "simulate_equity")
    resources:
        mem_mb=500,
    params:
        run=step("equity/simulate.py"),
        files=files(),
        cfg=as_json(EQ["simulate"]),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule prepare_equity:
    """Validate the input panel (or French / S&P file) and write it in long form."""
    input:
        data=EQ_INPUT,
    output:
        panel=f"{EQ_DIR}/panel.parquet",
        info=f"{EQ_DIR}/panel_info.json",
    log:
        log_path("equity", "prepare_equity"),
    benchmark:
        bench_path("equity", "prepare_equity")
    resources:
        mem_mb=2000,
    params:
        run=reading([EQ_INPUT], step("equity/prepare.py")),
        files=files(),
        cfg=as_json({k: EQ[k] for k in ("factors", "french_weighting", "start", "end")}),
        source=EQ_SOURCE,
        synthetic="--synthetic" if EQ_SYNTHETIC else "",
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --source {params.source} {params.synthetic}"
        " > {log} 2>&1"


rule fit_equity:
    """Static split: fit and backtest every model, slice the GA objective (Figs 4.1-4.5)."""
    input:
        panel=rules.prepare_equity.output.panel,
    output:
        weights=f"{EQ_DIR}/weights.parquet",
        returns=f"{EQ_DIR}/returns.parquet",
        metrics=f"{EQ_DIR}/metrics.parquet",
        band_metrics=f"{EQ_DIR}/band_metrics.parquet",
        slices=f"{EQ_DIR}/objective_slices.parquet",
        fit_info=f"{EQ_DIR}/fit_info.json",
        timing=f"{EQ_DIR}/timing/fit_equity.json",
    log:
        log_path("equity", "fit_equity"),
    benchmark:
        bench_path("equity", "fit_equity")
    resources:
        mem_mb=2000,
    params:
        run=step("equity/fit.py"),
        files=files(),
        cfg=as_json({k: EQ[k] for k in ("winsor", "split", "strategy", "models", "slice_points")}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule monitor_equity:
    """Rolling IC t-statistics and CUSUM / Page-Hinkley add-drop alarms per factor."""
    input:
        panel=rules.prepare_equity.output.panel,
        truth=EQ_TRUTH,
    output:
        monitor=f"{EQ_DIR}/factor_monitor.parquet",
        info=f"{EQ_DIR}/monitor_info.json",
    log:
        log_path("equity", "monitor_equity"),
    benchmark:
        bench_path("equity", "monitor_equity")
    resources:
        mem_mb=1000,
    params:
        run=step("equity/monitor.py"),
        files=files(),
        cfg=as_json({k: EQ[k] for k in ("winsor", "monitor")}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule walk_forward_equity:
    """Walk-forward refits of one model on rolling and expanding windows."""
    input:
        panel=rules.prepare_equity.output.panel,
    output:
        walk_forward=f"{EQ_DIR}/walk_forward/{{model}}.parquet",
    log:
        log_path("equity", "walk_forward_equity_{model}"),
    benchmark:
        bench_path("equity", "walk_forward_equity_{model}")
    wildcard_constraints:
        model="ga|nn|nnls|nnls_rank|equal_weight",
    resources:
        mem_mb=1500,
    params:
        run=step("equity/walk_forward.py"),
        files=files(),
        cfg=lambda wildcards: as_json(
            {
                "winsor": EQ["winsor"],
                "adaptive": EQ["adaptive"],
                "strategy": EQ["strategy"],
                "models": {wildcards.model: EQ["models"][wildcards.model]},
            }
        ),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} --model {wildcards.model} > {log} 2>&1"


rule adaptive_equity:
    """Rolling-window model selection among the walk-forward and factor-monitor streams."""
    input:
        panel=rules.prepare_equity.output.panel,
        monitor=rules.monitor_equity.output.monitor,
        streams=expand(
            rules.walk_forward_equity.output.walk_forward, model=EQ["adaptive"]["models"]
        ),
    output:
        walk_forward=f"{EQ_DIR}/walk_forward.parquet",
        selection=f"{EQ_DIR}/rolling_selection.parquet",
        metrics=f"{EQ_DIR}/adaptive_metrics.parquet",
        info=f"{EQ_DIR}/adaptive_info.json",
    log:
        log_path("equity", "adaptive_equity"),
    benchmark:
        bench_path("equity", "adaptive_equity")
    resources:
        mem_mb=1000,
    params:
        run=step("equity/adaptive.py"),
        files=files(),
        cfg=as_json({k: EQ[k] for k in ("winsor", "split", "strategy", "adaptive", "overfit")}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule overfit_equity:
    """Deflated Sharpe ratio, PBO by CSCV and SPA over a grid of in-sample weightings."""
    input:
        panel=rules.prepare_equity.output.panel,
        weights=rules.fit_equity.output.weights,
    output:
        pbo=f"{EQ_DIR}/pbo_cscv.parquet",
        info=f"{EQ_DIR}/overfit_info.json",
    log:
        log_path("equity", "overfit_equity"),
    benchmark:
        bench_path("equity", "overfit_equity")
    resources:
        mem_mb=3000,
    params:
        run=step("equity/overfit.py"),
        files=files(),
        cfg=as_json({k: EQ[k] for k in ("winsor", "split", "strategy", "overfit")}),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule figures_equity:
    """Figures 4.1-4.8 drawn from the chapter's tables (no model is refitted)."""
    input:
        weights=rules.fit_equity.output.weights,
        returns=rules.fit_equity.output.returns,
        metrics=rules.fit_equity.output.metrics,
        slices=rules.fit_equity.output.slices,
        fit_info=rules.fit_equity.output.fit_info,
        monitor=rules.monitor_equity.output.monitor,
        monitor_info=rules.monitor_equity.output.info,
        walk_forward=rules.adaptive_equity.output.walk_forward,
        pbo=rules.overfit_equity.output.pbo,
        overfit_info=rules.overfit_equity.output.info,
        panel_info=rules.prepare_equity.output.info,
        truth=EQ_TRUTH,
    output:
        fig_4_1=figure("equity", "fig_4_1"),
        fig_4_2=figure("equity", "fig_4_2"),
        fig_4_3=figure("equity", "fig_4_3"),
        fig_4_4=figure("equity", "fig_4_4"),
        fig_4_5=figure("equity", "fig_4_5"),
        fig_4_6=figure("equity", "fig_4_6"),
        fig_4_7=figure("equity", "fig_4_7"),
        fig_4_8=figure("equity", "fig_4_8"),
        svg=vector_figures(
            "equity",
            [
                "fig_4_1",
                "fig_4_2",
                "fig_4_3",
                "fig_4_4",
                "fig_4_5",
                "fig_4_6",
                "fig_4_7",
                "fig_4_8",
            ],
        ),
    log:
        log_path("equity", "figures_equity"),
    benchmark:
        bench_path("equity", "figures_equity")
    resources:
        mem_mb=1500,
    params:
        run=step("equity/figures.py"),
        files=files(skip=("svg",)),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


rule summary_equity:
    """The chapter's headline numbers with provenance (summary.json)."""
    input:
        data=EQ_INPUT,
        metrics=rules.fit_equity.output.metrics,
        band_metrics=rules.fit_equity.output.band_metrics,
        adaptive_metrics=rules.adaptive_equity.output.metrics,
        fit_info=rules.fit_equity.output.fit_info,
        monitor_info=rules.monitor_equity.output.info,
        adaptive_info=rules.adaptive_equity.output.info,
        overfit_info=rules.overfit_equity.output.info,
        panel_info=rules.prepare_equity.output.info,
        weights=rules.fit_equity.output.weights,
        truth=EQ_TRUTH,
    output:
        summary=f"{EQ_DIR}/summary.json",
    log:
        log_path("equity", "summary_equity"),
    benchmark:
        bench_path("equity", "summary_equity")
    resources:
        mem_mb=500,
    params:
        run=reading([EQ_INPUT], step("equity/summary.py")),
        files=files(),
        cfg=as_json(EQ),
    shell:
        "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


if EQ_SYNTHETIC:

    rule cusum_calibration_equity:
        """CUSUM h calibrated on separate seeds; false alarms and delays over fresh seeds."""
        output:
            trials=f"{EQ_DIR}/cusum_trials.parquet",
            info=f"{EQ_DIR}/cusum_calibration.json",
        log:
            log_path("equity", "cusum_calibration_equity"),
        benchmark:
            bench_path("equity", "cusum_calibration_equity")
        resources:
            mem_mb=1000,
        params:
            run=step("equity/cusum_calibration.py"),
            files=files(),
            cfg=as_json({k: EQ[k] for k in ("winsor", "monitor", "simulate")}),
        shell:
            "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"


rule claims_equity:
    """Chapter 4's claims ledger from its outputs."""
    input:
        returns=rules.fit_equity.output.returns,
        overfit=rules.overfit_equity.output.info,
        monitor=rules.monitor_equity.output.info,
        panel_info=rules.prepare_equity.output.info,
        calibration=[f"{EQ_DIR}/cusum_calibration.json"] if EQ_SYNTHETIC else [],
    output:
        claims=f"{EQ_DIR}/claims.parquet",
    log:
        log_path("equity", "claims_equity"),
    benchmark:
        bench_path("equity", "claims_equity")
    resources:
        mem_mb=500,
    params:
        run=step("equity/claims.py"),
        files=files(),
        data="synthetic" if EQ_SYNTHETIC else "real",
        source=EQ_SOURCE if not EQ_SYNTHETIC else "synthetic",
    shell:
        "{params.run} {params.files} --data {params.data} --source {params.source} > {log} 2>&1"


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
            category=REPORT_CHAPTERS["equity"]["category"],
            subcategory="Interactive",
            labels={"name": "Rolling model selection (interactive)"},
        ),
    log:
        log_path("equity", "selection_page_equity"),
    benchmark:
        bench_path("equity", "selection_page_equity")
    resources:
        mem_mb=500,
    params:
        run=step("equity/interactive.py"),
        files=files(),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


CHAPTER_TARGETS["equity"] = [
    rules.claims_equity.output.claims,
    rules.summary_equity.output.summary,
    rules.fit_equity.output.weights,
    rules.fit_equity.output.returns,
    rules.fit_equity.output.metrics,
    rules.adaptive_equity.output.selection,
    rules.monitor_equity.output.monitor,
    *(rules.figures_equity.output[k] for k in EQ_FIGS),
    rules.selection_page_equity.output.html,
]


rule equity:
    """Chapter 4 target: every output of the equity chapter."""
    input:
        chapter_targets("equity"),
    localrule: True
