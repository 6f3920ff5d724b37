# Local runs: `snakemake --profile profiles/default`
cores: 2
rerun-triggers: [mtime, params, input, code]
rerun-incomplete: true
printshellcmds: false
show-failed-logs: true
keep-going: false
default-resources:
  mem_mb: 1000
resources:
  mem_mb: 20000
