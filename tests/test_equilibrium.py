"""The equilibrium criterion of a load step: the unbalanced-force ratio, computed the same on every rank."""

import h5py
import numpy as np
import pytest

from rvelab.driver import run_scene
from rvelab.models import contact_commands
from rvelab.relax import QuasiStatic
from rvelab.scene import SCHEMA, load_scene


def _defaults(section, **kw):
    out = {k: v for k, (t, v) in SCHEMA[section].items()}
    out.update(kw)
    return out


def test_unbalanced_ratio_of_three_spheres_is_the_resultant_over_the_mean_contact_force(lmp):
    """Frame spheres 1 and 3 squeeze sphere 2 off-centre: the ratio is |P_12 - P_23| / ((P_12 + P_23) / 2)."""
    r, cp, d1, d2 = 1.0, 1e4, 0.02, 0.005
    lmp.commands_string(f"""
        units lj
        atom_style sphere
        atom_modify map array
        boundary f f f
        region box block -5 5 -5 5 -5 5
        create_box 1 box
        create_atoms 1 single {-(2 * r - d1)} 0 0
        create_atoms 1 single 0 0 0
        create_atoms 1 single {2 * r - d2} 0 0
        set group all diameter {2 * r} density 1.0
        comm_modify vel yes
        timestep 1e-4
    """)
    contact = _defaults("contact", model="hertz", normal_stiffness=cp, tangential_stiffness=cp, friction_angle=25.0)
    for line in contact_commands(contact, mean_radius=r):
        lmp.command(line)
    relax = QuasiStatic(_defaults("relax"), 1e-4, frame_tags=[1, 3])
    relax.setup(lmp)
    lmp.command("run 0 post no")
    p12, p23 = cp * d1**1.5, cp * d2**1.5
    ratio, worst = relax.unbalanced(lmp)
    assert worst == pytest.approx(p12 - p23, rel=1e-12)
    assert ratio == pytest.approx((p12 - p23) / (0.5 * (p12 + p23)), rel=1e-12)


def test_unbalanced_criterion_ends_every_load_step_in_equilibrium(tmp_path):
    """criterion = "unbalanced": each recorded step is at most unbalanced_tol from static equilibrium."""
    text = open("inputs/scenes/granular-2d-quick.toml").read().replace(
        'method = "cundall"', 'method = "cundall"\ncriterion = "unbalanced"\nunbalanced_tol = 1e-4')
    (tmp_path / "eq.toml").write_text(text)
    out = run_scene(load_scene(tmp_path / "eq.toml"), tmp_path / "eq.h5", progress=lambda line: None)
    with h5py.File(out) as h5:
        for c in "DPS":
            g = h5[c]
            assert np.all(g["converged"][1:] == 1.0), c
            assert np.all(g["unbalanced_force"][1:] <= 1e-4), (c, g["unbalanced_force"][:])
            # compressed, the 2D packing is jammed and never taken for a gas (at F = 1 under S it is one)
            assert np.all(g["unjammed"][1:] == 0.0), c


def test_a_packing_come_apart_ends_its_load_steps_as_a_gas_and_a_jammed_one_never(tmp_path):
    """The 100-sphere cell of spheres-513-quick at rho 0.5 under the equilibrium criterion: D's frame
    holds it jammed, under P it comes apart. P's steps end as unjammed (bulk coordination below 1 for
    GAS_CHUNKS chunks) with a static stress near zero, instead of waiting for a chunk to end between
    two collisions (16 000-200 000 steps per load step before); D's steps all reach the ratio."""
    from rvelab.relax import GAS_CHUNKS
    from rvelab.thesis.examples import example
    from rvelab.thesis.runs import scene_path

    path = scene_path(example("spheres-513"), tmp_path, quick=True, equilibrium=True)
    path.write_text(path.read_text().replace('run = ["D", "P", "S"]', 'run = ["D", "P"]'))
    scene = load_scene(path)
    out = run_scene(scene, tmp_path / "eq.h5", progress=lambda line: None)
    chunk, tol = scene["relax"]["chunk"], scene["relax"]["unbalanced_tol"]
    with h5py.File(out) as h5:
        D, P = h5["D"], h5["P"]
        assert np.all(D["unjammed"][:] == 0) and np.all(D["unbalanced_force"][1:] <= tol)
        gas = P["unjammed"][1:] == 1
        assert gas.mean() > 0.8, P["unjammed"][:]
        assert np.all(P["bulk_coordination"][1:][gas] < 1.0)
        assert np.all(P["relax_steps"][1:][gas] >= GAS_CHUNKS * chunk)
        assert np.all(P["unbalanced_force"][1:][~gas] <= tol)  # the others reached the ratio
        k = 10  # the end of compression: D carries about 2e3, the gas nothing to speak of
        assert np.abs(P["sigma"][k]).max() < 1e-3 * abs(D["sigma"][k, 0, 0])
        assert np.all(P["relax_steps"][:] < scene["relax"]["max_steps"])
