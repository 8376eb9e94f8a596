"""D, P and S on 2D ellipses: forces and couples are minus the derivatives of the penalty,
with the orientation read from each particle's own quaternion, and the stability
guard uses the ellipse's moment of inertia."""

import numpy as np
import pytest

from cloud import create, energy, fd_forces, fd_torques, turn
from rvelab import library

FIXES = {
    "D-fixed": "rve/linear frame {frame} F {F} penalty 3.7 2.3 rotate fixed remap no",
    "D-macro": "rve/linear frame {frame} F {F} penalty 3.7 2.3 rotate macro remap no",
    "P": "rve/periodic frame {frame} F {F} penalty 3.7 2.3 remap no",
    "S": "rve/traction frame {frame} F {F} penalty 0.9 remap no",
}


@pytest.mark.parametrize("kind", list(FIXES))
def test_forces_are_minus_energy_gradient(lmp, tmp_path, kind):
    n, _ = create(lmp, tmp_path, 2, FIXES[kind], particles="ellipse")
    force = lmp.numpy.extract_atom("f")[:n].copy()
    assert np.abs(force[:, :2]).max() > 0.1
    fd = fd_forces(lmp, n, 2)
    assert np.abs(fd - force).max() / np.abs(force).max() < 1e-6
    if kind == "S":  # uniform tractions carry no couples
        assert np.abs(lmp.numpy.extract_atom("torque")[:n]).max() == 0.0


@pytest.mark.parametrize("kind", ["D-fixed", "D-macro", "P"])
def test_couples_are_minus_energy_gradient(lmp, tmp_path, kind):
    n, _ = create(lmp, tmp_path, 2, FIXES[kind], particles="ellipse")
    torque = lmp.numpy.extract_atom("torque")[:n].copy()
    assert np.abs(torque[:, 2]).max() > 0.1
    fd = fd_torques(lmp, n, 2)
    assert np.abs(fd - torque).max() / np.abs(torque).max() < 1e-6
    assert np.abs(torque[:, :2]).max() == 0.0


def test_orientation_is_the_particles_own(lmp, tmp_path):
    """Turning an ellipse's quaternion by theta stores eps_c (1 - cos theta); omega alone turns nothing."""
    create(lmp, tmp_path, 2, FIXES["D-fixed"], particles="ellipse")
    lmp.command("unfix C")
    lmp.command(f"fix C all rve/linear frame {tmp_path / 'cloud.frame'} penalty 3.7 2.3 remap no links any")
    lmp.command("run 0 post no")
    assert energy(lmp) == pytest.approx(0.0, abs=1e-12)  # q q_ref^* = 1 to round-off
    omega = lmp.numpy.extract_atom("omega")
    omega[0] = [0.0, 0.0, 50.0]
    lmp.command("run 1 post no")  # no integrator: the quaternion stays, so does the energy
    omega[0] = 0.0
    assert energy(lmp) == pytest.approx(0.0, abs=1e-12)
    for theta in [0.4, 2.9]:
        turn(lmp, 2, [0.0, 0.0, 1.0], theta)
        assert energy(lmp) == pytest.approx(2.3 * (1 - np.cos(theta)), rel=1e-12)
        turn(lmp, 2, [0.0, 0.0, 1.0], -theta)


def test_guard_uses_the_ellipse_moment_of_inertia(lmp, tmp_path):
    """The rotational mode of D is eps_c / I_max with I = m (a^2 + b^2) / 4, not 0.4 m r^2."""
    n, _ = create(lmp, tmp_path, 2, FIXES["D-fixed"], particles="ellipse")
    m = lmp.numpy.extract_atom("rmass")[:n]
    ab = lmp.numpy.extract_atom("d2_ellipse")[:n]
    moment = 0.25 * m * (ab[:, 0] ** 2 + ab[:, 1] ** 2)
    lam = [lam for name, lam, rotational in library.penalty_modes(lmp, "C")[0] if rotational]
    assert lam == [pytest.approx(np.max(1.0 / moment), rel=1e-12)]
