# The seismic chapter on real data: F3 Netherlands inline 362 (data/sources.yaml: f3_inline362,
# the original OpendTect ASCII export; fetched into data/raw/ on first use).
#   snakemake --cores 2 seismic_report --configfile config/seismic_f3.yaml
# Outputs: results/f3/seismic/ (report: results/f3/seismic/report.html).
run: f3
seismic:
  image: f3_inline362
  sample_interval: 0.004   # 4 ms
  trace_spacing: 25.0      # m (F3 bins are 25 m x 25 m)
  # 0.4-1.68 s, crosslines 500-1011: the layered and prograding (clinoform) interval, below the
  # noisy top 100 ms and above the salt diapir.
  crop: [100, 420, 200, 712]
