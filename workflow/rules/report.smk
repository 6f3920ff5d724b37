# The Snakemake report: one self-contained HTML page with every figure, grouped by chapter;
# each chapter opens with an overview page (short text + its headline numbers), and the
# pipeline's own timings close it.


report: "../report/workflow.rst"


# The numbers each overview opens with: label, summary key, unit, the proceedings' value, claim.
with open(os.path.join(IPSW9_ROOT, "workflow", "report", "headline.yaml")) as _f:
    HEADLINE = yaml.safe_load(_f)


for _chapter in CHAPTERS:

    rule:
        """A chapter's opening page in the report: what it computes and its headline numbers."""
        name:
            f"overview_{_chapter}"
        input:
            summary=f"{RESULTS}/{_chapter}/summary.json",
            # the chapter's claims ledger, where its rules declare one
            claims=[t for t in CHAPTER_TARGETS[_chapter] if os.path.basename(t) == "claims.parquet"],
        output:
            out=report(
                f"{RESULTS}/{_chapter}/overview.html",
                caption="../report/overview.rst",
                category=REPORT_CHAPTERS[_chapter]["category"],
                subcategory="0 Overview",
                labels={"figure": "Overview: headline numbers, claims, inputs"},
            ),
        log:
            log_path(_chapter, f"overview_{_chapter}"),
        benchmark:
            bench_path(_chapter, f"overview_{_chapter}")
        resources:
            mem_mb=200,
        params:
            run=step("report/chapter_overview.py"),
            files=files(),
            meta=as_json({k: REPORT_CHAPTERS[_chapter][k] for k in ("title", "intro")}),
            headline=as_json(HEADLINE[_chapter]),
        shell:
            "{params.run} {params.files} --meta {params.meta:q} --headline {params.headline:q} > {log} 2>&1"


CLAIMS_FILES = [
    t for c in CHAPTERS for t in CHAPTER_TARGETS[c] if os.path.basename(t) == "claims.parquet"
]


rule claims_ledger:
    """The report's opening page: all chapters' claims ledgers in one filterable table."""
    input:
        claims=CLAIMS_FILES,
    output:
        table=f"{RESULTS}/claims_ledger.parquet",
        html=report(
            f"{RESULTS}/claims_ledger.html",
            caption="../report/claims_ledger.rst",
            category="0 Claims ledger",
            subcategory="All chapters",
            labels={"page": "Every claim of the proceedings and its verdict"},
        ),
    log:
        log_path("pipeline", "claims_ledger"),
    benchmark:
        bench_path("pipeline", "claims_ledger")
    resources:
        mem_mb=500,
    params:
        run=step("report/claims_ledger.py"),
        files=files(),
    shell:
        "{params.run} {params.files} > {log} 2>&1"


rule pipeline_benchmarks:
    """Per-rule and whole-run timings of this run, from every rule's benchmark file."""
    input:
        [t for c in CHAPTERS for t in CHAPTER_TARGETS[c]],
    output:
        out=f"{RESULTS}/benchmarks.parquet",
        wall_json=f"{RESULTS}/pipeline_wall_time.json",
        figure=report(
            f"{RESULTS}/figures/pipeline_timings.png",
            caption="../report/pipeline_timings.rst",
            category="6 Pipeline",
            subcategory="Timings",
            labels={"figure": "Time per rule and chapter of this run"},
        ),
        svg=report(
            f"{RESULTS}/figures/pipeline_timings.svg",
            caption="../report/pipeline_timings.rst",
            category="6 Pipeline",
            subcategory="Vector figures (SVG)",
            labels={"figure": "Time per rule and chapter of this run (SVG)"},
        ),
    log:
        log_path("pipeline", "pipeline_benchmarks"),
    benchmark:
        bench_path("pipeline", "pipeline_benchmarks")
    resources:
        mem_mb=500,
    params:
        run=step("report/collect_benchmarks.py"),
        files=files(skip=("svg",)),
        bench_dir=lambda wildcards: BENCH,  # read at run time: every benchmark file so far
    shell:
        "{params.run} {params.files} --bench-dir {params.bench_dir} > {log} 2>&1"


rule report:
    """Build results/report.html by a nested `snakemake --report` over the same config/targets."""
    input:
        chapters=[t for c in CHAPTERS for t in CHAPTER_TARGETS[c]],
        overviews=[f"{RESULTS}/{c}/overview.html" for c in CHAPTERS],
        timings=rules.pipeline_benchmarks.output.out,
        ledger=[rules.claims_ledger.output.html] if CLAIMS_FILES else [],
    output:
        html=f"{RESULTS}/report.html",
    log:
        log_path("pipeline", "report"),
    benchmark:
        bench_path("pipeline", "report")
    resources:
        mem_mb=1000,
    params:
        build=step("report/build_report.py"),
        files=files(skip=("chapters", "overviews", "timings", "ledger")),
        targets=[*CHAPTERS, "report_items"],
        config_json=as_json(config),
    shell:
        '{params.build} {params.files} --snakefile "$IPSW9_ROOT"/Snakefile --config-json {params.config_json:q}'
        " {params.targets} > {log} 2>&1"


rule report_items:
    """Target of the nested report call: the overview pages, the claims ledger and the timing
    figure."""
    input:
        [f"{RESULTS}/{c}/overview.html" for c in CHAPTERS],
        f"{RESULTS}/benchmarks.parquet",
        [f"{RESULTS}/claims_ledger.html"] if CLAIMS_FILES else [],
    localrule: True


for _chapter in CHAPTERS:

    rule:
        """One chapter's own report (its figures and overview), without running the others."""
        name:
            f"{_chapter}_report"
        input:
            chapter=CHAPTER_TARGETS[_chapter],
            overview=f"{RESULTS}/{_chapter}/overview.html",
        output:
            html=f"{RESULTS}/{_chapter}/report.html",
        log:
            log_path(_chapter, f"{_chapter}_report"),
        benchmark:
            bench_path(_chapter, f"{_chapter}_report")
        resources:
            mem_mb=1000,
        params:
            build=step("report/build_report.py"),
            files=files(skip=("chapter", "overview")),
            targets=[_chapter, f"{RESULTS}/{_chapter}/overview.html"],
            config_json=as_json(config),
        shell:
            '{params.build} {params.files} --snakefile "$IPSW9_ROOT"/Snakefile --config-json {params.config_json:q}'
            " {params.targets} > {log} 2>&1"
