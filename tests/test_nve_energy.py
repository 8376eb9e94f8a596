"""NVE conserves the total energy, penalty energy included, under each frame constraint."""

from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from rvelab.shadow_energy import verlet_shadow_energy
from rvelab.statistics import drift
from ranks import mpi_rows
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


def exact_cluster(lmp, tmp_path, kind, seed, pair="lj/smooth/linear 2.5"):
    """The relaxed LJ cube under exact enforcement of ``kind`` at the loaded F (None: the free
    crystal), velocities at T = 0.2, NVE set up; ``v_E`` is its total energy."""
    lj_cube(lmp, cells=3, style="sphere", pair=pair)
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
    (S, its frame loose but its mean held under load, changes state slowly, which moves the mean
    of the total energy's O(dt^2) error over 10^4 steps: its drift is measured on the shadow
    energy below.)"""
    free = exact_drift(lmp_factory(), tmp_path, None)
    for kind in ("D", "P"):
        assert exact_drift(lmp_factory(), tmp_path, kind) <= free


def shadow_series(lmp, tmp_path, kind, seed, steps, every, dt=0.002, pair="lj/smooth/linear 2.5"):
    """Total energy E and velocity Verlet's shadow energy H~ (rvelab.shadow_energy), both
    relative to the first |E|, every ``every`` steps of one NVE run of the cube of exact_cluster."""
    exact_cluster(lmp, tmp_path, kind, seed, pair)
    lmp.command(f"timestep {dt}")
    e, h = [], []
    for _ in range(steps // every):
        lmp.command(f"run {every} post no")
        e.append(lmp.extract_variable("E"))
        h.append(verlet_shadow_energy(lmp, e[-1], dt))
    return np.array(e) / abs(e[0]), np.array(h) / abs(e[0])


def test_the_shadow_energy_fluctuates_at_order_dt4_where_the_energy_does_at_dt2(lmp_factory, tmp_path):
    """Halving dt over the same 40 time units shrinks E's fluctuation 4 times and H~'s 16 times:
    wrong coefficients in H~ would leave an O(dt^2) part and a ratio near 4. The expansion needs a
    smooth potential: lj/gromacs is smooth to U'' at its cutoff (lj/smooth/linear only to U', whose
    kink at the cutoff leaves H~ an error that halves with dt instead of falling 16 times)."""
    spread = {}
    for dt in (0.002, 0.001):
        e, h = shadow_series(lmp_factory(), tmp_path, None, 11, int(round(40 / dt)), int(round(0.2 / dt)), dt,
                             pair="lj/gromacs 2.0 2.5")
        spread[dt] = e.std(), h.std()
    assert 3.0 < spread[0.002][0] / spread[0.001][0] < 5.5
    assert spread[0.002][1] / spread[0.001][1] > 10.0
    assert spread[0.002][1] < spread[0.002][0] / 30


SHADOW_SEEDS = range(11, 20)


def shadow_drift(lmp, tmp_path, kind, seed, steps=100_000, every=200):
    """Drift of H~ per 10^4 steps over one NVE run (rvelab.statistics.drift), relative to |E|."""
    _, h = shadow_series(lmp, tmp_path, kind, seed, steps, every)
    return drift(h)[0] * 1e4 / steps


def test_exact_S_drifts_no_more_than_the_free_crystal(lmp_factory, tmp_path):
    """Drift per 10^4 steps of the shadow energy, which removes the bounded, state-dependent
    O(dt^2) part of E's error, over nine seeds: S's mean square is not larger than the free
    crystal's at the 1 % level of a one-sided F test (doc/exact_constraints.md: a constraint force
    doing work of about 2e-9 |E| per 10^4 steps fails it)."""
    free = np.array([shadow_drift(lmp_factory(), tmp_path, None, s) for s in SHADOW_SEEDS])
    held = np.array([shadow_drift(lmp_factory(), tmp_path, "S", s) for s in SHADOW_SEEDS])
    n = len(SHADOW_SEEDS)
    assert np.mean(held**2) / np.mean(free**2) <= stats.f.ppf(0.99, n, n), (held, free)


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


def test_the_shadow_energy_refuses_an_instance_without_atom_map_and_a_bad_dt(lmp):
    lmp.commands_string("""
        region b block 0 2 0 2 0 2
        create_box 1 b
        create_atoms 1 single 1 1 1
        mass 1 1.0
    """)
    with pytest.raises(ValueError, match="atom_modify map array"):
        verlet_shadow_energy(lmp, 0.0, 0.002)
    with pytest.raises(ValueError, match="dt = 0"):
        verlet_shadow_energy(lmp, 0.0, 0)


@pytest.mark.parametrize("kind", ["free", "S"])
def test_the_shadow_energy_is_the_same_on_one_and_two_ranks(tmp_path, kind):
    rows = {}
    for n in (1, 2):
        out = tmp_path / f"shadow-{n}.json"
        rows[n] = mpi_rows(Path(__file__).resolve().parent / "shadow_md.py", n, [kind, out, tmp_path], out)
    for a, b in zip(rows[1], rows[2], strict=True):
        correction = a["shadow"] - a["energy"]
        assert abs(correction) > 1e-8 * abs(a["energy"])  # a moving cluster: E's O(dt^2) error, not zero
        assert abs((b["shadow"] - b["energy"]) - correction) <= 1e-8 * abs(correction)
