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


def exact_cluster(lmp, tmp_path, kind, seed):
    """The relaxed LJ cube under exact enforcement of ``kind`` at the loaded F (None: the free
    crystal), velocities at T = 0.2, NVE set up; ``v_E`` is its total energy."""
    lj_cube(lmp, cells=3, style="sphere", pair="lj/smooth/linear 2.5")
    lmp.command("minimize 0 1e-12 10000 100000")
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    if kind is not None:
        style, *extra = STYLES[kind].split()
        lmp.command(f"fix C all {style} frame {tmp_path / 'rve.frame'} F 0.98 0.01 0 0 1 0 0 0 1.01 "
                    f"{' '.join(extra)} enforce exact")
    lmp.commands_string(f"""
        timestep 0.002
        velocity all create 0.2 {seed} mom yes rot yes
        fix I all nve/sphere
        compute er all erotate/sphere
        variable E equal pe+ke+c_er
        thermo_modify norm no
        run 0 post no
    """)


def exact_drift(lmp, tmp_path, kind, seed=11):
    """Total-energy change over 10^4 steps (mean of the last against the second 10^3, relative)
    under exact enforcement (kind None: no constraint, the free crystal)."""
    exact_cluster(lmp, tmp_path, kind, seed)
    energies = []
    for _ in range(1000):
        lmp.command("run 10 pre no post no")
        energies.append(lmp.extract_variable("E"))
    e = np.array(energies) / abs(energies[0])
    return abs(e[-100:].mean() - e[100:200].mean())


def test_exact_D_and_P_conserve_energy_as_well_as_the_free_crystal(lmp_factory, tmp_path):
    """No penalty energy to exchange: D and P drift no more than the unconstrained cluster.
    S, its frame loose but its mean held under load, relaxes slowly: over 10^4 steps that shows
    as a larger change, held to 10^-6 here; over 10^6 steps it is bounded (the slow test below)."""
    free = exact_drift(lmp_factory(), tmp_path, None)
    for kind in ("D", "P"):
        assert exact_drift(lmp_factory(), tmp_path, kind) <= free
    assert exact_drift(lmp_factory(), tmp_path, "S") < 1e-6


def long_energy(lmp, tmp_path, kind, seed, steps):
    """Relative total energy every 100 steps of one NVE run of ``steps`` (kind None: the free crystal)."""
    exact_cluster(lmp, tmp_path, kind, seed)
    lmp.commands_string(f"""
        fix EV all vector 100 v_E nmax {steps // 100}
        run {steps} post no
    """)
    e = np.array([lmp.extract_fix("EV", 0, 1, i) for i in range(steps // 100)])
    return e / abs(e[0])


@pytest.mark.slow
def test_exact_S_under_load_keeps_its_energy_bounded_and_drifts_late_as_the_free_crystal(lmp_factory, tmp_path):
    """Over 10^6 steps (doc/exact_constraints.md): the loaded exact S neither drifts beyond its own
    fluctuation (no tenth's mean energy moves from the first tenth's by a standard deviation) nor,
    over the second half, by more than the free crystal's trend allows. Over 10^4 steps S's slow
    relaxation under load is as large as the drift sought, so the short test cannot decide this."""
    steps = 1_000_000
    late = {}
    for kind in (None, "S"):
        e = long_energy(lmp_factory(), tmp_path, kind, 11, steps)
        tenths = np.array_split(e, 10)
        assert max(abs(t.mean() - tenths[0].mean()) for t in tenths) < e.std(), kind
        half = len(e) // 2
        late[kind] = abs(np.polyfit(np.arange(half, len(e)), e[half:], 1)[0]) * 100  # per 10^4 steps
    assert late["S"] <= 2 * late[None] + 1e-9, late
