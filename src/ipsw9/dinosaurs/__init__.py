"""Chapter 1 of the proceedings: mechanics and dynamics of the tails of dinosaurs.

- :mod:`ipsw9.dinosaurs.data`: the measurement table (validation, dropping bad rows) and the
  seeded allometric generator of the default, synthetic data.
- :mod:`ipsw9.dinosaurs.scaling`: log-log line fitting (OLS, SMA), the invariant of (1.1), the
  variance-minimising exponents of (1.2) and the tests of the beam/pendulum and cantilever laws.
- :mod:`ipsw9.dinosaurs.tail`: the discrete block model (1.11) of the tail, its natural
  frequencies and driven nonlinear motion, and an independent finite-element beam.
"""
