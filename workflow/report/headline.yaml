# Headline numbers of each chapter's overview page (rendered by ipsw9.overview): the numbers a
# referee of the field reads first, each shown as `estimate [95 % CI] unit` beside what the
# proceedings print for it and the verdict of the claim it bears on.
#
# One list per chapter; each entry has exactly these five fields:
#   label        what the number is, in the field's words
#   key          dot path in results/<chapter>/summary.json's "headline": a number, or a mapping
#                with estimate, ci_low, ci_high (no path segment contains a dot)
#   unit         physical unit, or a short kind ("%", "dimensionless", "p-value", "F1", "Pearson r")
#   proceedings  what the proceedings print for the same quantity, transcribed, with section /
#                figure / equation; null where they print nothing comparable
#   claim        claim_id of results/<chapter>/claims.parquet whose verdict this number bears on;
#                null if none
# Checked against a run of config/test.yaml by tests/test_headline.py.  Numbers come from the
# summary only: nothing here is a result.

dinosaurs:
  - label: "Variance-minimising exponent a of L_tail in (1.2), bipeds"
    key: exponents_1_2.biped.a
    unit: dimensionless
    proceedings: "0.45 (eq. 1.2, section 1.2)"
    claim: eq-1.2-biped
  - label: "Variance-minimising exponent b of R_tail in (1.2), bipeds"
    key: exponents_1_2.biped.b
    unit: dimensionless
    proceedings: "0.39 (eq. 1.2, section 1.2)"
    claim: eq-1.2-biped
  - label: "Variance-minimising exponent a of L_tail in (1.2), quadrupeds"
    key: exponents_1_2.quadruped.a
    unit: dimensionless
    proceedings: "0.23 (eq. 1.2, section 1.2)"
    claim: eq-1.2-quadruped
  - label: "Variance-minimising exponent b of R_tail in (1.2), quadrupeds"
    key: exponents_1_2.quadruped.b
    unit: dimensionless
    proceedings: "0.69 (eq. 1.2, section 1.2)"
    claim: eq-1.2-quadruped
  - label: "Tail length on leg length, bipeds: SMA slope (exact interval)"
    key: tail_on_leg.biped.sma_tail_on_leg.exact.slope
    unit: "log–log slope"
    proceedings: "tail typically twice the leg length, i.e. proportional (slope 1) (section 1.2, Figure 1.4)"
    claim: fig-1.4
  - label: "Tail length on leg length, quadrupeds: SMA slope (exact interval)"
    key: tail_on_leg.quadruped.sma_tail_on_leg.exact.slope
    unit: "log–log slope"
    proceedings: "tail on average a further 40 % longer than the bipeds', i.e. proportional (slope 1) (section 1.2, Figure 1.4)"
    claim: fig-1.4
  - label: "Common SMA elevation of bipeds and quadrupeds (tail length at equal leg length): test"
    key: tests_p_value.all.sma_common_elevation.p_value
    unit: p-value
    proceedings: "quadrupeds' tails an additional 40 % longer on average (section 1.2, Figure 1.4)"
    claim: fig-1.4
  - label: "Beam/pendulum invariant (1.1) against the fitted (1.2), bipeds: F test"
    key: tests_p_value.biped.F_beam_pendulum_1_1.p_value
    unit: p-value
    proceedings: "“the beam/pendulum model is not reflected in the sample” (section 1.2, Figure 1.5)"
    claim: fig-1.5
  - label: "Beam/pendulum invariant (1.1) against the fitted (1.2), quadrupeds: F test"
    key: tests_p_value.quadruped.F_beam_pendulum_1_1.p_value
    unit: p-value
    proceedings: "“the beam/pendulum model is not reflected in the sample” (section 1.2, Figure 1.5)"
    claim: fig-1.5
  - label: "Cantilever balance L_tail^(2/3) R_tail^(1/3) / L_leg = const against the fitted (1.2), bipeds: LR test"
    key: tests_p_value.biped.LR_cantilever.p_value
    unit: p-value
    proceedings: "cantilever expression “similar” to (1.2) for bipeds (section 1.2, Figure 1.6)"
    claim: 1.2-cantilever-bipeds
  - label: "First tail-mode frequency over leg-pendulum frequency f_tail,1 / f_leg, bipeds (geometric mean)"
    key: frequency_ratio.biped.geomean_ratio_mode1
    unit: dimensionless
    proceedings: null
    claim: 1.5-balance-not-locomotion
  - label: "Block model (1.11) against a finite-element tapered beam: largest relative error of the natural frequencies"
    key: block_model_convergence.max_relative_error_tapered_vs_fe
    unit: relative error
    proceedings: null
    claim: eq-1.10-block-model

footwear:
  - label: "cond(A) of the elastic block's force-response matrix, finite differences extrapolated to zero grid spacing (Richardson)"
    key: cond_A_richardson
    unit: dimensionless
    proceedings: "147.7 (section 2.4, 50 × 50 finite-difference grid)"
    claim: 2.4-cond
  - label: "cond(A), finite differences on the configured grid (intervals per side: cond_A_fd.n)"
    key: cond_A_fd.value
    unit: dimensionless
    proceedings: "147.7 (section 2.4, 50 × 50 finite-difference grid)"
    claim: 2.4-cond
  - label: "cond(A), finite elements on the finest grid (second method)"
    key: cond_A_fe_finest
    unit: dimensionless
    proceedings: "147.7 (section 2.4)"
    claim: 2.4-cond
  - label: "cond(A) of the reading of section 2.4 whose A is closest to the printed A"
    key: closest_reading.cond
    unit: dimensionless
    proceedings: "147.7 (section 2.4)"
    claim: 2.4-readings
  - label: "Relative (Frobenius) distance of that closest reading's A from the printed A"
    key: closest_reading.rel_distance
    unit: relative error
    proceedings: "printed A = [[-0.0053, 0.5768, 0.2845], [-0.0147, 0.0041, -0.0099], [0.0112, 0.2845, 0.1426]] (section 2.4)"
    claim: eq-2.4-A
  - label: "Largest difference between the platform paths from the three origins, position variables"
    key: stewart_max_origin_difference_mm
    unit: mm
    proceedings: "not more than 0.002 mm for any given position variable (section 2.3, Figure 2.3b)"
    claim: 2.3-origins
  - label: "Largest difference between the platform paths from the three origins, angles"
    key: stewart_max_origin_difference_deg
    unit: "°"
    proceedings: null
    claim: 2.3-origins
  - label: "Largest turn of the path tangent at a way-point (kink)"
    key: stewart_max_kink_deg
    unit: "°"
    proceedings: "kinks at the way-points, no angle given (section 2.3, Figure 2.3a)"
    claim: fig-2.3-kinks
  - label: "Largest force/moment change after 0.1 mm moves and back, shoe slipping"
    key: force.slip.max_irreversibility_percent
    unit: "%"
    proceedings: "as much as 5 % (section 2.2)"
    claim: 2.2-irreversible
  - label: "Largest force/moment change after 0.1 mm moves and back, no slip (baseline)"
    key: force.no_slip.max_irreversibility_percent
    unit: "%"
    proceedings: null
    claim: 2.2-irreversible

seismic:
  - label: "Gaussian subtraction: share of planted spectra whose dominant peak is found"
    key: peak_methods.gaussian_subtraction.dominant_found
    unit: fraction
    proceedings: "“the most successful” of the five methods (section 3.4)"
    claim: 3.4-subtraction
  - label: "k-means clustering: share of planted spectra whose dominant peak is found"
    key: peak_methods.kmeans.dominant_found
    unit: fraction
    proceedings: "“failed for computational reasons” (section 3.4)"
    claim: 3.4-subtraction
  - label: "Least squares over a sum of Gaussians: share of planted spectra whose dominant peak is found"
    key: peak_methods.lsq_gaussians.dominant_found
    unit: fraction
    proceedings: "“failed because of high computational costs” (section 3.4)"
    claim: 3.4-lsq-cost
  - label: "1-D slices: share of planted spectra whose dominant peak is found"
    key: peak_methods.slices_1d.dominant_found
    unit: fraction
    proceedings: "failed: “one-dimensional slices do not uniquely identify two-dimensional peaks” (section 3.4)"
    claim: 3.4-slices-duplicate
  - label: "Gaussian subtraction: recall of the planted secondary peaks"
    key: peak_methods.gaussian_subtraction.secondary_recall
    unit: fraction
    proceedings: null
    claim: 3.4-subtraction
  - label: "Appendix pick/gaus1 ported literally: recall of the planted secondary peaks"
    key: peak_methods.pick_gaus1_literal.secondary_recall
    unit: fraction
    proceedings: null
    claim: 3.9-appendix-pick
  - label: "Layer-boundary F1 against the planted boundaries, spectral peak attributes alone (the chapter's idea)"
    key: boundary_f1_by_features.spectral
    unit: F1
    proceedings: null
    claim: 3.5-spectral-edges
  - label: "Layer-boundary F1, plain trace attributes (baseline)"
    key: boundary_f1_by_features.trace
    unit: F1
    proceedings: null
    claim: 3.5-spectral-edges
  - label: "Layer-boundary F1 of the configured detector (seismic.layers.features; default: spectral and trace combined)"
    key: boundary_scores.f1
    unit: F1
    proceedings: null
    claim: 3.5-spectral-edges
  - label: "Lateral correlation of the dominant wavenumber 4 traces apart, against phase-randomised surrogates"
    key: lateral_correlation_z_lag4_wavenumber
    unit: "z-score"
    proceedings: "“there should be quite a high level of correlation” (section 3.5)"
    claim: 3.5-continuity
  - label: "Band-limited (coarse-voice) S-transform: samples of the full transform per sample kept"
    key: sparse_redundancy_ratio
    unit: dimensionless
    proceedings: null
    claim: 3.6-band-limited
  - label: "Band-limited S-transform: share of pixels whose dominant peak agrees within one voice step"
    key: sparse_dominant_agreement_within_one_step
    unit: fraction
    proceedings: null
    claim: 3.6-band-limited

equity:
  - label: "Genetic optimisation: out-of-sample information ratio over the equal-weighted index"
    key: test_metrics.ga.information_ratio
    unit: "IR (annualised)"
    proceedings: "outperforms the index out of sample; values only plotted (section 4.4, Figures 4.4–4.5)"
    claim: fig-4.4-ga
  - label: "Neural network: out-of-sample information ratio over the equal-weighted index"
    key: test_metrics.nn.information_ratio
    unit: "IR (annualised)"
    proceedings: "outperforms the index out of sample; values only plotted (section 4.4, Figures 4.4–4.5)"
    claim: fig-4.4-nn
  - label: "Constrained least squares: out-of-sample information ratio over the equal-weighted index"
    key: test_metrics.nnls.information_ratio
    unit: "IR (annualised)"
    proceedings: "outperforms the index out of sample; values only plotted (section 4.4, Figures 4.4–4.5)"
    claim: fig-4.4-nnls
  - label: "Equal factor weights (baseline): out-of-sample information ratio over the equal-weighted index"
    key: test_metrics.equal_weight.information_ratio
    unit: "IR (annualised)"
    proceedings: null
    claim: null
  - label: "Genetic optimisation: out-of-sample annual excess return over the index"
    key: test_metrics.ga.annual_excess_return
    unit: "fraction per year"
    proceedings: null
    claim: 4.5-ga-vs-equal-weight
  - label: "Neural network: out-of-sample annual excess return over the index"
    key: test_metrics.nn.annual_excess_return
    unit: "fraction per year"
    proceedings: null
    claim: 4.5-nn-vs-equal-weight
  - label: "Constrained least squares: out-of-sample annual excess return over the index"
    key: test_metrics.nnls.annual_excess_return
    unit: "fraction per year"
    proceedings: null
    claim: 4.5-nnls-vs-equal-weight
  - label: "Equal factor weights (baseline): out-of-sample annual excess return over the index"
    key: test_metrics.equal_weight.annual_excess_return
    unit: "fraction per year"
    proceedings: null
    claim: null
  - label: "CUSUM factor monitor (adaptive model): out-of-sample information ratio over the index"
    key: adaptive_test_metrics.factor_monitor.information_ratio
    unit: "IR (annualised)"
    proceedings: null
    claim: 4.2-cusum-calibrated
  - label: "CUSUM monitor: delay in detecting the planted start of a factor's premium"
    key: planted.detection.cusum.start_delay_months
    unit: months
    proceedings: "the 2-year out-of-sample delay it should beat (section 4.2)"
    claim: 4.2-cusum-calibrated
  - label: "Best of the in-sample grid of weightings: deflated Sharpe ratio"
    key: overfitting.deflated_sharpe_ratio
    unit: probability
    proceedings: null
    claim: 4.2-in-sample-search
  - label: "In-sample grid search: probability of backtest overfitting (CSCV)"
    key: overfitting.pbo
    unit: probability
    proceedings: null
    claim: 4.2-in-sample-search

reservoir:
  - label: "Multilinear regression: mean per-well r, nested leave-one-well-out"
    key: methods.mlr.nested.correlation
    unit: Pearson r
    proceedings: "0.5857 (mean over 12 wells, section 5.4.4)"
    claim: 5-published-mlr
  - label: "GRNN: mean per-well r, nested leave-one-well-out"
    key: methods.grnn.nested.correlation
    unit: Pearson r
    proceedings: "0.633 (mean over 12 wells, section 5.3.3)"
    claim: 5-published-grnn
  - label: "RBFN, exact interpolation (5.8): mean per-well r, nested leave-one-well-out"
    key: methods.rbfn_exact.nested.correlation
    unit: Pearson r
    proceedings: null
    claim: eq-5.8-rbfn-exact
  - label: "GAM: mean per-well r, nested leave-one-well-out"
    key: methods.gam.nested.correlation
    unit: Pearson r
    proceedings: "0.5860 (mean over 12 wells, section 5.4.4)"
    claim: 5-published-gam
  - label: "Spline method: mean per-well r, nested leave-one-well-out"
    key: methods.spline.nested.correlation
    unit: Pearson r
    proceedings: "0.631 (mean over 12 wells, section 5.5.3)"
    claim: 5-published-spline
  - label: "Spline method: mean l2 error in units of the target's standard deviation"
    key: methods.spline.nested.l2_error_sigma
    unit: "σ"
    proceedings: "0.76 σ (section 5.5.3)"
    claim: null
  - label: "Spline method: mean l1 error in units of the target's standard deviation"
    key: methods.spline.nested.l1_error_sigma
    unit: "σ"
    proceedings: "0.57 σ (section 5.5.3)"
    claim: null
  - label: "Best of the seven methods (named in best_method_nested.method): mean per-well r, nested leave-one-well-out"
    key: best_method_nested.mean_correlation
    unit: Pearson r
    proceedings: "the spline method “seemed to offer the best results” (section 5.6)"
    claim: 5.6-spline-best
  - label: "Local (per depth plane) estimation: mean per-well r, nested leave-one-well-out"
    key: methods.local_layer.nested.correlation
    unit: Pearson r
    proceedings: "“consistent with the best of the earlier spline fit results” (section 5.6, Figure 5.16)"
    claim: null
  - label: "GRNN: best well's r, nested leave-one-well-out"
    key: methods.grnn.nested.best_well.correlation
    unit: Pearson r
    proceedings: "0.74 (well 11, section 5.3.3, Figure 5.5)"
    claim: fig-5.5-5.6
  - label: "GRNN: worst well's r, nested leave-one-well-out"
    key: methods.grnn.nested.worst_well.correlation
    unit: Pearson r
    proceedings: "0.47 (well 5, section 5.3.3, Figure 5.6)"
    claim: fig-5.5-5.6
  - label: "Resolution ceiling: mean per-well r of the target with a noise-free band-limited inversion"
    key: truth.resolution_ceiling_mean_correlation
    unit: Pearson r
    proceedings: "all methods “have limited resolution” (section 5.6, Figure 5.13)"
    claim: null
