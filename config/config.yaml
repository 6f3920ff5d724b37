# Default configuration: the whole pipeline on the embedded default (synthetic) data.
#
# Every key and its default is written once, in workflow/schemas/*.schema.yaml (which documents
# each one); this file holds only what differs from the schema for the default run: nothing.
# Every input path is a config key; its default null means "use the pipeline's seeded generator".
# A config file given with --configfile is merged over this one and validated when the
# Snakefile is parsed.
{}
