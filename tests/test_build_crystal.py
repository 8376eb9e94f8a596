"""Crystal builders: counts of the thesis (10.1.1, 10.2.3), frame surface, links, files."""

import numpy as np
import pytest

from rvelab.build import fcc_cube
from rvelab.errors import SetupError
from rvelab.frame import Frame


def check_frame_identities(rve, rel=1e-10):
    """Sum A_q = 0, (1/d) tr sum X_q (x) A_q = |V| = volume enclosed by the facets."""
    from rvelab.builders.surface import check_closed, enclosed_volume

    fr, d = rve.frame, rve.dimension
    vol = fr.rves[0].volume
    x = rve.positions[fr.tags - 1]
    scale = vol ** ((d - 1) / d)
    assert np.abs(fr.area.sum(axis=0)).max() < rel * scale
    assert np.trace(x[:, :d].T @ fr.area[:, :d]) / d == pytest.approx(vol, rel=rel)
    assert enclosed_volume(rve.positions, fr.facets - 1, d) == pytest.approx(vol, rel=rel)
    check_closed(fr.facets, d)


def check_links_are_translates(rve, tol=1e-12):
    """X+ - X- is a lattice vector of the periodic cell, to tol relative to the cell size."""
    fr, d = rve.frame, rve.dimension
    cell = rve.cell[:d, :d]
    dx = rve.positions[fr.links[:, 1] - 1, :d] - rve.positions[fr.links[:, 0] - 1, :d]
    m = dx @ np.linalg.inv(cell)
    assert np.all(np.abs(m - np.round(m)) < tol)
    assert np.all(np.abs(np.round(m)).sum(axis=1) >= 1)
    assert np.all(np.round(m) >= 0)  # from the - original to its + copies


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
