# Optional: the seismic chapter on real data, F3 Netherlands inline 362
# (../shared/data/seismic/PROVENANCE.md), read in place; run from the repository root:
#   snakemake --cores 2 --configfile config/seismic_f3.yaml seismic
seismic:
  image: ../shared/data/seismic/f3_inline362/f3_inline362.npy
  crop: [100, 420, 200, 712]
