"""The seismic chapter rule by rule against its S-transform and the one-pass floor.

    python benchmarks/seismic_chapter.py [--sections f3 penobscot synth2048] [--cores 2]
        [--workdir DIR] [--light-experiments] [--report-only]

Runs the chapter's Snakemake target (default settings: 41 x 9 voices, 4 tiles, 19 surrogates,
``transform.memory_mb`` 256) on each section in its own work folder and prints, per rule
(tiles summed): CPU seconds, the ratio to the transform's CPU seconds (the ``transform_tile_seismic``
jobs) and to the one-pass floor, and the largest peak RSS of its jobs against
``transform.memory_mb`` (the tile jobs' budget).  CPU and RSS are each job's own
``getrusage`` at exit (user + system, ``ru_maxrss``), recorded by a ``sitecustomize`` hook put
on the jobs' ``PYTHONPATH``: Snakemake's ``benchmark:`` files sample the process tree every
few seconds and miss the end of short jobs (they showed 4.5 CPU s for a job whose own clock
counted 7.8), so they are not used for the ratios.  The floor
is one pass over the finished cube in this process: every block of rows read and reduced over
the voices (``max``), as a peak picker must at least do.

Sections: ``f3`` the whole F3 inline 362 (463 x 951, .npy), ``penobscot`` the Penobscot
crossline 1155 (1501 x 601, SEG-Y), ``synth2048`` the seeded synthetic section at 2048 x 2048.

Fifteenth round, 2026-12-25 (what changed: what the band-limited, surrogate and denoising tile
jobs hold at once; every data output of both sections the same bytes as the thirteenth
round's, r38 against r43 and r45, ``kernels.json`` aside: it lists the voices' gather with
its mirror arguments, and r43 and r45 also a gather kernel of the band-limited tiles', since
removed for the surrogates' passes):

* the image's spectrum as its Hermitian half (``sparse.HermitianSpectrum``).  scipy's
  ``fft2`` of a real image is a real-to-complex transform whose second half pocketfft fills
  in by conjugation, so columns ``0 .. Nx // 2`` give every value back bit for bit; that is
  the implementation's way, not a promise, so each spectrum's mirrored columns are checked
  against the whole one just computed (1.6 ms an F3 field; 10.5 ms when compared through
  byte copies), which is kept where one differs.  The half is moved to the front of the
  whole one's memory and the rest given back (``ndarray.resize``): no second buffer.  A
  2048 x 2048 spectrum: 67 -> 34 MB held.
* band-limited tiles: each voice interpolated, written and compared with the full cube by
  blocks of rows (2 MB), its coarse samples in two buffers reused from voice to voice (a new
  array a voice left the heap fragmented: with glibc's mmap threshold pinned the same job
  took 235 MB every time, 242-257 MB without), the image not held beside its spectrum, each
  coarse voice made by the surrogates' compiled passes (``_coarse_voice_parts``: its
  complex64 samples, the amplitudes' same bytes), not by a gather of its own.
  Tile 0 of 2 at 2048 x 2048, the last round's code and this one's, the same bytes: 394 ->
  235-242 MB, 23.2 -> 7.6-11.7 s wall (system CPU 15.7 -> 2.2-5.0 s: the page faults of the
  whole-voice temporaries); F3 190 -> 180 MB.
* surrogate tiles: the voices from the half spectrum (the compiled gather reads a mirrored
  column as its mirror's conjugate, exactly), and a surrogate's parts one at a time: its trace
  attributes first, written as float32 a field at a time, the field let go once its spectrum
  is made, the peak attributes written block by block as they are picked
  (``layers._surrogate_parts``; the file is each surrogate's ``surrogate_attributes``, tested).
  Two surrogates of a made-up 2048 x 2048 section in one job (``memory_mb`` 256, the same
  bytes): 468 MB with the last round's code, 397 with the half spectrum, 342 with the parts
  one at a time.  An F3 surrogate tile (10 surrogates) 218 -> 208 MB.  The voices of an F3
  surrogate, old and new code in one process, eight alternations: medians 0.153-0.159 ->
  0.161-0.169 CPU s (the check and the mirrored reads, ~8 ms a surrogate, ~0.15 CPU s a run).
* what a 2048 x 2048 surrogate still holds at its peaks (in-process, by stage): 236 MB before
  it starts (the modules and loaded kernels ~166 MB, the image and its amplitude spectrum 34,
  the rest freed memory the allocator keeps), 340 MB inside ``phase_surrogate`` (the white
  noise, its spectrum and the inverse FFT's temporaries, ~100 MB) and 341 MB with its trace
  attributes (float64, 67 MB).  Within 256 MB it would need the surrogate's FFTs in place and
  the trace attributes in float32 with their envelope kept apart: not done, and the kernels'
  166 MB alone leave 90.
* denoising tiles (issue 16): the windows go into one output as each stack is denoised (the
  stacks and their concatenation were held together) and are padded from the float32 section
  (the float64 copy is not held).  Part 0 of 4 at 2048 x 2048, the same bytes: 370 -> 239
  MB, 158 and 161-171 s wall.
* the band-limited tiles' timers leave numba's kernel loads out (loaded before them): the
  first voice's load had moved into the coarse voices' CPU seconds (F3's ``sparse.timing.json``
  coarse 0.40 s in r41, 0.74 s in r43), so its speed-ups over the transform read 11.4x coarse
  and 3.6x with the interpolation in r45 (10.0x and 2.3x in r41, 5.8x and 2.9x in r43).
* the chapter runs r43 and r45 (this round's code, a warm numba cache; r45 with the review's
  mends) beside r41 (the last round's):

  | | r41 | r43 | r45 |
  | --- | --- | --- | --- |
  | F3: transform, CPU s | 6.2 | 6.2 | 5.1 |
  | F3: band-limited tiles, CPU s and MB | 4.5, 191 | 3.1, 178 | 3.0, 179 |
  | F3: surrogates, CPU s and MB | 33.8 = 5.46x, 213 | 33.8 = 5.46x, 203 | 28.2 = 5.53x, 203 |
  | F3: chapter without the experiments, CPU s | 72.7 = 11.8x | 72.5 = 11.7x | 62.7 = 12.3x |
  | Penobscot: transform, CPU s | 10.0 | 11.2 | 8.5 |
  | Penobscot: band-limited tiles, CPU s and MB | 7.5, 216 | 5.6, 187 | 5.4, 187 |
  | Penobscot: surrogates, CPU s and MB | 63.5 = 6.37x, 244 | 53.4 = 4.76x, 224 | 52.7 = 6.19x, 225 |
  | Penobscot: chapter without the experiments, CPU s | 130.2 = 13.1x | 111.6 = 9.9x | 106.3 = 12.5x |

  Every tile job within memory_mb, every job within its mem_mb; the data outputs of r43 and
  r45 r38's bytes on both sections.  12x met on both sections in r43 and on neither in r45,
  whose chapter took the fewest CPU seconds of any run (F3 62.7) beside its fastest transform
  (5.1): Penobscot's transform in r43 (11.2 CPU s, 8.5-10.7 in the other runs) flattered its
  ratio.  Over the eleven F3 runs r33-r45 12x was met three times (11.9x, 11.8x, 11.7x;
  median 12.7x), over the eleven Penobscot runs three times (10.8x, 11.9x, 9.9x; median
  13.1x).
* synthetic 2048 x 2048 end to end (r44, this round's code before the review's mends, which
  change no output byte): 766 s wall (743 in r42); every data output r42's bytes.  Over
  ``memory_mb`` only the surrogate tiles (357 MB; 405 in r42): the band-limited tiles 230 MB
  (385), the denoising tiles 236 (362), the transform tiles 230.  Every job within its declared memory (the band-limited gather 1854 MB of 2100).
  The transform took 25.9 CPU s (30.6 in r42, the same code), so the ratios read higher for
  the same work: peaks 34.5 CPU s = 1.33x (31.3 = 1.02x), the 19 surrogates 286.3 CPU s =
  11.05x (287.3 = 9.37x), the chapter without the experiments 569.9 CPU s = 22.0x (557.2 =
  18.2x).

Fourteenth round, 2026-12-25 (what changed: how pyarrow reads a table in a job with one
thread, and how the explorer reads the peaks; every data output of both sections the same
bytes as the thirteenth round's, r38 against r40, the explorer page the same but for Bokeh's
random ids):

* Parquet reads: pyarrow read with its thread pools, in jobs that Snakemake runs with one
  thread (it sets ``OMP_NUM_THREADS``, which Arrow's CPU count follows).  A first read of
  F3's ``peaks.parquet`` (1.8 million rows) in eight fresh processes each: 0.12-0.19 CPU s
  single-threaded, 0.12-0.88 with the pools (means 0.15 and 0.28).  ``ipsw9.io.arrow_threads``
  reads single-threaded where the process has one thread (every reader in ``ipsw9.io``; the
  same table either way, tested).  Five of the chapter's jobs read that table; run alone,
  old and new alternately three times each, the pseudosection, layers, figures and claims
  jobs moved within the noise.
* the explorer read the peaks with pandas (its import and the frame); it reads them as
  validated numpy columns (``read_columns``: the door's checks, which it did not have).  The
  job alone, six alternations: 1.26-2.24 CPU s (median 1.5) -> 1.03-1.58 (median 1.15); in
  the chapter runs 1.4 -> 1.2 CPU s and 459 -> 406 MB peak RSS.
* where a numba job's start-up goes (F3, one process, three runs): numpy 0.09-0.10 CPU s,
  numba 0.24-0.28, the chapter's modules (``peaks_fast``, ``sparse``) 0.28-0.31, then the
  first call's load of one cached kernel 0.22-0.29 (numba's first load imports
  ``scipy.linalg``, 0.15 s, to look for a BLAS the kernels do not use).  About 0.8 CPU s before any work, in 8 of the chapter's ~22 jobs.
* the machine's noise: one F3 surrogate tile (10 surrogates), the same code and inputs, run
  twice in a row took 12.2 and 16.9 user CPU s; the same read of the peaks table cost 0.02-0.79
  system CPU s (first-touch page faults).  Savings of a few per cent are measured in one
  process, old and new alternately, not by whole jobs.
* tried and not kept (each gave the same bits):

  - the pick's spectra laid out in lanes: ``(passes, voices, 128)`` slabs, each pass's 128
    pixels one contiguous read, written so by the band-limited voices' reader and by the
    cube's.  The pick alone was a sixth faster (an F3 surrogate's blocks of 5 rows:
    1.41-1.50 -> 1.17-1.24 us a pixel), but the reader's scattered writes
    cost nearly as much (0.78 -> 0.95): reader and pick 2.49 -> 2.42 and 2.30 -> 2.23 us a
    pixel (medians of 10 and 16 alternations), the cube's read and four-peak pick 4.67 ->
    4.65.  Too little for the code it takes;
  - the next 128-pixel pass prefetched in software (``llvm.prefetch``): 2.34 -> 2.43 us;
  - the pass's read in the voices' memory order: 2.28 -> 2.32 us;
  - the six widths' bilinear forms in one pass over the residual (each sum in its order):
    2.60 -> 2.71 us;
  - the interpolation fused into the pick (each pass interpolated from the coarse voices,
    no block): the same values, but 1.68 us a pixel in memory and 2.48 on disk against the
    block reader's 0.83-0.86, as each pass reads every voice's taps and coarse rows apart.
* 2048 x 2048, one surrogate alone (``memory_mb`` 256): 183 MB once the surrogate, the image
  and its amplitude spectrum are held (the loaded kernels ~170 MB of it), 366 MB at the peak
  of its voices (the full complex spectrum, 67 MB), 386 MB with its four attribute maps (67
  MB) and 402 MB with its trace attributes.  It would fit only with the maps written block
  by block, the voices from a half spectrum and the trace attributes in column blocks: not
  done.
* the chapter runs r40 and r41 (this round's code, a warm numba cache) beside r39 (the
  thirteenth round's last code):

  | | r39 | r40 | r41 |
  | --- | --- | --- | --- |
  | F3: transform, CPU s | 5.2 | 5.2 | 6.2 |
  | F3: peaks | 0.81x | 0.81x | 0.63x |
  | F3: surrogates, CPU s | 27.3 = 5.22x | 31.5 = 6.05x | 33.8 = 5.46x |
  | F3: the other rules | 6.7x | 7.1x | 6.3x |
  | F3: chapter without the experiments, CPU s | 62.5 = 11.9x | 68.5 = 13.2x | 72.7 = 11.8x |
  | Penobscot: transform, CPU s | 8.6 | 10.7 | 10.0 |
  | Penobscot: surrogates, CPU s | 65.3 = 7.59x | 63.5 = 5.93x | 63.5 = 6.37x |
  | Penobscot: chapter without the experiments, CPU s | 127.9 = 14.9x | 127.4 = 11.9x | 130.2 = 13.1x |

  The explorer job 1.2 and 1.4 CPU s and 406 MB on F3 (1.4 s and 459 MB in r39), 2.7 and
  2.5 s and 612 MB on Penobscot (2.8 s and 648 MB).  Surrogate tiles 213 and 244 MB; every
  tile job within memory_mb, every job within its mem_mb; the data outputs of r40 and r41
  r38's bytes on both sections, ``summary.json``'s commit aside.
* 12x: met in r41 on F3 (11.8x) and in r40 on Penobscot (11.9x), missed in the other two
  section runs (13.2x and 13.1x).  In the nine F3 runs of the last three rounds (r33-r41) it
  was met twice (11.9x, 11.8x; median 13.1x), in the nine Penobscot runs twice (10.8x,
  11.9x; median 13.5x).  The ratio moved more between runs of the same code (F3 11.8x to
  13.2x) than this round's changes can move it (~0.5 CPU s, under 1%): the transform itself
  took 5.2 and 6.2 CPU s in r40 and r41.
* synthetic 2048 x 2048 end to end with this round's code (r42, wall 743 s against 956 and
  1231 s in the last runs, rounds ago): transform 30.6 CPU s, peaks 1.02x (2.00x then), the 19
  surrogates 287.3 CPU s = 9.37x (18.6x), the chapter without the experiments 557.2 CPU s =
  18.2x (28.4x).  Over ``memory_mb``: the band-limited, surrogate and denoising tiles (385,
  405 and 362 MB; see above).  Over its declared memory: the band-limited gather
  (``sparse_seismic``, 1854 MB of 1540), which reads the full cube's peaks table whole (its
  five columns in Arrow and in numpy: the read alone 1813 MB, the same with the last round's
  code); declared 500 MB + 400 bytes a pixel since (2100 MB here, 667 on F3, 844 on
  Penobscot, where it took 367 and 535).  Every other job within its declared memory (the
  layer gather 5387 MB of 7200, the pseudosection 4299 of 6600, the explorer 2174 of 2780,
  the claims 741 of 940).  That read alone, the last round's code and this one's: 1.09 + 5.77
  -> 0.88 + 0.18 user + system CPU s (pyarrow's pools' page churn: the single-threaded reads
  save most at this size).

Thirteenth round, 2026-12-25 (what changed: what each surrogate job worked out again for every
surrogate, and what three small jobs imported; every data output of both sections the same
bytes as the twelfth round's, but ``classes_stats.json``'s k-means inertia in its 14th digit):

* where a surrogate's time outside its kernels went (one process): for each surrogate the job
  worked out again what depends only on the section's shape and the voice grid, the window
  plans of the 369 voices (0.021 CPU s on F3, 0.023 on Penobscot), their coarse grids, taps
  and band layout (0.022 / 0.023 s) and the image's amplitude spectrum (0.021 / 0.041 s).
  They are worked out once a job now (``sparse._voice_plan``, ``sparse._voices_geometry``,
  ``layers.surrogate_amplitude``; the voices the bits of a geometry worked out afresh, in
  memory and on disk: tests/seismic/test_sparse.py).  On disk (F3 and Penobscot) each
  voice's band rows were copied and then concatenated a group of voices at a time before
  their write; a band's run of rows is now a view, written by one ``pwritev`` a band and
  group.  An F3 surrogate's voices on disk, 4 in one process under cProfile: 0.44 -> 0.28
  CPU s with the caches, 0.21 with ``pwritev``.
* memory: the surrogate's spectrum is formed in place (the job's peak was there: a second
  complex array, 7 MB on Penobscot) and the job holds its image as stored (float32); with the
  caches held a surrogate tile's peak RSS, run alone, 210.7 -> 214.1 MB on F3 and 242.0 ->
  245.5 MB on Penobscot (``memory_mb`` 256); 213-214 and 246 MB in the chapter runs.
* jobs alone, the twelfth round (3af0459) and this one alternately, the same output bytes
  every time; CPU s of a surrogate tile (10 surrogates): F3 16.6 / 17.5 / 17.5 -> 14.6 / 15.6
  / 16.7 (the caches), then 16.5 / 18.2 / 15.8 -> 16.0 / 17.3 / 14.6 (with ``pwritev``);
  Penobscot 32.9 / 31.6 -> 32.2 / 27.9 (the caches).
* three small jobs: the peak-method comparison imported statsmodels for the Wilson interval
  (0.4-0.8 CPU s); it is written out with statsmodels' operations in their order, the same
  bits in 9,164 cases (tested; 42,644 checked once): the job alone 2.8 / 3.5 / 3.0 -> 2.3 /
  3.1 / 3.0 CPU s, ``peak_methods.parquet`` the same bytes.  The summary job reads the
  method table without pandas and imports nothing of the chapter's science
  (``ipsw9.seismic.headline``, ``ipsw9.io.read_records``): 0.6-0.7 -> 0.2 CPU s in the
  chapter runs.  The layer gather's last log line no longer imports pandas.
* a helper reviewed the diff against the twelfth round's code (the voices of 6 geometries
  in memory and on disk, the in-place product on six shapes, ``pwritev``'s short writes and
  batches fuzzed, the Wilson interval on 20,000 random cases): no bytes differ on the
  pipeline's path.  Mended after it: the caches are typed and keyed on the ``gamma`` and
  ``n_sd`` the voices are given (a float32 ``gamma`` computes in float32), and the taps are
  cached apart from the band layout, so a job whose surrogates go some to memory, some to
  disk holds them once; an F3 and a Penobscot surrogate tile again the twelfth round's bytes
  (213 and 244.5 MB alone).
* tried and not kept: the surrogates' pick in blocks of ``memory_mb / 8``, not 16 (a
  Penobscot surrogate tile alone, three alternations: 31.3-36.0 against 32.3-38.9 CPU s, but
  250-251 MB of the 256 against 243-246): too little for the margin it takes.
* the chapter runs, r36 (the caches and the small jobs' imports but the summary's), r37
  (and the summary's), r38 (and ``pwritev``); r38 ran on a faster hour (every rule's CPU
  seconds a sixth to a quarter below r37's, the transform's too):

  | | r36 | r37 | r38 |
  | --- | --- | --- | --- |
  | F3: transform, CPU s | 4.9 | 4.7 | 4.1 |
  | F3: peaks | 0.83x | 1.08x | 0.90x |
  | F3: surrogates, CPU s | 28.5 = 5.84x | 28.9 = 6.22x | 24.7 = 6.09x |
  | F3: the other rules | 6.8x | 8.1x | 7.0x |
  | F3: chapter without the experiments, CPU s | 61.8 = 12.7x | 66.8 = 14.4x | 53.1 = 13.1x |
  | Penobscot: transform, CPU s | 8.8 | 10.0 | 6.4 |
  | Penobscot: surrogates, CPU s | 60.3 = 6.86x | 59.4 = 5.96x | 42.5 = 6.69x |
  | Penobscot: chapter without the experiments, CPU s | 120.8 = 13.7x | 119.9 = 12.04x | 86.0 = 13.5x |

  Every tile job within memory_mb 256, every job within its mem_mb.  The data outputs of
  r36, r37 and r38 are r35's (the twelfth round's code) byte for byte on both sections, but
  the F3 k-means inertia's 14th digit (scikit-learn sums it over threads; ``classes.npy``
  the same bytes) and ``summary.json``'s commit.
* r39, the round's last code (the review's mends below), a warm cache: F3 transform 5.2 CPU
  s, peaks 0.81x, surrogates 27.3 CPU s = 5.22x, the other rules 6.7x, the chapter without
  the experiments 62.5 CPU s = **11.9x**; Penobscot transform 8.6 CPU s, surrogates 65.3 s =
  7.59x, the chapter 127.9 s = 14.9x.  Surrogate tiles 213 and 244 MB; every tile job within
  memory_mb, every job within its mem_mb; the data outputs r35's bytes as above.
* 12x: met once in eight section runs, F3 in r39 (11.9x); missed in the other seven
  (12.04-14.9x).  In r38 12x leaves each F3 surrogate 1.06 CPU s against the 1.30 its jobs
  spent (one measured apart: 1.03 s, the pick 47%, the interpolation 27%, the voices 16%),
  and the rules other than the surrogates take 6.7-8.1x alone: their ~20 jobs' start-ups and
  reads, and the figures' drawing, do not shrink with the transform.

Twelfth round, 2026-12-25 (what changed: the band-limited voices' passes around their inverse
FFT and the surrogates' block size; F3's data outputs the same bytes as the eleventh round's
code gives, Penobscot's the same after each change):

* where a surrogate's voices went (one F3 surrogate, 369 voices, per part): the inverse FFTs
  0.13-0.17 CPU s, and about as much around them in numpy (the gather of the voice's band,
  two window products, two scalings, the float32 cast).  ``sparse._voice_spectrum`` and
  ``sparse._voice_samples`` do those in one compiled pass each, with numpy's complex
  arithmetic written out (times ``g + 0j``, Smith's division), the same bits (two F3
  surrogates in memory and on disk; the kernels against numpy's operators with signed
  zeros, tests/seismic/test_sparse.py).  In one process, old and new alternately, medians
  of eight: a surrogate's voices 0.277 -> 0.196 CPU s in memory, 0.336 -> 0.256 s on disk
  (as the F3 and Penobscot jobs hold them).
* the surrogates' pick read blocks of ``memory_mb / 32``: two image rows on F3, and each
  block's interpolation reads every voice's x taps (2.8 MB) once.  The interpolation alone
  took 0.49 CPU s a surrogate in blocks of 2 rows and 0.33 s in blocks of 6 (medians of six,
  one process).  ``memory_mb / 16`` (5 rows on F3, 9 on Penobscot): a whole F3 surrogate
  1.67 -> 1.50 CPU s (1.42 s at ``/ 8``), medians of six alternations in one process, the
  same bits; a surrogate tile's peak RSS 211 -> 216 MB on F3 and 241 -> 248 MB on Penobscot
  (run alone; ``memory_mb`` 256).
* tried and not kept: the x taps computed in the kernel instead of read (0.49 -> 0.77 s at
  2-row blocks: the division costs more than the read); the pick's last pass of a block
  padded to whole vector bodies (1.860 against 1.853 us a pixel, medians of ten: the
  compiler's vector epilogue already covers the short pass).
* the machine ran this session's code and the eleventh round's slower than the day before:
  one surrogate-style pick 1.86 us a pixel (1.35 the day before), and one F3 surrogate,
  the same code in one process, took 1.7-2.7 CPU s from one minute to the next.  The chapter
  runs, r33 (the voices' kernels), r34 and r35 (both changes):

  | | r33 | r34 | r35 |
  | --- | --- | --- | --- |
  | F3: transform, CPU s | 5.3 | 5.3 | 4.9 |
  | F3: peaks | 1.06x | 0.81x | 0.89x |
  | F3: surrogates, CPU s | 42.4 = 7.95x | 29.4 = 5.58x | 30.6 = 6.26x |
  | F3: the other rules | 8.4x | 7.1x | 7.9x |
  | F3: chapter without the experiments, CPU s | 87.5 = 16.4x | 66.8 = 12.7x | 69.1 = 14.1x |
  | Penobscot: transform, CPU s | 12.2 | 8.1 | 9.3 |
  | Penobscot: surrogates, CPU s | 64.3 = 5.29x | 59.4 = 7.36x | 64.0 = 6.90x |
  | Penobscot: chapter without the experiments, CPU s | 131.1 = 10.8x | 120.1 = 14.9x | 129.3 = 13.9x |

  Every tile job within memory_mb 256 (surrogate tiles 211-213 MB on F3, 241-245 MB on
  Penobscot), every job within its mem_mb.  r34's data outputs are r32's (the eleventh
  round's code, F3) and r33's (Penobscot) byte for byte, but ``classes_stats.json``'s
  k-means inertia in its 14th digit (scikit-learn sums it over threads; ``classes.npy`` is
  the same bytes) and ``kernels.json`` (the two new kernels).
* 12x: met in r33 on Penobscot (10.8x), missed in the five other section runs (12.7-16.4x).
  The ratio moves with the machine more than with this round's savings (~0.25 CPU s a
  surrogate, ~5 CPU s a chapter on F3): on this day's slower machine the rules other than
  the surrogates alone took 7.1-8.4x on F3 (6.5-7.0x the day before), and in r34 12x left
  each F3 surrogate 1.36 CPU s against the 1.55 its jobs spent.

Eleventh round, 2026-12-25 (what changed: the pick's exp and the band-limited voices' x pass;
every data output of both sections byte for byte the tenth round's, and the 22 whole-F3
arrays of the kernel check the same bytes as the per-pixel kernel's):

* where the surrogate pick's time went (one process, the kernel alone, per pixel of 64 rows
  of an F3 surrogate): replacing ``exp(e)`` by ``e`` took it from 2.0 to 1.5 us.  libm's
  ``expf`` is a call, so the lane loop around it ran scalar.  ``peaks_fast._expf`` writes
  glibc's ``expf`` out (a cubic in double precision, two table gathers) and vectorises: it is
  libm's bit for bit on every float32 of the kernel's domain [-27.6, 0] (1.1e9 values, a slow
  test), so the peaks are unchanged.  Six alternations, medians: the surrogate pick 1.57 ->
  1.35 us, the data's four peaks with derived widths 5.0 -> 3.7 us.
* the interpolation's second pass was half gathers (replacing them by a constant halved it).
  Each pixel's two taps are now one 64-bit gather of a pair laid out (c[q], c[q + 1 mod Mx]):
  an F3 surrogate's rows 0.34-0.39 -> 0.26-0.29 CPU s, the same bits.
* tried and not kept, each measured against the code before it: the voices' runs of equal
  taps written without gathers (median coarse width 216 of 951: runs of ~4, no faster); the
  spectra copied into the kernel's lane layout before the pick, or written in it by the
  interpolation (a cold 90 MB block picked 25% faster, but blocks as the jobs read them, just
  written or read, no faster: 0.95-1.12 against 0.90-1.39 CPU s a surrogate pick); skipping
  the last residual's energy where only the second height follows (no measurable change).
* jobs alone, 3035268 (the tenth round) and this round alternately, five times each, F3, the
  same output bytes; CPU s, range and median:

  | job | tenth round | this round |
  | --- | --- | --- |
  | peak tile (half the section, 4 peaks) | 2.10-2.65, 2.45 | 2.01-2.37, 2.06 (-16%) |
  | surrogate tile (10 surrogates) | 15.7-19.5, 18.8 | 13.6-20.8, 15.9 (-15%) |

  On an empty numba cache, alone, ``kernels_seismic`` compiles in 11.5 CPU s, peak RSS 266 MB.
* the chapter runs: r29 (this round's exp, the F3 run on a cache the edit had emptied:
  ``kernels_seismic`` compiled for 17.9 CPU s), r30 and r31 (both changes, a warm cache):

  | F3 | r28 (tenth round) | r29 | r30 | r31 |
  | --- | --- | --- | --- | --- |
  | transform, CPU s | 5.4 | 6.4 | 5.1 | 4.2 |
  | peaks | 0.93x | 0.76x | 0.77x | 0.89x |
  | surrogates, CPU s | 46.7 = 8.62x | 36.6 = 5.68x | 29.0 = 5.70x | 26.1 = 6.16x |
  | the other rules | 7.2x | 9.3x (6.5x without the compile) | 6.5x | 7.0x |
  | chapter without the experiments, CPU s | 85.9 = 15.9x | 96.2 = 14.9x (78.3 = 12.2x without the compile) | 61.9 = 12.2x | 55.7 = 13.1x |

  Penobscot (a warm cache in all three): transform 9.2 / 10.2 / 9.4 / 7.7 CPU s; peaks 0.96x
  / 0.74x / 0.68x / 0.79x; surrogates 71.8 / 68.9 / 52.0 / 48.4 CPU s = 7.8x / 6.75x / 5.54x
  / 6.29x; chapter 127.5 / 124.9 / 100.9 / 94.5 CPU s = 13.9x / 12.2x / 10.8x / 12.3x.  Every
  tile job within memory_mb 256 and every job within its mem_mb; every data output of r30
  the same bytes as r28's on both sections (``summary.json`` differs in its commit,
  ``kernels.json`` in the x pass's signature).
* 12x: met once (Penobscot, r30), missed by 1.7-9% in the other five.  The chapter's CPU
  seconds fell by a quarter to a third against r28, but on F3 the rules other than the
  surrogates are 6.5-7.0x alone: about twenty jobs that each pay their imports (0.3-0.8 CPU s;
  ~0.8 s more with numba's cache) and their reads of ``peaks.parquet``, which do not shrink
  with the transform.  In r31, 12x left the F3 surrogates 1.12 CPU s each against 1.38 spent
  (Penobscot 2.44 against 2.55).  One F3 surrogate measured apart: the pick 39%, the
  interpolation 29%, the voices 21%.

Tenth round, 2026-12-25 (what changed: the Gaussian-subtraction kernel and the band-limited
voices; every data output of both sections byte for byte r26's: peaks, boundaries, layer
contrasts, classes, claims, ``layers.json``, ``sparse.json``, the band-limited dominant peaks;
``summary.json`` differs in its provenance's commit only; figures and HTML pages carry timings,
ids and, since 9a3ce8a, the layers figure's rasterized dots; r26 ran 2b51374):

* the kernel takes 128 pixels at a time, each in a SIMD lane (``peaks_fast.LANES``): numba
  vectorises the loops over lanes (16 wide, interleaved 4 times, so fewer than 64 lanes run them
  scalar), while each pixel keeps the order of its own arithmetic and sums.  The peaks are bit
  for bit the per-pixel kernel's.  That was checked on the whole F3 section in 22 arrays: the
  data's four peaks with and without derived widths, two surrogates' picks, and a ky grid
  without the mirror.  A test asserts that a block is picked as its pixels one by one.
* each band-limited voice is windowed and scaled in place and cast straight into its float32
  buffers: the same bits, in memory and on disk; an F3 surrogate's voices 0.25-0.29 ->
  0.19-0.23 CPU s.
* the measure of the change is the jobs run alone, old code (8945ae2) and new alternately on
  the same inputs, five times each (two runs, then three).  Their outputs were the same bytes.
  F3, CPU s, range and median:

  | job | old | new |
  | --- | --- | --- |
  | peak tile (half the section, 4 peaks) | 2.75-3.84, 3.49 | 2.02-2.73, 2.16 (-38%) |
  | surrogate tile (10 surrogates) | 18.8-22.5, 20.4 | 16.1-19.2, 16.8 (-18%) |

  In the chapter runs below the peak tiles took 2.39 and 2.46 CPU s in r26 and 1.87-2.21 in
  r27 and r28: the machine's speed moved by as much between runs.

  In-process, two copies of the comparison at once, per pixel of 32 rows of the F3 cube: the
  data's four peaks 9.9-10.6 -> 6.5-7.0 us, a surrogate-style pick (2 peaks, the second's
  height only) 2.7-2.9 -> 2.1 us.  On an empty numba cache ``kernels_seismic`` compiles
  in 13.2 CPU s (9.8 before), peak RSS 260 MB (250).
* the chapter runs, r27 (the kernel) and r28 (both changes); the same code's runs moved more
  than the change between them, which is why the jobs above were timed side by side:

  | F3 | r26 (before) | r27 | r28 |
  | --- | --- | --- | --- |
  | transform, CPU s | 4.0 | 5.4 | 5.4 |
  | peaks | 1.33x | 0.86x | 0.93x |
  | surrogates | 40.1 s = 10.0x | 36.5 s = 6.81x | 46.7 s = 8.62x |
  | the rules other than the surrogates | 8.3x | 7.0x | 7.2x |
  | chapter without the experiments | 18.3x | 13.8x | 15.9x |

  In CPU seconds, F3's surrogates took 40.1 / 36.5 / 46.7 and the chapter 73.6 / 74.1 / 85.9:
  the ratios fell mostly because the transform's own seconds rose.  F3's transform tiles, the
  same code in all three runs, took 0.9-1.2 CPU s each in r26 and 1.2-1.5 s in r27: the machine,
  not the code, moved the denominator.  Penobscot: transform 7.5 / 8.3 / 9.2 CPU s; peaks 1.38x /
  0.87x / 0.96x; surrogates 74.4 / 86.1 / 71.8 CPU s = 9.9x / 10.3x / 7.8x; chapter 131.9 / 140.9
  / 127.5 CPU s = 17.6x / 16.9x / 13.9x.  Every tile job within memory_mb 256, every job within
  its mem_mb.
* 12x is still not met.  In r28 it leaves 1.36 CPU s a surrogate on F3 against 2.46 s spent,
  and 2.86 against 3.78 on Penobscot.  One F3 surrogate measured apart (2.24 CPU s): the pick
  42%, the interpolation of the voices to the pixels 34% (already a compiled kernel), the
  voices 15%.

Ninth round, 2026-12-24/25 (what changed: the data's pick and the band-limited scatter; on F3
every output the same to rounding, the boundaries, classes, claims, sparse.json and the
band-limited dominant peaks byte for byte):

* where the peak tiles' time went (pyinstrument, one F3 tile, 3.6 s): the kernel 2.4 s, numba's
  import and cache load 0.8 s (0.2 s of it scipy.linalg, which numba's BLAS check imports), the
  cube read 0.17 s; the four band-limited tiles each spent ~0.8 s starting up beside 0.45-0.72
  s of voices.
* ``peaks.derived_widths`` (default true): the data's pick derives the f/2 and 2f widths'
  Gaussians from the f width's, as the surrogates' did.  Whole F3 section, in-process: no chosen
  width changed in 440,313 pixels x 4 peaks, every field within 1.3e-5 relative, and 225 peaks
  (all on the kx = 0 line, where a peak and its mirror tie) came out as their mirror; half the
  section 2.90-3.30 -> 2.33-2.43 CPU s.  The last pick no longer updates a residual nothing
  reads (bit for bit the same peaks; 1.90 -> 1.77-1.83 s for that half, a quieter moment).
* ``sparse.n_tiles`` (default 2): the band-limited voices scatter over their own jobs, each a
  run of consecutive transform tiles written as one tile (every voice the bytes a one-tile job
  writes); the band-limited gather picks its dominant peak with derived widths (the position
  comes before any width: bit for bit).
* after r26, measured alone: the layers figure's boundary dots are rasterized in its SVG twin
  (the PNG the same bytes; its save 1.82-1.94 -> 1.25-1.37 CPU s, the SVG 3.3 -> 1.1 MB), and
  the layer contrasts' box differences run in place (the layer gather's outputs the same bytes
  on F3; ``contrast_map`` of a 3-attribute F3-sized field 38.7 -> 33.3 ms, ~0.2 s of the
  gather's 40 calls).
* F3, before (r23, this day's code before the round) / with derived widths and 2 band-limited
  jobs (r25) / and the last pick's residual skipped (r26, the round's code): transform 4.6 / 4.0 /
  4.0 CPU s; peak tiles 7.0 / 5.6 / 4.8 s, peaks with their gather 1.65x / 1.56x / 1.33x (goal
  1.5x: the ratio moves with the transform's own 4.0-6.8 s between runs this day); band-limited
  tiles 5.3 s in 4 jobs / 3.3 and 3.7 s in 2; the rules other than the surrogates 44.3 s = 9.7x
  / 39.0 s = 9.8x / 33.5 s = 8.3x; 19 surrogates 10.2x / 11.2x / 10.0x (their code unchanged);
  the chapter without the experiments 19.9x / 21.0x / 18.3x (goal 12x: not met).  Every tile job
  within memory_mb 256, every job within its mem_mb.  12x (r26) leaves 0.77 CPU s a surrogate
  against 2.11 s spent.  (r24, derived widths alone with 4 band-limited jobs: peaks 1.45x,
  transform 5.0 CPU s, chapter 19.3x.)
* Penobscot, the same two runs (r25, r26): transform 7.2 / 7.5 CPU s (11.9 in r22); peaks 1.35x / 1.38x
  (1.57x in r22); surrogates 10.9x / 9.9x; the other rules 7.4x / 7.7x; the chapter 18.3x /
  17.6x (17.3x in r22, whose transform took 11.9 s).  Every tile job within memory_mb 256
  (surrogate tiles 241-242 MB), every job within its mem_mb.
* the transform's CPU seconds, the denominator of every ratio, were 4.0-6.8 s on F3 and 7.2-11.9
  s on Penobscot in this day's runs of the same transform code; the per-job start-up that the
  rules besides the surrogates pay (~0.3 s a plain job, ~0.8 s one that loads numba) does not
  shrink with it.

Eighth round of 2026-12-24 (what changed: the jobs around the surrogates, their imports, reads
and figure saving; every array output the same, the PNGs byte for byte, the SVG twins cropped
to their PNG's box):

* where the other rules' time went (pyinstrument, F3): each job that reads ``peaks.parquet``
  (the layer gather, the pseudosection, the figures, the band-limited gather) spent ~1 CPU s on
  it, mostly pandas (its import, the frame's copies, ``duplicated``); the figure, claim and
  summary jobs loaded numba (~0.2 s) without running a kernel; the figures job spent half its
  saving on matplotlib's measuring draws (``bbox_inches="tight"`` draws a figure once to
  measure it, for the PNG and again for the SVG twin).
* ``peaks.parquet`` is read into validated numpy columns by ``ipsw9.io.read_columns``
  (pyarrow's ``ParquetFile``, the columns' buffers, ``validate_columns``: read_table's values,
  dtypes and messages, tests/test_io.py; for a numeric table pandas is not loaded), the same
  arrays on F3;
  ``save_figure`` solves the layout and the tight box once without a draw and draws each file
  once (the PNGs byte for byte matplotlib's own tight save); compare_transforms and transforms
  import the picker and the band-limited voices where they run them.  Each job alone, old and
  new code alternating, two or three runs each (a slower hour than r20's): the layer gather
  6.8-7.1 -> 5.4-5.8 CPU s (838 -> 702 MB), the pseudosection 5.4-5.6 -> 4.3-4.6 (856 -> 651
  MB), the band-limited gather 4.6-5.5 -> 4.0 (437 -> 368 MB), the figures 11.2-15.4 ->
  9.0-10.2 (659 -> 449 MB).
* F3, the whole chapter (r21, this round's code, the warm kernel cache of r20's; the transform
  6.8 CPU s against 6.3): the rules other than the surrogates 51.4 CPU s = 7.6x (r20: 55.5 s =
  8.9x); peaks 1.40x (1.52x); 19 surrogates 63.1 s = 9.3x (the same code as r20's 55.2 s:
  their jobs share the two cores with the denoising tiles, and their CPU seconds have moved by
  this much between runs before); the chapter without the experiments 114.5 s = 17.0x (17.7x;
  goal 12x: not met).  Every tile job within memory_mb 256 (surrogate tiles 204 MB, peaks
  175, band-limited 185), every job within its mem_mb.  12x leaves 1.56 CPU s a surrogate
  against the 3.32 s their jobs spent (2.1 times over; one surrogate measured apart took 2.52
  s, its pick 53%; without its pick it would take 1.54 s, so only a pick that cost nothing
  would fit).
* Penobscot, the same code (r22, the first Penobscot run since the kernels are compiled by
  ``kernels_seismic``: it loaded all 5 signatures in 0.3 CPU s, no tile job compiled one):
  wall 265 s; transform 11.9 CPU s; peaks 1.57x (1.24-1.55x before); 19 surrogates 122.0 s =
  10.2x (9.7-11.6x before); the other rules 84.0 s = 7.0x; the chapter without the experiments
  206.0 s = 17.3x (15.7-19.0x before).  Every tile job within memory_mb 256 (surrogate tiles
  239 MB, band-limited 211, peaks 176), every job within its declared mem_mb.  12x leaves 3.11
  s a surrogate against 6.42 spent (2.1 times over).

Seventh round of 2026-12-24 (what changed: the numba kernels are compiled once, by
``kernels_seismic``, before the jobs that run them; the report says where they were compiled,
:func:`kernel_compiles`):

* before it, on a fresh checkout (an empty numba cache), every tile job compiled the kernels it
  ran, both surrogate jobs at once: F3 (r17, the code before this round, a slower machine: the
  transform 9.8 CPU s) surrogates 126.4 CPU s = 12.9x and their tiles 292 MB, over memory_mb
  256; the same code with a warm cache (r18): 110.9 s = 11.4x, 250 MB.  Loading the
  surrogates' kernels measured alone: 10.1 CPU s and 266 MB peak RSS compiled, 1.3 s and 209 MB
  loaded.
* with it (this round's code, a faster machine; ``NUMBA_CACHE_DIR`` an empty folder for r19,
  the same folder filled for r20): ``kernels_seismic`` compiles the 5 signatures in 14.4 CPU s
  at 277 MB peak RSS (within its 500 MB) on the empty cache and loads them in 0.3 CPU s (1.1 s
  with its start-up) on the warm one; no tile job compiled a kernel in either run, and every
  tile job is within memory_mb 256 in both (surrogate tiles 232 / 220 MB, peak tiles 203 / 190,
  band-limited tiles 212 / 200).  r19 (cold): peaks 1.72x, surrogates 69.8 s = 12.0x, chapter
  without the experiments 25.0x (the compile's 15.0 s = 2.6x in it); r20 (warm): peaks 1.52x,
  surrogates 55.2 s = 8.8x, chapter 17.7x.  The surrogates' 14.6 s between the two runs,
  minutes apart, is not compiling (their timing files list none): the same code's CPU seconds
  moved by as much between earlier rounds' runs.
  12x (r20) leaves 1.03 CPU s a surrogate against 2.91 s spent: 2.8 times over.

Sixth round of 2026-12-24 (what changed: the transform's second FFT pass in place, byte for
byte the same cube; the 12x arithmetic printed by this benchmark):

* the report now ends with issue 15's arithmetic (:func:`twelve_x_budget`): what 12x the
  transform leaves each surrogate once the other rules are paid, against what the run's
  surrogate jobs spent a surrogate, and the shares of one surrogate's parts, measured apart in
  this process (:func:`surrogate_cost`: ``surrogate_attributes`` with the run's settings, each
  part timed where it is called).  On the fifth round's runs (``--report-only``), F3: 12x is
  66.2 CPU s, the other rules take 46.6 (8.4x), leaving 1.03 s a surrogate; the jobs spent
  2.58 s a surrogate, 2.5 times that; the pick is 52% of a surrogate, the band-limited voices
  16%, their interpolation 23%, so even a free pick leaves 1.24 s.  Penobscot: 2.70 s left,
  5.42 spent (2.0 times), 2.47 without the pick.  So 12x on F3 needs both a faster pick and
  faster rules besides the surrogates.  This round's run (r16, a busier hour: the one-pass
  floor 0.34 CPU s against 0.13, the surrogates 81.9 CPU s against 49.0 for the same code):
  F3 22.8x, 7.4 times over the surrogates' budget; Penobscot 16.1x, 1.8 times.  Every tile job
  within memory_mb 256 and every job within its mem_mb on both.
* tried and not kept: the pick kernel across 8 pixels at once (each pixel's sums in their order
  in its own lane, bit for bit the kernel's peaks on one F3 surrogate for 2 and 4 peaks) ran
  1.8-1.9x slower: numba left most of the fixed 8-lane loops scalar (a bilinear form alone, in a
  micro-benchmark, 4-5x slower across lanes than pixel by pixel: the arrays' strides are known
  only at run time and their memory may alias, as far as LLVM can tell).  A call-free polynomial ``exp`` for the width fit: the pick 5-6% faster,
  the Gaussians 1 ulp apart in 0.03% of factors; gathering 16 pixels' spectra at a time, and
  the energy pass fused into the gather: no faster, or slower.  The pick's first pass (gather,
  energy, highest point) is ~0.9 us of its 3.4-4.0 us a pixel (1.5-1.75 s a F3 surrogate);
  each of the six widths ~0.35 us.
* the second 1D pass of each voice's inverse FFT runs in place (``overwrite_x``; the same
  bytes in every tile of the F3 and 2048 x 2048 cubes, and in an F3 denoising tile, which
  transforms its windows in stacks through the same code): a batch holds no second full-size
  complex array.  2048 x 2048 transform tiles, run alone: 218-267 -> 186-235 MB, every one
  now within memory_mb 256 (the tracemalloc peak of a voice: 3.03 -> 2.03 complex images,
  tests/seismic/test_stransform.py).  The band-limited, denoising and surrogate tiles at
  2048 x 2048 stay over 256 MB (397, 362, 397 MB: their float64 and complex128 per-pixel
  fields beside the ~170 MB of interpreter and compiled kernels).

Fifth round of 2026-12-24 (what changed: reads through memory maps, the surrogates' jobs; every
output byte for byte the same, the explorer's page but for Bokeh's random element ids):

* synthetic 2048 x 2048 end to end with the fourth round's code (wall 956 s; transform 32.9 CPU
  s, peaks 1.93x, 19 surrogates 15.9x, the chapter without the experiments 25.1x): surrogate
  tiles 387-393 MB within their declared 627 (one surrogate's fields at 2048^2 - the image, the
  surrogate, its spectrum, six attribute maps - are ~170 MB beside the ~170 MB interpreter and
  kernels, so no tile of that section fits memory_mb 256: the sparse tiles 387, the denoising
  362, the transform 261 MB).  One job over its declaration: claims_seismic, 5246 MB against
  4800.  Its 256 sampled local spectra were read through the cube's memory map, and each value
  read mapped the pages around it (64 KB and more) into the job's resident set; the explorer's
  pass over every voice so held all 6.2 GB of the cube (8237 MB).
* ``STCube.pixel`` and ``STCube.voice`` (and the layer test's ``surrogate_maps``) now read by
  positioned reads (``ipsw9.io.read_mapped``, ``pread_exact``): the same values, none of the
  file left resident (tests/seismic/test_stransform.py measures it in a fresh process against
  the map).  At 2048 x 2048, the same inputs, alone: claims 5371 -> 820 MB (the same
  ``claims.parquet``), explorer 8436 -> 2434 MB and 7.0 -> 3.8 CPU s.  In the runs below: claims
  829 -> 215 MB (F3) and 1478 -> 215 (Penobscot), explorer 1087 -> 467 and 1949 -> 686, the
  peaks' gather (Figure 3.3's pixel) 589 -> 175 and 703 -> 223; their mem_mb declarations
  refitted (claims 300 MB + 160 B a pixel; explorer 210 MB + 4.5 x max_mb + 620 B a pixel:
  it holds ~3.8 MB more a MB of its page, 480 -> 785 MB on F3 from 20 to 100).  The layer
  gather's 840 / 1576 MB did not move: its surrogates' maps were never the bulk of it.
* ``layers.n_tiles`` (default 2): the surrogates scatter over their own jobs instead of the
  transform's four (each job's start-up, interpreter and compiled kernels, is ~1.2 CPU s).
  The surrogate tiles with 10 surrogates each: 205 MB (F3), 237 (Penobscot), as with 5.
* F3, whole chapter, one run (a quieter hour than the last round's second run: transform 5.5
  CPU s against 5.6 / 7.2): wall 119 s; peaks 7.5 CPU s = 1.37x; 19 surrogates 49.0 s =
  8.87x; the chapter without the experiments 95.6 s = 17.3x (goal 12x: not met; 21.4x / 20.4x
  in the last round's runs).  Every tile job within memory_mb 256, every job within its mem_mb.
* Penobscot, the same run: wall 212 s; transform 10.6 CPU s; peaks 1.34x; surrogates 9.72x;
  chapter without the experiments 16.9x (19.0x last round).  Every tile job within memory_mb,
  every job within its mem_mb.
* synthetic 2048 x 2048 end to end with this round's code (wall 1231 s in a busier hour: the
  one-pass floor 3.38 CPU s against 1.59 in the first run, the transform 42.2 s against 32.9):
  every job within its declared mem_mb (claims 800 MB of 940, explorer 2369 of 2780, the
  peaks' gather 805 -> 480, the layer gather 6324 -> 6066 of 7200; the two surrogate tiles 397
  MB of 627).  Peaks 2.00x, 19 surrogates 18.6x, the chapter without the experiments 28.4x.
* what 12x would take: in the F3 run the rules other than the surrogates are 46.6 CPU s
  (8.5x) alone, so the 19 surrogates would have to fit 3.5x, 1.0 CPU s each; one costs 2.6-2.7
  s alone (pick 1.4, interpolation 0.55-0.67, coarse voices 0.46), so even a free pick leaves
  it above that.  Tried this round and not kept: the widths' reductions of the pick
  interleaved (the same bits, 16% slower); the interpolation's second pass in float32 (9%
  faster, amplitudes up to 1.2e-5 apart).  The exps are 40% of the pick kernel (measured by
  replacing them); no SIMD exp (SVML) is available to numba here.

Fourth round of 2026-12-24 (what changed: the surrogate tiles' memory; the layer test's
outputs byte for byte the last round's on F3 and Penobscot, and one 2048 x 2048 surrogate's
maps byte for byte the old code's):

* the band-limited voices of a surrogate are held in memory only where the job's resident set,
  read once numba's kernels are loaded (a 16 x 16 warm-up through the same path: 62 MB after
  the imports, ~170 MB with the kernels), plus the voices and the pick's working set fit
  ``memory_mb``; else on disk.  On disk they are laid out band-major (16 bands of image rows,
  each with the coarse rows of every voice it reads, ~11% more file) and written by positioned
  writes, then mapped: the kernel maps 64 KB around each page fault, so voice-major a block of
  a few rows mapped a third of Penobscot's voices (+54 MB); now one band (+11 MB).  A 768 x 768
  field's 116 MB of voices are read in 26 MB (tests/seismic/test_sparse.py; 57 MB before).
* the rest of a surrogate job's peak: the attribute maps held as float32 (the precision stored),
  a pick block of memory_mb / 32 (4 MB: the pick 5.0-5.6 s against 4.8-5.4 s with 16 MB on
  Penobscot), int32 interpolation taps, the trace attributes in bands of traces (the same bits;
  F3 0.05 s and 14 MB traced peak against 0.05-0.10 s and 31 MB), the maps written in two
  parts (no float64 six-field concatenation, 43 MB on Penobscot) and not held while the next
  surrogate runs.
* the C heap's free pages are given back (``release_free_heap``, glibc's ``malloc_trim``)
  before a surrogate's budget check and before its pick: numpy's freed temporaries under a
  live block had stayed resident, ~5-25 MB more a surrogate (Penobscot tile 261 -> 234 MB).
* one surrogate tile (4 surrogates), old and new code alternating: F3 346 -> 207-220 MB,
  11.3-12.8 -> 12.8-14.4 CPU s; Penobscot 504-505 -> 234-237 MB, 27.3-29.5 -> 31.2-33.7 s
  (this hour; 23.4 -> 26.3 s in a quieter one): 10-15% slower, from the voices' trips to disk
  and the smaller pick block (in-process on F3 ~0.1-0.3 s and ~0.1 s of ~2.7 s a surrogate,
  within this machine's noise).  A larger ``memory_mb`` keeps the voices in memory, as
  before.  One 2048 x 2048 surrogate in a fresh process (with the section's simulation):
  771 -> 447 MB, 32.6 -> 30.0 CPU s.  The surrogate tiles' mem_mb is now the other tiles'
  (1.2 memory_mb + 80 bytes a pixel: 340 / 375 / 627 MB on F3 / Penobscot / 2048^2; it was
  663 / 769 / 1524).
* F3, the whole chapter, two runs (before / after the heap trim): wall 147 / 169 s; transform
  5.6 / 7.2 CPU s; peaks 8.8 / 10.0 s = 1.56x / 1.40x; 19 surrogates 65.0 / 78.1 s = 11.5x /
  10.9x (51.2-70.8 s in the last round's runs); chapter without the experiments 120.4 /
  146.0 s = 21.4x / 20.4x (goal 12x: not met).  Every tile job within memory_mb 256 in both
  (surrogate tiles 216 / 205 MB, peak tiles 175, band-limited 185), every job within its
  declared mem_mb.
* Penobscot, the same two runs: wall 258 / 272 s; transform 12.1 / 12.2 CPU s; peaks 1.52x /
  1.55x; surrogates 130.3 / 141.9 s = 10.8x / 11.6x; chapter without the experiments 18.5x /
  19.0x.  Surrogate tiles 248-261 / 234-235 MB: every tile job within memory_mb 256 after the
  heap trim; every job within its declared mem_mb.

Third round of 2026-12-24 (what changed: the peaks' gather and the figures' saving):

* the peaks' gather builds no DataFrame: the tiles' peaks go from numpy columns
  (``PeakSet.columns``) through ``ipsw9.io.validate_columns`` (``validate_table``'s checks and
  messages, compared case by case in tests/test_io.py) into Arrow buffers
  (``ipsw9.io.arrow_table``), dictionary pages only for the integer keys ``y, x, rank``; pandas
  is never imported.  F3's gather, old and new code on the same tiles: 2.2 -> ~1.1 CPU s,
  668 -> ~600 MB, ``peaks.parquet`` 89 -> 78 MB and 0.62 -> 0.17 s to read; the same table
  (``assert_frame_equal``, exact).
* ``save_figure`` solves each figure's layout once, for the PNG, and draws the SVG twin with
  it (the PNGs' bytes unchanged): F3's six seismic figures, saving alone, alternating runs
  9.3-9.6 -> 7.5-8.3 CPU s.
* F3, three runs of this code in one day (the first in a quiet hour; unchanged rules moved by
  up to 60% between them, denoising tiles 86-135 CPU s): wall 128 / 149 / 192 s; transform
  5.4 / 5.7 / 7.2 CPU s; peaks (tiles + gather) 7.7 / 8.4 / 14.4 s = 1.44x / 1.46x / 2.00x
  (the gather 0.8-1.2 s; the 1.5x goal met in two of the three); 19 surrogates 51.2 / 70.8
  / 69.6 s = 9.5x / 12.4x / 9.7x; chapter without issue 16's experiments 101.3 / 132.1 /
  141.9 s = 18.9x / 23.1x / 19.7x (goal 12x: not met; the rules other than the surrogates
  are alone 9.3-10.8x).  Every job within its declared mem_mb; over memory_mb 256: the surrogate
  tiles only (348-397 MB).
* Penobscot crossline (the third F3 run's hour): wall 232 s (211-298 s last rounds);
  transform 12.3 CPU s; peaks 15.3 s = 1.24x (gather 1.4 s, 726 MB; 16.6 s = 1.53x in the
  first round of the day); 19 surrogates 112.1 s = 9.1x; chapter without the experiments
  193.3 s = 15.7x (16.5-17.6x last rounds).  Every job within its declared mem_mb; over
  memory_mb 256: the surrogate tiles (563 MB).
* where a peak tile's time goes (pyinstrument, F3): importing numba 0.44 s and loading its
  cached kernels 0.88 s (numba's ``CPUContext.refresh`` imports ``scipy.linalg.cython_blas``
  for its array registry, 0.35 s), the rest the kernel.  A surrogate (4 of them in one tile
  job, 21.5 s under the profiler): the pick kernel 10.8 s, the band-limited voices'
  interpolation kernel 4.0 s, the coarse voices 2.5 s, numba's import and cache loads
  1.2 s.  Their memory: ~170 MB before any data (interpreter, numpy, scipy.fft, numba and its
  kernels) and ~129 MB traced numpy peak a surrogate (coarse voices 83 MB at n_sd 5, the
  pick's block 32 MB, the maps 14 MB); holding the coarse voices on disk gives ~302 MB
  against ~342 MB, 10% slower: not kept.
* the figures job (F3, pyinstrument, before the layout change): saving 12.6 of 15.8 s
  (constrained layout 3.85 s, text layout and PNG encoding most of the rest), reading the
  peaks 0.8 s, imports 1.7 s.

Second round of 2026-12-24 (what changed: the section's denoising, issue 16, scatters over
jobs; nothing on the path of issue 15's ratios):

* the section's S-transform denoising left the experiment's job: ``denoise_seismic`` runs the
  synthetic experiment and writes the calibration, ``denoise_tile_seismic`` (``n_tiles`` jobs)
  denoises a contiguous part of the section's windows, ``denoise_section_seismic`` blends them
  in window order and runs the baselines: the same bytes as one process (tested; F3 against
  the old code's output and the 2048 x 2048 section against the last round's, both bit for
  bit).  The windows go 30 to a stack instead of 120 (a row of voices ~8 MB): a quarter of
  F3's windows, two runs each, 28.2-29.9 -> 23.8-25.6 CPU s and 280-289 -> 140-144 MB.
* F3, the code before and after in the same hour (before / after / after again): wall
  179 / 173 / 159 s; the section's denoising 119.2 CPU s in one job of 433 MB against
  102.4-105.5 s in four of 137-140 MB (plus the experiment, 3.3-3.6 s, and the blend,
  1.8-2.3 s); every job within its declared mem_mb, the denoising tiles within memory_mb.
  The same unchanged rules moved again with the machine (surrogates 61-78 CPU s, 52.7 in the
  first run of the day): peaks 1.60-1.67x, chapter without the experiments 19.0-22.3x.
* 2048 x 2048 (the denoising alone, two parts at a time): the four parts 232-251 CPU s each
  (975 s in all, 981 s in one job last round), 338-371 MB each against 2493 MB for the old
  job; the blend 22 CPU s, 3013 MB (declared 3316).  Over memory_mb 256 at this size: the
  parts' windows (69 MB) and the section's two float64 copies (64 MB).
* Penobscot (its first run with the scatter, a slower hour): wall 298 s (211 s last round);
  the denoising 231.8 CPU s in four jobs of 159 MB (191.5 s in one last round), surrogates
  142.4 s (100.4 last round: the same code), chapter without the experiments 17.6x.

Round of 2026-12-24 (what changed: issue 16's denoising of the section, which had kept the
large sections from finishing; nothing on the path of issue 15's ratios):

* the S-transform denoisers transform stacks of 128 equal tiles with one call per voice
  (``stransform_stack``) instead of one call per voice row per tile, and both denoisers share
  each tile's transform; the denoised sections are the same bytes (tested per tile, and
  checked against the last round's F3 output, all five methods bit for bit).  F3's section
  denoising alone, old and new code in the same hour: 300.2 -> 101 CPU s
  (``benchmarks/seismic_denoise.py`` reruns the comparison on a crop).
* F3, whole inline 362 (wall 137 s for the whole chapter, 445-584 s in earlier rounds): the
  denoising job 110.1 CPU s (330.7 last round).  The transform took 5.4 CPU s (6.6 last round,
  the same code), so the ratios of unchanged rules rose: peaks 9.4 s = 1.74x (not the 1.5x
  goal in this run; 9.6 s = 1.47x last round), 19 surrogates 54.2 s = 10.0x, chapter without
  issue 16's experiments 109.2 CPU s = 20.2x (114.5 s = 17.4x last round).  Every job within
  its declared mem_mb; tile jobs over memory_mb: the surrogate tiles (346 MB).
* Penobscot crossline, end to end for the first time with its denoising and claims (wall
  211 s): transform 10.9 CPU s; peaks 16.6 s = 1.53x; surrogates 100.4 s = 9.2x; denoising
  191.5 s; chapter without the experiments 178.7 CPU s = 16.5x (203 s = 19.0x last round).
  The claims job (its first run at this size) held 1511 MB against 1316 declared: its
  declaration is refitted through F3, Penobscot and 2048 x 2048 below.
* synthetic 2048 x 2048, end to end for the first time (about 21 min wall; the chapter's
  claims and issue 16's experiments included).  Its first run stopped in the transform
  comparison, which holds every transform's cube of the synthetic section in memory: 23.8
  GB, killed by the kernel's OOM killer.  It now compares the section's central window of
  at most ``transforms.max_shape`` (default 256 x 256, which the default 160 x 256 section
  fits whole): 32 CPU s, 1657 MB.  Transform 31.2 CPU s; peaks 70.8 s = 2.27x (tiles 59.8,
  gather 10.9), floor 5.8 s; 19 surrogates 645 s = 20.7x (34 s each; 821 s, 43 s each, in
  the last run at this size); layer gather 82.6 s; claims 51.5 s; the section's denoising
  981 CPU s on one core (it had been stopped after 30 min); chapter without the
  experiments 996 CPU s = 32.0x (1145 s = 33.8x without claims last time), whole chapter
  2029 CPU s.  Peak RSS: denoising 2493 MB and claims 4059 MB, over their declarations of
  1500 and 3200: both are now fitted through the three sections (denoising 800 MB + 600
  B/pixel, claims 700 + 1000), and every job is within its declared mem_mb.  Tile jobs over
  memory_mb 256: transform tiles 261 MB, band-limited tiles 396, surrogate tiles 951.
* tried, not kept: (1) the pick kernel with 16 pixels in the SIMD lanes (each pixel's sums
  in its own lane, in the scalar kernel's order): bit for bit the scalar kernel's peaks, but
  0.85-1.0x its speed (one F3 block, best of 3): the Gaussians' libm ``expf`` calls stay
  scalar and are most of each width's cost (0.36-0.4 us of 59 exps a width), and without
  them the lanes gained nothing measurable.  (2) A fixed malloc mmap threshold
  (``MALLOC_MMAP_THRESHOLD_``) in the tile jobs: a surrogate tile 354 -> 336 MB, but +3.4 s
  of system time (page faults on every large allocation).  (3) The F3 surrogates' coarse
  voices in a mapped file: 327 -> 288 MB, still over memory_mb 256 (~170 MB are the
  interpreter, numpy, scipy.fft and the numba kernels before any data), and 3-5% more CPU.

Second round of 2026-12-23 (what changed: large fields' surrogates and the transform's
memory; jobs' imports):

* synthetic 2048 x 2048, one job at a time, old and new code side by side (two runs each,
  alternating): a surrogate whose coarse voices (790 MB) exceed memory_mb now keeps them in a
  deleted temporary file mapped into memory, given back to the file every 1/16 of the image
  (``BandLimitedVoices(workdir=...)``), instead of writing a 6.2 GB band-limited cube and
  picking from it: 49.4-56.4 -> 35.6-38.0 CPU s, peak RSS 673-731 -> 663 MB, the six maps
  bit for bit the same.  A transform tile gathers each voice's block from the spectrum at
  indices modulo the image's size instead of from the spectrum tiled 2 x 2: peak RSS 385 ->
  254 MB (within memory_mb 256), the same bytes, the same CPU time (7.0-7.1 s).  The chapter
  was not rerun end to end at this size.
* F3, whole inline 362, final code (its only changes on this path: the summary job no longer
  imports scikit-learn, 1.5 -> 0.6 s to start; the transform's gather): transform 6.6 CPU s
  (9.5 in the first round's run B, the same transform code: the machine, not the code);
  peaks 9.6 s = 1.47x (tiles 7.7, gather 2.0; the 1.5x goal met in this run); 19 surrogates
  56.4 s = 8.6x; chapter without issue 16's experiments 114.5 CPU s = 17.4x (143.8 s = 15.1x
  in run B: the absolute seconds fell by a fifth, the transform's by 30%).  Peak RSS:
  transform tiles 91 MB (106), peak 175, sparse 185, surrogate tiles 346 (the only tile jobs
  over memory_mb 256); every job within its declared mem_mb.  The 12x goal stays out of
  reach for the reasons below: the pick of each surrogate is scalar code, and ~25 jobs each
  pay 0.2-1.1 CPU s of interpreter and imports against a transform of ~1.6 CPU s a tile.

Round of 2026-12-23 (2 shared cores; CPU seconds of the same unchanged code moved by 25%
between runs of the same day, so only ratios within one run are compared):

* what changed: the tile jobs import no table library (pandas loads pyarrow: ~110 MB and ~0.5
  CPU s a process; CONTRIBUTING rule 11, tested); the surrogates' pick derives the 0.5/2.0 and
  0.7/2.8 widths' Gaussians from the 1.0 and 1.4 ones (4th power and 4th root: kernel -11%,
  the layer test's p-values, boundaries and q95 identical, tests/seismic/test_layers.py; the
  data's peaks keep the exact kernel, bit for bit); the analytic signal of the trace
  attributes by scipy.fft (bit-equal to scipy.signal.hilbert, whose import cost ~0.4 CPU s and
  ~40 MB a surrogate job); the band-limited reader gathers its taps into contiguous rows (same
  bits, -15%); issue 16's figures are a job of their own (``experiment_figures_seismic``,
  counted with the experiments).  Tried, no gain, not kept: the bilinear form in a compiled
  function of its own (the kernel's machine code has almost no packed ymm arithmetic; the
  separate function was no faster), smaller pick blocks for the surrogates (slower), float32
  or split width-fit sums.
* F3, whole inline 362, final code (run B) against the code before this round (run A, the
  same day, cold numba caches in its first jobs):

  | | A | B |
  | --- | --- | --- |
  | transform (4 jobs) | 7.6 CPU s | 9.5 CPU s (same code; slower machine) |
  | peaks, tiles + gather | 1.57x | 1.63x (the 1.5x goal: not met in this run) |
  | 19 surrogates | 9.27x | 6.70x (3.4 CPU s each, job start included) |
  | figures | 2.48x | 1.53x (issue 16's two now apart: 1.00x) |
  | chapter without issue 16's experiments | 18.7x | **15.1x** (goal <= 12x: not met) |
  | peak RSS: transform / peak / sparse / surrogate tiles | 210 / 319 / 328 / 536 MB | 106 / 175 / 186 / 346 MB |

  Only the surrogate tiles are over memory_mb 256: their coarse voices (83 MB) on top of
  ~175 MB for the interpreter, numpy, scipy.fft, numba and the compiled kernels.  Every job
  is within its declared mem_mb (the declarations of the sparse gather, figures,
  pseudosection, explorer, peak gather and claims were raised this round: at 2048 x 2048 the
  pseudosection and explorer were within 0.1% and 2% of theirs, the sparse gather and the
  figures over theirs on F3).  Why 12x is still out of reach on F3: the transform is only
  ~2 CPU s of work per tile job; the chapter's ~27 other jobs each start an interpreter
  (0.2-1.1 CPU s with their imports), and the 19 surrogates are each a band-limited
  transform plus the exact pick of the data (kernel ~1.2 s, reader ~0.6 s of ~3 s).
* synthetic 2048 x 2048 (code of this round from the peak tiles on; denoise_seismic, the
  section's own denoising (issue 16), ran past 30 minutes on one core and was stopped, so the
  claims step, which reads its table, did not run): transform 33.8 CPU s; peaks 83.4 s =
  2.46x (tiles 68.4, gather 15.0), floor 6.8 s; surrogates 821 s = 24.3x (43 s each: their
  coarse voices, 790 MB, exceed memory_mb and go through a temporary full cube); layer
  gather 84 s = 2.5x; pseudosection 33 s; sparse tiles 26 s and gather 27 s; figures 27 s;
  chapter without the experiments (and without claims) 1145 CPU s = 33.8x.  Peak RSS: peak
  tiles 212 MB (544 last round: now within memory_mb), transform tiles 389, sparse tiles 388,
  surrogate tiles 948; gathers: layers 6.1 GB, pseudosection 6.0 GB, explorer 8.2 GB, figures
  4.1 GB; every job within its declared mem_mb.
* Penobscot crossline (1501 x 601, SEG-Y; final code; its denoising was stopped after 4.5
  CPU min, so claims did not run): transform 10.7 CPU s; peaks 16.5 s = 1.54x (tiles 13.2,
  gather 3.3); surrogates 121.8 s = 11.4x (6.4 s each, coarse voices in memory); layer gather
  11.5 s; chapter without the experiments (and claims) 203 CPU s = 19.0x (last round 221 s =
  19.4x).  RSS: transform tiles 130 MB, peak tiles 176, sparse tiles 212, surrogate tiles
  539; gathers up to 2.0 GB (explorer); every job within its declared mem_mb.  At this size
  the surrogates are 60% of the chapter.

Previous round (pyinstrument and process_time parts on F3, side by side with the code before it
in the same minutes; 2 cores shared with three other sessions, load 1-9, so CPU seconds are
inflated by 10-20% from run to run and only ratios within one run are compared):

* one F3 surrogate (band-limited voices, 41 x 9): 3.1 -> 2.5 CPU s (best of 3, old and new
  alternating; its six maps bit-equal to the old code's).  Its parts: phase surrogate 0.06 s,
  coarse voices 0.3-0.4 s, interpolation 0.81 -> 0.55 s (every voice of a block in one
  compiled call, real and imaginary parts apart; bit-equal to the numpy reader), pick
  1.57 -> 1.22 s (kernel 4.0 -> 2.8 us/pixel: each highest point from row maxima kept in the
  contiguous energy and subtraction passes instead of a strided scalar scan; bit-equal peaks,
  and 11.0 -> 9.6 us/pixel for the data's 4 peaks), trace attributes 0.05-0.09 s.
* inside the pick kernel (2.8 us/pixel, parts removed one at a time): libm ``expf`` ~1.0 us
  (6 widths x 59 Gaussian factors per pick), the width fit's float64 sums ~0.4 us (serial, in
  numpy's order so the peaks stay bit-equal; running the six widths' sums side by side was
  slower), the bilinear forms ~0.2 us, the strided copy, refinement and subtraction pass the
  rest.  A branch-free polynomial float32 exp gained 10% (LLVM does not vectorise it inside
  the kernel) and changes bits: not kept.  What would cut the pick in half: a kernel with
  pixels in the SIMD lanes (the exps vectorised), or the 0.5/2.0 and 0.7/2.8 widths'
  Gaussians from the 1.0 and 1.4 ones by squaring / square roots (2 exps instead of 6 per
  point; not bit-equal, would need its own equivalence test on the layer statistic).
* the layer gather 9.3 -> 6.3 s: box means by slices where both windows fit (bit-equal, 4x),
  p-values by searching the sorted null in sorted order (same counts, no cache misses on a
  pooled null of 8 million values), its 95% quantile read off the sorted null, neighbour
  correlations without reshaped copies (to 1e-15).  Tested against direct loops.
* numba: a job loads the pick kernel from its cache in ~0.5 CPU s; after the kernel's source
  changes, the first jobs compile it (~5.5 CPU s each).  Runs here are with warm caches, as
  any second run of the same code.
* memory: peak tiles write their peaks block by block (``peaks.write_peak_tile``, the same
  .npy bytes): a 2048 x 2048 half-section tile (41 x 9 voices, memory_mb 256, measured on a
  sparse all-zero cube) 885 -> 244 MB peak RSS, now within memory_mb; F3 tiles 291 -> 239 MB.
  A surrogate fills its four maps block by block and keeps its coarse voices once (flat
  real/imaginary float32): one F3 surrogate 442 -> 361 MB; at 2048^2 the job no longer holds
  the section's two peaks x five fields (335 MB; not measured there).  The gathers are as
  before (layers 6.2 GB at 2048^2).

F3 now (whole inline 362, 19 surrogates, default settings), two runs:

* run A (load 1-8): transform 7.0 CPU s; peaks 8.5 s = 1.23x (tiles 6.1, gather 2.4);
  surrogates 53.8 s = 7.7x (2.8 s each); layer gather 6.3 s = 0.90x; figures 15.3 s (now
  also the denoising and transform-comparison figures: 8.4 s before they joined); chapter
  without issue 16's experiments 111.1 CPU s = 16.0x the transform: issue 15's 12x goal is
  NOT reached (the same 16.0x as the last round's run, whose figures were 7 s lighter).
  Issue 16's experiments, which joined the chapter after the goal was set: denoise 265.9 s
  (38x), transform comparison 66.3 s (9.5x): the whole chapter 443.6 CPU s = 63.8x; wall
  584 s (the denoising alone runs for minutes on one core).
* run B (final code, load 1.4-3.6 but busier during the surrogates): transform 7.0 CPU s;
  peaks 11.2 s = 1.59x (tiles 9.1, gather 2.1); surrogates 65.3 s = 9.3x (3.4 s each);
  layer gather 8.1 s; figures 15.4 s; chapter without the experiments 127.4 CPU s = 18.1x;
  with them (denoise 294.3 s) 489.5 s = 69.7x; wall 445 s.  The two runs of nearly the same
  code differ by 13%: on this shared machine one run's ratio is good to about +-15%.
* peak RSS, F3 (runs A / B): surrogate tiles 601 / 452 MB (B keeps the coarse voices once;
  483 in the last round), peak tiles 239 / 239 (291), layer gather 878 / 880 (962); every
  job within its declared mem_mb.  Tile jobs over memory_mb 256: the surrogate tiles only.
* outputs against the last round's F3 run: peaks.parquet (1.76 million rows), boundaries,
  contrast and classes identical; layers.json differs only in the neighbour correlations
  and their z-scores, by ~1e-13 (the same p-values).
* not rerun this round: Penobscot and the 2048 x 2048 synthetic end to end (the tables below
  are the last round's).

Earlier rounds: where the time went (pyinstrument on F3; the issue's table had pick_peaks 37.5 s = 5.2x,
detect_layers with 6 surrogates 142 s, sparse_seismic 41.7 s, transform 7.2 s):

* peaks: the numpy Gaussian subtraction spent 73 us/pixel on ``(pixels, voices, widths)``
  temporaries; the compiled kernel (``peaks_fast``) takes 11 us/pixel (benchmarks/
  seismic_peaks.py), peaks equal to float32 rounding.  Above the kernel: interpreter start-ups
  (numpy, pandas, numba ~0.65 CPU s each; scipy.fft, 0.25 s more, is now imported only by jobs
  that transform) and the gather's table.  The figures left the gather (figures_seismic), and
  the row tiles are ``peaks.n_tiles`` (default 2) jobs apart from the transform's voice tiles:
  a row tile reads every voice tile, so picking inside a transform job cannot work.
* the layer test: each surrogate was a whole transform to a temporary cube plus a pick (7.4
  CPU s on F3).  Now its local spectra are its band-limited voices (``layers.surrogate_voices:
  band_limited``, section 3.6's non-redundant transform: coarse FFTs cost a tenth of the
  transform's) held on their coarse grids and interpolated block by block while picked, no cube
  written: 4.4 CPU s (one F3 surrogate, parts timed by process_time, same order as a
  pyinstrument profile: pick kernel 2.2 s, coarse voices 0.3 s, interpolation 0.8 s,
  surrogate and trace attributes ~0.4 s).  The null agrees with the full-transform null
  (tests/seismic/test_real.py on an F3 crop, 6 surrogates each way: contrast 95% quantile within 3%, boundaries Jaccard
  > 0.9, correlation z-scores within 0.3; on a 128 x 192 F3 crop, 8 surrogates: q95 0.852 vs
  0.846, boundaries Jaccard 0.98, identical Monte-Carlo p-values).  The pick is now most of a
  surrogate and is exact (the same kernel as the data's), which is why the chapter stays above
  12x.  The gather derives the combined detector's contrasts from the spectral and trace ones
  (exact: both are RMS over attributes).
* the cube writer lost 90% of its time to first-touch page faults (one reused buffer,
  ``pwrite``); sparse_seismic reads the transform's tiles and interpolates by two taps in tile
  jobs (the amplitude pass compiled).

Measured on 2 shared cores (load average 5-9 from other sessions: CPU seconds are inflated by
contention, ratios within one run are comparable), 19 surrogates, memory_mb 256:

* F3, whole section (463 x 951), final code on a quiet machine (load ~1): wall 88 s (was 186);
  transform 7.2 CPU s; peaks 9.6 s = 1.34x (2 tiles 1.05x, gather 0.29x), floor 0.20 s;
  surrogates 62.7 s = 8.7x (3.3 s each), layer gather 9.3 s = 1.29x, figures 8.4 s = 1.16x;
  whole chapter 114.9 CPU s = 16.0x the transform (was 185 s = 28x; the 12x goal is not
  reached).  Two earlier runs under load 5-9, 4 peak tiles: 15.2x and 16.5x, peaks 1.39x and
  1.56x.
* Synthetic 2048 x 2048, end to end (wall 1837 s): transform 61.5 CPU s (4 tiles); peaks
  75.3 s = 1.23x (tiles 60.2 s, gather 15.1 s), floor 3.6 s; surrogates 878 s = 14.3x (46 s
  each: their coarse voices, 790 MB, pass memory_mb and go to a temporary 6.2 GB cube),
  layer gather 150.7 s = 2.45x; band-limited tiles 36.7 s, sparse gather 25.7 s,
  pseudosection 41.3 s, claims 42.9 s (the trace k-means baseline), figures 22.8 s; whole
  chapter 1347 CPU s = 21.9x the transform.  RSS of the gathers: layers 6.2 GB, pseudosection
  5.7 GB, figures 3.8 GB, explorer 8.0 GB (each reads whole per-pixel tables or maps).
* Penobscot crossline (1501 x 601, SEG-Y; final code): transform 11.4 CPU s; peaks 16.6 s =
  1.45x (2 tiles 1.17x, gather 0.29x); surrogates 127.6 s = 11.2x (6.7 s each, coarse voices
  in memory; 8.4 s each when they went through a temporary cube), layer gather 21.6 s = 1.89x;
  whole chapter 221 CPU s = 19.4x the transform (was 334 s = 29x); wall 223 s.
* RSS against memory_mb 256 (declared ``mem_mb`` = base + bytes per pixel, fitted through F3
  and 2048 x 2048 in workflow/rules/seismic.smk): transform 169 / 453 MB, band-limited 250 /
  446, peak tiles 258 / 544, surrogate tiles 483 / 1357 (F3 / 2048^2; Penobscot 194, 278,
  362, 700: every job within its declared mem_mb).  The voice buffers stay
  within memory_mb; the per-pixel outputs (peaks, attribute maps) and the interpreter's
  ~150 MB do not fit 256 MB at 2048^2, so the declarations grow with the section instead (the
  gathers too: layers 969 MB / 6.2 GB, pseudosection 795 MB / 5.7 GB, explorer 1.1 / 8.0 GB).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT / ".." / "shared" / "data" / "seismic"
SECTIONS = {
    "f3": {"image": str((SHARED / "f3_inline362" / "f3_inline362.npy").resolve())},
    "penobscot": {"image": str((SHARED / "penobscot_xl1155" / "penobscot_xl1155.sgy").resolve())},
    "synth2048": {"image": None, "simulate": {"shape": [2048, 2048]}},
}
TILE = re.compile(r"_(\d+)$")


HOOK = """
import atexit, json, os, resource, sys, time
_T0 = time.perf_counter()
def _ipsw9_rusage():
    ru = resource.getrusage(resource.RUSAGE_SELF)
    rec = {"argv": sys.argv, "cpu": ru.ru_utime + ru.ru_stime, "rss_mb": ru.ru_maxrss / 1024,
           "wall": time.perf_counter() - _T0}
    with open(os.environ["IPSW9_RUSAGE_LOG"], "a") as fh:
        fh.write(json.dumps(rec) + "\\n")
if os.environ.get("IPSW9_RUSAGE_LOG") and sys.argv and sys.argv[0].endswith(".py") \\
        and "/scripts/seismic/" in sys.argv[0]:
    atexit.register(_ipsw9_rusage)
"""
# Rule <step>_seismic runs scripts/seismic/<step>.py (the chapter template); scatter rules:
TILE_RULES = ("transform_tile_seismic", "peaks_tile_seismic", "layers_null_seismic",
              "sparse_tile_seismic", "denoise_tile_seismic")
# Issue 16's experiments, which joined the chapter after issue 15 set its goal: the denoising
# study and the transform comparison (on the seeded synthetic section, simulated for them when
# the section is real), and their figures (a job of their own since this round).  Totals are printed with and without them.
EXPERIMENT_RULES = ("denoise_seismic", "denoise_tile_seismic", "denoise_section_seismic",
                    "transform_comparison_seismic", "simulate_seismic",
                    "experiment_figures_seismic")


# ``--light-experiments``: issue 16's seeded studies at config/test.yaml's sizes.  The ratios
# of issue 15's goal leave those rules out, so this changes no number the goal is measured by.
# It saves the transform comparison's time (F3: 78 -> 24 CPU s) and the denoising experiment's
# (denoise_seismic, ~80 -> ~4 CPU s), not the section's own denoising (denoise_tile_seismic,
# which grows with the section: ~110 CPU s on F3, ~975 at 2048 x 2048, over n_tiles jobs).
def light_experiments() -> dict:
    test = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())["seismic"]
    return {k: test[k] for k in ("denoise", "transforms")}


def run_chapter(name: str, workdir: Path, cores: int, *, light: bool = False
                ) -> tuple[float, list[str]]:
    """Run the chapter on section ``name`` in ``workdir``: wall seconds and failed rules (the
    run goes on past a failed job, ``--keep-going``, so the other rules are still measured)."""
    workdir.mkdir(parents=True, exist_ok=True)
    cfg = workdir / "section.yaml"
    cfg.write_text(yaml.safe_dump({"seismic": {**SECTIONS[name],
                                               **(light_experiments() if light else {})}}))
    hook = workdir / "rusage_hook"
    hook.mkdir(exist_ok=True)
    (hook / "sitecustomize.py").write_text(HOOK)
    log = workdir / "rusage.jsonl"
    log.unlink(missing_ok=True)
    env = {**os.environ, "IPSW9_RUSAGE_LOG": str(log),
           "PYTHONPATH": os.pathsep.join([str(hook), *filter(None, [os.environ.get("PYTHONPATH")])])}
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory",
           str(workdir), "--cores", str(cores), "--configfile", str(cfg), "--keep-going", "-q",
           "--", "seismic"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    failed = sorted(set(re.findall(r"(?:Error in rule|output files of failed job) (\w+)",
                                   proc.stdout + proc.stderr)))
    if proc.returncode and not failed:
        raise RuntimeError(f"{name}: snakemake failed\n{proc.stdout[-3000:]}{proc.stderr[-3000:]}")
    return wall, failed


def rule_table(log: Path) -> dict[str, dict[str, float]]:
    """Per rule (tiles summed) from the jobs' own rusage: CPU s, wall s, jobs, largest RSS MB."""
    out: dict[str, dict[str, float]] = defaultdict(lambda: {"cpu": 0.0, "wall": 0.0, "jobs": 0,
                                                             "rss": 0.0})
    for line in log.read_text().splitlines():
        rec = json.loads(line)
        stem = Path(rec["argv"][0]).stem
        rule = f"{stem}_seismic"
        r = out[rule]
        r["cpu"] += rec["cpu"]
        r["wall"] += rec["wall"]
        r["jobs"] += 1
        r["rss"] = max(r["rss"], rec["rss_mb"])
    return dict(out)


def declared_mem_mb(workdir: Path) -> dict[str, int]:
    """Per rule, the largest ``mem_mb`` its jobs declare (``resources:``), as Snakemake plans
    the chapter in ``workdir`` after the run (a dry run of every job: the declarations that
    scale with the section read its shape from the run's outputs)."""
    cmd = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "--directory",
           str(workdir), "--configfile", str(workdir / "section.yaml"), "-n", "--forceall",
           "--", "seismic"]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    mem: dict[str, int] = {}
    rule = None
    for line in out.splitlines():
        m = re.match(r"(?:local)?rule (\w+):", line)
        if m:
            rule = m.group(1)
        m = re.search(r"\bmem_mb=(\d+)", line)
        if m and rule:
            mem[rule] = max(mem.get(rule, 0), int(m.group(1)))
    return mem


def one_pass_floor(cube_json: Path) -> float:
    """CPU seconds of one pass over the cube: read every row block, reduce over the voices."""
    from ipsw9.seismic.stransform import open_cube

    cube = open_cube(cube_json)
    nky, nkx, ny, nx = cube.shape
    rows = max(1, (64 << 20) // (4 * nky * nkx * nx))
    buf = np.empty(nky * nkx * rows * nx, dtype=np.float32)
    c0 = time.process_time()
    for y0 in range(0, ny, rows):
        block = cube.rows(y0, min(ny, y0 + rows), out=buf)
        block.reshape(nky * nkx, -1).max(axis=0)
    return time.process_time() - c0


def surrogate_cost(workdir: Path) -> dict[str, float]:
    """CPU seconds of one surrogate of the run's layer test, measured apart in this process, by
    part: ``field`` (the phase-randomised field), ``voices`` (its band-limited voices, or its
    cube written with ``voices="full"``), ``rows`` (the blocks of rows the pick reads: the
    voices' interpolation, or the cube's reads), ``pick`` (Gaussian subtraction or ``pick``),
    ``trace`` (the trace attributes) and ``rest``; ``total``.  The same work as a surrogate
    job's (:func:`~ipsw9.seismic.layers.surrogate_attributes` with the job's settings, read from
    its command line in the run's rusage log; surrogate 0; it returns both parts, so it holds
    more memory than the job, which writes each as it comes), each part timed where it is
    called (the outermost call only: the spectrum of the voices is made in them or before
    them), the compiled kernels loaded first.  Measured at another time than the run, under
    another load: the report uses its shares, beside the run's own CPU seconds a surrogate."""
    import ipsw9.seismic.layers as layers
    import ipsw9.seismic.peaks as peaks
    import ipsw9.seismic.peaks_fast as peaks_fast
    from ipsw9.seismic.sparse import BandLimitedVoices, HermitianSpectrum
    from ipsw9.seismic.stransform import STCube, open_cube

    res = workdir / "results" / "seismic"
    argv = next(json.loads(line)["argv"] for line in (workdir / "rusage.jsonl").read_text()
                .splitlines() if json.loads(line)["argv"][0].endswith("/layers_null.py"))
    params = json.loads(argv[argv.index("--params") + 1])
    memory_mb = float(argv[argv.index("--memory-mb") + 1])
    picked = json.loads((res / "peaks_stats.json").read_text())
    meta = open_cube(res / "cube" / "cube.json").meta
    img = np.load(res / "image.npy").astype(float)
    parts: dict[str, float] = defaultdict(float)

    inside = [False]

    def timed(part, fn):
        def run(*args, **kw):
            if inside[0]:  # called by another timed part: counted there
                return fn(*args, **kw)
            inside[0] = True
            c0 = time.process_time()
            try:
                return fn(*args, **kw)
            finally:
                parts[part] += time.process_time() - c0
                inside[0] = False
        return run

    # Where each part is called (the band-limited voices' spectrum is made before them).
    patches = [(layers, "phase_surrogate", "field"), (layers, "trace_attributes", "trace"),
               (HermitianSpectrum, "__init__", "voices"),
               (BandLimitedVoices, "__init__", "voices"), (layers, "write_cube", "voices"),
               (BandLimitedVoices, "rows", "rows"), (STCube, "rows", "rows"),
               (peaks_fast, "gaussian_subtraction_fast", "pick"), (peaks, "pick_gaus1", "pick")]
    saved = [(obj, attr, getattr(obj, attr)) for obj, attr, _ in patches]
    kw = {"gamma": meta["gamma"], "method": picked["method"], "sig": picked["pick_sig"]}
    layers._load_surrogate_kernels(**kw, derived_widths=True)
    try:
        for obj, attr, part in patches:
            setattr(obj, attr, timed(part, getattr(obj, attr)))
        with tempfile.TemporaryDirectory(dir=workdir) as tmp:
            c0 = time.process_time()
            layers.surrogate_attributes(
                img, np.asarray(meta["ky_index"]), np.asarray(meta["kx_index"]),
                params["seed"], 0, **kw, memory_mb=memory_mb,
                voices=params["surrogate_voices"], n_sd=params["surrogate_n_sd"], workdir=tmp)
            total = time.process_time() - c0
    finally:
        for obj, attr, fn in saved:
            setattr(obj, attr, fn)
    parts["rest"] = total - sum(parts.values())
    parts["total"] = total
    return dict(parts)


def twelve_x_budget(workdir: Path, table: dict[str, dict[str, float]], core: float) -> str:
    """Issue 15's arithmetic for a run: what 12x the transform leaves each surrogate once the
    other rules are paid, against what the run's surrogate jobs spent a surrogate (start-up
    included), and the shares of one surrogate's parts (:func:`surrogate_cost`)."""
    layers_json = workdir / "results" / "seismic" / "layers.json"
    if "layers_null_seismic" not in table or not layers_json.exists():
        return "no layer test in this run: no surrogate budget to compute"
    t_tr = table["transform_tile_seismic"]["cpu"]
    null = table["layers_null_seismic"]["cpu"]
    n_sur = json.loads(layers_json.read_text())["n_surrogates"]
    other = core - null
    each = (12 * t_tr - other) / n_sur
    spent = null / n_sur
    head = (f"12x the transform is {12 * t_tr:.1f} CPU s; the rules other than the surrogates "
            f"take {other:.1f} s ({other / t_tr:.1f}x)")
    if not each > 0:
        return f"{head}: already over 12x without the surrogates"
    cost = surrogate_cost(workdir)
    share = {k: v / cost["total"] for k, v in cost.items() if k != "total"}
    shares = ", ".join(f"{k} {100 * v:.0f}%" for k, v in share.items())
    return (f"{head}, which leaves {each:.2f} CPU s for each of the {n_sur} surrogates; their "
            f"jobs spent {spent:.2f} s a surrogate (start-up included): 12x needs them "
            f"{spent / each:.1f} times cheaper. One surrogate measured apart in this process "
            f"({cost['total']:.2f} CPU s): {shares}; at the run's cost a surrogate without its "
            f"pick would still take {spent * (1 - share['pick']):.2f} s")


def kernel_compiles(workdir: Path) -> str:
    """Where the run's numba kernels were compiled: ``kernels_seismic``'s compiled and loaded
    signatures, and the tile jobs whose timing files say they compiled one themselves."""
    res = workdir / "results" / "seismic"
    timing = res / "kernels.timing.json"
    if not timing.exists():
        return "no kernels_seismic in this run"
    k = json.loads(timing.read_text())
    compiled = sum(v["compiled"] for v in k["kernels"].values())
    loaded = sum(v["loaded"] for v in k["kernels"].values())
    jobs = sorted(str(f.relative_to(res)) for f in res.glob("*/tile_*.timing.json")
                  if json.loads(f.read_text()).get("numba_compiled"))
    return (f"kernels_seismic compiled {compiled} and loaded {loaded} kernel signatures in "
            f"{k['cpu_seconds']:.1f} CPU s (peak RSS {k['peak_rss_mb']:.0f} MB); tile jobs that "
            f"compiled a kernel themselves: {jobs or 'none'}")


def report(name: str, workdir: Path, wall: float, failed: list[str]) -> None:
    res = workdir / "results"
    table = rule_table(workdir / "rusage.jsonl")
    floor = one_pass_floor(res / "seismic" / "cube" / "cube.json")
    cfg = yaml.safe_load((workdir / "section.yaml").read_text())["seismic"]
    mem = cfg.get("transform", {}).get("memory_mb", 256)
    shape = np.load(res / "seismic" / "image.npy", mmap_mode="r").shape
    t_tr = table["transform_tile_seismic"]["cpu"]
    print(f"\n## {name}: {shape[0]} x {shape[1]}, wall {wall:.0f} s on the chapter, "
          f"one-pass floor {floor:.2f} CPU s, transform.memory_mb {mem}")
    declared = declared_mem_mb(workdir)
    print("| rule | jobs | CPU s | x transform | x floor | max RSS MB | declared mem_mb |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    order = sorted(table, key=lambda r: -table[r]["cpu"])
    for rule in order:
        r = table[rule]
        print(f"| {rule} | {r['jobs']} | {r['cpu']:.1f} | {r['cpu'] / t_tr:.2f} | "
              f"{r['cpu'] / floor:.1f} | {r['rss']:.0f} | {declared.get(rule, 'n/a')} |")
    over_declared = [r for r in table if table[r]["rss"] > declared.get(r, float("inf"))]
    if failed:
        print(f"\nFAILED rules (not in the sums): {failed}")
    peaks = table["peaks_tile_seismic"]["cpu"] + table["peaks_seismic"]["cpu"]
    total = sum(r["cpu"] for r in table.values())
    core = sum(r["cpu"] for k, r in table.items() if k not in EXPERIMENT_RULES)
    tiles = [r for r in table if r in TILE_RULES]
    over = [r for r in tiles if table[r]["rss"] > mem]
    null = table.get("layers_null_seismic", {"cpu": float("nan")})["cpu"]
    print(f"\npeaks (tiles + gather) {peaks:.1f} CPU s = {peaks / t_tr:.2f}x the transform "
          f"(goal <= 1.5x), {peaks / floor:.1f}x the floor; surrogates {null:.1f} CPU s = "
          f"{null / t_tr:.2f}x; chapter without issue 16's experiments "
          f"({', '.join(EXPERIMENT_RULES)}) {core:.1f} CPU s = {core / t_tr:.1f}x the transform "
          f"(issue 15's goal <= 12x); whole chapter with them {total:.1f} CPU s = "
          f"{total / t_tr:.1f}x; tile jobs over memory_mb: {over or 'none'}; jobs over their "
          f"declared mem_mb: {over_declared or 'none'}")
    print(f"\n{kernel_compiles(workdir)}")
    # What 12x leaves the surrogates, against what one costs: the goal's arithmetic, computed.
    print(f"\n{twelve_x_budget(workdir, table, core)}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sections", nargs="+", default=["f3", "penobscot", "synth2048"],
                    choices=list(SECTIONS))
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--workdir", default=None, help="keep the runs here (default: a temp dir)")
    ap.add_argument("--light-experiments", action="store_true",
                    help="issue 16's seeded studies at config/test.yaml's sizes (excluded from "
                         "the goal's ratios either way)")
    ap.add_argument("--report-only", action="store_true",
                    help="tabulate existing runs in --workdir without running them")
    a = ap.parse_args(argv)
    base = Path(a.workdir) if a.workdir else Path(tempfile.mkdtemp(
        prefix="seismic_chapter_", dir=os.environ.get("IPSW9_BENCH_DIR")))
    print(f"# seismic chapter per rule, default settings, {a.cores} cores; runs in {base}")
    for name in a.sections:
        wd = base / name
        wall, failed = ((float("nan"), []) if a.report_only
                        else run_chapter(name, wd, a.cores, light=a.light_experiments))
        report(name, wd, wall, failed)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
