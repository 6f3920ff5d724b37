"""ipsw9: reproducible analyses of the Ninth PIMS Industrial Problem Solving Workshop (2005)."""

__version__ = "0.1.0"
