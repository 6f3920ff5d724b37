# The Snakemake report: one self-contained HTML page with every figure, grouped by chapter.


report: "../report/workflow.rst"


LANDED_CHAPTERS = [c for c in CHAPTERS if c in CHAPTER_TARGETS]


rule report:
    """Build results/report.html by a nested `snakemake --report` over the same config/targets."""
    input:
        [t for c in LANDED_CHAPTERS for t in CHAPTER_TARGETS[c]],
    output:
        html="results/report.html",
    params:
        build=step("report/build_report.py"),
        snakefile=workflow.main_snakefile,
        targets=LANDED_CHAPTERS,
        config_json=as_json(config),
    log:
        f"{LOGS}/report.log",
    benchmark:
        f"{BENCH}/report.tsv"
    threads: 1
    resources:
        mem_mb=1000,
    shell:
        "{params.build} --snakefile {params.snakefile:q}"
        " --config-json {params.config_json:q}"
        " --html {output.html} {params.targets} > {log} 2>&1"
