# The seismic chapter on real data: Penobscot 3D crossline 1155, offshore Nova Scotia
# (data/sources.yaml: penobscot_xl1155, the original SEG-Y file).
#   snakemake --cores 2 seismic_report --configfile config/seismic_penobscot.yaml
# Outputs: results/penobscot/seismic/.
run: penobscot
seismic:
  image: penobscot_xl1155
  sample_interval: 0.004   # 4 ms (the SEG-Y header agrees)
  trace_spacing: 12.5      # m, from the survey corners: inlines 1000-1600 span about 7.5 km
  # 1.0-2.6 s, inlines 1080-1600: the continuous layered section with the apparent fault, right
  # of the zero wedge at the survey edge (PROVENANCE.md).
  crop: [250, 650, 80, 601]
