# The equity chapter on real data: monthly returns of 200 S&P 500 stocks, 1993-2004
# (data/sources.yaml: sp500_200_stocks, the original R data file).
#   snakemake --cores 2 equity_report --configfile config/equity_sp500.yaml
# Outputs: results/sp500/equity/.  All 200 stocks survived 1986-2017 (survivorship bias: read
# the results as an upper bound), returns exclude dividends, factors are return-based only.
run: sp500
equity:
  sp500_returns: sp500_200_stocks
  start: "1993-01"
  end: "2004-12"
