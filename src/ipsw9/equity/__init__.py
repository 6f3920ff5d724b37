"""Chapter 4: adaptive statistical evaluation tools for equity ranking models (Genus Capital).

Modules
-------
panel     : long panels, validation, factor/next-return alignment, the seeded generator.
french    : Kenneth French industry files and the 200-stock S&P 500 return panel.
backtest  : scores S_i(t; w), top-quantile and sell/buy-band strategies, turnover and costs.
metrics   : ``performance`` (hit ratio, information ratio, annual returns, spread, IC, drawdown).
models    : GA, neural network, NNLS, rank-based NNLS and equal-weight rankers (scikit-learn
            style).
static    : the static split: fit, backtest, Figure 4.2's objective slices (fit_equity).
adaptive  : walk-forward refits, rolling-window model selection, factor monitoring.
overfit   : deflated Sharpe ratio, PBO by CSCV, Hansen SPA / White reality check.
evaluation: the monitor, adaptive-selection and overfitting steps on a design.
calibration: CUSUM decision interval calibrated on separate seeds.
claims    : the chapter's claims ledger.
figures   : Figures 4.1-4.8 from the chapter's tables.
"""
