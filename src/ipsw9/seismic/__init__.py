"""Chapter 3: seismic image analysis using local spectra (the 2D S-transform).

Modules
-------
data        : loading a section (.npy / SEG-Y) and the seeded synthetic section with its truth.
stransform  : the S-transform (eq. 3.1) in 1D and 2D, the on-disk cube and its readers.
peaks       : the pipeline's peak picking in local spectra (Gaussian subtraction, the appendix's
              pick/gaus1), over a cube on disk; peaks_fast its compiled kernel.
peak_methods: section 3.4's comparison: the four methods the chapter set aside, planted
              spectra and their scoring.
classify    : k-means pseudosection from per-pixel peak features.
layers      : edge/layer detection with a phase-randomised surrogate null (section 3.5).
sparse      : the non-redundant alternative of section 3.6 (band-limited decimated voices).
figures     : the chapter's figures, drawn from the steps' outputs (no science recomputed).
"""
