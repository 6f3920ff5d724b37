# ipsw9: the analyses of the Ninth PIMS Industrial Problem Solving Workshop (Calgary, 2005).
#
#   snakemake --cores 2                 whole pipeline on the embedded default data + report
#   snakemake --cores 2 dinosaurs       one chapter
#   snakemake --cores 2 --configfile my.yaml   your own data (every input path is a config key)

from pathlib import Path

# This workflow's own folder: the repository root, also when the workflow is used as a
# Snakemake `module` from another Snakefile (then workflow.basedir is the importer's folder).
IPSW9_ROOT = str(Path(str(workflow.current_basedir)).resolve())


configfile: str(Path(IPSW9_ROOT, "config", "config.yaml"))


include: "workflow/rules/common.smk"
include: "workflow/rules/data.smk"
include: "workflow/rules/runlock.smk"
include: "workflow/rules/provenance.smk"


# Each chapter's rule file registers its final targets in CHAPTER_TARGETS.
include: "workflow/rules/dinosaurs.smk"
include: "workflow/rules/footwear.smk"
include: "workflow/rules/seismic.smk"
include: "workflow/rules/equity.smk"
include: "workflow/rules/reservoir.smk"


include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        f"{RESULTS}/report.html",


onsuccess:
    # The last line of a run names the report to open (the newest one this run can have built).
    _reports = [
        Path(RESULTS, "report.html"),
        *(Path(RESULTS, c, "report.html") for c in CHAPTERS),
    ]
    _built = sorted((p for p in _reports if p.exists()), key=lambda p: p.stat().st_mtime)
    _last = (
        f"ipsw9: done. Report: {_built[-1].resolve()}"
        if _built
        else f"ipsw9: done. Results in {Path(RESULTS).resolve()}/ "
        "(build the report with: snakemake --cores 2 report)"
    )
    # Printed at exit, after Snakemake's own closing lines, so it is the run's last line.
    __import__("atexit").register(print, _last)
