$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Chapter 4, equity ranking. Input: at most one of panel / french_industries / sp500_returns
  (all null = the seeded generator `simulate`). Factors of month t are used for returns of t+1.
type: object
additionalProperties: false
default: {}
properties:
  panel:
    description: >
      long panel (Parquet/CSV) with date, asset, return (fraction) and factor columns; returns in
      (-1, 10] (-100 % to +1000 % a month), consecutive months, one row per (month, asset), at
      least 2 assets and 4 months with returns.
    type: [string, "null"]
    default: null
    x-input-file: true
  factors:
    description: factor columns of `panel` to use (null = every other numeric column)
    type: [array, "null"]
    items: {type: string}
    default: null
  french_industries:
    description: >
      a Kenneth French industry portfolio CSV (e.g. 49_Industry_Portfolios.CSV); each table's
      dates consecutive and increasing, returns in (-100, 1000] percent (-99.99 = missing).
    type: [string, "null"]
    default: null
    x-input-file: true
  french_weighting:
    description: value- or equal-weighted industry returns
    enum: [value, equal]
    default: value
  sp500_returns:
    description: >
      the 200-stock S&P 500 monthly return CSV (sp500_rets.csv); sp500_dates consecutive
      increasing YYYY-MM, returns in (-1, 10] (fractions).
    type: [string, "null"]
    default: null
    x-input-file: true
  start:
    description: first month used (YYYY-MM), null = all
    type: [string, "null"]
    pattern: "^[0-9]{4}-[0-9]{2}$"
    default: null
  end:
    description: last month used (YYYY-MM), null = all
    type: [string, "null"]
    pattern: "^[0-9]{4}-[0-9]{2}$"
    default: null
  winsor:
    description: clip the per-month factor z-scores at +-winsor
    type: number
    exclusiveMinimum: 0
    default: 3.0
  simulate:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_assets: {type: integer, minimum: 10, maximum: 6000, default: 60}
      n_factors: {type: integer, minimum: 5, maximum: 3400, default: 34}
      n_months: {type: integer, minimum: 24, maximum: 14900, default: 149}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 20050516}
      n_decaying: {type: integer, minimum: 0, maximum: 1000, default: 3}
      premium: {type: number, minimum: 0, default: 0.012}
      half_life: {type: number, exclusiveMinimum: 0, default: 60.0}
      switch_on: {type: integer, minimum: 1, maximum: 10000, default: 100}
      switch_off: {type: integer, minimum: 1, maximum: 6000, default: 60}
      idio_vol: {type: number, exclusiveMinimum: 0, default: 0.08}
  split:
    type: object
    additionalProperties: false
    default: {}
    properties:
      train_months: {type: [integer, "null"], minimum: 2, maximum: 11300, default: 113}
      test_months: {type: integer, minimum: 2, maximum: 3600, default: 36}
  strategy:
    type: object
    additionalProperties: false
    default: {}
    properties:
      quantile: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.2}
      sell_below: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.4}
      cost_bps: {type: number, minimum: 0, default: 0.0}
  models:
    type: object
    additionalProperties: false
    default: {}
    properties:
      ga:
        type: object
        additionalProperties: false
        default: {}
        properties:
          population: {type: integer, minimum: 2, maximum: 3000, multipleOf: 2, default: 30}
          generations: {type: integer, minimum: 1, maximum: 100000, default: 1000}
          mutation_prob: {type: number, minimum: 0, maximum: 1, default: 0.01}
          bounds: {type: array, items: {type: number}, minItems: 2, maxItems: 2,
                   default: [-1.0, 1.0]}
          seed: {type: integer, minimum: 0, maximum: 4294967295, default: 1}
      nn:
        type: object
        additionalProperties: false
        default: {}
        properties:
          n_inputs: {type: integer, minimum: 1, maximum: 1000, default: 6}
          hidden: {type: integer, minimum: 1, maximum: 1000, default: 2}
          iterations: {type: integer, minimum: 1, maximum: 100000, default: 1000}
          learning_rate: {type: number, exclusiveMinimum: 0, default: 0.1}
          seed: {type: integer, minimum: 0, maximum: 4294967295, default: 1}
      nnls:
        description: constrained least squares on returns (section 4.3.4); no settings
        type: object
        additionalProperties: false
        default: {}
      nnls_rank:
        description: >
          constrained least squares on cross-sectional return ranks (the footnote of section
          4.3.4); no settings
        type: object
        additionalProperties: false
        default: {}
      equal_weight:
        description: every factor weighted alike (the baseline); no settings
        type: object
        additionalProperties: false
        default: {}
  slice_points:
    description: points per coordinate slice of the GA objective (Figure 4.2)
    type: integer
    minimum: 3
    maximum: 4100
    default: 41
  monitor:
    type: object
    additionalProperties: false
    default: {}
    properties:
      detector: {enum: [cusum, page_hinkley], default: cusum}
      shift: {description: IC the detector is tuned to, type: number, exclusiveMinimum: 0,
              default: 0.1}
      threshold: {description: decision interval h (null-sd units), type: number,
                  exclusiveMinimum: 0, default: 8.0}
      window: {description: rolling IC t-statistic window (months), type: integer, minimum: 3, maximum: 2400,
               default: 24}
      t_crit: {type: number, default: 2.0}
      oos_delay: {description: the out-of-sample delay compared against (months),
                  type: integer, minimum: 0, maximum: 2400, default: 24}
      calibration_seeds: {description: "synthetic seeds on which the CUSUM h is calibrated",
                          type: integer, minimum: 1, maximum: 1000, default: 20}
      evaluation_seeds: {description: "fresh synthetic seeds reporting false alarms and delays",
                         type: integer, minimum: 1, maximum: 1000, default: 60}
      thresholds: {description: "grid of decision intervals h searched by the calibration",
                   type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1,
                   default: [4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 12.0, 14.0, 16.0, 20.0]}
      target_false_alarms: {description: "mean noise-factor false alarms per run the calibrated h may give",
                            type: number, minimum: 0, default: 0.5}
  adaptive:
    type: object
    additionalProperties: false
    default: {}
    properties:
      models:
        type: array
        items: {enum: [ga, nn, nnls, nnls_rank, equal_weight]}
        default: [ga, nn, nnls, equal_weight]
      window: {description: rolling window and first expanding window (months),
               type: integer, minimum: 6, maximum: 6000, default: 60}
      refit_every: {type: integer, minimum: 1, maximum: 1000, default: 1}
      ga_generations: {description: GA generations per warm-started monthly refit,
                       type: integer, minimum: 1, maximum: 100000, default: 20}
      nn_iterations: {description: back-propagation steps per warm-started monthly refit,
                      type: integer, minimum: 1, maximum: 100000, default: 100}
      selection_lookback: {type: integer, minimum: 2, maximum: 1200, default: 12}
      selection_measure: {enum: [information_ratio, mean_excess], default: information_ratio}
  overfit:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_candidates: {type: integer, minimum: 2, maximum: 100000, default: 1000}
      pbo_blocks: {type: integer, minimum: 2, maximum: 1600, multipleOf: 2, default: 16}
      spa_reps: {type: integer, minimum: 10, maximum: 100000, default: 1000}
      block_size: {type: integer, minimum: 1, maximum: 1000, default: 6}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 7}
