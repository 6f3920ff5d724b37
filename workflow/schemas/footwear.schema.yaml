$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Chapter 2, footwear testing robot (AFTS): elastic-block conditioning (section 2.4), Stewart
  platform paths (2.3) and force control (2.2, 2.5). Lengths in m unless a key says mm.
type: object
additionalProperties: false
default: {}
properties:
  path_file:
    description: >
      Movement path of a heel-toe contact phase (CSV or Parquet; columns t [s], x, y, z [m],
      roll, pitch, yaw [rad]). null = the seeded generator's documented synthetic path.
      Plausibility ranges: 0 <= t <= 3600 s increasing strictly, |x|, |y|, |z| <= 10 m,
      |roll|, |pitch|, |yaw| < pi/2; at least 8 rows.
    type: ["string", "null"]
    default: null
    x-input-file: true
  simulate:
    description: the seeded generator of the synthetic heel-toe path (rule simulate_footwear)
    type: object
    additionalProperties: false
    default: {}
    properties:
      duration_s: {type: number, exclusiveMinimum: 0, default: 0.25}
      samples: {type: integer, minimum: 8, maximum: 10100, default: 101}
      amplitude: {type: number, exclusiveMinimum: 0, default: 1.0}
      heel_toe_length: {type: number, exclusiveMinimum: 0, default: 0.20}
  elastic:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n: {type: integer, minimum: 4, maximum: 5000, default: 50, description: grid intervals per side}
      lam: {type: number, default: 1.0}
      mu: {type: number, exclusiveMinimum: 0, default: 0.5}
      a: {type: number, default: 0.5, description: compression amplitude}
      b: {type: number, default: 0.5, description: ramp slope}
      c: {type: number, default: 0.5, description: shear amplitude}
      convergence_grids:
        type: array
        items: {type: integer, maximum: 4000, minimum: 4}
        minItems: 3
        default: [50, 100, 200, 400]
      fe_grids:
        type: array
        items: {type: integer, maximum: 2000, minimum: 2}
        minItems: 1
        default: [50, 100, 200]
      readings_n: {type: integer, minimum: 4, maximum: 5000, default: 50}
      incompressible_nu:
        description: >
          Poisson's ratios (plane strain, < 0.5) at which cond(A) is computed by bilinear finite
          elements fully integrated (they lock volumetrically as nu -> 0.5) and with B-bar
          (selective reduced integration, locking free)
        type: array
        items: {type: number, minimum: -0.99, exclusiveMaximum: 0.5}
        minItems: 1
        maxItems: 50
        default: [0.3, 0.45, 0.49, 0.499, 0.4999]
      incompressible_n: {type: integer, minimum: 2, maximum: 1000, default: 50, description: FE elements per side of the incompressible study}
      locking_check_n: {type: integer, minimum: 2, maximum: 1000, default: 32, description: FE elements per side of the closed-form locking check}
  sweep:
    type: object
    additionalProperties: false
    default: {}
    properties:
      nu_min: {type: number, minimum: -0.99, maximum: 0.499, default: 0.0}
      nu_max: {type: number, minimum: -0.99, maximum: 0.499, default: 0.45}
      count: {type: integer, minimum: 2, maximum: 1900, default: 19}
      n: {type: integer, minimum: 4, maximum: 5000, default: 50}
  stewart:
    type: object
    additionalProperties: false
    default: {}
    properties:
      geometry:
        type: object
        additionalProperties: false
        default: {}
        properties:
          base_radius: {type: number, exclusiveMinimum: 0, default: 0.40}
          platform_radius: {type: number, exclusiveMinimum: 0, default: 0.25}
          base_half_angle_deg: {type: number, minimum: 0, maximum: 59, default: 12.0}
          platform_half_angle_deg: {type: number, minimum: 0, maximum: 59, default: 8.0}
          neutral_height: {type: number, exclusiveMinimum: 0, default: 0.55}
      origins:
        description: platform-local origins (m); the first is the reference (central) one
        type: array
        minItems: 2
        items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        default: [[0.0, 0.0], [0.05, 0.0], [0.0, 0.05]]
      waypoints: {type: integer, minimum: 3, maximum: 1100, default: 11}
      steps_per_segment: {type: integer, minimum: 4, maximum: 2000, default: 20}
      waypoint_sweep:
        description: waypoint counts for the origin-difference against density study
        type: array
        items: {type: integer, maximum: 10000, minimum: 3}
        default: [6, 11, 21, 41, 81, 161]
      inverse_check_poses: {type: integer, minimum: 1, maximum: 50000, default: 500}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 2005}
  force:
    type: object
    additionalProperties: false
    default: {}
    properties:
      friction: {type: number, exclusiveMinimum: 0, default: 0.3, description: worn platform}
      k_normal: {type: number, exclusiveMinimum: 0, default: 2.0e+5, description: N/m}
      nx: {type: integer, minimum: 2, maximum: 1000, default: 10}
      ny: {type: integer, minimum: 1, maximum: 1000, default: 4}
      samples: {type: integer, minimum: 8, maximum: 4100, default: 41, description: time steps per run}
      probe_points:
        type: array
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        minItems: 1
        default: [0.25, 0.4, 0.6, 0.75]
      probe_step_mm: {type: number, exclusiveMinimum: 0, default: 0.1}
      friction_sweep:
        description: friction coefficients of the platform surface to compare (resurfacing)
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.1, 0.2, 0.3, 0.6, 1.0]
      newton_offset:
        description: start offset from the path (mm for x, y, z; degrees for the angles)
        type: array
        items: {type: number}
        minItems: 6
        maxItems: 6
        default: [1.0, -1.0, 0.5, 0.3, -0.3, 0.3]
      newton_tol: {type: number, exclusiveMinimum: 0, default: 1.0e-3}
      newton_max_iter: {type: integer, minimum: 1, maximum: 3000, default: 30}
      knots:
        description: spline control points per pose variable (x, y, z, roll, pitch, yaw)
        type: array
        items: {type: integer, maximum: 1000, minimum: 2}
        minItems: 6
        maxItems: 6
        default: [6, 5, 7, 5, 6, 5]
      start_sigma: {type: number, exclusiveMinimum: 0, default: 1.0, description: mm and deg}
      max_runs: {type: integer, minimum: 10, maximum: 200000, default: 2000}
      optimisers:
        type: array
        items: {enum: ["nelder-mead", "powell"]}
        minItems: 1
        default: ["nelder-mead", "powell"]
      error_levels:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        default: [0.1, 0.05, 0.02, 0.01]
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 2005}
