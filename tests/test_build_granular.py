"""Granular builders: LAMMPS-made periodic packings cut into RVEs with translate faces."""

import numpy as np
import pytest

from rvelab.build import granular_rve, granular_setup, max_overlap, periodic_packing
from rvelab.builders.granular import OVERLAP_TOL, particle_volumes
from rvelab.builders.thesis import GRANULAR
from rvelab.errors import SetupError
from rvelab.frame import Frame
from rve_checks import check_frame_identities, check_links_are_translates, run_under_frame_fix

PHI2, PHI3 = 0.82, 0.50


@pytest.fixture(scope="module")
def pack2d():
    return periodic_packing(90, (1.0, 2.5), PHI2, dimension=2, seed=3, compress_steps=5000)


@pytest.fixture(scope="module")
def pack3d():
    return periodic_packing(160, (1.0, 1.6), PHI3, dimension=3, seed=3, compress_steps=5000)


def rve_packing_fraction(rve):
    """Solid fraction of the RVE counting each particle once (copies are the link targets)."""
    copies = np.zeros(rve.natoms, dtype=bool)
    copies[rve.frame.links[:, 1] - 1] = True
    return particle_volumes(rve.radii[~copies], rve.dimension).sum() / rve.volume


@pytest.mark.parametrize("which", ["pack2d", "pack3d"])
def test_cuboid_rve(which, request):
    packing = request.getfixturevalue(which)
    target = PHI2 if packing.dimension == 2 else PHI3
    rve = granular_rve(packing)
    d = rve.dimension
    assert abs(rve_packing_fraction(rve) - target) < 0.01
    assert abs(rve.summary()["packing_fraction"] - target) < 0.01
    assert max_overlap(rve.positions, rve.radii) <= OVERLAP_TOL
    assert packing.info["max_overlap"] <= OVERLAP_TOL
    check_frame_identities(rve)
    check_links_are_translates(rve)
    assert rve.volume == pytest.approx(abs(np.linalg.det(packing.cell[:d, :d])), rel=1e-12)
    # every atom of a + face is the copy of a - original, linked to it
    fr = rve.frame
    x = rve.positions[:, :d]
    lo, hi = packing.lo[:d], packing.lo[:d] + np.diag(packing.cell)[:d]
    plus = fr.tags[np.any(np.abs(x[fr.tags - 1] - hi) < rve.radii[fr.tags - 1, None], axis=1)]
    assert set(plus) <= set(fr.links[:, 1]) | set(fr.links[:, 0])
    assert len(np.unique(fr.links[:, 1])) == len(fr.links)  # a copy has one original
    # one particle thick: each - face particle is crossed by its face; the face is not a plane
    s = rve.summary()
    assert s["corner_atoms"] == 2**d and s["unlinked_frame_atoms"] == 0
    orig = np.unique(fr.links[:, 0]) - 1
    depth = np.abs(x[orig] - lo)
    r = rve.radii[orig]
    assert np.all(depth.min(axis=1) < r * 1.5)
    for a in range(d):
        on = depth[:, a] < r
        assert np.std(x[orig][on, a]) > 0.1 * r.mean()
    assert s["inverted_facets"] <= 0.05 * s["facets"]


def test_same_seed_same_files_other_seed_other_packing(tmp_path):
    kw = dict(dimension=2, compress_steps=2000)
    a = granular_rve(periodic_packing(40, (1.0, 2.0), 0.8, seed=11, **kw))
    b = granular_rve(periodic_packing(40, (1.0, 2.0), 0.8, seed=11, **kw))
    c = granular_rve(periodic_packing(40, (1.0, 2.0), 0.8, seed=12, **kw))
    for rve, name in ((a, "a"), (b, "b"), (c, "c")):
        rve.write(tmp_path / name)
    for f in ("rve.data", "rve.frame", "summary.json"):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()
    assert (tmp_path / "a" / "rve.data").read_bytes() != (tmp_path / "c" / "rve.data").read_bytes()
    assert not np.allclose(np.sort(a.radii), np.sort(c.radii))


def test_skewed_and_wavy_2d_cells():
    packing = periodic_packing(70, (1.0, 2.2), 0.8, dimension=2, seed=5, skew=(0.25,), compress_steps=4000)
    for wave in (None, (0.1, -0.08)):
        rve = granular_rve(packing, wave=wave)
        check_frame_identities(rve)
        check_links_are_translates(rve)
        assert max_overlap(rve.positions, rve.radii) <= OVERLAP_TOL
        assert abs(rve_packing_fraction(rve) - 0.8) < 0.01
    assert rve.info["wave"] == [0.1, -0.08]
    assert packing.cell[1, 0] == pytest.approx(0.25 * packing.cell[1, 1])


def test_skewed_wavy_3d_cell():
    packing = periodic_packing(90, (1.0, 1.5), 0.45, dimension=3, seed=2, skew=(0.2, -0.1, 0.15),
                               compress_steps=3000)
    rve = granular_rve(packing, wave=(0.05, 0.05, 0.05))
    check_frame_identities(rve)
    check_links_are_translates(rve)
    assert max_overlap(rve.positions, rve.radii) <= OVERLAP_TOL


def test_circular_rve(pack2d):
    rve = granular_rve(pack2d, shape="circle")
    fr = rve.frame
    assert len(fr.links) == 0 and rve.cell is None
    check_frame_identities(rve)
    centre = np.array(fr.rves[0].origin[:2])
    rho = np.linalg.norm(rve.positions[:, :2] - centre, axis=1)
    radius = rve.info["circle_radius"]
    assert np.all(np.abs(rho[fr.tags - 1] - radius) < rve.radii[fr.tags - 1])
    assert rve.volume == pytest.approx(np.pi * radius**2, rel=0.1)
    assert abs(rve.info["packing_fraction_rve"] - PHI2) < 0.05


def test_written_files(pack2d, tmp_path):
    rve = granular_rve(pack2d)
    s = rve.write(tmp_path)
    text = (tmp_path / "rve.data").read_text().splitlines()
    assert "Atoms # sphere" in text
    row = text[text.index("Atoms # sphere") + 2].split()
    assert len(row) == 7 and float(row[6]) == 0.0  # id type diameter density x y z, z = 0 in 2D
    fr = Frame.read(tmp_path / "rve.frame")
    np.testing.assert_array_equal(fr.links, rve.frame.links)
    for key in ("atoms", "frame", "links", "volume", "packing_fraction", "seed"):
        assert key in s
    assert s["seed"] == 3 and s["atoms"] == rve.natoms


@pytest.mark.parametrize("which", ["pack2d", "pack3d"])
def test_granular_rve_runs_under_rve_linear(which, request, lmp, tmp_path):
    rve = granular_rve(request.getfixturevalue(which))
    run_under_frame_fix(lmp, rve, tmp_path)


@pytest.mark.parametrize("style", ["rve/periodic", "rve/traction"])
def test_granular_rve_runs_under_periodic_and_traction(style, pack3d, lmp, tmp_path):
    """A few steps under the P and S fixes with their defaults lose no atom."""
    run_under_frame_fix(lmp, granular_rve(pack3d), tmp_path, style=style, options="")


def test_circle_runs_under_rve_linear(pack2d, lmp, tmp_path):
    run_under_frame_fix(lmp, granular_rve(pack2d, shape="circle"), tmp_path)


def test_thesis_like_2d_wavy_setup():
    rve = granular_setup("discs-187-wavy")
    s = rve.summary()
    assert abs(s["atoms"] - 187) <= 20 and abs(s["frame"] - 54) <= 10
    assert abs((1 - s["packing_fraction"]) - 0.17) < 0.01
    check_frame_identities(rve)
    check_links_are_translates(rve)


def test_thesis_like_513_spheres():
    rve = granular_setup("spheres-513")
    s = rve.summary()
    assert abs(s["atoms"] - 513) <= 60 and abs(s["frame"] - 312) <= 50
    assert 0.49 <= s["packing_fraction"] <= 0.53
    assert s["thesis"] == {"atoms": 513, "frame": 312, "links": 200, "packing_fraction": 0.50}
    check_frame_identities(rve)


def test_a_setup_at_another_size_keeps_its_grains_density_and_circle_share():
    """[build] particles: the setup's grain sizes and density, |V| and the circle scaled with the count."""
    small = granular_setup("ellipses-161-circle", particles=128).summary()
    full = GRANULAR["ellipses-161-circle"]
    assert small["n_periodic"] == 128
    assert np.isclose(small["packing_fraction"], full["packing"]["packing_fraction"], atol=1e-9)
    lo, hi = small["aspect_ratio"]  # the heap's shapes
    assert 1.2 - 1e-9 <= lo and hi <= 3.1 + 1e-9
    # the circle holds about half the full circle's area (128 of 256 grains in the cell)
    assert small["volume"] == pytest.approx(0.5 * full["thesis"]["volume"], rel=0.1)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["spheres-4076", "discs-256", "discs-305-circle"])
def test_thesis_like_large_setups(name):
    rve = granular_setup(name)
    s = rve.summary()
    assert abs(s["atoms"] - s["thesis"]["atoms"]) <= 0.1 * s["thesis"]["atoms"]
    check_frame_identities(rve)


def test_bad_input_names_builder_value_and_allowed():
    with pytest.raises(SetupError, match=r"periodic_packing: packing_fraction must be a number > 0 and < 0.9, got 0.95"):
        periodic_packing(10, (1, 2), 0.95, dimension=2)
    with pytest.raises(SetupError, match=r"radii must satisfy 0 < r_min <= r_max, got \(2.0, 1.0\)"):
        periodic_packing(10, (2, 1), 0.5)
    with pytest.raises(SetupError, match=r"dimension must be 2 or 3, got 4"):
        periodic_packing(10, (1, 2), 0.5, dimension=4)
    with pytest.raises(SetupError, match=r"skew must be 1 tilt fractions in \(-0.5, 0.5\), got \[0.7\]"):
        periodic_packing(10, (1, 2), 0.5, dimension=2, skew=(0.7,))
    with pytest.raises(SetupError, match=r"narrower than two largest diameters"):
        periodic_packing(3, (1, 2), 0.5, dimension=3)


def test_bad_cut_arguments(pack2d, pack3d):
    with pytest.raises(SetupError, match=r"granular_rve: shape 'circle' is 2D only, got dimension 3"):
        granular_rve(pack3d, shape="circle")
    with pytest.raises(SetupError, match=r"shape must be 'cell' or 'circle', got 'hexagon'"):
        granular_rve(pack2d, shape="hexagon")
    with pytest.raises(SetupError, match=r"wave must be 2 amplitudes with \|a\| < 1/\(2 pi\)"):
        granular_rve(pack2d, wave=(0.3, 0.0))
    with pytest.raises(SetupError, match=r"circle_radius must be in"):
        granular_rve(pack2d, shape="circle", circle_radius=1e6)


def test_ase_round_trip_and_periodic_packing_from_ase(pack2d):
    from ase import Atoms

    from rvelab.build import from_ase, to_ase

    rve = granular_rve(pack2d)
    back = from_ase(to_ase(rve))
    np.testing.assert_array_equal(back.radii, rve.radii)
    np.testing.assert_array_equal(back.frame.links, rve.frame.links)
    assert back.summary() == rve.summary()
    # a periodic packing given as ASE atoms with radii is cut like a LAMMPS-made one
    atoms = Atoms(numbers=np.zeros(len(pack2d.radii), int), positions=pack2d.positions - pack2d.lo,
                  cell=pack2d.cell, pbc=(True, True, False))
    atoms.set_array("radii", pack2d.radii)
    cut = from_ase(atoms)
    assert cut.dimension == 2 and cut.natoms == rve.natoms
    check_frame_identities(cut)
    check_links_are_translates(cut)
