# Default configuration: the whole pipeline on the embedded default (synthetic) data.
# Every input path is a config key; null means "use the pipeline's seeded generator".
# Validated against workflow/schemas/*.schema.yaml when the Snakefile is parsed.

dinosaurs: {}

footwear: {}

seismic: {}

equity: {}

reservoir: {}
