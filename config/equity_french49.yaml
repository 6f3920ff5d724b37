# The equity chapter on real data: the Kenneth French 49 industry portfolios, 1993-2004 (the
# years of the chapter's own 149-month sample; data/sources.yaml: french_49_industries).
#   snakemake --cores 2 equity_report --configfile config/equity_french49.yaml
# Outputs: results/french49/equity/.  Industries stand in for stocks; the factors are the
# return-based characteristics computable from the file (no fundamentals).
run: french49
equity:
  french_industries: french_49_industries
  start: "1993-01"
  end: "2004-12"
