"""The parts of a scene's preflight; the public API is :mod:`rvelab.check` (``preflight``, ``describe``).

One concern per module, all without LAMMPS, without building an RVE and
without the optional extras:

* :mod:`rvelab.preflight.plan` - :class:`~rvelab.preflight.plan.Plan` (what a run would do and what it
  costs), the RVE a scene names, its load path with the per-step stretch limit, the FE² plan;
* :mod:`rvelab.preflight.data_files` - what the checks read of a scene's ``[build] data`` and ``frame``;
* :mod:`rvelab.preflight.timestep_checks` - the time step against the stiffest contact or bond, and
  given penalties against the time step;
* :mod:`rvelab.preflight.estimate` - the measured costs and the run-time and memory estimate;
* :mod:`rvelab.preflight.limits` - the memory and run-time limits (``[scene] max_memory_gb``,
  ``[scene] max_hours``) and the refusals above them.
"""
