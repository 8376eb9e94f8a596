"""pair rve/ellipse: the exact ellipse contact, the thesis's law, and the incline of 5.2.1."""

import numpy as np
import pytest

from pathlib import Path

import h5py

from rvelab.ellipse_geometry import Ellipse, contact, curvature_radius, lens_area
from rvelab.gravity import run_gravity
from rvelab.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "inputs" / "scenes" / "thesis"


def two_ellipses(lmp, ea, eb, law):
    lmp.commands_string(f"""
        units lj
        dimension 2
        atom_style bpm/sphere
        atom_modify map array
        boundary f f p
        region box block -100 100 -100 100 -0.5 0.5
        create_box 1 box
        fix E all property/atom d2_ellipse 2 ghost yes
        create_atoms 1 single {float(ea.centre[0])!r} {float(ea.centre[1])!r} 0
        create_atoms 1 single {float(eb.centre[0])!r} {float(eb.centre[1])!r} 0
        comm_modify vel yes
        pair_style rve/ellipse
        pair_coeff * * {law}
    """)
    for tag, e in ((1, ea), (2, eb)):
        lmp.command(f"set atom {tag} diameter {float(2 * e.a)!r} d2_ellipse[1] {float(e.a)!r} d2_ellipse[2] {float(e.b)!r} "
                    f"quat 0 0 1 {float(np.degrees(e.theta))!r}")
    lmp.command("run 0 post no")


def by_tag(lmp, name, cols):
    order = np.argsort(lmp.numpy.extract_atom("id")[:2])
    return np.array(lmp.numpy.extract_atom(name)[:2])[order][:, cols]


def random_pose(rng, depth_over_b=1e-3):
    """Two ellipses of the thesis's shape range placed so that their exact depth is depth_over_b * b_min."""
    shapes = []
    for _ in range(2):
        a = rng.uniform(10.0, 31.0)
        shapes.append((rng.uniform(0.0, np.pi), a, a / rng.uniform(1.2, 3.1)))
    ea = Ellipse((0.0, 0.0), *shapes[0])
    u = rng.normal(size=2)
    u /= np.linalg.norm(u)
    target = depth_over_b * min(ea.b, shapes[1][2])
    lo, hi = 0.0, ea.a + shapes[1][1]
    for _ in range(60):  # bisect the centre distance along u
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if contact(ea, Ellipse(tuple(mid * u), *shapes[1])).depth > target else (lo, mid)
    return ea, Ellipse(tuple(lo * u), *shapes[1])


@pytest.mark.parametrize("seed", range(6))
def test_normal_depth_and_couple_are_the_exact_ellipses(lmp, seed):
    ea, eb = random_pose(np.random.default_rng(seed))
    two_ellipses(lmp, ea, eb, "1e6 0.0 0.0 0.0 0.0 measure depth")
    exact = contact(ea, eb)
    f = by_tag(lmp, "f", slice(0, 2))
    t = by_tag(lmp, "torque", 2)
    np.testing.assert_allclose(f[0], -f[1], rtol=0, atol=1e-12 * np.abs(f).max())
    normal = f[1] / np.linalg.norm(f[1])
    assert np.degrees(np.arccos(min(1.0, normal @ exact.normal))) < 1e-4
    assert np.linalg.norm(f[1]) == pytest.approx(1e6 * exact.depth, rel=1e-8)
    for k, e in enumerate((ea, eb)):  # couples of the force at the contact point
        r = exact.point - np.array(e.centre)
        fk = f[k]
        # to 1e-7 of |r||f|: the reference normal is good to about 1e-8 rad
        assert t[k] == pytest.approx(r[0] * fk[1] - r[1] * fk[0], abs=1e-7 * np.linalg.norm(r) * np.linalg.norm(fk))


def test_area_measure_is_the_lens_over_the_characteristic_length(lmp):
    ea, eb = random_pose(np.random.default_rng(11), depth_over_b=3e-3)
    two_ellipses(lmp, ea, eb, "1e6 0.0 0.0 0.0 0.0 measure area")
    exact = contact(ea, eb)
    rho = [curvature_radius(ea, exact.normal), curvature_radius(eb, -exact.normal)]
    l_c = 2.0 * sum(np.linalg.norm(exact.point - np.array(e.centre)) for e in (ea, eb))  # (4.12)
    expected = 1e6 * lens_area(exact.depth, *rho) / l_c  # P = c_p a / l (4.15, 5.1)
    assert np.linalg.norm(by_tag(lmp, "f", slice(0, 2))[1]) == pytest.approx(expected, rel=1e-6)


def test_depth_law_is_conservative_forces_and_couples(lmp):
    """With measure depth and no friction, force and couple are -dE/dx and -dE/dtheta of 1/2 c_p delta^2."""
    ea, eb = random_pose(np.random.default_rng(5), depth_over_b=5e-3)
    two_ellipses(lmp, ea, eb, "1e6 0.0 0.0 0.0 0.0 measure depth")
    f = by_tag(lmp, "f", slice(0, 2))[1]
    t = by_tag(lmp, "torque", 2)[1]

    def energy(shift=(0.0, 0.0), turn=0.0):
        moved = Ellipse(tuple(np.array(eb.centre) + shift), eb.theta + turn, eb.a, eb.b)
        return 0.5 * 1e6 * contact(ea, moved).depth ** 2

    h, ht = 1e-6, 1e-7
    fd = [-(energy((h, 0)) - energy((-h, 0))) / (2 * h), -(energy((0, h)) - energy((0, -h))) / (2 * h)]
    np.testing.assert_allclose(f, fd, rtol=1e-5)
    assert t == pytest.approx(-(energy(turn=ht) - energy(turn=-ht)) / (2 * ht), rel=1e-4)


def test_separated_ellipses_do_not_touch(lmp):
    """Bounding circles overlap, the ellipses do not (side by side, long axes parallel)."""
    two_ellipses(lmp, Ellipse((0.0, 0.0), 0.0, 20.0, 8.0), Ellipse((0.0, 16.5), 0.0, 20.0, 8.0),
                 "1e6 1e6 30.0 0.0 0.0")
    assert np.abs(by_tag(lmp, "f", slice(0, 2))).max() == 0.0


@pytest.fixture(scope="module")
def incline(tmp_path_factory):
    """The thesis's incline scene (Boxes 3-4): an ellipse a = 20, b = 10 and a disc of its area."""
    out = tmp_path_factory.mktemp("incline") / "incline.h5"
    run_gravity(load_scene(SCENES / "ellipse-incline.toml"), out, progress=lambda line: None)
    with h5py.File(out, "r") as h5:
        return {name: h5["stages"][name][-1] for name in h5["stages"] if name != "configuration"}


def test_ellipse_comes_to_rest_on_the_incline_askew(incline):
    assert incline["wall_contacts"] >= 2 and incline["speed"][0] < 1e-8
    assert incline["creep_per_1e4_steps"] < 1e-3  # the elastic-plastic tangential spring holds it (4.17-4.31)
    assert 1.0 < abs(incline["angle_to_plane"]) < 89.0  # "the principal axis is not parallel to the plane"
    assert abs(incline["travel"][0]) < 0.5 * 10.0


def test_disc_of_equal_area_rolls_away(incline):
    assert incline["travel"][1] < -20.0 * np.sqrt(200.0) and incline["speed"][1] > 1.0
