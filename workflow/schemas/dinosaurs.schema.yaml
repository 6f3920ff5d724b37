$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Chapter 1, dinosaur tails: scaling laws of tail and leg (section 1.2) and the discrete block
  model of the tail (section 1.4).
type: object
additionalProperties: false
properties:
  measurements:
    description: >
      Measurement table (CSV or Parquet): taxon, group (biped | quadruped), tail_length_m,
      leg_length_m, tail_radius_m (> 0); optional total_length_m, mass_kg, source.
      Plausibility ranges (larger is a unit error): tail_length_m <= 100, leg_length_m <= 30,
      tail_radius_m <= 10, total_length_m <= 200, mass_kg <= 1e6.
      null = the seeded allometric generator (rule simulate_dinosaurs).
    type: ["string", "null"]
    default: null
    x-input-file: true
  limbs:
    description: >
      Real limb data, MASSTIMATE's original dino_comparisons.csv (Clade, Taxon, Recon.Method,
      Recon.BM [g], Gait bip/quad, HCFC, HC, FC [mm]) or the dataset name masstimate_limbs. When
      set, rule limb_scaling_dinosaurs fits body mass on femoral circumference per gait (the
      only scaling law of the chapter's kind that public dinosaur data support: no public table
      holds tail lengths). null = not run.
    type: ["string", "null"]
    default: null
    x-input-file: true
  drop_bad_rows:
    description: >
      false = a bad row (missing or non-positive length, unknown group) stops the run naming
      file, row and column; true = such rows are dropped and listed in the log and in
      results/dinosaurs/dropped_rows.parquet.
    type: boolean
    default: false
  simulate:
    type: object
    additionalProperties: false
    default: {}
    properties:
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 2005}
      n_biped: {type: integer, minimum: 4, maximum: 2000, default: 20}
      n_quadruped: {type: integer, minimum: 4, maximum: 2000, default: 20}
      models:
        description: >
          Overrides of the planted per-group model (ipsw9.dinosaurs.data.GroupModel fields:
          a, b, tail_to_leg, log_tail_mean, log_tail_sd, log_r0, rho, sd_radius, sd_leg,
          trunk_to_leg), e.g. {biped: {a: 0.5}}.
        type: object
        additionalProperties: false
        default: {}
        properties:
          biped: {$ref: "#/$defs/model"}
          quadruped: {$ref: "#/$defs/model"}
  scaling:
    type: object
    additionalProperties: false
    default: {}
    properties:
      alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.05}
      n_boot: {type: integer, minimum: 0, maximum: 200000, default: 2000, description: "BCa bootstrap replicates (0 = none)"}
      boot_seed: {type: integer, minimum: 0, maximum: 4294967295, default: 0}
  tail:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_blocks: {type: integer, minimum: 2, maximum: 4000, default: 40}
      n_modes: {type: integer, minimum: 1, maximum: 10, default: 3}
      tip_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1}
      density_kg_m3: {type: number, exclusiveMinimum: 0, default: 1050.0}
      e_bone_pa: {type: number, exclusiveMinimum: 0, default: 2.0e+10}
      e_collagen_pa: {type: number, exclusiveMinimum: 0, default: 1.0e+9}
      joint_fraction: {type: number, minimum: 0, maximum: 1, default: 0.1}
      column_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.35}
      rotary_inertia: {type: boolean, default: true}
      synchrony_band: {type: number, exclusiveMinimum: 0, default: 0.2}
      hip_factors:
        description: "hip-spring multipliers of the claims sweep (1 = default, clamped-like; 0 = hinged)"
        type: array
        items: {type: number, minimum: 0}
        minItems: 1
        default: [1.0, 0.1, 0.01, 0.001, 0.0001, 0.0]
      sweep_column_fractions:
        description: "bone-column fractions of the claims sweep"
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
        minItems: 1
        default: [0.2, 0.35, 0.5]
      convergence_blocks:
        type: array
        items: {type: integer, maximum: 5000, minimum: 2}
        minItems: 1
        default: [10, 20, 40, 80, 160]
      fe_elements: {type: integer, minimum: 4, maximum: 20000, default: 200}
      sim_blocks: {type: integer, minimum: 2, maximum: 1000, default: 10}
      n_strides: {type: number, exclusiveMinimum: 0, default: 8}
      damping_ratio: {type: number, minimum: 0, default: 0.05}
      yaw_amplitude_rad: {type: number, exclusiveMinimum: 0, default: 0.2}
      resonant_yaw_amplitude_rad: {type: number, exclusiveMinimum: 0, default: 0.05}
      resonant_periods: {type: number, exclusiveMinimum: 0, default: 12}
$defs:
  model:
    type: object
    additionalProperties: false
    properties:
      a: {type: number}
      b: {type: number}
      tail_to_leg: {type: number, exclusiveMinimum: 0}
      log_tail_mean: {type: number}
      log_tail_sd: {type: number, exclusiveMinimum: 0}
      log_r0: {type: number}
      rho: {type: number}
      sd_radius: {type: number, exclusiveMinimum: 0}
      sd_leg: {type: number, exclusiveMinimum: 0}
      trunk_to_leg: {type: number, exclusiveMinimum: 0}
