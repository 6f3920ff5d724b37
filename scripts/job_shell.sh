#!/usr/bin/env bash
# The shell of every ipsw9 job: workflow/rules/runlock.smk makes it Snakemake's shell executable,
# so Snakemake runs each job as `job_shell.sh -c "set -euo pipefail; <the rule's command>"`.
#
# It puts the job in a process group (a session) of its own, records that group as
# .snakemake/ipsw9.jobs/<host>.<pgid> (line 1: the run's $IPSW9_RUN) and then becomes the job's
# bash under the same pid, so Snakemake waits for and signals it as before.  After a kill -9 of
# Snakemake the job and everything it started stay in that group: the next run finds the record
# and ends the whole group before its first job (ipsw9.jobgroups.end_leftover_jobs).  Every
# process of the group carries IPSW9_JOB_GROUP=<pgid>:<start time>, also in the record (line 2),
# so a stale record whose id was reused never names another job's group.
export IPSW9_JOB_GROUP="$$:${EPOCHREALTIME:-$RANDOM$RANDOM}"
jobs_dir="$PWD/.snakemake/ipsw9.jobs"
if mkdir -p "$jobs_dir" 2>/dev/null; then
    printf '%s\n%s\n' "${IPSW9_RUN:-}" "$IPSW9_JOB_GROUP" >"$jobs_dir/$HOSTNAME.$$" 2>/dev/null || true
fi
# Snakemake's child is never a process-group leader, so setsid(2) succeeds without a fork and the
# group's id is our pid ($$, as recorded).
if command -v setsid >/dev/null 2>&1; then
    exec setsid "$BASH" "$@"
fi
exec "${IPSW9_PYTHON:-python3}" -c \
    'import os, sys; os.setsid(); os.execv(sys.argv[1], sys.argv[1:])' "$BASH" "$@"
