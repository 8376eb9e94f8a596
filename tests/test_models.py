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


def test_thesis_hertz_constant_gives_P_equal_cp_eps_three_halves_for_equal_spheres(lmp):
    r, delta, cp = 50.0, 0.8, 1.4e7
    lmp.commands_string(f"""
        units lj
        atom_style sphere
        atom_modify map array
        boundary f f f
        region box block -200 200 -200 200 -200 200
        create_box 1 box
        create_atoms 1 single 0 0 0
        create_atoms 1 single {2 * r - delta} 0 0
        set group all diameter {2 * r} density 1.0
        comm_modify vel yes
    """)
    for line in contact_commands(contact(normal_stiffness=cp, tangential_stiffness=cp), mean_radius=r):
        lmp.command(line)
    lmp.command("run 0 post no")
    f = lmp.numpy.extract_atom("f")
    assert -f[0, 0] == pytest.approx(cp * delta**1.5, rel=1e-12)
    np.testing.assert_allclose(f[0], -f[1], rtol=1e-14)


def test_either_modulus_or_thesis_constant(tmp_path):
    with pytest.raises(SetupError, match="either youngs_modulus .* or normal_stiffness c_p"):
        contact_commands(contact(normal_stiffness=1e7, tangential_stiffness=1e7, youngs_modulus=1e7),
                         mean_radius=1.0)
