# Shared set-up: config validation (before any job starts), paths and helpers for every chapter.

import json
import os
import sys
from pathlib import Path

from snakemake.utils import min_version

min_version("9.0")

sys.path.insert(0, os.path.join(IPSW9_ROOT, "src"))
from ipsw9.config import validate_config  # noqa: E402
from ipsw9.datasets import default_mirror, load_sources  # noqa: E402
from ipsw9.jobenv import export_job_environment  # noqa: E402
from ipsw9.provenance import code_digest  # noqa: E402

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


SRC = os.path.join(IPSW9_ROOT, "src", "ipsw9")
SHARED_CODE = [
    os.path.join(SRC, f)
    for f in (
        "__init__.py",
        "claims.py",
        "io.py",
        "cli.py",
        "plotting.py",
        "jobenv.py",
        "progress.py",
        "provenance.py",
        "report.py",
        "runlock.py",
        "strict_report.py",
    )
]


def step(script):
    """Command that runs ``scripts/<script>`` with this workflow's interpreter (for params).

    The interpreter is ``$IPSW9_PYTHON`` and the script lies under ``$IPSW9_ROOT`` (both set by
    ipsw9.jobenv), so the command is the same text whichever way Snakemake was started and
    wherever the checkout lives.

    It starts with ``IPSW9_CODE=<digest>`` of the script, the chapter's package and the shared
    modules, so a code change alters the rule's params and reruns just that chapter's rules.
    """
    chapter = script.split("/")[0]
    path = os.path.join(SCRIPTS, script)
    package = Path(SRC, chapter)
    code = [path, *SHARED_CODE, *(package.rglob("*.py") if package.is_dir() else [])]
    if chapter == "data":
        code.append(os.path.join(SRC, "datasets.py"))
    return f'IPSW9_CODE={code_digest(code)} "$IPSW9_PYTHON" "$IPSW9_ROOT"/scripts/{script}'


def as_json(section):
    """A config section as one JSON string for a script's ``--params`` (quoted with :q)."""
    return json.dumps(section, sort_keys=True)
