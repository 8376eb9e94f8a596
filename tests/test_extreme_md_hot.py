"""MD of a Cu crystal RVE at 1000 K under D, P and S with the stability guard's default penalty.

fcc_cube(3) of Cu (Mishin EAM), 1 fs steps, no penalty given (the fix picks
the penalty with omega dt = 0.5 at the first run), inertia yes. 2000 steps of
Langevin at 1000 K, then 3000 NVE steps with the penalty energy in the total
(fix_modify energy yes). Pass: no atom lost; the thermostat holds 1000 K; in
NVE the total energy stays within 0.5 % of the kinetic energy (the default
penalty is stable and conservative); penalty energy and constraint residual
stay bounded; the time-averaged stress is finite and lies below the 0 K stress
of the same RVE at the same F = I: heating a crystal whose frame is held makes
its stress more compressive (thermal pressure).
"""

import numpy as np
import pytest

import rvelab
from rvelab.build import fcc_cube
from rvelab.library import rve_outputs
from rvelab.validate.crystal_rve import STYLES
from rvelab.validate.materials import CU_MISHIN, EV_A3_GPA

RESIDUAL = {"D": 0.2, "P": 0.2, "S": 1e-2}


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_md_at_1000_K(tmp_path, kind):
    rve = fcc_cube(3, CU_MISHIN.a0, mass=CU_MISHIN.mass)
    rve.write(tmp_path)
    lmp = rvelab.lammps_instance()
    try:
        lmp.commands_string(f"""
            units metal
            atom_style atomic
            atom_modify map array
            boundary s s s
            read_data {tmp_path / 'rve.data'}
            {CU_MISHIN.pair_commands()}
            neighbor 1.0 bin
            timestep 0.001
            fix C all {STYLES[kind]} frame {tmp_path / 'rve.frame'} inertia yes
            fix_modify C energy yes
            minimize 0 1e-8 10000 100000
        """)
        sigma_cold = rve_outputs(lmp, "C").sigma
        lmp.commands_string("""
            velocity all create 2000 4928 mom yes rot yes dist gaussian
            fix I all nve
            fix L all langevin 1000 1000 0.1 699
            variable etot equal pe+ke
            thermo 100
        """)
        temps = []
        for _ in range(20):
            lmp.command("run 100 post no")
            temps.append(lmp.get_thermo("temp"))
        assert 850 < np.mean(temps[10:]) < 1150
        lmp.commands_string("""
            unfix L
            reset_timestep 0
            fix A all ave/time 1 3000 3000 f_C[1] f_C[2] f_C[3] f_C[4] f_C[5] f_C[6] f_C[7] f_C[8] f_C[9]
        """)
        energy, penalty, residual = [], [], []
        for _ in range(30):
            lmp.command("run 100 post no")
            energy.append(lmp.extract_variable("etot"))
            penalty.append(lmp.extract_fix("C", 0, 0))
            residual.append(lmp.extract_fix("C", 0, 1, 19))
        ke = lmp.get_thermo("ke")
        assert lmp.get_natoms() == rve.natoms
        assert abs(energy[-1] - energy[0]) < 5e-3 * ke and np.std(energy) < 5e-3 * ke
        assert max(penalty) < 2 * np.mean(penalty)
        assert max(residual) < RESIDUAL[kind]
        sigma_hot = np.array([lmp.extract_fix("A", 0, 1, i) for i in range(9)]).reshape(3, 3)
        assert np.all(np.isfinite(sigma_hot)) and np.abs(sigma_hot).max() * EV_A3_GPA < 20.0
        # thermal pressure: each normal stress is lower than at 0 K, by more than 1 GPa
        assert np.all(np.diag(sigma_hot - sigma_cold) * EV_A3_GPA < -1.0)
    finally:
        lmp.close()
