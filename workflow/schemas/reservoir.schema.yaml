$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Chapter 5, seismic prediction of reservoir parameters: predict a well log from seismic
  attributes, every method judged by leave-one-well-out, hyperparameters tuned inside the
  training wells (nested) and, for comparison, on the reported score (the chapter's way).
type: object
additionalProperties: false
default: {}
properties:
  attributes:
    description: >
      Table (Parquet or CSV) of well, time, target and attribute columns (input_format table),
      or the Poseidon well file (input_format poseidon). null = the seeded generator.
      Plausibility ranges: time (twt) in [0, 20000] ms, coordinates |x|, |y| <= 1e8 m, target
      and attributes |v| <= 1e12; Poseidon vp, vs, bg_vel in [100, 20000] m/s, rhob in
      [0.5, 6] g/cc, one row per (well, twt) and no gap of more than one resample_ms bin.
    type: [string, "null"]
    default: null
    x-input-file: true
  input_format:
    enum: [table, poseidon]
    default: table
  target:
    description: target column (input_format table)
    type: string
    default: velocity
  well_column:
    type: string
    default: well
  time_column:
    description: two-way time (ms) column
    type: string
    default: time_ms
  features:
    description: attribute columns; null = every other numeric column
    type: [array, "null"]
    items: {type: string}
    default: null
  coordinates:
    description: well easting/northing columns (m), used by local_layer when present
    type: [array, "null"]
    items: {type: string}
    minItems: 2
    maxItems: 2
    default: [x_m, y_m]
  min_samples_per_well:
    type: integer
    minimum: 2
    maximum: 100000
    default: 10
  drop_bad_rows:
    description: >
      false = stop at the first bad value naming file, row and column; true = drop bad rows,
      short wells and constant attributes (logged, listed in dataset.json)
    type: boolean
    default: false
  poseidon:
    type: object
    additionalProperties: false
    default: {}
    properties:
      resample_ms:
        type: number
        exclusiveMinimum: 0
        default: 4.0
      target:
        enum: [vp, vs, rhob]
        default: vp
      attributes:
        type: array
        items:
          enum: [integrated_near, integrated_mid, integrated_far, envelope_near, envelope_mid,
                 envelope_far, bg_vel]
        minItems: 1
        default: [integrated_near, integrated_mid, integrated_far, envelope_mid, bg_vel]
  simulate:
    type: object
    additionalProperties: false
    default: {}
    properties:
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 20050516}
      n_wells: {type: integer, minimum: 3, maximum: 1200, default: 12}
      n_samples: {type: integer, minimum: 30, maximum: 85500, default: 855}
      dt_ms: {type: number, exclusiveMinimum: 0, default: 2.0}
      peak_hz: {type: number, exclusiveMinimum: 0, default: 25.0}
      noise: {type: number, minimum: 0, default: 0.5}
      attributes:
        type: array
        items:
          enum: [impedance, envelope, inst_frequency, cos_inst_phase, integrated_trace,
                 amplitude, quadrature]
        minItems: 1
        default: [impedance, envelope, inst_frequency, cos_inst_phase, integrated_trace,
                  amplitude]
      n_layers: {type: integer, minimum: 1, maximum: 12000, default: 120}
      layer_contrast_m_s: {type: number, minimum: 0, default: 250.0}
      spikes_per_100ms: {type: number, minimum: 0, default: 5.0}
      roughness_m_s: {type: number, minimum: 0, default: 100.0}
  methods:
    type: array
    items:
      enum: [mlr, grnn, rbfn, rbfn_exact, gam, spline, local_layer, stepwise]
    minItems: 1
    uniqueItems: true
    default: [mlr, grnn, rbfn, rbfn_exact, gam, spline, local_layer, stepwise]
  claims:
    description: "the claims ledger's GRNN-vs-RBFN comparison against training points (5.3.2)"
    type: object
    additionalProperties: false
    default: {}
    properties:
      training_sizes: {type: array, items: {type: integer, minimum: 2, maximum: 1000000}, minItems: 2,
                       default: [10, 25, 50, 100, 200, 100000]}
      size_seeds: {type: integer, minimum: 1, maximum: 1000, default: 3}
  criterion:
    description: score the tuning maximises (correlation) or minimises (errors)
    enum: [correlation, l2_error_sigma, l1_error_sigma]
    default: correlation
  tuning:
    type: object
    additionalProperties: false
    default: {}
    properties:
      mlr:
        type: object
        additionalProperties: false
        default: {}
        properties:
          prewhitening: {type: array, items: {type: number, minimum: 0}, minItems: 1,
                         default: [0.0, 0.001, 0.01, 0.1, 1.0]}
      grnn:
        type: object
        additionalProperties: false
        default: {}
        properties:
          sigma: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1,
                  default: [0.25, 0.5, 1.0, 2.0]}
          factors: {type: array, items: {type: number, exclusiveMinimum: 0},
                    default: [0.5, 2.0, 8.0]}
          n_sweeps: {type: integer, minimum: 0, maximum: 1000, default: 1}
      rbfn:
        type: object
        additionalProperties: false
        default: {}
        properties:
          sigma: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1,
                  default: [0.5, 1.0, 2.0]}
          ridge: {type: array, items: {type: number, minimum: 0}, minItems: 1,
                  default: [0.01, 1.0]}
      rbfn_exact:
        description: "the chapter's exact interpolation (5.8), no ridge: only sigma is tuned"
        type: object
        additionalProperties: false
        default: {}
        properties:
          sigma: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1,
                  default: [0.5, 1.0, 2.0]}
      gam:
        type: object
        additionalProperties: false
        default: {}
        properties:
          lam: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1,
                default: [0.01, 0.1, 1.0, 10.0, 100.0, 1000.0]}
          n_splines: {type: integer, minimum: 4, maximum: 1000, default: 10}
          inner:
            description: nested choice of lambda, pygam's GCV on the training wells or an inner LOWO
            enum: [gcv, lowo]
            default: gcv
      spline:
        type: object
        additionalProperties: false
        default: {}
        properties:
          alpha: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 2},
                  minItems: 1, default: [0.15, 0.5, 1.0]}
          beta: {description: "constant beta of phi(z) = z^alpha + beta (5.5.3), tuned with alpha",
                 type: array, items: {type: number}, minItems: 1, default: [0.0, 1.0]}
          prewhitening: {type: number, minimum: 0, default: 0.0}
      local_layer:
        type: object
        additionalProperties: false
        default: {}
        properties:
          alpha: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 2},
                  minItems: 1, default: [0.5, 1.0, 1.5]}
          layer_ms: {type: number, exclusiveMinimum: 0, default: 4.0}
          min_wells: {type: integer, minimum: 1, maximum: 1000, default: 3}
          plane_min_wells: {type: integer, minimum: 3, maximum: 1000, default: 5}
      stepwise:
        type: object
        additionalProperties: false
        default: {}
        properties:
          operator_length: {type: integer, minimum: 1, maximum: 1000, default: 3}
          prewhitening: {type: number, minimum: 0, default: 0.01}
          max_attributes: {type: [integer, "null"], minimum: 1, maximum: 100000, default: null}
