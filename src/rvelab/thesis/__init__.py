"""The thesis reproduced: its examples as scenes, run and compared side by side (``rvelab thesis``).

:mod:`rvelab.thesis.examples` lists them, :mod:`rvelab.thesis.runs` runs them
(seeds, resume), :mod:`rvelab.thesis.relations` turns the thesis's statements
into checked rows and :mod:`rvelab.thesis.report` writes doc/thesis.md.
"""
