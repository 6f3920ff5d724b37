# Title, report category and opening text of each chapter (used by the overview pages).
dinosaurs:
  category: "1 Dinosaur tails"
  title: "Chapter 1 — Mechanics and dynamics of dinosaur tails"
  intro: >-
    Power laws of tail length, leg length and tail radius for bipeds and quadrupeds (Figure 1.4),
    the beam/pendulum invariant (1.1) against the variance-minimising exponents (1.2, Figure 1.5),
    tests of the two mechanisms, and the discrete block model of the tail (1.11) that the workshop
    stopped before simulating: its natural frequencies against the leg-pendulum frequency.
footwear:
  category: "2 Footwear robot"
  title: "Chapter 2 — Force control for the automated footwear testing system"
  intro: >-
    The elastic-block feasibility study (Navier equations 2.2-2.3, force response matrix 2.5-2.7
    and its conditioning), Stewart platform paths from three origins (Figures 2.2-2.3), and closed-loop
    force control with a stick/slip contact model and spline path parametrisation (2.5).
seismic:
  category: "3 Seismic local spectra"
  title: "Chapter 3 — Seismic image analysis using local spectra"
  intro: >-
    The 2D S-transform (3.1) of a seismic section into a cube of local spectra, spectral peaks by
    Gaussian subtraction and the methods the workshop compared, a classified pseudosection, and
    layer/edge detection tested against a surrogate null.
  figures:
    fig_denoise:
      title: "Denoising from local spectra"
      subcategory: "Denoising"
    fig_transform_comparison:
      title: "Alternative transforms scored"
      subcategory: "Transforms"
equity:
  category: "4 Equity ranking"
  title: "Chapter 4 — Adaptive statistical evaluation tools for equity ranking models"
  intro: >-
    Factor ranking models (genetic algorithm, neural network, constrained least squares) with
    top-quintile backtests (Figures 4.1-4.5), and the client's question: walk-forward
    re-estimation, rolling-window model selection, factor monitoring and overfitting controls.
reservoir:
  category: "5 Reservoir prediction"
  title: "Chapter 5 — Seismic prediction of reservoir parameters"
  intro: >-
    Well-log velocity predicted from seismic attributes by multilinear regression, GRNN, the RBF
    network (exact interpolation, and with a ridge: kernel ridge regression),
    GAM, spline interpolation, a local layer estimator and stepwise attribute selection, each scored
    by leave-one-well-out cross-validation with hyperparameters tuned inside the training wells.
