"""RVE builders: particle configurations with their boundary frames."""

from rvelab.builders.crystal import CrystalRVE, fcc_cube

__all__ = ["CrystalRVE", "fcc_cube"]
