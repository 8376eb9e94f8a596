"""Crystal builders: counts of the thesis (10.1.1, 10.2.3), frame surface, links, files."""

import numpy as np
import pytest

from rvelab.build import fcc_cube
from rvelab.errors import SetupError
from rvelab.frame import Frame
from rve_checks import check_frame_identities, check_links_are_translates, run_under_frame_fix


def test_fcc_cube_counts_of_the_thesis():
    rve = fcc_cube(10, 3.615)
    assert len(rve.positions) == 4631
    assert len(rve.frame.tags) == 1202
    check_frame_identities(rve)
    check_links_are_translates(rve)


def test_fcc_nanovoid_counts_of_the_thesis():
    rve = fcc_cube(20, 3.61, void_radius=2 * 3.61)
    assert len(rve.positions) == 34320
    assert len(rve.frame.tags) == 4802
    assert rve.info["void"]["removed_atoms"] == 141
    check_frame_identities(rve)


@pytest.mark.parametrize("n", [1, 2, 3, 5])
def test_fcc_cube_frame_is_the_surface(n):
    a = 2.0
    rve = fcc_cube(n, a)
    x = rve.positions
    assert len(x) == (n + 1) ** 3 + 3 * n * n * (n + 1)
    on_face = np.any(np.isclose(x, 0.0) | np.isclose(x, n * a), axis=1)
    np.testing.assert_array_equal(rve.frame.tags, np.nonzero(on_face)[0] + 1)
    assert rve.frame.rves[0].volume == pytest.approx((n * a) ** 3)
    np.testing.assert_allclose(rve.frame.rves[0].origin, [n * a / 2] * 3)
    # nearest-neighbour distance a / sqrt(2): a perfect fcc lattice
    d = np.linalg.norm(x[:, None] - x[None], axis=-1)
    np.fill_diagonal(d, np.inf)
    np.testing.assert_allclose(d.min(axis=1), a / np.sqrt(2), rtol=1e-12)
    check_frame_identities(rve)
    check_links_are_translates(rve)


def test_fcc_links_star_at_edges_and_corners():
    n, a = 2, 1.0
    rve = fcc_cube(n, a)
    links = rve.frame.links
    x = rve.positions
    corner = int(np.nonzero(np.all(x == 0.0, axis=1))[0][0]) + 1
    partners = links[links[:, 0] == corner, 1]
    np.testing.assert_allclose(np.sort(x[partners - 1].sum(axis=1)), [2, 2, 2, 4, 4, 4, 6])
    # a - edge atom (x = y = 0, z = a/2... none in fcc: take z = a) has three copies
    edge = int(np.nonzero(np.all(np.isclose(x, [0, 0, 1.0]), axis=1))[0][0]) + 1
    assert len(links[links[:, 0] == edge]) == 3
    # every frame atom is in a link; copies have exactly one partner (their original)
    assert set(np.unique(links)) == set(rve.frame.tags)
    assert len(np.unique(links[:, 1])) == len(links)
    # the + face atoms: (n+1)^3 - n^3 lattice sites ... each copy linked once
    assert len(links) == rve.natoms - 4 * n**3


def test_fcc_frame_thickness_adds_a_layer_without_area():
    rve = fcc_cube(3, 1.0, thickness=0.5)
    x = rve.positions[rve.frame.tags - 1]
    depth = np.minimum(x, 3.0 - x).min(axis=1)
    assert depth.max() == pytest.approx(0.5)
    inner = depth > 1e-9
    assert inner.sum() > 0 and np.all(rve.frame.area[inner] == 0.0)
    assert rve.info["unlinked_frame_atoms"] == inner.sum()
    check_frame_identities(rve)


def test_written_frame_reads_back(tmp_path):
    rve = fcc_cube(2, 1.5)
    summary = rve.write(tmp_path)
    fr = Frame.read(tmp_path / "rve.frame")
    np.testing.assert_array_equal(fr.tags, rve.frame.tags)
    np.testing.assert_array_equal(fr.links, rve.frame.links)
    np.testing.assert_array_equal(fr.facets, rve.frame.facets)
    np.testing.assert_allclose(fr.area, rve.frame.area, rtol=0, atol=0)
    assert summary["atoms"] == 63 and summary["frame"] == 50 and summary["lattice"]["type"] == "fcc"
    assert summary["volume"] == pytest.approx(27.0)


def test_fcc_cube_runs_under_rve_linear(lmp, tmp_path):
    """A few MD steps of an LJ fcc cube built here, under D, lose no atom."""
    rve = fcc_cube(3, 1.5874)  # LJ fcc at the zero-pressure density ~ sigma = 1
    rve.write(tmp_path)
    lmp.commands_string(f"""
        units lj
        atom_style atomic
        atom_modify map array
        boundary s s s
        read_data {tmp_path / 'rve.data'}
        pair_style lj/cut 2.5
        pair_coeff 1 1 1.0 1.0
        velocity all create 0.05 4928 loop geom
        fix D all rve/linear frame {tmp_path / 'rve.frame'} F 0.99 0 0 0 1 0.01 0 0 1 penalty 50
        fix nve all nve
        timestep 0.002
        thermo_modify lost error
        run 50 post no
    """)
    assert lmp.get_natoms() == rve.natoms


def test_fcc_cube_rejects_bad_size():
    with pytest.raises(SetupError, match=r"n must be an integer >= 1, got 0"):
        fcc_cube(0, 1.0)
    with pytest.raises(SetupError, match=r"fcc_cube: void_radius must be > 0 .* got 9"):
        fcc_cube(4, 1.0, void_radius=9)
    with pytest.raises(SetupError, match=r"frame thickness must be >= 0 .* got -1"):
        fcc_cube(2, 1.0, thickness=-1)


# --- 2D triangular lattices (thesis 10.2.1, 10.2.2, 10.2.4) -------------------------------


def test_triangular_void_patch_of_the_thesis():
    """10.2.4: l = 50 r0, h = 49.36 r0: 2929 sites, 213 surface atoms; the void removes 18 (thesis 19)."""
    from rvelab.build import crystal_setup

    rve = crystal_setup("tri-2910-void")
    assert rve.info["lattice"]["sites"] == 2929
    assert len(rve.frame.tags) == 213
    assert rve.info["void"]["removed_atoms"] == 18 and rve.natoms == 2911
    height = rve.positions[:, 1].max() / rve.info["lattice"]["a"]
    assert height == pytest.approx(49.36, abs=0.01)
    check_frame_identities(rve)
    check_links_are_translates(rve)
    assert rve.info["unlinked_frame_atoms"] == 213 - len(np.unique(rve.frame.links))


@pytest.mark.parametrize("name, atoms, frame", [("tri-263-defect", 247, 60), ("tri-1440-two-defects", 1425, 147)])
def test_triangular_defect_setups(name, atoms, frame):
    from rvelab.build import crystal_setup

    rve = crystal_setup(name)
    assert (rve.natoms, len(rve.frame.tags)) == (atoms, frame)
    check_frame_identities(rve)
    check_links_are_translates(rve)
    assert rve.summary()["thesis"]["frame"] == frame


def test_triangular_surface_zigzag_and_periodic_rows():
    from rvelab.build import triangular_lattice

    rve = triangular_lattice(6, 4, 1.0)  # 5 rows: bottom and top rows are translates
    x = rve.positions[rve.frame.tags - 1]
    assert len(rve.frame.tags) == 7 + 7 + 2 * 3
    links = rve.frame.links
    # corner star, 5 bottom-top pairs, left-right pairs of the even interior row
    assert len(links) == 3 + 5 + 1
    assert set(np.round(x[:, 0] % 1.0, 9)) == {0.0, 0.5}
    check_frame_identities(rve)
    assert rve.volume < 6 * 4 * np.sqrt(3) / 2  # zig-zag sides cut the rectangle


def test_triangular_frame_thickness():
    from rvelab.build import triangular_lattice

    thin = triangular_lattice(10, 8, 1.0)
    thick = triangular_lattice(10, 8, 1.0, thickness=1.0)
    assert len(thick.frame.tags) > len(thin.frame.tags)
    assert np.count_nonzero(np.any(thick.frame.area != 0, axis=1)) == len(thin.frame.tags)
    check_frame_identities(thick)


def test_triangular_bad_defects():
    from rvelab.build import triangular_lattice

    with pytest.raises(SetupError, match=r"vacancy at \(0, 0\) would remove the surface atom"):
        triangular_lattice(6, 6, 1.0, vacancies=[(0, 0)])
    with pytest.raises(SetupError, match=r"void .* reaches the surface"):
        triangular_lattice(6, 6, 1.0, void=(3, 2.5, 4, 1))
    with pytest.raises(SetupError, match=r"interstitial at \(2.5, 0.866025\) sits on a lattice site"):
        triangular_lattice(6, 6, 1.0, interstitials=[(2.5, 0.8660254)])
    with pytest.raises(SetupError, match=r"triangular_lattice: nx must be an integer >= 2, got 1"):
        triangular_lattice(1, 6, 1.0)


def test_triangular_runs_under_rve_linear(lmp, tmp_path):
    from rvelab.build import triangular_lattice

    rve = triangular_lattice(8, 6, 1.1225, vacancies=[(4.5 * 1.1225, 3 * 0.9721)])
    run_under_frame_fix(lmp, rve, tmp_path)


# --- ASE in and out --------------------------------------------------------------------------


def test_periodic_ase_crystal_gives_the_fcc_cube():
    from ase.build import bulk

    from rvelab.build import from_ase, to_ase

    atoms = bulk("Cu", "fcc", a=3.61, cubic=True).repeat((4, 4, 4))
    rve = from_ase(atoms)
    ref = fcc_cube(4, 3.61)
    assert (rve.natoms, len(rve.frame.tags), len(rve.frame.links)) == (ref.natoms, len(ref.frame.tags),
                                                                         len(ref.frame.links))
    assert rve.volume == pytest.approx(ref.volume, rel=1e-12)
    np.testing.assert_allclose(np.sort(rve.positions, axis=0), np.sort(ref.positions, axis=0), atol=1e-9)
    check_frame_identities(rve)
    check_links_are_translates(rve)
    assert rve.mass == pytest.approx(atoms.get_masses()[0])
    back = from_ase(to_ase(rve))
    np.testing.assert_array_equal(back.frame.links, rve.frame.links)
    np.testing.assert_array_equal(back.frame.facets, rve.frame.facets)
    np.testing.assert_array_equal(back.positions, rve.positions)


def test_ase_round_trip_of_a_2d_lattice_and_a_block():
    from ase import Atoms

    from rvelab.build import from_ase, to_ase, triangular_lattice

    tri = triangular_lattice(5, 4, 1.0)
    atoms = to_ase(tri)
    assert atoms.arrays["rvelab_frame"].sum() == len(tri.frame.tags)
    back = from_ase(atoms)
    assert back.summary() == tri.summary()
    # a non-periodic block: frame = its surface layer
    block = Atoms("Cu", positions=[[0, 0, 0]], cell=[1, 1, 1]).repeat((3, 3, 3))
    block.pbc = False
    rve = from_ase(block)
    assert rve.natoms == 27 and len(rve.frame.tags) == 26
    with pytest.raises(SetupError, match=r"from_ase: one species only"):
        from_ase(Atoms("CuAu", positions=[[0, 0, 0], [1, 0, 0]]))
