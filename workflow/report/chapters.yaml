# Title, report category and opening text of each chapter (used by the overview pages).
dinosaurs:
  category: "1 Dinosaur tails"
  title: "Chapter 1 — Mechanics and dynamics of dinosaur tails"
  intro: >-
    Power laws of tail length, leg length and tail radius for bipeds and quadrupeds (Figure 1.4),
    the beam/pendulum invariant (1.1) against the variance-minimising exponents (1.2, Figure 1.5),
    tests of the two mechanisms, and the discrete block model of the tail (1.11) that the workshop
    stopped before simulating: its natural frequencies against the leg-pendulum frequency.
  figures:
    fig_1_4:
      title: "1.4 tail length on leg length, OLS and SMA lines"
      subcategory: "Scaling laws (1.2)"
    fig_1_5:
      title: "1.5 invariant (1.1) against the optimal expression (1.2)"
      subcategory: "Scaling laws (1.2)"
    fig_limb_scaling:
      title: "real limb data: body mass on femur circumference"
      subcategory: "Scaling laws (1.2)"
    fig_tail_modes:
      title: "natural modes of the block model (1.11)"
      subcategory: "Block model of the tail (1.4)"
    fig_frequency_ratio:
      title: "tail frequencies over the leg pendulum"
      subcategory: "Block model of the tail (1.4)"
    fig_tail_simulation:
      title: "tail driven by the hip (nonlinear)"
      subcategory: "Block model of the tail (1.4)"
footwear:
  category: "2 Footwear robot"
  title: "Chapter 2 — Force control for the automated footwear testing system"
  intro: >-
    The elastic-block feasibility study (Navier equations 2.2-2.3, force response matrix 2.5-2.7
    and its conditioning), Stewart platform paths from three origins (Figures 2.2-2.3), and closed-loop
    force control with a stick/slip contact model and spline path parametrisation (2.5).
  figures:
    fig_2_2:
      title: "2.2 platform origins"
      subcategory: "Stewart platform (2.3)"
    fig_2_3:
      title: "2.3 platform path, kinks and origins"
      subcategory: "Stewart platform (2.3)"
    fig_2_4:
      title: "2.4 elastic block, three bottom cases"
      subcategory: "Elastic block (2.4)"
    fig_2_5:
      title: "2.5 forces barely follow the bottom conditions"
      subcategory: "Elastic block (2.4)"
    fig_2_4_convergence:
      title: "2.4 grid convergence and FE check"
      subcategory: "Elastic block (2.4)"
    fig_2_4_cond_sweep:
      title: "2.4 conditioning against Poisson's ratio"
      subcategory: "Elastic block (2.4)"
    fig_2_6_2_7:
      title: "2.6/2.7 spline parametrisation of the path"
      subcategory: "Force control (2.2, 2.5)"
    fig_2_2_force_control:
      title: "2.2/2.5 force control on the simulated robot"
      subcategory: "Force control (2.2, 2.5)"
    fig_2_verdict:
      title: "Table: what reproduced and what did not"
      subcategory: "Verdict"
seismic:
  category: "3 Seismic local spectra"
  title: "Chapter 3 — Seismic image analysis using local spectra"
  intro: >-
    The 2D S-transform (3.1) of a seismic section into a cube of local spectra, spectral peaks by
    Gaussian subtraction and the methods the workshop compared, a classified pseudosection, and
    layer/edge detection tested against a surrogate null.
  figures:
    fig_3_2_local_spectrum:
      title: "Figure 3.2: a local spectrum"
      subcategory: "3.3 Local spectra"
    fig_3_3_subtraction:
      title: "Figure 3.3: Gaussian subtraction"
      subcategory: "3.4 Spectral peaks"
    fig_peak_methods:
      title: "Peak methods on planted spectra"
      subcategory: "3.4 Spectral peaks"
    peak_methods_table:
      title: "Table: peak methods on planted spectra (scores and costs)"
      subcategory: "3.4 Spectral peaks"
    fig_pseudosection:
      title: "Pseudosection"
      subcategory: "3.2 Pseudosection"
    fig_layers:
      title: "Layer and edge detection"
      subcategory: "3.5 Edge detection"
    fig_sparse:
      title: "Band-limited voices"
      subcategory: "3.6 Computing the transform"
    fig_denoise:
      title: "Denoising from local spectra"
      subcategory: "3.2 Denoising"
    fig_transform_comparison:
      title: "Alternative transforms scored"
      subcategory: "3.6 Other transforms"
equity:
  category: "4 Equity ranking"
  title: "Chapter 4 — Adaptive statistical evaluation tools for equity ranking models"
  intro: >-
    Factor ranking models (genetic algorithm, neural network, constrained least squares) with
    top-quintile backtests (Figures 4.1-4.5), and the client's question: walk-forward
    re-estimation, rolling-window model selection, factor monitoring and overfitting controls.
  figures:
    fig_4_1: {title: "Figure 4.1: factor weights of the genetic algorithm",
              subcategory: "1 Static split (Figures 4.1-4.5)"}
    fig_4_2: {title: "Figure 4.2: slices of the GA objective through its optimum",
              subcategory: "1 Static split (Figures 4.1-4.5)"}
    fig_4_3: {title: "Figure 4.3: factor weights of the constrained least squares",
              subcategory: "1 Static split (Figures 4.1-4.5)"}
    fig_4_4: {title: "Figure 4.4: test-period returns of the ranking models",
              subcategory: "1 Static split (Figures 4.1-4.5)"}
    fig_4_5: {title: "Figure 4.5: test-period performance measures per model",
              subcategory: "1 Static split (Figures 4.1-4.5)"}
    fig_4_6: {title: "Figure 4.6: factor monitor (rolling IC and CUSUM alarms)",
              subcategory: "2 Adaptive evaluation (Figures 4.6-4.8)"}
    fig_4_7: {title: "Figure 4.7: walk-forward refits and rolling model selection",
              subcategory: "2 Adaptive evaluation (Figures 4.6-4.8)"}
    fig_4_8: {title: "Figure 4.8: probability of backtest overfitting (CSCV)",
              subcategory: "2 Adaptive evaluation (Figures 4.6-4.8)"}
reservoir:
  category: "5 Reservoir prediction"
  title: "Chapter 5 — Seismic prediction of reservoir parameters"
  intro: >-
    Well-log velocity predicted from seismic attributes by multilinear regression, GRNN, the RBF
    network (exact interpolation, and with a ridge: kernel ridge regression),
    GAM, spline interpolation, a local layer estimator and stepwise attribute selection, each scored
    by leave-one-well-out cross-validation with hyperparameters tuned inside the training wells.
  figures:
    fig_5_9_attribute_scatter: {title: "Figure 5.9: target against each attribute",
                                subcategory: "1 Data"}
    fig_5_5_best_worst_logs: {title: "Figures 5.5-5.13: best and worst well of each method",
                              subcategory: "2 Leave-one-well-out predictions"}
    fig_correlation_by_well: {title: "Per-well correlation of every method, ours vs the proceedings",
                              subcategory: "2 Leave-one-well-out predictions"}
    fig_validation_curve: {title: "Stepwise attribute selection: validation-error curve",
                           subcategory: "3 Attribute selection and the local estimator"}
    fig_5_14_local_layer_plane: {title: "Figures 5.14-5.15: local depth-layer estimator in the plane",
                                 subcategory: "3 Attribute selection and the local estimator"}
    fig_5_16_local_layer_log: {title: "Figure 5.16: local depth-layer estimator, held-out log",
                               subcategory: "3 Attribute selection and the local estimator"}
