"""Are the block-averaging error bars of sample_load_step honest? Per thermostat and window.

A 3^3-cell fcc Cu cube (eam/alloy Cu_mishin1, 172 atoms), 4 independent copies
as islands under one fix rve/periodic with the dynamic stress (inertia yes),
F = I, 300 K, dt = 2 fs, thermostat damping 0.1 ps. Each seed (initial
velocities at 600 K and the thermostat's random numbers) is its own LAMMPS
instance; per seed ``sample_load_step(n_relax, n_avg, every)``.

Printed per thermostat and protocol:
  ratio      std over seeds of the time-averaged sigma_ii (pooled over the 4 RVEs)
             / mean predicted standard error sigma_err_ii -- 1 is honest
  sigma      mean sigma_ii (eV/A^3), err its mean predicted standard error
  inst. std  standard deviation of one sample of sigma_11 about its window mean
  z std      standard deviation of the stress drift statistic (1 if calibrated),
  z>3, z>4   the fraction of stress components beyond 3 and 4
  KE z>4     seeds whose kinetic-energy drift statistic is beyond 4
  flagged    fraction of RVEs reported not stationary (default threshold 4)

    .venv/bin/python benchmarks/sampling_honesty.py [--seeds 16] [--kinds langevin nose-hoover csvr]
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from rvelab import LammpsRVE
from rvelab.build import fcc_cube, islands
from rvelab.sampling import initial_velocity_command, thermostat_commands

CU_LATTICE = 3.615  # Å, the Cu_mishin1 equilibrium lattice constant
CU_MASS = 63.546  # g/mol
PROTOCOLS = [(1000, 500, 10), (1000, 2000, 1), (6000, 2000, 1)]


def run(d, kind, seed, n_relax, n_avg, every, temperature=300.0, damp=0.1):
    with LammpsRVE("P", d / "rve.frame", data=d / "rve.data", units="metal",
                   interactions=["pair_style eam/alloy", "pair_coeff * * Cu_mishin1.eam.alloy Cu"],
                   timestep=0.002, neighbor=1.0, fix_options="inertia yes",
                   where=f"sampling_honesty: {kind}, seed {seed}") as sim:
        sim.command([initial_velocity_command(2 * temperature, seed)]
                    + list(thermostat_commands(kind, temperature, damp, seed)))
        return sim.sample(n_relax, n_avg, every, series=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=16)
    ap.add_argument("--kinds", nargs="+", default=["langevin", "nose-hoover", "csvr"])
    args = ap.parse_args()
    d = Path(tempfile.mkdtemp())
    islands(fcc_cube(3, CU_LATTICE, mass=CU_MASS), 4, gap=8.0).write(d)
    iu = np.triu_indices(3)
    print("| thermostat | n_relax, n_avg, every | ratio 11, 22, 33 | sigma_11 | err_11 | inst. std 11 "
          "| z std | z>3 | z>4 | KE z>4 | flagged | s/run |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for kind in args.kinds:
        for n_relax, n_avg, every in PROTOCOLS:
            t0 = time.time()
            rs = [run(d, kind, 3001 + 13 * s, n_relax, n_avg, every) for s in range(args.seeds)]
            wall = (time.time() - t0) / args.seeds
            sig = np.array([r["sigma"] for r in rs])
            err = np.array([r["sigma_err"] for r in rs])
            ratio = np.diag(np.sqrt(sig.var(axis=0, ddof=1).mean(axis=0)) / err.mean(axis=(0, 1)))
            inst = np.mean([r["series"]["sigma"][:, :, 0, 0].std(axis=0).mean() for r in rs])
            z = np.concatenate([r["drift_z"][:, iu[0], iu[1]].ravel() for r in rs])
            zke = np.array([r["kinetic_drift_z"] for r in rs])
            flagged = 1 - np.mean([r["stationary"] for r in rs])
            print(f"| {kind} | {n_relax}, {n_avg}, {every} | {', '.join(f'{v:.2f}' for v in ratio)} "
                  f"| {sig[..., 0, 0].mean():.4f} | {err[..., 0, 0].mean():.5f} | {inst:.4f} "
                  f"| {z.std():.2f} | {np.mean(np.abs(z) > 3):.3f} | {np.mean(np.abs(z) > 4):.3f} "
                  f"| {np.sum(np.abs(zke) > 4)}/{len(zke)} | {flagged:.3f} | {wall:.1f} |", flush=True)


if __name__ == "__main__":
    main()
