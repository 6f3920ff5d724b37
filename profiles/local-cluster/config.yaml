# A "cluster" on this machine, through snakemake-executor-plugin-cluster-generic: every job is
# submitted as its own detached background process (submit.py) and polled (status.py), exactly as
# a batch scheduler would run it on another node. Used by tests/test_operations.py to prove that
# every rule declares its inputs, outputs and resources.
#   snakemake --profile profiles/local-cluster
executor: cluster-generic
cluster-generic-submit-cmd: "python profiles/local-cluster/submit.py"
cluster-generic-status-cmd: "python profiles/local-cluster/status.py"
jobs: 2
latency-wait: 10
max-status-checks-per-second: 20
seconds-between-status-checks: 2
rerun-triggers: [mtime, params, input, code]
default-resources:
  mem_mb: 1000
