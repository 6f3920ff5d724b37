# Shared set-up: config validation (before any job starts), paths and helpers for every chapter.

import functools
import json
import os
import shlex
import sys
from pathlib import Path

import yaml

from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

min_version("9.0")

sys.path.insert(0, os.path.join(IPSW9_ROOT, "src"))
from ipsw9.config import validate_config  # noqa: E402
from ipsw9.datasets import default_mirror, load_sources  # noqa: E402
from ipsw9.jobenv import export_job_environment  # noqa: E402
from ipsw9.provenance import code_digest, import_closure  # noqa: E402

CHAPTERS = ["dinosaurs", "footwear", "seismic", "equity", "reservoir"]

# Validate against workflow/schemas/*.schema.yaml, fill defaults, and check that every input
# path given in the config exists.  Any error stops the run here, naming the key.  An input key
# may instead name a dataset of data/sources.yaml: it then resolves to the dataset's file under
# data.raw_dir, which rule fetch_<dataset> (workflow/rules/data.smk) fetches.
DATASETS = load_sources(os.path.join(IPSW9_ROOT, "data", "sources.yaml"))
DATASETS_USED = validate_config(
    config, os.path.join(IPSW9_ROOT, "workflow", "schemas"), datasets=DATASETS
)
DATA_MIRROR = config["data"]["mirror"] or default_mirror(IPSW9_ROOT)

SCRIPTS = os.path.join(IPSW9_ROOT, "scripts")
# Every output of a run goes under RESULTS: `results/` for the default run, `results/<run>/` for a
# named run (config key `run`), so a real-data run never overwrites another.
RESULTS = "results" if config["run"] is None else f"results/{config['run']}"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"
# Jobs run this interpreter and import this workflow's own src/ (so the code fingerprinted by
# step() is the code that runs); see ipsw9.jobenv for why these are environment variables.
export_job_environment(os.path.join(IPSW9_ROOT, "src"), DATA_MIRROR, root=IPSW9_ROOT)

# Final targets of each chapter, filled by workflow/rules/<chapter>.smk.
CHAPTER_TARGETS = {}


def chapter_targets(chapter):
    """Input function of a chapter's target rule: its list, read when the DAG is built (rules
    further down the chapter's file append pages to it)."""
    return lambda wildcards: CHAPTER_TARGETS[chapter]


SRC = os.path.join(IPSW9_ROOT, "src")


@functools.cache
def _code_of(script):
    """Digest of ``scripts/<script>`` and its import closure inside ipsw9 (static parse)."""
    return code_digest(import_closure(os.path.join(SCRIPTS, script), SRC))


def _file_flags(files, skip):
    """``--<key> <path> ...`` for every named entry of a rule's input or output."""
    flags = []
    for key, value in files.items():
        if key in skip:
            continue
        paths = [value] if isinstance(value, str) else list(value)
        if paths:
            flags.append(f"--{key.replace('_', '-')} " + " ".join(shlex.quote(p) for p in paths))
    return flags


def step(script):
    """``params:`` value: the command that runs ``scripts/<script>``, without its file flags.

    ``IPSW9_CODE=<digest> "$IPSW9_PYTHON" "$IPSW9_ROOT"/scripts/<script>``: the interpreter is
    ``$IPSW9_PYTHON`` and the script lies under ``$IPSW9_ROOT`` (both set by ipsw9.jobenv), so
    the command is the same text whichever way Snakemake was started and wherever the checkout
    lives.  ``<digest>`` covers the script and exactly the ipsw9 modules it imports
    (ipsw9.provenance.import_closure), so editing code reruns just the rules whose scripts run
    it.  It is a plain string on purpose: Snakemake leaves params computed from a rule's
    input/output ("derived", as files() is) out of its params rerun trigger.
    """
    return f'IPSW9_CODE={_code_of(script)} "$IPSW9_PYTHON" "$IPSW9_ROOT"/scripts/{script}'


def files(skip=()):
    """``params:`` function giving one flag per named input and output of the rule.

    Key ``rdf_table`` gives ``--rdf-table <path>``, a list gives its paths after one flag, an
    empty list no flag; keys in ``skip`` are left out.  So a script's file flags are its rule's
    keys, written once: ``shell: "{params.run} {params.files} --params {params.cfg:q} > {log} 2>&1"``.
    """

    def flags(wildcards, input, output):
        return " ".join([*_file_flags(input, skip), *_file_flags(output, skip)])

    return flags


def log_path(chapter, rule):
    """The log file of ``rule``: ``<LOGS>/<chapter>/<rule>.log``."""
    return f"{LOGS}/{chapter}/{rule}.log"


def bench_path(chapter, rule):
    """The benchmark file of ``rule``: ``<BENCH>/<chapter>/<rule>.tsv``."""
    return f"{BENCH}/{chapter}/{rule}.tsv"


# Report categories, figure titles and subcategories: workflow/report/chapters.yaml only.
with open(os.path.join(IPSW9_ROOT, "workflow", "report", "chapters.yaml")) as _f:
    REPORT_CHAPTERS = yaml.safe_load(_f)


def figure(chapter, stem, ext="png"):
    """Report entry of figure ``<RESULTS>/<chapter>/figures/<stem>.<ext>`` (``ext="html"`` for
    a table page written by ipsw9.overview.table_page).

    Caption ``workflow/report/<chapter>/<stem>.rst``; category, subcategory and title from
    ``workflow/report/chapters.yaml`` (``<chapter>: figures: <stem>: {title, subcategory}``).
    """
    entry = REPORT_CHAPTERS[chapter].get("figures", {}).get(stem)
    if entry is None:
        raise WorkflowError(
            f"workflow/report/chapters.yaml: no entry {chapter}.figures.{stem} "
            "(give the figure a title and a subcategory)"
        )
    return report(
        f"{RESULTS}/{chapter}/figures/{stem}.{ext}",
        caption=os.path.join(IPSW9_ROOT, "workflow", "report", chapter, f"{stem}.rst"),
        category=REPORT_CHAPTERS[chapter]["category"],
        subcategory=entry["subcategory"],
        labels={"figure": entry["title"]},
    )


def vector_figures(chapter, stems):
    """Report entries of the SVG twins that ipsw9.plotting.save_figure writes beside each PNG of
    figure(chapter, stem), in the chapter's subcategory "Vector figures (SVG)".

    Declare them as one output key of the figures rule and leave that key out of the script's
    flags: ``svg=vector_figures(...)`` with ``files(skip=("svg",))``.
    """
    return [_vector_figure(chapter, stem) for stem in stems]


def _vector_figure(chapter, stem):
    figure(chapter, stem)  # the same check that the figure has a title
    title = REPORT_CHAPTERS[chapter]["figures"][stem]["title"]
    return report(
        f"{RESULTS}/{chapter}/figures/{stem}.svg",
        caption=os.path.join(IPSW9_ROOT, "workflow", "report", chapter, f"{stem}.rst"),
        category=REPORT_CHAPTERS[chapter]["category"],
        subcategory="Vector figures (SVG)",
        labels={"figure": f"{title} (SVG)"},
    )


def each_tile(pattern, tiles):
    """``pattern`` (with ``{tile}``) for every tile, in tile order."""
    return expand(pattern, tile=tiles)


def as_json(section):
    """A config section as one JSON string for a script's ``--params`` (quoted with :q)."""
    return json.dumps(section, sort_keys=True)
