$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Chapter 3, seismic local spectra (S-transform cube, peaks, pseudosection, layers).
  image null = the seeded synthetic section (simulate).
type: object
additionalProperties: false
properties:
  image:
    description: >
      section as .npy (rows = samples, columns = traces) or SEG-Y (.sgy/.segy); null = synthetic.
      At least 16 x 16 samples, finite, |amplitude| <= 1e20 and not constant once stored as
      float32.
    type: ["string", "null"]
    default: null
    x-input-file: true
  sample_interval:
    description: row spacing (seconds or metres, see sample_unit)
    type: number
    exclusiveMinimum: 0
    default: 0.004
  sample_unit:
    type: string
    enum: ["s", "m"]
    default: "s"
  trace_spacing:
    description: column (trace) spacing in metres
    type: number
    exclusiveMinimum: 0
    default: 25.0
  crop:
    description: "[row0, row1, col0, col1] half-open, applied before decimation; null = whole section"
    type: ["array", "null"]
    items: {type: integer, maximum: 1000000, minimum: 0}
    minItems: 4
    maxItems: 4
    default: null
  decimate:
    description: "[every_row, every_col] kept after cropping"
    type: array
    items: {type: integer, maximum: 10000, minimum: 1}
    minItems: 2
    maxItems: 2
    default: [1, 1]
  simulate:
    type: object
    additionalProperties: false
    default: {}
    properties:
      shape:
        type: array
        items: {type: integer, maximum: 20000, minimum: 16}
        minItems: 2
        maxItems: 2
        default: [160, 256]
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 0}
      snr_db: {type: number, default: 10.0}
      n_units: {type: integer, minimum: 3, maximum: 1000, default: 5}
      wavelet_peak: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.09}
  transform:
    type: object
    additionalProperties: false
    default: {}
    properties:
      gamma: {type: number, exclusiveMinimum: 0, default: 1.0}
      ky_max: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.25}
      n_ky: {type: integer, minimum: 1, maximum: 4100, default: 41}
      kx_max: {type: number, minimum: 0, maximum: 0.5, default: 0.1}
      n_kx: {type: integer, minimum: 1, maximum: 1000, default: 9}
      n_tiles: {type: integer, minimum: 1, maximum: 1000, default: 4}
      memory_mb: {type: number, minimum: 64, default: 256}
      phase: {type: boolean, default: false}
  peaks:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_peaks: {type: integer, minimum: 2, maximum: 10, default: 4}
      method: {type: string, enum: ["subtraction", "pick"], default: "subtraction"}
      pick_sig: {type: number, exclusiveMinimum: 0, default: 1.5}
      derived_widths:
        description: >
          Gaussian subtraction: the Gaussians of the width factors f/2 and 2f computed as the
          4th power and the 4th root of the factor f's instead of by exp (on F3 the same widths
          chosen and the peaks within 1.3e-5 relative; the ky sign of a peak on the kx = 0
          line, where a peak and its mirror are equal, can flip; ~20% faster); false: every
          width by exp
        type: boolean
        default: true
      n_tiles:
        description: >
          row tiles picked by separate jobs; each job holds one block of rows in memory
          (transform.memory_mb), so fewer, bigger jobs cost only fewer interpreter start-ups
        type: integer
        minimum: 1
        maximum: 1000
        default: 2
  comparison:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_spectra: {type: integer, minimum: 10, maximum: 40000, default: 400}
      n_lsq: {type: integer, minimum: 1, maximum: 2000, default: 20}
      noise: {type: number, minimum: 0, default: 0.02}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 1}
  classes:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_classes: {type: integer, minimum: 2, maximum: 1000, default: 6}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 0}
  layers:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_surrogates:
        description: >
          phase-randomised surrogates (19 lets the Monte-Carlo p (1 + #)/(1 + n) reach 0.05),
          scattered over layers.n_tiles jobs
        type: integer
        minimum: 1
        maximum: 1000
        default: 19
      n_tiles:
        description: >
          jobs the surrogates are scattered over (surrogate i in job i mod n_tiles, the same
          null for any number); each job holds one surrogate at a time (its band-limited
          voices within transform.memory_mb), so fewer, bigger jobs cost only fewer interpreter
          and compiled-kernel start-ups (about 1.2 CPU s a job), more use more cores or nodes
        type: integer
        minimum: 1
        maximum: 1000
        default: 2
      surrogate_voices:
        description: >
          local spectra of the surrogates: "band_limited" (section 3.6's band-limited voices on
          their coarse grids, interpolated while picked, no cube written; held in memory where
          they fit transform.memory_mb beside the job's own resident set, else in a temporary
          file; about half the cost of "full", the same null) or "full" (the
          data's transform, each surrogate's cube on disk)
        type: string
        enum: ["band_limited", "full"]
        default: "band_limited"
      surrogate_n_sd:
        description: window standard deviations kept by the band-limited surrogate voices
        type: number
        exclusiveMinimum: 0
        maximum: 20
        default: 5.0
      half_window: {type: integer, minimum: 1, maximum: 1000, default: 6}
      lateral: {type: integer, minimum: 0, maximum: 1600, default: 16}
      correction: {type: string, enum: ["none", "bh"], default: "none"}
      features:
        description: attributes of the boundary map written (all three are scored)
        type: string
        enum: ["combined", "spectral", "trace"]
        default: "combined"
      alpha: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05}
      tolerance: {type: number, minimum: 0, default: 4.0}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 2}
      lags:
        type: array
        items: {type: integer, maximum: 1000, minimum: 1}
        minItems: 1
        default: [1, 2, 4, 8, 16]
  sparse:
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_sd: {type: number, exclusiveMinimum: 0, default: 5.0}
      n_tiles:
        description: >
          jobs the band-limited voices scatter over, each taking a run of consecutive tiles
          of the transform (at most transform.n_tiles jobs); the voices are the same bytes
          however they are shared out, so fewer, bigger jobs cost only fewer interpreter
          start-ups
        type: integer
        minimum: 1
        maximum: 1000
        default: 2
  explorer:
    description: the self-contained local-spectrum explorer page (explorer.html)
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_mb:
        description: >-
          size budget of explorer.html in MiB; the cube is decimated (every s-th sample and
          trace kept, all voices) with the smallest stride s that fits
        type: number
        exclusiveMinimum: 0
        default: 20.0
  # Issue 16: denoising from local spectra (section 3.2) and the alternative transforms
  # (sections 3.5-3.6), scored on planted truth.
  denoise:
    description: >-
      SNR gain of the S-transform denoisers (retained peaks, soft threshold) against an f-k
      threshold and a wavelet soft threshold, on synthetic sections with planted white noise;
      each method's parameter is calibrated on n_calibration_seeds seeds that are not reported
    type: object
    additionalProperties: false
    default: {}
    properties:
      shape:
        description: synthetic section size (samples, traces); every DFT index is a voice
        type: array
        items: {type: integer, minimum: 16, maximum: 512}
        minItems: 2
        maxItems: 2
        default: [48, 64]
      snrs:
        description: input SNRs in dB (10 log10 of signal over noise variance)
        type: array
        items: {type: number, minimum: -40, maximum: 60}
        minItems: 1
        maxItems: 20
        default: [-5.0, 0.0, 5.0, 10.0]
      n_seeds: {type: integer, minimum: 2, maximum: 1000, default: 12}
      n_calibration_seeds: {type: integer, minimum: 1, maximum: 100, default: 3}
      seed: {type: integer, minimum: 0, maximum: 1000000000, default: 100}
      n_peaks: {type: integer, minimum: 1, maximum: 10, default: 3}
      st_lambda:
        description: retained peaks' minimum height, in noise SDs of |S| at the peak
        type: array
        items: {type: number, minimum: 0, maximum: 100}
        minItems: 1
        maxItems: 20
        default: [3.0, 4.5, 6.0]
      st_threshold_lambda:
        description: soft-threshold levels of the cube, in noise SDs of |S| at the voice
        type: array
        items: {type: number, minimum: 0, maximum: 100}
        minItems: 1
        maxItems: 20
        default: [1.0, 1.5, 2.0, 3.0]
      st_width:
        description: retained peaks' Gaussian weights, in units of each peak's fitted width
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 100}
        minItems: 1
        maxItems: 20
        default: [1.5, 2.5]
      fk_lambda:
        description: f-k hard-threshold levels, in noise SDs of a DFT coefficient
        type: array
        items: {type: number, minimum: 0, maximum: 100}
        minItems: 1
        maxItems: 20
        default: [1.0, 2.0, 3.0, 4.0, 5.0]
      wavelet_lambda:
        description: wavelet soft-threshold levels, in noise SDs
        type: array
        items: {type: number, minimum: 0, maximum: 100}
        minItems: 1
        maxItems: 20
        default: [0.5, 1.0, 1.5, 2.0, 3.0]
      curvelet_lambda:
        description: curvelet hard-threshold levels, in noise SDs of each band
        type: array
        items: {type: number, minimum: 0, maximum: 100}
        minItems: 1
        maxItems: 20
        default: [2.0, 3.0, 4.0, 5.0]
      tile:
        description: >-
          tile size of the S-transform denoisers on the configured section (their cost per pixel
          grows with the tile's area: every DFT index of a tile is a voice)
        type: integer
        minimum: 16
        maximum: 1024
        default: 32
  transforms:
    description: >-
      S-transform, band-limited voices, DOST, Gabor and oriented Morlet on the transform's voice
      grid, scored on planted plane-wave images and the synthetic section's planted boundaries
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_planted: {type: integer, minimum: 10, maximum: 20000, default: 200}
      planted_size: {type: integer, minimum: 16, maximum: 512, default: 64}
      planted_noise:
        description: white-noise SD of the planted images (the dominant wave's amplitude is 1)
        type: number
        minimum: 0
        default: 0.05
      n_surrogates: {type: integer, minimum: 1, maximum: 100, default: 4}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 3}
      max_shape:
        description: >-
          largest window of the synthetic section compared (samples, traces): every
          transform's cube is held in memory (about 1.1 GB at 160 x 256 with 41 x 9 voices), so
          a larger section is compared on its central window of this size, which holds only the
          planted units that cross it (the layer scores then answer a narrower question)
        type: array
        items: {type: integer, minimum: 16, maximum: 4096}
        minItems: 2
        maxItems: 2
        default: [256, 256]
      gabor_sigma_f:
        description: >-
          the Gabor window's SD in cycles/sample (default 0.1 / (2 pi): the S-transform's
          window at |k| = 0.1 cycles/sample)
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.0159
      morlet_epsilon:
        description: the Morlet wavelet's width across its wavevector over that along it
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.5
