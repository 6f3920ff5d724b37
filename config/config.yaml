# Default configuration: the whole pipeline on the embedded default (synthetic) data.
# Every input path is a config key; null means "use the pipeline's seeded generator".
# Validated against workflow/schemas/*.schema.yaml when the Snakefile is parsed.

dinosaurs:
  measurements: null        # CSV/Parquet table; null = seeded allometric generator
  drop_bad_rows: false      # true: drop (and log) bad rows instead of stopping
  simulate: {seed: 2005, n_biped: 20, n_quadruped: 20}
  scaling: {alpha: 0.05, n_boot: 2000, boot_seed: 0}
  tail: {n_blocks: 40, n_modes: 3, convergence_blocks: [10, 20, 40, 80, 160], fe_elements: 200,
         sim_blocks: 10, n_strides: 8}

footwear:
  path_file: null   # heel-toe path (t, x, y, z, roll, pitch, yaw); null = seeded generator

seismic:
  image: null            # .npy or SEG-Y section (rows = samples, columns = traces); null = synthetic
  sample_interval: 0.004 # s per row (or m, with sample_unit: m)
  sample_unit: s
  trace_spacing: 25.0    # m per column
  crop: null             # [row0, row1, col0, col1]
  decimate: [1, 1]
  simulate: {shape: [160, 256], seed: 0, snr_db: 10.0, n_units: 5, wavelet_peak: 0.09}
  transform: {gamma: 1.0, ky_max: 0.25, n_ky: 41, kx_max: 0.1, n_kx: 9, n_tiles: 4, memory_mb: 256, phase: false}
  peaks: {n_peaks: 4, method: subtraction, pick_sig: 1.5}
  comparison: {n_spectra: 400, n_lsq: 20, noise: 0.02, seed: 1}
  classes: {n_classes: 6, seed: 0}
  layers: {n_surrogates: 19, half_window: 6, lateral: 16, correction: none, alpha: 0.05, tolerance: 4.0, seed: 2,
           lags: [1, 2, 4, 8, 16]}
  sparse: {n_sd: 5.0}

equity:
  panel: null             # long panel (date, asset, return, factors); null = seeded generator
  french_industries: null # or e.g. ../shared/data/equity/49_Industry_Portfolios.CSV
  sp500_returns: null     # or e.g. ../shared/data/equity/sp500_rets.csv
  split: {train_months: 113, test_months: 36}
  strategy: {quantile: 0.2, sell_below: 0.4, cost_bps: 0.0}
  models:
    ga: {population: 30, generations: 1000, mutation_prob: 0.01}
    nn: {n_inputs: 6, hidden: 2, iterations: 1000, learning_rate: 0.1}

reservoir:
  attributes: null   # null: seeded generator (12 wells, 855 samples); or a table / Poseidon file
  methods: [mlr, grnn, rbfn, rbfn_exact, gam, spline, local_layer, stepwise]
