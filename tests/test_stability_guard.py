"""The stability guard: the reported largest stable penalty is the real limit of the step."""

import re

import pytest

from systems import fcc_box_frame, lj_cube
from test_coupled_stress import LJ_FCC_A

STYLES = {"D": "rve/linear", "P": "rve/periodic", "S": "rve/traction"}
DT = 0.005


def rve_with_fix(lmp, tmp_path, kind, penalty, extra=""):
    lj_cube(lmp, cells=3, style="sphere")
    lmp.command("minimize 0 1e-12 10000 100000")
    fcc_box_frame(lmp, tmp_path / "rve.frame", LJ_FCC_A)
    lmp.commands_string(f"""
        timestep {DT}
        fix C all {STYLES[kind]} frame {tmp_path / 'rve.frame'} F 0.98 0 0 0 1 0 0 0 1 penalty {penalty} {extra}
        velocity all create 0.1 8812 mom yes rot yes
        fix I all nve/sphere
    """)


def reported_limits(lmp, tmp_path, kind):
    """Largest stable eps_f (and eps_c) from the guard's refusal of a far too stiff penalty."""
    rve_with_fix(lmp, tmp_path, kind, "1e9" if kind == "S" else "1e9 1e9")
    with pytest.raises(Exception) as refusal:
        lmp.command("run 1")
    msg = str(refusal.value)
    assert f"Fix C ({STYLES[kind]})" in msg and "omega*dt" in msg
    limits = dict(re.findall(r"the largest stable (eps_[fc]) is ([0-9.eE+-]+) for this dt", msg))
    return {k: float(v) for k, v in limits.items()}, msg


def penalty_words(limits, factor):
    return " ".join(repr(factor * limits[k]) for k in ("eps_f", "eps_c") if k in limits)


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_point_nine_of_the_limit_runs_bounded(lmp_factory, tmp_path, kind):
    limits, _ = reported_limits(lmp_factory(), tmp_path, kind)
    assert set(limits) == ({"eps_f"} if kind == "S" else {"eps_f", "eps_c"})
    lmp = lmp_factory()
    rve_with_fix(lmp, tmp_path, kind, penalty_words(limits, 0.9))
    energy = []
    for _ in range(10):
        lmp.command("run 1000 post no")
        energy.append(lmp.extract_fix("C", 0, 0))
    assert lmp.get_natoms() == 172
    # bounded: the penalty energy of the last 1000 steps is no larger than early on
    assert max(energy[5:]) < 10 * max(energy[:5])


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_one_point_one_of_the_limit_is_refused_and_would_blow_up(lmp_factory, tmp_path, kind):
    limits, _ = reported_limits(lmp_factory(), tmp_path, kind)
    lmp = lmp_factory()
    rve_with_fix(lmp, tmp_path, kind, penalty_words(limits, 1.1))
    with pytest.raises(Exception, match="penalty unstable"):
        lmp.command("run 1")
    # the limit is sharp, not a safe underestimate: run anyway and the penalty energy explodes
    lmp = lmp_factory()
    rve_with_fix(lmp, tmp_path, kind, penalty_words(limits, 1.1), "stability warn")
    lmp.command("run 1 post no")
    e1 = lmp.extract_fix("C", 0, 0)
    for step in range(40):  # an unstable mode grows ~1.9x per step, its energy ~3.5x
        lmp.command("run 1 post no")
        if lmp.extract_fix("C", 0, 0) > 1e3 * e1:
            break
    assert step < 20


@pytest.mark.parametrize("kind", ["P", "S"])
def test_default_penalty_sits_at_a_quarter_of_the_limiting_frequency(lmp_factory, tmp_path, kind):
    """The default eps_f puts the stiffest mode at omega dt = 0.5: 1/16 of the largest stable eps_f."""
    limits, _ = reported_limits(lmp_factory(), tmp_path, kind)
    log = tmp_path / "log.lammps"
    lmp = lmp_factory(log=str(log))
    rve_with_fix(lmp, tmp_path, kind, "1.0")
    lmp.command("unfix C")
    lmp.command(f"fix C all {STYLES[kind]} frame {tmp_path / 'rve.frame'}")
    lmp.command("run 0 post no")
    lmp.close()
    eps = float(re.search(r"penalty eps_f = ([0-9.eE+-]+)", log.read_text()).group(1))
    assert eps == pytest.approx(limits["eps_f"] / 16, rel=1e-6)


def test_limit_carries_the_force_to_acceleration_factor_of_the_unit_style(lmp_factory, tmp_path):
    """metal units: omega^2 = eps_f ftm2v / m, so the limit is 4 m / (ftm2v dt^2), and 0.9 of it runs."""
    from rvelab.builders.crystal import fcc_cube
    from systems import CU_LATTICE, CU_MASS

    fcc_cube(3, CU_LATTICE, mass=CU_MASS).write(tmp_path)

    def cu(penalty):
        lmp = lmp_factory()
        lmp.commands_string(f"""
            units metal
            boundary s s s
            read_data {tmp_path / 'rve.data'}
            pair_style eam/alloy
            pair_coeff * * Cu_mishin1.eam.alloy Cu
            timestep 0.002
            velocity all create 300 4928 loop geom
            fix I all nve
            fix C all rve/linear frame {tmp_path / 'rve.frame'} F 0.99 0 0 0 1 0 0 0 1 penalty {penalty}
        """)
        return lmp

    lmp = cu(1e6)
    with pytest.raises(Exception) as refusal:
        lmp.command("run 1")
    limit = float(re.search(r"largest stable eps_f is ([0-9.eE+-]+)", str(refusal.value)).group(1))
    ftm2v = lmp.extract_global("ftm2v")
    assert ftm2v == pytest.approx(1 / 1.0364269e-4, rel=1e-6)
    mass = lmp.numpy.extract_atom("mass")[1]  # eam/alloy sets it from the potential file
    assert mass == pytest.approx(CU_MASS, rel=1e-3)
    assert limit == pytest.approx(4 * mass / (ftm2v * 0.002**2), rel=1e-7)
    lmp = cu(0.9 * limit)
    lmp.command("run 0 post no")
    residual = []
    for _ in range(5):
        lmp.command("run 400 post no")
        residual.append(lmp.extract_fix("C", 0, 1, 19))
    assert max(residual) < 0.5  # angstrom: bounded, not blown up


def spring_energy_ratio(lmp, omega_dt, gamma, steps=3000):
    """A sphere on a linear spring (fix spring/self) under velocity Verlet with Cundall's damping
    ``gamma``, stepped at ``omega_dt``: its energy after ``steps`` over the start (inf if it flew off)."""
    k = 1.0e4
    lmp.commands_string(f"""
        units lj
        atom_style sphere
        boundary f f f
        region box block -1e3 1e3 -1e3 1e3 -1e3 1e3
        create_box 1 box
        create_atoms 1 single 0 0 0
        set group all diameter 1.0 mass 1.0
        fix S all spring/self {k}
        fix_modify S energy yes
        displace_atoms all move 0.01 0.02 -0.015
        fix I all nve/sphere
        fix D all damping/cundall {gamma} {gamma}
        timestep {omega_dt / k ** 0.5}
        thermo_style custom step pe ke
        run 0
    """)
    e0 = lmp.get_thermo("pe") + lmp.get_thermo("ke")
    try:
        lmp.command(f"run {steps}")
    except Exception as err:  # the atom left the box: unstable
        assert "Lost atoms" in str(err)
        return float("inf")
    return (lmp.get_thermo("pe") + lmp.get_thermo("ke")) / e0


@pytest.mark.parametrize("gamma", [0.3, 0.7])
def test_cundall_damping_lowers_the_stable_omega_dt_to_two_over_root_one_plus_gamma(lmp_factory, gamma):
    """-gamma |f| sign(v) makes the spring 1 + gamma times stiffer while the particle moves away from
    rest: just below 2 / sqrt(1 + gamma) the motion dies out, just above it blows up (undamped: stable)."""
    from rvelab.stability import stable_omega_dt

    limit = stable_omega_dt(gamma)
    assert limit == pytest.approx(2 / (1 + gamma) ** 0.5) and limit < 2
    assert spring_energy_ratio(lmp_factory(), 0.99 * limit, gamma) < 1e-6
    assert spring_energy_ratio(lmp_factory(), 1.01 * limit, gamma) > 1e6
    assert spring_energy_ratio(lmp_factory(), 1.01 * limit, 0.0) < 10  # the same step without the damping


def test_a_scene_under_cundall_damping_refuses_a_penalty_stable_only_without_it(tmp_path):
    """granular-2d-quick's D penalty at omega dt = 1.8 (below 2, above 1.534 = 2 / sqrt(1.7)): refused
    before LAMMPS runs under [relax] method = "cundall", naming the damping, the limit and the largest
    stable eps_f; accepted under the thesis's integrator."""
    from rvelab.errors import SetupError
    from rvelab.scene import load_scene
    from rvelab.scene_rve import prepare_rve, scene_rve

    def scene_with(method, penalty=""):
        text = open("inputs/scenes/granular-2d-quick.toml").read()
        text = text.replace('run = ["D", "P", "S"]', f'run = ["D", "P", "S"]\nenforce = "penalty"\n{penalty}')
        (tmp_path / f"{method}.toml").write_text(text.replace('method = "cundall"', f'method = "{method}"'))
        return load_scene(tmp_path / f"{method}.toml")

    data, frame, _ = prepare_rve(scene_with("cundall"), tmp_path, False)
    probe = scene_rve(scene_with("cundall"), "D", data, frame, tmp_path)
    probe.run(0)  # the fix chooses its penalty: omega dt = 0.5 of the stiffest mode
    stiffest = max((m for m in probe.stability_limits() if not m.rotational), key=lambda m: m.lam)
    assert stiffest.omega_dt == pytest.approx(0.5, rel=1e-9)
    eps, eps_c = stiffest.eps * (1.8 / 0.5) ** 2, next(m.eps for m in probe.stability_limits() if m.rotational)
    probe.close()
    penalty = f"penalty_D = [{eps!r}, {eps_c!r}]"

    with pytest.raises(SetupError) as refusal:
        scene_rve(scene_with("cundall", penalty), "D", data, frame, tmp_path)
    msg = str(refusal.value)
    assert 'under [relax] method = "cundall" (cundall = 0.7: stable only for omega dt < 1.534' in msg
    m = re.search(r"omega dt = ([0-9.]+) >= 1.534 at dt 0.002; the largest stable eps_f is ([0-9.eE+-]+)", msg)
    assert float(m.group(1)) == pytest.approx(1.8, abs=1e-3)
    assert float(m.group(2)) == pytest.approx(eps * (2 / 1.7 ** 0.5 / 1.8) ** 2, rel=1e-4)
    scene_rve(scene_with("thesis", penalty), "D", data, frame, tmp_path).close()


def test_rvelab_check_lowers_the_contacts_critical_step_under_cundall_damping(tmp_path):
    """The same scene's critical time step under method "cundall" is 1/sqrt(1 + cundall) of the one
    under the thesis's integrator, and the plan says why."""
    from rvelab.check import preflight
    from rvelab.scene import load_scene

    text = open("inputs/scenes/granular-2d-quick.toml").read()
    plans = {}
    for method in ("cundall", "thesis"):
        (tmp_path / f"{method}.toml").write_text(text.replace('method = "cundall"', f'method = "{method}"'))
        plans[method] = preflight(load_scene(tmp_path / f"{method}.toml"))
    ratio = plans["cundall"].critical_timestep / plans["thesis"].critical_timestep
    assert ratio == pytest.approx(1 / 1.7 ** 0.5, rel=1e-12)
    assert 'under [relax] method = "cundall" (cundall = 0.7' in plans["cundall"].stiffest
    assert "cundall" not in plans["thesis"].stiffest
