# Small, fast configuration for the end-to-end test (snakemake --configfile config/test.yaml).

dinosaurs: {}

footwear: {}

seismic: {}

equity: {}

reservoir: {}
