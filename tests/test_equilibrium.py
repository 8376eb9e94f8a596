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
