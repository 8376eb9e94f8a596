"""Structure analysis of atomistic dumps (rvelab.structure, read with MDAnalysis).

* the centrosymmetry parameter LAMMPS dumps is 0 in a perfect fcc lattice and
  rises on the two atomic planes of a planted intrinsic stacking fault (and
  only there);
* the point defect of the thesis's 2D Al lattice (10.2.1, quick variant) is
  found by its site energies at the vacancy it was built with, and moves under
  the shear.
"""

import numpy as np
import pytest

from rvelab import structure

pytest.importorskip("MDAnalysis")


def test_centrosymmetry_zero_in_fcc_and_rising_at_a_planted_stacking_fault(tmp_path):
    from rvelab.engine import commands, lammps_instance
    from rvelab.potentials.tables import analytic_table

    path, form = analytic_table("sutton-chen", "Cu")
    a = form.a
    shift = float(a / np.sqrt(6.0))  # a Shockley partial's Burgers vector along [11-2]
    spacing = float(a / np.sqrt(3.0))  # between (111) planes
    # periodic repeats along [1-10], [11-2], [111]: a/sqrt2, a sqrt6/2, a sqrt3 (18 (111) planes)
    lx, ly, lz = (float(v) for v in (8 * a / np.sqrt(2.0), 4 * a * np.sqrt(6.0) / 2, 6 * a * np.sqrt(3.0)))
    dumps = {}
    for fault in (False, True):
        lmp = lammps_instance()
        dump = tmp_path / f"fault{int(fault)}.lammpstrj"
        commands(lmp, f"""
            units metal
            boundary p p p
            lattice fcc {a} orient x 1 -1 0 orient y 1 1 -2 orient z 1 1 1
            region box block 0 {lx!r} 0 {ly!r} 0 {lz!r} units box
            create_box 1 box
            create_atoms 1 box
            mass 1 {form.mass}
            pair_style eam/alloy
            pair_coeff * * {path} Cu
            region upper block INF INF INF INF {lz / 2 - 0.25 * spacing!r} INF units box
            group upper region upper
            {'displace_atoms upper move 0 %r 0 units box' % shift if fault else ''}
            compute cs all centro/atom fcc
            dump d all custom 1 {dump} id type x y z c_cs
            run 0
        """, where="stacking fault")
        lmp.close()
        dumps[fault] = structure.trajectory(dump)
    perfect = np.asarray(dumps[False].trajectory[0].data["c_cs"])
    assert np.abs(perfect).max() < 1e-10
    u = dumps[True]
    ts = u.trajectory[0]
    cs = np.asarray(ts.data["c_cs"])
    z = u.atoms.positions[:, 2]
    layers = np.unique(np.round(z, 3))
    assert len(layers) == 18 and np.allclose(np.diff(layers), spacing, atol=1e-3)
    faulted = cs > 1.0  # Å^2: measured a^2 / 2 = 6.5 on both planes of the fault, 0 elsewhere
    # the planes on both sides of each fault (the planted one at z = 3 cells and the periodic image at 0)
    planes = np.unique(np.round(z[faulted] / spacing)).astype(int)
    assert sorted(planes.tolist()) == [0, 8, 9, 17]
    assert np.all(cs[~faulted] < 1e-8)
    per_plane = len(u.atoms) // len(layers)
    assert faulted.sum() == 4 * per_plane


def test_point_defect_found_by_site_energy_and_moves_under_shear(tmp_path):
    from rvelab.cli import main

    from importlib.resources import files

    scene = files("rvelab") / "scenes" / "thesis" / "eam2d-263-defect-quick.toml"
    out = tmp_path / "defect.h5"
    assert main(["run", str(scene), "--out", str(out)]) == 0
    work = out.with_suffix(".work")
    u = structure.trajectory(structure.dump_path(work, "S"))
    steps = structure.dump_frames(out, "S", len(u.trajectory))
    assert steps.tolist() == [-1, -1, 0, 1, 2, 3, 4, 5]
    se = structure.site_energies(u, structure.interior(work, u))
    vacancy = np.array(structure.summary(work)["defects"]["vacancies"][0])
    spacing = structure.summary(work)["lattice"]["a"]
    first = list(steps).index(0)
    assert np.linalg.norm(se.results.centre[first, :2] - vacancy) < spacing  # found where it was built
    assert np.linalg.norm(se.results.centre[-1, :2] - vacancy) > spacing  # and no longer there


def test_defect_axis_finds_the_direction_and_the_two_sides_of_a_point_symmetric_cloud():
    from rvelab.thesis.structure_relations import defect_axis

    rng = np.random.default_rng(5)
    t = rng.uniform(2, 8, size=60) * np.where(np.arange(60) < 40, 1, -1)  # 40 atoms on one side, 20 on the other
    for degrees in (45.0, 135.0, 20.0):
        a = np.radians(degrees)
        cloud = np.column_stack([t * np.cos(a), rng.normal(0, 3, 60), t * np.sin(a)])  # x1-x3 plane; x2 ignored
        cloud[:, [0, 2]] += rng.normal(0, 0.2, (60, 2))
        angle, sides = defect_axis(cloud + 5.0, np.full(3, 5.0))
        assert abs(angle - degrees) < 3, (degrees, angle)
        assert sorted(sides) == [20, 40]
