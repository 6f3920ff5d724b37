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
