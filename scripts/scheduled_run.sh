#!/usr/bin/env bash
# Scheduled (cron/systemd) rerun of the ipsw9 pipeline.
#
#   scripts/scheduled_run.sh [--cores N] [--workdir DIR] [-- extra snakemake args]
#
# - refuses config files that enable YTE templating (`__use_yte__`): Snakemake evaluates their
#   Python expressions while loading them, before any validation (a config file is code);
# - takes an exclusive lock (flock) so overlapping invocations never run together: a second one
#   exits 0 at once with a message and touches nothing;
# - takes the working directory's run lock (.snakemake/ipsw9.run.lock, the lock every ipsw9
#   snakemake takes in onstart) and checks that no other snakemake process works there: while
#   a manual or cluster run is active it exits 0 saying so, and unlocks, cleans and runs nothing;
# - ends the jobs a killed earlier run left (each job runs in a process group of its own, recorded
#   under .snakemake/ipsw9.jobs/; src/ipsw9/jobgroups.py) before repairing, and logs one line;
# - repairs what an interrupted run left (incomplete outputs are rerun, stale locks removed),
#   then runs `snakemake --cores N` with the project's rerun triggers (mtime, params, input, code:
#   a changed input file or config value reruns only the rules downstream of it);
# - writes a dated log under results/logs/scheduled/;
# - the report is a rule downstream of every chapter, so it is rebuilt only when something changed;
# - exits non-zero when the run fails.
set -uo pipefail

CORES="${IPSW9_CORES:-2}"
WORKDIR="$(pwd)"
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SNAKEFILE="$REPO/Snakefile"
EXTRA=()
while [ $# -gt 0 ]; do
    case "$1" in
        --cores) CORES="$2"; shift 2 ;;
        --workdir) WORKDIR="$2"; shift 2 ;;
        --) shift; EXTRA=("$@"); break ;;
        -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
        *) echo "scheduled_run: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
SNAKEMAKE="${SNAKEMAKE:-snakemake}"
PY="${IPSW9_PYTHON:-python3}"
RERUN_TRIGGERS=(mtime params input code)

# Every config file this run reads: the workflow's default, the default profile's, and those
# named by --configfile(s)/--profile in the extra arguments.
CONFIG_FILES=("$REPO/config/config.yaml" "$REPO/profiles/default/config.yaml")
expect=""
for arg in "${EXTRA[@]}"; do
    case "$arg" in
        --configfile=*|--configfiles=*) CONFIG_FILES+=("${arg#*=}"); expect="" ;;
        --profile=*) CONFIG_FILES+=("${arg#*=}/config.yaml"); expect="" ;;
        --configfile|--configfiles) expect=config ;;
        --profile) expect=profile ;;
        -*) expect="" ;;
        *) if [ "$expect" = config ]; then CONFIG_FILES+=("$arg");
           elif [ "$expect" = profile ]; then CONFIG_FILES+=("$arg/config.yaml"); expect=""; fi ;;
    esac
done
for f in "${CONFIG_FILES[@]}"; do
    if [ -f "$f" ] && grep -q "__use_yte__" "$f"; then
        echo "scheduled_run: $f enables YTE templating (__use_yte__): Snakemake would run the" \
             "Python in it before any validation; refused, nothing done." >&2
        exit 2
    fi
done

mkdir -p "$WORKDIR/results/logs/scheduled" "$WORKDIR/.snakemake"
LOCKFILE="$WORKDIR/results/logs/scheduled/.lock"
exec 9>"$LOCKFILE"
if ! flock --nonblock 9; then
    echo "scheduled_run: another run holds $LOCKFILE; nothing done." >&2
    exit 0
fi

# The run lock every ipsw9 snakemake takes in onstart: held here, it keeps manual and cluster
# runs out until this run ends (our snakemake inherits it; IPSW9_RUN_LOCK_HELD tells it so).
RUNLOCK="$WORKDIR/.snakemake/ipsw9.run.lock"
exec 8>>"$RUNLOCK"
if ! flock --nonblock 8; then
    echo "scheduled_run: another ipsw9 run (pid $(head -c 20 "$RUNLOCK")) works in $WORKDIR;" \
         "nothing unlocked, cleaned or run." >&2
    exit 0
fi
echo "$$" >"$RUNLOCK"
# A run still building its DAG (or one started with --nolock) holds no lock yet: look for it.
if busy="$(PYTHONPATH="$REPO/src" "$PY" -m ipsw9.runlock busy "$WORKDIR")"; then :; else
    echo "scheduled_run: another snakemake process (pid $busy) works in $WORKDIR;" \
         "nothing unlocked, cleaned or run." >&2
    exit 0
fi
export IPSW9_RUN_LOCK_HELD="$(cd "$WORKDIR" && pwd -P)"

STAMP="$(date -u +%Y-%m-%dT%H%M%SZ)"
LOG="$WORKDIR/results/logs/scheduled/$STAMP.log"
{
    echo "# ipsw9 scheduled run $STAMP (cores=$CORES, workdir=$WORKDIR)"
    # We hold the run lock and no other snakemake lives here: job processes left by a killed
    # run are orphans (ended first, so none writes after the repair), a snakemake lock left by
    # it is stale, and so are temporary files of atomic writes that a killed job never renamed.
    PYTHONPATH="$REPO/src" "$PY" -m ipsw9.jobgroups recover "$WORKDIR"
    find "$WORKDIR/results" -name '.*.tmp*' -type f -print -delete 2>/dev/null || true
    $SNAKEMAKE -s "$SNAKEFILE" --directory "$WORKDIR" --unlock "${EXTRA[@]}" >/dev/null 2>&1 || true
    $SNAKEMAKE -s "$SNAKEFILE" --directory "$WORKDIR" --cores "$CORES" \
        --rerun-triggers "${RERUN_TRIGGERS[@]}" --rerun-incomplete "${EXTRA[@]}"
} >"$LOG" 2>&1
rc=$?
if [ "$rc" -eq 0 ]; then
    if grep -q "Nothing to be done" "$LOG"; then
        echo "scheduled_run: up to date ($LOG)"
    else
        echo "scheduled_run: updated ($LOG)"
    fi
else
    echo "scheduled_run: FAILED with exit code $rc; see $LOG" >&2
fi
exit "$rc"
