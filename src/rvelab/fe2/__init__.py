"""FE²: a plane-strain scikit-fem macro scale with a periodic granular RVE at every sampling point.

Thesis chapter 6, Boxes 10 and 11. ``rvelab run`` runs an FE² scene
(``kind = "fe2"``, doc/fe2.md); the pieces:

* :mod:`rvelab.fe2.mesh` - P1/P2 triangles, F at the sampling points, f_int, HRZ masses;
* :mod:`rvelab.fe2.dynamic_relaxation` - the explicit macro relaxation (6.8-6.19);
* :mod:`rvelab.fe2.farm` - the RVEs as islands in few LAMMPS instances, split over MPI ranks;
* :mod:`rvelab.fe2.microstructure` - the jammed reference RVE;
* :mod:`rvelab.fe2.problems` - patch test, square specimen, biaxial quarter;
* :mod:`rvelab.fe2.solver` - the coupled loop (nested or staggered), checkpoints, results;
* :mod:`rvelab.fe2.plot` - load-displacement, rotation contour, force chains, cost.

Needs the ``fe2`` extra (scikit-fem; mpi4py for runs on several ranks).
"""
