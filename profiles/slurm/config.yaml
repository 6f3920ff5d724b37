# SLURM cluster: `pip install snakemake-executor-plugin-slurm`, then
#   snakemake --profile profiles/slurm
# Set your partition and account below (or override on the command line with
# --default-resources slurm_partition=... slurm_account=...). Each rule's threads and
# resources (mem_mb, runtime) come from the rule itself and become sbatch requests.
executor: slurm
jobs: 100
latency-wait: 60
rerun-triggers: [mtime, params, input, code]
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
retries: 1
default-resources:
  slurm_partition: "compute"
  slurm_account: "my_account"
  mem_mb: 2000
  runtime: 60
# No cpus_per_task here: the SLURM plugin lets that resource override every rule's `threads:`,
# so each job asks for exactly the cores its rule declares.
# Per-rule overrides (uncomment), e.g. more cores and memory for the S-transform tiles:
# set-threads:
#   transform_tile_seismic: 4
# set-resources:
#   transform_tile_seismic:
#     mem_mb: 8000
#     runtime: 120
