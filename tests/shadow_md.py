"""The shadow energy of the LJ sphere cube, free or under exact S, after a few NVE steps from
velocities set by their positions (so the state does not depend on how atoms are numbered or
spread over ranks). Run as a script under mpiexec:

    mpiexec -n 2 python shadow_md.py KIND OUT.json WORKDIR

KIND is free or S; OUT.json gets {"ranks": n, "rows": [{"energy": E, "shadow": H~}]}.
"""

import json
import sys
from pathlib import Path

import numpy as np
from mpi4py import MPI

sys.path.insert(0, str(Path(__file__).resolve().parent))

import rvelab  # noqa: E402
from rvelab.shadow_energy import verlet_shadow_energy  # noqa: E402
from test_nve_energy import exact_cluster  # noqa: E402


def main(kind, out, workdir):
    lmp = rvelab.lammps_instance()
    exact_cluster(lmp, Path(workdir), None if kind == "free" else kind, 11, pair="lj/gromacs 2.0 2.5")
    n = lmp.get_natoms()
    x = np.ctypeslib.as_array(lmp.gather_atoms("x", 1, 3), shape=(3 * n,)).reshape(n, 3)
    v = 0.3 * np.sin(3.0 * x + np.array([0.1, 0.7, 1.3]))
    lmp.scatter_atoms("v", 1, 3, np.ctypeslib.as_ctypes(np.ascontiguousarray(v).ravel()))
    rows = []
    for _ in range(2):
        lmp.command("run 20 post no")  # the first steps also project the velocities onto S
        e = lmp.extract_variable("E")
        rows.append({"energy": e, "shadow": float(verlet_shadow_energy(lmp, e, 0.002))})
    if MPI.COMM_WORLD.rank == 0:
        Path(out).write_text(json.dumps({"ranks": MPI.COMM_WORLD.size, "rows": rows}))
    lmp.close()


if __name__ == "__main__":
    main(*sys.argv[1:4])
