"""Forces and torques of rve/linear are minus the derivatives of its penalty energy."""

import numpy as np
import pytest

from rvelab.frame import Frame, RVEInfo

F_GENERAL = np.array([[1.04, 0.13, -0.05], [-0.08, 0.97, 0.11], [0.06, -0.09, 1.02]])


def cloud(lmp, tmp_path, dim, rotate, seed=3, n=5):
    """n sphere atoms with no pair interaction, all frame atoms, displaced from F X."""
    rng = np.random.default_rng(seed)
    z = "-0.5 0.5" if dim == 2 else "-6 6"
    lmp.commands_string(f"""
        units lj
        dimension {dim}
        atom_style sphere
        atom_modify map array sort 0 0.0
        boundary f f {'p' if dim == 2 else 'f'}
        region box block -6 6 -6 6 {z}
        create_box 1 box
        pair_style zero 1.0
        pair_coeff * *
    """)
    x = rng.uniform(-3, 3, size=(n, 3))
    if dim == 2:
        x[:, 2] = 0.0
    for p in x:
        lmp.command("create_atoms 1 single " + " ".join(repr(float(c)) for c in p))
    for i in range(n):
        lmp.command(f"set atom {i + 1} diameter {rng.uniform(0.8, 1.2)!r} density 1.9")
    path = tmp_path / "cloud.frame"
    origin = (0.3, -0.2, 0.0 if dim == 2 else 0.1)
    Frame(dim, [RVEInfo(100.0, origin, (1, n))], np.arange(1, n + 1)).write(path)
    f = F_GENERAL.copy()
    if dim == 2:
        f[2, :] = f[:, 2] = 0.0
        f[2, 2] = 1.0
    fstr = " ".join(repr(float(v)) for v in f.ravel())
    # remap no: atoms stay where they are, away from F X
    lmp.command(f"fix D all rve/linear frame {path} F {fstr} penalty 3.7 2.3 rotate {rotate} remap no")
    # give every frame atom an orientation away from the target by turning it for one step
    omega = lmp.numpy.extract_atom("omega")
    w = rng.normal(size=(n, 3)) * 40.0
    if dim == 2:
        w[:, :2] = 0.0
    omega[:] = w
    lmp.command("run 1 post no")
    omega[:] = 0.0
    lmp.command("run 0 post no")
    return n


def energy(lmp):
    return lmp.extract_fix("D", 0, 0)


def turn(lmp, i, axis, angle):
    """Rotate atom i's tracked orientation by angle about axis (one step at constant omega)."""
    dt = lmp.extract_global("dt")
    omega = lmp.numpy.extract_atom("omega")
    omega[i] = np.asarray(axis) * angle / dt
    lmp.command("run 1 post no")
    omega[i] = 0.0


@pytest.mark.parametrize("dim", [2, 3])
def test_forces_are_minus_energy_gradient(lmp, tmp_path, dim):
    n = cloud(lmp, tmp_path, dim, rotate="fixed")
    force = lmp.numpy.extract_atom("f")[:n].copy()
    assert np.abs(force[:, :dim]).max() > 0.1
    x = lmp.numpy.extract_atom("x")
    h = 1e-6
    fd = np.zeros_like(force)
    for i in range(n):
        for c in range(dim):
            x0 = x[i, c]
            x[i, c] = x0 + h
            lmp.command("run 0 post no")
            ep = energy(lmp)
            x[i, c] = x0 - h
            lmp.command("run 0 post no")
            em = energy(lmp)
            x[i, c] = x0
            fd[i, c] = -(ep - em) / (2 * h)
    err = np.abs(fd - force).max() / np.abs(force).max()
    assert err < 1e-6


@pytest.mark.parametrize("dim,rotate", [(2, "fixed"), (3, "fixed"), (3, "macro"), (2, "macro")])
def test_torques_are_minus_energy_gradient(lmp, tmp_path, dim, rotate):
    n = cloud(lmp, tmp_path, dim, rotate=rotate)
    torque = lmp.numpy.extract_atom("torque")[:n].copy()
    axes = [np.array([0.0, 0.0, 1.0])] if dim == 2 else list(np.eye(3))
    assert np.abs(torque).max() > 0.1
    h = 1e-5
    worst, scale = 0.0, np.abs(torque).max()
    for i in range(n):
        for axis in axes:
            turn(lmp, i, axis, h)
            ep = energy(lmp)
            turn(lmp, i, axis, -2 * h)
            em = energy(lmp)
            turn(lmp, i, axis, h)
            fd = -(ep - em) / (2 * h)
            worst = max(worst, abs(fd - torque[i] @ axis))
    assert worst / scale < 1e-6
    if dim == 2:
        assert np.abs(torque[:, :2]).max() == 0.0


def test_penalty_energy_is_exact_one_minus_cos(lmp, tmp_path):
    """A frame atom turned by theta from its target stores eps_c (1 - cos theta), also near pi."""
    cloud(lmp, tmp_path, 3, rotate="fixed", n=1)
    # a new fix takes the current position and orientation as its reference
    lmp.command("unfix D")
    lmp.command(f"fix D all rve/linear frame {tmp_path / 'cloud.frame'} penalty 3.7 2.3 remap no")
    lmp.command("run 0 post no")
    assert energy(lmp) == 0.0
    for theta in [0.3, 1.7, 3.0]:
        turn(lmp, 0, [0.6, 0.0, 0.8], theta)
        assert energy(lmp) == pytest.approx(2.3 * (1 - np.cos(theta)), rel=1e-12)
        turn(lmp, 0, [0.6, 0.0, 0.8], -theta)
