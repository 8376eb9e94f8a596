"""FE²: a plane-strain scikit-fem macro scale with a periodic granular RVE at every sampling point.

Thesis chapter 6, Boxes 10 and 11. ``rvelab run`` runs an FE² scene
(``kind = "fe2"``, doc/fe2.md); the pieces:

* :mod:`rvelab.fe2.mesh` - P1/P2 triangles, F at the sampling points, f_int, HRZ masses;
* :mod:`rvelab.fe2.dynamic_relaxation` - the explicit macro relaxation (6.8-6.19);
* :mod:`rvelab.fe2.farm` - the RVEs as islands in few LAMMPS instances, split over MPI ranks;
* :mod:`rvelab.fe2.microstructure` - the jammed reference RVE;
* :mod:`rvelab.fe2.problems` - patch test, square specimen, biaxial quarter;
* :mod:`rvelab.fe2.solver` - the coupled loop (nested, staggered or quasi-newton), checkpoints, results;
* :mod:`rvelab.fe2.macro_state`, :mod:`rvelab.fe2.macro_update` - the macro iteration's state and the
  scheme's strategy that changes it;
* :mod:`rvelab.fe2.step_record` - the row each load step appends; :mod:`rvelab.fe2.path_floor` its
  quasi-static path floor;
* :mod:`rvelab.fe2.tangent`, :mod:`rvelab.fe2.tangent_stiffness` - the RVEs' contact tangents and the
  macro stiffness they make;
* :mod:`rvelab.fe2.plot` - load-displacement, rotation contour, force chains, cost.

Needs the ``fe2`` extra (scikit-fem; mpi4py for runs on several ranks).
"""
