# The reservoir chapter on real data: the six Poseidon wells of the GSH/GeoML 2021 seismic
# inversion challenge (data/sources.yaml: poseidon_wells, the original CSV).
#   snakemake --cores 2 reservoir_report --configfile config/reservoir_poseidon.yaml
# Outputs: results/poseidon/reservoir/.  The file has no well coordinates, so the local
# depth-layer estimator (5.6) is skipped (the reason is logged and in summary.json).
run: poseidon
reservoir:
  attributes: poseidon_wells
  input_format: poseidon
  poseidon:
    resample_ms: 4.0
    target: vp
    attributes: [integrated_near, integrated_mid, integrated_far, envelope_mid, bg_vel]
