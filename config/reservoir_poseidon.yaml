# Optional: the reservoir chapter on real data, the six Poseidon wells of the GeoML 2021
# seismic inversion challenge (../shared/data/wells/PROVENANCE.md), read in place.
#   snakemake --cores 2 --configfile config/reservoir_poseidon.yaml reservoir
# The path is relative to the working directory (the repository root); the wells have no
# coordinates in this file, so the local depth-layer estimator is not run.
reservoir:
  attributes: ../shared/data/wells/poseidon_gitc2021_input_label_04-22_3.csv
  input_format: poseidon
  poseidon:
    resample_ms: 4.0
    target: vp
    attributes: [integrated_near, integrated_mid, integrated_far, envelope_mid, bg_vel]
  methods: [mlr, grnn, rbfn, rbfn_exact, gam, spline, stepwise]
