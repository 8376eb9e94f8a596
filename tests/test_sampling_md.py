"""Thermostats and time-averaged stresses of a small Cu crystal RVE under rve/periodic."""

import numpy as np
import pytest

from rvelab.build import fcc_cube, islands
from systems import CU_LATTICE, CU_MASS
from rvelab.errors import SetupError
from rvelab.sampling import (
    initial_velocity_command,
    sample_load_step,
    thermostat_commands,
    thermostat_fix_ids,
)

T, DAMP, DT = 300.0, 0.1, 0.002  # K, ps (50 steps), ps
KB = 8.617333262e-5  # eV/K


@pytest.fixture(scope="module")
def rve_dirs(tmp_path_factory):
    """3^3-cell Cu cube (172 atoms, 98 on the surface): alone and as 4 islands (688 atoms)."""
    out = {}
    for k in (1, 4):
        d = tmp_path_factory.mktemp(f"cu{k}")
        rve = fcc_cube(3, CU_LATTICE, mass=CU_MASS)
        (rve if k == 1 else islands(rve, k, gap=8.0)).write(d)  # gap > cutoff 5.5 + skin 1
        out[k] = d
    return out


def cu_rve(lmp, d, kind="langevin", seed=1, temperature=T, damp=DAMP, extra=""):
    """Cu RVE(s) in d under fix C rve/periodic with the dynamic stress, at 2T, thermostat kind."""
    lmp.commands_string(f"""
        units metal
        atom_style atomic
        atom_modify map array
        boundary s s s
        read_data {d / 'rve.data'}
        pair_style eam/alloy
        pair_coeff * * Cu_mishin1.eam.alloy Cu
        neighbor 1.0 bin
        timestep {DT}
        thermo_style custom step temp
        {extra}
        fix C all rve/periodic frame {d / 'rve.frame'} inertia yes
        fix_modify C energy yes
    """)
    lmp.command(initial_velocity_command(2 * temperature, seed))
    for line in thermostat_commands(kind, temperature, damp, seed):
        lmp.command(line)


# --- thermostats -------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["nose-hoover", "langevin", "csvr"])
def test_thermostat_brings_the_crystal_to_the_target_temperature(lmp, rve_dirs, kind):
    """Started at 2T, after 20 damping times the mean temperature is T within 10 %."""
    cu_rve(lmp, rve_dirs[1], kind, seed=7)
    lmp.command("run 0 post no")
    assert lmp.get_thermo("temp") == pytest.approx(2 * T, rel=1e-6)
    lmp.command("run 1000 post no")
    temps = []
    for _ in range(200):
        lmp.command("run 10 pre no post no")
        temps.append(lmp.get_thermo("temp"))
    print(kind, "mean T", round(np.mean(temps), 1))
    assert np.mean(temps) == pytest.approx(T, rel=0.1)
    assert sorted(lmp.available_ids("fix")) == sorted(["C", *thermostat_fix_ids(kind)])


def test_no_thermostat_is_nve_and_conserves_the_energy(lmp, rve_dirs):
    """kind 'none': the crystal shares 2T between kinetic and potential energy and keeps the total."""
    cu_rve(lmp, rve_dirs[1], "none", seed=7, extra="thermo_style custom step temp pe etotal")
    lmp.command("thermo_modify norm no")
    lmp.command("run 0 post no")
    e0 = lmp.get_thermo("etotal")
    res = sample_load_step(lmp, "C", 1000, 2000, every=10, series=True)
    temp = 2 * res["kinetic_energy"] / (3 * (172 - 1) * KB)  # dof 3N - 3
    assert temp == pytest.approx(T, rel=0.1)
    lmp.command("run 0 post no")
    print("NVE: T", round(temp, 1), "relative energy change", abs(lmp.get_thermo("etotal") - e0) / abs(e0))
    assert abs(lmp.get_thermo("etotal") - e0) < 1e-3 * abs(e0)


def test_bad_thermostat_input_is_refused_with_the_value_and_what_is_allowed():
    with pytest.raises(SetupError, match=r"unknown kind 'berendsen'; allowed: 'nose-hoover' .*'langevin'.*'none'"):
        thermostat_commands("berendsen", T, DAMP, 1)
    with pytest.raises(SetupError, match=r"'langevin': temperature must be a finite number > 0 .* got -5"):
        thermostat_commands("langevin", -5, DAMP, 1)
    with pytest.raises(SetupError, match=r"'nose-hoover': temperature must be .* got nan"):
        thermostat_commands("nose-hoover", float("nan"), DAMP, 1)
    with pytest.raises(SetupError, match=r"'nose-hoover': damp must be a finite number > 0 \(time units\), got 0"):
        thermostat_commands("nose-hoover", T, 0, 1)
    with pytest.raises(SetupError, match=r"seed must be an integer from 1 to 900000000, got None"):
        thermostat_commands("langevin", T, DAMP, None)
    with pytest.raises(SetupError, match=r"seed must be an integer .* got 1.5"):
        thermostat_commands("csvr", T, DAMP, 1.5)
    with pytest.raises(SetupError, match=r"fix_id must be a LAMMPS ID .* got 'my fix'"):
        thermostat_commands("none", T, DAMP, 1, fix_id="my fix")
    with pytest.raises(SetupError, match=r"temperature must be a finite number >= 0 .* got -1"):
        initial_velocity_command(-1, 5)
    # a seed is not needed by the deterministic kinds
    assert thermostat_commands("nose-hoover", T, DAMP, None) == ["fix thermo_nvt all nvt temp 300.0 300.0 0.1"]
    assert thermostat_commands("langevin", T, DAMP, 42, group="bulk", fix_id="L") == [
        "fix L_langevin bulk langevin 300.0 300.0 0.1 42", "fix L_nve bulk nve"]


# --- the error bar is honest -------------------------------------------------------------


def seed_scatter_over_predicted(lmp_factory, d, kind, n_relax, n_avg, every, seeds=8):
    """Std over seeds of the time-averaged sigma_ii (pooled over the RVEs) / mean predicted stderr."""
    sig, err = [], []
    for seed in range(seeds):
        lmp = lmp_factory()
        cu_rve(lmp, d, kind, seed=1009 + 17 * seed)
        res = sample_load_step(lmp, "C", n_relax, n_avg, every)
        sig.append(res["sigma"])
        err.append(res["sigma_err"])
        lmp.close()
    sig, err = np.array(sig), np.array(err)
    return np.diag(np.sqrt(sig.var(axis=0, ddof=1).mean(axis=0)) / err.mean(axis=(0, 1)))


@pytest.mark.parametrize("n_avg, every", [(500, 10), (2000, 1)], ids=["thesis-500-every-10", "2000-every-step"])
def test_block_averaging_error_bar_is_honest_over_independent_seeds(lmp_factory, rve_dirs, n_avg, every):
    """8 seeds (velocities and random forces) x 4 independent islands, Langevin at 300 K.

    1000 steps of equilibration at frozen F (thesis 10.2.4), then the averaging
    window: the thesis's 500 steps sampled every 10, or 2000 sampled every step.
    The scatter over the seeds of the time-averaged
    sigma (pooled over the 4 RVEs, 28 degrees of freedom) matches the predicted
    standard error (mean over seeds and RVEs of sigma_err) within a factor 2.
    """
    ratio = seed_scatter_over_predicted(lmp_factory, rve_dirs[4], "langevin", 1000, n_avg, every)
    print(f"scatter / predicted stderr, diagonal ({n_avg} steps, every {every}):", ratio.round(2))
    assert np.all((ratio > 0.5) & (ratio < 2.0))


def test_nose_hoover_error_bar_misses_the_memory_of_the_initial_velocities(lmp_factory, rve_dirs):
    """The documented limit: a global thermostat leaves the small crystal's mode energies to
    the initial velocities for longer than the window, so seeds scatter by more than the
    error bar of one trajectory (doc/sampling.md: 3.5-5 times for this protocol)."""
    ratio = seed_scatter_over_predicted(lmp_factory, rve_dirs[4], "nose-hoover", 1000, 500, 10)
    print("Nose-Hoover scatter / predicted stderr, diagonal:", ratio.round(2))
    assert np.all(ratio > 2.0)


# --- sample_load_step --------------------------------------------------------------------


def test_sample_load_step_only_runs_the_steps(lmp, rve_dirs):
    cu_rve(lmp, rve_dirs[4], "nose-hoover", seed=3)
    ids = {s: sorted(lmp.available_ids(s)) for s in ("fix", "compute", "variable")}
    res = sample_load_step(lmp, "C", 100, 200, every=5, series=True)
    assert {s: sorted(lmp.available_ids(s)) for s in ids} == ids
    assert lmp.extract_global("ntimestep") == 300 and res["steps"] == 300 and res["samples"] == 40
    assert list(res["series"]["step"][[0, -1]]) == [105, 300]
    for key, shape in [("sigma", (4, 3, 3)), ("sigma_err", (4, 3, 3)), ("P", (4, 3, 3)), ("volume", (4,)),
                       ("stationary", (4,)), ("drift_z", (4, 3, 3)), ("n_blocks", (4, 3, 3))]:
        assert np.shape(res[key]) == shape, key
    assert res["series"]["sigma"].shape == (40, 4, 3, 3)
    # F = I: the volume is the reference volume and P = sigma
    np.testing.assert_allclose(res["volume"], (3 * CU_LATTICE) ** 3, rtol=1e-12)
    np.testing.assert_allclose(res["P"], res["sigma"], rtol=1e-12)
    assert np.all(res["sigma_err"] > 0)


def test_energies_are_totals_whatever_thermo_norm(lmp_factory, rve_dirs):
    got = []
    for norm in ("yes", "no"):
        lmp = lmp_factory()
        cu_rve(lmp, rve_dirs[1], "nose-hoover", seed=3, extra=f"thermo_modify norm {norm}")
        got.append(sample_load_step(lmp, "C", 0, 100, every=10))
    for key in ("kinetic_energy", "potential_energy", "sigma"):
        np.testing.assert_allclose(got[0][key], got[1][key], rtol=1e-12, err_msg=key)
    # totals of 172 Cu atoms: between the surface and the bulk cohesive energy (3.54 eV) each
    assert -3.54 * 172 < got[0]["potential_energy"] < -2.8 * 172
    assert got[0]["kinetic_energy"] > 100 * KB * 172


def test_stationarity_flags_a_crystal_that_is_still_heating(lmp, rve_dirs):
    """From 0 K with a slow thermostat (damp 1 ps = 500 steps) the window is not stationary (9.19);
    with the usual one (damp 0.1 ps) and 6000 relaxation steps it is."""
    cu_rve(lmp, rve_dirs[1], "langevin", seed=11, temperature=T, damp=1.0)
    lmp.command("velocity all set 0 0 0")
    heating = sample_load_step(lmp, "C", 0, 500, every=1)
    assert not heating["stationary_kinetic"] and not heating["stationary"][0]
    print("drift z while heating: kinetic", round(heating["kinetic_drift_z"], 1))
    assert heating["kinetic_drift_z"] > 10
    for fix in thermostat_fix_ids("langevin"):
        lmp.command(f"unfix {fix}")
    for line in thermostat_commands("langevin", T, DAMP, 12):
        lmp.command(line)
    settled = sample_load_step(lmp, "C", 6000, 2000, every=1)
    print("drift z after settling: kinetic", round(settled["kinetic_drift_z"], 2),
          "stress", np.abs(settled["drift_z"]).max().round(2))
    assert settled["stationary_kinetic"] and settled["stationary"][0]


def test_sample_load_step_refuses_bad_arguments(lmp, rve_dirs):
    cu_rve(lmp, rve_dirs[1], "nose-hoover", seed=3)
    with pytest.raises(SetupError, match=r"n_avg \(505\) must be a multiple of every \(10\)"):
        sample_load_step(lmp, "C", 0, 505, every=10)
    with pytest.raises(SetupError, match=r"7 samples \(n_avg 70 / every 10\) are too few .* need >= 8"):
        sample_load_step(lmp, "C", 0, 70, every=10)
    with pytest.raises(SetupError, match=r"n_relax must be an integer >= 0, got -1"):
        sample_load_step(lmp, "C", -1, 100)
    with pytest.raises(SetupError, match=r"fix thermo_nvt"):
        sample_load_step(lmp, "thermo_nvt", 0, 100)
    assert lmp.extract_global("ntimestep") == 0
