# ipsw9: the analyses of the Ninth PIMS Industrial Problem Solving Workshop (Calgary, 2005).
#
#   snakemake --cores 2                 whole pipeline on the embedded default data + report
#   snakemake --cores 2 dinosaurs       one chapter
#   snakemake --cores 2 --configfile my.yaml   your own data (every input path is a config key)

from pathlib import Path


configfile: str(Path(workflow.basedir, "config", "config.yaml"))


include: "workflow/rules/common.smk"
include: "workflow/rules/runlock.smk"
include: "workflow/rules/provenance.smk"


# Chapters land one by one; each rule file registers its final targets in CHAPTER_TARGETS.
for _chapter in CHAPTERS:
    if Path(workflow.basedir, "workflow", "rules", f"{_chapter}.smk").exists():

        include: f"workflow/rules/{_chapter}.smk"


include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        f"{RESULTS}/report.html",
