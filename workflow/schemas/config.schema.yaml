$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Top-level configuration of ipsw9. Each chapter's section is validated against
  workflow/schemas/<chapter>.schema.yaml. Unknown keys are errors.
type: object
additionalProperties: false
properties:
  dinosaurs:
    type: object
    default: {}
  footwear:
    type: object
    default: {}
  seismic:
    type: object
    default: {}
  equity:
    type: object
    default: {}
  reservoir:
    type: object
    default: {}
  run:
    description: >
      Name of this run. null: outputs go to results/ (the default run); a name puts every output
      of the run (tables, figures, logs, benchmarks, report) under results/<run>/, so runs on
      different data never overwrite each other.
    type: ["string", "null"]
    pattern: "^[a-z0-9][a-z0-9_-]{0,39}$"
    not:
      enum: [dinosaurs, footwear, seismic, equity, reservoir, logs, benchmarks, figures]
    default: null
  data:
    description: Where the public datasets of data/sources.yaml are found or fetched.
    type: object
    additionalProperties: false
    default: {}
    properties:
      mirror:
        description: >
          Local folder holding copies of the datasets (laid out as in data/sources.yaml's
          `mirror` paths), looked in before downloading. null: ../shared/data next to the
          repository when that folder exists, else no mirror.
        type: ["string", "null"]
        default: null
      raw_dir:
        description: Folder the datasets are fetched into (relative to the working directory).
        type: string
        default: data/raw
