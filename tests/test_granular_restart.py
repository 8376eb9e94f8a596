"""A granular system continued from a restart file sees every contact and follows the unbroken run.

LAMMPS's pair granular sets its global cutoff only in pair_style's settings,
which read_restart does not call, so the restored pair style reads
uninitialised memory. The test first leaves a freed pair granular with a
foreign cutoff on the heap (where the restored one is then allocated), so the
fault shows every time unless ``granular_restart_commands`` re-specifies the
settings.
"""

import numpy as np

import rvelab
from rvelab.models import granular_restart_commands

STRIP = """
units lj
dimension 2
atom_style sphere
atom_modify map array
boundary s s p
comm_modify vel yes
region b block 0 120 0 6 -0.5 0.5
create_box 1 b
lattice sq 1.0 origin 0.5 0.5 0
create_atoms 1 region b
set type 1 diameter 1.02
set type 1 density 1.0
pair_style granular
pair_coeff * * hooke 1000 0.5 tangential linear_history 300 0.5 0.5
velocity all create 0.01 1 loop geom
"""
STEPPING = ["timestep 0.001", "neighbor 0.1 bin", "fix 1 all nve/sphere", "fix 2 all enforce2d"]


def geometric_contacts(lmp):
    n = lmp.extract_setting("nlocal")
    x = np.asarray(lmp.numpy.extract_atom("x"))[:n, :2]
    r = np.asarray(lmp.numpy.extract_atom("radius"))[:n]
    d = np.linalg.norm(x[:, None] - x[None], axis=2)
    return int(((d < r[:, None] + r[None]) & ~np.eye(n, dtype=bool)).sum() // 2)


def lammps_contacts(lmp):
    lmp.commands_list(["compute rc all contact/atom", "compute rs all reduce sum c_rc", "run 0 post no"])
    total = lmp.numpy.extract_compute("rs", 0, 0)
    lmp.commands_list(["uncompute rs", "uncompute rc"])
    return int(round(total / 2))


def positions(lmp):
    n = lmp.extract_setting("nlocal")
    tags = np.asarray(lmp.numpy.extract_atom("id"))[:n]
    return np.asarray(lmp.numpy.extract_atom("x"))[:n][np.argsort(tags)].copy()


def leave_a_foreign_pair_granular_on_the_heap():
    lmp = rvelab.lammps_instance()
    lmp.commands_list(["units lj", "dimension 2", "atom_style sphere",
                       "region b block 0 1 0 1 -0.5 0.5", "create_box 1 b", "pair_style granular 0.3"])
    lmp.close()


def test_restart_sees_every_contact_and_continues_the_run(tmp_path):
    lmp = rvelab.lammps_instance()
    lmp.commands_string(STRIP)
    lmp.commands_list(STEPPING + ["run 100 post no"])
    contacts = geometric_contacts(lmp)
    assert contacts > 600  # a connected, loaded strip
    lmp.command(f"write_restart {tmp_path / 'strip.restart'}")
    lmp.command("run 200 post no")
    expected = positions(lmp)
    lmp.close()

    for _ in range(3):
        leave_a_foreign_pair_granular_on_the_heap()
        lmp = rvelab.lammps_instance()
        lmp.commands_list(granular_restart_commands(tmp_path / "strip.restart") + STEPPING)
        assert lammps_contacts(lmp) == geometric_contacts(lmp) == contacts
        lmp.command("run 200 post no")
        np.testing.assert_allclose(positions(lmp), expected, rtol=0, atol=1e-10)
        lmp.close()
