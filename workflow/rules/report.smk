# The Snakemake report: one self-contained HTML page with every figure, grouped by chapter;
# each chapter opens with an overview page (short text + its headline numbers), and the
# pipeline's own timings close it.


report: "../report/workflow.rst"


LANDED_CHAPTERS = [c for c in CHAPTERS if c in CHAPTER_TARGETS]
CHAPTER_META = __import__("yaml").safe_load(
    open(os.path.join(IPSW9_ROOT, "workflow", "report", "chapters.yaml"))
)


for _chapter in LANDED_CHAPTERS:

    rule:
        """A chapter's opening page in the report: what it computes and its headline numbers."""
        name:
            f"overview_{_chapter}"
        input:
            summary=f"{RESULTS}/{_chapter}/summary.json",
            # the chapter's claims ledger, where its rules declare one
            claims=[t for t in CHAPTER_TARGETS[_chapter] if os.path.basename(t) == "claims.parquet"],
            meta=os.path.join(IPSW9_ROOT, "workflow", "report", "chapters.yaml"),
        output:
            report(
                f"{RESULTS}/{_chapter}/overview.html",
                caption="../report/overview.rst",
                category=CHAPTER_META[_chapter]["category"],
                subcategory="0 Overview",
            ),
        log:
            f"{LOGS}/{_chapter}/overview_{_chapter}.log",
        benchmark:
            f"{BENCH}/{_chapter}/overview_{_chapter}.tsv"
        threads: 1
        resources:
            mem_mb=200,
        params:
            run=step("report/chapter_overview.py"),
            chapter=_chapter,
            claims=lambda wildcards, input: f"--claims {input.claims[0]}" if input.claims else "",
        shell:
            "{params.run} --chapter {params.chapter} --summary {input.summary}"
            " --chapters-yaml {input.meta} {params.claims} --out {output} > {log} 2>&1"


CLAIMS_FILES = [
    t
    for c in LANDED_CHAPTERS
    for t in CHAPTER_TARGETS[c]
    if os.path.basename(t) == "claims.parquet"
]


rule claims_ledger:
    """The report's opening page: all chapters' claims ledgers in one filterable table."""
    input:
        CLAIMS_FILES,
    output:
        table=f"{RESULTS}/claims_ledger.parquet",
        html=report(
            f"{RESULTS}/claims_ledger.html",
            caption="../report/claims_ledger.rst",
            category="0 Claims ledger",
        ),
    log:
        f"{LOGS}/claims_ledger.log",
    benchmark:
        f"{BENCH}/pipeline/claims_ledger.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=step("report/claims_ledger.py"),
    shell:
        "{params.run} --claims {input} --table {output.table} --html {output.html} > {log} 2>&1"


rule pipeline_benchmarks:
    """Per-rule and whole-run timings of this run, from every rule's benchmark file."""
    input:
        [t for c in LANDED_CHAPTERS for t in CHAPTER_TARGETS[c]],
    output:
        table=f"{RESULTS}/benchmarks.parquet",
        wall=f"{RESULTS}/pipeline_wall_time.json",
        figure=report(
            f"{RESULTS}/figures/pipeline_timings.png",
            caption="../report/pipeline_timings.rst",
            category="6 Pipeline",
        ),
    log:
        f"{LOGS}/pipeline_benchmarks.log",
    benchmark:
        f"{BENCH}/pipeline/pipeline_benchmarks.tsv"
    threads: 1
    resources:
        mem_mb=500,
    params:
        run=step("report/collect_benchmarks.py"),
        bench_dir=lambda wildcards: BENCH,  # read at run time: every benchmark file so far
    shell:
        "{params.run} --bench-dir {params.bench_dir} --out {output.table}"
        " --wall-json {output.wall} --figure {output.figure} > {log} 2>&1"


rule report:
    """Build results/report.html by a nested `snakemake --report` over the same config/targets."""
    input:
        [t for c in LANDED_CHAPTERS for t in CHAPTER_TARGETS[c]],
        [f"{RESULTS}/{c}/overview.html" for c in LANDED_CHAPTERS],
        f"{RESULTS}/benchmarks.parquet",
        [f"{RESULTS}/claims_ledger.html"] if CLAIMS_FILES else [],
    output:
        html=f"{RESULTS}/report.html",
    log:
        f"{LOGS}/report.log",
    benchmark:
        f"{BENCH}/report.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    params:
        build=step("report/build_report.py"),
        snakefile=os.path.join(IPSW9_ROOT, "Snakefile"),
        targets=[*LANDED_CHAPTERS, "report_items"],
        config_json=as_json(config),
    shell:
        "{params.build} --snakefile {params.snakefile:q}"
        " --config-json {params.config_json:q}"
        " --html {output.html} {params.targets} > {log} 2>&1"


rule report_items:
    """Target of the nested report call: the overview pages, the claims ledger and the timing
    figure."""
    input:
        [f"{RESULTS}/{c}/overview.html" for c in LANDED_CHAPTERS],
        f"{RESULTS}/benchmarks.parquet",
        [f"{RESULTS}/claims_ledger.html"] if CLAIMS_FILES else [],
    localrule: True


for _chapter in LANDED_CHAPTERS:

    rule:
        """One chapter's own report (its figures and overview), without running the others."""
        name:
            f"{_chapter}_report"
        input:
            CHAPTER_TARGETS[_chapter],
            f"{RESULTS}/{_chapter}/overview.html",
        output:
            html=f"{RESULTS}/{_chapter}/report.html",
        log:
            f"{LOGS}/{_chapter}/{_chapter}_report.log",
        benchmark:
            f"{BENCH}/{_chapter}/{_chapter}_report.tsv"
        resources:
            mem_mb=1000,
        params:
            build=step("report/build_report.py"),
            snakefile=os.path.join(IPSW9_ROOT, "Snakefile"),
            targets=[_chapter, f"{RESULTS}/{_chapter}/overview.html"],
            config_json=as_json(config),
        shell:
            "{params.build} --snakefile {params.snakefile:q}"
            " --config-json {params.config_json:q}"
            " --html {output.html} {params.targets} > {log} 2>&1"
