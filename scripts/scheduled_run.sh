#!/usr/bin/env bash
# Scheduled (cron/systemd) rerun of the ipsw9 pipeline.
#
#   scripts/scheduled_run.sh [--cores N] [--workdir DIR] [-- extra snakemake args]
#
# - takes an exclusive lock (flock) so overlapping invocations never run together: a second one
#   exits 0 at once with a message and touches nothing;
# - repairs what an interrupted run left (incomplete outputs are rerun, stale locks removed),
#   then runs `snakemake --cores N` with the project's rerun triggers (mtime, params, input, code:
#   a changed input file or config value reruns only the rules downstream of it);
# - writes a dated log under results/logs/scheduled/;
# - the report is a rule downstream of every chapter, so it is rebuilt only when something changed;
# - exits non-zero when the run fails.
set -uo pipefail

CORES="${IPSW9_CORES:-2}"
WORKDIR="$(pwd)"
SNAKEFILE="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/Snakefile"
EXTRA=()
while [ $# -gt 0 ]; do
    case "$1" in
        --cores) CORES="$2"; shift 2 ;;
        --workdir) WORKDIR="$2"; shift 2 ;;
        --) shift; EXTRA=("$@"); break ;;
        -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
        *) echo "scheduled_run: unknown argument '$1'" >&2; exit 2 ;;
    esac
done
SNAKEMAKE="${SNAKEMAKE:-snakemake}"
RERUN_TRIGGERS=(mtime params input code)

mkdir -p "$WORKDIR/results/logs/scheduled"
LOCKFILE="$WORKDIR/results/logs/scheduled/.lock"
exec 9>"$LOCKFILE"
if ! flock --nonblock 9; then
    echo "scheduled_run: another run holds $LOCKFILE; nothing done." >&2
    exit 0
fi

STAMP="$(date -u +%Y-%m-%dT%H%M%SZ)"
LOG="$WORKDIR/results/logs/scheduled/$STAMP.log"
{
    echo "# ipsw9 scheduled run $STAMP (cores=$CORES, workdir=$WORKDIR)"
    # We hold the flock, so no other snakemake of ours runs here: a lock left by a killed run is
    # stale, and so are temporary files of atomic writes that a killed job never renamed.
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
