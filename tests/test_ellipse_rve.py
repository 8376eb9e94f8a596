"""A small RVE of elliptical grains under D, P and S: the stress of the support forces is
LAMMPS's virial, the relaxed energies keep the bound order, restarts and 2 MPI ranks change
nothing, and bad shapes are refused."""

from pathlib import Path

import numpy as np
import pytest

import ellipse_md
import rvelab
from ranks import assert_same_rows, mpi_rows
from rvelab.builders.ellipses import ellipse_packing
from rvelab.builders.granular import granular_rve
from rvelab.errors import SetupError
from rvelab.lammps_rve import LammpsRVE
from rvelab.outputs import fix_vector
from test_linear_stress import pair_virial

HERE = Path(__file__).resolve().parent
FRICTIONLESS = ["pair_style rve/ellipse", "pair_coeff * * 1e4 0.0 0.0 0.0 0.0 measure depth",
                "comm_modify vel yes"]


@pytest.fixture(scope="module")
def rve_dir(tmp_path_factory):
    """40 ellipses (radii 0.4-1, aspect ratio 1.2-2.5) at the thesis's solid fraction 0.84."""
    out = tmp_path_factory.mktemp("ellipses")
    rve = granular_rve(ellipse_packing(40, (0.4, 1.0), (1.2, 2.5), 0.84, seed=3, compress_steps=8000,
                                       relax_steps=4000))
    rve.write(out)
    return out


def relaxed(rve_dir, kind, f):
    rve = LammpsRVE(kind, rve_dir / "rve.frame", data=rve_dir / "rve.data", granular=True,
                    interactions=FRICTIONLESS, timestep=0.01, penalty=[2e3] if kind == "S" else [1e4, 1e3])
    rve.set_F(f)
    rve.command(["min_modify dmax 0.01", "minimize 0 1e-11 20000 200000"])
    return rve


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_stress_of_support_forces_is_minus_the_virial(rve_dir, kind):
    """sigma_ij = sum a_i x_j / |v| = -sum f_i x_j / |v| over the contact forces. Contacts of
    ellipses are not central, so that sum is not symmetric; LAMMPS keeps one shear entry,
    sum x_x f_y, which is -sigma_21 |v|."""
    f = np.diag([0.97, 0.97, 1.0])
    f[0, 1] = 0.01
    rve = relaxed(rve_dir, kind, f)
    out = fix_vector(rve.lmp, "C")
    sigma, vol = out[:9].reshape(3, 3), out[18]
    w = pair_virial(rve.lmp)
    rve.close()
    ours = np.array([sigma[0, 0], sigma[1, 1], sigma[1, 0]])
    reference = -np.array([w[0, 0], w[1, 1], w[0, 1]]) / vol
    assert sigma[0, 0] < 0 and np.abs(reference).max() > 1.0  # a loaded RVE
    assert np.abs(ours - reference).max() / np.abs(reference).max() < 1e-6


def test_relaxed_energies_are_ordered_D_P_S(rve_dir):
    """Minimum energy over nested admissible sets (D within P within S): W_D >= W_P >= W_S."""
    f = np.diag([0.96, 0.97, 1.0])
    f[0, 1] = 0.02
    w = {}
    for kind in "DPS":
        rve = relaxed(rve_dir, kind, f)
        w[kind] = rve.lmp.get_thermo("pe")  # contact plus penalty energy
        rve.close()
    assert w["S"] > 0.0
    assert w["D"] >= w["P"] >= w["S"]


def run_ranks(n, rve_dir, tmp_path, kind):
    out = tmp_path / f"ranks{n}.json"
    return mpi_rows(HERE / "ellipse_md.py", n, [kind, rve_dir, out], out)


def assert_same(rows_a, rows_b, tol):
    assert_same_rows(rows_a, rows_b, tol, min_scale=1e-3)


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_one_and_two_ranks_agree(rve_dir, tmp_path, kind):
    """To 1e-7: the order of the force sums differs on 2 ranks, and frictional contacts grow
    that round-off (on one rank, another atom sort order differs by as much)."""
    assert_same(run_ranks(1, rve_dir, tmp_path, kind), run_ranks(2, rve_dir, tmp_path, kind), 1e-7)


@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_restart_split_equals_unsplit_run(rve_dir, tmp_path, kind):
    lmp = rvelab.lammps_instance()
    ellipse_md.setup(lmp, rve_dir, kind)
    whole = ellipse_md.run_chunks(lmp, ellipse_md.NCHUNK)
    lmp.close()

    lmp = rvelab.lammps_instance()
    ellipse_md.setup(lmp, rve_dir, kind)
    first = ellipse_md.run_chunks(lmp, 2)
    lmp.command(f"write_restart {tmp_path / 'split.restart'}")
    lmp.close()

    from rvelab.models import granular_restart_fixup

    lmp = rvelab.lammps_instance()
    lmp.command(f"read_restart {tmp_path / 'split.restart'}")
    lmp.commands_list(granular_restart_fixup("ellipse"))
    ellipse_md.fixes(lmp, rve_dir, kind)
    second = ellipse_md.run_chunks(lmp, 2)
    lmp.close()
    # to 1e-8: read_restart orders the atoms anew, and friction grows the round-off of the
    # new summation order; a lost contact history would change sigma at the 1e-2 level
    assert_same(whole, first + second, 1e-8)


def test_lammps_rve_resumes_an_ellipse_rve_from_its_restart(rve_dir, tmp_path):
    """LammpsRVE reads an ellipse restart by itself: kind from the atom style, shapes and histories back."""
    law = ["pair_style rve/ellipse", f"pair_coeff * * {ellipse_md.LAW}", "comm_modify vel yes"]
    rve = LammpsRVE("P", rve_dir / "rve.frame", data=rve_dir / "rve.data", granular=True, interactions=law,
                    timestep=ellipse_md.TIMESTEP)
    assert rve.particles == "ellipse"
    rve.set_F(np.diag([0.98, 0.98, 1.0]))
    rve.command(["fix R all rve/relax alpha 0.05"])
    rve.run(200)
    rve.write_restart(tmp_path / "p.restart")
    rve.run(200)
    expected = rve.output().sigma
    rve.close()
    again = LammpsRVE("P", rve_dir / "rve.frame", restart=tmp_path / "p.restart", granular=True,
                      timestep=ellipse_md.TIMESTEP)
    assert again.particles == "ellipse"
    again.command(["fix R all rve/relax alpha 0.05"])
    again.run(200)
    np.testing.assert_array_equal(again.output().sigma, expected)
    again.close()


BAD = {
    "aspect ratio below 1": ("0.5 1.0", "a >= b > 0"),
    "non-positive radius": ("1.0 0.0", "a >= b > 0"),
    "bounding radius below a": ("3.0 1.0", "radius (the bounding circle) >= a"),
}


def one_grain(lmp, semi_axes="1.0 0.5", dimension=2, shapes=True):
    """One bpm/sphere grain of diameter 2 under pair rve/ellipse, ready for ``run 0``."""
    a, b = semi_axes.split()
    z = "-0.5 0.5" if dimension == 2 else "-5 5"
    lmp.commands_string(f"""
        units lj
        dimension {dimension}
        atom_style bpm/sphere
        boundary f f {'p' if dimension == 2 else 'f'}
        region box block -5 5 -5 5 {z}
        create_box 1 box
        {'fix E all property/atom d2_ellipse 2 ghost yes' if shapes else ''}
        create_atoms 1 single 0 0 0
        set atom 1 diameter 2.0 {f'd2_ellipse[1] {a} d2_ellipse[2] {b}' if shapes else ''}
        comm_modify vel yes
        pair_style rve/ellipse
        pair_coeff * * 1e4 1e4 20 0 0
    """)


@pytest.mark.parametrize("case", list(BAD))
def test_bad_shapes_are_refused_by_the_pair_style(lmp, case):
    ab, message = BAD[case]
    one_grain(lmp, ab)
    with pytest.raises(Exception, match=message.replace("(", r"\(").replace(")", r"\)")):
        lmp.command("run 0")


def test_pair_style_needs_the_semi_axes(lmp):
    one_grain(lmp, shapes=False)
    with pytest.raises(Exception, match="d2_ellipse"):
        lmp.command("run 0")


def test_pair_style_is_2d_only(lmp):
    """3D non-spherical grains are out of scope: the pair style says so."""
    one_grain(lmp, dimension=3)
    with pytest.raises(Exception, match="2D only"):
        lmp.command("run 0")


@pytest.mark.parametrize("args,message", [
    (((0.4, 1.0), (0.8, 2.0)), "aspect_ratio must satisfy 1 <= lo <= hi"),
    (((0.0, 1.0), (1.2, 2.0)), "0 < r_min <= r_max"),
    (((0.6, 1.0), (1.2, 2.0)), "needs r_max >= 1.2"),
])
def test_bad_packing_parameters_are_refused(args, message):
    with pytest.raises(SetupError, match=message):
        ellipse_packing(20, *args, 0.8)


def test_many_ellipse_rves_in_one_fix_are_the_single_rve(rve_dir, tmp_path):
    """Three islands of the ellipse RVE under one P fix, each with its own F, give each the
    stress the RVE alone gives under that F (the islands do not touch)."""
    from rvelab.builders.islands import islands
    from rvelab.builders.rve import RVE  # noqa: F401 (the islands' type)
    from rvelab.frame import Frame
    from rvelab.library import output_array

    rve = granular_rve(ellipse_packing(40, (0.4, 1.0), (1.2, 2.5), 0.84, seed=3, compress_steps=8000,
                                       relax_steps=4000))
    many = islands(rve, 3, gap=2.0)
    many.write(tmp_path)
    assert Frame.read(tmp_path / "rve.frame").rves[2].tag_range == (2 * rve.natoms + 1, 3 * rve.natoms)
    fs = [np.diag([0.97, 0.97, 1.0]), np.diag([0.98, 0.96, 1.0]), np.eye(3) + np.diag([-0.03, -0.03, 0])]
    fs[2][0, 1] = 0.01
    together = LammpsRVE("P", tmp_path / "rve.frame", data=tmp_path / "rve.data", granular=True,
                         interactions=FRICTIONLESS, timestep=0.01, penalty=[1e4, 1e3])
    together.set_F(np.array(fs))
    together.command(["min_modify dmax 0.01", "minimize 0 1e-11 20000 200000"])
    joint = output_array(together.lmp, "C")
    together.close()
    for k, f in enumerate(fs):
        alone = relaxed(rve_dir, "P", f)
        single = output_array(alone.lmp, "C")[0]
        alone.close()
        scale = np.abs(single[:9]).max()
        assert scale > 1.0
        assert np.abs(joint[k, :9] - single[:9]).max() < 1e-5 * scale

