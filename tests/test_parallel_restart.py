"""The rve fixes give the same trajectory outputs on 1 and 2 MPI ranks and across a restart."""

from pathlib import Path

import numpy as np
import pytest

import rve_md
import rvelab
from ranks import assert_same_rows, mpi_rows
from rvelab.library import output_array, set_F
from systems import fcc_box_frame, lj_islands

HERE = Path(__file__).resolve().parent


def run_ranks(n, tmp_path, kind, enforce="penalty"):
    out = tmp_path / f"ranks{n}.json"
    work = tmp_path / f"work{n}"
    work.mkdir()
    return mpi_rows(HERE / "rve_md.py", n, [kind, out, work, enforce], out)


def assert_same(rows_a, rows_b, tol):
    assert_same_rows(rows_a, rows_b, tol, min_scale=0.01)


ENFORCE = ["penalty", "exact"]


@pytest.mark.parametrize("enforce", ENFORCE)
@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_one_and_two_ranks_agree(tmp_path, kind, enforce):
    one = run_ranks(1, tmp_path, kind, enforce)
    two = run_ranks(2, tmp_path, kind, enforce)
    assert_same(one, two, 1e-9)


@pytest.mark.parametrize("enforce", ENFORCE)
@pytest.mark.parametrize("kind", ["D", "P", "S"])
def test_restart_split_equals_unsplit_run(tmp_path, kind, enforce):
    lmp = rvelab.lammps_instance()
    rve_md.setup(lmp, tmp_path, kind, enforce)
    whole = rve_md.run_chunks(lmp, rve_md.NCHUNK)
    lmp.close()

    lmp = rvelab.lammps_instance()
    frame = rve_md.setup(lmp, tmp_path, kind, enforce)
    first = rve_md.run_chunks(lmp, 2)
    lmp.command(f"write_restart {tmp_path / 'split.restart'}")
    lmp.close()

    lmp = rvelab.lammps_instance()
    lmp.command(f"read_restart {tmp_path / 'split.restart'}")
    rve_md.fixes(lmp, frame, kind, enforce)
    second = rve_md.run_chunks(lmp, 2)
    lmp.close()
    assert_same(whole, first + second, 1e-10)


def test_restart_keeps_the_F_set_per_rve_from_python(lmp_factory, tmp_path):
    """F set through the library for each of K RVEs survives a restart if the new fix gives no F."""
    lmp = lmp_factory()
    ranges = lj_islands(lmp, [(0, 0, 0), (6, 0, 0), (0, 6, 0)])
    fcc_box_frame(lmp, tmp_path / "rve.frame", rve_md.LJ_FCC_A, tag_ranges=ranges)
    fix = f"fix C all rve/periodic frame {tmp_path / 'rve.frame'} penalty 40"
    lmp.command(fix)
    fs = np.array([np.diag([0.98, 1.0, 1.0]), np.eye(3) + 0.02 * np.triu(np.ones((3, 3)), 1),
                   np.diag([1.0, 1.01, 0.99])])
    set_F(lmp, "C", fs)
    lmp.commands_string("""
        fix I all nve
        run 50 post no
    """)
    lmp.command(f"write_restart {tmp_path / 'k.restart'}")
    lmp.command("run 30 post no")
    expected = output_array(lmp, "C")

    lmp = lmp_factory()
    lmp.command(f"read_restart {tmp_path / 'k.restart'}")
    lmp.commands_string(f"""
        {fix}
        fix I all nve
        run 30 post no
    """)
    np.testing.assert_allclose(output_array(lmp, "C"), expected, rtol=1e-10, atol=1e-13)
    assert output_array(lmp, "C")[1, 18] / output_array(lmp, "C")[0, 18] == pytest.approx(
        np.linalg.det(fs[1]) / np.linalg.det(fs[0]), rel=1e-12)
