# Public datasets ipsw9 can run on.  Each dataset lists its ORIGINAL file(s) exactly as published
# (byte for byte, checked by SHA-256), where they come from, their licence and how to cite them.
#
#   python -m ipsw9.datasets list                 # what is here, and whether it is fetched
#   python -m ipsw9.datasets fetch f3_inline362   # into data/raw/f3_inline362/ (checksum verified)
#
# A config names a dataset instead of a path (e.g. `seismic.image: f3_inline362`); the workflow
# then fetches it before the chapter's first rule.  Fetching looks first in the local mirror
# (config key data.mirror, default ../shared/data when that folder exists) under each file's
# `mirror` path, and downloads from `url` only when the mirror lacks it.  data/raw/ is git-ignored:
# no copy of any dataset is ever committed.
#
# Keys: description, licence, citation, origin (repository @ commit: path, for the record),
# kind (which loader reads it), and files: [{name, url, sha256, mirror}].  `primary` marks the
# file a config key resolves to when a dataset has several.

f3_inline362:
  description: >
    F3 Netherlands (Dutch North Sea) 3D, inline 362: 951 traces (crosslines 300-1250, 25 m) of 463
    samples at 4 ms (0-1848 ms), dip-steered median-filtered post-stack time-migrated volume,
    exported by OpendTect as ASCII (one row per trace: inline, crossline, 463 amplitudes).
  kind: seismic_opendtect_ascii
  licence: CC BY-SA (TNO / dGB Earth Sciences, Open Seismic Repository)
  citation: >
    dGB Earth Sciences and TNO, F3 Netherlands (Open Seismic Repository), CC BY-SA; file from
    Blouin, M. and Gloaguen, E. (2017), "Colored inversion", The Leading Edge 36(10), SEG tutorial.
  origin: "seg/tutorials-2017 @ b38f798866dd4e1a38c78cfd45edb7b2cfd3d785: 1710_Colored_inversion/data/export_inline362.ascii"
  files:
    - name: export_inline362.ascii
      url: https://raw.githubusercontent.com/seg/tutorials-2017/b38f798866dd4e1a38c78cfd45edb7b2cfd3d785/1710_Colored_inversion/data/export_inline362.ascii
      sha256: a4a03b1e452c93d8dfcf8cde151b89b28bf6df4fc1382500ceffdc440027caa5
      mirror: seismic/f3_inline362/export_inline362.ascii

penobscot_xl1155:
  description: >
    Penobscot 3D (offshore Nova Scotia), crossline 1155: 601 traces (inlines 1000-1600, about
    12.5 m) of 1501 samples at 4 ms (0-6000 ms), post-stack time-migrated, SEG-Y rev 1, IBM float.
  kind: seismic_segy
  licence: CC BY-SA 3.0 (Nova Scotia Department of Energy / CNSOPB, via dGB Open Seismic Repository)
  citation: >
    Nova Scotia Department of Energy and CNSOPB, Penobscot 3D (Open Seismic Repository, dGB Earth
    Sciences), CC BY-SA 3.0; file from Purves, S. (2014), "Phase and the Hilbert transform",
    The Leading Edge 33(10), SEG tutorial.
  origin: "seg/tutorials-2014 @ aab1cf917bc4b223e1061d2984aa1bce4bc41a1c: 1410_Phase/data/penobscot_xl1155.sgy"
  files:
    - name: penobscot_xl1155.sgy
      url: https://raw.githubusercontent.com/seg/tutorials-2014/aab1cf917bc4b223e1061d2984aa1bce4bc41a1c/1410_Phase/data/penobscot_xl1155.sgy
      sha256: 6387e1422bacc8e65a58e59d3b73f23b796cb94c2c92611dec1440f99ebfbe0d
      mirror: seismic/penobscot_xl1155/penobscot_xl1155.sgy

npra_31_81:
  description: >
    USGS National Petroleum Reserve-Alaska 2D land line 31-81 (1981), stacked: 534 traces (CDP
    101-634, spacing not in the headers) of 1501 samples at 4 ms, SEG-Y, IBM float.
  kind: seismic_segy
  licence: US federal (USGS) data, believed public domain (not stated by the source repository)
  citation: >
    U.S. Geological Survey, NPRA Seismic Data Archive, line 31-81; file from Agile Scientific,
    seisplot (data/31_81_PR.sgy).
  origin: "agilescientific/seisplot @ 5d489950c0065de8c36ee48a0c79bc3e908bf87b: data/31_81_PR.sgy"
  files:
    - name: 31_81_PR.sgy
      url: https://raw.githubusercontent.com/agilescientific/seisplot/5d489950c0065de8c36ee48a0c79bc3e908bf87b/data/31_81_PR.sgy
      sha256: 174ee9918cac8a71a8fe33c14abda2df583ef108f6a8f8dcda5a28f2bb42e7f2
      mirror: seismic/npra_31_81/31_81_PR.sgy

poseidon_wells:
  description: >
    Six wells of the Poseidon 3D survey (Browse Basin, NW Australia) from the GSH/GeoML 2021
    seismic inversion challenge: two-way time, rhob, vp, vs, formation code, near/mid/far angle
    stack amplitudes and migration velocity at each well, at 0.5 ms (12,019 rows). No well
    coordinates.
  kind: reservoir_poseidon
  licence: >
    Poseidon data publicly released in Australia (Geoscience Australia / NOPIMS open file); the
    repository holding this CSV states no licence. Check the terms before publishing derived data.
  citation: >
    ConocoPhillips / Geoscience Australia, Poseidon 3D and wells (open-file release); GSH GeoML-SIG
    2021 Seismic Inversion Challenge; file from Dnbg1982/Oil-Gas-Projects.
  origin: "Dnbg1982/Oil-Gas-Projects @ cc07cd79f165175022884048b753ebb230677d0b: Exploration/Datasets/Seismic Inversion/input_label_04-22_3.csv"
  files:
    - name: poseidon_gitc2021_input_label_04-22_3.csv
      url: https://raw.githubusercontent.com/Dnbg1982/Oil-Gas-Projects/cc07cd79f165175022884048b753ebb230677d0b/Exploration/Datasets/Seismic%20Inversion/input_label_04-22_3.csv
      sha256: 8b29b8a7e52b549182d1c19a5a1237fd1ed2090c429adbe63654db5e370d852b
      mirror: wells/poseidon_gitc2021_input_label_04-22_3.csv

french_49_industries:
  description: >
    Kenneth R. French Data Library, 49 industry portfolios (monthly value- and equal-weighted
    returns in percent, firm counts, sizes; 1926-07 to 2024-12), CRSP 202412 vintage.
  kind: equity_french
  licence: >
    Copyright Eugene F. Fama and Kenneth R. French; free to download, no licence stated; the
    right to redistribute is unconfirmed (fetch it, do not republish it).
  citation: >
    Fama, E. F. and French, K. R., Kenneth R. French Data Library, 49 Industry Portfolios
    (Tuck School of Business, Dartmouth).
  origin: "jipli123/MF-825-Final-Project @ 0772456e65ef29f62418ab6def469fce61db0992: 49_Industry_Portfolios.CSV"
  files:
    - name: 49_Industry_Portfolios.CSV
      url: https://raw.githubusercontent.com/jipli123/MF-825-Final-Project/0772456e65ef29f62418ab6def469fce61db0992/49_Industry_Portfolios.CSV
      sha256: 817f53a73543e541bc81205996d669025263f958792913b0212f422e050a8ca9
      mirror: equity/49_Industry_Portfolios.CSV

french_30_industries:
  description: >
    Kenneth R. French Data Library, 30 industry portfolios (1926-07 to 2023-07), CRSP 202307
    vintage; a check on the 49-industry results.
  kind: equity_french
  licence: >
    Copyright Kenneth R. French; free to download, no licence stated; the right to redistribute
    is unconfirmed.
  citation: >
    Fama, E. F. and French, K. R., Kenneth R. French Data Library, 30 Industry Portfolios.
  origin: "PollyPu23/DS-Honors-Thesis- @ 4ab2a0660c61e762a3a8d0f3f0d0fd819f43083d: data/30_Industry_Portfolios.CSV"
  files:
    - name: 30_Industry_Portfolios.CSV
      url: https://raw.githubusercontent.com/PollyPu23/DS-Honors-Thesis-/4ab2a0660c61e762a3a8d0f3f0d0fd819f43083d/data/30_Industry_Portfolios.CSV
      sha256: e3b55c93dc944fed5171b9985789535e71caa91363d67fee4129c7829e529a58
      mirror: equity/30_Industry_Portfolios.CSV

sp500_200_stocks:
  description: >
    Monthly simple price returns (fractions, dividends excluded) of 200 S&P 500 stocks, 1986-02 to
    2017-12, as the R data frame `sp500_rets` (383 x 201, column sp500_dates = YYYY-MM). All 200
    are survivors of the whole period.
  kind: equity_sp500
  licence: >
    GPL-3 (the auxPort R package's DESCRIPTION); the underlying data are probably a Datastream
    extract whose redistribution terms are unclear.
  citation: >
    Shivarova, A., auxPort: auxiliary functions for portfolio optimisation (R package),
    data/sp500_rets.rda.
  origin: "antshi/auxPort @ eb65c352c5c20624320dfec5d499fc306258d4d0: data/sp500_rets.rda"
  files:
    - name: sp500_rets.rda
      url: https://raw.githubusercontent.com/antshi/auxPort/eb65c352c5c20624320dfec5d499fc306258d4d0/data/sp500_rets.rda
      sha256: 5b7e9bc05bbca0036578f9f064ebc939afbfcbb5a5ed01b4da19e4b80ab23264
      mirror: equity/sp500_rets.rda

masstimate_limbs:
  description: >
    Published volumetric body-mass reconstructions of non-avian dinosaurs with their femoral (and,
    for quadrupeds, humeral) minimum shaft circumferences and gait (bip/quad): 447 rows, 133 taxa.
    No tail or limb lengths.
  kind: dinosaurs_masstimate
  licence: GPL (>= 2) (the MASSTIMATE R package's DESCRIPTION); cite the original paper
  citation: >
    Campione, N. E. and Evans, D. C. (2020), "The accuracy and precision of body mass estimation
    in non-avian dinosaurs", Biological Reviews 95(6):1759-1797, doi:10.1111/brv.12638; via the
    CRAN package MASSTIMATE 2.0-1 (data/dino_comparisons.csv).
  origin: "cran/MASSTIMATE @ a7a13616ef52b67019640a0c41e72a86480003d5: data/dino_comparisons.csv"
  files:
    - name: dino_comparisons.csv
      url: https://raw.githubusercontent.com/cran/MASSTIMATE/a7a13616ef52b67019640a0c41e72a86480003d5/data/dino_comparisons.csv
      sha256: 645a59d11128df27110354b464019ef360ee5198301f28f2f2fac0bfec0cdece
      mirror: dinosaurs/masstimate_dino_comparisons.csv

ff_research_factors:
  description: >
    Kenneth R. French Data Library, Fama/French 3 research factors (Mkt-RF, SMB, HML, RF; monthly
    1926-07 to 2023-01, percent), CRSP 202301 vintage: risk-free rate and market benchmark.
  kind: equity_french
  licence: >
    Copyright Eugene F. Fama and Kenneth R. French; free to download, no licence stated; the
    right to redistribute is unconfirmed.
  citation: >
    Fama, E. F. and French, K. R., Kenneth R. French Data Library, Fama/French 3 Factors.
  origin: "taveltjuven/SystematicInvestingResearch @ ff5b231f831e37c5a871d4150fc6dcc310b952ea: F-F_Research_Data_Factors.CSV"
  files:
    - name: F-F_Research_Data_Factors.CSV
      url: https://raw.githubusercontent.com/taveltjuven/SystematicInvestingResearch/ff5b231f831e37c5a871d4150fc6dcc310b952ea/F-F_Research_Data_Factors.CSV
      sha256: f58fd326320dd6815ebdd2a6a08dcaa4bc7fafe70262ed8c216b836430a99a81
      mirror: equity/F-F_Research_Data_Factors.CSV
