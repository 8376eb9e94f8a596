"""Forces and torques of rve/linear are minus the derivatives of its penalty energy."""

import numpy as np
import pytest

from cloud import create, energy, fd_forces, fd_torques, turn

FIX = "rve/linear frame {frame} F {F} penalty 3.7 2.3 rotate {rotate} remap no"


@pytest.mark.parametrize("dim", [2, 3])
def test_forces_are_minus_energy_gradient(lmp, tmp_path, dim):
    n, _ = create(lmp, tmp_path, dim, FIX.replace("{rotate}", "fixed"))
    force = lmp.numpy.extract_atom("f")[:n].copy()
    assert np.abs(force[:, :dim]).max() > 0.1
    fd = fd_forces(lmp, n, dim)
    assert np.abs(fd - force).max() / np.abs(force).max() < 1e-6


@pytest.mark.parametrize("dim,rotate", [(2, "fixed"), (3, "fixed"), (3, "macro"), (2, "macro")])
def test_torques_are_minus_energy_gradient(lmp, tmp_path, dim, rotate):
    n, _ = create(lmp, tmp_path, dim, FIX.replace("{rotate}", rotate))
    torque = lmp.numpy.extract_atom("torque")[:n].copy()
    assert np.abs(torque).max() > 0.1
    fd = fd_torques(lmp, n, dim)
    assert np.abs(fd - torque).max() / np.abs(torque).max() < 1e-6
    if dim == 2:
        assert np.abs(torque[:, :2]).max() == 0.0


def test_penalty_energy_is_exact_one_minus_cos(lmp, tmp_path):
    """A frame atom turned by theta from its target stores eps_c (1 - cos theta), also near pi."""
    create(lmp, tmp_path, 3, FIX.replace("{rotate}", "fixed"))
    # a new fix takes the current positions and orientations as its reference
    lmp.command("unfix C")
    lmp.command(f"fix C all rve/linear frame {tmp_path / 'cloud.frame'} penalty 3.7 2.3 remap no links any")
    lmp.command("run 0 post no")
    assert energy(lmp) == 0.0
    for theta in [0.3, 1.7, 3.0]:
        turn(lmp, 0, [0.6, 0.0, 0.8], theta)
        assert energy(lmp) == pytest.approx(2.3 * (1 - np.cos(theta)), rel=1e-12)
        turn(lmp, 0, [0.6, 0.0, 0.8], -theta)
