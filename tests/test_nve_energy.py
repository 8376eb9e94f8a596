"""NVE conserves the total energy, penalty energy included, under each frame constraint."""

import numpy as np
import pytest

from systems import fcc_box_frame, lj_cube
from test_coupled_stress import LJ_FCC_A

STYLES = {"D": "rve/linear rotate fixed", "P": "rve/periodic", "S": "rve/traction"}


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_total_energy_drift_is_below_a_millionth_over_ten_thousand_steps(lmp, tmp_path, kind):
    # lj/smooth/linear: energy and force continuous at the cutoff, so the pair adds no jumps
    lj_cube(lmp, cells=3, style="sphere", pair="lj/smooth/linear 2.5")
    lmp.command("minimize 0 1e-12 10000 100000")
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    style, *extra = STYLES[kind].split()
    # the default penalty puts the stiffest mode at omega dt = 0.5 for the timestep of the
    # first run: chosen at dt = 0.05 and kept, it runs at omega dt = 0.02 with dt = 0.002
    lmp.commands_string(f"""
        timestep 0.05
        fix C all {style} frame {tmp_path / 'rve.frame'} F 0.98 0.01 0 0 1 0 0 0 1.01 {' '.join(extra)}
        fix_modify C energy yes
        run 0 post no
        timestep 0.002
        velocity all create 0.2 8812 mom yes rot yes
        fix I all nve/sphere
        compute er all erotate/sphere
        variable E equal pe+ke+c_er
        thermo_modify norm no
        run 0 post no
    """)
    energies, penalty = [], []
    for _ in range(1000):
        lmp.command("run 10 post no")
        energies.append(lmp.extract_variable("E"))
        penalty.append(lmp.extract_fix("C", 0, 0))
    energies = np.array(energies)
    drift = np.polyfit(np.arange(1000), energies, 1)[0] * 1000  # trend over the 10^4 steps
    assert abs(drift) / abs(energies[0]) < 1e-6
    # the penalty energy takes part in the exchange: it changes by far more than the drift
    assert np.ptp(penalty) > 100 * abs(drift)
