# The dinosaur chapter with the real limb data public sources hold: MASSTIMATE's body masses and
# femoral circumferences (data/sources.yaml: masstimate_limbs, the original CSV).  No public table
# gives tail lengths or radii, so the tail analyses still use the seeded generator; the real data
# test the chapter's scaling question (one law for bipeds and quadrupeds?) on mass against femur
# circumference.
#   snakemake --cores 2 dinosaurs_report --configfile config/dinosaurs_limbs.yaml
# Outputs: results/limbs/dinosaurs/ (limb_scaling.parquet, limb_tests.parquet, the figure).
run: limbs
dinosaurs:
  limbs: masstimate_limbs
