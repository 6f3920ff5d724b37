# Small, fast configuration for the end-to-end test (snakemake --configfile config/test.yaml).

dinosaurs:
  simulate: {seed: 7, n_biped: 12, n_quadruped: 12}
  scaling: {n_boot: 300}
  tail: {n_blocks: 20, convergence_blocks: [10, 80], fe_elements: 60, sim_blocks: 6,
         n_strides: 4, resonant_periods: 4}

footwear:
  simulate: {samples: 41}
  elastic: {n: 16, convergence_grids: [16, 32, 64], fe_grids: [16, 32], readings_n: 16,
            incompressible_n: 16, locking_check_n: 16}
  sweep: {count: 5, n: 16}
  stewart: {waypoints: 6, steps_per_segment: 8, inverse_check_poses: 50,
            waypoint_sweep: [6, 11, 21]}
  force: {samples: 21, nx: 6, ny: 3, probe_points: [0.4, 0.6], max_runs: 120,
          newton_max_iter: 10, knots: [3, 3, 4, 3, 4, 3], friction_sweep: [0.1, 0.6]}

seismic:
  simulate: {shape: [64, 96], seed: 0, snr_db: 10.0}
  transform: {ky_max: 0.25, n_ky: 17, kx_max: 0.1, n_kx: 5, n_tiles: 2, memory_mb: 128}
  comparison: {n_spectra: 60, n_lsq: 5}
  layers: {n_surrogates: 2, half_window: 3, lateral: 8, lags: [1, 2, 4, 8]}
  denoise: {shape: [32, 48], snrs: [0.0, 10.0], n_seeds: 4, n_calibration_seeds: 1,
            st_lambda: [3.0], st_width: [2.0], st_threshold_lambda: [1.5], fk_lambda: [2.0],
            wavelet_lambda: [1.0], curvelet_lambda: [1.0]}
  transforms: {n_planted: 20, planted_size: 32, n_surrogates: 1}

equity:
  simulate: {n_assets: 40, n_factors: 12, n_months: 89, switch_on: 50, switch_off: 30}
  split: {train_months: 65, test_months: 24}
  models:
    ga: {generations: 100}
    nn: {iterations: 300}
  slice_points: 11
  adaptive: {window: 36, ga_generations: 10, nn_iterations: 30}
  overfit: {n_candidates: 100, pbo_blocks: 10, spa_reps: 100}

reservoir:
  simulate:
    n_wells: 6
    n_samples: 360
  tuning:
    mlr: {prewhitening: [0.0, 0.01]}
    grnn: {sigma: [0.5, 1.0], factors: [2.0], n_sweeps: 1}
    rbfn: {sigma: [1.0, 2.0], ridge: [1.0]}
    gam: {lam: [1.0, 100.0], n_splines: 8}
    spline: {alpha: [0.15, 1.0]}
    local_layer: {alpha: [1.0]}
