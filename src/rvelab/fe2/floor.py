"""The floor of an FE² load step: the relaxation steps its RVEs need on their own.

The FE² micro steps of a load step are measured against what the RVEs would
need without any macro iteration: each RVE, in the state it had at the start
of the load step (its instance restored from the step's starting restart
file), is given at once the F it has at the end of the step (mapped
affinely, as every new F) and relaxed alone until E_kin / E_kin,max <= the
micro tolerance, the maximum over that relaxation (the nested scheme's
criterion). The floor of the load step is the sum of these steps over the
RVEs; the ratio FE² micro steps / floor says how much the coupling costs
beyond the micro physics. An isolated RVE needs as many steps for a small
ΔF as for a large one (the criterion is relative), so the floor is about
one relaxation time per RVE and load step.

The measurement repeats the step's micro work once (``[coupling]
measure_floor``, off by default); it does not change the run's results.
"""

import numpy as np

from rvelab.fe2.farm import RVEFarm


def floor_steps(rve, micro, work, comm, per_instance, count, start_blobs, F_end, group_sizes, classes=None):
    """Steps (count,) each RVE needs to relax from its start-of-step state under ``F_end``.

    ``start_blobs``: {instance: restart bytes} of this rank's instances at the
    start of the load step, grouped as ``group_sizes`` (the run's farm); the
    result is the same on every rank.
    """
    farm = RVEFarm(rve, count, micro, work, comm, per_instance, restart=start_blobs, prefix="floor",
                   group_sizes=group_sizes, classes=classes)
    try:
        farm.set_F(F_end)
        farm.relax()
        return np.asarray(farm.relax_steps)
    finally:
        farm.close()


class RelaxationFloor:
    """The relaxation floor of every load step of a run (``[coupling] measure_floor``).

    Holds this rank's instances at the start of the current load step; :meth:`measure` relaxes them
    alone under the step's final F and then takes the step's end as the next one's start.
    """

    def __init__(self, rve, micro, work, comm, per_instance, count, classes, start_blobs=None):
        self.rve, self.micro, self.work, self.comm = rve, micro, work, comm
        self.per_instance, self.count, self.classes = per_instance, count, classes
        self.start_blobs = start_blobs  # {instance: restart bytes} of this rank, at the start of the step

    def measure(self, k, F_end, group_sizes, end_blobs):
        """Steps (count,) of load step ``k`` (zeros for step 0); ``end_blobs``: this rank's instances at its end."""
        if k == 0:
            steps = np.zeros(self.count, dtype=int)
        else:
            steps = floor_steps(self.rve, self.micro, self.work, self.comm, self.per_instance, self.count,
                                self.start_blobs, F_end, group_sizes, self.classes)
        self.start_blobs = end_blobs
        return steps
