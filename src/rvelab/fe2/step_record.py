"""The record an FE² load step appends to the result file's group ``fe2``, and its line on the console.

One row per load step (row 0: the RVEs relaxed at F = 1): the sampling
points' F, P and σ̄, the mesh's displacements, the problem's measures (load,
displacement, and for the biaxial test the Roscoe invariants and the
mobilised friction angle), the work it took (macro iterations, micro
RVE-steps, wall and CPU time), the quasi-static path floor
(:mod:`rvelab.fe2.path_floor`) and, if measured, the relaxation floor
(:mod:`rvelab.fe2.floor`); the stored RVEs' positions and contact counts.
"""

from dataclasses import dataclass

import numpy as np

from rvelab.fe2.measures import contacts

GROUP = "fe2"


@dataclass
class StepWork:
    """What a load step cost."""

    iterations: int  # macro iterations
    micro: int  # micro RVE-steps, all RVEs
    converged: bool
    ratio: float  # the scheme's convergence measure at the last iteration
    wall: float  # seconds
    cpu: np.ndarray  # every rank's CPU seconds


def step_record(state, measures, farm_report, work, radii, path_floor, floor=None):
    """The row of a load step: a dict of dataset name -> value (:meth:`rvelab.results.ResultFile.append`).

    Parameters
    ----------
    state : :class:`rvelab.fe2.macro_state.MacroState` at the end of the step
    measures : dict, the problem's measures (:meth:`rvelab.fe2.problems.Problem.measures`)
    farm_report : :class:`rvelab.fe2.farm.FarmReport` of the converged RVEs
    work : :class:`StepWork`
    radii : (N,) the RVE's radii, for the stored RVEs' contacts
    path_floor : (npoints,) every RVE's path floor in this step (:func:`rvelab.fe2.path_floor.rve_path_floor`)
    floor : (npoints,) int, every RVE's relaxation floor, or None when not measured
    """
    out = farm_report.outputs
    record = {"F": state.F_last, "P": state.P_last, "sigma": out.sigma, "volume": out.volume, "d": state.dr.d,
              "macro_iterations": work.iterations, "micro_steps": work.micro, "converged": float(work.converged),
              "kinetic_ratio": work.ratio, "alpha": state.dr.alpha, "dt": state.dr.dt, "wall_time": work.wall,
              "rank_cpu_time": np.asarray(work.cpu, dtype=float), "rve_outside": farm_report.outside}
    record.update(measures)
    if floor is not None:  # row 0 (the start) has no increment: floor 0, ratio nan
        total = int(floor.sum())
        record.update(floor_steps=total, floor_ratio=work.micro / total if total else float("nan"),
                      rve_floor_steps=floor)
    total = float(np.sum(path_floor))
    record.update(path_floor=total, path_floor_ratio=work.micro / total if total > 0 else float("nan"),
                  rve_path_floor=np.asarray(path_floor, dtype=float))
    if farm_report.positions is not None:
        record["rve_positions"] = farm_report.positions
        # contacts of the stored RVEs (thesis 6.3.2: ~230 000 in all)
        record["rve_contacts"] = np.array([len(contacts(x, radii)[0]) for x in farm_report.positions])
    return record


def step_line(k, steps, record):
    """The console line of load step ``k`` of ``steps`` from its ``record``."""
    floor = record.get("floor_steps", 0)
    path = record["path_floor"]
    return (f"[fe2] load step {k}/{steps}  d {record['displacement']:.5g}  load {record['load']:.5g}  "
            f"macro it {record['macro_iterations']}  micro steps {record['micro_steps']}  "
            + (f"(floor {floor}, ratio {record['floor_ratio']:.2f})  " if floor else "")
            + (f"(path floor {path:.0f}, ratio {record['path_floor_ratio']:.2f})  " if path > 0 else "")
            + f"{'' if record['converged'] else 'NOT CONVERGED  '}{record['wall_time']:.1f} s")
