"""Implementations of the RVE builders; the public API is :mod:`rvelab.build`."""
