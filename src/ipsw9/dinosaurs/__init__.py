"""Chapter 1 of the proceedings: mechanics and dynamics of the tails of dinosaurs.

- :mod:`ipsw9.dinosaurs.data`: the measurement table (validation, dropping bad rows) and the
  seeded allometric generator of the default, synthetic data.
- :mod:`ipsw9.dinosaurs.lines`: generic log-log line fits (OLS, SMA; exact and BCa intervals;
  slope, common-slope and common-elevation tests) and the scikit-learn ``LineFitter``.
- :mod:`ipsw9.dinosaurs.scaling`: the chapter's laws: the invariant of (1.1), the
  variance-minimising exponents of (1.2) and the tests of the beam/pendulum and cantilever laws.
- :mod:`ipsw9.dinosaurs.tail`: the discrete block model (1.11) of the tail, its natural
  frequencies and driven nonlinear motion, and an independent finite-element beam.
- :mod:`ipsw9.dinosaurs.limbs`: the real limb data (MASSTIMATE).
- :mod:`ipsw9.dinosaurs.claims`: the chapter's claims ledger.
- :mod:`ipsw9.dinosaurs.figures`: the figures, drawn from the compute steps' tables.
"""
