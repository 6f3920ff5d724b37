# Provenance that cannot lie (src/ipsw9/provenance.py, ipsw9.io.check_input_digest): every rule
# that reads a user's file gets that file's SHA-256, hashed when the DAG is built, in its command.
#  - A content change reruns the rule through the params trigger, even when the new file carries
#    an older mtime (cp -p, tar x).
#  - The job checks the bytes it parses against that hash, and the summary records it only after
#    checking again, so a file replaced mid-run stops the run instead of being recorded with the
#    new hash over numbers computed from the old content.

import shlex as _shlex

from ipsw9.io import digest_key as _digest_key  # noqa: E402
from ipsw9.provenance import input_digest as _input_digest  # noqa: E402

_DIGEST_CACHE = os.path.join(".snakemake", "ipsw9-input-sha256.json")
# Files of public datasets (data/sources.yaml) have a published SHA-256, which their fetch rule
# verifies: use it, so the command is the same before and after the file is fetched.
_KNOWN_DIGESTS = {
    _digest_key(Path(config["data"]["raw_dir"], ds.name, f.name)): f.sha256
    for ds in DATASETS_USED.values()
    for f in ds.files
}


def reading(paths, command):
    """``command`` (step()'s function or a string) preceded by the user files' SHA-256.

    Files the workflow writes itself (under RESULTS) are skipped: their content is Snakemake's
    to track, and they are rewritten during a run.
    """
    results = Path(RESULTS).resolve()
    digests = {}
    for p in paths:
        if not p:
            continue
        full, key = Path(p).resolve(), _digest_key(p)
        if key in _KNOWN_DIGESTS:
            digests[key] = _KNOWN_DIGESTS[key]
            continue
        if not full.is_file():
            continue
        if full.is_relative_to(results):
            continue
        digests[key] = _input_digest(full, _DIGEST_CACHE)
    prefix = (
        f"IPSW9_INPUT_SHA256={_shlex.quote(json.dumps(digests, sort_keys=True))} "
        if digests
        else ""
    )
    if callable(command):  # step()'s params function
        return lambda wildcards, input, output: prefix + command(wildcards, input, output)
    return prefix + command
