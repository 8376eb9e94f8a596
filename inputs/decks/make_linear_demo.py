"""Writes linear_demo.data and linear_demo.frame: an LJ fcc cube of 3^3 cells (172 atoms).

    python make_linear_demo.py      (run from this directory; output is committed)
"""

from rvelab.build import fcc_cube

LJ_FCC_A = 1.5496  # reduced lattice constant of the LJ fcc crystal at 0 K

rve = fcc_cube(3, LJ_FCC_A)
rve.write_data("linear_demo.data", mass=1.0, comment="rvelab linear_demo: LJ fcc cube 3x3x3 cells")
rve.frame.write("linear_demo.frame")
