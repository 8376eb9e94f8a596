"""The default scene: a Cu crystal RVE under the linear-displacement frame (D).

A 4^3-cell fcc Cu cube (``eam/alloy``, Cu_mishin1) at 0 K is first relaxed
free; that relaxed cluster is the reference configuration X. It is then
compressed by 2% along x and sheared to F12 = 0.04 with its surface atoms held
at x = O + F (X - O) by ``fix rve/linear``; after each increment the interior
is relaxed by energy minimisation. The homogenized stress of every step goes to
an HDF5 file and a plot.
"""

import time
from pathlib import Path

import numpy as np

from rvelab.build import fcc_cube
from rvelab.engine import commands, lammps_instance
from rvelab.outputs import rve_outputs, to_pressure_units
from rvelab.results import ResultFile

CU_LATTICE = 3.615  # Angstrom, Cu_mishin1 equilibrium lattice constant
CU_MASS = 63.546


def load_path(compression=0.02, shear=0.04, steps=4):
    """F = I, then uniaxial compression, then simple shear at that compression.

    The first record (F = I) is the stress-free reference.
    """
    path = [np.eye(3)]
    for s in np.linspace(0, 1, steps + 1)[1:]:
        f = np.eye(3)
        f[0, 0] = 1 - s * compression
        path.append(f)
    for s in np.linspace(0, 1, steps + 1)[1:]:
        f = path[steps].copy()
        f[0, 1] = s * shear
        path.append(f)
    return path


def run_demo(out="results/demo.h5", plot=True, cells=4, penalty=50.0):
    """Run the default scene; returns the result file path."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    rve = fcc_cube(cells, CU_LATTICE, mass=CU_MASS)
    data, frame = out.with_suffix(".data"), out.with_suffix(".frame")
    rve.write_data(data)
    rve.frame.write(frame)

    lmp = lammps_instance()
    commands(lmp, f"""
        units metal
        atom_style atomic
        boundary s s s
        read_data {data}
        pair_style eam/alloy
        pair_coeff * * Cu_mishin1.eam.alloy Cu
        neighbor 1.0 bin
        min_style cg
        minimize 0 1e-8 2000 20000
        reset_timestep 0
        fix D all rve/linear frame {frame} penalty {penalty} remap yes
        fix_modify D energy yes
        thermo_style custom step pe f_D
    """, where="demo setup")
    attrs = {"scene": "demo: fcc Cu cube under D", "units": "metal",
             "stress_unit": "bar", "lammps_version": lmp.version()}
    with ResultFile(out, attrs) as res:
        for step, f in enumerate(load_path()):
            t0 = time.perf_counter()
            step0 = lmp.extract_global("ntimestep")
            fstr = " ".join(repr(float(v)) for v in f.ravel())
            commands(lmp, [f"fix_modify D F {fstr}", "minimize 0 1e-8 2000 20000"],
                     where=f"demo load step {step}")
            o = rve_outputs(lmp, "D")
            res.append("D", {
                "F": f,
                "sigma": to_pressure_units(lmp, o.sigma),
                "P": to_pressure_units(lmp, o.P),
                "volume": o.volume,
                "residual": o.residual,
                "penalty_energy": o.energy,
                "potential_energy": lmp.get_thermo("pe"),
                "relax_steps": lmp.extract_global("ntimestep") - step0,
                "wall_time": time.perf_counter() - t0,
            })
            print(f"step {step}: F11 {f[0, 0]:.3f} F12 {f[0, 1]:.3f}  "
                  f"sigma11 {o.sigma[0, 0] * lmp.extract_global('nktv2p') / 1e4:8.3f} GPa  "
                  f"sigma12 {o.sigma[0, 1] * lmp.extract_global('nktv2p') / 1e4:8.3f} GPa")
    lmp.close()
    if plot:
        from rvelab.plot import plot_stress_path

        png = plot_stress_path(out)
        print(f"plot: {png}")
    print(f"results: {out}")
    return out
