"""Contact laws of a scene mapped onto pair granular: the thesis's Hertz constant."""

import numpy as np
import pytest

from rvelab.errors import SetupError
from rvelab.models import contact_commands
from rvelab.scene import SCHEMA


def contact(**kw):
    c = {k: v for k, (t, v) in SCHEMA["contact"].items() if v is not SCHEMA["contact"]["model"][1]}
    c.update(model="hertz", friction_angle=25.0, normal_damping=0.0, tangential_damping=0.0)
    c.update(kw)
    return c


def _two_spheres(lmp, r1, r2, gap, v_approach=0.0):
    lmp.commands_string(f"""
        units lj
        atom_style sphere
        atom_modify map array
        boundary f f f
        region box block -300 300 -300 300 -300 300
        create_box 1 box
        create_atoms 1 single 0 0 0
        create_atoms 1 single {r1 + r2 - gap} 0 0
        set atom 1 diameter {2 * r1} density 1.0
        set atom 2 diameter {2 * r2} density 1.0
        velocity all set 0 0 0
        set atom 2 vx {-v_approach}
        comm_modify vel yes
    """)


@pytest.mark.parametrize("r1, r2, v", [(50.0, 50.0, 0.0), (37.0, 60.5, 0.0), (37.0, 60.5, 3.0)])
def test_thesis_law_force_against_overlap_is_the_stated_formula(lmp, r1, r2, v):
    """doc/contact_laws.md: P = c_p sqrt(R_eff / R_m) eps^(3/2) + alpha_c c_p d(eps)/dt, R_m = r_mean / 2,
    along a force-overlap curve of one contact, to 1e-10."""
    cp, alpha_c, r_mean = 1.4e7, 0.01, 48.75
    _two_spheres(lmp, r1, r2, 1e-3, v)
    for line in contact_commands(contact(normal_stiffness=cp, tangential_stiffness=cp, contact_damping=alpha_c,
                                         normal_damping=0.5, tangential_damping=0.5), mean_radius=r_mean):
        lmp.command(line)
    r_eff = r1 * r2 / (r1 + r2)
    x = lmp.numpy.extract_atom("x")
    for eps in np.geomspace(1e-4, 5.0, 12):
        x[1, 0] = r1 + r2 - eps
        lmp.command("run 0 post no")
        f = lmp.numpy.extract_atom("f")
        expected = cp * np.sqrt(r_eff / (0.5 * r_mean)) * eps**1.5 + alpha_c * cp * v
        assert f[1, 0] == pytest.approx(expected, rel=1e-10)
        np.testing.assert_allclose(f[0], -f[1], rtol=1e-14)


def test_thesis_law_tangential_damping_is_alpha_c_c_t(lmp):
    """T_v = alpha_c c_t d(gamma)/dt (5.3-5.4): a sliding velocity across a fresh contact, stick regime."""
    cp, ct, alpha_c = 1.4e7, 0.7e7, 0.01
    _two_spheres(lmp, 50.0, 50.0, 2.0)
    lmp.command("set atom 2 vy 1e-3")
    for line in contact_commands(contact(normal_stiffness=cp, tangential_stiffness=ct, contact_damping=alpha_c),
                                 mean_radius=50.0):
        lmp.command(line)
    lmp.command("run 0 post no")  # the set-up force call does not advance the spring: damping alone
    f = lmp.numpy.extract_atom("f")
    assert -f[1, 1] == pytest.approx(alpha_c * ct * 1e-3, rel=1e-10)


def test_either_modulus_or_thesis_constant(tmp_path):
    with pytest.raises(SetupError, match="either youngs_modulus .* or normal_stiffness c_p"):
        contact_commands(contact(normal_stiffness=1e7, tangential_stiffness=1e7, youngs_modulus=1e7),
                         mean_radius=1.0)
