"""Chapter 4: adaptive statistical evaluation tools for equity ranking models (Genus Capital).

Modules
-------
panel     : long panels, validation, factor/next-return alignment, the seeded generator.
french    : Kenneth French industry files and the 200-stock S&P 500 return panel.
backtest  : scores S_i(t; w), top-quantile and sell/buy-band strategies, turnover and costs.
metrics   : ``performance`` (hit ratio, information ratio, annual returns, spread, IC, drawdown).
models    : GA, neural network, NNLS and equal-weight rankers (scikit-learn style).
adaptive  : walk-forward refits, rolling-window model selection, factor monitoring.
overfit   : deflated Sharpe ratio, PBO by CSCV, Hansen SPA / White reality check.
"""
